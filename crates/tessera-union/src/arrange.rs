//! The arrangement: every intersected triangle (or coplanar cluster of overlapping triangles)
//! re-triangulated in its own plane with the intersection segments as constraints.
//!
//! Input: the shared points (one id per point key, see [`crate::intersect`]), the points
//! registered on each input edge, and per face the segments it has with other faces. For a
//! cluster (one triangle, or coplanar triangles whose interiors overlap, all in the plane of
//! its representative, the smallest face index):
//!
//! 1. points: the members' corners, the points on their edges, the segments' endpoints and
//!    the triple points (where two curves cross inside the cluster), projected exactly onto
//!    the dominant coordinate plane (a coordinate dropped, orientation kept);
//! 2. constraints: each member edge split at its points (in order along the edge), and the
//!    intersection curve of each other plane (segments from one external cluster lie on one
//!    line: their union is split at every point on it);
//! 3. tessera-triangulate's constrained Delaunay triangulation of the points, then a flood
//!    fill from the hull that toggles membership of member `m` at each sub-edge of m's
//!    boundary: each triangle knows exactly which members cover it (a sorted list, no
//!    centroid test);
//! 4. output: covered triangles, oriented like the representative, with their cover (the
//!    signed count of members over them, a member facing the other way counting −1).
//!
//! Because a point on an input edge is registered on the edge (not on a face), the
//! neighbour across the edge splits it at the same vertex: the arrangement is conforming.
//!
//! Failure: constraints that still cross after the triple points are added, or two distinct
//! points rounding to one 2D position, are reported as [`crate::UnionError::Arrangement`]
//! (coincident input vertices cannot cause it: the driver welds them first); clusters with
//! more than [`MAX_CLUSTER`] coplanar overlapping triangles are refused (a limit only
//! runaway input reaches: the coverage is a sorted member list per face, so its cost follows
//! the overlap depth, not the cluster size).
//!
//! Complexity: per cluster with k points and c curve constraints, O(k log k) for the CDT plus
//! O(c²) for the curve crossing search (clusters are small: a few segments each).

use crate::error::{Closeness, UnionError};
use crate::intersect::{edge, Edge};
use crate::predicates::{orient2, project, projection};
use rustc_hash::{FxHashMap, FxHashSet};
use tessera_mesh::mesh::{cross, dot, sub};
use tessera_triangulate::Cdt;

/// The most triangles one coplanar cluster may hold: a named limit against runaway input
/// (a cluster is one joint CDT, and its curve-crossing search is quadratic in the curve
/// pieces inside it). Legitimate models reach a few hundred (the corpus teapot: a hole
/// fill lying over 171 coplanar faces); the coverage of a face is a sorted list of the
/// members over it, so the cost grows with the overlap depth, not with the cluster size.
pub const MAX_CLUSTER: usize = 20_000;

/// A set of cluster members (indices into the cluster's member list), sorted: the members
/// covering a point of the plane. Usually one or two, so a short list beats a bit set.
pub(crate) type Members = Vec<u32>;

/// `a` toggled by every member of `b` (the symmetric difference of two sorted sets).
fn toggled(a: &[u32], b: &[u32]) -> Members {
    let mut out = Vec::with_capacity(a.len() + b.len());
    let (mut i, mut j) = (0, 0);
    while i < a.len() && j < b.len() {
        match a[i].cmp(&b[j]) {
            std::cmp::Ordering::Less => {
                out.push(a[i]);
                i += 1;
            }
            std::cmp::Ordering::Greater => {
                out.push(b[j]);
                j += 1;
            }
            std::cmp::Ordering::Equal => {
                i += 1;
                j += 1;
            }
        }
    }
    out.extend_from_slice(&a[i..]);
    out.extend_from_slice(&b[j..]);
    out
}

/// One segment a face has with another face.
#[derive(Clone, Copy, Debug)]
pub(crate) struct SegRef {
    pub other: u32,
    pub p: u32,
    pub q: u32,
    /// The segment lies along this edge of the face.
    pub along: Option<Edge>,
}

/// What the clusters read.
pub(crate) struct Ctx<'a> {
    pub pos: &'a [[f64; 3]],
    pub tris: &'a [[u32; 3]],
    /// Shared point positions (input vertices first).
    pub points: &'a [[f64; 3]],
    pub edge_pts: &'a FxHashMap<Edge, Vec<u32>>,
    pub segs: &'a FxHashMap<u32, Vec<SegRef>>,
    /// Coplanar cluster representative of each face.
    pub rep: &'a [u32],
    /// Points forced onto a curve: `(cluster rep, group rep)` → points the curve of that
    /// external cluster inside this cluster passes through (a rounding put them on it).
    pub on_curve: &'a FxHashMap<(u32, u32), Vec<u32>>,
    /// The input faces on each input edge of an affected face.
    pub edge_faces: &'a FxHashMap<Edge, Vec<u32>>,
}

