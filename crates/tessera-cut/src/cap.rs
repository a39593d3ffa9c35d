//! Cap reconstruction: boundary half-edges on a plane → closed loops → constrained Delaunay
//! triangulation of the loops in the surface's 2D chart, using exactly the cut vertices.
//!
//! Input: the directed edges lying on one surface, taken from the faces of its negative side.
//! Edges used in both directions are interior to that side and cancel; what remains is the
//! side's boundary on the surface. On a closed, oriented input every vertex has as many
//! outgoing as incoming remaining edges, so chaining yields closed loops (possibly touching at
//! a vertex, or repeating one). Inside/outside of cap triangles comes from crossing parity in
//! [`tessera_triangulate::triangulate_loops`], never from centroid tests.
//!
//! Guarantee: the returned cap triangles use only loop vertices, every loop edge is a cap edge,
//! and for a closed input the negative side's faces plus the cap (oriented toward the positive
//! side) have every edge used twice in opposite directions.
//! Complexity: O(e log e) for e boundary edges plus the triangulation.

use crate::curved::Curved;
use crate::geometry::tri_area;
use crate::surface::Surface;
pub use crate::touch::EdgeSplit;
use rustc_hash::{FxHashMap, FxHashSet};

/// Loops read off a set of boundary half-edges.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Loops {
    /// Closed loops (vertex ids in edge direction; the closing edge is implicit).
    pub closed: Vec<Vec<u32>>,
    /// Chains that do not close (only on open input): vertex ids from start to end.
    pub open: Vec<Vec<u32>>,
}

/// Cancels opposite pairs among the directed edges and chains the rest into loops.
///
/// ```
/// use tessera_cut::cap::chain_loops;
/// // two triangles of a square: the diagonal cancels, the boundary remains
/// let e = [(0, 1), (1, 2), (2, 0), (0, 2), (2, 3), (3, 0)];
/// let l = chain_loops(&e);
/// assert_eq!(l.closed, vec![vec![0, 1, 2, 3]]);
/// assert!(l.open.is_empty());
/// ```
pub fn chain_loops(edges: &[(u32, u32)]) -> Loops {
    let mut set: FxHashSet<(u32, u32)> = FxHashSet::default();
    for &(u, v) in edges {
        if u == v {
            continue;
        }
        if !set.remove(&(v, u)) {
            set.insert((u, v));
        }
    }
    let mut rem: Vec<(u32, u32)> = set.into_iter().collect();
    rem.sort_unstable();
    // CSR by source vertex: rem is sorted, so each source's edges are contiguous.
    let mut first: FxHashMap<u32, usize> = FxHashMap::default();
    for (i, e) in rem.iter().enumerate() {
        first.entry(e.0).or_insert(i);
    }
    let mut used = vec![false; rem.len()];
    let mut next_unused: FxHashMap<u32, usize> = first.clone();
    let mut take = |u: u32, used: &mut Vec<bool>| -> Option<usize> {
        let i = next_unused.get_mut(&u)?;
        while *i < rem.len() && rem[*i].0 == u {
            if !used[*i] {
                used[*i] = true;
                let k = *i;
                *i += 1;
                return Some(k);
            }
            *i += 1;
        }
        None
    };
    let mut out = Loops::default();
    // Incoming counts to start open chains at their beginnings.
    let mut indeg: FxHashMap<u32, i64> = FxHashMap::default();
    for e in &rem {
        *indeg.entry(e.1).or_insert(0) += 1;
        *indeg.entry(e.0).or_insert(0) -= 1;
    }
    // Open chains first (start where out-degree exceeds in-degree).
    let starts: Vec<u32> = {
        let mut s: Vec<u32> = indeg
            .iter()
            .filter(|(_, d)| **d < 0)
            .map(|(v, _)| *v)
            .collect();
        s.sort_unstable();
        s
    };
    for s in starts {
        while let Some(k) = take(s, &mut used) {
            let mut chain = vec![rem[k].0, rem[k].1];
            let mut cur = rem[k].1;
            while let Some(k2) = take(cur, &mut used) {
                cur = rem[k2].1;
                chain.push(cur);
            }
            out.open.push(chain);
        }
    }
    for i in 0..rem.len() {
        if used[i] {
            continue;
        }
        used[i] = true;
        let (u0, v0) = rem[i];
        let mut lp = vec![u0];
        let mut cur = v0;
        let mut closed = true;
        while cur != u0 {
            lp.push(cur);
            match take(cur, &mut used) {
                Some(k) => cur = rem[k].1,
                None => {
                    closed = false;
                    break;
                }
            }
        }
        if closed {
            out.closed.push(lp);
        } else {
            out.open.push(lp);
        }
    }
    out
}

/// Triangulates closed loops lying on `surface`. `pos` gives a vertex id's position.
/// Returns triangles (vertex ids) oriented with their normal toward the surface's positive
/// side, i.e. the cap of the NEGATIVE side; the positive side's cap is the same with every
/// triangle reversed.
pub fn triangulate_cap(
    surface: &dyn Surface,
    loops: &[Vec<u32>],
    pos: impl Fn(u32) -> [f64; 3],
) -> Result<Vec<[u32; 3]>, String> {
    triangulate_cap_folds(surface, loops, pos, |_| false)
}

/// [`triangulate_cap`], also closing folds: where a loop runs `a → b → c` with the three
/// points exactly collinear and turning back at a vertex `b` for which `foldable(b)` holds
/// (the engine passes: a cut vertex of exactly one crossed edge, so the two loop edges at `b`
/// come from the two faces of that edge — a folded sliver of the input), `b` is cut off the
/// loop with the zero-area triangle `(a, c, b)`; where the fold's points are not exactly
/// collinear and loop edges `a → b`, `c → d` cross, the foldable one of `b`, `c` is cut off
/// the same way (a triangle of the fold's own, tiny, size). Turns and crossings elsewhere
/// (two parts of the solid touching on the plane, self-intersecting input) are refused as
/// before.
pub fn triangulate_cap_folds(
    surface: &dyn Surface,
    loops: &[Vec<u32>],
    pos: impl Fn(u32) -> [f64; 3],
    foldable: impl Fn(u32) -> bool,
) -> Result<Vec<[u32; 3]>, String> {
    planar_cap(surface, loops, pos, foldable, false)
        .map(|c| c.0)
        .map_err(|f| f.message)
}

