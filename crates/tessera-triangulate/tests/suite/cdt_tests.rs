use crate::common::*;
use proptest::prelude::*;
use tessera_triangulate::{triangulate_loops, Cdt, TriangulateError};

/// Checks the loop triangulation invariants and returns the triangles.
/// The region's area is |first loop| - sum |holes| (all other loops are holes).
fn check_loops(pts: &[[f64; 2]], loops: &[Vec<u32>], holes: usize) -> Vec<[u32; 3]> {
    let tris = triangulate_loops(pts, loops).unwrap();
    all_ccw(pts, &tris);
    check_edges(&tris, loops);
    let mut verts: Vec<u32> = loops.iter().flatten().copied().collect();
    verts.sort();
    verts.dedup();
    assert_eq!(tris.len(), verts.len() + 2 * holes - 2, "V + 2H - 2");
    let area: f64 = tris.iter().map(|t| area2(pts, t) / 2.0).sum();
    let expect: f64 = loop_area(pts, &loops[0]).abs()
        - loops[1..]
            .iter()
            .map(|l| loop_area(pts, l).abs())
            .sum::<f64>();
    assert!(
        (area - expect).abs() <= 1e-9 * expect.max(1.0),
        "area {area} vs {expect}"
    );
    tris
}

fn square(pts: &mut Vec<[f64; 2]>, x0: f64, y0: f64, s: f64, ccw: bool) -> Vec<u32> {
    let b = pts.len() as u32;
    pts.extend([[x0, y0], [x0 + s, y0], [x0 + s, y0 + s], [x0, y0 + s]]);
    if ccw {
        vec![b, b + 1, b + 2, b + 3]
    } else {
        vec![b + 3, b + 2, b + 1, b]
    }
}

#[test]
fn square_with_holes() {
    let mut pts = Vec::new();
    let outer = square(&mut pts, 0.0, 0.0, 10.0, true);
    let h1 = square(&mut pts, 1.0, 1.0, 2.0, false);
    let h2 = square(&mut pts, 5.0, 5.0, 3.0, false);
    let h3 = square(&mut pts, 1.0, 6.0, 2.0, true); // orientation must not matter
    check_loops(&pts, &[outer, h1, h2, h3], 3);
}

#[test]
fn nested_islands() {
    // squares nested 5 deep: outer, hole, island, hole, island
    let mut pts = Vec::new();
    let mut loops = Vec::new();
    for d in 0..5 {
        let o = d as f64;
        loops.push(square(&mut pts, o, o, 10.0 - 2.0 * o, d % 2 == 0));
    }
    // area = 100 - 64 + 36 - 16 + 4 = 60; parity: depth 0 and 2 and 4 inside
    let tris = triangulate_loops(&pts, &loops).unwrap();
    all_ccw(&pts, &tris);
    check_edges(&tris, &loops);
    let area: f64 = tris.iter().map(|t| area2(&pts, t) / 2.0).sum();
    assert!((area - 60.0).abs() < 1e-9);
    // 20 vertices; three annuli (8 each) + the innermost square (2)
    assert_eq!(tris.len(), 8 + 8 + 2);
}

#[test]
fn loops_touching_at_a_vertex() {
    // two triangles sharing vertex 0, and a figure-8 loop
    let pts = vec![
        [0.0, 0.0],
        [2.0, -1.0],
        [2.0, 1.0],
        [-2.0, 1.0],
        [-2.0, -1.0],
    ];
    let tris = triangulate_loops(&pts, &[vec![0, 1, 2], vec![0, 3, 4]]).unwrap();
    assert_eq!(tris.len(), 2);
    all_ccw(&pts, &tris);
    let fig8 = triangulate_loops(&pts, &[vec![0, 1, 2, 0, 3, 4]]).unwrap();
    assert_eq!(sorted_triples(&fig8), sorted_triples(&tris));
    // hole touching the outer loop at a vertex
    let pts = vec![
        [0.0, 0.0],
        [4.0, 0.0],
        [4.0, 4.0],
        [0.0, 4.0],
        [2.0, 1.0],
        [1.0, 2.0],
    ];
    let t = triangulate_loops(&pts, &[vec![0, 1, 2, 3], vec![0, 5, 4]]).unwrap();
    all_ccw(&pts, &t);
    let area: f64 = t.iter().map(|x| area2(&pts, x) / 2.0).sum();
    assert!((area - (16.0 - 1.5)).abs() < 1e-12);
}

