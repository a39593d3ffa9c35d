//! Self-union on solids whose volumes are known: overlapping boxes (exact volumes), spheres,
//! tori, nested shells, coplanar overlaps, internal duplicate walls; random overlapping boxes
//! against an exact volume by coordinate compression.

use proptest::prelude::*;
use tessera_mesh::{demo, Mesh, TopologyReport, WrittenCheck};
use tessera_union::{inspect, union, UnionOptions};

/// An axis-aligned box, 8 welded vertices, 12 outward triangles.
fn boxm(lo: [f64; 3], hi: [f64; 3]) -> Mesh {
    let p = |i: usize| {
        [
            if i & 1 == 0 { lo[0] } else { hi[0] },
            if i & 2 == 0 { lo[1] } else { hi[1] },
            if i & 4 == 0 { lo[2] } else { hi[2] },
        ]
    };
    let positions = (0..8).map(p).collect();
    let quads = [
        [0, 2, 3, 1], // z lo
        [4, 5, 7, 6], // z hi
        [0, 1, 5, 4], // y lo
        [2, 6, 7, 3], // y hi
        [0, 4, 6, 2], // x lo
        [1, 3, 7, 5], // x hi
    ];
    let mut triangles = Vec::new();
    for q in quads {
        triangles.push([q[0], q[1], q[2]]);
        triangles.push([q[0], q[2], q[3]]);
    }
    let m = Mesh::new(positions, triangles);
    assert!(m.volume() > 0.0);
    m
}

fn welded(mut m: Mesh) -> Mesh {
    tessera_mesh::weld::weld(&mut m, None);
    m
}

fn join(parts: &[Mesh]) -> Mesh {
    let mut m = Mesh::default();
    for p in parts {
        m.append(p);
    }
    welded(m)
}

/// The union's result is closed, oriented and positive, in f64 and as written in f32.
fn check_solid(u: &Mesh) {
    let t = TopologyReport::of(u);
    assert!(
        t.closed && t.oriented,
        "not a closed oriented mesh: {}",
        t.defects()
    );
    assert!(u.volume() > 0.0);
    let w = WrittenCheck::of(u);
    assert!(w.closed, "not closed as written: {}", w.defects());
}

/// Exact volume of a union of boxes by coordinate compression.
fn boxes_union_volume(boxes: &[([f64; 3], [f64; 3])]) -> f64 {
    let mut cs: [Vec<f64>; 3] = Default::default();
    for (lo, hi) in boxes {
        for k in 0..3 {
            cs[k].push(lo[k]);
            cs[k].push(hi[k]);
        }
    }
    for c in &mut cs {
        c.sort_by(f64::total_cmp);
        c.dedup();
    }
    let mut v = 0.0;
    for i in 0..cs[0].len() - 1 {
        for j in 0..cs[1].len() - 1 {
            for k in 0..cs[2].len() - 1 {
                let m = [
                    (cs[0][i] + cs[0][i + 1]) / 2.0,
                    (cs[1][j] + cs[1][j + 1]) / 2.0,
                    (cs[2][k] + cs[2][k + 1]) / 2.0,
                ];
                if boxes
                    .iter()
                    .any(|(lo, hi)| (0..3).all(|d| lo[d] < m[d] && m[d] < hi[d]))
                {
                    v += (cs[0][i + 1] - cs[0][i])
                        * (cs[1][j + 1] - cs[1][j])
                        * (cs[2][k + 1] - cs[2][k]);
                }
            }
        }
    }
    v
}

fn union_ok(m: &Mesh) -> (Mesh, tessera_union::UnionReport) {
    match union(m, &UnionOptions::default()) {
        Ok(r) => r,
        Err(e) => panic!("union failed: {e}"),
    }
}

#[test]
fn two_cubes_in_general_position() {
    let a = boxm([0.0; 3], [2.0; 3]);
    let b = boxm([1.0, 0.5, 0.25], [3.0, 2.5, 2.25]);
    let m = join(&[a, b]);
    let i = inspect(&m);
    assert!(i.intersecting_pairs > 0 && i.overlapping_shells == 2 && i.pwn);
    let (u, r) = union_ok(&m);
    check_solid(&u);
    let want = boxes_union_volume(&[([0.0; 3], [2.0; 3]), ([1.0, 0.5, 0.25], [3.0, 2.5, 2.25])]);
    assert!(
        (u.volume() - want).abs() < 1e-9 * want,
        "{} vs {want}",
        u.volume()
    );
    assert_eq!(TopologyReport::of(&u).shells, 1);
    assert!(r.changed && r.faces_dropped > 0);
}