/// [`triangulate_cap_folds`], also triangulating loops that touch: where a loop vertex lies
/// exactly on a loop edge (in the chart) and no fold explains it — the model touches itself
/// on the surface — the vertex is inserted into that edge ([`crate::touch::split_touching`])
/// and the cap triangulated with the touching boundary. Returns the cap and the loop edges
/// split (vertex ids; the caller must split the mesh faces along them on both sides,
/// [`crate::touch::split_faces`], or the cap would not conform).
pub fn triangulate_cap_touching(
    surface: &dyn Surface,
    loops: &[Vec<u32>],
    pos: impl Fn(u32) -> [f64; 3],
    foldable: impl Fn(u32) -> bool,
) -> Result<(Vec<[u32; 3]>, Vec<EdgeSplit>), CapFailure> {
    planar_cap(surface, loops, pos, foldable, true)
}

/// The planar cap: folds closed, and (with `touch`) touching loops split.
fn planar_cap(
    surface: &dyn Surface,
    loops: &[Vec<u32>],
    pos: impl Fn(u32) -> [f64; 3],
    foldable: impl Fn(u32) -> bool,
    touch: bool,
) -> Result<(Vec<[u32; 3]>, Vec<EdgeSplit>), CapFailure> {
    let mut splits: Vec<EdgeSplit> = Vec::new();
    let mut local: FxHashMap<u32, u32> = FxHashMap::default();
    let mut ids: Vec<u32> = Vec::new();
    let mut pts: Vec<[f64; 2]> = Vec::new();
    let mut llocal: Vec<Vec<u32>> = Vec::with_capacity(loops.len());
    for l in loops {
        let mut ll = Vec::with_capacity(l.len());
        for &v in l {
            let id = *local.entry(v).or_insert_with(|| {
                ids.push(v);
                pts.push(surface.chart(pos(v)));
                (ids.len() - 1) as u32
            });
            ll.push(id);
        }
        llocal.push(ll);
    }
    // the loops of the last triangulation tried (with touching vertices inserted)
    let mut cur_loops = llocal.clone();
    let tris = match tessera_triangulate::triangulate_loops(&pts, &llocal) {
        // Every loop is exactly collinear (a zero-area cross-section, from zero-area input
        // triangles): close each loop with a fan of zero-area triangles, which keeps the
        // pieces closed; there is no area to cover.
        Err(tessera_triangulate::TriangulateError::Degenerate { .. }) => {
            let mut out = Vec::new();
            for l in loops {
                for i in 1..l.len().saturating_sub(1) {
                    out.push([l[0], l[i + 1], l[i]]);
                }
            }
            return Ok((out, splits));
        }
        // A loop vertex lies exactly on a loop edge, or two loop edges cross: close the folds,
        // if that is what it is.
        Err(
            e @ (tessera_triangulate::TriangulateError::ConstraintThroughPoint { .. }
            | tessera_triangulate::TriangulateError::ConstraintsCross { .. }),
        ) => {
            let flip = !surface.chart_ccw_is_positive();
            match fold_cap(&pts, &llocal, flip, |b| foldable(ids[b as usize])) {
                Some(t) => {
                    return Ok((
                        t.into_iter()
                            .map(|t| [ids[t[0] as usize], ids[t[1] as usize], ids[t[2] as usize]])
                            .collect(),
                        splits,
                    ))
                }
                // No fold: loops touching (a vertex on another loop's edge, the model
                // touching itself on the surface) are triangulated with the vertex inserted.
                None if touch
                    && matches!(
                        e,
                        tessera_triangulate::TriangulateError::ConstraintThroughPoint { .. }
                    ) =>
                {
                    let s = crate::touch::split_touching(&pts, &mut cur_loops);
                    if s.is_empty() {
                        Err(e)
                    } else {
                        let g = |i: u32| ids[i as usize];
                        splits = s
                            .into_iter()
                            .map(|(a, b, ps)| (g(a), g(b), ps.into_iter().map(g).collect()))
                            .collect();
                        tessera_triangulate::triangulate_loops(&pts, &cur_loops)
                    }
                }
                None => Err(e),
            }
        }
        other => other,
    };
    let tris = tris.map_err(|e| {
        // Name the 3D positions of the points involved.
        let p = |i: u32| {
            ids.get(i as usize)
                .map_or_else(|| "?".to_string(), |&v| tessera_mesh::fmt_point(pos(v)))
        };
        let at = |is: &[u32]| -> Vec<[f64; 3]> {
            is.iter()
                .filter_map(|&i| ids.get(i as usize).map(|&v| pos(v)))
                .collect()
        };
        if let Some(q) = runs_back(&pts, &cur_loops, &e) {
            return CapFailure {
                kind: CapFailureKind::FaceContact,
                message: format!(
                    "the cross-section runs back along itself near {}: two faces of the model \
                     lie on each other there, facing opposite ways (parts resting on each \
                     other along a flat face, or a crack of zero width); a piece cut there \
                     cannot be closed as written - join the touching parts (self-union) or \
                     move the surface off the contact",
                    p(q)
                ),
                at: at(&[q]),
            };
        }
        match e {
            tessera_triangulate::TriangulateError::DuplicatePoint { a, b } => CapFailure {
                kind: CapFailureKind::Other,
                message: format!(
                    "two cut vertices coincide in the cap's chart at {} and {}",
                    p(a),
                    p(b)
                ),
                at: at(&[a, b]),
            },
            tessera_triangulate::TriangulateError::ConstraintsCross { seg_a, seg_b } => {
                CapFailure {
                    kind: CapFailureKind::LoopsCross,
                    message: format!(
                        "cross-section loops cross (self-intersecting input?) near {} - {} and \
                         {} - {}",
                        p(seg_a.0),
                        p(seg_a.1),
                        p(seg_b.0),
                        p(seg_b.1)
                    ),
                    at: at(&[seg_a.0, seg_a.1, seg_b.0, seg_b.1]),
                }
            }
            tessera_triangulate::TriangulateError::ConstraintThroughPoint { seg, point } => {
                CapFailure {
                    kind: CapFailureKind::Other,
                    message: format!(
                        "a cross-section vertex {} lies on the loop edge {} - {}: the model \
                         touches itself there (self-contact); shift the plane slightly",
                        p(point),
                        p(seg.0),
                        p(seg.1)
                    ),
                    at: at(&[point, seg.0, seg.1]),
                }
            }
            other => other.to_string().into(),
        }
    })?;
    let flip = !surface.chart_ccw_is_positive();
    Ok((
        tris.into_iter()
            .map(|t| {
                let g = [ids[t[0] as usize], ids[t[1] as usize], ids[t[2] as usize]];
                if flip {
                    [g[0], g[2], g[1]]
                } else {
                    g
                }
            })
            .collect(),
        splits,
    ))
}

