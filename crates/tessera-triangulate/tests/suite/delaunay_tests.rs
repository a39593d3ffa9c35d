use crate::common::*;
use proptest::prelude::*;
use tessera_triangulate::{
    delaunay, delaunay_with, DelaunayOptions, InsertionOrder, TriangulateError,
};

fn spade_triples(pts: &[[f64; 2]]) -> Vec<[u32; 3]> {
    use spade::{DelaunayTriangulation, Point2, Triangulation as _};
    let v: Vec<Point2<f64>> = pts.iter().map(|p| Point2::new(p[0], p[1])).collect();
    let d = DelaunayTriangulation::<Point2<f64>>::bulk_load(v).unwrap();
    let id: std::collections::HashMap<(u64, u64), u32> = pts
        .iter()
        .enumerate()
        .map(|(i, p)| ((p[0].to_bits(), p[1].to_bits()), i as u32))
        .collect();
    let tris: Vec<[u32; 3]> = d
        .inner_faces()
        .map(|f| {
            let vs = f.vertices();
            let g = |k: usize| {
                let p = vs[k].position();
                id[&(p.x.to_bits(), p.y.to_bits())]
            };
            [g(0), g(1), g(2)]
        })
        .collect();
    sorted_triples(&tris)
}

#[test]
fn random_matches_spade() {
    for (n, seed) in [(10, 1), (100, 2), (1000, 3), (20000, 4)] {
        let pts = random_points(n, seed);
        for order in [
            InsertionOrder::Brio,
            InsertionOrder::Hilbert,
            InsertionOrder::Given,
        ] {
            let t = delaunay_with(
                &pts,
                &DelaunayOptions {
                    order,
                    ..Default::default()
                },
            )
            .unwrap();
            check_delaunay(&t);
            assert_eq!(sorted_triples(&t.triangles), spade_triples(&pts), "n={n}");
        }
    }
}

#[test]
fn cocircular_grid() {
    let mut pts = Vec::new();
    for i in 0..30 {
        for j in 0..30 {
            pts.push([i as f64, j as f64]);
        }
    }
    let t = delaunay(&pts).unwrap();
    check_delaunay(&t);
    assert_eq!(t.triangles.len(), 2 * 29 * 29);
}

#[test]
fn duplicates_are_merged() {
    let mut pts = random_points(200, 7);
    let extra: Vec<[f64; 2]> = pts[..50].to_vec();
    pts.extend(extra);
    let t = delaunay(&pts).unwrap();
    check_delaunay(&t);
    for i in 200..250 {
        assert_eq!(t.merged[i], i as u32 - 200, "lowest index kept");
        assert_eq!(t.merged[i - 200], i as u32 - 200);
        assert!(t.triangles_around(i as u32).is_empty());
    }
}

#[test]
fn collinear_runs_and_extremes() {
    // square with long collinear sides, plus points on the diagonals
    let mut pts = Vec::new();
    let m = 500;
    for i in 0..m {
        let s = i as f64 / m as f64;
        pts.push([s, 0.0]);
        pts.push([1.0, s]);
        pts.push([1.0 - s, 1.0]);
        pts.push([0.0, 1.0 - s]);
        pts.push([s, s]);
    }
    let t = delaunay(&pts).unwrap();
    check_delaunay(&t);
}

#[test]
fn huge_and_tiny_coordinates() {
    for scale in [1e15, 1e-15, 1e50, 1e-50] {
        let pts: Vec<[f64; 2]> = random_points(500, 11)
            .into_iter()
            .map(|p| [p[0] * scale, p[1] * scale])
            .collect();
        let t = delaunay(&pts).unwrap();
        check_delaunay(&t);
    }
    // offset far from the origin: coordinates 1e15 + small
    let pts: Vec<[f64; 2]> = random_points(500, 12)
        .into_iter()
        .map(|p| {
            [
                1e15 + (p[0] * 1000.0).round(),
                -1e15 + (p[1] * 1000.0).round(),
            ]
        })
        .collect();
    let t = delaunay(&pts).unwrap();
    check_delaunay(&t);
    assert!(matches!(
        delaunay(&[[0.0, 0.0], [1e300, 0.0], [0.0, 1.0]]),
        Err(TriangulateError::CoordinateTooLarge { index: 1, .. })
    ));
}

#[test]
fn tolerance_merging() {
    let pts = vec![
        [0.0, 0.0],
        [1.0, 0.0],
        [0.0, 1.0],
        [0.001, 0.0],
        [1.0, 1.0],
        [0.9995, 1.0],
    ];
    let t = delaunay_with(
        &pts,
        &DelaunayOptions {
            tolerance: 0.01,
            ..Default::default()
        },
    )
    .unwrap();
    assert_eq!(t.merged, vec![0, 1, 2, 0, 4, 4]);
    assert_eq!(t.triangles.len(), 2);
    check_delaunay(&t);
    assert!(matches!(
        delaunay_with(
            &pts,
            &DelaunayOptions {
                tolerance: -1.0,
                ..Default::default()
            }
        ),
        Err(TriangulateError::InvalidOption(_))
    ));
}

#[test]
fn recorded_steps() {
    let pts = random_points(100, 5);
    let t = delaunay_with(
        &pts,
        &DelaunayOptions {
            record_steps: true,
            ..Default::default()
        },
    )
    .unwrap();
    let s = t.steps.as_ref().unwrap();
    assert!(s.initial_hull.len() >= 3 && s.initial_hull.len() <= 4);
    assert!(s.full_hull.len() >= s.initial_hull.len());
    assert_eq!(s.preliminary_triangles.len(), s.full_hull.len() - 2);
    assert_eq!(s.full_hull.len() + s.insertion_order.len(), 100);
    let mut hull_edges = t.hull_edges();
    hull_edges.sort();
    let mut h2: Vec<(u32, u32)> = (0..s.full_hull.len())
        .map(|i| (s.full_hull[i], s.full_hull[(i + 1) % s.full_hull.len()]))
        .collect();
    h2.sort();
    assert_eq!(hull_edges, h2);
}

#[test]
fn degenerate_inputs() {
    let line: Vec<[f64; 2]> = (0..100).map(|i| [i as f64, 2.0 * i as f64]).collect();
    assert!(matches!(
        delaunay(&line),
        Err(TriangulateError::Degenerate { .. })
    ));
    assert!(matches!(
        delaunay(&[]),
        Err(TriangulateError::Degenerate { .. })
    ));
    assert!(matches!(
        delaunay(&[[0.0, 0.0], [0.0, f64::INFINITY], [1.0, 0.0]]),
        Err(TriangulateError::NonFinite { index: 1, .. })
    ));
    // collinear plus one point
    let mut l2 = line.clone();
    l2.push([0.0, 1.0]);
    let t = delaunay(&l2).unwrap();
    check_delaunay(&t);
    assert_eq!(t.triangles.len(), 99);
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(48))]
    #[test]
    fn prop_integer_points_delaunay(v in proptest::collection::vec((0i32..20, 0i32..20), 3..120)) {
        let pts: Vec<[f64; 2]> = v.iter().map(|&(x, y)| [x as f64, y as f64]).collect();
        match delaunay(&pts) {
            Ok(t) => check_delaunay(&t),
            Err(TriangulateError::Degenerate { .. }) => {}
            Err(e) => panic!("{e}"),
        }
    }
}
