//! Construction: a cap re-triangulated around connector outlines, and the connectors' walls
//! and ends sharing its vertices; pins as closed solids of their own.
//!
//! [`build_on_cap`] takes the faces of one cap of a piece (one cutting set, plane and side),
//! reads their boundary loops (the edges used once among them: exactly the edges shared with
//! the rest of the piece), adds each connector's outline (a regular polygon on the cap's
//! plane) as a further loop, and triangulates the loops with
//! [`tessera_triangulate::triangulate_loops`] (crossing parity makes every outline a hole in
//! the cap). The connector's wall is a strip of quads from ring to ring of its
//! [`Profile`](crate::spec::Profile) and its end a fan, both oriented against the edges the
//! cap uses, so the piece stays closed: the cap's boundary edges are untouched, each outline
//! edge is used once by the cap and once, reversed, by the wall, and each further ring edge by
//! two strips (or a strip and the end) in opposite directions. No other face of the piece is
//! touched. Only the cap faces near the outlines are re-triangulated ([`patch_cap`]: those
//! within 5 % of an outline's radius; the loops are their union's boundary), with the whole
//! cap as the fallback. The result is checked closed before it is returned, locally: for a
//! closed piece, the new faces must use no directed edge twice and leave unmatched exactly the
//! removed faces' boundary edges (O(patch), not O(piece)).
//!
//! Complexity: O(c) to find the c cap faces near the outlines, O(k log k) for the k vertices
//! of those faces' boundary and of the outlines (the triangulation), plus O(f) to copy the
//! piece's f faces once when the patches are applied ([`apply_patches`]).

use crate::geom::Frame;
use crate::spec::Profile;
use rustc_hash::{FxHashMap, FxHashSet};
use tessera_cut::{cap::chain_loops, engine::CAP_TAG, FaceOrigin, OriginCode, Piece, Side};
use tessera_mesh::Mesh;

/// One connector outline on a cap, in the cap's frame (see [`Frame`]).
#[derive(Clone, Debug, PartialEq)]
pub struct Feature {
    /// Centre in chart coordinates.
    pub center: [f64; 2],
    /// Angle (radians, in the chart) of the first polygon corner.
    pub angle: f64,
    /// The rings: `t < 0` goes into the piece (a hole), `t > 0` out of it (a peg).
    pub profile: Profile,
    /// Connector index (the faces' provenance).
    pub index: u32,
}

/// Corner `i` of a ring of apothem `a` around `f`.
fn corner(f: &Feature, a: f64, i: u32) -> [f64; 2] {
    let n = f.profile.sides as f64;
    let r = a / (std::f64::consts::PI / n).cos();
    let th = f.angle + std::f64::consts::TAU * i as f64 / n;
    [f.center[0] + r * th.cos(), f.center[1] + r * th.sin()]
}

/// The faces of cap `(set, plane, side)` of a piece.
pub fn cap_faces(piece: &Piece, set: u16, plane: u32, side: Side) -> Vec<usize> {
    let want = OriginCode::pack(FaceOrigin::Cap { set, plane, side });
    (0..piece.origins.len())
        .filter(|&f| piece.origins[f] == want)
        .collect()
}

/// The boundary edges (used once among them) of the given faces.
pub fn boundary_edges(mesh: &Mesh, faces: &[usize]) -> Vec<(u32, u32)> {
    let mut set: FxHashSet<(u32, u32)> = FxHashSet::default();
    for &f in faces {
        let t = mesh.triangles[f];
        for k in 0..3 {
            let (u, v) = (t[k], t[(k + 1) % 3]);
            if !set.remove(&(v, u)) {
                set.insert((u, v));
            }
        }
    }
    let mut v: Vec<(u32, u32)> = set.into_iter().collect();
    v.sort_unstable();
    v
}

