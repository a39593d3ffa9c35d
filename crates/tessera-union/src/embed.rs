//! Certified embedded patches: connected sets of triangles proven, by exact `orient2d`, to
//! meet each other only in the vertices and edges they share, so the intersection test can
//! skip every pair inside one patch (on a clean mesh: almost all box-overlapping pairs).
//!
//! **Candidates for patches.** Every triangle gets a *class*: the first coordinate plane
//! (dropping z, then x, then y) on which its exact projected orientation is not zero, and
//! that orientation's sign. The first candidates are the connected components of triangles
//! of one class, joined across *manifold* edges (exactly two faces, used in opposite
//! directions): a union–find in index order, which streams through the arrays (a clean
//! sphere gives two hemispheres). A component that fails the certificate below is handed
//! to a *growth*: breadth-first from a seed triangle on the plane of the seed normal's
//! largest component (among those whose projected orientation is not zero), across
//! manifold edges to triangles of the same projected orientation on that plane, up to a
//! size limit.
//!
//! **Certificate.** The patch's *boundary* B is every directed edge `(t[i], t[i+1])` of a patch
//! triangle whose neighbour across it (as above) is not in the patch. The patch is certified
//! when B is one closed loop through distinct vertices (each vertex of B starts exactly one
//! edge of B and ends exactly one, and walking them visits all of B) whose projection is a
//! *simple* polygon: no two non-consecutive projected edges meet (not even touching), and two
//! consecutive ones meet only at their common vertex (exact `orient2d` and coordinate
//! comparisons; the segments are swept along x).
//!
//! **Why that suffices.** Let π be the projection (exact: a coordinate is dropped) and, for a
//! point y of the plane on no projected edge, N(y) the number of patch triangles whose
//! projection contains y. Every projected triangle has orientation `dir`, so it contributes
//! `dir · wind(π(∂t), y)` = 1 when it contains y and 0 otherwise: N(y) = dir · Σ_t wind(π(∂t), y).
//! An edge between two patch triangles is used by both in opposite directions, so as chains
//! Σ_t ∂t = B and N(y) = dir · wind(π(B), y). The winding number of a simple closed polygon
//! is 0 or ±1, so **N(y) ≤ 1**: no point is covered twice. (A folded sheet, an annulus folding
//! over, a helicoid, a vertex whose projected star wraps twice: each makes some N(y) ≥ 2, hence
//! a boundary that is not one simple loop, and the patch is refused; two loops, even
//! nested, are refused outright.) From N ≤ 1: two triangles across an interior edge have their
//! third vertices strictly on opposite sides of its projection (orientation `dir` with the
//! edge in opposite directions), and an interior vertex's projected star winds around it
//! k ≥ 1 times with k = 1 (else N ≥ 2 near it), so π is a local homeomorphism off the boundary;
//! two interior points with one image would give an open set covered twice, an interior and a
//! boundary point likewise (interior points near the boundary point map near the common
//! image), and two boundary points cannot (the loop's projection is simple). So π is
//! injective on the patch as an abstract complex: a point of 3D lying in two patch triangles
//! has one preimage, i.e. lies in their common vertex or edge. Such a pair neither crosses nor
//! overlaps nor touches (a vertex inside another's edge would be two preimages), so
//! [`crate::intersect::intersect_pair`] reports nothing for it, and skipping it changes no
//! answer. Pairs between patches, and every pair with an uncertified triangle, go through the
//! full exact path. No tolerance is involved anywhere: only exact signs.
//!
//! **Refusals.** A grown patch that fails is regrown from its seed with half the size limit
//! (the limit then stays lower for the seeds that follow, doubling back after a success, so
//! a region that cannot be certified costs O(n log n), not O(n²)); at [`MIN_PATCH`]
//! triangles or fewer the seed is left uncertified. Triangles with a coordinate that is not
//! finite, or repeating a vertex, are never certified.
//!
//! **Candidates.** Each patch gets the box of its triangles; uncertified triangles are
//! regions of their own. A triangle of a certified patch `p` can only box-overlap a triangle
//! of another region if its box overlaps that region's box, and that region's box overlaps
//! p's: only such triangles (and every uncertified one) enter the broad phase's grid (a patch
//! with more than [`MAX_OTHERS`] overlapping regions enters whole; every triangle enters when
//! fewer than half are certified or the patches average fewer than eight triangles, as in a
//! triangle soup). Inside the grid, pairs within one patch are skipped either way.
//!
//! Complexity: O(n α(n)) for n triangles when the components certify (one to three
//! `orient2d` per triangle, a union–find pass, and a sweep over each patch's boundary,
//! O(b log b + overlaps) for b boundary edges, bounded by a budget that refuses the patch
//! when exceeded); O(n log n) worst case with the growth; the region sweep is
//! O(R log R + overlaps) for R regions, bounded likewise (then every triangle enters).

