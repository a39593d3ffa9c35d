//! Planes through vertices, along edges, on flat faces; U shapes, nested islands, tori.

use crate::util::{block, check_cut, voxels};
use tessera_cut::{cut, CutError, CutOptions, CutSet, FaceOrigin, Plane, Side};
use tessera_mesh::demo;

fn one(kind: &str, text: &str) -> Vec<CutSet> {
    vec![CutSet::parse(kind, text).unwrap()]
}

fn vols(r: &tessera_cut::CutResult) -> Vec<f64> {
    r.pieces.iter().map(|p| p.mesh.volume()).collect()
}

#[test]
fn cube_at_top_face_misses() {
    let m = demo::cube(20.0);
    let e = cut(&m, &one("plane", "z=20"), &CutOptions::default()).unwrap_err();
    assert!(matches!(e, CutError::Miss { set: 0, .. }), "{e}");
    let e = cut(&m, &one("plane", "z=0"), &CutOptions::default()).unwrap_err();
    assert!(matches!(e, CutError::Miss { .. }), "{e}");
    let opts = CutOptions {
        allow_miss: true,
        ..Default::default()
    };
    let r = cut(&m, &one("plane", "z=20"), &opts).unwrap();
    assert_eq!(r.pieces.len(), 1);
    assert_eq!(r.warnings.len(), 1);
    assert_eq!(r.pieces[0].cell, vec![0]);
    check_cut(&m, &r);
    // at the bottom face, the whole cube is on the positive side
    let r = cut(&m, &one("plane", "z=0"), &opts).unwrap();
    assert_eq!(r.pieces[0].cell, vec![1]);
    // entirely outside
    assert!(cut(&m, &one("plane", "z=50"), &CutOptions::default()).is_err());
}

#[test]
fn cube_mid_height_and_through_vertex_rows() {
    for n in [1, 2, 4] {
        let m = demo::cube_grid(20.0, n);
        let r = cut(&m, &one("plane", "z=10"), &CutOptions::default()).unwrap();
        check_cut(&m, &r);
        assert_eq!(vols(&r).len(), 2);
        for v in vols(&r) {
            assert!((v - 4000.0).abs() < 1e-9, "{v}");
        }
        assert_eq!(r.caps.len(), 1);
        assert!((r.caps[0].area - 400.0).abs() < 1e-9);
        // no vertex duplicated: the lower piece has exactly the vertices at z <= 10
        let below = r.pieces[0]
            .mesh
            .positions
            .iter()
            .filter(|p| p[2] == 10.0)
            .count();
        let mut uniq: Vec<[u64; 3]> = r.pieces[0]
            .mesh
            .positions
            .iter()
            .map(|p| [p[0].to_bits(), p[1].to_bits(), p[2].to_bits()])
            .collect();
        uniq.sort();
        uniq.dedup();
        assert_eq!(uniq.len(), r.pieces[0].mesh.positions.len());
        assert!(below >= 4);
    }
}

#[test]
fn diagonal_planes_through_cube_vertices_and_edges() {
    let m = demo::cube_grid(20.0, 2);
    // vertical plane through two opposite vertical edges: x + y = 0
    let sets = vec![CutSet::Plane(
        Plane::through([0.0, 0.0, 0.0], [1.0, 1.0, 0.0]).unwrap(),
    )];
    let r = cut(&m, &sets, &CutOptions::default()).unwrap();
    check_cut(&m, &r);
    for v in vols(&r) {
        assert!((v - 4000.0).abs() < 1e-9, "{v}");
    }
    // plane through three cube corners (a corner cut off): x + y + z = -10 + ... use corners
    // (10,-10,0), (-10,10,0), (10,10,20)? Those are not coplanar with a nice normal; use
    // the plane x + y - z = -10 through (-10,-10,... ) corners (-10,0..): through vertices.
    let sets = vec![CutSet::Plane(
        Plane::through([-10.0, 10.0, 20.0], [1.0, -1.0, 1.0]).unwrap(),
    )];
    let r = cut(&m, &sets, &CutOptions::default()).unwrap();
    check_cut(&m, &r);
    assert_eq!(r.pieces.len(), 2);
    // plane through the body diagonal and an edge: x = y, cube_grid vertices lie on it
    let sets = vec![CutSet::Plane(
        Plane::through([0.0, 0.0, 0.0], [1.0, -1.0, 0.0]).unwrap(),
    )];
    let r = cut(&m, &sets, &CutOptions::default()).unwrap();
    check_cut(&m, &r);
    assert_eq!(r.pieces.len(), 2);
}

