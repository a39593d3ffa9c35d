//! Constrained Delaunay triangulation (CDT) without Steiner points, and region classification
//! by crossing parity.
//!
//! Algorithm: the Delaunay triangulation of the points (the paper's construction,
//! [`crate::delaunay`]), then each constraint segment is inserted by cavity retriangulation:
//! walk from one endpoint to the other collecting the crossed triangles, then retriangulate the
//! two pseudo-polygons on either side with Anglada's recursive empty-circle choice. Constraints
//! that are already Delaunay edges (the common case for loops) cost one rotation around the
//! endpoint. Regions are classified by a flood fill from the hull, toggling the inside/outside
//! parity at each constraint edge crossed (edges given an even number of times do not toggle),
//! so outer loops, holes and islands to any depth come out right without any centroid test.
//!
//! Guarantees: exactly the input points are used (no new vertex); every constraint is an edge;
//! every triangle is strictly counter-clockwise (exact `orient2d > 0`); the triangulation is
//! constrained Delaunay (every non-constraint interior edge satisfies the empty-circle test).
//! For loops: a region with V loop vertices and H holes gets V + 2H − 2 inside triangles.
//! Errors: crossing constraints ([`TriangulateError::ConstraintsCross`]), a constraint through
//! a point ([`TriangulateError::ConstraintThroughPoint`]), bad indices, non-finite points,
//! degenerate (all collinear) input, duplicate loop vertices.
//!
//! Complexity: O(n log n) expected for the Delaunay phase (O(n) for coherent loop order), plus
//! for each constraint O(k²) worst case in the number k of crossed triangles (typically 0).

use crate::delaunay::{build, check_points, InsertionOrder, Triangulation};
use crate::error::{Result, TriangulateError};
use crate::predicates::{incircle, orient2d, Sign};
use crate::topology::{nxt, prv, Core, CONSTRAINED, NONE, TOGGLE};

/// Builder of a constrained Delaunay triangulation.
///
/// ```
/// use tessera_triangulate::Cdt;
/// let pts = [[0.0, 0.0], [4.0, 0.0], [4.0, 4.0], [0.0, 4.0], [1.0, 3.0], [3.0, 1.0]];
/// let mut cdt = Cdt::new(&pts);
/// cdt.add_constraint(4, 5);
/// let t = cdt.build().unwrap();
/// assert!(t.has_edge(4, 5));
/// ```
#[derive(Debug, Clone)]
pub struct Cdt {
    points: Vec<[f64; 2]>,
    constraints: Vec<(u32, u32)>,
    order: InsertionOrder,
}

/// A constrained Delaunay triangulation with its parity classification.
#[derive(Debug, Clone, PartialEq)]
pub struct CdtTriangulation {
    /// The triangulation of the convex hull of the points (see [`Triangulation`] for the
    /// conventions). `merged` reports exact duplicates; constraints are mapped through it.
    pub triangulation: Triangulation,
    /// Per triangle: inside by crossing parity (an odd number of constraint crossings from the
    /// hull's outside).
    pub inside: Vec<bool>,
    flags: Vec<[u8; 3]>,
}

impl CdtTriangulation {
    /// Is the edge opposite vertex `k` of triangle `t` a constraint?
    /// Out-of-range arguments give `false`.
    pub fn is_constraint(&self, t: u32, k: usize) -> bool {
        self.flags
            .get(t as usize)
            .and_then(|f| f.get(k))
            .is_some_and(|f| f & CONSTRAINED != 0)
    }

    /// Is `(a, b)` an edge of the triangulation (either direction)?
    pub fn has_edge(&self, a: u32, b: u32) -> bool {
        self.triangulation
            .triangles_around(a)
            .iter()
            .any(|&t| self.triangulation.triangles[t as usize].contains(&b))
    }

    /// The triangles classified inside.
    pub fn inside_triangles(&self) -> Vec<[u32; 3]> {
        self.triangulation
            .triangles
            .iter()
            .zip(&self.inside)
            .filter(|(_, &i)| i)
            .map(|(t, _)| *t)
            .collect()
    }
}