#[test]
fn cubes_sharing_a_face_region_fuse() {
    // b sits on a's top face, overlapping part of it: coplanar, opposite facing
    let a = boxm([0.0; 3], [2.0; 3]);
    let b = boxm([1.0, 1.0, 2.0], [3.0, 3.0, 4.0]);
    let m = join(&[a, b]);
    let i = inspect(&m);
    assert!(i.coplanar_overlaps > 0, "{i:?}");
    let (u, _) = union_ok(&m);
    check_solid(&u);
    assert!((u.volume() - 16.0).abs() < 1e-9);
    assert_eq!(TopologyReport::of(&u).shells, 1);
}

#[test]
fn cubes_with_a_common_top_plane_keep_one_copy() {
    // same-facing coplanar overlap: both tops at z = 2
    let a = boxm([0.0; 3], [2.0; 3]);
    let b = boxm([1.0, 1.0, 1.0], [3.0, 3.0, 2.0]);
    let m = join(&[a, b]);
    let (u, _) = union_ok(&m);
    check_solid(&u);
    let want = boxes_union_volume(&[([0.0; 3], [2.0; 3]), ([1.0, 1.0, 1.0], [3.0, 3.0, 2.0])]);
    assert!((u.volume() - want).abs() < 1e-9, "{} vs {want}", u.volume());
}

#[test]
fn a_shell_inside_another_is_dropped() {
    let a = boxm([0.0; 3], [4.0; 3]);
    let b = boxm([1.0; 3], [2.0; 3]);
    let m = join(&[a.clone(), b]);
    let i = inspect(&m);
    assert_eq!(i.intersecting_pairs, 0);
    assert_eq!(i.overlapping_shells, 1, "{i:?}");
    let (u, r) = union_ok(&m);
    check_solid(&u);
    assert!((u.volume() - 64.0).abs() < 1e-9);
    assert_eq!(u.triangles.len(), 12);
    assert_eq!(r.shells_swallowed, 1);
}

#[test]
fn a_cavity_is_not_an_overlap() {
    let a = boxm([0.0; 3], [4.0; 3]);
    let mut b = boxm([1.0; 3], [2.0; 3]);
    b.flip();
    let m = join(&[a, b]);
    let i = inspect(&m);
    assert!(!i.needs_union(), "{i:?}");
    let (u, r) = union_ok(&m);
    assert!(!r.changed);
    assert!((u.volume() - 63.0).abs() < 1e-9);
}

#[test]
fn internal_duplicate_wall_is_removed() {
    // two boxes sharing the wall x = 1 exactly (a model exported as two touching parts)
    let a = boxm([0.0; 3], [1.0, 2.0, 2.0]);
    let b = boxm([1.0, 0.0, 0.0], [3.0, 2.0, 2.0]);
    let m = join(&[a, b]);
    let (u, _) = union_ok(&m);
    check_solid(&u);
    assert!((u.volume() - 12.0).abs() < 1e-9);
    // the wall is gone: no face lies in x = 1
    for t in &u.triangles {
        assert!(
            !t.iter().all(|&v| u.positions[v as usize][0] == 1.0),
            "wall face left"
        );
    }
}

#[test]
fn duplicate_shell_becomes_one() {
    let a = boxm([0.0; 3], [2.0; 3]);
    let m = join(&[a.clone(), a.clone()]);
    let (u, _) = union_ok(&m);
    check_solid(&u);
    assert!((u.volume() - 8.0).abs() < 1e-9);
}

#[test]
fn overlapping_spheres() {
    let a = demo::sphere(10.0, 48);
    let mut b = demo::sphere(10.0, 48);
    b.translate([7.3, 1.1, 0.7]);
    let va = a.volume();
    let m = join(&[a, b]);
    let (u, r) = union_ok(&m);
    check_solid(&u);
    // union of two (polyhedral) balls: less than twice, more than one
    assert!(u.volume() < 2.0 * va && u.volume() > va, "{}", u.volume());
    // the analytic lens for radius 10 at distance d, as a sanity bound on the discretisation
    let d = (7.3f64 * 7.3 + 1.1 * 1.1 + 0.7 * 0.7).sqrt();
    let r0 = 10.0f64;
    let lens = std::f64::consts::PI * (4.0 * r0 + d) * (2.0 * r0 - d).powi(2) / 12.0;
    let ball = 4.0 / 3.0 * std::f64::consts::PI * r0.powi(3);
    let analytic = 2.0 * ball - lens;
    assert!(
        (u.volume() - analytic).abs() < 0.02 * analytic,
        "{} vs {analytic}",
        u.volume()
    );
    assert!(r.inspection.intersecting_pairs > 0);
}

