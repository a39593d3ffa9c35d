//! Construction on a curved cap: one connector's outline draped onto the cap's triangles, and
//! the connector's wall and end sharing the draped outline's vertices.
//!
//! A curved cap is a triangulated surface (a cylinder, sphere or wave refined to the cut's
//! chord tolerance), not a plane, so the planar construction ([`crate::build`]: re-triangulate
//! the cap's loops in its plane) would move the surface. Here the connector's axis is the
//! surface normal at its centre and its frame is the tangent plane there ([`Frame`]); the cap
//! faces near the outline (the *patch*: those whose projection meets a disc 5 % wider than the
//! outline, near in 3D and facing along the normal) are projected onto the tangent plane, and
//! the outline (the connector's first ring, a regular polygon) is inserted **into those
//! triangles**: every place an outline edge crosses a patch edge becomes a vertex (on that
//! edge, in 3D at its parameter), every outline corner is lifted onto the plane of the patch
//! triangle it lies in, and the patch is re-triangulated by Tessera's constrained Delaunay
//! triangulation with every patch edge (split at the crossings) and every outline edge as a
//! constraint. Each new triangle therefore lies inside one old triangle, on its plane: **the
//! surface outside the outline is exactly the old one** (so the piece's volume changes by
//! exactly the connector's own volume, which is returned), and no face of the piece outside the
//! patch is touched.
//!
//! The wall: the draped outline (the polygon's corners and the crossing points, in order)
//! joins the connector's second ring by a fan per polygon side (the points of one side all lie
//! in that side's plane, so a peg's walls stay flat and exactly the clearance from its hole's);
//! the further rings are quad strips and the end a fan, as on planar caps. The rings below the
//! first are planar, at their depth below the tangent plane at the centre.
//!
//! Guarantees: the result is checked closed locally (as in [`crate::build`]: the new faces use
//! no directed edge twice and leave open exactly the removed faces' boundary). Errors, in
//! words, when the patch does not project one-to-one onto the tangent plane, when an outline
//! corner falls exactly on a cap edge or vertex (the caller may turn the outline and retry),
//! or when the outline is not inside the patch.
//!
//! Complexity: O(c) to find the patch among the c cap faces, O(s·e) crossing tests for the s
//! outline sides and e patch edges, the patch's triangulation (twice: once to keep the cap
//! outside the outline, once to read the surface inside it for the volume).

use crate::build::{boundary_edges, cap_faces, check_patch_closes, CapPatch, Feature};
use crate::geom::{self, Frame};
use rustc_hash::{FxHashMap, FxHashSet};
use tessera_cut::{cap::chain_loops, FaceOrigin, OriginCode, Piece, Side};
use tessera_triangulate::predicates::{orient2d, Sign};
use tessera_triangulate::Cdt;

/// A connector draped on a curved cap: the change to its piece and the connector's own volume.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Draped {
    /// The change ([`crate::build::apply_patches`] applies it).
    pub patch: CapPatch,
    /// The piece's volume after minus before (negative for a hole, positive for a peg): the
    /// volume between the connector's walls and end and the cap's surface inside the outline.
    pub volume: f64,
}

/// Corner `i` of a ring of apothem `a` of `f` (as [`crate::build`] makes them).
fn corner(f: &Feature, a: f64, i: u32) -> [f64; 2] {
    let n = f.profile.sides as f64;
    let r = a / (std::f64::consts::PI / n).cos();
    let th = f.angle + std::f64::consts::TAU * i as f64 / n;
    [f.center[0] + r * th.cos(), f.center[1] + r * th.sin()]
}

fn cross2(a: [f64; 2], b: [f64; 2]) -> f64 {
    a[0] * b[1] - a[1] * b[0]
}

fn sub2(a: [f64; 2], b: [f64; 2]) -> [f64; 2] {
    [a[0] - b[0], a[1] - b[1]]
}

/// Signed volume of the tetrahedron (o, a, b, c), times 6.
fn tet6(o: [f64; 3], t: [[f64; 3]; 3]) -> f64 {
    let (a, b, c) = (geom::sub(t[0], o), geom::sub(t[1], o), geom::sub(t[2], o));
    geom::dot(a, geom::cross(b, c))
}

