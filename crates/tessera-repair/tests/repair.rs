//! Repair end to end: the defects real downloads have, each repaired by the default options
//! into a closed, oriented, outward solid, and property tests that punch random holes into
//! the demo solids.

use proptest::prelude::*;
use tessera_mesh::topology::{TopologyReport, WrittenCheck};
use tessera_mesh::{demo, Mesh};
use tessera_repair::{repair, try_repair, RepairError, RepairOptions};

fn solid(m: &Mesh) -> TopologyReport {
    let r = TopologyReport::of(m);
    assert!(r.solid, "not a solid: {} ({r:?})", r.defects());
    assert_eq!(r.nonmanifold_vertices, 0);
    r
}

/// The mesh as triangle soup (every triangle its own three vertices), as STL stores it.
fn soup(m: &Mesh) -> Mesh {
    let mut s = Mesh::default();
    for t in 0..m.triangles.len() {
        let b = s.positions.len() as u32;
        s.positions.extend(m.corners(t));
        s.triangles.push([b, b + 1, b + 2]);
    }
    s
}

#[test]
fn cube_with_a_missing_face() {
    let mut m = demo::cube(10.0);
    let top: Vec<usize> = (0..12)
        .filter(|&t| !m.corners(t).iter().all(|p| p[2] == 10.0))
        .collect();
    m = soup(&m.submesh(&top));
    let r = repair(&mut m, &RepairOptions::default());
    assert_eq!(r.holes_filled, 1, "{:?}", r.lines());
    assert!(r.remaining.is_empty());
    solid(&m);
    assert!((m.volume() - 1000.0).abs() < 1e-9);
}

#[test]
fn two_cubes_sharing_an_edge_become_two_closed_sheets() {
    let mut m = demo::cube(10.0);
    let mut b = demo::cube(10.0);
    b.translate([10.0, 10.0, 0.0]);
    m.append(&b);
    let mut m = soup(&m);
    let r = repair(&mut m, &RepairOptions::default());
    assert_eq!(r.nonmanifold_edges_split, 1, "{:?}", r.lines());
    let t = solid(&m);
    assert_eq!(t.shells, 2);
    assert!((m.volume() - 2000.0).abs() < 1e-9);
    // as a file the two cubes still touch along the edge: the written check sees it
    assert!(!WrittenCheck::of(&m).closed);
}

#[test]
fn two_cubes_sharing_a_vertex() {
    let mut m = demo::cube(10.0);
    let mut b = demo::cube(10.0);
    b.translate([10.0, 10.0, 10.0]);
    m.append(&b);
    let mut m = soup(&m);
    let r = repair(&mut m, &RepairOptions::default());
    assert_eq!(r.vertices_split, 1, "{:?}", r.lines());
    assert_eq!(solid(&m).shells, 2);
}

#[test]
fn a_cracked_mesh_is_closed_by_a_tolerance_weld_and_the_tolerance_reported() {
    // a sphere whose upper half's vertices are all moved by 1e-7 of its size: an exact
    // weld leaves a crack around the equator
    let s = demo::sphere(10.0, 48);
    let mut m = soup(&s);
    for t in 0..m.triangles.len() {
        if m.corners(t).iter().map(|p| p[2]).sum::<f64>() > 30.0 {
            for k in 0..3 {
                let v = m.triangles[t][k] as usize;
                m.positions[v][0] += 2e-6;
            }
        }
    }
    let r = repair(&mut m, &RepairOptions::default());
    let tol = r.crack_tolerance.expect("a crack weld");
    assert!(tol > 2e-6 && tol < 1e-3, "{tol}");
    assert!(
        r.crack_vertices_welded > 0 && r.holes_filled == 0,
        "{:?}",
        r.lines()
    );
    assert!(r.lines().iter().any(|l| l.contains("within")));
    solid(&m);
    assert!((m.volume() - s.volume()).abs() < 1e-6 * s.volume());
}

#[test]
fn an_inverted_shell_is_turned_outward() {
    let mut m = demo::torus(20.0, 5.0, 32);
    let v = m.volume();
    m.flip();
    let mut m = soup(&m);
    let r = repair(&mut m, &RepairOptions::default());
    assert_eq!(r.shells_flipped, 1);
    solid(&m);
    assert!((m.volume() - v).abs() < 1e-9 * v);
}