/// Where the triangulator's complaint `e` is a loop running back along itself — a loop vertex
/// on the edge one vertex before or after it in its own loop (what is left once touching
/// vertices are inserted, [`crate::touch::split_touching`]), or two antiparallel loop edges
/// crossing at a point closer to both lines than their rounding (1e-9 of their length) —
/// the loop vertex where it does. Two faces of the model lying on each other make exactly
/// this: the section's boundary goes in along one face and back along the other.
fn runs_back(
    pts: &[[f64; 2]],
    loops: &[Vec<u32>],
    e: &tessera_triangulate::TriangulateError,
) -> Option<u32> {
    use tessera_triangulate::TriangulateError as E;
    let next_to = |u: u32, v: u32, w: u32| -> bool {
        // w next to the loop edge u -> v (or v -> u), in the same loop
        loops.iter().any(|l| {
            let n = l.len();
            (0..n).any(|i| {
                let (a, b) = (l[i], l[(i + 1) % n]);
                ((a, b) == (u, v) || (a, b) == (v, u))
                    && (l[(i + n - 1) % n] == w || l[(i + 2) % n] == w)
            })
        })
    };
    match *e {
        E::ConstraintThroughPoint { seg, point } if next_to(seg.0, seg.1, point) => Some(point),
        E::ConstraintsCross { seg_a, seg_b } => {
            let p = |i: u32| pts[i as usize];
            let d = |a: [f64; 2], b: [f64; 2]| [b[0] - a[0], b[1] - a[1]];
            let (u, v) = (d(p(seg_a.0), p(seg_a.1)), d(p(seg_b.0), p(seg_b.1)));
            let len = |w: [f64; 2]| w[0].hypot(w[1]);
            let (lu, lv) = (len(u), len(v));
            if lu == 0.0 || lv == 0.0 || u[0] * v[0] + u[1] * v[1] >= 0.0 {
                return None;
            }
            // distance of each endpoint to the other edge's line
            let off = |o: [f64; 2], w: [f64; 2], lw: f64, q: [f64; 2]| {
                let r = d(o, q);
                (w[0] * r[1] - w[1] * r[0]).abs() / lw
            };
            let tol = 1e-9 * lu.max(lv);
            let flat = off(p(seg_a.0), u, lu, p(seg_b.0)) <= tol
                && off(p(seg_a.0), u, lu, p(seg_b.1)) <= tol
                && off(p(seg_b.0), v, lv, p(seg_a.0)) <= tol
                && off(p(seg_b.0), v, lv, p(seg_a.1)) <= tol;
            flat.then_some(seg_b.0)
        }
        _ => None,
    }
}

/// Loops with vertex copies replaced ([`alias_loop_copies`]), and the replacement.
pub type AliasedLoops = (Vec<Vec<u32>>, FxHashMap<u32, u32>);

/// Loop vertices at bit-identical positions under different ids (an input touching itself at
/// a point of the cut, with separate vertex copies per sheet there): the loops with every
/// copy replaced by the first id at its position, and that replacement (copy → first id; only
/// copies listed). `None` when no two loop vertices share a position. The triangulator then
/// sees loops touching at one vertex; [`restore_loop_copies`] gives the cap triangles their
/// copies back. O(L) expected for L loop vertices.
pub fn alias_loop_copies(loops: &[Vec<u32>], at: impl Fn(u32) -> [f64; 3]) -> Option<AliasedLoops> {
    let key = |p: [f64; 3]| p.map(|c| (c + 0.0).to_bits());
    let mut first: FxHashMap<[u64; 3], u32> = FxHashMap::default();
    let mut alias: FxHashMap<u32, u32> = FxHashMap::default();
    for &v in loops.iter().flatten() {
        let f = *first.entry(key(at(v))).or_insert(v);
        if f != v {
            alias.insert(v, f);
        }
    }
    if alias.is_empty() {
        return None;
    }
    let canon = loops
        .iter()
        .map(|l| l.iter().map(|v| *alias.get(v).unwrap_or(v)).collect())
        .collect();
    Some((canon, alias))
}

/// Undoes [`alias_loop_copies`] on cap triangles: around each shared position the cap
/// triangles form fans (joined across cap edges that are no loop edge), and each fan is
/// bounded by the loop edges of one copy, which its corners get. Where two copies' loops share
/// an edge (the cut runs along an edge where two sheets touch), the cap triangle's direction
/// along it picks the loop (cap triangles run their boundary against the loops). A fan still
/// bounded by loop edges of two copies is an error naming the edge. O(C + d²) for C cap triangles, d the
/// triangles around a shared position.
pub fn restore_loop_copies(
    tris: &mut [[u32; 3]],
    loops: &[Vec<u32>],
    alias: &FxHashMap<u32, u32>,
) -> Result<(), (u32, u32)> {
    let c = |v: u32| *alias.get(&v).unwrap_or(&v);
    let shared: FxHashSet<u32> = alias.values().copied().collect();
    // loop edges by canonical undirected key, with their original ids
    let mut loop_edges: FxHashMap<(u32, u32), Vec<(u32, u32)>> = FxHashMap::default();
    for l in loops {
        for i in 0..l.len() {
            let (u, v) = (l[i], l[(i + 1) % l.len()]);
            let (cu, cv) = (c(u), c(v));
            loop_edges
                .entry((cu.min(cv), cu.max(cv)))
                .or_default()
                .push((u, v));
        }
    }
    let mut corners: FxHashMap<u32, Vec<(usize, usize)>> = FxHashMap::default();
    for (t, tri) in tris.iter().enumerate() {
        for (k, v) in tri.iter().enumerate() {
            if shared.contains(v) {
                corners.entry(*v).or_default().push((t, k));
            }
        }
    }
    let mut assign: Vec<(usize, usize, u32)> = Vec::new();
    for (&p, cs) in &corners {
        let others = |&(t, k): &(usize, usize)| [tris[t][(k + 1) % 3], tris[t][(k + 2) % 3]];
        let is_loop = |x: u32| loop_edges.contains_key(&(p.min(x), p.max(x)));
        let mut fan = tessera_mesh::topology::UnionFind::new(cs.len());
        for i in 0..cs.len() {
            for j in i + 1..cs.len() {
                let (a, b) = (others(&cs[i]), others(&cs[j]));
                if a.iter().any(|x| !is_loop(*x) && b.contains(x)) {
                    fan.union(i as u32, j as u32);
                }
            }
        }
        let mut copy_of_fan: FxHashMap<u32, u32> = FxHashMap::default();
        for (i, cr) in cs.iter().enumerate() {
            let root = fan.find(i as u32);
            let (t, k) = *cr;
            for x in others(cr) {
                let Some(uses) = loop_edges.get(&(p.min(x), p.max(x))) else {
                    continue;
                };
                // The cap triangle runs its boundary edge against the loop (cap triangles face
                // the positive side, loops run clockwise seen from it): where two copies' loops
                // share the edge (sheets touching along it), the direction picks the copy.
                let fwd = tris[t][(k + 1) % 3] == x; // the triangle runs p -> x
                let against = |&&(u, _): &&(u32, u32)| (c(u) == p) != fwd;
                let matching: Vec<&(u32, u32)> = if uses.len() > 1 {
                    uses.iter().filter(against).collect()
                } else {
                    uses.iter().collect()
                };
                for &&(u, v) in &matching {
                    let copy = if c(u) == p { u } else { v };
                    match copy_of_fan.get(&root) {
                        Some(&other) if other != copy => return Err((u, v)),
                        _ => {
                            copy_of_fan.insert(root, copy);
                        }
                    }
                }
            }
        }
        for (i, &(t, k)) in cs.iter().enumerate() {
            if let Some(&copy) = copy_of_fan.get(&fan.find(i as u32)) {
                assign.push((t, k, copy));
            }
        }
    }
    for (t, k, v) in assign {
        tris[t][k] = v;
    }
    Ok(())
}