#[test]
fn interpenetrating_tori() {
    let a = demo::torus(10.0, 3.0, 48);
    let mut b = demo::torus(10.0, 3.0, 48);
    // rotate b 90° about x and shift it so the rings link
    b.transform(
        [[1.0, 0.0, 0.0], [0.0, 0.0, -1.0], [0.0, 1.0, 0.0]],
        [5.0, 0.3, 3.1],
    );
    let va = a.volume();
    let m = join(&[a, b]);
    let (u, r) = union_ok(&m);
    check_solid(&u);
    assert!(
        u.volume() < 2.0 * va && u.volume() > 1.5 * va,
        "{} vs {va}",
        u.volume()
    );
    assert!(r.inspection.intersecting_pairs > 0);
    assert_eq!(TopologyReport::of(&u).shells, 1);
}

#[test]
fn clean_mesh_is_returned_unchanged() {
    let m = welded(demo::cube_grid(10.0, 4));
    let (u, r) = union_ok(&m);
    assert!(!r.changed);
    assert_eq!(u, m);
}

#[test]
fn three_boxes_meeting_make_triple_points() {
    let boxes = [
        ([0.0, 0.0, 0.0], [2.0, 2.0, 2.0]),
        ([1.0, 0.5, 0.3], [3.0, 2.5, 2.3]),
        ([0.6, 1.2, 1.1], [2.6, 3.2, 3.1]),
    ];
    let m = join(&boxes.iter().map(|(l, h)| boxm(*l, *h)).collect::<Vec<_>>());
    let (u, _) = union_ok(&m);
    check_solid(&u);
    let want = boxes_union_volume(&boxes);
    assert!(
        (u.volume() - want).abs() < 1e-9 * want,
        "{} vs {want}",
        u.volume()
    );
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 256, .. ProptestConfig::default() })]

    /// Random overlapping boxes on a coarse integer grid (many coplanar faces, shared edges
    /// and vertices lying on faces) or moved off it by irrational steps (general position):
    /// exact volume, closed result.
    #[test]
    fn random_boxes(
        raw in prop::collection::vec((0i32..6, 0i32..6, 0i32..6, 1i32..4, 1i32..4, 1i32..4), 2..5),
        jitter in prop::bool::ANY,
    ) {
        let boxes: Vec<([f64; 3], [f64; 3])> = raw
            .iter()
            .enumerate()
            .map(|(i, &(x, y, z, a, b, c))| {
                // jitter: an irrational step per axis, so no two boxes share a plane
                let j = if jitter { i as f64 } else { 0.0 };
                let lo = [
                    x as f64 + j * 0.1371 * std::f64::consts::SQRT_2,
                    y as f64 + j * 0.0917 * 3f64.sqrt(),
                    z as f64 + j * 0.0533 * std::f64::consts::PI,
                ];
                (lo, [lo[0] + a as f64, lo[1] + b as f64, lo[2] + c as f64])
            })
            .collect();
        let m = join(&boxes.iter().map(|(l, h)| boxm(*l, *h)).collect::<Vec<_>>());
        let (u, r) = union(&m, &UnionOptions::default()).map_err(|e| TestCaseError::fail(e.to_string()))?;
        let want = boxes_union_volume(&boxes);
        prop_assert!((u.volume() - want).abs() < 1e-9 * want.max(1.0), "{} vs {}", u.volume(), want);
        let t = TopologyReport::of(&u);
        // boxes may touch along an edge (four faces there): PWN, never open or inconsistent
        prop_assert!(t.boundary_edges == 0 && t.inconsistent_edges == 0, "{}", t.defects());
        prop_assert!(t.closed || t.nonmanifold_edges > 0, "{}", t.defects());
        prop_assert!(r.touching_edges <= t.nonmanifold_edges);
    }
}

/// Regression (proptest): box 2's vertical edge passes within 1e-16 of box 3's bottom
/// diagonal; exact tests tell the two crossings apart, their f64 positions coincide.
#[test]
fn an_edge_rounding_onto_a_diagonal() {
    let raw = [
        (0, 0, 0, 1, 1, 1),
        (0, 0, 0, 1, 1, 1),
        (4, 2, 0, 3, 2, 1),
        (2, 3, 0, 2, 1, 1),
    ];
    let boxes: Vec<([f64; 3], [f64; 3])> = raw
        .iter()
        .enumerate()
        .map(|(i, &(x, y, z, a, b, c))| {
            let j = 0.137 * i as f64;
            let lo = [x as f64 + j, y as f64 + 0.5 * j, z as f64 + 0.25 * j];
            (lo, [lo[0] + a as f64, lo[1] + b as f64, lo[2] + c as f64])
        })
        .collect();
    let m = join(&boxes.iter().map(|(l, h)| boxm(*l, *h)).collect::<Vec<_>>());
    let (u, _) = union_ok(&m);
    check_solid(&u);
    let want = boxes_union_volume(&boxes);
    assert!(
        (u.volume() - want).abs() < 1e-9 * want,
        "{} vs {want}",
        u.volume()
    );
}

