//! Read + weld + report of big binary STLs, beside the floor (reading the same bytes).
//!
//! The meshes come from the demo generator (`demo:sphere?triangles=N`) and are written once
//! to `target/bench-data/`. Peers (numpy-stl, trimesh) run on the same files through
//! `scripts/bench_load.sh`.

use criterion::{criterion_group, criterion_main, Criterion};
use std::path::PathBuf;
use tessera_io::{read_path_with, ReadOptions};
use tessera_mesh::topology::TopologyReport;

fn mesh_file(triangles: usize) -> PathBuf {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../target/bench-data");
    std::fs::create_dir_all(&dir).unwrap();
    let p = dir.join(format!("sphere-{triangles}.stl"));
    if !p.exists() {
        let m = tessera_mesh::demo::build(&format!("sphere?triangles={triangles}")).unwrap();
        tessera_io::write_path(&p, &m, &Default::default()).unwrap();
    }
    p
}

fn bench(c: &mut Criterion) {
    // as the tessera binary does (see tessera_mesh::memory)
    tessera_mesh::memory::single_heap_arena();
    let mut g = c.benchmark_group("load");
    g.sample_size(10);
    for n in [1_000_000usize, 4_000_000] {
        let p = mesh_file(n);
        let label = format!("{}M", n / 1_000_000);
        g.bench_function(format!("floor_read_bytes/{label}"), |b| {
            b.iter(|| std::fs::read(&p).unwrap().len())
        });
        g.bench_function(format!("parse_binary_stl/{label}"), |b| {
            b.iter(|| {
                read_path_with(&p, &ReadOptions { weld_exact: false })
                    .unwrap()
                    .mesh
                    .triangles
                    .len()
            })
        });
        g.bench_function(format!("read_weld_report/{label}"), |b| {
            b.iter(|| {
                let l = read_path_with(&p, &ReadOptions { weld_exact: true }).unwrap();
                TopologyReport::of(&l.mesh).closed
            })
        });
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