impl Cdt {
    /// A builder over these points (all of them are triangulated).
    pub fn new(points: &[[f64; 2]]) -> Self {
        Cdt {
            points: points.to_vec(),
            constraints: Vec::new(),
            order: InsertionOrder::Brio,
        }
    }

    /// Adds the constraint segment `a - b`. A segment given twice does not toggle parity.
    pub fn add_constraint(&mut self, a: u32, b: u32) -> &mut Self {
        self.constraints.push((a, b));
        self
    }

    /// Adds a closed loop (the closing edge is implicit).
    pub fn add_loop(&mut self, lp: &[u32]) -> &mut Self {
        for i in 0..lp.len() {
            self.constraints.push((lp[i], lp[(i + 1) % lp.len()]));
        }
        self
    }

    /// Sets the insertion order of the Delaunay phase.
    pub fn order(&mut self, order: InsertionOrder) -> &mut Self {
        self.order = order;
        self
    }

    /// Builds the CDT and classifies its triangles.
    pub fn build(&self) -> Result<CdtTriangulation> {
        check_points(&self.points)?;
        let n = self.points.len();
        for &(a, b) in &self.constraints {
            for i in [a, b] {
                if i as usize >= n {
                    return Err(TriangulateError::IndexOutOfRange { index: i, len: n });
                }
            }
        }
        let cand: Vec<u32> = (0..n as u32).collect();
        let (mut core, _, dups) = build(self.points.clone(), &cand, self.order, false)?;
        let mut merged: Vec<u32> = cand;
        for (d, k) in dups {
            merged[d as usize] = k;
        }
        let cons: Vec<(u32, u32)> = self
            .constraints
            .iter()
            .map(|&(a, b)| (merged[a as usize], merged[b as usize]))
            .collect();
        insert_constraints(&mut core, &cons)?;
        let inside = classify(&core);
        let flags = std::mem::take(&mut core.flags);
        Ok(CdtTriangulation {
            triangulation: Triangulation::from_core(core, merged, None),
            inside,
            flags,
        })
    }
}

/// Triangulates the region enclosed by closed loops (outer loops, holes, islands to any depth,
/// inside = odd crossing parity), using exactly the given points (no new vertex).
///
/// Each loop is a cyclic list of indices into `points` (the closing edge is implicit). Loops
/// may share vertices (touch at a vertex) and a vertex may occur twice in one loop (figure-8);
/// an edge used an even number of times separates nothing (it is present, but not a boundary).
/// Consecutive repeated indices are treated as one. Points not referenced by any loop are
/// ignored (and not even read). Returns counter-clockwise triangles (indices into `points`),
/// whatever the orientation of the loops.
///
/// Duplicates: two referenced indices with identical coordinates give
/// [`TriangulateError::DuplicatePoint`]: merging them would change the edge set the caller
/// shares with its mesh, so this is never resolved silently (weld the indices first).
///
/// Cost: O(n log n) expected for n loop vertices (BRIO insertion: loop order is adversarial for
/// long collinear or co-circular runs), a few small allocations per call, so it is suitable
/// for thousands of calls on small loops; a lone triangle is returned without triangulating.
///
/// ```
/// use tessera_triangulate::triangulate_loops;
/// // a square with a square hole
/// let pts = [[0.0, 0.0], [3.0, 0.0], [3.0, 3.0], [0.0, 3.0],
///            [1.0, 1.0], [1.0, 2.0], [2.0, 2.0], [2.0, 1.0]];
/// let tris = triangulate_loops(&pts, &[vec![0, 1, 2, 3], vec![4, 5, 6, 7]]).unwrap();
/// assert_eq!(tris.len(), 8 + 2 * 1 - 2);
/// ```
pub fn triangulate_loops(points: &[[f64; 2]], loops: &[Vec<u32>]) -> Result<Vec<[u32; 3]>> {
    match loops_core(points, loops, true)? {
        LoopsCore::Triangle(t) => Ok(vec![t]),
        LoopsCore::Full {
            core,
            global,
            inside,
        } => Ok(core
            .tris
            .iter()
            .zip(&inside)
            .filter(|(_, &i)| i)
            .map(|(t, _)| {
                [
                    global[t[0] as usize],
                    global[t[1] as usize],
                    global[t[2] as usize],
                ]
            })
            .collect()),
    }
}