#[test]
fn stepped_part_cut_at_the_step() {
    // 2x2x1 base and a 1x1x1 column on top
    let mut cells = block((0, 2), (0, 2), (0, 1));
    cells.push([0, 0, 1]);
    let m = voxels(&cells);
    let r = cut(&m, &one("plane", "z=1"), &CutOptions::default()).unwrap();
    check_cut(&m, &r);
    assert_eq!(vols(&r), vec![4.0, 1.0]);
    assert_eq!(r.caps.len(), 1);
    assert!((r.caps[0].area - 1.0).abs() < 1e-12);
    // the step face stays surface on the lower piece: its top faces are 3 surface units + 1 cap
    let top_surface: f64 = (0..r.pieces[0].mesh.triangles.len())
        .filter(|&f| {
            let t = r.pieces[0].mesh.triangles[f];
            (0..3).all(|k| r.pieces[0].mesh.positions[t[k] as usize][2] == 1.0)
                && matches!(r.pieces[0].origin(f), FaceOrigin::Surface { .. })
        })
        .map(|f| r.pieces[0].mesh.triangle_area(f))
        .sum();
    assert!((top_surface - 3.0).abs() < 1e-12);
    // and the same from below: an overhang (T shape) cut at its underside
    let mut t = block((0, 3), (0, 1), (1, 2));
    t.push([1, 0, 0]);
    let m = voxels(&t);
    let r = cut(&m, &one("plane", "z=1"), &CutOptions::default()).unwrap();
    check_cut(&m, &r);
    assert_eq!(vols(&r), vec![1.0, 3.0]);
}

#[test]
fn u_shape_gives_two_arms() {
    let mut u = block((0, 3), (0, 1), (0, 1));
    u.extend(block((0, 1), (0, 1), (1, 3)));
    u.extend(block((2, 3), (0, 1), (1, 3)));
    let m = voxels(&u);
    let r = cut(&m, &one("plane", "z=1.5"), &CutOptions::default()).unwrap();
    check_cut(&m, &r);
    assert_eq!(r.pieces.len(), 3);
    assert_eq!(vols(&r), vec![4.0, 1.5, 1.5]);
    assert_eq!(r.pieces[1].cell, vec![1]);
    assert_eq!(r.pieces[2].cell, vec![1]);
    // ordered by position: the arm at x = 0 first
    assert!(r.pieces[1].mesh.bbox().min[0] < r.pieces[2].mesh.bbox().min[0]);
    assert_eq!(r.pieces[0].neighbors, vec![1, 2]);
    assert_eq!(r.pieces[1].neighbors, vec![0]);
    // cut exactly at the top of the base: arms are separate, base is not cut
    let r = cut(&m, &one("plane", "z=1"), &CutOptions::default()).unwrap();
    check_cut(&m, &r);
    assert_eq!(vols(&r), vec![3.0, 2.0, 2.0]);
}