/// A repair the driver can make when a cluster's triangulation finds a point its rounded
/// position put onto a constraint, or two points at one position: the change is made for
/// every cluster at once, so the arrangement stays conforming.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum Fix {
    /// Split input edge `e` at the point (every face on the edge splits it there).
    SplitEdge(Edge, u32),
    /// The curve of group `group` inside cluster `cluster` (and the same curve inside
    /// `group`'s cluster) passes through the point.
    SplitCurve {
        cluster: u32,
        group: u32,
        point: u32,
    },
    /// Two points at one position in a face's plane: one point.
    Merge(u32, u32),
}

/// Why a cluster was not arranged.
#[derive(Clone, Debug)]
pub(crate) enum Failure {
    /// A fix the driver can apply, and the refusal if it cannot.
    Fix(Fix, UnionError),
    /// A refusal.
    Error(UnionError),
}

impl From<UnionError> for Failure {
    fn from(e: UnionError) -> Failure {
        Failure::Error(e)
    }
}

/// A cluster's output.
#[derive(Debug, Default)]
pub(crate) struct ClusterOut {
    pub members: Vec<u32>,
    pub faces: Vec<[u32; 3]>,
    /// Signed count of members covering each face.
    pub cover: Vec<i32>,
    /// The members (indices into `members`, sorted) covering each face.
    pub covered_by: Vec<Members>,
    /// Edges (shared point ids) on intersection curves.
    pub curve: Vec<Edge>,
    /// Pairs of external cluster representatives whose curves cross inside this cluster.
    pub crossings: Vec<(u32, u32)>,
}

fn plane_normal(pos: &[[f64; 3]], t: [u32; 3]) -> [f64; 3] {
    let (a, b, c) = (pos[t[0] as usize], pos[t[1] as usize], pos[t[2] as usize]);
    cross(sub(b, a), sub(c, a))
}