/// A cap on a curved surface: triangles over loop vertex ids and new Steiner points
/// (`ids >= base` refer to `points[id − base]`), oriented like [`triangulate_cap`].
pub struct CurvedCap {
    /// Cap triangles (normal toward the positive side).
    pub tris: Vec<[u32; 3]>,
    /// New interior points, on the surface.
    pub points: Vec<[f64; 3]>,
    /// Loop edges split where loops touch (vertex ids; see [`triangulate_cap_touching`]).
    pub splits: Vec<EdgeSplit>,
}

/// Why a cap could not be triangulated. The cut decides what to do next on `kind` (a finer
/// model for [`CapFailureKind::LoopsCross`] and [`CapFailureKind::RefineFailed`] on curved
/// surfaces), never on the message text.
#[derive(Clone, Debug, PartialEq)]
pub struct CapFailure {
    /// What went wrong.
    pub kind: CapFailureKind,
    /// For the user, with positions as numbers.
    pub message: String,
    /// Where, when known: the endpoints of the loop edges involved (the curved cut refines
    /// the model near them before trying again).
    pub at: Vec<[f64; 3]>,
}

/// The kinds of [`CapFailure`] (and of [`crate::CutError::Cap`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum CapFailureKind {
    /// Cross-section loops cross in the cap's chart (boundary chords too coarse for the
    /// loops' separation, or self-intersecting input).
    LoopsCross,
    /// A curved cap could not be refined to the chord tolerance from its boundary.
    RefineFailed,
    /// Following the surface within the tolerance would take about `triangles` cap
    /// triangles, more than the cut allows (refused, not retried).
    RefinementLimit {
        /// The estimate.
        triangles: usize,
    },
    /// The cross-section runs back along itself: two faces of the model lie on each other
    /// where the surface crosses them, facing opposite ways (parts resting on each other
    /// along a flat face, a crack of zero width). No closed piece has that shape as written;
    /// not retried.
    FaceContact,
    /// Anything else: coincident cut vertices, self-contact, inconsistent orientation, open
    /// chains.
    Other,
}

impl From<String> for CapFailure {
    fn from(message: String) -> Self {
        CapFailure {
            kind: CapFailureKind::Other,
            message,
            at: Vec::new(),
        }
    }
}

impl From<&str> for CapFailure {
    fn from(message: &str) -> Self {
        message.to_string().into()
    }
}

/// Start of the message of a curved cap whose loops cross in the chart (the cut retries with a
/// finer model-side refinement before reporting it).
pub const CROSSING: &str = "cross-section loops cross";

/// Start of the message of a curved cap that could not be refined to the chord tolerance
/// (the cut retries with a finer model-side refinement before reporting it).
pub const REFINE_FAILED: &str = "the curved cap could not be refined to the chord tolerance";

/// The points of `pts` at least `gap` (3D) from every segment (a hash grid of cell `gap`).
fn away_from(pts: &[[f64; 3]], segs: &[([f64; 3], [f64; 3])], gap: f64) -> Vec<[f64; 3]> {
    if gap.is_nan() || gap <= 0.0 {
        return pts.to_vec();
    }
    let cell = |x: f64| (x / gap).floor() as i64;
    let mut grid: FxHashMap<(i64, i64, i64), Vec<u32>> = FxHashMap::default();
    for (i, (a, b)) in segs.iter().enumerate() {
        let lo = [a[0].min(b[0]), a[1].min(b[1]), a[2].min(b[2])];
        let hi = [a[0].max(b[0]), a[1].max(b[1]), a[2].max(b[2])];
        let (c0, c1) = (
            [cell(lo[0]), cell(lo[1]), cell(lo[2])],
            [cell(hi[0]), cell(hi[1]), cell(hi[2])],
        );
        if (c1[0] - c0[0] + 1) * (c1[1] - c0[1] + 1) * (c1[2] - c0[2] + 1) > 4096 {
            // a very long segment: fall back to testing it against everything
            grid.entry((i64::MIN, 0, 0)).or_default().push(i as u32);
            continue;
        }
        for x in c0[0]..=c1[0] {
            for y in c0[1]..=c1[1] {
                for z in c0[2]..=c1[2] {
                    grid.entry((x, y, z)).or_default().push(i as u32);
                }
            }
        }
    }
    let far = grid.get(&(i64::MIN, 0, 0)).cloned().unwrap_or_default();
    let g2 = gap * gap;
    let near = |p: [f64; 3], s: &([f64; 3], [f64; 3])| -> bool {
        let (a, b) = *s;
        let d = [b[0] - a[0], b[1] - a[1], b[2] - a[2]];
        let l2 = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
        let t = if l2 > 0.0 {
            (((p[0] - a[0]) * d[0] + (p[1] - a[1]) * d[1] + (p[2] - a[2]) * d[2]) / l2)
                .clamp(0.0, 1.0)
        } else {
            0.0
        };
        let q = [a[0] + t * d[0], a[1] + t * d[1], a[2] + t * d[2]];
        (p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2) + (p[2] - q[2]).powi(2) < g2
    };
    pts.iter()
        .copied()
        .filter(|p| {
            let c = [cell(p[0]), cell(p[1]), cell(p[2])];
            for x in c[0] - 1..=c[0] + 1 {
                for y in c[1] - 1..=c[1] + 1 {
                    for z in c[2] - 1..=c[2] + 1 {
                        if let Some(v) = grid.get(&(x, y, z)) {
                            if v.iter().any(|&i| near(*p, &segs[i as usize])) {
                                return false;
                            }
                        }
                    }
                }
            }
            !far.iter().any(|&i| near(*p, &segs[i as usize]))
        })
        .collect()
}