use crate::broad::Bx;
use crate::predicates::orient2;
use rayon::prelude::*;
use tessera_mesh::topology::EdgeTable;

pub(crate) use crate::broad::NONE;

/// Seeds whose patch has shrunk to this size without certifying stay uncertified.
pub(crate) const MIN_PATCH: usize = 8;

/// A patch overlapping the boxes of more regions than this enters the grid whole.
pub(crate) const MAX_OTHERS: usize = 32;

/// What one pass over the edge table gives: the neighbours across manifold edges, whether
/// the mesh is PWN, and the pairs of triangles joined by the other edges (for the shells).
pub(crate) struct Adjacency {
    /// Per triangle and edge `k` (`t[k] → t[k+1]`): the triangle across it when the edge is
    /// on exactly two triangles using it in opposite directions, else [`NONE`].
    pub nb: Vec<[u32; 3]>,
    /// Every edge is used as often in one direction as in the other (see [`crate::is_pwn`];
    /// the caller adds "and the mesh has a triangle").
    pub balanced: bool,
    /// Consecutive uses of every edge that is not a manifold edge (as in
    /// `tessera_mesh::topology::shell_labels`, which joins consecutive uses).
    pub joins: Vec<(u32, u32)>,
}

impl Adjacency {
    pub(crate) fn of(n: usize, edges: &EdgeTable) -> Adjacency {
        let mut nb = vec![[NONE; 3]; n];
        let mut balanced = true;
        let mut joins = Vec::new();
        edges.for_each_edge(|_, _, uses| {
            let back = uses.iter().filter(|u| u.1 & 1 == 1).count();
            balanced &= 2 * back == uses.len();
            if let [(_, a), (_, b)] = uses {
                let (ta, ka) = ((a >> 3) as usize, ((a >> 1) & 3) as usize);
                let (tb, kb) = ((b >> 3) as usize, ((b >> 1) & 3) as usize);
                if (a ^ b) & 1 == 1 && ta != tb {
                    nb[ta][ka] = tb as u32;
                    nb[tb][kb] = ta as u32;
                    return;
                }
            }
            for w in uses.windows(2) {
                joins.push((w[0].1 >> 3, w[1].1 >> 3));
            }
        });
        Adjacency {
            nb,
            balanced,
            joins,
        }
    }
}

/// Shell labels (edge-connected components, numbered by first triangle) from the patches
/// and the adjacency: each certified patch is connected, so only edges between different
/// patches (or uncertified triangles) are joined — the same components as
/// `tessera_mesh::topology::shell_labels` for a mesh without degenerate triangles (with
/// them, the caller uses that).
pub(crate) fn shell_labels(adj: &Adjacency, patches: &Patches) -> (Vec<u32>, usize) {
    let n = adj.nb.len();
    let np = patches.count;
    let node = |t: usize| match patches.label[t] {
        NONE => (np + t) as u32,
        l => l,
    };
    let mut uf = tessera_mesh::topology::UnionFind::new(np + n);
    for (t, nb) in adj.nb.iter().enumerate() {
        for &g in nb {
            if g != NONE && (g as usize) > t {
                let (a, b) = (node(t), node(g as usize));
                if a != b {
                    uf.union(a, b);
                }
            }
        }
    }
    for &(a, b) in &adj.joins {
        uf.union(node(a as usize), node(b as usize));
    }
    let mut root_label = vec![NONE; np + n];
    let mut next = 0u32;
    let label = (0..n)
        .map(|t| {
            let r = uf.find(node(t)) as usize;
            if root_label[r] == NONE {
                root_label[r] = next;
                next += 1;
            }
            root_label[r]
        })
        .collect();
    (label, next as usize)
}

