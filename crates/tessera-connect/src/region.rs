//! Where connectors fit on a cap: the intersection of 2D regions (the cap of each piece, the
//! pieces' cross-sections at the connector's depths), its pole of inaccessibility, and
//! farthest-point spreading.
//!
//! A [`Shape2`] is a soup of boundary segments; a point is inside by crossing parity (an odd
//! number of segments crossed by the ray toward +x), so loops, holes and islands need no
//! orientation. The clearance of a point in a [`Region`] is the smallest signed distance to
//! the boundaries of its shapes (positive inside all of them): a 1-Lipschitz function, so the
//! quadtree search of [`pole`] (Mapbox's *polylabel*, generalised to an intersection) can bound
//! a cell by its centre's value plus its half-diagonal.
//!
//! These are placement decisions with millimetre margins, taken in f64: they choose where to
//! try a connector; that the connector then fits is checked in 3D against the pieces'
//! triangles (see [`crate::hole_clear`]) and the construction is exact in topology.
//!
//! Complexity: each shape keeps its segments in a bounding-volume hierarchy (median splits,
//! O(s log s) to build for s segments), so a distance query is a branch-and-bound search,
//! O(log s) typically, and a parity query visits the boxes the ray meets; [`pole`] evaluates
//! O(cells) queries until the precision is reached; [`candidates`] evaluates grid blocks
//! along the boundary of the wanted set only (Lipschitz bounds); [`spread`] is O(k·c).

/// A region bounded by segments (inside by crossing parity).
#[derive(Clone, Debug, Default)]
pub struct Shape2 {
    segs: Vec<[[f64; 2]; 2]>,
    lo: [f64; 2],
    hi: [f64; 2],
    tree: Bvh,
}

/// A bounding-volume hierarchy over the segments: nodes in depth-first order, each a box
/// around its segments (`order[start..start + count]`); an inner node's children are the
/// next node and `right`.
#[derive(Clone, Debug, Default)]
struct Bvh {
    nodes: Vec<Node>,
    /// Segment indices, grouped by leaf.
    order: Vec<u32>,
}

#[derive(Clone, Copy, Debug)]
struct Node {
    lo: [f64; 2],
    hi: [f64; 2],
    start: u32,
    count: u32,
    /// The second child (0: a leaf).
    right: u32,
}

/// Segments per leaf.
const LEAF: usize = 8;

