//! Narrow phase: the exact intersection of two triangles, as two shared point keys.
//!
//! Every sign comes from the exact predicates ([`crate::predicates`]); only the positions of
//! new points are computed in `f64`, once per point *key*, so every triangle that needs a point
//! gets the same vertex. A point key names what a point is, not where it is:
//!
//! - `V(v)`: an input vertex (a vertex lying on the other triangle);
//! - `EF(e, f)`: input edge `e` crossing the interior of face `f`;
//! - `EE(e, g)`: two input edges crossing each other (non-coplanar edges meeting at a point,
//!   or coplanar edges crossing);
//! - three faces' planes meeting at one point are found later, in [`crate::arrange`], where
//!   two intersection curves cross inside a face (keyed by the three cluster representatives).
//!
//! For a pair `A, B` that is not coplanar, A's intersection with B's plane is a segment whose
//! endpoints are vertices of A on the plane or edges of A crossing it (signs of `orient3d`);
//! each endpoint lies inside, on the boundary of, or outside B (signs of `orient3d` of the edge
//! against B's edges, or `orient2d` in B's plane for a vertex). The endpoints of both triangles
//! that lie in the other one are the intersection segment's endpoints; an endpoint on the
//! other's boundary gets the key both sides agree on (`EE` or `V`). Pairs touching on one side
//! only (a vertex or an edge lying on the other face, with nothing crossing) are not split:
//! the surfaces meet without crossing and every face stays as it is — except that an edge of
//! one lying in the plane of the other, which crosses the first one's plane, is reported
//! (`EdgeInPlane`, with its segment) for the caller to decide with the edge's neighbour: the
//! surface crosses the other face along that edge when the neighbour lies on the plane's
//! other side.
//!
//! Coplanar pairs: their interiors overlap unless an edge line of one separates them (exact
//! `orient2d` in the shared plane); overlapping pairs join a *coplanar cluster* that
//! [`crate::arrange`] triangulates jointly, and their crossing edges get `EE` points.
//!
//! Complexity: O(1) per pair (at most 9 edge–triangle tests, each three `orient3d`).

use crate::predicates::{orient2, orient2_value, orient3_value, project, projection, side3};
use tessera_mesh::mesh::{cross, sub};

/// An undirected input edge: its two vertex indices, smaller first.
pub(crate) type Edge = (u32, u32);

/// The edge `a - b`, smaller index first.
#[inline]
pub(crate) fn edge(a: u32, b: u32) -> Edge {
    if a < b {
        (a, b)
    } else {
        (b, a)
    }
}

/// What a point is (see the module docs).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub(crate) enum Key {
    V(u32),
    EF(Edge, u32),
    EE(Edge, Edge),
}

/// A point found by a pair test.
#[derive(Clone, Debug)]
pub(crate) struct PointRec {
    pub key: Key,
    pub pos: [f64; 3],
    /// Input edges the point lies on (never an edge it is an endpoint of).
    pub on_edges: Vec<Edge>,
    /// `(e, f)`: the point is where edge `e` crosses the plane of face `f`.
    pub plane: Vec<(Edge, u32)>,
    /// Edges of the pair's first / second triangle that contain the point (endpoints
    /// included): to tell a segment lying along a triangle's edge.
    in_a: Vec<Edge>,
    in_b: Vec<Edge>,
}

/// The intersection of two triangles (a transient value per pair: the size of the segment
/// variant does not matter).
#[derive(Clone, Debug)]
#[allow(clippy::large_enum_variant)]
pub(crate) enum PairOut {
    /// They do not cross (disjoint, touching on one side, or adjacent).
    None,
    /// Coplanar with overlapping interiors; the points where their edges meet.
    Coplanar(Vec<PointRec>),
    /// Coplanar, interiors apart, but a vertex of one lies inside an edge of the other.
    Touch(Vec<PointRec>),
    /// Edge `edge` of `face` lies in the plane of `plane`, which crosses `face`'s plane: the
    /// two touch along (part of) the edge, `segment`. The surfaces cross there only when the
    /// face on the edge's other side lies on the other side of `plane`.
    EdgeInPlane {
        segment: Box<PairOut>,
        face: u32,
        edge: Edge,
        plane: u32,
    },
    /// A segment of positive length.
    Segment {
        p: PointRec,
        q: PointRec,
        /// The segment lies along this edge of the first / second triangle.
        along_a: Option<Edge>,
        along_b: Option<Edge>,
    },
}

