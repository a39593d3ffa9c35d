//! Benchmarks: ours vs spade vs delaunator on 1M uniform random points ("delaunay_1m"), and
//! the CDT of cap-shaped loops vs spade's bulk-loaded CDT ("cdt_caps").

use criterion::{black_box, criterion_group, criterion_main, Criterion};
use spade::{ConstrainedDelaunayTriangulation, DelaunayTriangulation, Point2, Triangulation as _};

fn random_points(n: usize, mut s: u64) -> Vec<[f64; 2]> {
    let mut f = move || {
        s ^= s >> 12;
        s ^= s << 25;
        s ^= s >> 27;
        (s.wrapping_mul(0x2545_F491_4F6C_DD1D) >> 11) as f64 / (1u64 << 53) as f64
    };
    (0..n).map(|_| [f(), f()]).collect()
}

/// Outer circle of `n` vertices around a circular hole of `n` vertices.
fn annulus(n: usize) -> (Vec<[f64; 2]>, Vec<Vec<u32>>) {
    let mut pts = Vec::with_capacity(2 * n);
    for i in 0..n {
        let a = i as f64 / n as f64 * std::f64::consts::TAU;
        pts.push([a.cos(), a.sin()]);
    }
    for i in 0..n {
        let a = -(i as f64) / n as f64 * std::f64::consts::TAU;
        pts.push([0.5 * a.cos(), 0.5 * a.sin()]);
    }
    let outer = (0..n as u32).collect();
    let inner = (n as u32..2 * n as u32).collect();
    (pts, vec![outer, inner])
}

/// A unit square whose boundary has `n` points (collinear runs on each side).
fn collinear_square(n: usize) -> (Vec<[f64; 2]>, Vec<Vec<u32>>) {
    let m = n / 4;
    let mut pts = Vec::with_capacity(4 * m);
    for side in 0..4 {
        for i in 0..m {
            let s = i as f64 / m as f64;
            pts.push(match side {
                0 => [s, 0.0],
                1 => [1.0, s],
                2 => [1.0 - s, 1.0],
                _ => [0.0, 1.0 - s],
            });
        }
    }
    let lp = (0..pts.len() as u32).collect();
    (pts, vec![lp])
}

fn spade_cdt(pts: &[[f64; 2]], loops: &[Vec<u32>]) -> usize {
    let v: Vec<Point2<f64>> = pts.iter().map(|p| Point2::new(p[0], p[1])).collect();
    let mut edges = Vec::new();
    for l in loops {
        for i in 0..l.len() {
            edges.push([l[i] as usize, l[(i + 1) % l.len()] as usize]);
        }
    }
    let c = ConstrainedDelaunayTriangulation::<Point2<f64>>::bulk_load_cdt(v, edges).unwrap();
    c.num_inner_faces()
}

fn delaunay_1m(c: &mut Criterion) {
    let pts = random_points(1_000_000, 0x1234_5678);
    let mut g = c.benchmark_group("delaunay_1m");
    g.sample_size(10);
    g.bench_function("tessera", |b| {
        b.iter(|| tessera_triangulate::delaunay(black_box(&pts)).map(|t| t.triangles.len()))
    });
    g.bench_function("spade", |b| {
        b.iter(|| {
            let v: Vec<Point2<f64>> = pts.iter().map(|p| Point2::new(p[0], p[1])).collect();
            DelaunayTriangulation::<Point2<f64>>::bulk_load(v).map(|d| d.num_inner_faces())
        })
    });
    g.bench_function("delaunator", |b| {
        b.iter(|| {
            let v: Vec<delaunator::Point> = pts
                .iter()
                .map(|p| delaunator::Point { x: p[0], y: p[1] })
                .collect();
            delaunator::triangulate(&v).triangles.len()
        })
    });
    g.finish();
}

fn cdt_caps(c: &mut Criterion) {
    let mut g = c.benchmark_group("cdt_caps");
    g.sample_size(10);
    let cases = [
        ("annulus_100k_100k", annulus(100_000)),
        ("square_100k_collinear", collinear_square(100_000)),
    ];
    for (name, (pts, loops)) in &cases {
        g.bench_function(format!("tessera/{name}"), |b| {
            b.iter(|| {
                tessera_triangulate::triangulate_loops(black_box(pts), loops).map(|t| t.len())
            })
        });
        g.bench_function(format!("spade/{name}"), |b| {
            b.iter(|| spade_cdt(black_box(pts), loops))
        });
    }
    g.finish();
}

criterion_group!(benches, delaunay_1m, cdt_caps);
criterion_main!(benches);