#[test]
fn shared_edge_between_two_outer_loops() {
    let pts = vec![
        [0.0, 0.0],
        [1.0, 0.0],
        [2.0, 0.0],
        [2.0, 1.0],
        [1.0, 1.0],
        [0.0, 1.0],
    ];
    let t = triangulate_loops(&pts, &[vec![0, 1, 4, 5], vec![1, 2, 3, 4]]).unwrap();
    check_edges(&t, &[vec![0, 1, 4, 5], vec![1, 2, 3, 4]]);
    assert_eq!(t.len(), 4);
}

#[test]
fn long_collinear_boundary() {
    let m = 2000;
    let mut pts = Vec::new();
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
    let lp: Vec<u32> = (0..pts.len() as u32).collect();
    check_loops(&pts, &[lp], 0);
}

#[test]
fn comb_and_spiral() {
    // comb: teeth pointing up
    let teeth = 50;
    let mut pts = vec![];
    for i in 0..teeth {
        let x = i as f64 * 2.0;
        pts.push([x, 0.5]);
        pts.push([x, 10.0]);
        pts.push([x + 1.0, 10.0]);
        pts.push([x + 1.0, 0.5]);
    }
    pts.push([teeth as f64 * 2.0 - 1.0, 0.0]);
    pts.push([0.0, 0.0]);
    let lp: Vec<u32> = (0..pts.len() as u32).rev().collect(); // clockwise on purpose
    check_loops(&pts, &[lp], 0);
    // spiral strip
    let turns = 6.0;
    let n = 400;
    let mut sp = Vec::new();
    for i in 0..n {
        let a = i as f64 / n as f64 * turns * std::f64::consts::TAU;
        let r = 1.0 + a;
        sp.push([r * a.cos(), r * a.sin()]);
    }
    for i in (0..n).rev() {
        let a = i as f64 / n as f64 * turns * std::f64::consts::TAU;
        let r = 1.0 + a + 2.0;
        sp.push([r * a.cos(), r * a.sin()]);
    }
    let lp: Vec<u32> = (0..sp.len() as u32).collect();
    check_loops(&sp, &[lp], 0);
}

#[test]
fn annulus_circles() {
    let n = 3000;
    let mut pts = Vec::new();
    for i in 0..n {
        let a = i as f64 / n as f64 * std::f64::consts::TAU;
        pts.push([a.cos(), a.sin()]);
    }
    for i in 0..n {
        let a = -(i as f64) / n as f64 * std::f64::consts::TAU;
        pts.push([0.5 * a.cos(), 0.5 * a.sin()]);
    }
    let outer: Vec<u32> = (0..n as u32).collect();
    let inner: Vec<u32> = (n as u32..2 * n as u32).collect();
    check_loops(&pts, &[outer, inner], 1);
}

#[test]
fn errors() {
    let pts = vec![
        [0.0, 0.0],
        [2.0, 0.0],
        [2.0, 2.0],
        [0.0, 2.0],
        [1.0, 0.0],
        [2.0, 0.0],
    ];
    // bow-tie: 0-2 crosses 1-3
    let e = triangulate_loops(&pts, &[vec![0, 1, 3, 2]]).unwrap_err();
    assert!(
        matches!(e, TriangulateError::ConstraintsCross { .. }),
        "{e}"
    );
    // edge 0-1 passes through 4
    let e = triangulate_loops(&pts, &[vec![0, 1, 2, 3], vec![4, 2, 3]]).unwrap_err();
    assert_eq!(
        e,
        TriangulateError::ConstraintThroughPoint {
            seg: (0, 1),
            point: 4
        }
    );
    // duplicate coordinates under two indices
    let e = triangulate_loops(&pts, &[vec![0, 1, 2, 3], vec![5, 2, 3]]).unwrap_err();
    assert_eq!(e, TriangulateError::DuplicatePoint { a: 1, b: 5 });
    assert_eq!(
        triangulate_loops(&pts, &[vec![0, 1, 9]]).unwrap_err(),
        TriangulateError::IndexOutOfRange { index: 9, len: 6 }
    );
    assert!(matches!(
        triangulate_loops(&pts, &[vec![0, 1]]).unwrap_err(),
        TriangulateError::InvalidLoop { .. }
    ));
    let mut bad = pts.clone();
    bad[3] = [f64::NAN, 0.0];
    assert!(matches!(
        triangulate_loops(&bad, &[vec![0, 1, 2, 3]]).unwrap_err(),
        TriangulateError::NonFinite { index: 3, .. }
    ));
    // unreferenced NaN is ignored
    bad[3] = [0.0, 2.0];
    bad[5] = [f64::NAN, 1.0];
    assert_eq!(
        triangulate_loops(&bad, &[vec![0, 1, 2, 3]]).unwrap().len(),
        2
    );
}

