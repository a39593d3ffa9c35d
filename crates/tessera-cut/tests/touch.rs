//! Models that touch themselves exactly on a cutting surface: a vertex of one part lies on
//! an edge (or face) of another part, and the surface passes through that point, so the
//! cross-section loops touch there (issue 12). The cut inserts the touching vertex into the
//! other loop's edge on both sides and caps the touching region: every piece closed as
//! written, volumes adding up. And walls a hair apart cut by curved surfaces: their loops
//! come closer than the chords' sagitta, cross in the cap's chart, and are told apart by
//! refining the model around the crossings. `TESSERA_PROPTEST_CASES=N` sets the case count
//! (default 24).

use crate::util::check_pieces;
use proptest::prelude::*;
use tessera_cut::{cut, CutOptions, CutSet};
use tessera_mesh::{Mesh, WrittenCheck};

/// An axis-aligned box `[lo, hi]`, outward, 12 triangles; each face split along the diagonal
/// from its lowest corner (so a plane crosses a face's diagonal at a point the test knows).
fn boxm(lo: [f64; 3], hi: [f64; 3]) -> Mesh {
    let c = |i: usize| {
        [
            if i & 1 == 0 { lo[0] } else { hi[0] },
            if i & 2 == 0 { lo[1] } else { hi[1] },
            if i & 4 == 0 { lo[2] } else { hi[2] },
        ]
    };
    let positions = (0..8).map(c).collect();
    // quads outward (counter-clockwise seen from outside)
    let quads = [
        [0, 2, 3, 1], // z = lo
        [4, 5, 7, 6], // z = hi
        [0, 1, 5, 4], // y = lo
        [2, 6, 7, 3], // y = hi
        [0, 4, 6, 2], // x = lo
        [1, 3, 7, 5], // x = hi
    ];
    let mut triangles = Vec::new();
    for q in quads {
        triangles.push([q[0], q[1], q[2]]);
        triangles.push([q[0], q[2], q[3]]);
    }
    Mesh {
        positions,
        triangles,
        face_tags: None,
    }
}

/// An octahedron with centre `c` and half-diagonals `r` along x, y and z, outward.
fn octahedron(c: [f64; 3], r: [f64; 3]) -> Mesh {
    let positions = vec![
        [c[0] + r[0], c[1], c[2]],
        [c[0] - r[0], c[1], c[2]],
        [c[0], c[1] + r[1], c[2]],
        [c[0], c[1] - r[1], c[2]],
        [c[0], c[1], c[2] + r[2]],
        [c[0], c[1], c[2] - r[2]],
    ];
    let mut triangles = Vec::new();
    for (x, y) in [(0u32, 2u32), (2, 1), (1, 3), (3, 0)] {
        triangles.push([x, y, 4]);
        triangles.push([y, x, 5]);
    }
    Mesh {
        positions,
        triangles,
        face_tags: None,
    }
}

/// A prism over the convex polygon `poly` (counter-clockwise in x, y) from `z0` to `z1`,
/// outward; the side quads split along the diagonal from their lower first corner.
fn prism(poly: &[[f64; 2]], z0: f64, z1: f64) -> Mesh {
    let n = poly.len() as u32;
    let mut positions: Vec<[f64; 3]> = poly.iter().map(|p| [p[0], p[1], z0]).collect();
    positions.extend(poly.iter().map(|p| [p[0], p[1], z1]));
    let mut triangles = Vec::new();
    for i in 1..n - 1 {
        triangles.push([0, i + 1, i]);
        triangles.push([n, n + i, n + i + 1]);
    }
    for i in 0..n {
        let j = (i + 1) % n;
        triangles.push([i, j, n + j]);
        triangles.push([i, n + j, n + i]);
    }
    Mesh {
        positions,
        triangles,
        face_tags: None,
    }
}