/// Strip and end faces of one connector whose rings are `rings` (vertex ids, the first on the
/// cap), oriented for a cap that uses the first ring's edges `r[i+1] → r[i]`.
fn tube(rings: &[Vec<u32>], close_end: bool) -> Vec<[u32; 3]> {
    let mut out = Vec::new();
    for w in rings.windows(2) {
        let (r0, r1) = (&w[0], &w[1]);
        let n = r0.len();
        for i in 0..n {
            let j = (i + 1) % n;
            out.push([r0[i], r0[j], r1[j]]);
            out.push([r0[i], r1[j], r1[i]]);
        }
    }
    if close_end {
        if let Some(last) = rings.last() {
            for i in 1..last.len().saturating_sub(1) {
                out.push([last[0], last[i], last[i + 1]]);
            }
        }
    }
    out
}

/// A piece's mesh and provenance after [`build_on_cap`].
pub type Built = (Mesh, Vec<OriginCode>);

/// A cap rebuilt around connectors, as a change to its piece: faces of the cap removed, new
/// vertices, new faces. [`apply_patches`] makes the piece from it (and from patches of the
/// piece's other caps, which touch other faces).
#[derive(Clone, Debug, PartialEq)]
pub struct CapPatch {
    /// The cap's faces removed (indices into the piece's faces), sorted.
    pub removed: Vec<u32>,
    /// The new vertices; in `triangles` they are numbered from the piece's vertex count.
    pub positions: Vec<[f64; 3]>,
    /// The new faces: the cap's replacement, then each connector's wall and end.
    pub triangles: Vec<[u32; 3]>,
    /// Their provenance (the cap's, or [`FaceOrigin::Connector`] with the feature's index).
    pub origins: Vec<OriginCode>,
}

/// Squared distance in the plane from `p` to the triangle `t` (0 inside).
pub(crate) fn point_tri_distance2_2d(p: [f64; 2], t: [[f64; 2]; 3]) -> f64 {
    let cross = |a: [f64; 2], b: [f64; 2], c: [f64; 2]| {
        (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0])
    };
    let s = [0, 1, 2].map(|i| cross(t[i], t[(i + 1) % 3], p));
    if s.iter().all(|&x| x >= 0.0) || s.iter().all(|&x| x <= 0.0) {
        return 0.0;
    }
    (0..3)
        .map(|i| {
            let (a, b) = (t[i], t[(i + 1) % 3]);
            let d = [b[0] - a[0], b[1] - a[1]];
            let l2 = d[0] * d[0] + d[1] * d[1];
            let u = if l2 > 0.0 {
                (((p[0] - a[0]) * d[0] + (p[1] - a[1]) * d[1]) / l2).clamp(0.0, 1.0)
            } else {
                0.0
            };
            let (x, y) = (a[0] + u * d[0] - p[0], a[1] + u * d[1] - p[1]);
            x * x + y * y
        })
        .fold(f64::INFINITY, f64::min)
}