/// A box as the property test draws it: corner (x, y, z) and size (a, b, c).
type RawBox = (i32, i32, i32, i32, i32, i32);

/// Integer-grid boxes the property test once failed on (each fixed a class of coincidence:
/// a T-junction inside a coplanar cluster, a curve along part of a member edge, collinear
/// edges crossed at one point, an edge crossing a plane on an edge lying in it).
#[test]
fn grid_box_regressions() {
    let cases: [&[RawBox]; 6] = [
        &[(0, 2, 0, 1, 3, 3), (0, 2, 1, 2, 3, 2), (1, 1, 3, 1, 1, 1)],
        &[(0, 2, 0, 3, 3, 3), (0, 5, 3, 2, 1, 1), (0, 4, 2, 3, 2, 1)],
        &[(1, 3, 2, 3, 2, 3), (3, 5, 2, 1, 1, 1), (2, 3, 2, 1, 3, 2)],
        &[(1, 3, 2, 3, 2, 3), (3, 5, 2, 2, 1, 1), (3, 3, 2, 1, 3, 1)],
        &[(1, 3, 3, 3, 2, 3), (3, 5, 5, 2, 1, 1), (3, 3, 2, 1, 3, 3)],
        &[(0, 2, 0, 3, 2, 3), (2, 1, 0, 1, 2, 1)],
    ];
    for raw in cases {
        let boxes: Vec<([f64; 3], [f64; 3])> = raw
            .iter()
            .map(|&(x, y, z, a, b, c)| {
                let lo = [x as f64, y as f64, z as f64];
                (lo, [lo[0] + a as f64, lo[1] + b as f64, lo[2] + c as f64])
            })
            .collect();
        let m = join(&boxes.iter().map(|(l, h)| boxm(*l, *h)).collect::<Vec<_>>());
        let (u, _) = union_ok(&m);
        let t = TopologyReport::of(&u);
        assert!(
            t.boundary_edges == 0 && t.inconsistent_edges == 0,
            "{raw:?}: {}",
            t.defects()
        );
        let want = boxes_union_volume(&boxes);
        assert!(
            (u.volume() - want).abs() < 1e-9 * want,
            "{raw:?}: {} vs {want}",
            u.volume()
        );
    }
}

/// A small sphere poking out of a big one (the benchmark's dirty mesh): the union is the
/// big sphere plus a bump.
#[test]
fn a_small_sphere_poking_out() {
    for s in [200usize, 316] {
        let big = demo::sphere(50.0, s);
        let mut small = demo::sphere(8.0, 48);
        small.translate([0.0, 0.0, 95.0]);
        let (vb, vs) = (big.volume(), small.volume());
        let mut inward = small.clone();
        for t in &mut inward.triangles {
            t.swap(1, 2);
        }
        let flipped = join(&[big.clone(), inward]);
        let m = join(&[big, small]);
        let (u, r) = union_ok(&m);
        check_solid(&u);
        assert!(
            u.volume() > vb && u.volume() < vb + vs,
            "{s}: {} vs {vb} + {vs} ({r:?})",
            u.volume()
        );
        // repair keeps a shell nested in another oriented like its container, so the poking
        // sphere stays outward and the union has nothing to turn; it is the same solid
        let mut rep = m.clone();
        tessera_repair::repair(&mut rep, &tessera_repair::RepairOptions::default());
        let (u2, r2) = union_ok(&rep);
        assert_eq!(r2.shells_turned_outward, 0, "{s}: {r2:?}");
        check_solid(&u2);
        assert!(
            (u2.volume() - u.volume()).abs() < 1e-9 * vb,
            "{s}: {} vs {} ({r2:?})",
            u2.volume(),
            u.volume()
        );
        // a crossing shell written inward (as the old nesting-parity repair left it) cannot be
        // a cavity: the union turns it outward and gives the same solid
        let (u3, r3) = union_ok(&flipped);
        assert_eq!(r3.shells_turned_outward, 1, "{s}: {r3:?}");
        check_solid(&u3);
        assert!(
            (u3.volume() - u.volume()).abs() < 1e-9 * vb,
            "{s}: {} vs {} ({r3:?})",
            u3.volume(),
            u.volume()
        );
    }
}