/// The lifted centroid, among (up to 64 of the largest) chart triangles, farthest in angle
/// from the loop points (a sample of at most 512): the new stereographic pole.
fn far_point(
    tris: &[[u32; 3]],
    pts: &[[f64; 2]],
    p3: &[[f64; 3]],
    chart: &crate::curved::Chart,
) -> [f64; 3] {
    let area = |t: &[u32; 3]| {
        let (a, b, c) = (pts[t[0] as usize], pts[t[1] as usize], pts[t[2] as usize]);
        ((b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0])).abs()
    };
    let mut order: Vec<&[u32; 3]> = tris.iter().collect();
    order.sort_by(|a, b| area(b).total_cmp(&area(a)));
    order.truncate(64);
    let step = (p3.len() / 512).max(1);
    let mut best = (f64::NEG_INFINITY, p3[0]);
    for t in order {
        let c = [
            (pts[t[0] as usize][0] + pts[t[1] as usize][0] + pts[t[2] as usize][0]) / 3.0,
            (pts[t[0] as usize][1] + pts[t[1] as usize][1] + pts[t[2] as usize][1]) / 3.0,
        ];
        let q = chart.inv(c);
        let m = p3
            .iter()
            .step_by(step)
            .map(|p| (p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2) + (p[2] - q[2]).powi(2))
            .fold(f64::INFINITY, f64::min);
        if m > best.0 {
            best = (m, q);
        }
    }
    best.1
}

/// Refinement target: centroids and free edge midpoints of cap triangles within this fraction
/// of the chord tolerance (the rest is margin for triangles that are not equilateral).
const LIMIT: f64 = 0.8;

/// The lattice's equilateral triangles sit at this fraction of the tolerance, below [`LIMIT`]
/// so that the Delaunay triangles of the (slightly jittered) lattice pass without refinement.
const LATTICE: f64 = 0.6;

/// Most crossings of a curved cap's loops reported for the local refinement around them.
const MAX_CROSSINGS: usize = 4096;

/// Most Steiner points one curved cap may receive (a guard, far above useful tolerances).
pub const MAX_CAP_POINTS: usize = 2_000_000;