fn seg_dist2(p: [f64; 2], s: &[[f64; 2]; 2]) -> f64 {
    let (a, b) = (s[0], s[1]);
    let d = [b[0] - a[0], b[1] - a[1]];
    let l2 = d[0] * d[0] + d[1] * d[1];
    let t = if l2 > 0.0 {
        (((p[0] - a[0]) * d[0] + (p[1] - a[1]) * d[1]) / l2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    let q = [a[0] + t * d[0] - p[0], a[1] + t * d[1] - p[1]];
    q[0] * q[0] + q[1] * q[1]
}

/// Squared distance from `p` to the box `lo..hi` (0 inside).
fn box_dist2(p: [f64; 2], lo: [f64; 2], hi: [f64; 2]) -> f64 {
    let dx = (lo[0] - p[0]).max(p[0] - hi[0]).max(0.0);
    let dy = (lo[1] - p[1]).max(p[1] - hi[1]).max(0.0);
    dx * dx + dy * dy
}

impl Bvh {
    fn build(segs: &[[[f64; 2]; 2]]) -> Bvh {
        let mut t = Bvh {
            nodes: Vec::with_capacity(2 * segs.len() / LEAF + 1),
            order: (0..segs.len() as u32).collect(),
        };
        if !segs.is_empty() {
            t.split(segs, 0, segs.len());
        }
        t
    }

    /// Builds the node of `order[start..end]` (and below), returns its index.
    fn split(&mut self, segs: &[[[f64; 2]; 2]], start: usize, end: usize) -> u32 {
        let mut lo = [f64::INFINITY; 2];
        let mut hi = [f64::NEG_INFINITY; 2];
        let mut clo = [f64::INFINITY; 2];
        let mut chi = [f64::NEG_INFINITY; 2];
        for &i in &self.order[start..end] {
            let s = &segs[i as usize];
            for k in 0..2 {
                lo[k] = lo[k].min(s[0][k]).min(s[1][k]);
                hi[k] = hi[k].max(s[0][k]).max(s[1][k]);
                let c = 0.5 * (s[0][k] + s[1][k]);
                clo[k] = clo[k].min(c);
                chi[k] = chi[k].max(c);
            }
        }
        let id = self.nodes.len();
        self.nodes.push(Node {
            lo,
            hi,
            start: start as u32,
            count: (end - start) as u32,
            right: 0,
        });
        if end - start <= LEAF {
            return id as u32;
        }
        // median split of the centres along the box's longer side
        let k = usize::from(chi[1] - clo[1] > chi[0] - clo[0]);
        let mid = (start + end) / 2;
        let key = |i: &u32| {
            let s = &segs[*i as usize];
            s[0][k] + s[1][k]
        };
        self.order[start..end]
            .select_nth_unstable_by(mid - start, |a, b| key(a).total_cmp(&key(b)));
        self.split(segs, start, mid);
        let right = self.split(segs, mid, end);
        self.nodes[id].right = right;
        id as u32
    }
}

impl Shape2 {
    /// A shape from its boundary segments.
    pub fn new(segs: Vec<[[f64; 2]; 2]>) -> Shape2 {
        let tree = Bvh::build(&segs);
        let (lo, hi) = tree
            .nodes
            .first()
            .map_or(([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]), |n| {
                (n.lo, n.hi)
            });
        Shape2 { segs, lo, hi, tree }
    }

    /// True when the shape has no boundary (it is empty).
    pub fn is_empty(&self) -> bool {
        self.segs.is_empty()
    }

    /// Bounding box `(lo, hi)`.
    pub fn bounds(&self) -> ([f64; 2], [f64; 2]) {
        (self.lo, self.hi)
    }

    /// Crossing parity of the ray from `p` toward +x.
    pub fn contains(&self, p: [f64; 2]) -> bool {
        if self.segs.is_empty() {
            return false;
        }
        let t = &self.tree;
        let mut inside = false;
        let mut stack = [0u32; 64];
        let mut top = 1;
        while top > 0 {
            top -= 1;
            let id = stack[top];
            let n = &t.nodes[id as usize];
            // a segment is crossed when one end is above p and the other not, right of p: none
            // in a box wholly above p, wholly at or below it, or at or left of it
            if n.lo[1] > p[1] || n.hi[1] <= p[1] || n.hi[0] <= p[0] {
                continue;
            }
            // a leaf, or (never for the balanced tree) deeper than the stack: its segments
            if n.right == 0 || top + 2 > stack.len() {
                for &i in &t.order[n.start as usize..(n.start + n.count) as usize] {
                    let [a, b] = self.segs[i as usize];
                    if (a[1] > p[1]) != (b[1] > p[1])
                        && a[0] + (p[1] - a[1]) / (b[1] - a[1]) * (b[0] - a[0]) > p[0]
                    {
                        inside = !inside;
                    }
                }
                continue;
            }
            stack[top] = n.right;
            stack[top + 1] = id + 1;
            top += 2;
        }
        inside
    }

    /// Squared distance to the nearest segment, found by branch and bound; stops early (with
    /// some value below `stop²`) once a segment nearer than `stop` is found.
    fn nearest2(&self, p: [f64; 2], stop: f64) -> f64 {
        let stop2 = if stop > 0.0 { stop * stop } else { 0.0 };
        self.branch_and_bound(p, f64::INFINITY, stop2)
    }

    /// The smaller of `bound2` and the squared distance to the nearest segment: the search
    /// prunes every box at least `bound2` away.
    fn nearest2_below(&self, p: [f64; 2], bound2: f64) -> f64 {
        self.branch_and_bound(p, bound2, 0.0)
    }

    /// The nearest-segment search both of the above run: starts from `bound2` (boxes at
    /// least that far are pruned), nearer child first, and returns as soon as a leaf brings
    /// the best below `stop2`.
    fn branch_and_bound(&self, p: [f64; 2], bound2: f64, stop2: f64) -> f64 {
        let t = &self.tree;
        let mut best = bound2;
        let mut stack = [(0u32, 0.0f64); 64];
        let mut top = 1;
        while top > 0 {
            top -= 1;
            let (id, d2) = stack[top];
            if d2 >= best {
                continue;
            }
            let n = &t.nodes[id as usize];
            if n.right == 0 || top + 2 > stack.len() {
                for &i in &t.order[n.start as usize..(n.start + n.count) as usize] {
                    best = best.min(seg_dist2(p, &self.segs[i as usize]));
                }
                if best < stop2 {
                    return best;
                }
                continue;
            }
            let l = id + 1;
            let (a, b) = (&t.nodes[l as usize], &t.nodes[n.right as usize]);
            let (da, db) = (box_dist2(p, a.lo, a.hi), box_dist2(p, b.lo, b.hi));
            // the nearer child on top, searched first
            let (first, second) = if da <= db {
                ((l, da), (n.right, db))
            } else {
                ((n.right, db), (l, da))
            };
            stack[top] = second;
            stack[top + 1] = first;
            top += 2;
        }
        best
    }

    /// Distance to the nearest boundary segment (∞ for an empty shape).
    pub fn boundary_distance(&self, p: [f64; 2]) -> f64 {
        if self.segs.is_empty() {
            return f64::INFINITY;
        }
        self.nearest2(p, 0.0).sqrt()
    }

    /// Signed distance to the boundary: positive inside.
    pub fn signed_distance(&self, p: [f64; 2]) -> f64 {
        let d = self.boundary_distance(p);
        if self.contains(p) {
            d
        } else {
            -d
        }
    }
}

/// The intersection of shapes.
#[derive(Clone, Debug, Default)]
pub struct Region {
    /// The shapes; a point is in the region when it is in every one.
    pub shapes: Vec<Shape2>,
}

impl Region {
    /// The smallest signed distance to the shapes' boundaries (positive: inside all of them,
    /// that far from every boundary). −∞ for a region with an empty shape.
    ///
    /// Inside every shape, each distance search after the first only looks for segments
    /// nearer than the least distance so far.
    pub fn clearance(&self, p: [f64; 2]) -> f64 {
        if self.shapes.iter().any(|s| s.is_empty()) {
            return f64::NEG_INFINITY;
        }
        let outside: Vec<&Shape2> = self.shapes.iter().filter(|s| !s.contains(p)).collect();
        if !outside.is_empty() {
            // outside some: minus the largest distance to those
            return -outside
                .iter()
                .map(|s| s.nearest2(p, 0.0))
                .fold(0.0, f64::max)
                .sqrt();
        }
        let mut best2 = f64::INFINITY;
        for s in &self.shapes {
            best2 = best2.min(s.nearest2_below(p, best2));
        }
        best2.sqrt()
    }

    /// Whether the clearance at `p` is at least `need`, and if so the clearance; stops at the
    /// first shape that says no (and inside a shape, at the first segment nearer than `need`).
    pub fn clearance_at_least(&self, p: [f64; 2], need: f64) -> Option<f64> {
        let mut best = f64::INFINITY;
        for s in &self.shapes {
            if s.is_empty() || !s.contains(p) {
                return None;
            }
            let d2 = s.nearest2(p, need);
            if d2 < need * need {
                return None;
            }
            best = best.min(d2.sqrt());
            if best < need {
                return None;
            }
        }
        Some(best)
    }

    /// Bounding box of the intersection (that of the first shape, clipped by the others).
    pub fn bounds(&self) -> Option<([f64; 2], [f64; 2])> {
        let mut lo = [f64::NEG_INFINITY; 2];
        let mut hi = [f64::INFINITY; 2];
        for s in &self.shapes {
            if s.is_empty() {
                return None;
            }
            let (l, h) = s.bounds();
            for k in 0..2 {
                lo[k] = lo[k].max(l[k]);
                hi[k] = hi[k].min(h[k]);
            }
        }
        (lo[0] <= hi[0] && lo[1] <= hi[1] && lo[0].is_finite() && hi[0].is_finite())
            .then_some((lo, hi))
    }
}

/// The point of the region farthest inside (its pole of inaccessibility) within `precision`,
/// and its clearance. `None` for an empty region.
///
/// ```
/// use tessera_connect::region::{pole, Region, Shape2};
/// let sq = |s: f64| {
///     let p = [[0.0, 0.0], [s, 0.0], [s, s], [0.0, s]];
///     Shape2::new((0..4).map(|i| [p[i], p[(i + 1) % 4]]).collect())
/// };
/// let r = Region { shapes: vec![sq(10.0), sq(6.0)] };
/// let (p, c) = pole(&r, 0.01).unwrap();
/// assert!((c - 3.0).abs() < 0.02 && (p[0] - 3.0).abs() < 0.1);
/// ```
pub fn pole(region: &Region, precision: f64) -> Option<([f64; 2], f64)> {
    let (lo, hi) = region.bounds()?;
    let size = (hi[0] - lo[0]).max(hi[1] - lo[1]);
    let h0 = (size / 2.0).max(1e-9);
    #[derive(PartialEq)]
    struct Cell {
        c: [f64; 2],
        h: f64,
        d: f64,
        max: f64,
    }
    impl Eq for Cell {}
    impl PartialOrd for Cell {
        fn partial_cmp(&self, o: &Self) -> Option<std::cmp::Ordering> {
            Some(self.cmp(o))
        }
    }
    impl Ord for Cell {
        fn cmp(&self, o: &Self) -> std::cmp::Ordering {
            self.max.total_cmp(&o.max)
        }
    }
    let cell = |c: [f64; 2], h: f64| {
        let d = region.clearance(c);
        Cell {
            c,
            h,
            d,
            max: d + h * std::f64::consts::SQRT_2,
        }
    };
    let mut heap = std::collections::BinaryHeap::new();
    let mut x = lo[0];
    while x < hi[0] + 1e-12 {
        let mut y = lo[1];
        while y < hi[1] + 1e-12 {
            heap.push(cell([x + h0, y + h0], h0));
            y += 2.0 * h0;
        }
        x += 2.0 * h0;
    }
    let mut best = cell([(lo[0] + hi[0]) / 2.0, (lo[1] + hi[1]) / 2.0], 0.0);
    let mut evals = 0usize;
    while let Some(c) = heap.pop() {
        if c.d > best.d {
            best = Cell { ..c };
        }
        if c.max - best.d <= precision || evals > 200_000 {
            continue;
        }
        let h = c.h / 2.0;
        for (dx, dy) in [(-1.0, -1.0), (1.0, -1.0), (-1.0, 1.0), (1.0, 1.0)] {
            heap.push(cell([c.c[0] + dx * h, c.c[1] + dy * h], h));
            evals += 1;
        }
    }
    best.d.is_finite().then_some((best.c, best.d))
}

/// Candidate points on a grid of step `step` (at least 1/400 of the region's size) over the
/// region whose clearance is at least `need`, in rows from low y to high y, each with a lower
/// bound of its clearance (exact for points decided alone, the block's bound for points of a
/// block decided whole).
///
/// The grid is searched by blocks, as a quadtree: the clearance is 1-Lipschitz, so a block of
/// points within `h` of its centre, where the clearance is `c`, is wholly out when
/// `c + h < need` and wholly in when `c − h ≥ need`; only blocks across the boundary of the
/// wanted set are split. So the queries grow with that boundary's length over `step`, not with
/// the region's area.
///
/// ```
/// use tessera_connect::region::{candidates, Region, Shape2};
/// let p = [[0.0, 0.0], [10.0, 0.0], [10.0, 10.0], [0.0, 10.0]];
/// let square = Shape2::new((0..4).map(|i| [p[i], p[(i + 1) % 4]]).collect());
/// let r = Region { shapes: vec![square] };
/// let c = candidates(&r, 2.0, 1.0);
/// // the points 0.5, 1.5, ... 9.5 at least 2 from the edges: 2.5 ..= 7.5, six per row
/// assert_eq!(c.len(), 36);
/// assert!(c.iter().all(|(p, low)| r.clearance(*p) >= low.max(2.0)));
/// ```
pub fn candidates(region: &Region, need: f64, step: f64) -> Vec<([f64; 2], f64)> {
    let Some((lo, hi)) = region.bounds() else {
        return Vec::new();
    };
    let step = step
        .max((hi[0] - lo[0]).max(hi[1] - lo[1]) / 400.0)
        .max(1e-6);
    let axis = |k: usize| -> Vec<f64> {
        let mut v = Vec::new();
        let mut x = lo[k] + step / 2.0;
        while x < hi[k] {
            v.push(x);
            x += step;
        }
        v
    };
    let (xs, ys) = (axis(0), axis(1));
    let mut out: Vec<(u32, u32, f64)> = Vec::new();
    // blocks of grid indices [i0, i1) × [j0, j1)
    let mut stack = vec![(0usize, xs.len(), 0usize, ys.len())];
    while let Some((i0, i1, j0, j1)) = stack.pop() {
        if i0 >= i1 || j0 >= j1 {
            continue;
        }
        if i1 - i0 == 1 && j1 - j0 == 1 {
            if let Some(c) = region.clearance_at_least([xs[i0], ys[j0]], need) {
                out.push((j0 as u32, i0 as u32, c));
            }
            continue;
        }
        let (x0, x1, y0, y1) = (xs[i0], xs[i1 - 1], ys[j0], ys[j1 - 1]);
        let mid = [(x0 + x1) / 2.0, (y0 + y1) / 2.0];
        let c = region.clearance(mid);
        let h = (x1 - x0).hypot(y1 - y0) / 2.0;
        // a margin for the rounding of c and h; blocks within it are split
        let eps = 1e-9 * (1.0 + c.abs() + h);
        if c + h < need - eps {
            continue;
        }
        if c - h >= need + eps {
            for (j, y) in ys.iter().enumerate().take(j1).skip(j0) {
                for (i, x) in xs.iter().enumerate().take(i1).skip(i0) {
                    let d = (x - mid[0]).hypot(y - mid[1]);
                    out.push((j as u32, i as u32, c - d));
                }
            }
            continue;
        }
        let (im, jm) = ((i0 + i1).div_ceil(2), (j0 + j1).div_ceil(2));
        stack.push((i0, im, j0, jm));
        stack.push((im, i1, j0, jm));
        stack.push((i0, im, jm, j1));
        stack.push((im, i1, jm, j1));
    }
    out.sort_unstable_by_key(|&(j, i, _)| (j, i));
    out.into_iter()
        .map(|(j, i, c)| ([xs[i as usize], ys[j as usize]], c))
        .collect()
}

/// Farthest-point spreading: starting from `chosen`, repeatedly adds the candidate farthest
/// from every chosen point while that distance is at least `spacing`, up to `count` points in
/// all. Returns the indices of the candidates added, in order. O(k·c) for k added of c.
pub fn spread(cands: &[[f64; 2]], chosen: &[[f64; 2]], spacing: f64, count: usize) -> Vec<usize> {
    let d2 = |a: [f64; 2], b: [f64; 2]| (a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2);
    let mut near: Vec<f64> = cands
        .iter()
        .map(|p| {
            chosen
                .iter()
                .map(|c| d2(*p, *c))
                .fold(f64::INFINITY, f64::min)
        })
        .collect();
    let mut out = Vec::new();
    while chosen.len() + out.len() < count {
        let Some((i, &d)) = near
            .iter()
            .enumerate()
            .max_by(|a, b| a.1.total_cmp(b.1).then(b.0.cmp(&a.0)))
        else {
            break;
        };
        if d.is_nan() || d.sqrt() < spacing {
            break;
        }
        out.push(i);
        let p = cands[i];
        for (k, n) in near.iter_mut().enumerate() {
            *n = n.min(d2(cands[k], p));
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ring(c: [f64; 2], r: f64, n: usize) -> Vec<[[f64; 2]; 2]> {
        let p: Vec<[f64; 2]> = (0..n)
            .map(|i| {
                let a = std::f64::consts::TAU * i as f64 / n as f64;
                [c[0] + r * a.cos(), c[1] + r * a.sin()]
            })
            .collect();
        (0..n).map(|i| [p[i], p[(i + 1) % n]]).collect()
    }

    #[test]
    fn annulus_pole_is_in_the_ring() {
        let mut segs = ring([0.0, 0.0], 10.0, 200);
        segs.extend(ring([0.0, 0.0], 6.0, 200));
        let s = Shape2::new(segs);
        assert!(!s.contains([0.0, 0.0]));
        assert!(s.contains([8.0, 0.0]));
        let (p, c) = pole(&Region { shapes: vec![s] }, 0.01).unwrap();
        let r = p[0].hypot(p[1]);
        assert!((r - 8.0).abs() < 0.1 && (c - 2.0).abs() < 0.05, "{p:?} {c}");
    }

    #[test]
    fn tree_distance_and_parity_match_brute_force() {
        let mut segs = ring([3.0, -2.0], 17.0, 333);
        segs.extend(ring([5.0, 0.0], 4.0, 50));
        let s = Shape2::new(segs.clone());
        for i in 0..500 {
            let p = [
                ((i * 37) % 101) as f64 * 0.5 - 25.0,
                ((i * 53) % 97) as f64 * 0.5 - 25.0,
            ];
            let brute = segs
                .iter()
                .map(|g| seg_dist2(p, g))
                .fold(f64::INFINITY, f64::min)
                .sqrt();
            assert!((s.boundary_distance(p) - brute).abs() < 1e-9, "{p:?}");
            // parity against brute-force crossing count
            let mut inside = false;
            for g in &segs {
                let (a, b) = (g[0], g[1]);
                if (a[1] > p[1]) != (b[1] > p[1]) {
                    let xc = a[0] + (p[1] - a[1]) / (b[1] - a[1]) * (b[0] - a[0]);
                    if xc > p[0] {
                        inside = !inside;
                    }
                }
            }
            assert_eq!(s.contains(p), inside, "{p:?}");
        }
    }

    /// The block search finds exactly the grid points a point-by-point scan finds, on an
    /// annulus intersected with an off-centre disc and a thin slot (ridges, a hole, corners).
    #[test]
    fn candidates_match_a_point_by_point_scan() {
        let mut annulus = ring([0.0, 0.0], 30.0, 301);
        annulus.extend(ring([4.0, 1.0], 9.0, 77));
        let slot = {
            let p = [[-40.0, -2.0], [40.0, -2.0], [40.0, 40.0], [-40.0, 40.0]];
            (0..4).map(|i| [p[i], p[(i + 1) % 4]]).collect()
        };
        let region = Region {
            shapes: vec![
                Shape2::new(annulus),
                Shape2::new(ring([3.0, 2.0], 28.0, 99)),
                Shape2::new(slot),
            ],
        };
        for (need, step) in [(2.0, 0.7), (4.5, 1.3), (0.0, 2.0), (11.0, 0.5), (40.0, 1.0)] {
            let got = candidates(&region, need, step);
            let (lo, hi) = region.bounds().unwrap();
            let mut want = Vec::new();
            let mut y = lo[1] + step / 2.0;
            while y < hi[1] {
                let mut x = lo[0] + step / 2.0;
                while x < hi[0] {
                    if region.clearance([x, y]) >= need {
                        want.push([x, y]);
                    }
                    x += step;
                }
                y += step;
            }
            let pts: Vec<[f64; 2]> = got.iter().map(|g| g.0).collect();
            assert_eq!(pts, want, "need {need}, step {step}");
            for (p, low) in &got {
                assert!(region.clearance_at_least(*p, need).is_some());
                assert!(region.clearance(*p) >= low - 1e-9, "{p:?}: bound {low}");
            }
        }
        assert!(candidates(&region, 40.0, 1.0).is_empty());
    }

    #[test]
    fn spread_respects_spacing() {
        let c: Vec<[f64; 2]> = (0..100)
            .map(|i| [(i % 10) as f64 * 3.0, (i / 10) as f64 * 3.0])
            .collect();
        let got = spread(&c, &[[0.0, 0.0]], 10.0, 10);
        let mut pts = vec![[0.0, 0.0]];
        pts.extend(got.iter().map(|&i| c[i]));
        for a in 0..pts.len() {
            for b in 0..a {
                let d = (pts[a][0] - pts[b][0]).hypot(pts[a][1] - pts[b][1]);
                assert!(d >= 10.0, "{d}");
            }
        }
        assert!(got.len() >= 3);
    }
}
