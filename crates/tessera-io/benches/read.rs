//! Binary STL reading speed: the floor (`std::fs::read` of the bytes), our unwelded parse, and
//! our parse with exact welding, on 1M- and 4M-triangle UV spheres written to a temp dir.
//!
//! Run: `cargo bench -p tessera-io --bench read`.

use std::path::PathBuf;

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use tessera_io::{read_path_with, ReadOptions, WriteOptions};

fn sphere_file(dir: &std::path::Path, segments: usize) -> (PathBuf, u64) {
    let m = tessera_mesh::demo::sphere(50.0, segments);
    let path = dir.join(format!("sphere-{}.stl", m.triangles.len()));
    tessera_io::write_path(&path, &m, &WriteOptions::default()).expect("write bench STL");
    (path, m.triangles.len() as u64)
}

fn bench(c: &mut Criterion) {
    let dir = std::env::temp_dir().join(format!("tessera-io-bench-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("bench temp dir");
    for segments in [1000usize, 2000] {
        let (path, tris) = sphere_file(&dir, segments);
        let bytes = std::fs::metadata(&path).expect("bench file").len();
        let mut g = c.benchmark_group(format!("binary_stl_{}k_triangles", tris / 1000));
        g.sample_size(10);
        g.throughput(Throughput::Bytes(bytes));
        g.bench_function("fs_read_floor", |b| {
            b.iter(|| std::fs::read(&path).expect("read"))
        });
        g.bench_function("parse", |b| {
            b.iter(|| read_path_with(&path, &ReadOptions { weld_exact: false }).expect("parse"))
        });
        g.bench_function("parse_weld_exact", |b| {
            b.iter(|| read_path_with(&path, &ReadOptions { weld_exact: true }).expect("parse"))
        });
        g.bench_function("parse_then_mesh_weld", |b| {
            b.iter(|| {
                let mut l =
                    read_path_with(&path, &ReadOptions { weld_exact: false }).expect("parse");
                tessera_mesh::weld::weld(&mut l.mesh, None);
                l
            })
        });
        g.finish();
    }
    let _ = std::fs::remove_dir_all(&dir);
}

criterion_group!(benches, bench);
criterion_main!(benches);