/// Whether two distinct vertices of the triangles `members` (all when `None`) share a
/// position (as the exact weld compares them: `-0.0` is `0.0`). With `members` the
/// candidates of [`candidates`], that is whether any two vertices of the mesh's triangles
/// do: a vertex of a triangle left out lies in no other region's box (so in no other
/// region's triangle), and inside its own certified patch the projection is injective.
pub(crate) fn duplicate_positions(
    pos: &[[f64; 3]],
    tris: &[[u32; 3]],
    members: Option<&[u32]>,
) -> bool {
    let mut vs: Vec<u32> = match members {
        Some(m) => m.iter().flat_map(|&t| tris[t as usize]).collect(),
        None => tris.iter().flatten().copied().collect(),
    };
    vs.par_sort_unstable();
    vs.dedup();
    let key = |v: u32| pos[v as usize].map(|x| (x + 0.0).to_bits());
    let mut keys: Vec<[u64; 3]> = vs.par_iter().map(|&v| key(v)).collect();
    keys.par_sort_unstable();
    keys.windows(2).any(|w| w[0] == w[1])
}

/// The certified patches of a mesh.
pub(crate) struct Patches {
    /// Per triangle: its certified patch, or [`NONE`].
    pub label: Vec<u32>,
    /// Triangles in certified patches.
    pub certified: usize,
    /// Number of certified patches.
    pub count: usize,
    /// Their boxes.
    pub boxes: Vec<Bx>,
}

/// The projection of a point onto the plane dropping axis `k`.
#[inline]
fn proj(p: [f64; 3], k: usize) -> [f64; 2] {
    [p[(k + 1) % 3], p[(k + 2) % 3]]
}

/// The exact projected orientation of triangle `t` on the plane dropping axis `k` (zero for
/// a triangle repeating a vertex or with a coordinate that is not finite: never certified).
fn orientation(pos: &[[f64; 3]], t: &[u32; 3], k: usize) -> i8 {
    if tessera_mesh::topology::is_degenerate(t) {
        return 0;
    }
    let p = [pos[t[0] as usize], pos[t[1] as usize], pos[t[2] as usize]];
    if !p.iter().flatten().all(|x| x.is_finite()) {
        return 0;
    }
    orient2(proj(p[0], k), proj(p[1], k), proj(p[2], k))
}