fn corners(pos: &[[f64; 3]], t: [u32; 3]) -> [[f64; 3]; 3] {
    [pos[t[0] as usize], pos[t[1] as usize], pos[t[2] as usize]]
}

fn edges_at(t: [u32; 3], v: u32) -> Vec<Edge> {
    let k = t.iter().position(|&x| x == v).unwrap_or(0);
    vec![edge(t[k], t[(k + 1) % 3]), edge(t[k], t[(k + 2) % 3])]
}

/// Classifies the pair `(fa, fb)`.
pub(crate) fn intersect_pair(pos: &[[f64; 3]], tris: &[[u32; 3]], fa: u32, fb: u32) -> PairOut {
    let (ta, tb) = (tris[fa as usize], tris[fb as usize]);
    let (pa, pb) = (corners(pos, ta), corners(pos, tb));
    let in_a = [
        ta.contains(&tb[0]),
        ta.contains(&tb[1]),
        ta.contains(&tb[2]),
    ];
    let shared = in_a.iter().filter(|&&x| x).count();
    if shared == 3 {
        return coplanar(pos, ta, tb, fa, fb);
    }
    // a vertex shared with A lies on A's plane: no predicate needed
    let side = |i: usize| -> i8 {
        if in_a[i] {
            0
        } else {
            side3(pa[0], pa[1], pa[2], pb[i])
        }
    };
    if shared == 2 {
        // adjacent: only a fold onto each other (coplanar, same side of the edge) overlaps
        let k = (0..3).find(|&i| !in_a[i]).unwrap_or(0);
        if side(k) != 0 {
            return PairOut::None;
        }
        return coplanar(pos, ta, tb, fa, fb);
    }
    if shared == 1 {
        // B touches A's plane at the shared vertex; it crosses only if its other two vertices
        // are on opposite sides (or on the plane)
        let (i, j) = match in_a {
            [true, _, _] => (1, 2),
            [_, true, _] => (0, 2),
            _ => (0, 1),
        };
        if side(i) * side(j) > 0 {
            return PairOut::None;
        }
    }
    let sb: [i8; 3] = std::array::from_fn(side);
    if sb == [0, 0, 0] {
        return coplanar(pos, ta, tb, fa, fb);
    }
    if !(straddles(&sb) || on_plane(&sb) == 2) {
        return PairOut::None;
    }
    let sa: [i8; 3] = std::array::from_fn(|i| side3(pb[0], pb[1], pb[2], pa[i]));
    // an edge of one lying in the other's plane while the other crosses its plane: the two
    // touch along that edge, and the surfaces cross there when the face across the edge lies
    // on the plane's other side (decided by the caller, which knows the neighbours)
    let lying = if straddles(&sa) && straddles(&sb) {
        None
    } else if on_plane(&sa) == 2 && straddles(&sb) {
        Some((fa, edge_on(ta, &sa), fb))
    } else if on_plane(&sb) == 2 && straddles(&sa) {
        Some((fb, edge_on(tb, &sb), fa))
    } else {
        return PairOut::None;
    };
    let mut found: Vec<PointRec> = Vec::with_capacity(4);
    side_points(pos, ta, tb, fa, fb, &sa, &sb, false, &mut found);
    side_points(pos, tb, ta, fb, fa, &sb, &sa, true, &mut found);
    // merge by key
    let mut pts: Vec<PointRec> = Vec::with_capacity(2);
    for r in found {
        if let Some(o) = pts.iter_mut().find(|o| o.key == r.key) {
            for e in r.on_edges {
                if !o.on_edges.contains(&e) {
                    o.on_edges.push(e);
                }
            }
            for e in r.in_a {
                if !o.in_a.contains(&e) {
                    o.in_a.push(e);
                }
            }
            for e in r.in_b {
                if !o.in_b.contains(&e) {
                    o.in_b.push(e);
                }
            }
            for x in r.plane {
                if !o.plane.contains(&x) {
                    o.plane.push(x);
                }
            }
        } else {
            pts.push(r);
        }
    }
    if pts.len() != 2 {
        // 0 or 1: they touch at most at a point
        return PairOut::None;
    }
    let q = pts.pop().unwrap_or_else(unreachable_point);
    let p = pts.pop().unwrap_or_else(unreachable_point);
    let along_a = p.in_a.iter().find(|e| q.in_a.contains(e)).copied();
    let along_b = p.in_b.iter().find(|e| q.in_b.contains(e)).copied();
    let segment = PairOut::Segment {
        p,
        q,
        along_a,
        along_b,
    };
    match lying {
        None => segment,
        Some((face, edge, plane)) => PairOut::EdgeInPlane {
            segment: Box::new(segment),
            face,
            edge,
            plane,
        },
    }
}