/// Outcome of [`loops_core`].
pub(crate) enum LoopsCore {
    /// A single triangle (fast path), global indices, CCW.
    Triangle([u32; 3]),
    /// The CDT in local numbering (`global[local]`), with parity classification.
    Full {
        core: Core,
        global: Vec<u32>,
        inside: Vec<bool>,
    },
}

/// Shared front end of [`triangulate_loops`] and the refinement.
pub(crate) fn loops_core(points: &[[f64; 2]], loops: &[Vec<u32>], fast: bool) -> Result<LoopsCore> {
    let n = points.len();
    // local numbering of the referenced points, in first-occurrence (loop) order
    let mut local_of: rustc_hash::FxHashMap<u32, u32> = rustc_hash::FxHashMap::default();
    let mut global: Vec<u32> = Vec::new();
    let mut local_loops: Vec<Vec<u32>> = Vec::with_capacity(loops.len());
    for (li, lp) in loops.iter().enumerate() {
        let mut l = Vec::with_capacity(lp.len());
        for &i in lp {
            if i as usize >= n {
                return Err(TriangulateError::IndexOutOfRange { index: i, len: n });
            }
            let id = *local_of.entry(i).or_insert_with(|| {
                global.push(i);
                (global.len() - 1) as u32
            });
            if l.last() != Some(&id) {
                l.push(id);
            }
        }
        while l.len() > 1 && l.first() == l.last() {
            l.pop();
        }
        if l.len() < 3 {
            return Err(TriangulateError::InvalidLoop {
                loop_index: li,
                reason: format!("{} distinct consecutive vertices, need at least 3", l.len()),
            });
        }
        local_loops.push(l);
    }
    let pts: Vec<[f64; 2]> = global.iter().map(|&g| points[g as usize]).collect();
    let map_err = |e: TriangulateError| -> TriangulateError {
        let g = |i: u32| global.get(i as usize).copied().unwrap_or(i);
        match e {
            TriangulateError::NonFinite { index, x, y } => TriangulateError::NonFinite {
                index: g(index),
                x,
                y,
            },
            TriangulateError::ConstraintsCross { seg_a, seg_b } => {
                TriangulateError::ConstraintsCross {
                    seg_a: (g(seg_a.0), g(seg_a.1)),
                    seg_b: (g(seg_b.0), g(seg_b.1)),
                }
            }
            TriangulateError::ConstraintThroughPoint { seg, point } => {
                TriangulateError::ConstraintThroughPoint {
                    seg: (g(seg.0), g(seg.1)),
                    point: g(point),
                }
            }
            other => other,
        }
    };
    check_points(&pts).map_err(map_err)?;
    // Fast path: a single triangle.
    if fast && local_loops.len() == 1 && local_loops[0].len() == 3 {
        let o = orient2d(pts[0], pts[1], pts[2]);
        if o == Sign::Positive {
            return Ok(LoopsCore::Triangle([global[0], global[1], global[2]]));
        } else if o == Sign::Negative {
            return Ok(LoopsCore::Triangle([global[0], global[2], global[1]]));
        }
    }
    let cand: Vec<u32> = (0..pts.len() as u32).collect();
    let (mut core, _, dups) = build(pts, &cand, InsertionOrder::Brio, false).map_err(map_err)?;
    if let Some(&(d, k)) = dups.first() {
        return Err(TriangulateError::DuplicatePoint {
            a: global[k as usize],
            b: global[d as usize],
        });
    }
    let mut cons = Vec::with_capacity(local_loops.iter().map(|l| l.len()).sum());
    for l in &local_loops {
        for i in 0..l.len() {
            cons.push((l[i], l[(i + 1) % l.len()]));
        }
    }
    insert_constraints(&mut core, &cons).map_err(map_err)?;
    let inside = classify(&core);
    Ok(LoopsCore::Full {
        core,
        global,
        inside,
    })
}