/// Grows and certifies patches over the whole mesh (see the module docs); `boxes` are the
/// triangles' boxes (the patches' boxes are gathered from them).
pub(crate) fn certify(
    pos: &[[f64; 3]],
    tris: &[[u32; 3]],
    nb: &[[u32; 3]],
    boxes: &[Bx],
) -> Patches {
    let n = tris.len();
    let mut scratch = Scratch::default();
    // orientations, computed when first needed (2: not yet)
    // (allocated only when a component fails: a clean mesh never needs it)
    let mut orient: Vec<[i8; 3]> = Vec::new();
    let mut ori = |t: usize, k: usize| {
        if orient.is_empty() {
            orient = vec![[2i8; 3]; n];
        }
        let o = &mut orient[t][k];
        if *o == 2 {
            *o = orientation(pos, &tris[t], k);
        }
        *o
    };
    // UNSEEN: not yet in any patch; a patch under test is marked with its would-be id
    const UNSEEN: u32 = NONE - 1;
    let mut label = vec![UNSEEN; n];
    let mut pboxes: Vec<Bx> = Vec::new();
    let mut certified = 0usize;
    // first, in index order (streaming through the arrays, where a breadth-first wavefront
    // would miss the cache on every step): the components of triangles of one *class*, the
    // first plane (z, x, y) on which their orientation is not zero and its sign
    let class: Vec<u8> = (0..n)
        .into_par_iter()
        .with_min_len(4096)
        .map(|t| {
            for k in [2, 0, 1] {
                let o = orientation(pos, &tris[t], k);
                if o != 0 {
                    return (2 * k + usize::from(o > 0)) as u8;
                }
            }
            u8::MAX
        })
        .collect();
    let mut uf = tessera_mesh::topology::UnionFind::new(n);
    for (t, g3) in nb.iter().enumerate() {
        let c = class[t];
        if c == u8::MAX {
            continue;
        }
        for &g in g3 {
            if g != NONE && (g as usize) > t && class[g as usize] == c {
                uf.union(t as u32, g);
            }
        }
    }
    // the components' ids (by first triangle), sizes and boxes, and their boundary edges
    let mut comp = vec![NONE; n];
    let mut first: Vec<u32> = Vec::new();
    let mut cbox: Vec<Bx> = Vec::new();
    for t in 0..n {
        if class[t] == u8::MAX {
            continue;
        }
        let r = uf.find(t as u32) as usize;
        if comp[r] == NONE {
            comp[r] = first.len() as u32;
            first.push(t as u32);
            cbox.push(boxes[t]);
        }
        let c = comp[r];
        comp[t] = c;
        let (b, x) = (&mut cbox[c as usize], &boxes[t]);
        for i in 0..3 {
            b.min[i] = b.min[i].min(x.min[i]);
            b.max[i] = b.max[i].max(x.max[i]);
        }
    }
    drop(uf);
    let mut bnd: Vec<(u32, u32, u32)> = Vec::new();
    for (t, g3) in nb.iter().enumerate() {
        let c = comp[t];
        if c == NONE {
            continue;
        }
        let tr = tris[t];
        for (k, &g) in g3.iter().enumerate() {
            if g == NONE || comp[g as usize] != c {
                bnd.push((c, tr[k], tr[(k + 1) % 3]));
            }
        }
    }
    bnd.par_sort_unstable();
    let mut ok = vec![false; first.len()];
    let mut i = 0;
    while i < bnd.len() {
        let c = bnd[i].0;
        let mut j = i;
        scratch.bnd.clear();
        while j < bnd.len() && bnd[j].0 == c {
            scratch.bnd.push((bnd[j].1, bnd[j].2));
            j += 1;
        }
        ok[c as usize] = scratch.certifies(pos, (class[first[c as usize] as usize] / 2) as usize);
        i = j;
    }
    drop(bnd);
    // certified components are patches (numbered in order); the rest is grown below
    let mut id_of = vec![NONE; first.len()];
    for (c, &good) in ok.iter().enumerate() {
        if good {
            id_of[c] = pboxes.len() as u32;
            pboxes.push(cbox[c]);
        }
    }
    for t in 0..n {
        let c = comp[t];
        if c != NONE && ok[c as usize] {
            label[t] = id_of[c as usize];
            certified += 1;
        }
    }
    drop((comp, class));
    let mut limit = n;
    let mut queue: Vec<u32> = Vec::new();
    for seed in 0..n {
        if label[seed] != UNSEEN {
            continue;
        }
        let o: [i8; 3] = std::array::from_fn(|k| ori(seed, k));
        let t = tris[seed];
        let nrm = tessera_mesh::mesh::cross(
            tessera_mesh::mesh::sub(pos[t[1] as usize], pos[t[0] as usize]),
            tessera_mesh::mesh::sub(pos[t[2] as usize], pos[t[0] as usize]),
        );
        let Some(axis) = (0..3)
            .filter(|&k| o[k] != 0)
            .max_by(|&a, &b| nrm[a].abs().total_cmp(&nrm[b].abs()))
        else {
            label[seed] = NONE; // degenerate in every projection
            continue;
        };
        let dir = o[axis];
        let id = pboxes.len() as u32;
        loop {
            // breadth-first growth up to `limit` triangles; every member's edges are looked
            // at once, and an edge is on the boundary unless its neighbour is (or now joins)
            // the patch: a neighbour refused now is never added later (it is taken, turned
            // the other way, or the limit is reached)
            queue.clear();
            queue.push(seed as u32);
            label[seed] = id;
            scratch.bnd.clear();
            let mut bx = boxes[seed];
            let mut head = 0;
            while head < queue.len() {
                let f = queue[head] as usize;
                head += 1;
                let t = tris[f];
                for k in 0..3 {
                    let g = nb[f][k];
                    let inside = g != NONE
                        && (label[g as usize] == id
                            || (label[g as usize] == UNSEEN
                                && queue.len() < limit
                                && ori(g as usize, axis) == dir
                                && {
                                    label[g as usize] = id;
                                    queue.push(g);
                                    let b = &boxes[g as usize];
                                    for i in 0..3 {
                                        bx.min[i] = bx.min[i].min(b.min[i]);
                                        bx.max[i] = bx.max[i].max(b.max[i]);
                                    }
                                    true
                                }));
                    if !inside {
                        scratch.bnd.push((t[k], t[(k + 1) % 3]));
                    }
                }
            }
            if scratch.certifies(pos, axis) {
                certified += queue.len();
                pboxes.push(bx);
                // a success lets the limit grow back (amortised against the failures)
                limit = (2 * limit).min(n);
                break;
            }
            for &f in &queue {
                label[f as usize] = UNSEEN;
            }
            if queue.len() <= MIN_PATCH {
                label[seed] = NONE;
                break;
            }
            limit = (queue.len() / 2).max(MIN_PATCH);
        }
    }
    for l in label.iter_mut() {
        if *l == UNSEEN {
            *l = NONE;
        }
    }
    Patches {
        label,
        certified,
        count: pboxes.len(),
        boxes: pboxes,
    }
}

