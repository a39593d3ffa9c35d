//! Quality refinement of a loop triangulation with interior Steiner points (Ruppert/Chew style),
//! never splitting the boundary.
//!
//! Starting from the constrained Delaunay triangulation of the loops ([`crate::cdt`]), given
//! Steiner points are inserted first (those strictly inside the region; others are skipped),
//! then bad triangles get the circumcentre of the triangle inserted, restoring the constrained
//! Delaunay property by flips that never touch a constraint:
//! - *too big*: the longest non-constraint edge exceeds `max_edge` (boundary edges are never
//!   split, so next to a boundary edge longer than `2 max_edge` this target cannot be met);
//! - *too skinny*: the smallest angle is below `min_angle_deg` (capped at 30°), only for
//!   triangles whose shortest edge is at least half the shortest boundary edge (and half
//!   `max_edge`; this bounds the
//!   point density, so refinement terminates even near small input angles).
//!
//! A circumcentre outside the region, on a constraint, or closer to any constraint segment
//! than a gap (0.3 `max_edge` for too-big triangles, 0.3 times the shortest edge for skinny
//! ones) is rejected; a too-big triangle then gets the midpoint of its longest non-constraint
//! edge instead (same test), a skinny one is left as is.
//! Keeping new points away from the boundary segments, which Ruppert would split and we must
//! not, is what makes the refinement terminate next to long or sharp boundaries.
//!
//! Guarantee: the boundary keeps exactly its vertices (every loop edge is an edge of the
//! output); all triangles are strictly counter-clockwise; new points are strictly inside the
//! region. The quality bounds are targets, reached wherever the boundary allows.
//!
//! Complexity: O((n + m) log(n + m)) expected for m inserted points (each insertion O(1)
//! expected flips), plus a rescan of the triangles per refinement pass and a scan of the
//! boundary segments per candidate point (O(m·s) for s segments).

use crate::cdt::{loops_core, LoopsCore};
use crate::error::{Result, TriangulateError};
use crate::topology::{nxt, prv, Core, Loc, CONSTRAINED};
use crate::voronoi::circumcenter;

/// All points (inputs first, then new ones) and the inside triangles.
pub type Refined = (Vec<[f64; 2]>, Vec<[u32; 3]>);

/// Options of [`triangulate_loops_refined`].
#[derive(Debug, Clone, PartialEq)]
pub struct RefineOptions {
    /// Target maximum length of interior edges.
    pub max_edge: Option<f64>,
    /// Target minimum angle in degrees (default 20; values above 30 are capped to 30).
    pub min_angle_deg: Option<f64>,
    /// Maximum number of points added by refinement (given Steiner points not counted).
    pub max_points: usize,
    /// Extra interior points to insert first (skipped if outside the region or coinciding).
    pub steiner: Vec<[f64; 2]>,
}

impl Default for RefineOptions {
    fn default() -> Self {
        RefineOptions {
            max_edge: None,
            min_angle_deg: Some(20.0),
            max_points: 100_000,
            steiner: Vec::new(),
        }
    }
}

/// Triangulates the loops like [`crate::triangulate_loops`], then refines the interior.
///
/// Returns all points (the input points unchanged, then the given Steiner points, then the
/// refinement points) and the counter-clockwise inside triangles indexing them. Skipped Steiner
/// points stay in the returned list but no triangle uses them.
///
/// ```
/// use tessera_triangulate::refine::{triangulate_loops_refined, RefineOptions};
/// let pts = [[0.0, 0.0], [10.0, 0.0], [10.0, 10.0], [0.0, 10.0]];
/// let opts = RefineOptions { max_edge: Some(3.0), ..Default::default() };
/// let (all, tris) = triangulate_loops_refined(&pts, &[vec![0, 1, 2, 3]], &opts).unwrap();
/// assert!(all.len() > 4 && tris.len() > 2);
/// ```
pub fn triangulate_loops_refined(
    points: &[[f64; 2]],
    loops: &[Vec<u32>],
    opts: &RefineOptions,
) -> Result<Refined> {
    triangulate_loops_refined_by(points, loops, opts, &|_, _| false)
}

