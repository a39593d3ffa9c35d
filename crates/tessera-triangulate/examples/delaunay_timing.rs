//! Quick wall-clock timing of the benchmark shapes (the criterion bench is the reference):
//! `cargo run --release -p tessera-triangulate --example delaunay_timing [n]`.

use std::time::Instant;

fn main() {
    let n: usize = std::env::args()
        .nth(1)
        .and_then(|s| s.parse().ok())
        .unwrap_or(100_000);
    let pts = tessera_triangulate::points_io::random_points(10 * n, 7, 1.0, 1.0);
    let t0 = Instant::now();
    let t = tessera_triangulate::delaunay(&pts).map(|t| t.triangles.len());
    println!("delaunay {} random: {:?} in {:?}", 10 * n, t, t0.elapsed());
    {
        let order = tessera_triangulate::InsertionOrder::Hilbert;
        let t0 = Instant::now();
        let o = tessera_triangulate::DelaunayOptions {
            order,
            ..Default::default()
        };
        let t = tessera_triangulate::delaunay_with(&pts, &o).map(|t| t.triangles.len());
        println!("  order {order:?}: {:?} in {:?}", t, t0.elapsed());
    }
    {
        use spade::Triangulation as _;
        let t0 = Instant::now();
        let v: Vec<spade::Point2<f64>> =
            pts.iter().map(|p| spade::Point2::new(p[0], p[1])).collect();
        let d = spade::DelaunayTriangulation::<spade::Point2<f64>>::bulk_load(v).unwrap();
        println!("  spade: {} in {:?}", d.num_inner_faces(), t0.elapsed());
    }
    let mut ann = Vec::new();
    for i in 0..n {
        let a = i as f64 / n as f64 * std::f64::consts::TAU;
        ann.push([a.cos(), a.sin()]);
    }
    for i in 0..n {
        let a = -(i as f64) / n as f64 * std::f64::consts::TAU;
        ann.push([0.5 * a.cos(), 0.5 * a.sin()]);
    }
    let loops = vec![
        (0..n as u32).collect(),
        (n as u32..2 * n as u32).collect::<Vec<u32>>(),
    ];
    let t0 = Instant::now();
    let r = tessera_triangulate::triangulate_loops(&ann, &loops).map(|t| t.len());
    println!("annulus {n}+{n}: {:?} in {:?}", r, t0.elapsed());
    spade_cdt(&ann, &loops);
    cdt_orders(&ann, &loops);
    let m = n / 4;
    let mut sq = Vec::new();
    for side in 0..4 {
        for i in 0..m {
            let s = i as f64 / m as f64;
            sq.push(match side {
                0 => [s, 0.0],
                1 => [1.0, s],
                2 => [1.0 - s, 1.0],
                _ => [0.0, 1.0 - s],
            });
        }
    }
    let lp = vec![(0..sq.len() as u32).collect::<Vec<u32>>()];
    let t0 = Instant::now();
    let r = tessera_triangulate::triangulate_loops(&sq, &lp).map(|t| t.len());
    println!(
        "collinear square {}: {:?} in {:?}",
        sq.len(),
        r,
        t0.elapsed()
    );
    spade_cdt(&sq, &lp);
    cdt_orders(&sq, &lp);
}

fn cdt_orders(pts: &[[f64; 2]], loops: &[Vec<u32>]) {
    use tessera_triangulate::InsertionOrder as O;
    // Hilbert and Given orders are quadratic-like on these shapes; only BRIO is timed.
    {
        let o = O::Brio;
        let t0 = Instant::now();
        let mut c = tessera_triangulate::Cdt::new(pts);
        for l in loops {
            c.add_loop(l);
        }
        c.order(o);
        let r = c.build().map(|t| t.inside_triangles().len());
        println!("  Cdt {o:?}: {:?} in {:?}", r, t0.elapsed());
    }
}

fn spade_cdt(pts: &[[f64; 2]], loops: &[Vec<u32>]) {
    use spade::Triangulation as _;
    let t0 = Instant::now();
    let v: Vec<spade::Point2<f64>> = pts.iter().map(|p| spade::Point2::new(p[0], p[1])).collect();
    let mut edges = Vec::new();
    for l in loops {
        for i in 0..l.len() {
            edges.push([l[i] as usize, l[(i + 1) % l.len()] as usize]);
        }
    }
    let c = spade::ConstrainedDelaunayTriangulation::<spade::Point2<f64>>::bulk_load_cdt(v, edges);
    println!(
        "  spade cdt: {:?} in {:?}",
        c.map(|c| c.num_inner_faces()),
        t0.elapsed()
    );
}