/// Buffers reused across patches.
#[derive(Default)]
struct Scratch {
    /// Boundary edges `(from, to)`.
    bnd: Vec<(u32, u32)>,
    /// The loop's vertices in order.
    ring: Vec<u32>,
    /// Segment order for the sweep.
    order: Vec<u32>,
}

impl Scratch {
    /// True when the boundary edges in `bnd` form one loop projecting to a simple polygon
    /// on the plane dropping `axis`.
    fn certifies(&mut self, pos: &[[f64; 3]], axis: usize) -> bool {
        let m = self.bnd.len();
        if m < 3 {
            return false;
        }
        // one outgoing and one incoming edge per vertex
        self.bnd.sort_unstable();
        if self.bnd.windows(2).any(|w| w[0].0 == w[1].0) {
            return false;
        }
        let mut ins: Vec<u32> = self.bnd.iter().map(|e| e.1).collect();
        ins.sort_unstable();
        if ins.windows(2).any(|w| w[0] == w[1]) {
            return false;
        }
        // every end is a start (the sets of starts and ends are equal), then one loop
        let mut starts: Vec<u32> = self.bnd.iter().map(|e| e.0).collect();
        starts.sort_unstable();
        if starts != ins {
            return false;
        }
        self.ring.clear();
        let first = self.bnd[0].0;
        let mut v = first;
        loop {
            self.ring.push(v);
            let Ok(i) = self.bnd.binary_search_by_key(&v, |e| e.0) else {
                return false;
            };
            v = self.bnd[i].1;
            if v == first || self.ring.len() > m {
                break;
            }
        }
        if self.ring.len() != m {
            return false; // more than one loop
        }
        simple_polygon(pos, &self.ring, axis, &mut self.order)
    }
}