/// Inserts all constraints (flags allocated), toggling parity per occurrence.
pub(crate) fn insert_constraints(core: &mut Core, cons: &[(u32, u32)]) -> Result<()> {
    core.flags = vec![[0u8; 3]; core.tris.len()];
    let mut vtri = vec![NONE; core.pts.len()];
    for (t, v) in core.tris.iter().enumerate() {
        for &x in v {
            vtri[x as usize] = t as u32;
        }
    }
    let mut ws = Workspace::default();
    for &(a, b) in cons {
        if a == b {
            continue;
        }
        insert_one(core, &mut vtri, &mut ws, a, b)?;
    }
    Ok(())
}

#[derive(Default)]
struct Workspace {
    crossed: Vec<u32>,
    left: Vec<u32>,
    right: Vec<u32>,
    new_tris: Vec<[u32; 3]>,
    edges: Vec<(u64, u32, u8, u32, u8)>, // key, tri (new index or outside), k, is_new, flag
    stack: Vec<(u32, u32, usize, usize)>,
    stamp: Vec<u32>,
    epoch: u32,
}

enum Start {
    Edge(u32, usize),
    Cross(u32, usize),
}

fn seg(a: u32, b: u32) -> (u32, u32) {
    (a.min(b), a.max(b))
}

fn find_start(core: &Core, vtri: &[u32], a: u32, b: u32) -> Result<Start> {
    let t0 = vtri[a as usize];
    if t0 == NONE {
        return Err(TriangulateError::Internal(
            "constraint endpoint not in triangulation",
        ));
    }
    let (pa, pb) = (core.p(a), core.p(b));
    let dot = |p: [f64; 2]| (p[0] - pa[0]) * (pb[0] - pa[0]) + (p[1] - pa[1]) * (pb[1] - pa[1]);
    for dir in 0..2 {
        let mut t = t0;
        let mut guard = 0usize;
        loop {
            let v = core.tris[t as usize];
            let i = if v[0] == a {
                0
            } else if v[1] == a {
                1
            } else {
                2
            };
            let (p, q) = (v[nxt(i)], v[prv(i)]);
            if p == b {
                return Ok(Start::Edge(t, prv(i)));
            }
            if q == b {
                return Ok(Start::Edge(t, nxt(i)));
            }
            let op = orient2d(pa, core.p(p), pb);
            let oq = orient2d(pa, core.p(q), pb);
            if op == Sign::Zero && dot(core.p(p)) > 0.0 {
                return Err(TriangulateError::ConstraintThroughPoint {
                    seg: (a, b),
                    point: p,
                });
            }
            if oq == Sign::Zero && dot(core.p(q)) > 0.0 {
                return Err(TriangulateError::ConstraintThroughPoint {
                    seg: (a, b),
                    point: q,
                });
            }
            if op == Sign::Positive && oq == Sign::Negative {
                return Ok(Start::Cross(t, i));
            }
            let nt = if dir == 0 {
                core.nbrs[t as usize][nxt(i)]
            } else {
                core.nbrs[t as usize][prv(i)]
            };
            guard += 1;
            if nt == NONE || nt == t0 || guard > core.tris.len() {
                break;
            }
            t = nt;
        }
        if dir == 0 {
            // full turn completed without a hull: no need for the other direction
            let v = core.tris[t as usize];
            let i = v.iter().position(|&x| x == a).unwrap_or(0);
            if core.nbrs[t as usize][nxt(i)] == t0 {
                break;
            }
        }
    }
    Err(TriangulateError::Internal(
        "constraint direction not found around endpoint",
    ))
}