/// Triangulates closed loops on a curved surface in the surface's chart, adding interior
/// Steiner points (lifted onto the surface) until every cap triangle's centroid and free edge
/// midpoints lie within `0.8 tol` of the surface (seeded by a lattice of the surface), with a 20° minimum chart angle (the charts
/// are conformal, so no cap triangle is a sliver). The boundary keeps exactly the loop vertices.
///
/// Spheres: the stereographic pole must lie outside the cap. The first chart's pole is the
/// direction farthest from the loops; if the triangulated region then has the wrong
/// orientation (the pole was inside the material, so the parity region is the complement),
/// the pole is moved into a triangle of that complement and the cap is triangulated again.
pub fn triangulate_curved_cap(
    cv: &dyn Curved,
    loops: &[Vec<u32>],
    pos: impl Fn(u32) -> [f64; 3],
    base: u32,
    tol: f64,
    max_triangles: usize,
) -> Result<CurvedCap, CapFailure> {
    use tessera_triangulate::refine::{triangulate_loops_refined_by, RefineOptions};
    let mut local: FxHashMap<u32, u32> = FxHashMap::default();
    let mut ids: Vec<u32> = Vec::new();
    let mut p3: Vec<[f64; 3]> = Vec::new();
    let mut llocal: Vec<Vec<u32>> = Vec::with_capacity(loops.len());
    for l in loops {
        let mut ll = Vec::with_capacity(l.len());
        for &v in l {
            let id = *local.entry(v).or_insert_with(|| {
                ids.push(v);
                p3.push(pos(v));
                (ids.len() - 1) as u32
            });
            ll.push(id);
        }
        llocal.push(ll);
    }
    let first_edge = loops
        .iter()
        .find(|l| l.len() >= 2)
        .map(|l| (l[0], l[1]))
        .ok_or("a cap loop with fewer than two vertices")?;
    let name = |e: tessera_triangulate::TriangulateError,
                pts: &[[f64; 2]],
                cur: &[Vec<u32>]|
     -> CapFailure {
        let p = |i: u32| {
            p3.get(i as usize)
                .map_or_else(|| "?".to_string(), |&q| tessera_mesh::fmt_point(q))
        };
        match e {
            tessera_triangulate::TriangulateError::DuplicatePoint { a, b } => format!(
                "two cut vertices coincide in the cap's chart at {} and {}",
                p(a),
                p(b)
            )
            .into(),
            tessera_triangulate::TriangulateError::ConstraintsCross { seg_a, seg_b } => {
                CapFailure {
                    kind: CapFailureKind::LoopsCross,
                    message: format!(
                        "{CROSSING} on the curved surface near {} - {} and {} - {} \
                         (two walls of the model touch or lie on each other there, closer \
                         than the cut's chords could be refined to tell apart, or the input \
                         intersects itself: move or resize the surface slightly)",
                        p(seg_a.0),
                        p(seg_a.1),
                        p(seg_b.0),
                        p(seg_b.1)
                    ),
                    // every crossing, not just the one the triangulator met first: the
                    // cut refines the model around all of them at once
                    // and every place where two loops come closer than the chords' sagitta
                    // (in another chart they would cross there)
                    at: {
                        let mut all = crate::touch::crossings(pts, cur, MAX_CROSSINGS);
                        all.push([seg_a.0, seg_a.1, seg_b.0, seg_b.1]);
                        let mut at: Vec<[f64; 3]> = all
                            .iter()
                            .flatten()
                            .filter_map(|&i| p3.get(i as usize).copied())
                            .collect();
                        at.extend(crate::touch::close_pairs(
                            &p3,
                            cur,
                            cv.curvature(),
                            MAX_CROSSINGS,
                        ));
                        at
                    },
                }
            }
            tessera_triangulate::TriangulateError::ConstraintThroughPoint { seg, point } => {
                format!(
                    "a cross-section vertex {} lies on the loop edge {} - {} in the cap's \
                     chart (self-contact); shift the surface slightly",
                    p(point),
                    p(seg.0),
                    p(seg.1)
                )
                .into()
            }
            other => other.to_string().into(),
        }
    };
    let mut pole: Option<[f64; 3]> = None;
    for attempt in 0..2 {
        let chart = cv.cap_chart(&p3, pole);
        let pts: Vec<[f64; 2]> = p3.iter().map(|p| chart.fwd(*p)).collect();
        let flip = !chart.ccw_is_positive(cv.as_surface(), p3[0]);
        let orient = |t: [u32; 3]| if flip { [t[0], t[2], t[1]] } else { t };
        let mut prof = crate::profile::Prof::new();
        // 1. orientation check on the plain CDT (cheap)
        // Loops touching in the chart (a vertex exactly on another loop's edge): the vertex
        // is inserted into the edge, as for planar caps.
        let mut cur = llocal.clone();
        let mut splits: Vec<EdgeSplit> = Vec::new();
        let plain = match tessera_triangulate::triangulate_loops(&pts, &cur) {
            Err(e @ tessera_triangulate::TriangulateError::ConstraintThroughPoint { .. }) => {
                let s = crate::touch::split_touching(&pts, &mut cur);
                if s.is_empty() {
                    return Err(name(e, &pts, &cur));
                }
                let g = |i: u32| ids[i as usize];
                splits = s
                    .into_iter()
                    .map(|(a, b, ps)| (g(a), g(b), ps.into_iter().map(g).collect()))
                    .collect();
                tessera_triangulate::triangulate_loops(&pts, &cur)
                    .map_err(|e| name(e, &pts, &cur))?
            }
            Err(tessera_triangulate::TriangulateError::Degenerate { .. }) => {
                let mut out = Vec::new();
                for l in loops {
                    for i in 1..l.len().saturating_sub(1) {
                        out.push([l[0], l[i + 1], l[i]]);
                    }
                }
                return Ok(CurvedCap {
                    tris: out,
                    points: Vec::new(),
                    splits: Vec::new(),
                });
            }
            r => r.map_err(|e| name(e, &pts, &cur))?,
        };
        // (the first loop's first edge, after any split)
        let (fa, fb) = match cur.iter().find(|l| l.len() >= 2) {
            Some(l) if !splits.is_empty() => (l[0], l[1]),
            _ => (local[&first_edge.0], local[&first_edge.1]),
        };
        let has = |a: u32, b: u32| {
            plain.iter().any(|t| {
                let t = orient(*t);
                (0..3).any(|k| t[k] == a && t[(k + 1) % 3] == b)
            })
        };
        if !has(fb, fa) {
            if has(fa, fb) && cv.is_closed() && attempt == 0 {
                // The pole was inside the material, so the triangulated region is the
                // complement: move the pole into it, as far from the loops as we can find
                // (a pole next to a loop would stretch the chart beyond use).
                pole = Some(far_point(&plain, &pts, &p3, &chart));
                continue;
            }
            return Err(format!(
                "the cap of the curved surface near {} has inconsistent orientation \
                 (self-intersecting input?)",
                tessera_mesh::fmt_point(p3[0])
            )
            .into());
        }
        prof.lap("    cap: plain CDT + orientation");
        // The cap's size decides its cost: about one lattice point per hexagonal cell of the
        // lattice below, two triangles per point. Estimated from the plain CDT's area (the
        // loops' chords), refused before any work when over the limit.
        {
            let spacing = (6.0 * LATTICE * tol / cv.curvature().max(1e-300)).sqrt();
            let area: f64 = plain
                .iter()
                .map(|t| tri_area(p3[t[0] as usize], p3[t[1] as usize], p3[t[2] as usize]))
                .sum();
            let cell = 0.5 * 3f64.sqrt() * spacing * spacing;
            let estimate = 2.0 * area / cell.max(1e-300) + plain.len() as f64;
            if estimate > max_triangles as f64 {
                return Err(CapFailure {
                    kind: CapFailureKind::RefinementLimit {
                        triangles: estimate.min(usize::MAX as f64 / 2.0) as usize,
                    },
                    message: String::new(),
                    at: Vec::new(),
                });
            }
        }
        // 2. refinement to the chord tolerance
        let half = LIMIT * tol;
        let split = |t: &[[f64; 2]; 3], constrained: [bool; 3]| -> bool {
            let q = [chart.inv(t[0]), chart.inv(t[1]), chart.inv(t[2])];
            let c = [
                (q[0][0] + q[1][0] + q[2][0]) / 3.0,
                (q[0][1] + q[1][1] + q[2][1]) / 3.0,
                (q[0][2] + q[1][2] + q[2][2]) / 3.0,
            ];
            if cv.deviation(c).abs() > half {
                return true;
            }
            (0..3).any(|k| {
                if constrained[k] {
                    return false;
                }
                let (a, b) = (q[(k + 1) % 3], q[(k + 2) % 3]);
                let m = [
                    0.5 * (a[0] + b[0]),
                    0.5 * (a[1] + b[1]),
                    0.5 * (a[2] + b[2]),
                ];
                cv.deviation(m).abs() > half
            })
        };
        // Seeds: a lattice on the surface whose equilateral triangles meet the tolerance
        // (centroid depth ≈ d²/(6r) = 0.6 tol), minus the points near the boundary; the
        // refinement then only fixes what the boundary leaves.
        let spacing = (6.0 * LATTICE * tol / cv.curvature().max(1e-300)).sqrt();
        let steiner = match cv.lattice(&p3, spacing) {
            Some(lat) => {
                let segs: Vec<([f64; 3], [f64; 3])> = loops
                    .iter()
                    .flat_map(|l| (0..l.len()).map(move |i| (l[i], l[(i + 1) % l.len()])))
                    .map(|(a, b)| (pos(a), pos(b)))
                    .collect();
                away_from(&lat, &segs, 0.5 * spacing)
                    .into_iter()
                    .map(|p| chart.fwd(p))
                    .collect()
            }
            None => Vec::new(),
        };
        prof.lap("    cap: lattice");
        let max_points = MAX_CAP_POINTS.min(max_triangles / 2 + 1);
        let opts = RefineOptions {
            max_edge: None,
            min_angle_deg: Some(20.0),
            max_points,
            steiner,
        };
        let (all, tris) = triangulate_loops_refined_by(&pts, &cur, &opts, &split)
            .map_err(|e| name(e, &pts, &cur))?;
        prof.lap("    cap: refined CDT");
        let n0 = ids.len();
        let points: Vec<[f64; 3]> = all[n0..].iter().map(|w| chart.inv(*w)).collect();
        // The refinement must have reached the tolerance (it cannot where the boundary
        // chords themselves are too long, or the chart too stretched): report it for a retry
        // with a finer model, never return a cap off the surface.
        let lift = |i: u32| -> [f64; 3] {
            if (i as usize) < n0 {
                p3[i as usize]
            } else {
                points[i as usize - n0]
            }
        };
        let worst = tris
            .iter()
            .map(|t| {
                let q = [lift(t[0]), lift(t[1]), lift(t[2])];
                let c = [
                    (q[0][0] + q[1][0] + q[2][0]) / 3.0,
                    (q[0][1] + q[1][1] + q[2][1]) / 3.0,
                    (q[0][2] + q[1][2] + q[2][2]) / 3.0,
                ];
                cv.deviation(c).abs()
            })
            .fold(0.0, f64::max);
        prof.lap("    cap: lift + check");
        if worst > tol && points.len() >= max_points {
            // the refinement stopped at its budget: a finer model would only cost more
            return Err(CapFailure {
                kind: CapFailureKind::RefinementLimit {
                    triangles: 2 * tris.len(),
                },
                message: String::new(),
                at: Vec::new(),
            });
        }
        if worst > tol {
            return Err(CapFailure {
                kind: CapFailureKind::RefineFailed,
                message: format!(
                    "{REFINE_FAILED} (a cap triangle lies {worst:.3} mm off the curved surface \
                     near {}; the model's triangles there are too coarse for the chord \
                     tolerance)",
                    tessera_mesh::fmt_point(p3[0])
                ),
                at: Vec::new(),
            });
        }
        let g = |i: u32| -> u32 {
            if (i as usize) < n0 {
                ids[i as usize]
            } else {
                base + (i - n0 as u32)
            }
        };
        let tris = tris
            .into_iter()
            .map(|t| orient([g(t[0]), g(t[1]), g(t[2])]))
            .collect();
        return Ok(CurvedCap {
            tris,
            points,
            splits,
        });
    }
    Err(format!(
        "no projection pole outside the cap of the sphere near {} was found",
        tessera_mesh::fmt_point(p3[0])
    )
    .into())
}