/// Closed segments `p1 p2` and `q1 q2` (2D) meet.
fn segments_meet(p1: [f64; 2], p2: [f64; 2], q1: [f64; 2], q2: [f64; 2]) -> bool {
    let d1 = orient2(q1, q2, p1);
    let d2 = orient2(q1, q2, p2);
    let d3 = orient2(p1, p2, q1);
    let d4 = orient2(p1, p2, q2);
    if d1 * d2 < 0 && d3 * d4 < 0 {
        return true;
    }
    (d1 == 0 && on_segment(q1, q2, p1))
        || (d2 == 0 && on_segment(q1, q2, p2))
        || (d3 == 0 && on_segment(p1, p2, q1))
        || (d4 == 0 && on_segment(p1, p2, q2))
}

/// `r`, collinear with `a b`, lies on the closed segment `a b` (exact comparisons).
fn on_segment(a: [f64; 2], b: [f64; 2], r: [f64; 2]) -> bool {
    a[0].min(b[0]) <= r[0]
        && r[0] <= a[0].max(b[0])
        && a[1].min(b[1]) <= r[1]
        && r[1] <= a[1].max(b[1])
}

/// The closed polygon through `ring` (3D vertices projected dropping `axis`) is simple: no
/// two edges meet except consecutive ones, at their common vertex only. Refuses (false) when
/// the sweep's budget runs out.
fn simple_polygon(pos: &[[f64; 3]], ring: &[u32], axis: usize, order: &mut Vec<u32>) -> bool {
    let m = ring.len();
    let pt = |i: usize| proj(pos[ring[i % m] as usize], axis);
    let seg = |i: usize| (pt(i), pt(i + 1));
    // consecutive edges (u v), (v w) meet only at v: not folding back along one line
    for i in 0..m {
        let (u, v, w) = (pt(i), pt(i + 1), pt(i + 2));
        if u == v {
            return false;
        }
        if orient2(u, v, w) == 0 && (on_segment(v, u, w) || on_segment(v, w, u)) {
            return false;
        }
    }
    if m == 3 {
        return true; // three distinct points, not collinear-folded: a triangle
    }
    let xmin = |i: usize| {
        let (a, b) = seg(i);
        a[0].min(b[0])
    };
    order.clear();
    order.extend(0..m as u32);
    order.sort_unstable_by(|&a, &b| xmin(a as usize).total_cmp(&xmin(b as usize)));
    let mut budget = 64 * m + 100_000;
    for (oi, &a) in order.iter().enumerate() {
        let a = a as usize;
        let (p1, p2) = seg(a);
        let (axmax, aymin, aymax) = (p1[0].max(p2[0]), p1[1].min(p2[1]), p1[1].max(p2[1]));
        for &b in &order[oi + 1..] {
            let b = b as usize;
            let (q1, q2) = seg(b);
            if q1[0].min(q2[0]) > axmax {
                break;
            }
            if budget == 0 {
                return false;
            }
            budget -= 1;
            let adjacent = (a + 1) % m == b || (b + 1) % m == a;
            if adjacent || q1[1].max(q2[1]) < aymin || q1[1].min(q2[1]) > aymax {
                continue;
            }
            if segments_meet(p1, p2, q1, q2) {
                return false;
            }
        }
    }
    true
}