fn insert_one(core: &mut Core, vtri: &mut [u32], ws: &mut Workspace, a: u32, b: u32) -> Result<()> {
    let (t, i) = match find_start(core, vtri, a, b)? {
        Start::Edge(t, k) => {
            let n = core.nbrs[t as usize][k];
            let f = &mut core.flags[t as usize][k];
            *f = if *f & CONSTRAINED != 0 {
                *f ^ TOGGLE
            } else {
                CONSTRAINED | TOGGLE
            };
            let nf = *f;
            if n != NONE {
                let j = core.back_index(n, t);
                core.flags[n as usize][j] = nf;
            }
            return Ok(());
        }
        Start::Cross(t, i) => (t, i),
    };
    let (pa, pb) = (core.p(a), core.p(b));
    ws.crossed.clear();
    ws.left.clear();
    ws.right.clear();
    let v = core.tris[t as usize];
    let (mut rp, mut lq) = (v[nxt(i)], v[prv(i)]);
    ws.right.push(rp);
    ws.left.push(lq);
    ws.crossed.push(t);
    let (mut ct, mut ck) = (t, i);
    let mut guard = 0usize;
    loop {
        guard += 1;
        if guard > core.tris.len() + 2 {
            return Err(TriangulateError::Internal(
                "constraint walk did not terminate",
            ));
        }
        if core.flags[ct as usize][ck] & CONSTRAINED != 0 {
            return Err(TriangulateError::ConstraintsCross {
                seg_a: (a, b),
                seg_b: seg(rp, lq),
            });
        }
        let n = core.nbrs[ct as usize][ck];
        if n == NONE {
            return Err(TriangulateError::Internal(
                "constraint walk left the domain",
            ));
        }
        let j = core.back_index(n, ct);
        let w = core.tris[n as usize][j];
        ws.crossed.push(n);
        if w == b {
            break;
        }
        let o = orient2d(pa, pb, core.p(w));
        if o == Sign::Zero {
            return Err(TriangulateError::ConstraintThroughPoint {
                seg: (a, b),
                point: w,
            });
        }
        if o == Sign::Positive {
            ws.left.push(w);
            lq = w;
            ck = nxt(j);
        } else {
            ws.right.push(w);
            rp = w;
            ck = prv(j);
        }
        ct = n;
    }
    // retriangulate both pseudo-polygons
    ws.new_tris.clear();
    let left = std::mem::take(&mut ws.left);
    anglada(core, ws, a, b, &left);
    ws.left = left;
    let mut right = std::mem::take(&mut ws.right);
    right.reverse();
    anglada(core, ws, b, a, &right);
    ws.right = right;
    if ws.new_tris.len() != ws.crossed.len() {
        return Err(TriangulateError::Internal(
            "cavity retriangulation size mismatch",
        ));
    }
    // boundary edges of the cavity
    if ws.stamp.len() < core.tris.len() {
        ws.stamp.resize(core.tris.len(), 0);
    }
    ws.epoch = ws.epoch.wrapping_add(1);
    if ws.epoch == 0 {
        ws.stamp.iter_mut().for_each(|s| *s = 0);
        ws.epoch = 1;
    }
    for &c in &ws.crossed {
        ws.stamp[c as usize] = ws.epoch;
    }
    ws.edges.clear();
    let key = |x: u32, y: u32| ((x.min(y) as u64) << 32) | x.max(y) as u64;
    for &c in &ws.crossed {
        let v = core.tris[c as usize];
        for k in 0..3 {
            let o = core.nbrs[c as usize][k];
            if o != NONE && ws.stamp[o as usize] == ws.epoch {
                continue;
            }
            ws.edges.push((
                key(v[nxt(k)], v[prv(k)]),
                o,
                0,
                0,
                core.flags[c as usize][k],
            ));
        }
    }
    for (ni, tv) in ws.new_tris.iter().enumerate() {
        for k in 0..3 {
            ws.edges
                .push((key(tv[nxt(k)], tv[prv(k)]), ni as u32, k as u8, 1, 0));
        }
    }
    ws.edges.sort_unstable_by_key(|e| (e.0, e.3));
    // write the new triangles into the crossed slots
    for (ni, tv) in ws.new_tris.iter().enumerate() {
        let slot = ws.crossed[ni];
        core.tris[slot as usize] = *tv;
        core.nbrs[slot as usize] = [NONE; 3];
        core.flags[slot as usize] = [0; 3];
        for &x in tv {
            vtri[x as usize] = slot;
        }
    }
    let ab = key(a, b);
    let mut e = 0;
    while e < ws.edges.len() {
        let k0 = ws.edges[e].0;
        let mut f = e;
        while f < ws.edges.len() && ws.edges[f].0 == k0 {
            f += 1;
        }
        let group = &ws.edges[e..f];
        match group {
            [x, y] if x.3 == 1 && y.3 == 1 => {
                let (sx, sy) = (ws.crossed[x.1 as usize], ws.crossed[y.1 as usize]);
                core.nbrs[sx as usize][x.2 as usize] = sy;
                core.nbrs[sy as usize][y.2 as usize] = sx;
                if k0 == ab {
                    core.flags[sx as usize][x.2 as usize] = CONSTRAINED | TOGGLE;
                    core.flags[sy as usize][y.2 as usize] = CONSTRAINED | TOGGLE;
                }
            }
            [bnd, nw] if bnd.3 == 0 && nw.3 == 1 => {
                let s = ws.crossed[nw.1 as usize];
                core.nbrs[s as usize][nw.2 as usize] = bnd.1;
                core.flags[s as usize][nw.2 as usize] = bnd.4;
                if bnd.1 != NONE {
                    let o = bnd.1 as usize;
                    let tv = core.tris[s as usize];
                    let (x, y) = (tv[nxt(nw.2 as usize)], tv[prv(nw.2 as usize)]);
                    let ov = core.tris[o];
                    let m = (0..3).find(|&m| ov[m] != x && ov[m] != y).unwrap_or(0);
                    core.nbrs[o][m] = s;
                }
            }
            _ => return Err(TriangulateError::Internal("cavity edge pairing failed")),
        }
        e = f;
    }
    Ok(())
}