/// The cap of loops in which a vertex lies exactly on a loop edge or two loop edges cross, in
/// cap orientation (local indices); `None` when the loops cannot be triangulated even after
/// closing folds (or no fold was found).
///
/// Where a loop runs `a → b → c` with `a, b, c` exactly collinear (exact orientation) and
/// turning back at a `foldable` vertex `b` (a folded sliver of the input crossed by the
/// plane: the cross-section doubles back on itself), `b` is cut off: the loop runs `a → c`
/// and the zero-area triangle `(a, c, b)` carries the reversed edges `b → a`, `c → b` the cap
/// owes the surface and `a → c` matching the new loop edge. Repeated until no loop turns back,
/// then the loops are triangulated; each crossing the triangulator then reports between
/// loop edges one edge apart is a fold that did not round to collinear points, closed by
/// [`unfold_crossing`]. The cap's boundary is unchanged, so the pieces stay closed (a new
/// edge that would be used more than twice is caught by the engine).
fn fold_cap(
    pts: &[[f64; 2]],
    loops: &[Vec<u32>],
    flip: bool,
    foldable: impl Fn(u32) -> bool,
) -> Option<Vec<[u32; 3]>> {
    use crate::predicates::{orient2d, Sign};
    // True when the collinear walk a → b → c turns back at b (b is not strictly between).
    let turns = |a: u32, b: u32, c: u32| -> bool {
        let (pa, pb, pc) = (pts[a as usize], pts[b as usize], pts[c as usize]);
        if pa == pb || pb == pc || !foldable(b) || orient2d(pa, pb, pc) != Sign::Zero {
            return false;
        }
        // Collinear and b ≠ a: compare along a coordinate in which they differ (exact).
        let k = if pa[0] != pb[0] { 0 } else { 1 };
        (pb[k] > pa[k]) != (pc[k] > pb[k])
    };
    let mut fans: Vec<[u32; 3]> = Vec::new();
    let mut unfolded: Vec<Vec<u32>> = Vec::with_capacity(loops.len());
    for l in loops {
        let mut l = l.clone();
        let mut changed = true;
        while changed && l.len() >= 3 {
            changed = false;
            let mut i = 0;
            while i < l.len() && l.len() >= 3 {
                let n = l.len();
                let (a, b, c) = (l[(i + n - 1) % n], l[i], l[(i + 1) % n]);
                if a == c {
                    // an antenna a → b → a: both edges go
                    let hi = i.max((i + 1) % n);
                    let lo = i.min((i + 1) % n);
                    l.remove(hi);
                    l.remove(lo);
                    changed = true;
                } else if turns(a, b, c) {
                    fans.push([a, c, b]);
                    l.remove(i);
                    changed = true;
                } else {
                    i += 1;
                }
            }
        }
        if l.len() >= 3 {
            unfolded.push(l);
        }
    }
    // Folds on faces that are not axis-aligned round to points that are not exactly
    // collinear: the walk back makes loop edges `a → b` and `c → d` cross, with `b → c` the
    // fold's own edge. Cut the foldable one of `b`, `c` off as above and try again.
    for _ in 0..MAX_FOLDS {
        if unfolded.is_empty() {
            return Some(fans);
        }
        match tessera_triangulate::triangulate_loops(pts, &unfolded) {
            Ok(tris) if !fans.is_empty() => {
                fans.extend(
                    tris.into_iter()
                        .map(|t| if flip { [t[0], t[2], t[1]] } else { t }),
                );
                return Some(fans);
            }
            Err(tessera_triangulate::TriangulateError::ConstraintsCross { seg_a, seg_b }) => {
                if !unfold_crossing(&mut unfolded, seg_a, seg_b, &foldable, &mut fans) {
                    return None;
                }
            }
            _ => return None,
        }
    }
    None
}

/// At most this many crossing folds are closed in one cap (each costs a triangulation).
const MAX_FOLDS: usize = 64;