/// The triangles that must enter the broad phase: every uncertified one, and those of a
/// certified patch whose box overlaps the box of another region overlapping the patch's box
/// (see the module docs). `boxes` are the triangles' boxes.
pub(crate) fn candidates(patches: &Patches, boxes: &[Bx]) -> Vec<u32> {
    let n = boxes.len();
    let np = patches.count;
    // few triangles certified, or patches too small to spare many pairs (a triangle soup
    // is one patch per triangle): every triangle enters (pairs inside a patch are still
    // skipped in the grid)
    if np == 0 || patches.certified * 2 < n || patches.certified < 8 * np {
        return (0..n as u32).collect();
    }
    // regions: the certified patches, then one per uncertified triangle
    let mut rbox = patches.boxes.clone();
    rbox.extend(
        patches
            .label
            .iter()
            .zip(boxes)
            .filter(|(&l, _)| l == NONE)
            .map(|(_, b)| *b),
    );
    // the regions each certified patch's box overlaps (at most MAX_OTHERS + 1 kept: more
    // means "whole")
    let mut others: Vec<Vec<u32>> = vec![Vec::new(); np];
    let mut order: Vec<u32> = (0..rbox.len() as u32).collect();
    order.sort_unstable_by(|&a, &b| rbox[a as usize].min[0].total_cmp(&rbox[b as usize].min[0]));
    // a budget against many large overlapping regions (then every triangle enters)
    let mut budget = 32 * rbox.len() + 1_000_000;
    for (oi, &a) in order.iter().enumerate() {
        let ba = rbox[a as usize];
        for &b in &order[oi + 1..] {
            let bb = rbox[b as usize];
            if bb.min[0] > ba.max[0] {
                break;
            }
            if budget == 0 {
                return (0..n as u32).collect();
            }
            budget -= 1;
            if !ba.overlaps(&bb) {
                continue;
            }
            for (x, y) in [(a, b), (b, a)] {
                if (x as usize) < np && others[x as usize].len() <= MAX_OTHERS {
                    others[x as usize].push(y);
                }
            }
        }
    }
    (0..n as u32)
        .into_par_iter()
        .with_min_len(4096)
        .filter(|&t| {
            let l = patches.label[t as usize];
            if l == NONE {
                return true;
            }
            let o = &others[l as usize];
            o.len() > MAX_OTHERS
                || o.iter()
                    .any(|&r| boxes[t as usize].overlaps(&rbox[r as usize]))
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::embed_tests::{helicoid, patches_of};

    #[test]
    fn a_sphere_is_covered_by_few_patches() {
        let m = tessera_mesh::demo::sphere(10.0, 64);
        let p = patches_of(&m);
        assert_eq!(p.certified, m.triangles.len());
        assert!(p.count <= 8, "{}", p.count);
    }

    #[test]
    fn simple_and_not_simple_polygons() {
        let pos: Vec<[f64; 3]> = [
            [0.0, 0.0],
            [2.0, 0.0],
            [2.0, 2.0],
            [0.0, 2.0],
            [1.0, 0.0], // on the bottom edge
            [3.0, 1.0],
        ]
        .iter()
        .map(|p| [0.0, p[0], p[1]])
        .collect();
        let mut o = Vec::new();
        assert!(simple_polygon(&pos, &[0, 1, 2, 3], 0, &mut o));
        // a bow tie: edges 0-2 and 1-3 cross
        assert!(!simple_polygon(&pos, &[0, 2, 1, 3], 0, &mut o));
        // a vertex touching a non-adjacent edge
        assert!(!simple_polygon(&pos, &[0, 1, 5, 2, 3, 4], 0, &mut o));
        // folding back along a line
        assert!(!simple_polygon(&pos, &[0, 1, 4], 0, &mut o));
    }

    /// A flat annulus folded over itself (a helicoid of two turns over one square) is not
    /// certified as one patch: every certified patch of it is covered once.
    #[test]
    fn a_helicoid_is_split_into_singly_covered_patches() {
        let (turns, steps, rings) = (2usize, 48usize, 3usize);
        // rising 0.01 mm per step
        let m = helicoid(turns as f64, steps, rings, 0.01 * steps as f64);
        let p = patches_of(&m);
        assert!(p.count >= 2, "{}", p.count);
        // within each patch, no two triangles' z-projections overlap: checked by brute force
        // on the exact pair test (nothing reported) and on the projections' coverage count
        let nt = m.triangles.len();
        for a in 0..nt {
            for b in a + 1..nt {
                if p.label[a] != NONE && p.label[a] == p.label[b] {
                    assert!(matches!(
                        crate::intersect::intersect_pair(
                            &m.positions,
                            &m.triangles,
                            a as u32,
                            b as u32
                        ),
                        crate::intersect::PairOut::None
                    ));
                }
            }
        }
        // no patch holds more than one turn's worth of triangles
        let mut size = vec![0usize; p.count];
        for &l in &p.label {
            if l != NONE {
                size[l as usize] += 1;
            }
        }
        assert!(size.iter().all(|&s| s <= steps * rings * 2), "{size:?}");
    }
}