/// Anglada's pseudo-polygon triangulation: base `a -> b`, `chain` from the `a` side to the
/// `b` side, all strictly left of `a -> b`. Pushes CCW triangles to `ws.new_tris`.
fn anglada(core: &Core, ws: &mut Workspace, a: u32, b: u32, chain: &[u32]) {
    ws.stack.clear();
    ws.stack.push((a, b, 0, chain.len()));
    while let Some((a, b, s, e)) = ws.stack.pop() {
        if s == e {
            continue;
        }
        let (pa, pb) = (core.p(a), core.p(b));
        let mut c = s;
        for j in s + 1..e {
            if incircle(pa, pb, core.p(chain[c]), core.p(chain[j])) == Sign::Positive {
                c = j;
            }
        }
        ws.new_tris.push([a, b, chain[c]]);
        ws.stack.push((a, chain[c], s, c));
        ws.stack.push((chain[c], b, c + 1, e));
    }
}

/// Inside/outside per triangle by crossing parity, flood-filled from the hull.
pub(crate) fn classify(core: &Core) -> Vec<bool> {
    let n = core.tris.len();
    let mut state = vec![0u8; n]; // 0 unknown, 1 outside, 2 inside
    let mut stack: Vec<u32> = Vec::new();
    for t in 0..n {
        if state[t] != 0 {
            continue;
        }
        let seed = (0..3).find(|&k| core.nbrs[t][k] == NONE);
        let Some(k) = seed else { continue };
        state[t] = if core.flags[t][k] & TOGGLE != 0 { 2 } else { 1 };
        stack.push(t as u32);
        while let Some(u) = stack.pop() {
            let s = state[u as usize];
            for k in 0..3 {
                let o = core.nbrs[u as usize][k];
                if o == NONE || state[o as usize] != 0 {
                    continue;
                }
                let tog = core.flags[u as usize][k] & TOGGLE != 0;
                state[o as usize] = if tog { 3 - s } else { s };
                stack.push(o);
            }
        }
    }
    state.into_iter().map(|s| s == 2).collect()
}