/// Rebuilds cap `(set, plane, side)` of `piece` with the features (see the module docs) and
/// returns the change. Only the cap's faces within reach of a feature's outline are
/// re-triangulated (with the whole cap as the fallback when that local patch cannot be made),
/// so the cost follows the connectors, not the cap. `frame` is the cap's plane with its normal
/// pointing out of the piece. Errors (in words) when the cap's faces do not form closed loops,
/// when an outline crosses the cap's boundary or another outline, or when the result would
/// not be closed.
pub fn patch_cap(
    piece: &Piece,
    set: u16,
    plane: u32,
    side: Side,
    frame: &Frame,
    feats: &[Feature],
) -> Result<CapPatch, String> {
    let faces = cap_faces(piece, set, plane, side);
    if faces.is_empty() {
        return Err("the piece has no faces on this cap".into());
    }
    // the cap faces meeting a disc a little wider than each outline
    let mesh = &piece.mesh;
    let discs: Vec<([f64; 2], f64)> = feats
        .iter()
        .map(|f| {
            let n = f.profile.sides as f64;
            let a = f.profile.rings.first().map_or(0.0, |r| r.1);
            (f.center, 1.05 * a / (std::f64::consts::PI / n).cos() + 1e-6)
        })
        .collect();
    let near: Vec<usize> = faces
        .iter()
        .copied()
        .filter(|&f| {
            let t = mesh.triangles[f].map(|v| frame.chart(mesh.positions[v as usize]));
            discs.iter().any(|(c, r)| {
                // a box test first, then the distance
                (0..2).all(|k| {
                    t.iter().map(|q| q[k]).fold(f64::INFINITY, f64::min) < c[k] + r
                        && t.iter().map(|q| q[k]).fold(f64::NEG_INFINITY, f64::max) > c[k] - r
                }) && point_tri_distance2_2d(*c, t) < r * r
            })
        })
        .collect();
    if near.len() < faces.len() {
        if let Ok(p) = patch_faces(piece, &near, set, plane, side, frame, feats) {
            return Ok(p);
        }
    }
    patch_faces(piece, &faces, set, plane, side, frame, feats)
}

/// Closed, checked locally: the piece was closed, so it stays closed exactly when the new
/// faces use no directed edge twice and their unmatched edges are the removed faces'
/// boundary (`old_boundary`), in the same directions (the faces kept match those).
/// O(new faces + boundary) expected.
pub(crate) fn check_patch_closes(
    triangles: &[[u32; 3]],
    old_boundary: Vec<(u32, u32)>,
) -> Result<(), String> {
    let mut open: FxHashSet<(u32, u32)> = FxHashSet::default();
    let mut seen: FxHashSet<(u32, u32)> = FxHashSet::default();
    for t in triangles {
        for k in 0..3 {
            let e = (t[k], t[(k + 1) % 3]);
            if !seen.insert(e) {
                return Err(
                    "the piece would not be closed: an edge is used twice the same way".into(),
                );
            }
            if !open.remove(&(e.1, e.0)) {
                open.insert(e);
            }
        }
    }
    let old: FxHashSet<(u32, u32)> = old_boundary.into_iter().collect();
    if open != old {
        return Err("the piece would not be closed: the new cap does not meet the rest".into());
    }
    Ok(())
}