/// A caller's refinement test: the triangle's corners (counter-clockwise) and, per edge `k`
/// (the edge opposite corner `k`), whether it is a constraint (boundary) edge, which is never
/// split. Returning `true` marks the triangle *too big*.
pub type SplitTest<'a> = dyn Fn(&[[f64; 2]; 3], [bool; 3]) -> bool + 'a;

/// [`triangulate_loops_refined`] with an extra *too big* test supplied by the caller, e.g.
/// the deviation of a lifted triangle from a curved surface (the curved cut's caps). A marked
/// triangle gets its circumcentre (or the midpoint of its longest free edge) inserted, with
/// the same admissibility rules as a triangle longer than `max_edge`.
///
/// ```
/// use tessera_triangulate::refine::{triangulate_loops_refined_by, RefineOptions};
/// let pts = [[0.0, 0.0], [10.0, 0.0], [10.0, 10.0], [0.0, 10.0]];
/// // refine only near the corner (0, 0)
/// let near = |t: &[[f64; 2]; 3], _: [bool; 3]| {
///     let c = [(t[0][0] + t[1][0] + t[2][0]) / 3.0, (t[0][1] + t[1][1] + t[2][1]) / 3.0];
///     let big = t.iter().any(|p| (p[0] - c[0]).hypot(p[1] - c[1]) > 1.0);
///     big && c[0] + c[1] < 8.0
/// };
/// let opts = RefineOptions::default();
/// let (all, tris) = triangulate_loops_refined_by(&pts, &[vec![0, 1, 2, 3]], &opts, &near).unwrap();
/// assert!(all.len() > 4 && tris.len() > 2);
/// ```
pub fn triangulate_loops_refined_by(
    points: &[[f64; 2]],
    loops: &[Vec<u32>],
    opts: &RefineOptions,
    split: &SplitTest<'_>,
) -> Result<Refined> {
    if let Some(m) = opts.max_edge {
        if !(m.is_finite() && m > 0.0) {
            return Err(TriangulateError::InvalidOption(format!(
                "max_edge must be a finite number > 0, got {m}"
            )));
        }
    }
    if let Some(a) = opts.min_angle_deg {
        if !(a.is_finite() && a >= 0.0) {
            return Err(TriangulateError::InvalidOption(format!(
                "min_angle_deg must be a finite number >= 0, got {a}"
            )));
        }
    }
    for (i, p) in opts.steiner.iter().enumerate() {
        if !p[0].is_finite() || !p[1].is_finite() {
            return Err(TriangulateError::InvalidOption(format!(
                "Steiner point {i} is not finite"
            )));
        }
    }
    let (mut core, global, mut ins) = match loops_core(points, loops, false)? {
        LoopsCore::Full {
            core,
            global,
            inside,
        } => (core, global, inside),
        LoopsCore::Triangle(_) => return Err(TriangulateError::Internal("unexpected fast path")),
    };
    let n_local = core.pts.len();
    // local -> output index
    let mut out_index: Vec<u32> = global.clone();
    let base = points.len() as u32;
    let mut out_points: Vec<[f64; 2]> = points.to_vec();
    let add_point =
        |core: &mut Core, out_points: &mut Vec<[f64; 2]>, out_index: &mut Vec<u32>, p| {
            core.pts.push(p);
            out_index.push(base + (out_points.len() - points.len()) as u32);
            out_points.push(p);
            (core.pts.len() - 1) as u32
        };
    // Given points keep their order in the output, but are inserted level by level (indices
    // with more trailing zero bits first, ascending within a level): each level doubles the
    // density evenly and runs in the caller's (usually spatially coherent) order, so an
    // insertion costs O(1) expected flips and a short walk, instead of cascading flips through
    // the long thin triangles of a boundary-only triangulation.
    let ids: Vec<u32> = opts
        .steiner
        .iter()
        .map(|&p| add_point(&mut core, &mut out_points, &mut out_index, p))
        .collect();
    let mut order: Vec<u32> = (0..ids.len() as u32).collect();
    order.sort_by_key(|&i| (std::cmp::Reverse((i + 1).trailing_zeros()), i));
    for i in order {
        let v = ids[i as usize];
        let p = core.pts[v as usize];
        let Ok(loc) = core.locate(p) else { continue };
        if let Some(s) = admissible(&core, &ins, loc) {
            core.insert_at(v, loc);
            ins.resize(core.tris.len(), s);
        }
    }
    // shortest boundary edge (density floor for the angle criterion)
    let mut hmin = f64::INFINITY;
    for (t, tv) in core.tris.iter().enumerate() {
        for k in 0..3 {
            if core.flags[t][k] & CONSTRAINED != 0 {
                hmin = hmin.min(dist(core.p(tv[nxt(k)]), core.p(tv[prv(k)])));
            }
        }
    }
    let mut segs: Vec<([f64; 2], [f64; 2])> = Vec::new();
    for (t, tv) in core.tris.iter().enumerate() {
        for k in 0..3 {
            if core.flags[t][k] & CONSTRAINED != 0
                && (tv[nxt(k)] < tv[prv(k)] || core.nbrs[t][k] == crate::topology::NONE)
            {
                segs.push((core.p(tv[nxt(k)]), core.p(tv[prv(k)])));
            }
        }
    }
    let grid = SegTree::new(&segs);
    let hfloor = match opts.max_edge {
        Some(m) => hmin.min(m) / 2.0,
        None => hmin / 2.0,
    };
    let cos_min = opts
        .min_angle_deg
        .map(|a| a.min(30.0).to_radians().cos())
        .filter(|c| *c < 1.0);
    let max_edge = opts.max_edge;
    let mut added = 0usize;
    let mut bad: Vec<u32> = Vec::new();
    // Triangles found good keep their verdict while their corners stay the same (insertions
    // and flips rewrite a slot's corners, new triangles get new slots), so each round only
    // examines what changed since the last one.
    let mut good: Vec<[u32; 3]> = Vec::new();
    const UNSET: [u32; 3] = [u32::MAX; 3];
    // Without any criterion the first round finds nothing bad and ends the loop.
    while added < opts.max_points {
        bad.clear();
        good.resize(core.tris.len(), UNSET);
        for (t, &inside) in ins.iter().enumerate() {
            if !inside || good[t] == core.tris[t] {
                continue;
            }
            if badness(&core, t, max_edge, cos_min, hfloor, split) != Bad::Good {
                bad.push(t as u32);
            } else {
                good[t] = core.tris[t];
            }
        }
        let mut progress = false;
        for &t in &bad {
            if added >= opts.max_points {
                break;
            }
            let ti = t as usize;
            let kind = badness(&core, ti, max_edge, cos_min, hfloor, split);
            if !ins[ti] || kind == Bad::Good {
                continue;
            }
            let tv = core.tris[ti];
            let (a, b, c) = (core.p(tv[0]), core.p(tv[1]), core.p(tv[2]));
            let cc = circumcenter(a, b, c);
            let lens = [dist(b, c), dist(c, a), dist(a, b)];
            let shortest = lens[0].min(lens[1]).min(lens[2]);
            let gap = 0.3
                * match (kind, max_edge) {
                    (Bad::TooBig, Some(m)) => m,
                    _ => shortest,
                };
            let mut chosen = None;
            if cc[0].is_finite() && cc[1].is_finite() {
                core.last = t;
                if let Ok(loc) = core.locate(cc) {
                    if admissible(&core, &ins, loc).is_some() && !grid.near(&segs, cc, gap) {
                        chosen = Some((cc, loc));
                    }
                }
            }
            if chosen.is_none() && kind == Bad::TooBig {
                // split the longest free (non-constraint) edge at its midpoint instead
                let mut best: Option<(f64, [f64; 2])> = None;
                for k in 0..3 {
                    if core.flags[ti][k] & CONSTRAINED != 0 {
                        continue;
                    }
                    let (u, w) = (core.p(tv[nxt(k)]), core.p(tv[prv(k)]));
                    let l = dist(u, w);
                    if best.map_or(true, |b| l > b.0) {
                        best = Some((l, [(u[0] + w[0]) / 2.0, (u[1] + w[1]) / 2.0]));
                    }
                }
                if let Some((_, g)) = best {
                    core.last = t;
                    if let Ok(loc) = core.locate(g) {
                        if admissible(&core, &ins, loc).is_some() && !grid.near(&segs, g, gap) {
                            chosen = Some((g, loc));
                        }
                    }
                }
            }
            if let Some((p, loc)) = chosen {
                let s = ins[loc_tri(loc) as usize];
                let v = add_point(&mut core, &mut out_points, &mut out_index, p);
                core.insert_at(v, loc);
                ins.resize(core.tris.len(), s);
                #[cfg(test)]
                core.check().map_err(|e| {
                    eprintln!("after inserting {p:?} at {loc:?} (kind {kind:?}): {e}");
                    TriangulateError::Internal("refinement broke the triangulation")
                })?;
                added += 1;
                progress = true;
            }
        }
        if !progress {
            break;
        }
    }
    let _ = n_local;
    let tris = core
        .tris
        .iter()
        .zip(&ins)
        .filter(|(_, &i)| i)
        .map(|(t, _)| {
            [
                out_index[t[0] as usize],
                out_index[t[1] as usize],
                out_index[t[2] as usize],
            ]
        })
        .collect();
    Ok((out_points, tris))
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Bad {
    Good,
    TooBig,
    Skinny,
}

fn dist(p: [f64; 2], q: [f64; 2]) -> f64 {
    ((p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2)).sqrt()
}

fn loc_tri(loc: Loc) -> u32 {
    match loc {
        Loc::Inside(t) | Loc::OnEdge(t, _) => t,
        Loc::OnVertex(_) => 0,
    }
}

/// The region status if a point at `loc` may be inserted (inside, not on a vertex or a
/// constrained edge).
fn admissible(core: &Core, ins: &[bool], loc: Loc) -> Option<bool> {
    match loc {
        Loc::OnVertex(_) => None,
        Loc::Inside(t) => ins[t as usize].then_some(true),
        Loc::OnEdge(t, k) => (ins[t as usize] && core.flags[t as usize][k] == 0).then_some(true),
    }
}

/// A bounding-box tree over the boundary segments, so the "too close to the boundary" test
/// of a candidate point costs O(log s) instead of a scan, whatever the segments' scales (the
/// log-polar chart of a tall cylinder makes one loop thousands of times larger than another).
struct SegTree {
    /// Segment indices, in tree order.
    order: Vec<u32>,
    /// Nodes: bbox (min x, min y, max x, max y) and the range of `order` they cover; the
    /// children of node `i` are `2i + 1` and `2i + 2` (a complete tree over halved ranges).
    nodes: Vec<([f64; 4], u32, u32)>,
}

const LEAF: usize = 8;

impl SegTree {
    fn new(segs: &[([f64; 2], [f64; 2])]) -> SegTree {
        let mut order: Vec<u32> = (0..segs.len() as u32).collect();
        let mut nodes = Vec::new();
        if !segs.is_empty() {
            // nodes are built breadth-first over implicit ranges
            let depth = {
                let mut d = 0;
                while (segs.len() >> d) > LEAF {
                    d += 1;
                }
                d
            };
            let count = (1usize << (depth + 1)) - 1;
            nodes = vec![([0.0; 4], 0u32, 0u32); count];
            Self::build(segs, &mut order, &mut nodes, 0, 0, segs.len());
        }
        SegTree { order, nodes }
    }

    fn bbox(segs: &[([f64; 2], [f64; 2])], idx: &[u32]) -> [f64; 4] {
        let mut b = [
            f64::INFINITY,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::NEG_INFINITY,
        ];
        for &i in idx {
            let (p, q) = segs[i as usize];
            b = [
                b[0].min(p[0]).min(q[0]),
                b[1].min(p[1]).min(q[1]),
                b[2].max(p[0]).max(q[0]),
                b[3].max(p[1]).max(q[1]),
            ];
        }
        b
    }

    fn build(
        segs: &[([f64; 2], [f64; 2])],
        order: &mut [u32],
        nodes: &mut [([f64; 4], u32, u32)],
        node: usize,
        lo: usize,
        hi: usize,
    ) {
        let b = Self::bbox(segs, &order[lo..hi]);
        nodes[node] = (b, lo as u32, hi as u32);
        let (l, r) = (2 * node + 1, 2 * node + 2);
        if r >= nodes.len() || hi - lo <= LEAF {
            return;
        }
        // split at the median of the segment centres along the longer side
        let axis = usize::from(b[3] - b[1] > b[2] - b[0]);
        let mid = (lo + hi) / 2;
        let key = |i: &u32| {
            let (p, q) = segs[*i as usize];
            p[axis] + q[axis]
        };
        order[lo..hi].select_nth_unstable_by(mid - lo, |a, b| key(a).total_cmp(&key(b)));
        Self::build(segs, order, nodes, l, lo, mid);
        Self::build(segs, order, nodes, r, mid, hi);
    }

    /// Is `p` closer than `gap` to a segment?
    fn near(&self, segs: &[([f64; 2], [f64; 2])], p: [f64; 2], gap: f64) -> bool {
        if self.nodes.is_empty() {
            return false;
        }
        let mut stack: [usize; 64] = [0; 64];
        let mut top = 1;
        while top > 0 {
            top -= 1;
            let n = stack[top];
            let (b, lo, hi) = self.nodes[n];
            let dx = (b[0] - p[0]).max(p[0] - b[2]).max(0.0);
            let dy = (b[1] - p[1]).max(p[1] - b[3]).max(0.0);
            if dx * dx + dy * dy >= gap * gap {
                continue;
            }
            let (l, r) = (2 * n + 1, 2 * n + 2);
            let leaf = r >= self.nodes.len() || self.nodes[l].2 == self.nodes[l].1;
            if leaf || (hi - lo) as usize <= LEAF || top + 2 > stack.len() {
                let items = &self.order[lo as usize..hi as usize];
                if items
                    .iter()
                    .any(|&i| near_boundary(&segs[i as usize..i as usize + 1], p, gap))
                {
                    return true;
                }
                continue;
            }
            stack[top] = l;
            stack[top + 1] = r;
            top += 2;
        }
        false
    }
}

/// Is `p` closer than `gap` to a constraint segment? (Linear scan over the segments.)
fn near_boundary(segs: &[([f64; 2], [f64; 2])], p: [f64; 2], gap: f64) -> bool {
    segs.iter().any(|&(u, v)| {
        let d = [v[0] - u[0], v[1] - u[1]];
        let l2 = d[0] * d[0] + d[1] * d[1];
        let s = (((p[0] - u[0]) * d[0] + (p[1] - u[1]) * d[1]) / l2).clamp(0.0, 1.0);
        let q = [u[0] + s * d[0], u[1] + s * d[1]];
        dist(p, q) < gap
    })
}

fn badness(
    core: &Core,
    t: usize,
    max_edge: Option<f64>,
    cos_min: Option<f64>,
    hfloor: f64,
    split: &SplitTest<'_>,
) -> Bad {
    let tv = core.tris[t];
    let mut len = [0.0f64; 3];
    let mut longest_free = 0.0f64;
    let mut constrained = [false; 3];
    for k in 0..3 {
        len[k] = dist(core.p(tv[nxt(k)]), core.p(tv[prv(k)]));
        if core.flags[t][k] & CONSTRAINED == 0 {
            longest_free = longest_free.max(len[k]);
        } else {
            constrained[k] = true;
        }
    }
    if let Some(m) = max_edge {
        if longest_free > m {
            return Bad::TooBig;
        }
    }
    if split(&[core.p(tv[0]), core.p(tv[1]), core.p(tv[2])], constrained) {
        return Bad::TooBig;
    }
    if let Some(cm) = cos_min {
        let k = (0..3)
            .min_by(|&i, &j| len[i].total_cmp(&len[j]))
            .unwrap_or(0);
        let (a, b, c) = (len[k], len[nxt(k)], len[prv(k)]);
        if a >= hfloor && b > 0.0 && c > 0.0 {
            let cos = (b * b + c * c - a * a) / (2.0 * b * c);
            if cos > cm {
                return Bad::Skinny;
            }
        }
    }
    Bad::Good
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn square_with_hole_structure() {
        let pts = [
            [0.0, 0.0],
            [10.0, 0.0],
            [10.0, 10.0],
            [0.0, 10.0],
            [4.0, 4.0],
            [4.0, 6.0],
            [6.0, 6.0],
            [6.0, 4.0],
        ];
        let opts = RefineOptions {
            max_edge: Some(1.5),
            min_angle_deg: Some(25.0),
            max_points: 3000,
            ..Default::default()
        };
        let (all, tris) =
            triangulate_loops_refined(&pts, &[vec![0, 1, 2, 3], vec![4, 5, 6, 7]], &opts).unwrap();
        assert!(all.len() < 2000, "{} points", all.len());
        assert!(!tris.is_empty());
    }
}