/// Vertices strictly on both sides of a plane.
fn straddles(s: &[i8; 3]) -> bool {
    s.contains(&1) && s.contains(&-1)
}

/// Vertices exactly on a plane.
fn on_plane(s: &[i8; 3]) -> usize {
    s.iter().filter(|&&x| x == 0).count()
}

/// The edge of `t` whose two vertices have sign 0 (the caller knows there are two).
fn edge_on(t: [u32; 3], s: &[i8; 3]) -> Edge {
    let k = (0..3).find(|&k| s[k] != 0).unwrap_or(0);
    edge(t[(k + 1) % 3], t[(k + 2) % 3])
}

fn unreachable_point() -> PointRec {
    PointRec {
        key: Key::V(0),
        pos: [0.0; 3],
        on_edges: Vec::new(),
        plane: Vec::new(),
        in_a: Vec::new(),
        in_b: Vec::new(),
    }
}

/// The points of triangle `tx` on the plane of `ty` that lie in `ty` (closed); `sx` are the
/// signs of tx's vertices against ty's plane, `sy` those of ty's vertices against tx's plane.
/// `swapped`: tx is the pair's second triangle.
///
/// A point records `(edge, face)` in [`PointRec::plane`] only where the edge *strictly*
/// crosses the face's plane: the driver merges points recorded with one such line–plane
/// pair (a line meets a plane it crosses at one point), which would merge distinct points
/// of an edge lying in the plane (a seam edge of one solid in another's face plane).
#[allow(clippy::too_many_arguments)]
fn side_points(
    pos: &[[f64; 3]],
    tx: [u32; 3],
    ty: [u32; 3],
    fx: u32,
    fy: u32,
    sx: &[i8; 3],
    sy: &[i8; 3],
    swapped: bool,
    out: &mut Vec<PointRec>,
) {
    let py = corners(pos, ty);
    let push =
        |out: &mut Vec<PointRec>, key, p, on_edges, plane, in_x: Vec<Edge>, in_y: Vec<Edge>| {
            let (in_a, in_b) = if swapped { (in_y, in_x) } else { (in_x, in_y) };
            out.push(PointRec {
                key,
                pos: p,
                on_edges,
                plane,
                in_a,
                in_b,
            });
        };
    for i in 0..3 {
        let v = tx[i];
        if sx[i] == 0 {
            // a vertex on the plane: where in ty (exact, in ty's plane)?
            let n = cross(sub(py[1], py[0]), sub(py[2], py[0]));
            let pr = projection(n);
            let q: [[f64; 2]; 3] = std::array::from_fn(|k| project(py[k], pr));
            let turn = orient2(q[0], q[1], q[2]);
            if turn == 0 {
                continue;
            }
            let x = project(pos[v as usize], pr);
            let o: [i8; 3] = std::array::from_fn(|k| turn * orient2(q[k], q[(k + 1) % 3], x));
            if o.contains(&-1) {
                continue;
            }
            let zeros: Vec<usize> = (0..3).filter(|&k| o[k] == 0).collect();
            let (on, in_y) = match zeros.len() {
                0 => (Vec::new(), Vec::new()),
                1 => {
                    let k = zeros[0];
                    let e = edge(ty[k], ty[(k + 1) % 3]);
                    (vec![e], vec![e])
                }
                _ => (Vec::new(), edges_at(ty, v)),
            };
            push(
                out,
                Key::V(v),
                pos[v as usize],
                on,
                Vec::new(),
                edges_at(tx, v),
                in_y,
            );
        }
        let j = (i + 1) % 3;
        if sx[i] * sx[j] < 0 {
            let e = edge(tx[i], tx[j]);
            let (p, q) = (pos[e.0 as usize], pos[e.1 as usize]);
            let o: [i8; 3] = std::array::from_fn(|k| side3(p, q, py[k], py[(k + 1) % 3]));
            let has_pos = o.contains(&1);
            let has_neg = o.contains(&-1);
            if has_pos && has_neg {
                continue;
            }
            let zeros: Vec<usize> = (0..3).filter(|&k| o[k] == 0).collect();
            let x = crossing(p, q, py);
            match zeros.len() {
                0 => push(
                    out,
                    Key::EF(e, fy),
                    x,
                    vec![e],
                    vec![(e, fy)],
                    vec![e],
                    vec![],
                ),
                1 => {
                    let k = zeros[0];
                    let g = edge(ty[k], ty[(k + 1) % 3]);
                    let key = if e < g { Key::EE(e, g) } else { Key::EE(g, e) };
                    // g crosses tx's plane here unless it lies in it (then g's line meets
                    // that plane everywhere: no line–plane identity to record)
                    let mut plane = vec![(e, fy)];
                    if sy[k] * sy[(k + 1) % 3] < 0 {
                        plane.push((g, fx));
                    }
                    push(out, key, x, vec![e, g], plane, vec![e], vec![g]);
                }
                _ => {
                    // through a vertex of ty: the vertex shared by the two zero edges
                    let k = if zeros.contains(&0) && zeros.contains(&1) {
                        1
                    } else if zeros.contains(&1) && zeros.contains(&2) {
                        2
                    } else {
                        0
                    };
                    let y = ty[k];
                    push(
                        out,
                        Key::V(y),
                        pos[y as usize],
                        vec![e],
                        vec![(e, fy)],
                        vec![e],
                        edges_at(ty, y),
                    );
                }
            }
        }
    }
}