/// Arranges one cluster. `extra`: triple points `(g1, g2, id)` lying on the curves of
/// external clusters `g1` and `g2` inside this cluster.
pub(crate) fn arrange(
    ctx: &Ctx,
    members: &[u32],
    extra: &[(u32, u32, u32)],
) -> Result<ClusterOut, Failure> {
    let rep = members[0];
    let rep_t = ctx.tris[rep as usize];
    let where_ = ctx.pos[rep_t[0] as usize];
    if members.len() > MAX_CLUSTER {
        return Err(Failure::Error(UnionError::ClusterTooLarge {
            triangles: members.len(),
            limit: MAX_CLUSTER,
            point: where_,
        }));
    }
    let pr = projection(plane_normal(ctx.pos, rep_t));
    let p2 = |id: u32| project(ctx.points[id as usize], pr);
    let turn = |t: [u32; 3]| orient2(p2(t[0]), p2(t[1]), p2(t[2]));
    let rep_turn = turn(rep_t);
    let mut out = ClusterOut {
        members: members.to_vec(),
        ..Default::default()
    };
    if rep_turn == 0 {
        // a zero-area representative: nothing to arrange, keep the members as they are
        for (i, &m) in members.iter().enumerate() {
            out.faces.push(ctx.tris[m as usize]);
            out.cover.push(1);
            out.covered_by.push(vec![i as u32]);
        }
        return Ok(out);
    }
    let mut lid: FxHashMap<u32, u32> = FxHashMap::default();
    let mut gids: Vec<u32> = Vec::new();
    let mut local = |g: u32, gids: &mut Vec<u32>| -> u32 {
        *lid.entry(g).or_insert_with(|| {
            gids.push(g);
            (gids.len() - 1) as u32
        })
    };
    let mut cons: FxHashSet<(u32, u32)> = FxHashSet::default();
    // member edge pieces inside one sheet lying in the plane: the input edge has exactly two
    // faces, both members facing the same way (no surface leaves the plane there)
    let mut interior: FxHashMap<(u32, u32), bool> = FxHashMap::default();
    let mut toggles: FxHashMap<(u32, u32), Members> = FxHashMap::default();
    let mut member_sign = Vec::with_capacity(members.len());
    let mut edge_lists: FxHashMap<Edge, Vec<u32>> = FxHashMap::default();
    for (i, &m) in members.iter().enumerate() {
        let t = ctx.tris[m as usize];
        let s = turn(t) * rep_turn;
        member_sign.push(s as i32);
        if s == 0 {
            continue;
        }
        for k in 0..3 {
            let e = edge(t[k], t[(k + 1) % 3]);
            let inner = ctx.edge_faces.get(&e).is_some_and(|fs| {
                fs.len() == 2
                    && fs.iter().all(|&f| {
                        members
                            .binary_search(&f)
                            .is_ok_and(|_| turn(ctx.tris[f as usize]) == turn(t))
                    })
            });
            let list = edge_lists
                .entry(e)
                .or_insert_with(|| sorted_on_edge(ctx, e))
                .clone();
            for w in list.windows(2) {
                let (a, b) = (local(w[0], &mut gids), local(w[1], &mut gids));
                let key = (a.min(b), a.max(b));
                cons.insert(key);
                interior
                    .entry(key)
                    .and_modify(|x| *x &= inner)
                    .or_insert(inner);
                let t = toggles.entry(key).or_default();
                *t = toggled(t, &[i as u32]);
            }
        }
    }
    // curves, grouped by the external cluster they come from
    let mut groups: FxHashMap<u32, Vec<(u32, u32)>> = FxHashMap::default();
    let mut along: Vec<(Edge, u32, u32)> = Vec::new();
    for &m in members {
        if let Some(list) = ctx.segs.get(&m) {
            for s in list {
                if let Some(e) = s.along {
                    along.push((e, s.p, s.q));
                } else {
                    groups
                        .entry(ctx.rep[s.other as usize])
                        .or_default()
                        .push((s.p, s.q));
                }
            }
        }
    }
    let mut extra_on: FxHashMap<u32, Vec<u32>> = FxHashMap::default();
    for &(g1, g2, id) in extra {
        if groups.contains_key(&g1) && groups.contains_key(&g2) {
            extra_on.entry(g1).or_default().push(id);
            extra_on.entry(g2).or_default().push(id);
        }
    }
    // which member edges each point lies on: a curve piece between two points of one member
    // edge runs along that edge (another plane through a member's edge)
    let mut on_member_edge: FxHashMap<u32, Vec<Edge>> = FxHashMap::default();
    for (e, list) in &edge_lists {
        for &x in list {
            on_member_edge.entry(x).or_default().push(*e);
        }
    }
    let common_edge = |a: u32, b: u32| -> Option<Edge> {
        let (ea, eb) = (on_member_edge.get(&a)?, on_member_edge.get(&b)?);
        ea.iter().find(|e| eb.contains(e)).copied()
    };
    let mut curve_cons: Vec<(u32, u32, u32)> = Vec::new(); // (lid a, lid b, group)
                                                           // every point of the cluster: a curve passing exactly through one is split there
    let mut candidates: Vec<u32> = on_member_edge.keys().copied().collect();
    for segs in groups.values() {
        for &(p, q) in segs {
            candidates.push(p);
            candidates.push(q);
        }
    }
    for v in extra_on.values() {
        candidates.extend(v);
    }
    candidates.sort_unstable();
    candidates.dedup();
    let mut group_keys: Vec<u32> = groups.keys().copied().collect();
    group_keys.sort_unstable();
    for g in group_keys {
        let segs = &groups[&g];
        let (o, d) = {
            let (p, q) = segs[0];
            let (a, b) = (ctx.points[p as usize], ctx.points[q as usize]);
            (a, sub(b, a))
        };
        let mut ids: Vec<u32> = segs.iter().flat_map(|&(p, q)| [p, q]).collect();
        if let Some(x) = extra_on.get(&g) {
            ids.extend(x);
        }
        if let Some(x) = ctx.on_curve.get(&(ctx.rep[rep as usize], g)) {
            ids.extend(x);
        }
        ids.sort_unstable();
        ids.dedup();
        let t = |id: u32| dot(sub(ctx.points[id as usize], o), d);
        ids.sort_by(|&a, &b| t(a).total_cmp(&t(b)).then(a.cmp(&b)));
        // member corners and edge points exactly on the curve's span (a member edge along
        // part of it): the curve is split there, or it would pass through them
        if let (Some(&first), Some(&last)) = (ids.first(), ids.last()) {
            let (pf, pl) = (p2(first), p2(last));
            let (tf, tl) = (t(first), t(last));
            let mut more: Vec<u32> = candidates
                .iter()
                .copied()
                .filter(|&x| {
                    let tx = t(x);
                    tx > tf && tx < tl && orient2(pf, pl, p2(x)) == 0 && !ids.contains(&x)
                })
                .collect();
            if !more.is_empty() {
                ids.append(&mut more);
                ids.sort_by(|&a, &b| t(a).total_cmp(&t(b)).then(a.cmp(&b)));
            }
        }
        let at: FxHashMap<u32, usize> = ids.iter().enumerate().map(|(i, &x)| (x, i)).collect();
        let mut covered = vec![false; ids.len().saturating_sub(1)];
        for &(p, q) in segs {
            let (i, j) = (at[&p], at[&q]);
            for c in covered.iter_mut().take(i.max(j)).skip(i.min(j)) {
                *c = true;
            }
        }
        for (i, &c) in covered.iter().enumerate() {
            if c {
                let (a, b) = (ids[i], ids[i + 1]);
                if let Some(e) = common_edge(a, b) {
                    along.push((e, a, b));
                    continue;
                }
                out.curve.push(edge(a, b));
                let (la, lb) = (local(a, &mut gids), local(b, &mut gids));
                curve_cons.push((la, lb, g));
                cons.insert((la.min(lb), la.max(lb)));
            }
        }
    }
    for (e, p, q) in along {
        if let Some(list) = edge_lists.get(&e) {
            let (i, j) = (
                list.iter().position(|&x| x == p),
                list.iter().position(|&x| x == q),
            );
            if let (Some(i), Some(j)) = (i, j) {
                for w in list[i.min(j)..=i.max(j)].windows(2) {
                    out.curve.push(edge(w[0], w[1]));
                }
            }
        }
    }
    let pts2: Vec<[f64; 2]> = gids.iter().map(|&g| p2(g)).collect();
    // curves of different planes crossing: a triple point is missing
    if !extra.is_empty() || groups.len() > 1 {
        for i in 0..curve_cons.len() {
            for j in i + 1..curve_cons.len() {
                let (a, b, g) = curve_cons[i];
                let (c, d, h) = curve_cons[j];
                if g == h || a == c || a == d || b == c || b == d {
                    continue;
                }
                let (pa, pb, pc, pd) = (
                    pts2[a as usize],
                    pts2[b as usize],
                    pts2[c as usize],
                    pts2[d as usize],
                );
                if orient2(pa, pb, pc) * orient2(pa, pb, pd) < 0
                    && orient2(pc, pd, pa) * orient2(pc, pd, pb) < 0
                {
                    out.crossings.push((g.min(h), g.max(h)));
                }
            }
        }
        if !out.crossings.is_empty() {
            out.crossings.sort_unstable();
            out.crossings.dedup();
            return Ok(out);
        }
    }
    let mut cdt = Cdt::new(&pts2);
    let mut cl: Vec<(u32, u32)> = cons.iter().copied().collect();
    cl.sort_unstable();
    for &(a, b) in &cl {
        cdt.add_constraint(a, b);
    }
    let close = |what| UnionError::TooClose {
        point: where_,
        what,
    };
    let tri = match cdt.build() {
        Ok(t) => t,
        Err(e) => {
            use tessera_triangulate::TriangulateError as T;
            return Err(match e {
                T::ConstraintThroughPoint { seg: (a, b), point } => {
                    let err = close(Closeness::ConstraintThroughPoint);
                    let c = gids[point as usize];
                    let on = |x: u32, y: u32| (x == a && y == b) || (x == b && y == a);
                    if let Some(&(_, _, g)) = curve_cons.iter().find(|k| on(k.0, k.1)) {
                        Failure::Fix(
                            Fix::SplitCurve {
                                cluster: ctx.rep[rep as usize],
                                group: g,
                                point: c,
                            },
                            err,
                        )
                    } else {
                        let (ga, gb) = (gids[a as usize], gids[b as usize]);
                        let e = edge_lists.iter().find(|(_, l)| {
                            l.windows(2)
                                .any(|w| (w[0] == ga && w[1] == gb) || (w[0] == gb && w[1] == ga))
                        });
                        match e {
                            Some((e, _)) => Failure::Fix(Fix::SplitEdge(*e, c), err),
                            None => Failure::Error(err),
                        }
                    }
                }
                T::ConstraintsCross { .. } => Failure::Error(close(Closeness::ConstraintsCross)),
                T::DuplicatePoint { a, b } => Failure::Fix(
                    Fix::Merge(gids[a as usize], gids[b as usize]),
                    close(Closeness::OnePosition),
                ),
                e => Failure::Error(UnionError::Arrangement {
                    point: where_,
                    reason: e.to_string(),
                }),
            });
        }
    };
    let tr = &tri.triangulation;
    if let Some((i, &m)) = tr
        .merged
        .iter()
        .enumerate()
        .find(|(i, &m)| m as usize != *i)
    {
        return Err(Failure::Fix(
            Fix::Merge(gids[m as usize], gids[i]),
            close(Closeness::OnePosition),
        ));
    }
    // flood the coverage from the hull
    let nt = tr.triangles.len();
    let mut cov: Vec<Option<Members>> = vec![None; nt];
    let none: Members = Vec::new();
    let tog = |a: u32, b: u32| toggles.get(&(a.min(b), a.max(b))).unwrap_or(&none);
    let mut stack = Vec::new();
    for t in 0..nt {
        if cov[t].is_some() {
            continue;
        }
        let v = tr.triangles[t];
        let Some(k) = (0..3).find(|&k| tr.neighbors[t][k] == u32::MAX) else {
            continue;
        };
        cov[t] = Some(tog(v[(k + 1) % 3], v[(k + 2) % 3]).clone());
        stack.push(t);
        while let Some(t) = stack.pop() {
            let c = cov[t].clone().unwrap_or_default();
            let v = tr.triangles[t];
            for k in 0..3 {
                let n = tr.neighbors[t][k];
                if n == u32::MAX || cov[n as usize].is_some() {
                    continue;
                }
                cov[n as usize] = Some(toggled(&c, tog(v[(k + 1) % 3], v[(k + 2) % 3])));
                stack.push(n as usize);
            }
        }
    }
    for (t, c) in cov.into_iter().enumerate() {
        let c = c.unwrap_or_default();
        if c.is_empty() {
            continue;
        }
        let v = tr.triangles[t];
        let mut f = [
            gids[v[0] as usize],
            gids[v[1] as usize],
            gids[v[2] as usize],
        ];
        if rep_turn < 0 {
            f.swap(1, 2);
        }
        let cover: i32 = c.iter().map(|&i| member_sign[i as usize]).sum();
        out.faces.push(f);
        out.cover.push(cover);
        out.covered_by.push(c);
    }
    if members.len() > 1 {
        // where the coverage changes (a member's boundary, unless two faces of one sheet
        // meet there in the plane): faces on both sides of any other edge have the same
        // winding and join one patch (one label for a region, read at its largest face, not
        // at each sliver a rounding wide)
        for f in &tri.triangulation.triangles {
            for k in 0..3 {
                let (a, b) = (f[k], f[(k + 1) % 3]);
                let inner = interior
                    .get(&(a.min(b), a.max(b)))
                    .copied()
                    .unwrap_or(false);
                if !tog(a, b).is_empty() && !inner {
                    out.curve.push(edge(gids[a as usize], gids[b as usize]));
                }
            }
        }
    }
    Ok(out)
}