#[test]
fn nested_islands() {
    // 5x5x5 shell with a 3x3x3 cavity and a unit island inside
    let mut c: Vec<[i32; 3]> = block((0, 5), (0, 5), (0, 5))
        .into_iter()
        .filter(|p| !(1..4).contains(&p[0]) || !(1..4).contains(&p[1]) || !(1..4).contains(&p[2]))
        .collect();
    c.push([2, 2, 2]);
    let m = voxels(&c);
    assert!((m.volume() - (125.0 - 27.0 + 1.0)).abs() < 1e-12);
    let r = cut(&m, &one("plane", "z=2.5"), &CutOptions::default()).unwrap();
    check_cut(&m, &r);
    assert_eq!(r.pieces.len(), 4);
    assert_eq!(r.caps.len(), 1);
    assert_eq!(r.caps[0].loops.len(), 3);
    assert!((r.caps[0].area - 17.0).abs() < 1e-12);
    // cut through the cavity's floor plane: the island sits on z = 2, the cavity floor at 1
    let r = cut(&m, &one("plane", "z=2"), &CutOptions::default()).unwrap();
    check_cut(&m, &r);
    assert!((r.caps[0].area - 16.0).abs() < 1e-12, "{}", r.caps[0].area);
}

#[test]
fn torus_through_its_hole() {
    let m = demo::torus(30.0, 10.0, 64);
    // horizontal: annulus caps
    let r = cut(&m, &one("plane", "z=10"), &CutOptions::default()).unwrap();
    check_cut(&m, &r);
    assert_eq!(r.pieces.len(), 2);
    assert_eq!(r.caps[0].loops.len(), 2);
    // vertical through the axis: two pieces, each capped by two discs
    let r = cut(&m, &one("plane", "x=0"), &CutOptions::default()).unwrap();
    check_cut(&m, &r);
    assert_eq!(r.pieces.len(), 2);
    assert_eq!(r.caps[0].loops.len(), 2);
    // off-axis vertical plane crossing the tube once: x = 35 cuts a cap off
    let r = cut(&m, &one("plane", "x=35"), &CutOptions::default()).unwrap();
    check_cut(&m, &r);
    assert_eq!(r.pieces.len(), 2);
    // x = 25 crosses the tube on one side twice... gives a C-shaped piece and a lens
    let r = cut(&m, &one("plane", "x=25"), &CutOptions::default()).unwrap();
    check_cut(&m, &r);
}

#[test]
fn plane_sides_and_cap_provenance() {
    let m = demo::cube(20.0);
    let r = cut(&m, &one("plane", "z=5"), &CutOptions::default()).unwrap();
    let low = &r.pieces[0];
    let caps: Vec<FaceOrigin> = (0..low.mesh.triangles.len())
        .map(|f| low.origin(f))
        .filter(|o| matches!(o, FaceOrigin::Cap { .. }))
        .collect();
    assert!(!caps.is_empty());
    assert!(caps.iter().all(|o| *o
        == FaceOrigin::Cap {
            set: 0,
            plane: 0,
            side: Side::Negative
        }));
    // the lower piece's cap faces point up (+z)
    for f in 0..low.mesh.triangles.len() {
        if low.origins[f].is_cap() {
            assert!(low.mesh.triangle_normal(f)[2] > 0.0);
        }
    }
}

#[test]
fn open_input_is_refused_with_details_and_allowed_on_request() {
    let mut m = demo::cube_grid(20.0, 2);
    m.triangles.remove(3);
    let e = cut(&m, &one("plane", "z=10"), &CutOptions::default()).unwrap_err();
    let msg = e.to_string();
    assert!(
        matches!(
            e,
            CutError::NotClosed {
                boundary_edges: 3,
                ..
            }
        ),
        "{msg}"
    );
    assert!(msg.contains("weld") && msg.contains("allow_open"), "{msg}");
    let opts = CutOptions {
        allow_open: true,
        ..Default::default()
    };
    let r = cut(&m, &one("plane", "z=10"), &opts).unwrap();
    assert!(!r.warnings.is_empty());
    assert_eq!(r.pieces.len(), 2);
    // a hole crossing the plane: the chain does not close
    let mut m = demo::cube_grid(20.0, 2);
    let side: Vec<usize> = (0..m.triangles.len())
        .filter(|&t| {
            let c = m.corners(t);
            c.iter().all(|p| p[0] == 10.0)
                && c.iter().any(|p| p[2] < 10.0)
                && c.iter().any(|p| p[2] > 10.0)
        })
        .collect();
    if let Some(&t) = side.first() {
        m.triangles.remove(t);
        let r = cut(&m, &one("plane", "z=7"), &opts).unwrap();
        assert!(r
            .warnings
            .iter()
            .any(|w| matches!(w, tessera_cut::CutWarning::OpenLoops { .. })));
    }
}