/// [`patch_cap`] on the given faces of the cap (their union must hold every outline).
fn patch_faces(
    piece: &Piece,
    faces: &[usize],
    set: u16,
    plane: u32,
    side: Side,
    frame: &Frame,
    feats: &[Feature],
) -> Result<CapPatch, String> {
    let mesh = &piece.mesh;
    if faces.is_empty() {
        return Err("no cap faces around the connectors".into());
    }
    let old_boundary = boundary_edges(mesh, faces);
    let loops = chain_loops(&old_boundary);
    if !loops.open.is_empty() {
        return Err("the cap's boundary does not close".into());
    }
    // every vertex of these faces must be a loop vertex (planar caps have no interior vertices)
    let on_loops: FxHashSet<u32> = loops.closed.iter().flatten().copied().collect();
    if faces
        .iter()
        .any(|&f| mesh.triangles[f].iter().any(|v| !on_loops.contains(v)))
    {
        return Err("the cap has vertices inside it (not a plain planar cap)".into());
    }
    let mut local: FxHashMap<u32, u32> = FxHashMap::default();
    let mut ids: Vec<u32> = Vec::new();
    let mut pts: Vec<[f64; 2]> = Vec::new();
    let mut lloops: Vec<Vec<u32>> = Vec::new();
    for l in &loops.closed {
        let mut ll = Vec::with_capacity(l.len());
        for &v in l {
            let id = *local.entry(v).or_insert_with(|| {
                ids.push(v);
                pts.push(frame.chart(mesh.positions[v as usize]));
                (ids.len() - 1) as u32
            });
            ll.push(id);
        }
        lloops.push(ll);
    }
    // new vertices: every ring of every feature, numbered after the piece's
    let base = mesh.positions.len() as u32;
    let mut positions: Vec<[f64; 3]> = Vec::new();
    let mut rings_of: Vec<Vec<Vec<u32>>> = Vec::with_capacity(feats.len());
    for f in feats {
        let mut rings = Vec::new();
        for (j, &(t, a)) in f.profile.rings.iter().enumerate() {
            let mut ring = Vec::with_capacity(f.profile.sides as usize);
            let mut lring = Vec::new();
            for i in 0..f.profile.sides {
                let c = corner(f, a, i);
                let v = base + positions.len() as u32;
                positions.push(frame.point(c, t));
                ring.push(v);
                if j == 0 {
                    ids.push(v);
                    pts.push(c);
                    lring.push((ids.len() - 1) as u32);
                }
            }
            if j == 0 {
                lloops.push(lring);
            }
            rings.push(ring);
        }
        rings_of.push(rings);
    }
    let tris = tessera_triangulate::triangulate_loops(&pts, &lloops)
        .map_err(|e| format!("the cap cannot be triangulated around the connectors: {e}"))?;
    // counter-clockwise in the frame's chart faces along its normal: out of the piece
    let cap_tris: Vec<[u32; 3]> = tris
        .iter()
        .map(|t| [ids[t[0] as usize], ids[t[1] as usize], ids[t[2] as usize]])
        .collect();
    let cap_edges: FxHashSet<(u32, u32)> = cap_tris
        .iter()
        .flat_map(|t| [(t[0], t[1]), (t[1], t[2]), (t[2], t[0])])
        .collect();
    let cap_code = OriginCode::pack(FaceOrigin::Cap { set, plane, side });
    let mut triangles = cap_tris.clone();
    let mut origins = vec![cap_code; cap_tris.len()];
    for (f, rings) in feats.iter().zip(&rings_of) {
        let r0 = &rings[0];
        // the tube below assumes the cap runs r0[i+1] → r0[i]
        let backward = cap_edges.contains(&(r0[1], r0[0]));
        let forward = cap_edges.contains(&(r0[0], r0[1]));
        if backward == forward {
            return Err("a connector outline is not an edge of the new cap".into());
        }
        let code = OriginCode::pack(FaceOrigin::Connector { connector: f.index });
        for mut t in tube(rings, true) {
            if forward {
                t.swap(1, 2);
            }
            triangles.push(t);
            origins.push(code);
        }
    }
    check_patch_closes(&triangles, old_boundary)?;
    let mut removed: Vec<u32> = faces.iter().map(|&f| f as u32).collect();
    removed.sort_unstable();
    Ok(CapPatch {
        removed,
        positions,
        triangles,
        origins,
    })
}

/// The piece with its caps' patches applied (patches of different caps of the piece, each
/// made by [`patch_cap`] on the piece as given): the faces kept, in order, then each patch's
/// new faces, in order; each patch's new vertices appended in turn. O(F) for F faces.
pub fn apply_patches(piece: &Piece, patches: &[&CapPatch]) -> Built {
    let mesh = &piece.mesh;
    let base = mesh.positions.len() as u32;
    let mut gone = vec![false; mesh.triangles.len()];
    for p in patches {
        for &f in &p.removed {
            gone[f as usize] = true;
        }
    }
    let added: usize = patches.iter().map(|p| p.triangles.len()).sum();
    let mut triangles: Vec<[u32; 3]> = Vec::with_capacity(mesh.triangles.len() + added);
    let mut origins: Vec<OriginCode> = Vec::with_capacity(triangles.capacity());
    let mut tags: Option<Vec<u32>> = mesh
        .face_tags
        .as_ref()
        .map(|_| Vec::with_capacity(triangles.capacity()));
    for (f, t) in mesh.triangles.iter().enumerate() {
        if gone[f] {
            continue;
        }
        triangles.push(*t);
        origins.push(piece.origins[f]);
        if let (Some(out), Some(src)) = (tags.as_mut(), mesh.face_tags.as_ref()) {
            out.push(src[f]);
        }
    }
    let mut positions = mesh.positions.clone();
    for p in patches {
        // this patch's new vertices were numbered from `base`
        let first = positions.len() as u32;
        positions.extend_from_slice(&p.positions);
        for t in &p.triangles {
            triangles.push(t.map(|v| if v >= base { v - base + first } else { v }));
        }
        origins.extend_from_slice(&p.origins);
        if let Some(out) = tags.as_mut() {
            out.extend(std::iter::repeat(CAP_TAG).take(p.triangles.len()));
        }
    }
    (
        Mesh {
            positions,
            triangles,
            face_tags: tags,
        },
        origins,
    )
}