/// A square prism standing on its edge: its vertical edge at (x, y) touches whatever lies
/// at x' < x, its faces at 45° (so they are coplanar with no axis-aligned face).
fn diamond(x: f64, y: f64, d: f64, z0: f64, z1: f64) -> Mesh {
    prism(
        &[[x, y], [x + d, y - d], [x + 2.0 * d, y], [x + d, y + d]],
        z0,
        z1,
    )
}

/// The meshes side by side (separate vertices: closed over indices, touching as written).
fn join(parts: &[Mesh]) -> Mesh {
    let mut m = Mesh::default();
    for p in parts {
        let base = m.positions.len() as u32;
        m.positions.extend_from_slice(&p.positions);
        m.triangles.extend(
            p.triangles
                .iter()
                .map(|t| [t[0] + base, t[1] + base, t[2] + base]),
        );
    }
    m
}

fn set(kind: &str, text: String) -> CutSet {
    CutSet::parse(kind, &text).unwrap_or_else(|e| panic!("{kind} {text}: {e}"))
}

/// Every piece closed as written, volumes adding up (and the other invariants of
/// [`check_pieces`]); returns the number of pieces.
fn cut_closed(name: &str, m: &Mesh, sets: &[CutSet]) -> usize {
    let r = cut(m, sets, &CutOptions::default()).unwrap_or_else(|e| panic!("{name}: {e}"));
    check_pieces(m, &r);
    for (i, p) in r.pieces.iter().enumerate() {
        let w = WrittenCheck::of(&p.mesh);
        assert!(w.closed, "{name}: piece {i}: {}", w.defects());
    }
    r.pieces.len()
}

/// A diamond prism's vertical edge lies in box A's side face x = 10: a plane z = h crosses
/// the contact, and the prism's cut vertex lies on A's loop edge (the teapot's refusal under
/// `radial z:4`).
#[test]
fn box_edge_on_a_face_cut_across_the_contact() {
    let m = join(&[
        boxm([0.0, 0.0, 0.0], [10.0, 10.0, 10.0]),
        diamond(10.0, 3.0, 2.0, 0.0, 10.0),
    ]);
    assert!(tessera_mesh::topology::check_closed(&m).is_ok());
    // before: "a cross-section vertex (10, 3, 4) lies on the loop edge ... (self-contact)"
    assert_eq!(cut_closed("z=4", &m, &[set("plane", "z=4".into())]), 4);
    // several planes at once, and a set whose planes all cross the contact
    assert_eq!(cut_closed("slabs", &m, &[set("slabs", "z:3".into())]), 6);
    // then across the prism too
    let n = cut_closed(
        "z=4 then x=12",
        &m,
        &[set("plane", "z=4".into()), set("plane", "x=12".into())],
    );
    assert_eq!(n, 6);
}

/// An octahedron whose tip touches a box's side face, cut through the tip: the tip is a
/// vertex of the octahedron's loop lying in the middle of the box's loop edge.
#[test]
fn vertex_touching_a_face_cut_through_the_vertex() {
    let m = join(&[
        boxm([0.0, 0.0, 0.0], [10.0, 10.0, 10.0]),
        octahedron([13.0, 3.0, 6.0], [3.0, 2.0, 2.0]),
    ]);
    assert_eq!(cut_closed("z=6", &m, &[set("plane", "z=6".into())]), 4);
    // the same through a radial set whose half-plane at 0° holds the tip
    let n = cut_closed("radial", &m, &[set("radial", "10,3,0:z:4".into())]);
    assert!(n >= 4, "{n}");
}

/// A cut by a curved set: every piece closed as written, volumes adding up.
fn curved_closed(name: &str, m: &Mesh, kind: &str, text: String) -> usize {
    cut_closed(&format!("{name} {kind} {text}"), m, &[set(kind, text)])
}