#[test]
fn strict_refuses_and_names_the_defects() {
    let mut m = demo::cube(10.0);
    m.triangles.pop();
    let strict = RepairOptions {
        strict: true,
        ..Default::default()
    };
    let before = m.clone();
    match try_repair(&mut m, &strict) {
        Err(RepairError::Strict { defects }) => assert!(defects.contains("boundary"), "{defects}"),
        other => panic!("{other:?}"),
    }
    assert_eq!(m, before, "strict repairs nothing");
}

#[test]
fn limits_keep_working() {
    // `fill_holes = N` still bounds the holes filled; 0 fills none
    let mut m = demo::sphere(10.0, 64);
    let keep: Vec<usize> = (0..m.triangles.len())
        .filter(|&t| !m.corners(t).iter().all(|p| p[2] > 18.0))
        .collect();
    m = m.submesh(&keep);
    for (limit, filled) in [(Some(0), 0), (Some(8), 0), (None, 1)] {
        let mut c = m.clone();
        let r = repair(
            &mut c,
            &RepairOptions {
                fill_holes: limit,
                ..Default::default()
            },
        );
        assert_eq!(r.holes_filled, filled, "{limit:?}");
    }
}

#[test]
fn a_clean_mesh_is_reported_unchanged() {
    let mut m = demo::build("vase").unwrap();
    let before = m.clone();
    let r = repair(&mut m, &RepairOptions::default());
    assert!(r.lines().is_empty(), "{:?}", r.lines());
    assert!(r.remaining.is_empty());
    // the same surface (vertices may be renumbered in first-use order)
    assert_eq!(m.triangles.len(), before.triangles.len());
    assert_eq!(m.volume(), before.volume());
}

/// Removes the triangles within `radius` of `centre` (a random hole), as soup.
fn punch(m: &Mesh, centre: [f64; 3], radius: f64) -> Mesh {
    let keep: Vec<usize> = (0..m.triangles.len())
        .filter(|&t| {
            let c = m.corners(t);
            let g = [0, 1, 2].map(|i| (c[0][i] + c[1][i] + c[2][i]) / 3.0);
            let d2: f64 = (0..3).map(|i| (g[i] - centre[i]).powi(2)).sum();
            d2 > radius * radius
        })
        .collect();
    soup(&m.submesh(&keep))
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(48))]

    /// Random holes (one to three, anywhere on the surface, small to large) punched into
    /// demo solids: after the default repair the mesh is a closed, oriented, outward solid
    /// whose volume is close to the original's.
    #[test]
    fn punched_demo_solids_come_back_solid(
        model in 0usize..3,
        holes in proptest::collection::vec((0usize..100_000, 0.05f64..0.25), 1..4),
    ) {
        let m = match model {
            0 => demo::sphere(10.0, 40),
            1 => demo::torus(20.0, 6.0, 40),
            _ => demo::cube_grid(20.0, 6),
        };
        let v0 = m.volume();
        let size = m.bbox().diagonal();
        let mut cur = m.clone();
        for &(v, r) in &holes {
            let p = m.positions[v % m.positions.len()];
            cur = punch(&cur, p, r * size * 0.5);
        }
        prop_assume!(!cur.triangles.is_empty());
        // a hole smaller than the triangles removes nothing
        prop_assume!(cur.triangles.len() < m.triangles.len());
        let rep = repair(&mut cur, &RepairOptions::default());
        let t = TopologyReport::of(&cur);
        prop_assert!(t.solid, "{} / {:?}", t.defects(), rep.lines());
        prop_assert_eq!(t.nonmanifold_vertices, 0);
        prop_assert!(rep.holes_filled >= 1);
        let v = cur.volume();
        prop_assert!(v > 0.0);
        // the fills are membranes across the holes: close to the original, never larger
        // than what a hole can remove
        prop_assert!((v - v0).abs() < 0.6 * v0, "volume {} vs {}", v, v0);
    }
}