/// The shared points on input edge `e`, endpoints included, in order from `e.0` to `e.1`.
fn sorted_on_edge(ctx: &Ctx, e: Edge) -> Vec<u32> {
    let mut v = vec![e.0, e.1];
    if let Some(x) = ctx.edge_pts.get(&e) {
        v.extend(x.iter().copied().filter(|&p| p != e.0 && p != e.1));
    }
    if v.len() > 2 {
        let o = ctx.points[e.0 as usize];
        let d = sub(ctx.points[e.1 as usize], o);
        let t = |id: u32| dot(sub(ctx.points[id as usize], o), d);
        v[1..].sort_by(|&a, &b| t(a).total_cmp(&t(b)).then(a.cmp(&b)));
        v.dedup();
        // e.1 has the largest parameter; keep it last
        if let Some(i) = v.iter().position(|&x| x == e.1) {
            let x = v.remove(i);
            v.push(x);
        }
    }
    v
}

/// The point where three planes (of faces `f, g, h`) meet, in f64.
pub(crate) fn three_planes(pos: &[[f64; 3]], tris: &[[u32; 3]], f: [u32; 3]) -> [f64; 3] {
    let n: [[f64; 3]; 3] = std::array::from_fn(|i| plane_normal(pos, tris[f[i] as usize]));
    let d: [f64; 3] = std::array::from_fn(|i| dot(n[i], pos[tris[f[i] as usize][0] as usize]));
    let (c12, c23, c31) = (cross(n[1], n[2]), cross(n[2], n[0]), cross(n[0], n[1]));
    let det = dot(n[0], c12);
    std::array::from_fn(|k| (d[0] * c12[k] + d[1] * c23[k] + d[2] * c31[k]) / det)
}
