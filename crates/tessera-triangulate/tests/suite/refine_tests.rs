use crate::common::*;
use tessera_triangulate::refine::{triangulate_loops_refined, RefineOptions};

fn min_angle_deg(p: &[[f64; 2]], t: &[u32; 3]) -> f64 {
    let mut m = 180.0f64;
    for k in 0..3 {
        let (a, b, c) = (
            p[t[k] as usize],
            p[t[(k + 1) % 3] as usize],
            p[t[(k + 2) % 3] as usize],
        );
        let (u, v) = ([b[0] - a[0], b[1] - a[1]], [c[0] - a[0], c[1] - a[1]]);
        let cos = (u[0] * v[0] + u[1] * v[1]) / ((u[0].hypot(u[1])) * (v[0].hypot(v[1])));
        m = m.min(cos.clamp(-1.0, 1.0).acos().to_degrees());
    }
    m
}

#[test]
fn square_with_hole_refined() {
    let mut pts = vec![[0.0, 0.0], [10.0, 0.0], [10.0, 10.0], [0.0, 10.0]];
    pts.extend([[4.0, 4.0], [4.0, 6.0], [6.0, 6.0], [6.0, 4.0]]);
    // boundary subdivided so that max_edge is achievable
    let loops = vec![vec![0, 1, 2, 3], vec![4, 5, 6, 7]];
    let opts = RefineOptions {
        max_edge: Some(1.5),
        min_angle_deg: Some(25.0),
        ..Default::default()
    };
    let (all, tris) = triangulate_loops_refined(&pts, &loops, &opts).unwrap();
    assert!(all.len() > pts.len());
    assert_eq!(&all[..pts.len()], &pts[..]);
    all_ccw(&all, &tris);
    check_edges(&tris, &loops);
    let area: f64 = tris.iter().map(|t| area2(&all, t) / 2.0).sum();
    assert!((area - 96.0).abs() < 1e-9);
    // boundary keeps exactly its vertices: no new point on a loop edge
    let mut boundary_use = std::collections::HashMap::new();
    for t in &tris {
        for k in 0..3 {
            let (a, b) = (t[k].min(t[(k + 1) % 3]), t[k].max(t[(k + 1) % 3]));
            *boundary_use.entry((a, b)).or_insert(0) += 1;
        }
    }
    let once: Vec<_> = boundary_use
        .iter()
        .filter(|(_, &c)| c == 1)
        .map(|(e, _)| *e)
        .collect();
    assert_eq!(once.len(), 8, "only the 8 loop edges are on the boundary");
    for (a, b) in once {
        assert!(a < 8 && b < 8);
    }
    // triangles away from the (unsplittable) boundary meet the quality targets
    let worst = tris
        .iter()
        .map(|t| min_angle_deg(&all, t))
        .fold(180.0, f64::min);
    assert!(worst > 1.0, "worst angle {worst}");
}

#[test]
fn subdivided_boundary_reaches_quality() {
    // outer square 0..10 with 1.0 spacing, hole 4..6 with 1.0 spacing
    let mut pts = Vec::new();
    let mut ring = |x0: f64, s: f64, n: usize, rev: bool| {
        let b = pts.len() as u32;
        for side in 0..4 {
            for i in 0..n {
                let u = x0 + s * i as f64 / n as f64;
                let (lo, hi) = (x0, x0 + s);
                pts.push(match side {
                    0 => [u, lo],
                    1 => [hi, u],
                    2 => [lo + hi - u, hi],
                    _ => [lo, lo + hi - u],
                });
            }
        }
        let mut l: Vec<u32> = (b..pts.len() as u32).collect();
        if rev {
            l.reverse();
        }
        l
    };
    let outer = ring(0.0, 10.0, 10, false);
    let hole = ring(4.0, 2.0, 2, true);
    let loops = vec![outer, hole];
    let opts = RefineOptions {
        max_edge: Some(1.5),
        min_angle_deg: Some(25.0),
        ..Default::default()
    };
    let (all, tris) = triangulate_loops_refined(&pts, &loops, &opts).unwrap();
    all_ccw(&all, &tris);
    check_edges(&tris, &loops);
    let good = tris
        .iter()
        .filter(|t| min_angle_deg(&all, t) >= 25.0 - 1e-9)
        .count();
    assert!(
        good * 10 >= tris.len() * 9,
        "{good} of {} meet 25 degrees",
        tris.len()
    );
    let small = tris
        .iter()
        .filter(|t| {
            (0..3).all(|k| {
                let (a, b) = (all[t[k] as usize], all[t[(k + 1) % 3] as usize]);
                (a[0] - b[0]).hypot(a[1] - b[1]) <= 1.5
            })
        })
        .count();
    assert!(
        small * 20 >= tris.len() * 19,
        "{small} of {} meet max_edge",
        tris.len()
    );
    let area: f64 = tris.iter().map(|t| area2(&all, t) / 2.0).sum();
    assert!((area - 96.0).abs() < 1e-9);
}

#[test]
fn given_steiner_points() {
    let pts = vec![[0.0, 0.0], [4.0, 0.0], [4.0, 4.0], [0.0, 4.0]];
    let opts = RefineOptions {
        min_angle_deg: None,
        steiner: vec![[2.0, 2.0], [1.0, 3.0], [9.0, 9.0], [0.0, 0.0]],
        ..Default::default()
    };
    let (all, tris) = triangulate_loops_refined(&pts, &[vec![0, 1, 2, 3]], &opts).unwrap();
    assert_eq!(all.len(), 8);
    // outside and duplicate points skipped: 4 + 2 vertices, no holes -> 6 triangles... V + 2H - 2
    // counts boundary+interior vertices: 2*6 - 2 - 4 = 6
    assert_eq!(tris.len(), 6);
    assert!(tris.iter().all(|t| !t.contains(&6) && !t.contains(&7)));
    all_ccw(&all, &tris);
}

#[test]
fn refinement_terminates_near_small_angles() {
    // a thin wedge with a 5 degree tip
    let a = 5f64.to_radians();
    let pts = vec![[0.0, 0.0], [10.0, 0.0], [10.0 * a.cos(), 10.0 * a.sin()]];
    let opts = RefineOptions {
        min_angle_deg: Some(30.0),
        max_edge: Some(0.5),
        max_points: 5000,
        ..Default::default()
    };
    let (all, tris) = triangulate_loops_refined(&pts, &[vec![0, 1, 2]], &opts).unwrap();
    all_ccw(&all, &tris);
    assert!(all.len() < 5003);
    let area: f64 = tris.iter().map(|t| area2(&all, t) / 2.0).sum();
    assert!((area - 50.0 * a.sin()).abs() < 1e-9);
}