/// Where loop edges `seg_a` and `seg_b` cross and are one edge apart in the same loop
/// (`a → b → c → d` with `a → b` crossing `c → d`), cuts `b` (or else `c`) off the loop with
/// the triangle `(a, c, b)` (resp. `(b, d, c)`) if it is `foldable`. Returns false when the
/// crossing is not such a fold.
fn unfold_crossing(
    loops: &mut Vec<Vec<u32>>,
    seg_a: (u32, u32),
    seg_b: (u32, u32),
    foldable: &impl Fn(u32) -> bool,
    fans: &mut Vec<[u32; 3]>,
) -> bool {
    let same = |e: (u32, u32), s: (u32, u32)| e == s || e == (s.1, s.0);
    for l in loops.iter_mut() {
        let n = l.len();
        if n < 4 {
            continue;
        }
        for i in 0..n {
            let e0 = (l[i], l[(i + 1) % n]);
            let e2 = (l[(i + 2) % n], l[(i + 3) % n]);
            if !((same(e0, seg_a) && same(e2, seg_b)) || (same(e0, seg_b) && same(e2, seg_a))) {
                continue;
            }
            let (a, b, c, d) = (l[i], l[(i + 1) % n], l[(i + 2) % n], l[(i + 3) % n]);
            if foldable(b) {
                fans.push([a, c, b]);
                l.remove((i + 1) % n);
            } else if foldable(c) {
                fans.push([b, d, c]);
                l.remove((i + 2) % n);
            } else {
                return false;
            }
            loops.retain(|l| l.len() >= 3);
            return true;
        }
    }
    false
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::surface::Plane;

    /// The loop's edges plus the cap's: every directed edge once and its twin once.
    /// Signed area of triangles over `pts`, projected on the xy plane.
    fn xy_area(pts: &[[f64; 3]], t: &[[u32; 3]]) -> f64 {
        t.iter()
            .map(|t| {
                let (a, b, c) = (pts[t[0] as usize], pts[t[1] as usize], pts[t[2] as usize]);
                0.5 * ((b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]))
            })
            .sum()
    }

    fn assert_closes(l: &[u32], t: &[[u32; 3]]) {
        let mut count: FxHashMap<(u32, u32), i32> = FxHashMap::default();
        let loop_edges = (0..l.len()).map(|i| (l[i], l[(i + 1) % l.len()]));
        let cap_edges = t
            .iter()
            .flat_map(|t| (0..3).map(move |e| (t[e], t[(e + 1) % 3])));
        for (u, v) in loop_edges.chain(cap_edges) {
            *count.entry((u, v)).or_insert(0) += 1;
        }
        for (&(u, v), &c) in &count {
            assert_eq!(c, 1, "edge {u}-{v} used {c} times in one direction");
            assert_eq!(count.get(&(v, u)), Some(&1), "edge {u}-{v} unpaired");
        }
    }

    #[test]
    fn pinched_and_nested_loops() {
        // Two squares touching at vertex 2 (figure-8), and a square with a square hole.
        let e = [
            (0, 1),
            (1, 2),
            (2, 3),
            (3, 0),
            (2, 4),
            (4, 5),
            (5, 6),
            (6, 2),
        ];
        let l = chain_loops(&e);
        let total: usize = l.closed.iter().map(|c| c.len()).sum();
        assert_eq!(total, 8);
        assert!(l.open.is_empty());
        let e = [
            (0, 1),
            (1, 2),
            (2, 3),
            (3, 0),
            (10, 13),
            (13, 12),
            (12, 11),
            (11, 10),
        ];
        let l = chain_loops(&e);
        assert_eq!(l.closed.len(), 2);
    }

    #[test]
    fn open_chain_reported() {
        let e = [(0, 1), (1, 2), (2, 3)];
        let l = chain_loops(&e);
        assert!(l.closed.is_empty());
        assert_eq!(l.open, vec![vec![0, 1, 2, 3]]);
    }

    #[test]
    fn folded_loop_is_closed_by_zero_area_triangles() {
        // A 4 × 4 square whose bottom side doubles back on itself (a folded input sliver):
        // 4,0 → 2,0 → 2.5,0 → 1,0 (clockwise seen from +z, as the negative side's loops run).
        let pts = [
            [0.0, 0.0, 0.0],
            [0.0, 4.0, 0.0],
            [4.0, 4.0, 0.0],
            [4.0, 0.0, 0.0],
            [2.0, 0.0, 0.0],
            [2.5, 0.0, 0.0],
            [1.0, 0.0, 0.0],
        ];
        let lp = vec![vec![0, 1, 2, 3, 4, 5, 6]];
        let pl = Plane::through([0.0, 0.0, 0.0], [0.0, 0.0, 1.0]).unwrap();
        let err = triangulate_cap(&pl, &lp, |v| pts[v as usize]).unwrap_err();
        // (not foldable: the loop running back along itself is named as such)
        assert!(err.contains("runs back along itself"), "{err}");
        // Only the turning points may be folded away.
        let t = triangulate_cap_folds(&pl, &lp, |v| pts[v as usize], |v| v == 4 || v == 5).unwrap();
        // Loop edges plus cap edges: every edge twice, in opposite directions.
        assert_closes(&lp[0], &t);
        let area = xy_area(&pts, &t);
        assert_eq!(area, 16.0);
        // A turn at a vertex that is not foldable is still refused.
        assert!(triangulate_cap_folds(&pl, &lp, |v| pts[v as usize], |v| v == 6).is_err());
    }

    #[test]
    fn crossing_fold_is_cut_off() {
        // The bottom side runs back a little at 1.9,0 and crosses itself (a fold on a face
        // that is not axis-aligned rounds to points off the line).
        let pts = [
            [0.0, 0.0, 0.0],
            [0.0, 4.0, 0.0],
            [4.0, 4.0, 0.0],
            [4.0, 0.0, 0.0],
            [3.0, 0.0, 0.0],
            [1.9, 0.0, 0.0],
            [2.1, 0.001, 0.0],
            [1.0, -0.01, 0.0],
        ];
        let lp = vec![(0..8).collect::<Vec<u32>>()];
        let pl = Plane::through([0.0, 0.0, 0.0], [0.0, 0.0, 1.0]).unwrap();
        let err = triangulate_cap(&pl, &lp, |v| pts[v as usize]).unwrap_err();
        assert!(err.contains("cross"), "{err}");
        let t = triangulate_cap_folds(&pl, &lp, |v| pts[v as usize], |v| v == 5 || v == 6).unwrap();
        assert_closes(&lp[0], &t);
        let l = &lp[0];
        // signed area: that of the loop itself (the cap's boundary is the loop, reversed)
        let shoelace: f64 = (0..l.len())
            .map(|i| {
                let (p, q) = (pts[l[i] as usize], pts[l[(i + 1) % l.len()] as usize]);
                0.5 * (p[0] * q[1] - q[0] * p[1])
            })
            .sum();
        let area = xy_area(&pts, &t);
        assert!((area + shoelace).abs() < 1e-12, "{area} vs {shoelace}");
        assert!((area - 16.0).abs() < 0.05, "{area}");
        // not foldable: still refused
        assert!(triangulate_cap_folds(&pl, &lp, |v| pts[v as usize], |_| false).is_err());
    }

    #[test]
    fn square_with_hole_cap() {
        let pts = [
            [0.0, 0.0, 1.0],
            [3.0, 0.0, 1.0],
            [3.0, 3.0, 1.0],
            [0.0, 3.0, 1.0],
            [1.0, 1.0, 1.0],
            [1.0, 2.0, 1.0],
            [2.0, 2.0, 1.0],
            [2.0, 1.0, 1.0],
        ];
        let pl = Plane::through([0.0, 0.0, 1.0], [0.0, 0.0, 1.0]).unwrap();
        let t = triangulate_cap(&pl, &[vec![0, 1, 2, 3], vec![4, 5, 6, 7]], |v| {
            pts[v as usize]
        })
        .unwrap();
        assert_eq!(t.len(), 8);
        let area = xy_area(&pts, &t);
        assert!((area - 8.0).abs() < 1e-12, "{area}");
        let down = Plane::through([0.0, 0.0, 1.0], [0.0, 0.0, -1.0]).unwrap();
        let t = triangulate_cap(&down, &[vec![0, 1, 2, 3], vec![4, 5, 6, 7]], |v| {
            pts[v as usize]
        })
        .unwrap();
        let area = xy_area(&pts, &t);
        assert!((area + 8.0).abs() < 1e-12, "{area}");
    }
}