/// Two tetrahedra sharing one vertex `v` (the origin), each with an edge on the plane z = 0
/// through `v`: the cross-section at z = 0 is two triangles touching at `v`.
fn bowtie() -> tessera_mesh::Mesh {
    let a = [[1.0, 0.0, 1.0], [1.0, 0.0, -1.0], [2.0, 1.0, 0.0]];
    let mut positions = vec![[0.0, 0.0, 0.0]];
    positions.extend(a);
    positions.extend(a.map(|p| p.map(|x: f64| -x)));
    let tet = |o: u32| {
        [
            [0, o + 2, o + 1],
            [0, o + 1, o + 3],
            [o + 1, o + 2, o + 3],
            [0, o + 3, o + 2],
        ]
    };
    let mut m = tessera_mesh::Mesh::new(positions, tet(0).to_vec());
    if m.volume() < 0.0 {
        m.triangles.iter_mut().for_each(|t| t.swap(1, 2));
    }
    // the point mirror turns orientation over: the second tetrahedron's faces flipped back
    let first = m.triangles.clone();
    m.triangles.extend(
        first
            .iter()
            .map(|t| [t[0], t[2], t[1]].map(|v| if v == 0 { 0 } else { v + 3 })),
    );
    m
}

#[test]
fn pieces_touching_at_one_cut_vertex_are_separate() {
    let m = bowtie();
    assert!(m.volume() > 0.0);
    let r = cut(&m, &one("plane", "z=0"), &CutOptions::default()).unwrap();
    check_cut(&m, &r);
    // below and above, each tetrahedron's half is its own piece: the halves touch only at v
    assert_eq!(r.pieces.len(), 4, "{:?}", vols(&r));
    for p in &r.pieces {
        let t = tessera_mesh::topology::TopologyReport::of(&p.mesh);
        assert!(t.closed && t.shells == 1, "{t:?}");
        assert_eq!(t.nonmanifold_vertices, 0);
        assert!((p.mesh.volume() - m.volume() / 4.0).abs() < 1e-12);
    }
}

/// With `allow_open`, a plane that meets only open chains (a box without its x = 10 side, cut
/// across) did cut the model: its chains are reported as open loops, and it is not a miss.
#[test]
fn with_allow_open_a_plane_meeting_only_open_chains_is_not_a_miss() {
    let m = demo::cube(20.0);
    let keep: Vec<usize> = (0..m.triangles.len())
        .filter(|&t| !m.corners(t).iter().all(|p| p[0] == 10.0))
        .collect();
    let open = m.submesh(&keep);
    let opts = CutOptions {
        allow_open: true,
        ..Default::default()
    };
    let r = cut(&open, &one("plane", "z=7"), &opts).unwrap_or_else(|e| panic!("{e}"));
    assert!(r
        .warnings
        .iter()
        .any(|w| matches!(w, tessera_cut::CutWarning::OpenLoops { .. })));
    assert!(
        !r.warnings
            .iter()
            .any(|w| matches!(w, tessera_cut::CutWarning::Miss { .. })),
        "{:?}",
        r.warnings
    );
}