#[test]
fn triangle_soup_is_not_closed_into_zero_thickness_shells() {
    // loose triangles far apart: nothing to fill, each removed and counted
    let mut m = Mesh::default();
    for i in 0..10 {
        let x = 10.0 * i as f64;
        let b = m.positions.len() as u32;
        m.positions
            .extend([[x, 0.0, 0.0], [x + 1.0, 0.0, 0.0], [x, 1.0, 0.0]]);
        m.triangles.push([b, b + 1, b + 2]);
    }
    let r = repair(&mut m, &RepairOptions::default());
    assert_eq!((r.loose_triangles_removed, r.holes_filled), (10, 0));
    assert!(r.remaining.contains("no triangles"), "{}", r.remaining);
}

/// A hole whose loop has no simple projection (a strip around 270° of a sphere's equator):
/// the CDT cannot fill it, so a fallback does. The fallback fill is checked not to cross
/// itself and refined to its neighbours' size without moving its surface: the refined and
/// the unrefined fills enclose the same volume, and no interior edge of the refined one is
/// longer than the loop's mean edge.
#[test]
fn a_fallback_fill_is_checked_and_refined() {
    let s = demo::sphere(10.0, 48);
    let keep: Vec<usize> = (0..s.triangles.len())
        .filter(|&t| {
            let c = s.corners(t);
            let g = [0, 1, 2].map(|i| (c[0][i] + c[1][i] + c[2][i]) / 3.0);
            !((g[2] - 10.0).abs() < 2.0 && g[1].atan2(g[0]).abs() < 0.75 * std::f64::consts::PI)
        })
        .collect();
    let holed = s.submesh(&keep);
    let mut coarse = holed.clone();
    let plain = tessera_repair::holes::fill_holes(&mut coarse, None, false);
    let mut fine = holed.clone();
    let f = tessera_repair::holes::fill_holes(&mut fine, None, true);
    assert_eq!((f.filled, f.by_cdt, f.left_open), (1, 0, 0), "{f:?}");
    assert_eq!(f.by_min_area + f.by_front, 1);
    assert_eq!(f.crossing_fills, 0, "{f:?}");
    assert!(
        f.vertices > 0 && f.triangles > plain.triangles,
        "{f:?} vs {plain:?}"
    );
    for m in [&coarse, &fine] {
        let t = TopologyReport::of(m);
        assert!(t.closed && t.oriented, "{}", t.defects());
    }
    assert!(
        (fine.volume() - coarse.volume()).abs() < 1e-9 * coarse.volume(),
        "{} vs {}",
        fine.volume(),
        coarse.volume()
    );
    // the fill's own triangles (appended) do not cross each other
    let fill: Vec<[u32; 3]> = fine.triangles[holed.triangles.len()..].to_vec();
    assert!(!tessera_repair::fold::crosses_itself(
        &fine.positions,
        &fill
    ));
    // interior edges of the fill no longer than the loop's mean edge (the loop's own
    // edges are the ones used once by the fill)
    let mut uses: std::collections::HashMap<(u32, u32), usize> = Default::default();
    for t in &fill {
        for k in 0..3 {
            let (a, b) = (t[k], t[(k + 1) % 3]);
            *uses.entry((a.min(b), a.max(b))).or_default() += 1;
        }
    }
    let len = |e: &(u32, u32)| {
        let (p, q) = (fine.positions[e.0 as usize], fine.positions[e.1 as usize]);
        ((p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2) + (p[2] - q[2]).powi(2)).sqrt()
    };
    let boundary: Vec<f64> = uses
        .iter()
        .filter(|(_, &n)| n == 1)
        .map(|(e, _)| len(e))
        .collect();
    let mean = boundary.iter().sum::<f64>() / boundary.len() as f64;
    let longest = uses
        .iter()
        .filter(|(_, &n)| n == 2)
        .map(|(e, _)| len(e))
        .fold(0.0, f64::max);
    assert!(longest <= mean * (1.0 + 1e-12), "{longest} vs {mean}");
    // repair reports it: a fallback fill, refined, not crossing
    let mut r = holed.clone();
    let rep = repair(&mut r, &RepairOptions::default());
    assert!(rep.remaining.is_empty(), "{}", rep.remaining);
    assert_eq!(rep.fills_crossing, 0);
    assert!(rep.fill_vertices > 0);
    solid(&r);
}