/// Two boxes one above the other with a gap far thinner than the chords' sagitta (the
/// 449816 upload: two walls 8e-5 mm apart), cut by a sphere and a cylinder crossing the gap:
/// the two loops on the facing faces are closer than the chords can tell apart, so they
/// cross in the cap's chart until the model is refined around the crossings.
#[test]
fn walls_closer_than_the_chords_are_told_apart() {
    let g = 8e-5;
    let m = join(&[
        boxm([0.0, 0.0, 0.0], [20.0, 20.0, 10.0]),
        boxm([0.3, 0.1, 10.0 + g], [20.3, 20.1, 20.0]),
    ]);
    // a sphere around the gap, poking out of the boxes' sides; a vertical cylinder through
    // both boxes (its loops on the gap's two faces: circles 8e-5 apart)
    assert_eq!(
        curved_closed("gap", &m, "sphere", "10,10,10:r=10.75".into()),
        4
    );
    assert_eq!(
        curved_closed("gap", &m, "cylinder", "10,10,0:z:r=6".into()),
        4
    );
}

proptest! {
    #![proptest_config(ProptestConfig {
        cases: std::env::var("TESSERA_PROPTEST_CASES")
            .ok()
            .and_then(|s| s.parse().ok())
            .unwrap_or(24),
        ..ProptestConfig::default()
    })]

    /// Two boxes touching along a vertical segment of A's side face, in any place along the
    /// face, cut by a horizontal plane at any height through the contact, or by slabs: closed
    /// pieces, volumes adding up. The contact point is a cut vertex of B lying on A's loop
    /// edge, or (when it falls on A's face diagonal) a copy of A's own cut vertex.
    #[test]
    fn boxes_touching_along_a_line(y0 in 1u32..19, h in 1u32..19, n in 2u32..5) {
        let (y0, h) = (y0 as f64 * 0.5, h as f64 * 0.5);
        let m = join(&[
            boxm([0.0, 0.0, 0.0], [10.0, 10.0, 10.0]),
            diamond(10.0, y0, 1.5, 0.0, 10.0),
        ]);
        prop_assert_eq!(cut_closed("plane", &m, &[set("plane", format!("z={h}"))]), 4);
        cut_closed("slabs", &m, &[set("slabs", format!("z:{n}"))]);
    }

    /// An octahedron whose tip touches a box's face at any point of it, cut by the horizontal
    /// plane through the tip (a vertex in the cutting plane lying on the other loop's edge).
    #[test]
    fn vertex_touching_a_face(y in 1u32..19, z in 1u32..19, r in 1u32..4) {
        let (y, z, r) = (y as f64 * 0.5, z as f64 * 0.5, r as f64);
        let m = join(&[
            boxm([0.0, 0.0, 0.0], [10.0, 10.0, 10.0]),
            octahedron([10.0 + r, y, z], [r, r, r]),
        ]);
        prop_assert_eq!(cut_closed("plane", &m, &[set("plane", format!("z={z}"))]), 4);
    }

}

proptest! {
    #![proptest_config(ProptestConfig {
        cases: std::env::var("TESSERA_PROPTEST_CASES")
            .ok()
            .and_then(|s| s.parse().ok())
            .unwrap_or(8),
        ..ProptestConfig::default()
    })]

    /// The gap of [`walls_closer_than_the_chords_are_told_apart`] 1e-3 or 1e-4 mm wide, cut
    /// by a sphere or a cylinder of any radius crossing it (8 cases by default: each refines
    /// the model to some 10⁵ triangles around the gap).
    #[test]
    fn walls_a_hair_apart_cut_by_curved_surfaces(
        e in 3u32..5,
        r in 3u32..9,
        cyl in any::<bool>(),
    ) {
        let g = 10f64.powi(-(e as i32));
        let m = join(&[
            boxm([0.0, 0.0, 0.0], [20.0, 20.0, 10.0]),
            boxm([0.3, 0.1, 10.0 + g], [20.3, 20.1, 20.0]),
        ]);
        let (kind, text) = if cyl {
            ("cylinder", format!("10,10,0:z:r={}", r as f64 + 0.25))
        } else {
            // around the gap, poking out of the boxes' sides
            ("sphere", format!("10,10,10:r={}", 10.25 + r as f64 / 4.0))
        };
        prop_assert_eq!(curved_closed("gap", &m, kind, text), 4);
    }
}