/// Named limits: a wave far finer than the chord tolerance or the model, and a radial count
/// whose cost explodes, are refused before any cutting, naming the limit.
#[test]
fn runaway_sets_are_refused_by_named_limits() {
    let m = demo::cube(20.0);
    let fine = cut(
        &m,
        &one("wave", "z:amplitude=1,wavelength=0.01"),
        &CutOptions::default(),
    )
    .unwrap_err();
    assert!(
        matches!(fine, CutError::SetLimit { limit, .. } if limit == tessera_cut::MIN_WAVELENGTH_CHORDS),
        "{fine}"
    );
    let big = demo::cube(1e6);
    let many = cut(
        &big,
        &one("wave", "z:amplitude=1,wavelength=100"),
        &CutOptions::default(),
    )
    .unwrap_err();
    assert!(
        matches!(many, CutError::SetLimit { limit, .. } if limit == tessera_cut::MAX_WAVE_PERIODS),
        "{many}"
    );
    let fine_sphere = demo::sphere(10.0, 512);
    let radial = cut(
        &fine_sphere,
        &one("radial", "z:100000"),
        &CutOptions::default(),
    )
    .unwrap_err();
    assert!(
        matches!(radial, CutError::SetLimit { limit, .. } if limit == tessera_cut::MAX_RADIAL_WORK),
        "{radial}"
    );
    assert!(!radial.to_string().contains("Some("), "{radial}");
}

/// A set some of whose surfaces miss while others cut is a cut (issue 12): the surfaces that
/// missed are named by a warning, the cells on both sides of each stay whole. A set missing
/// entirely is still refused (or, with `allow_miss`, a warning naming all its surfaces).
#[test]
fn a_set_that_partly_misses_cuts_and_names_the_misses() {
    let m = demo::cube(20.0);
    let misses = |r: &tessera_cut::CutResult| -> Vec<(usize, Vec<u32>)> {
        r.warnings
            .iter()
            .filter_map(|w| match w {
                tessera_cut::CutWarning::Miss { set, surfaces, .. } => {
                    Some((*set, surfaces.clone()))
                }
                _ => None,
            })
            .collect()
    };
    // offsets: the second plane lies above the cube
    let r = cut(&m, &one("offsets", "z:5,25"), &CutOptions::default()).unwrap();
    check_cut(&m, &r);
    assert_eq!(r.pieces.len(), 2);
    assert_eq!(misses(&r), vec![(0, vec![1])]);
    let text = r.warnings[0].to_string();
    assert!(text.contains("plane 2 of 2"), "{text}");
    // radial about an axis beside the cube: only the half-plane toward the cube cuts it
    let r = cut(&m, &one("radial", "30,0,0:z:4"), &CutOptions::default()).unwrap();
    check_cut(&m, &r);
    assert_eq!(r.pieces.len(), 2);
    let w = misses(&r);
    // the half-planes at 0°, 90° and 270° point away from the cube; the start plane (0° and
    // 180°) is one plane through the axis and cuts the cube on the 180° side
    assert_eq!(w, vec![(0, vec![1, 3])], "{:?}", r.warnings);
    // a later set that partly misses still cuts every cell of the earlier one
    let sets = [
        CutSet::parse("plane", "x=0").unwrap(),
        CutSet::parse("slabs", "z:2").unwrap(),
        CutSet::parse("offsets", "y:-5,15").unwrap(),
    ];
    let r = cut(&m, &sets, &CutOptions::default()).unwrap();
    check_cut(&m, &r);
    assert_eq!(r.pieces.len(), 8);
    assert_eq!(misses(&r), vec![(2, vec![1])]);
    // a set that misses entirely
    let e = cut(&m, &one("offsets", "z:30,40"), &CutOptions::default()).unwrap_err();
    assert!(matches!(e, CutError::Miss { set: 0, .. }), "{e}");
    let opts = CutOptions {
        allow_miss: true,
        ..Default::default()
    };
    let r = cut(&m, &one("offsets", "z:30,40"), &opts).unwrap();
    assert_eq!(r.pieces.len(), 1);
    assert_eq!(misses(&r), vec![(0, vec![0, 1])]);
}