/// The cap faces of `piece` under the outline of `feat` (see the module docs): projected
/// onto `frame`, they meet the disc of radius `reach` around the centre, lie within `3·reach`
/// of it in 3D and face along the frame's normal. Errors when a face that near faces away.
pub(crate) fn patch_faces(
    piece: &Piece,
    faces: &[usize],
    frame: &Frame,
    center: [f64; 2],
    reach: f64,
) -> Result<Vec<usize>, String> {
    let m = &piece.mesh;
    let c3 = frame.point(center, 0.0);
    let mut out = Vec::new();
    for &f in faces {
        let t = m.triangles[f].map(|v| m.positions[v as usize]);
        if geom::point_tri_distance(c3, t) > 3.0 * reach {
            continue;
        }
        let q = t.map(|p| frame.chart(p));
        let lo = [0, 1].map(|k| q.iter().map(|p| p[k]).fold(f64::INFINITY, f64::min));
        let hi = [0, 1].map(|k| q.iter().map(|p| p[k]).fold(f64::NEG_INFINITY, f64::max));
        if (0..2).any(|k| lo[k] > center[k] + reach || hi[k] < center[k] - reach) {
            continue;
        }
        if crate::build::point_tri_distance2_2d(center, q) >= reach * reach {
            continue;
        }
        if orient2d(q[0], q[1], q[2]) != Sign::Positive {
            return Err(
                "the cap folds under the connector (it does not face along its axis)".into(),
            );
        }
        out.push(f);
    }
    Ok(out)
}

