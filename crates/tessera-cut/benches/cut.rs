//! Cut benchmarks: one plane through the middle and 10 equal slabs, on 1M- (and 4M-)
//! triangle spheres and tori, from a loaded, welded mesh to all capped pieces in memory.
//!
//! Meshes: the peers' `gen_meshes.py` STL files when `TESSERA_BENCH_MESHES` names their
//! directory (so the peers cut the very same input), else demo meshes of the same size.
//! The planes are those of the peer scripts (`_common.planes_for`: equal slabs along z,
//! shifted by 0.00123 of the height). `TESSERA_BENCH_4M=1` adds the 4M-triangle meshes.

use criterion::{criterion_group, criterion_main, Criterion};
use std::hint::black_box;
use std::path::PathBuf;
use tessera_cut::{cut, CutOptions, CutSet, Offsets};
use tessera_mesh::Mesh;

#[path = "../support/peer_planes.rs"]
mod peer_planes;

fn load(name: &str, size: &str) -> (String, Mesh) {
    if let Ok(dir) = std::env::var("TESSERA_BENCH_MESHES") {
        let p = PathBuf::from(dir).join(format!("{name}-{size}.stl"));
        if let Ok(l) = tessera_io::read_path(&p) {
            let mut m = l.mesh;
            tessera_mesh::weld::weld(&mut m, None);
            return (format!("{name}-{size}"), m);
        }
    }
    let s = if size == "4m" { 2000 } else { 1000 };
    let m = match name {
        "sphere" => tessera_mesh::demo::sphere(25.0, s),
        _ => tessera_mesh::demo::torus(30.0, 10.0, (s as f64 * 1.42) as usize),
    };
    (format!("demo-{name}-{size}"), m)
}

fn peer_planes(m: &Mesh, k: usize) -> CutSet {
    CutSet::Parallel {
        direction: [0.0, 0.0, 1.0],
        offsets: Offsets::Explicit(peer_planes::peer_offsets(m, k)),
    }
}

fn bench(c: &mut Criterion) {
    let mut sizes = vec!["1m"];
    if std::env::var("TESSERA_BENCH_4M").as_deref() == Ok("1") {
        sizes.push("4m");
    }
    let mut g = c.benchmark_group("cut");
    g.sample_size(10);
    for size in sizes {
        for name in ["sphere", "torus"] {
            let (label, m) = load(name, size);
            eprintln!(
                "{label}: {} triangles, {} vertices",
                m.triangles.len(),
                m.positions.len()
            );
            for k in [1usize, 9] {
                let sets = [peer_planes(&m, k)];
                let opts = CutOptions::default();
                let r = cut(&m, &sets, &opts).expect("cut");
                assert_eq!(r.pieces.len(), k + 1);
                g.bench_function(format!("{label}/planes={k}"), |b| {
                    b.iter(|| black_box(cut(&m, &sets, &opts).expect("cut")))
                });
            }
        }
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