/// Where the segment `p q` crosses the plane of `t` (the caller knows it does). The signed
/// distances of `p` and `q` are exact determinants rounded once, so the parameter is
/// accurate even when the segment is almost parallel to the plane (a plain `f64` evaluation
/// of two tiny distances can put the point anywhere along the segment).
pub(crate) fn crossing(p: [f64; 3], q: [f64; 3], t: [[f64; 3]; 3]) -> [f64; 3] {
    let dp = orient3_value(t[0], t[1], t[2], p);
    let mut den = dp.clone();
    den.sub(&orient3_value(t[0], t[1], t[2], q));
    let s = dp.approx() / den.approx();
    lerp(p, q, s)
}

/// `p + s (q − p)`, `s` clamped to `[0, 1]` (the midpoint when it is not finite).
fn lerp(p: [f64; 3], q: [f64; 3], s: f64) -> [f64; 3] {
    let s = if s.is_finite() {
        s.clamp(0.0, 1.0)
    } else {
        0.5
    };
    [
        p[0] + s * (q[0] - p[0]),
        p[1] + s * (q[1] - p[1]),
        p[2] + s * (q[2] - p[2]),
    ]
}

/// A coplanar pair: overlap test and the points where their edges meet.
fn coplanar(pos: &[[f64; 3]], ta: [u32; 3], tb: [u32; 3], fa: u32, fb: u32) -> PairOut {
    let pa = corners(pos, ta);
    let n = cross(sub(pa[1], pa[0]), sub(pa[2], pa[0]));
    let pr = projection(n);
    let a: [[f64; 2]; 3] = std::array::from_fn(|k| project(pa[k], pr));
    let b: [[f64; 2]; 3] = std::array::from_fn(|k| project(pos[tb[k] as usize], pr));
    let (oa, ob) = (orient2(a[0], a[1], a[2]), orient2(b[0], b[1], b[2]));
    if oa == 0 || ob == 0 {
        return PairOut::None;
    }
    let separates = |t: &[[f64; 2]; 3], o: i8, u: &[[f64; 2]; 3]| {
        (0..3).any(|k| {
            let (p, q) = (t[k], t[(k + 1) % 3]);
            u.iter().all(|&x| o * orient2(p, q, x) <= 0)
        })
    };
    let overlap = !(separates(&a, oa, &b) || separates(&b, ob, &a));
    let _ = (fa, fb);
    let mut out = Vec::new();
    for i in 0..3 {
        let (a0, a1) = (ta[i], ta[(i + 1) % 3]);
        let ea = edge(a0, a1);
        for j in 0..3 {
            let (b0, b1) = (tb[j], tb[(j + 1) % 3]);
            let eb = edge(b0, b1);
            if ea == eb {
                continue;
            }
            let (p0, p1) = (a[i], a[(i + 1) % 3]);
            let (q0, q1) = (b[j], b[(j + 1) % 3]);
            let o1 = orient2(p0, p1, q0);
            let o2 = orient2(p0, p1, q1);
            let o3 = orient2(q0, q1, p0);
            let o4 = orient2(q0, q1, p1);
            if o1 * o2 < 0 && o3 * o4 < 0 {
                // proper crossing: the parameter along a from exact orientations of a's ends
                // against b's line, rounded once
                let o0 = orient2_value(q0, q1, p0);
                let mut den = o0.clone();
                den.sub(&orient2_value(q0, q1, p1));
                let x = lerp(
                    pos[a0 as usize],
                    pos[a1 as usize],
                    o0.approx() / den.approx(),
                );
                let key = if ea < eb {
                    Key::EE(ea, eb)
                } else {
                    Key::EE(eb, ea)
                };
                out.push(PointRec {
                    key,
                    pos: x,
                    on_edges: vec![ea, eb],
                    plane: Vec::new(),
                    in_a: vec![],
                    in_b: vec![],
                });
                continue;
            }
            // a vertex of one strictly inside the other's edge
            let mut on = |v: u32, o: i8, oo: (i8, i8), e: Edge| {
                if o == 0 && oo.0 * oo.1 < 0 && e.0 != v && e.1 != v {
                    out.push(PointRec {
                        key: Key::V(v),
                        pos: pos[v as usize],
                        on_edges: vec![e],
                        plane: Vec::new(),
                        in_a: vec![],
                        in_b: vec![],
                    });
                }
            };
            if o1 == 0 && o2 == 0 {
                // collinear: endpoints strictly inside the other edge
                let between = |x: [f64; 2], s: [f64; 2], t: [f64; 2]| {
                    let k = if s[0] != t[0] { 0 } else { 1 };
                    (x[k] - s[k]) * (x[k] - t[k]) < 0.0
                };
                for (v, x) in [(b0, q0), (b1, q1)] {
                    if between(x, p0, p1) && !ta.contains(&v) {
                        out.push(PointRec {
                            key: Key::V(v),
                            pos: pos[v as usize],
                            on_edges: vec![ea],
                            plane: Vec::new(),
                            in_a: vec![],
                            in_b: vec![],
                        });
                    }
                }
                for (v, x) in [(a0, p0), (a1, p1)] {
                    if between(x, q0, q1) && !tb.contains(&v) {
                        out.push(PointRec {
                            key: Key::V(v),
                            pos: pos[v as usize],
                            on_edges: vec![eb],
                            plane: Vec::new(),
                            in_a: vec![],
                            in_b: vec![],
                        });
                    }
                }
                continue;
            }
            // the sign test `oo.0 * oo.1 < 0` says the vertex lies strictly between the ends
            on(b0, o1, (o3, o4), ea);
            on(b1, o2, (o3, o4), ea);
            on(a0, o3, (o1, o2), eb);
            on(a1, o4, (o1, o2), eb);
        }
    }
    if overlap {
        PairOut::Coplanar(out)
    } else if out.is_empty() {
        PairOut::None
    } else {
        // side by side in one plane, a vertex of one on the other's edge: that edge is split
        // there so a cluster holding both stays conforming
        PairOut::Touch(out)
    }
}