/// Drapes `feat` (its centre in `frame`'s chart, `frame` the tangent plane with its normal
/// out of the piece) onto cap `(set, plane, side)` of `piece` (see the module docs).
pub(crate) fn drape(
    piece: &Piece,
    set: u16,
    plane: u32,
    side: Side,
    frame: &Frame,
    feat: &Feature,
) -> Result<Draped, String> {
    let mesh = &piece.mesh;
    let prof = &feat.profile;
    let n = prof.sides;
    if prof.rings.len() < 2 || n < 3 {
        return Err("a connector needs at least two rings of three corners".into());
    }
    let a0 = prof.rings[0].1;
    let r0 = a0 / (std::f64::consts::PI / n as f64).cos();
    let faces = cap_faces(piece, set, plane, side);
    let near = patch_faces(piece, &faces, frame, feat.center, 1.05 * r0 + 1e-6)?;
    if near.is_empty() {
        return Err("no cap faces under the connector".into());
    }
    let old_boundary = boundary_edges(mesh, &near);
    if !chain_loops(&old_boundary).open.is_empty() {
        return Err("the cap's faces under the connector do not close".into());
    }
    // local points: the patch's vertices, then the outline's corners, then the crossings
    let mut local: FxHashMap<u32, u32> = FxHashMap::default();
    let mut pts: Vec<[f64; 2]> = Vec::new();
    let mut p3: Vec<[f64; 3]> = Vec::new();
    let mut global: Vec<Option<u32>> = Vec::new();
    for &f in &near {
        for &v in &mesh.triangles[f] {
            local.entry(v).or_insert_with(|| {
                pts.push(frame.chart(mesh.positions[v as usize]));
                p3.push(mesh.positions[v as usize]);
                global.push(Some(v));
                (pts.len() - 1) as u32
            });
        }
    }
    // undirected patch edges, with how often the patch uses them (1: its boundary)
    let mut edges: FxHashMap<(u32, u32), u32> = FxHashMap::default();
    for &f in &near {
        let t = mesh.triangles[f].map(|v| local[&v]);
        for k in 0..3 {
            let (u, v) = (t[k], t[(k + 1) % 3]);
            *edges.entry((u.min(v), u.max(v))).or_insert(0) += 1;
        }
    }
    let mut edge_list: Vec<((u32, u32), u32)> = edges.into_iter().collect();
    edge_list.sort_unstable();
    // the outline's corners, lifted onto the patch triangle each lies in
    let corners: Vec<[f64; 2]> = (0..n).map(|i| corner(feat, a0, i)).collect();
    let first_corner = pts.len() as u32;
    for &c in &corners {
        let mut lifted = None;
        for &f in &near {
            let t = mesh.triangles[f].map(|v| local[&v] as usize);
            let q = t.map(|i| pts[i]);
            let s = [0, 1, 2].map(|k| orient2d(q[k], q[(k + 1) % 3], c));
            if s.contains(&Sign::Negative) {
                continue;
            }
            if s.contains(&Sign::Zero) {
                return Err("a connector corner lies on a cap edge".into());
            }
            // barycentric coordinates in the chart, applied in 3D
            let area = cross2(sub2(q[1], q[0]), sub2(q[2], q[0]));
            let w1 = cross2(sub2(c, q[0]), sub2(q[2], q[0])) / area;
            let w2 = cross2(sub2(q[1], q[0]), sub2(c, q[0])) / area;
            let w0 = 1.0 - w1 - w2;
            let p = [0, 1, 2].map(|k| w0 * p3[t[0]][k] + w1 * p3[t[1]][k] + w2 * p3[t[2]][k]);
            lifted = Some(p);
            break;
        }
        let p = lifted.ok_or("the connector's outline leaves the cap")?;
        pts.push(c);
        p3.push(p);
        global.push(None);
    }
    // crossings of outline sides with patch edges (exact tests; a touch is refused)
    let mut on_side: Vec<Vec<(f64, u32)>> = vec![Vec::new(); n as usize];
    let mut on_edge: Vec<Vec<(f64, u32)>> = vec![Vec::new(); edge_list.len()];
    for i in 0..n as usize {
        let (c0, c1) = (corners[i], corners[(i + 1) % n as usize]);
        for (e, &((u, v), _)) in edge_list.iter().enumerate() {
            let (pu, pv) = (pts[u as usize], pts[v as usize]);
            if pu[0].max(pv[0]) < c0[0].min(c1[0])
                || pu[0].min(pv[0]) > c0[0].max(c1[0])
                || pu[1].max(pv[1]) < c0[1].min(c1[1])
                || pu[1].min(pv[1]) > c0[1].max(c1[1])
            {
                continue;
            }
            let (o1, o2) = (orient2d(c0, c1, pu), orient2d(c0, c1, pv));
            let (o3, o4) = (orient2d(pu, pv, c0), orient2d(pu, pv, c1));
            let proper = o1 != Sign::Zero
                && o2 != Sign::Zero
                && o1 != o2
                && o3 != Sign::Zero
                && o4 != Sign::Zero
                && o3 != o4;
            if proper {
                if edge_list[e].1 < 2 {
                    return Err("the connector's outline leaves the cap".into());
                }
                let d = sub2(c1, c0);
                let g = sub2(pv, pu);
                let den = cross2(g, d);
                let s = cross2(sub2(c0, pu), d) / den; // along the edge
                let t = cross2(sub2(c0, pu), g) / den; // along the side
                let id = pts.len() as u32;
                pts.push([pu[0] + s * g[0], pu[1] + s * g[1]]);
                let (qu, qv) = (p3[u as usize], p3[v as usize]);
                p3.push([0, 1, 2].map(|k| qu[k] + s * (qv[k] - qu[k])));
                global.push(None);
                on_side[i].push((t, id));
                on_edge[e].push((s, id));
                continue;
            }
            // touching (not crossing) within both segments' spans: refused
            let touches = |a: Sign, b: Sign| a == Sign::Zero || b == Sign::Zero || a != b;
            if touches(o1, o2) && touches(o3, o4) && !(o1 == Sign::Zero && o2 == Sign::Zero) {
                return Err("a connector outline touches a cap edge at a point".into());
            }
            if o1 == Sign::Zero && o2 == Sign::Zero {
                return Err("a connector outline runs along a cap edge".into());
            }
        }
    }
    // the constraints: patch edges split at the crossings (interior ones twice, so they do
    // not toggle the parity), outline sides split at theirs
    let mut patch_cons: Vec<(u32, u32, u32)> = Vec::new();
    for (e, &((u, v), mult)) in edge_list.iter().enumerate() {
        let mut chain = vec![u];
        let mut xs = on_edge[e].clone();
        xs.sort_by(|a, b| a.0.total_cmp(&b.0));
        chain.extend(xs.iter().map(|x| x.1));
        chain.push(v);
        for w in chain.windows(2) {
            patch_cons.push((w[0], w[1], mult.min(2)));
        }
    }
    let mut top: Vec<Vec<u32>> = Vec::with_capacity(n as usize);
    for (i, side_pts) in on_side.iter_mut().enumerate() {
        side_pts.sort_by(|a, b| a.0.total_cmp(&b.0));
        let mut s = vec![first_corner + i as u32];
        s.extend(side_pts.iter().map(|x| x.1));
        s.push(first_corner + ((i + 1) % n as usize) as u32);
        top.push(s);
    }
    let cdt = |outline_times: u32, patch_times: Option<u32>| {
        let mut c = Cdt::new(&pts);
        for &(u, v, m) in &patch_cons {
            for _ in 0..patch_times.unwrap_or(m) {
                c.add_constraint(u, v);
            }
        }
        for s in &top {
            for w in s.windows(2) {
                for _ in 0..outline_times {
                    c.add_constraint(w[0], w[1]);
                }
            }
        }
        c.build()
    };
    let outside = cdt(1, None)
        .map_err(|e| format!("the cap cannot be triangulated around the connector: {e}"))?;
    let inside = cdt(1, Some(2))
        .map_err(|e| format!("the cap cannot be triangulated inside the connector: {e}"))?;
    if outside.triangulation.triangles != inside.triangulation.triangles
        || outside
            .triangulation
            .merged
            .iter()
            .enumerate()
            .any(|(i, &k)| k as usize != i)
    {
        return Err("the connector's outline meets a cap vertex".into());
    }
    // new vertices: the corners and crossings, then the rings below the first
    let base = mesh.positions.len() as u32;
    let mut positions: Vec<[f64; 3]> = Vec::new();
    let id_of = |l: u32, positions: &mut Vec<[f64; 3]>, map: &mut FxHashMap<u32, u32>| match global
        [l as usize]
    {
        Some(g) => g,
        None => *map.entry(l).or_insert_with(|| {
            positions.push(p3[l as usize]);
            base + positions.len() as u32 - 1
        }),
    };
    let mut new_ids: FxHashMap<u32, u32> = FxHashMap::default();
    let cap_tris: Vec<[u32; 3]> = outside
        .inside_triangles()
        .into_iter()
        .map(|t| t.map(|l| id_of(l, &mut positions, &mut new_ids)))
        .collect();
    let top_ring: Vec<Vec<u32>> = top
        .iter()
        .map(|s| {
            s.iter()
                .map(|&l| id_of(l, &mut positions, &mut new_ids))
                .collect()
        })
        .collect();
    let mut rings: Vec<Vec<u32>> = Vec::new();
    for &(t, a) in &prof.rings[1..] {
        let mut ring = Vec::with_capacity(n as usize);
        for i in 0..n {
            ring.push(base + positions.len() as u32);
            positions.push(frame.point(corner(feat, a, i), t));
        }
        rings.push(ring);
    }
    // the draped outline must stay on the cap's side of the second ring (a cap curving more
    // than that under the connector would fold its wall)
    let t1 = prof.rings[1].0;
    let o = frame.point(feat.center, 0.0);
    for s in &top {
        for &l in s {
            let t = geom::dot(geom::sub(p3[l as usize], o), frame.n);
            if (t - t1) * t1.signum() >= 0.0 {
                return Err(format!(
                    "the cap curves {:.2} mm under the connector's outline, more than its first \
                     ring's {:.2} mm",
                    t.abs(),
                    t1.abs()
                ));
            }
        }
    }
    // the cap must run along the outline's sides backward (c_{i+1} → c_i) or forward
    let cap_edges: FxHashSet<(u32, u32)> = cap_tris
        .iter()
        .flat_map(|t| [(t[0], t[1]), (t[1], t[2]), (t[2], t[0])])
        .collect();
    let (s0, s1) = (top_ring[0][0], top_ring[0][1]);
    let backward = cap_edges.contains(&(s1, s0));
    let forward = cap_edges.contains(&(s0, s1));
    if backward == forward {
        return Err("the connector's outline is not an edge of the new cap".into());
    }
    let mut wall: Vec<[u32; 3]> = Vec::new();
    let r1 = &rings[0];
    for (i, s) in top_ring.iter().enumerate() {
        let j = (i + 1) % n as usize;
        for w in s.windows(2) {
            wall.push([w[0], w[1], r1[i]]);
        }
        wall.push([s[s.len() - 1], r1[j], r1[i]]);
    }
    for w in rings.windows(2) {
        let (q0, q1) = (&w[0], &w[1]);
        for i in 0..n as usize {
            let j = (i + 1) % n as usize;
            wall.push([q0[i], q0[j], q1[j]]);
            wall.push([q0[i], q1[j], q1[i]]);
        }
    }
    if let Some(last) = rings.last() {
        for i in 1..last.len() - 1 {
            wall.push([last[0], last[i], last[i + 1]]);
        }
    }
    if forward {
        for t in &mut wall {
            t.swap(1, 2);
        }
    }
    // the connector's volume: its walls and end against the surface inside the outline
    let pos = |v: u32| -> [f64; 3] {
        if v >= base {
            positions[(v - base) as usize]
        } else {
            mesh.positions[v as usize]
        }
    };
    let walls6: f64 = wall.iter().map(|t| tet6(o, t.map(pos))).sum();
    let inner6: f64 = inside
        .inside_triangles()
        .iter()
        .map(|t| tet6(o, t.map(|l| p3[l as usize])))
        .sum();
    let volume = (walls6 - inner6) / 6.0;
    let cap_code = OriginCode::pack(FaceOrigin::Cap { set, plane, side });
    let code = OriginCode::pack(FaceOrigin::Connector {
        connector: feat.index,
    });
    let mut triangles = cap_tris;
    let mut origins = vec![cap_code; triangles.len()];
    origins.extend(std::iter::repeat(code).take(wall.len()));
    triangles.extend(wall);
    check_patch_closes(&triangles, old_boundary)?;
    let mut removed: Vec<u32> = near.iter().map(|&f| f as u32).collect();
    removed.sort_unstable();
    Ok(Draped {
        patch: CapPatch {
            removed,
            positions,
            triangles,
            origins,
        },
        volume,
    })
}