#[test]
fn cdt_builder_general() {
    let pts = random_points(500, 9);
    let mut cdt = Cdt::new(&pts);
    // non-crossing constraints: a star of segments from point 0... use a fan to a few points
    // sorted by angle around the point 0 is not guaranteed non-crossing with others, so use
    // chords of a convex polygon built from the hull: just a few segments from point 0.
    for j in [10u32, 20, 30, 40] {
        cdt.add_constraint(0, j);
    }
    match cdt.build() {
        Ok(t) => {
            for j in [10u32, 20, 30, 40] {
                assert!(t.has_edge(0, j));
            }
            all_ccw(&t.triangulation.points, &t.triangulation.triangles);
        }
        Err(TriangulateError::ConstraintThroughPoint { .. }) => {}
        Err(e) => panic!("{e}"),
    }
}

/// Random star polygon around the origin: jittered evenly spaced angles (gaps below 1.8·2π/n)
/// and random radii in [r0, r1]. For n >= 8 every chord stays farther than 0.76·r0 from the
/// origin, so a star hole with r1 <= 1.5 inside an outer star with r0 = 2 never crosses it.
fn star(
    n: usize,
    seed: u64,
    r0: f64,
    r1: f64,
    reverse: bool,
    base: u32,
) -> (Vec<[f64; 2]>, Vec<u32>) {
    let mut r = Rng(seed | 1);
    let angs: Vec<f64> = (0..n)
        .map(|i| (i as f64 + 0.8 * r.f64()) / n as f64 * std::f64::consts::TAU)
        .collect();
    let pts: Vec<[f64; 2]> = angs
        .iter()
        .map(|&a| {
            let rad = r0 + (r1 - r0) * r.f64();
            [rad * a.cos(), rad * a.sin()]
        })
        .collect();
    let mut lp: Vec<u32> = (base..base + pts.len() as u32).collect();
    if reverse {
        lp.reverse();
    }
    (pts, lp)
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(40))]
    #[test]
    fn prop_star_polygons(n in 8usize..200, seed in 1u64..1_000_000, hole in any::<bool>()) {
        let (mut pts, outer) = star(n, seed, 2.0, 4.0, false, 0);
        let mut loops = vec![outer];
        if hole {
            let (hp, hl) = star(n / 2 + 8, seed ^ 0xABCD, 0.5, 1.5, true, pts.len() as u32);
            pts.extend(hp);
            loops.push(hl);
        }
        match triangulate_loops(&pts, &loops) {
            Ok(_) => { check_loops(&pts, &loops, usize::from(hole)); }
            // a random star may have an edge exactly through a vertex or be degenerate
            Err(TriangulateError::ConstraintThroughPoint { .. }) => {}
            Err(e) => panic!("{e}"),
        }
    }
}

#[test]
fn placement_does_not_matter() {
    // the nested squares and a comb, mirrored, rotated by 90 degrees and translated far away
    let mut pts = Vec::new();
    let mut loops = Vec::new();
    for d in 0..4 {
        let o = d as f64;
        loops.push(square(&mut pts, o, o, 10.0 - 2.0 * o, d % 2 == 0));
    }
    let base = triangulate_loops(&pts, &loops).unwrap().len();
    let maps: [fn([f64; 2]) -> [f64; 2]; 3] = [
        |p| [-p[0], p[1]],
        |p| [-p[1], p[0]],
        |p| [p[0] + 1e9, p[1] - 3e9],
    ];
    for m in maps {
        let q: Vec<[f64; 2]> = pts.iter().map(|&p| m(p)).collect();
        let t = triangulate_loops(&q, &loops).unwrap();
        all_ccw(&q, &t);
        check_edges(&t, &loops);
        assert_eq!(t.len(), base);
    }
}