/// Pairs of edges (one of each triangle) on one straight line: collinear edges of coplanar
/// triangles, or edges of both lying on the line where the two planes meet. Points where
/// something crosses such a line are one point whichever of the edges names them.
pub(crate) fn collinear_edges(
    pos: &[[f64; 3]],
    tris: &[[u32; 3]],
    fa: u32,
    fb: u32,
) -> Vec<(Edge, Edge)> {
    let (ta, tb) = (tris[fa as usize], tris[fb as usize]);
    let (pa, pb) = (corners(pos, ta), corners(pos, tb));
    let sb: [i8; 3] = std::array::from_fn(|i| side3(pa[0], pa[1], pa[2], pb[i]));
    let mut out = Vec::new();
    if sb == [0, 0, 0] {
        let n = cross(sub(pa[1], pa[0]), sub(pa[2], pa[0]));
        let pr = projection(n);
        let a: [[f64; 2]; 3] = std::array::from_fn(|k| project(pa[k], pr));
        let b: [[f64; 2]; 3] = std::array::from_fn(|k| project(pb[k], pr));
        for i in 0..3 {
            for j in 0..3 {
                let (ea, eb) = (edge(ta[i], ta[(i + 1) % 3]), edge(tb[j], tb[(j + 1) % 3]));
                if ea != eb
                    && orient2(a[i], a[(i + 1) % 3], b[j]) == 0
                    && orient2(a[i], a[(i + 1) % 3], b[(j + 1) % 3]) == 0
                {
                    out.push((ea, eb));
                }
            }
        }
        return out;
    }
    let sa: [i8; 3] = std::array::from_fn(|i| side3(pb[0], pb[1], pb[2], pa[i]));
    for i in 0..3 {
        if sa[i] != 0 || sa[(i + 1) % 3] != 0 {
            continue;
        }
        for j in 0..3 {
            if sb[j] == 0 && sb[(j + 1) % 3] == 0 {
                let (ea, eb) = (edge(ta[i], ta[(i + 1) % 3]), edge(tb[j], tb[(j + 1) % 3]));
                if ea != eb {
                    out.push((ea, eb));
                }
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn crossing_triangles_give_a_shared_segment() {
        let pos = vec![
            [0.0, 0.0, 0.0],
            [4.0, 0.0, 0.0],
            [0.0, 4.0, 0.0],
            [1.0, 1.0, -1.0],
            [1.0, 1.0, 1.0],
            [5.0, 1.0, 0.5],
        ];
        let tris = vec![[0, 1, 2], [3, 4, 5]];
        match intersect_pair(&pos, &tris, 0, 1) {
            PairOut::Segment { p, q, .. } => {
                let keys = [p.key, q.key];
                assert!(keys.contains(&Key::EF((3, 4), 0)), "{keys:?}");
                // the other end: B's edge 4-5 or 3-5 leaving A through A's edge 1-2
                assert!(keys.iter().any(|k| matches!(k, Key::EE(..) | Key::EF(..))));
                for r in [&p, &q] {
                    assert!(r.pos[2].abs() < 1e-12);
                }
            }
            o => panic!("expected a segment, got {o:?}"),
        }
    }

    #[test]
    fn an_edge_lying_in_the_other_plane_records_no_crossing_of_it() {
        // A's edge 1-2 lies in B's plane z = 3; two edges of B cross A's plane on that edge.
        // Both points are on the line of 1-2, which lies in B's plane: neither may say "edge
        // 1-2 crosses B's plane here" (the driver would merge them as one crossing).
        let pos = vec![
            [1.0, 3.0, 2.0],
            [1.0, 3.0, 3.0],
            [1.0, 5.0, 3.0],
            [0.0, 3.0, 3.0],
            [2.0, 4.0, 3.0],
            [0.0, 4.0, 3.0],
        ];
        let tris = vec![[0, 1, 2], [3, 4, 5]];
        let PairOut::EdgeInPlane { segment, .. } = intersect_pair(&pos, &tris, 0, 1) else {
            panic!("expected an edge lying in the other's plane");
        };
        let PairOut::Segment { p, q, .. } = *segment else {
            panic!("expected a segment");
        };
        let mut ys = [p.pos[1], q.pos[1]];
        ys.sort_by(f64::total_cmp);
        assert_eq!(ys, [3.5, 4.0]);
        for r in [&p, &q] {
            assert!(matches!(r.key, Key::EE(..)), "{:?}", r.key);
            assert!(!r.plane.contains(&((1, 2), 1)), "{:?}", r.plane);
            // B's edge does cross A's plane there
            assert_eq!(r.plane.len(), 1, "{:?}", r.plane);
        }
    }

    #[test]
    fn adjacent_and_disjoint_pairs_do_not_cross() {
        let pos = vec![
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [0.0, 1.0, 0.0],
            [1.0, 1.0, 0.5],
            [5.0, 5.0, 5.0],
            [6.0, 5.0, 5.0],
            [5.0, 6.0, 5.0],
        ];
        let tris = vec![[0, 1, 2], [2, 1, 3], [4, 5, 6]];
        assert!(matches!(intersect_pair(&pos, &tris, 0, 1), PairOut::None));
        assert!(matches!(intersect_pair(&pos, &tris, 0, 2), PairOut::None));
    }

    #[test]
    fn coplanar_overlap_finds_edge_crossings() {
        let pos = vec![
            [0.0, 0.0, 0.0],
            [4.0, 0.0, 0.0],
            [0.0, 4.0, 0.0],
            [1.0, -1.0, 0.0],
            [1.0, 5.0, 0.0],
            [-3.0, 2.0, 0.0],
        ];
        let tris = vec![[0, 1, 2], [3, 4, 5]];
        match intersect_pair(&pos, &tris, 0, 1) {
            PairOut::Coplanar(pts) => {
                assert_eq!(pts.len(), 2, "{pts:?}");
                assert!(pts.iter().all(|p| matches!(p.key, Key::EE(..))));
            }
            o => panic!("expected coplanar overlap, got {o:?}"),
        }
        // side by side, sharing only an edge line: no overlap
        let pos2 = vec![
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [0.0, 1.0, 0.0],
            [0.0, 0.0, 0.0],
            [0.0, 1.0, 0.0],
            [-1.0, 0.0, 0.0],
        ];
        let tris2 = vec![[0, 1, 2], [3, 4, 5]];
        assert!(matches!(intersect_pair(&pos2, &tris2, 0, 1), PairOut::None));
    }
}
