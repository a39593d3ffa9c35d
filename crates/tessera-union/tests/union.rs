//! Self-union on solids whose volumes are known: overlapping boxes (exact volumes), spheres,
//! tori, nested shells, coplanar overlaps, internal duplicate walls; random overlapping boxes
//! against an exact volume by coordinate compression.

use proptest::prelude::*;
use tessera_mesh::{demo, Mesh, TopologyReport, WrittenCheck};
use tessera_union::{inspect, union, UnionError, UnionOptions};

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
    #![proptest_config(ProptestConfig { cases: cases(256), .. ProptestConfig::default() })]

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
/// edges crossed at one point, an edge crossing a plane on an edge lying in it, three edges
/// concurrent at a point that is not a double).
#[test]
fn grid_box_regressions() {
    let cases: [&[RawBox]; 7] = [
        &[(0, 2, 0, 1, 3, 3), (0, 2, 1, 2, 3, 2), (1, 1, 3, 1, 1, 1)],
        &[(0, 2, 0, 3, 3, 3), (0, 5, 3, 2, 1, 1), (0, 4, 2, 3, 2, 1)],
        &[(1, 3, 2, 3, 2, 3), (3, 5, 2, 1, 1, 1), (2, 3, 2, 1, 3, 2)],
        &[(1, 3, 2, 3, 2, 3), (3, 5, 2, 2, 1, 1), (3, 3, 2, 1, 3, 1)],
        &[(1, 3, 3, 3, 2, 3), (3, 5, 5, 2, 1, 1), (3, 3, 2, 1, 3, 3)],
        &[(0, 2, 0, 3, 2, 3), (2, 1, 0, 1, 2, 1)],
        // three face diagonals and a box edge in the plane x = 1 concurrent at (1, 2/3, 3): three
        // keys, one exact point its f64 constructions round apart (coincide.rs)
        &[(0, 0, 3, 1, 1, 1), (0, 0, 2, 1, 2, 3), (0, 0, 1, 1, 1, 3)],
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

/// A prism: the convex polygon `yz` (counter-clockwise in the y-z plane) extruded along x
/// from `x0` to `x1`; welded, outward.
fn prism_x(x0: f64, x1: f64, yz: &[[f64; 2]]) -> Mesh {
    let n = yz.len() as u32;
    let mut positions = Vec::new();
    for &x in &[x0, x1] {
        for p in yz {
            positions.push([x, p[0], p[1]]);
        }
    }
    let mut triangles = Vec::new();
    for i in 1..n - 1 {
        triangles.push([0, i + 1, i]); // x0 end, facing -x
        triangles.push([n, n + i, n + i + 1]); // x1 end, facing +x
    }
    for i in 0..n {
        let j = (i + 1) % n;
        triangles.push([i, j, n + j]);
        triangles.push([i, n + j, n + i]);
    }
    let m = Mesh::new(positions, triangles);
    assert!(m.volume() > 0.0);
    m
}

/// A pyramid with its apex at `apex` and a square base of half-width `h` at height
/// `apex[2] + height` (apex down); outward.
fn pyramid_down(apex: [f64; 3], h: f64, height: f64) -> Mesh {
    let z = apex[2] + height;
    let (x, y) = (apex[0], apex[1]);
    let positions = vec![
        apex,
        [x - h, y - h, z],
        [x + h, y - h, z],
        [x + h, y + h, z],
        [x - h, y + h, z],
    ];
    let triangles = vec![
        [0, 2, 1],
        [0, 3, 2],
        [0, 4, 3],
        [0, 1, 4],
        [1, 2, 3],
        [1, 3, 4],
    ];
    let m = Mesh::new(positions, triangles);
    assert!(m.volume() > 0.0, "{}", m.volume());
    m
}

/// The degenerate contacts the corpus meets (issue 12): solids touching or crossing along
/// an edge, at a vertex, an edge lying in a face, a vertex on a face, three solids meeting at
/// one point, T-shaped face contacts. Each is unioned as welded and as repair leaves it
/// (repair splits sheets touching at an edge or a vertex into copies of the vertices there:
/// the union must see one point per position). Volumes by inclusion–exclusion.
#[test]
fn degenerate_contacts_union_exactly() {
    let b = |lo: [f64; 3], hi: [f64; 3]| boxm(lo, hi);
    // a diamond (a square turned 45°) in y-z with its lowest corner at (y, z), half-diagonal r
    let diamond =
        |y: f64, z: f64, r: f64| [[y, z], [y + r, z + r], [y, z + 2.0 * r], [y - r, z + r]];
    let cases: Vec<(&str, Vec<Mesh>, f64, bool)> = vec![
        (
            "two cubes sharing an edge",
            vec![b([0.0; 3], [1.0; 3]), b([1.0, 1.0, 0.0], [2.0, 2.0, 1.0])],
            2.0,
            true,
        ),
        (
            "two cubes sharing a vertex",
            vec![b([0.0; 3], [1.0; 3]), b([1.0; 3], [2.0; 3])],
            2.0,
            true,
        ),
        (
            "a prism's edge lying in a box's face",
            vec![
                b([0.0; 3], [2.0; 3]),
                prism_x(0.5, 1.5, &diamond(1.0, 2.0, 0.5)),
            ],
            8.0 + 0.5,
            false,
        ),
        (
            "a prism's edge lying in a box's face, crossing the box's edges",
            vec![
                b([0.0; 3], [2.0; 3]),
                prism_x(-0.5, 2.5, &diamond(1.0, 2.0, 0.5)),
            ],
            8.0 + 1.5,
            false,
        ),
        (
            "a prism through a box's edge, its edges in the box's faces",
            // the diamond's corners at y = 2 (the box's face) and z = 2 (the top)
            vec![
                b([0.0; 3], [2.0; 3]),
                prism_x(0.5, 1.5, &diamond(2.0, 1.5, 0.5)),
            ],
            8.0 + 0.5 - 0.125,
            false,
        ),
        (
            "a pyramid's apex on a box's face",
            vec![
                b([0.0; 3], [2.0; 3]),
                pyramid_down([1.0, 1.0, 2.0], 0.5, 1.0),
            ],
            8.0 + 1.0 / 3.0,
            false,
        ),
        (
            "a pyramid's apex on a box's edge",
            vec![
                b([0.0; 3], [2.0; 3]),
                pyramid_down([2.0, 1.0, 2.0], 0.5, 1.0),
            ],
            8.0 + 1.0 / 3.0,
            false,
        ),
        (
            "a pyramid's apex at a box's corner",
            vec![
                b([0.0; 3], [2.0; 3]),
                pyramid_down([2.0, 2.0, 2.0], 0.5, 1.0),
            ],
            8.0 + 1.0 / 3.0,
            true,
        ),
        (
            "three boxes meeting at one point",
            vec![
                b([0.0; 3], [1.0; 3]),
                b([1.0; 3], [2.0; 3]),
                b([0.0, 1.0, 1.0], [1.0, 2.0, 2.0]),
            ],
            3.0,
            true,
        ),
        (
            "two cubes sharing an edge, a third box crossing it",
            vec![
                b([0.0; 3], [1.0; 3]),
                b([1.0, 1.0, 0.0], [2.0, 2.0, 1.0]),
                b([0.5, 0.5, 0.25], [1.5, 1.5, 0.75]),
            ],
            2.0 + 0.5 - 2.0 * 0.125,
            true,
        ),
        (
            "T: a stem's end on a bar's side",
            vec![
                b([0.0; 3], [3.0, 1.0, 1.0]),
                b([1.0, 1.0, 0.0], [2.0, 3.0, 1.0]),
            ],
            5.0,
            false,
        ),
        (
            "T: a bar lying across another, overhanging",
            vec![
                b([0.0; 3], [3.0, 1.0, 1.0]),
                b([1.0, -1.0, 1.0], [2.0, 2.0, 2.0]),
            ],
            6.0,
            false,
        ),
        (
            "T: a stem sunk into a bar, its faces flush with the bar's",
            vec![
                b([0.0; 3], [3.0, 1.0, 1.0]),
                b([1.0, 0.5, 0.0], [2.0, 3.0, 1.0]),
            ],
            3.0 + 2.5 - 0.5,
            false,
        ),
    ];
    let mut failed = Vec::new();
    for (name, parts, want, touch) in cases {
        let welded = join(&parts);
        let mut repaired = welded.clone();
        let rr = tessera_repair::repair(&mut repaired, &tessera_repair::RepairOptions::default());
        assert!(
            rr.remaining.is_empty() || tessera_union::is_pwn(&repaired),
            "{name}: repair left {}",
            rr.remaining
        );
        for (how, m) in [("welded", &welded), ("repaired", &repaired)] {
            let (u, r) = match union(m, &UnionOptions::default()) {
                Ok(x) => x,
                Err(e) => {
                    failed.push(format!("{name} ({how}): {e}"));
                    continue;
                }
            };
            let t = TopologyReport::of(&u);
            assert!(
                t.boundary_edges == 0 && t.inconsistent_edges == 0,
                "{name} ({how}): {}",
                t.defects()
            );
            if r.changed {
                assert_eq!(r.touching_edges, t.nonmanifold_edges, "{name} ({how})");
            }
            assert!(
                (u.volume() - want).abs() < 1e-9 * want,
                "{name} ({how}): {} vs {want}",
                u.volume()
            );
            // parts touching along an edge or at a vertex they share stay touching (the cut's
            // written check separates them into pieces), and the written check says so;
            // everything else is a closed 2-manifold as written (parts touching without a
            // common vertex, an edge on a face, are separate closed shells)
            let w = WrittenCheck::of(&u);
            if touch {
                assert!(
                    !(w.closed && w.manifold),
                    "{name} ({how}): touching parts unseen"
                );
            } else {
                assert!(w.closed && w.manifold, "{name} ({how}): {}", w.defects());
            }
        }
    }
    assert!(failed.is_empty(), "{failed:#?}");
}

/// More than 64 coplanar triangles overlapping in one place (the corpus teapot: a hole fill
/// lying over 171 faces of the lid) are one cluster, arranged like a small one.
#[test]
fn a_large_coplanar_cluster() {
    // two grid cubes with a common top plane, shifted: 2 × 2 × 8² triangles on z = 10 overlap
    let a = welded(demo::cube_grid(10.0, 8));
    let mut b = a.clone();
    b.translate([3.25, 2.5, 0.0]);
    let m = join(&[a, b]);
    let (u, _) = union_ok(&m);
    check_solid(&u);
    let want = boxes_union_volume(&[
        ([-5.0, -5.0, 0.0], [5.0, 5.0, 10.0]),
        ([-1.75, -2.5, 0.0], [8.25, 7.5, 10.0]),
    ]);
    assert!(
        (u.volume() - want).abs() < 1e-9 * want,
        "{} vs {want}",
        u.volume()
    );
}

proptest! {
    #![proptest_config(ProptestConfig { cases: cases(128), .. ProptestConfig::default() })]

    /// Random boxes on a coarse integer grid as repair leaves them: boxes touching along an
    /// edge or at a vertex are split into sheets (copies of the vertices there) before the
    /// union sees them. Exact volume, never open or inconsistent.
    #[test]
    fn random_boxes_after_repair(
        raw in prop::collection::vec((0i32..4, 0i32..4, 0i32..4, 1i32..3, 1i32..3, 1i32..3), 2..5),
    ) {
        let boxes: Vec<([f64; 3], [f64; 3])> = raw
            .iter()
            .map(|&(x, y, z, a, b, c)| {
                let lo = [x as f64, y as f64, z as f64];
                (lo, [lo[0] + a as f64, lo[1] + b as f64, lo[2] + c as f64])
            })
            .collect();
        let mut m = join(&boxes.iter().map(|(l, h)| boxm(*l, *h)).collect::<Vec<_>>());
        let want = boxes_union_volume(&boxes);
        // as welded first: exact
        let (u, _) = union(&m, &UnionOptions::default()).map_err(|e| TestCaseError::fail(format!("welded: {e}")))?;
        prop_assert!((u.volume() - want).abs() < 1e-9 * want.max(1.0), "welded: {} vs {}", u.volume(), want);
        let t = TopologyReport::of(&u);
        prop_assert!(t.boundary_edges == 0 && t.inconsistent_edges == 0, "welded: {}", t.defects());
        let rr = tessera_repair::repair(&mut m, &tessera_repair::RepairOptions::default());
        // boxes crossing each other at a common edge: the sheets cannot be told apart by
        // topology (repair leaves the edge on four faces), but the mesh is PWN
        if !(rr.remaining.is_empty() || tessera_union::is_pwn(&m)) {
            // repair itself left the mesh open (see repair_leaving_shared_faces_open): the
            // union's solid is not defined; it must refuse or give a closed result
            if let Ok((u, _)) = union(&m, &UnionOptions::default()) {
                let t = TopologyReport::of(&u);
                prop_assert!(t.boundary_edges == 0 && t.inconsistent_edges == 0, "{}", t.defects());
            }
            return Ok(());
        }
        // repair's hole fills add vertices rounded off the boxes' planes (a fill vertex an ulp
        // above a box edge): the union is exact there or refuses them as too close
        let (u, _) = match union(&m, &UnionOptions::default()) {
            Ok(x) => x,
            Err(UnionError::TooClose { .. }) if rr.fill_vertices > 0 => return Ok(()),
            Err(e) => return Err(TestCaseError::fail(e.to_string())),
        };
        prop_assert!((u.volume() - want).abs() < 1e-9 * want.max(1.0), "{} vs {}", u.volume(), want);
        let t = TopologyReport::of(&u);
        prop_assert!(t.boundary_edges == 0 && t.inconsistent_edges == 0, "{}", t.defects());
    }
}

/// Found by random_boxes_after_repair: three nested boxes sharing faces; repair fills a hole
/// in the y = 4 wall with a vertex at z = 2.000000000000001 (its refinement rounds), two ulps above
/// the inner boxes' top edge lying in that wall. The slivers between that vertex and the edge
/// are too thin for the winding number to label (before: an open result refused as "not
/// closed"; now a typed refusal). As welded the union is exact.
#[test]
fn repair_fill_vertex_an_ulp_off_a_box_edge() {
    let raw: &[RawBox] = &[(2, 2, 1, 1, 2, 2), (2, 3, 1, 1, 1, 2), (2, 3, 1, 1, 1, 1)];
    let boxes = raw_boxes(raw);
    let want = boxes_union_volume(&boxes);
    let welded = join(&boxes.iter().map(|(l, h)| boxm(*l, *h)).collect::<Vec<_>>());
    let (u, _) = union_ok(&welded);
    assert!(
        (u.volume() - want).abs() < 1e-9 * want,
        "{} vs {want}",
        u.volume()
    );
    let mut repaired = welded.clone();
    tessera_repair::repair(&mut repaired, &tessera_repair::RepairOptions::default());
    match union(&repaired, &UnionOptions::default()) {
        Ok((u, _)) => {
            check_solid(&u);
            assert!(
                (u.volume() - want).abs() < 1e-9 * want,
                "{} vs {want}",
                u.volume()
            );
        }
        Err(UnionError::TooClose { .. }) => {}
        Err(e) => panic!("refused for another reason: {e}"),
    }
}

/// The number of cases of a property test: `PROPTEST_CASES` when set (for long local runs),
/// else `n`.
fn cases(n: u32) -> u32 {
    std::env::var("PROPTEST_CASES")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(n)
}

/// Not the union's (found by random_boxes_after_repair): a box inside another sharing four
/// of its faces, and a third touching the outer one along an edge. Repair drops the shared
/// faces' same-facing duplicate triangles, which opens both boxes (3 open edges remain); the
/// union of that mesh is undefined and it refuses rather than writing an open result. As
/// welded (no repair) the union is exact.
#[test]
fn repair_leaving_shared_faces_open() {
    let raw: &[RawBox] = &[(1, 0, 2, 2, 1, 1), (3, 0, 1, 1, 2, 1), (3, 0, 1, 1, 1, 1)];
    let boxes = raw_boxes(raw);
    let welded = join(&boxes.iter().map(|(l, h)| boxm(*l, *h)).collect::<Vec<_>>());
    let (u, _) = union_ok(&welded);
    let t = TopologyReport::of(&u);
    assert!(
        t.boundary_edges == 0 && t.inconsistent_edges == 0,
        "{}",
        t.defects()
    );
    let want = boxes_union_volume(&boxes);
    assert!(
        (u.volume() - want).abs() < 1e-9 * want,
        "{} vs {want}",
        u.volume()
    );
    let mut repaired = welded.clone();
    let rr = tessera_repair::repair(&mut repaired, &tessera_repair::RepairOptions::default());
    if rr.remaining.is_empty() || tessera_union::is_pwn(&repaired) {
        // repair fixed: the union must be exact on it too
        check_boxes_welded_and_repaired(&[raw]);
    } else {
        match union(&repaired, &UnionOptions::default()) {
            Err(UnionError::NotClosed { .. }) => {}
            Err(e) => panic!("refused for another reason: {e}"),
            Ok((u, _)) => {
                let t = TopologyReport::of(&u);
                assert!(t.boundary_edges == 0, "open union written: {}", t.defects());
            }
        }
    }
}

/// Boxes from corners and sizes.
fn raw_boxes(raw: &[RawBox]) -> Vec<([f64; 3], [f64; 3])> {
    raw.iter()
        .map(|&(x, y, z, a, b, c)| {
            let lo = [x as f64, y as f64, z as f64];
            (lo, [lo[0] + a as f64, lo[1] + b as f64, lo[2] + c as f64])
        })
        .collect()
}

/// Integer-grid boxes the repaired-boxes property test failed on, as welded and as repair
/// leaves them.
#[test]
fn repaired_box_regressions() {
    check_boxes_welded_and_repaired(&[&[
        (2, 1, 2, 2, 2, 1),
        (1, 2, 2, 2, 1, 2),
        (2, 3, 2, 1, 1, 2),
    ]]);
}

/// Once a wrong result (issue 12): two stacked boxes whose common face repair removes (one
/// box with a seam at z = 3 on its walls) and a third box flush with two of its walls and its
/// top at the seam's height. As repaired it came out 1/24 mm³ short: the third box's top
/// diagonal and its top edge both meet the seam edge, which lies in the top's plane; both
/// points were recorded as "the seam edge crossing the top's plane" and merged as one
/// line–plane crossing, so a curve lost its corner (1, 4, 3) and a triangle of the wall
/// inside the third box was kept. A line lying in a plane no longer records a crossing.
#[test]
fn seam_edge_in_a_face_plane_keeps_its_points() {
    check_boxes_welded_and_repaired(&[&[
        (1, 3, 3, 1, 2, 1),
        (1, 3, 2, 1, 2, 1),
        (0, 3, 1, 2, 1, 2),
    ]]);
}

/// Unions the boxes as welded and as repaired: closed, consistent, exact volume.
fn check_boxes_welded_and_repaired(cases: &[&[RawBox]]) {
    for raw in cases {
        let boxes: Vec<([f64; 3], [f64; 3])> = raw
            .iter()
            .map(|&(x, y, z, a, b, c)| {
                let lo = [x as f64, y as f64, z as f64];
                (lo, [lo[0] + a as f64, lo[1] + b as f64, lo[2] + c as f64])
            })
            .collect();
        let welded = join(&boxes.iter().map(|(l, h)| boxm(*l, *h)).collect::<Vec<_>>());
        let mut repaired = welded.clone();
        tessera_repair::repair(&mut repaired, &tessera_repair::RepairOptions::default());
        let want = boxes_union_volume(&boxes);
        for (how, m) in [("welded", &welded), ("repaired", &repaired)] {
            let (u, _) = match union(m, &UnionOptions::default()) {
                Ok(x) => x,
                Err(e) => panic!("{raw:?} ({how}): {e}"),
            };
            let t = TopologyReport::of(&u);
            assert!(
                t.boundary_edges == 0 && t.inconsistent_edges == 0,
                "{raw:?} ({how}): {}",
                t.defects()
            );
            assert!(
                (u.volume() - want).abs() < 1e-9 * want,
                "{raw:?} ({how}): {} vs {want}",
                u.volume()
            );
        }
    }
}

/// `x` moved by `k` units in the last place.
fn ulps(x: f64, k: i64) -> f64 {
    assert!(x > 0.0);
    f64::from_bits((x.to_bits() as i64 + k) as u64)
}

/// The rotation about z by `a` then about x by `b` (radians).
fn rotation(a: f64, b: f64) -> [[f64; 3]; 3] {
    let (sa, ca) = a.sin_cos();
    let (sb, cb) = b.sin_cos();
    let rz = [[ca, -sa, 0.0], [sa, ca, 0.0], [0.0, 0.0, 1.0]];
    let rx = [[1.0, 0.0, 0.0], [0.0, cb, -sb], [0.0, sb, cb]];
    std::array::from_fn(|i| std::array::from_fn(|j| (0..3).map(|k| rx[i][k] * rz[k][j]).sum()))
}

/// What a near-coincident input gave: the union (checked) or a refusal as too close.
#[derive(Debug, PartialEq)]
enum Near {
    Exact,
    Refused(tessera_union::Closeness),
}

/// Unions `m`, whose solid has volume `want` up to the rounding of its coordinates: exact and
/// closed, or refused as too close; never open, inconsistent, wrong, or another refusal.
fn near_coincident_union(m: &Mesh, want: f64) -> Result<Near, String> {
    match union(m, &UnionOptions::default()) {
        Ok((u, _)) => {
            let t = TopologyReport::of(&u);
            if t.boundary_edges != 0 || t.inconsistent_edges != 0 {
                return Err(format!("open or inconsistent result: {}", t.defects()));
            }
            if (u.volume() - want).abs() > 1e-9 * want {
                return Err(format!("wrong volume {} vs {want}", u.volume()));
            }
            Ok(Near::Exact)
        }
        Err(UnionError::TooClose { what, .. }) => Ok(Near::Refused(what)),
        Err(e) => Err(format!("refused for another reason: {e}")),
    }
}

/// Integer-grid boxes (shifted to positive coordinates) with every coordinate moved by up to
/// `spread` ulps (`k`: one offset per box coordinate, cycled), optionally rotated: shared
/// faces, edges and vertices that almost coincide in f64.
fn near_boxes(raw: &[RawBox], k: &[i64], rot: Option<(f64, f64)>) -> (Mesh, f64) {
    let mut i = 0;
    let mut next = || {
        i += 1;
        k[(i - 1) % k.len()]
    };
    let boxes: Vec<([f64; 3], [f64; 3])> = raw
        .iter()
        .map(|&(x, y, z, a, b, c)| {
            let lo = [x as f64 + 1.0, y as f64 + 1.0, z as f64 + 1.0];
            let hi = [lo[0] + a as f64, lo[1] + b as f64, lo[2] + c as f64];
            (lo.map(|v| ulps(v, next())), hi.map(|v| ulps(v, next())))
        })
        .collect();
    let want = boxes_union_volume(&boxes);
    let mut m = join(&boxes.iter().map(|(l, h)| boxm(*l, *h)).collect::<Vec<_>>());
    if let Some((a, b)) = rot {
        m.transform(rotation(a, b), [0.0; 3]);
    }
    (m, want)
}

proptest! {
    #![proptest_config(ProptestConfig { cases: cases(256), .. ProptestConfig::default() })]

    /// Near-coincident f64 input (issue 12, item 2): integer boxes whose coordinates are moved
    /// by a few ulps (faces a rounding apart, edges passing within ulps of vertices), and the
    /// same rotated (faces shared exactly before rotation only almost coplanar after it). The
    /// union is exact and closed, or refuses with `UnionError::TooClose`; never an open or
    /// wrong result, never an untyped refusal.
    #[test]
    fn near_coincident_boxes(
        raw in prop::collection::vec((0i32..3, 0i32..3, 0i32..3, 1i32..3, 1i32..3, 1i32..3), 2..4),
        k in prop::collection::vec(prop_oneof![3 => Just(0i64), 1 => -3i64..=3], 1..12),
        rot in prop::option::of((0.0f64..1.5, 0.0f64..1.5)),
    ) {
        let (m, want) = near_boxes(&raw, &k, rot);
        near_coincident_union(&m, want).map_err(TestCaseError::fail)?;
    }
}

/// Cases the near-coincident property found (both rotated, no ulp offsets): the first gave
/// 8 mm³ for 10 (a box's face within a rounding of another's, its whole shell labelled at one
/// point on the wrong side; now its labels disagree and it is refused, or resolved exactly).
#[test]
fn near_coincident_regressions() {
    let cases: [(&[RawBox], (f64, f64)); 2] = [
        (
            &[(0, 0, 0, 2, 2, 1), (0, 2, 1, 2, 1, 2), (0, 1, 1, 2, 1, 1)],
            (1.184955301628264, 0.6915060489564363),
        ),
        (
            &[(0, 0, 2, 1, 2, 2), (1, 1, 2, 1, 1, 1)],
            (0.20057727195182679, 0.8590382451368087),
        ),
    ];
    for (raw, rot) in cases {
        let (m, want) = near_boxes(raw, &[0], Some(rot));
        if let Err(e) = near_coincident_union(&m, want) {
            panic!("{raw:?} {rot:?}: {e}");
        }
    }
}

/// A census of near-coincident boxes (the property above on a fixed set): how many the union
/// resolves and which it refuses, printed for the docs (`--nocapture`; `CENSUS_SHOW=1` lists
/// the refused cases); every case must be exact or a typed refusal.
#[test]
fn near_coincident_census() {
    let mut seed = 0x2545_f491_4f6c_dd1du64;
    let mut rnd = |n: u64| {
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        seed % n
    };
    let mut counts: std::collections::BTreeMap<String, usize> = Default::default();
    let mut bad = Vec::new();
    for case in 0..400 {
        let nb = 2 + rnd(2) as usize;
        let raw: Vec<RawBox> = (0..nb)
            .map(|_| {
                let mut v = |n| rnd(n) as i32;
                (v(3), v(3), v(3), 1 + v(2), 1 + v(2), 1 + v(2))
            })
            .collect();
        let k: Vec<i64> = (0..6)
            .map(|_| if rnd(4) == 0 { rnd(7) as i64 - 3 } else { 0 })
            .collect();
        let rot = (case % 2 == 1).then(|| (rnd(1000) as f64 * 1.5e-3, rnd(1000) as f64 * 1.5e-3));
        let (m, want) = near_boxes(&raw, &k, rot);
        let kind = if rot.is_some() { "rotated" } else { "ulps" };
        match near_coincident_union(&m, want) {
            Ok(n) => {
                if std::env::var("CENSUS_SHOW").is_ok() && n != Near::Exact {
                    println!("{kind} {n:?}: {raw:?} {k:?} {rot:?}");
                }
                *counts.entry(format!("{kind}: {n:?}")).or_default() += 1
            }
            Err(e) => bad.push(format!("{raw:?} {k:?} {rot:?}: {e}")),
        }
    }
    println!("near-coincident census: {counts:#?}");
    assert!(bad.is_empty(), "{bad:#?}");
}