/// Rebuilds cap `(set, plane, side)` of `piece` with the features: [`patch_cap`] applied
/// ([`apply_patches`]). The piece's other faces come first, in order, then the new ones.
pub fn build_on_cap(
    piece: &Piece,
    set: u16,
    plane: u32,
    side: Side,
    frame: &Frame,
    feats: &[Feature],
) -> Result<Built, String> {
    let p = patch_cap(piece, set, plane, side, frame, feats)?;
    Ok(apply_patches(piece, &[&p]))
}

/// The walls and floor of a hole (or peg) `profile` at `center` of `frame`, as triangles
/// (for distance checks; orientation not meaningful).
pub fn hole_triangles(
    frame: &Frame,
    center: [f64; 2],
    angle: f64,
    profile: &Profile,
) -> Vec<[[f64; 3]; 3]> {
    let m = pin_mesh(frame, center, angle, profile, 0.0);
    (0..m.triangles.len()).map(|t| m.corners(t)).collect()
}

/// A pin: the closed solid of `profile` (from `t = 0` to its last ring) around `center` of
/// `frame`, starting `start` along its normal. Faces oriented outward.
pub fn pin_mesh(
    frame: &Frame,
    center: [f64; 2],
    angle: f64,
    profile: &Profile,
    start: f64,
) -> Mesh {
    let f = Feature {
        center,
        angle,
        profile: profile.clone(),
        index: 0,
    };
    let mut positions = Vec::new();
    let mut rings = Vec::new();
    for &(t, a) in &profile.rings {
        let mut ring = Vec::new();
        for i in 0..profile.sides {
            ring.push(positions.len() as u32);
            positions.push(frame.point(corner(&f, a, i), start + t));
        }
        rings.push(ring);
    }
    let mut triangles = tube(&rings, true);
    let first = &rings[0];
    for i in 1..first.len().saturating_sub(1) {
        triangles.push([first[0], first[i + 1], first[i]]);
    }
    let mut m = Mesh {
        positions,
        triangles,
        face_tags: None,
    };
    if m.volume() < 0.0 {
        for t in &mut m.triangles {
            t.swap(1, 2);
        }
    }
    m
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::spec::{ConnectorSpec, Side as Part};

    #[test]
    fn pin_is_closed_with_its_profile_volume() {
        let s = ConnectorSpec::parse("dowel:d=5,depth=6").unwrap();
        let p = s.parts();
        let prof = p.pin.unwrap();
        let f = Frame::new([0.0, 0.0, 1.0], 10.0);
        let m = pin_mesh(&f, [3.0, 4.0], 0.3, &prof, -6.0);
        assert!(tessera_mesh::topology::check_closed(&m).is_ok());
        assert!((m.volume() - prof.volume()).abs() < 1e-9 * prof.volume());
        let b = m.bbox();
        assert!((b.min[2] - 4.0).abs() < 1e-12 && (b.max[2] - 16.0).abs() < 1e-12);
        let Part::Hole(h) = p.negative else {
            panic!("dowel holes")
        };
        assert!(h.volume() > 0.0);
    }
}
