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
//! Complexity: a clearance query costs O(s) for s segments, through a uniform grid of
//! segment buckets O(√s) typically; [`pole`] evaluates O(cells) queries until the precision
//! is reached; [`spread`] evaluates each candidate once.

/// A region bounded by segments (inside by crossing parity).
#[derive(Clone, Debug, Default)]
pub struct Shape2 {
    segs: Vec<[[f64; 2]; 2]>,
    lo: [f64; 2],
    hi: [f64; 2],
    grid: Grid,
}

#[derive(Clone, Debug, Default)]
struct Grid {
    origin: [f64; 2],
    cell: f64,
    dims: [usize; 2],
    /// Segment indices per cell (CSR).
    start: Vec<u32>,
    items: Vec<u32>,
}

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

impl Shape2 {
    /// A shape from its boundary segments.
    pub fn new(segs: Vec<[[f64; 2]; 2]>) -> Shape2 {
        let mut lo = [f64::INFINITY; 2];
        let mut hi = [f64::NEG_INFINITY; 2];
        for s in &segs {
            for p in s {
                for k in 0..2 {
                    lo[k] = lo[k].min(p[k]);
                    hi[k] = hi[k].max(p[k]);
                }
            }
        }
        let mut shape = Shape2 {
            segs,
            lo,
            hi,
            grid: Grid::default(),
        };
        shape.build_grid();
        shape
    }

    /// True when the shape has no boundary (it is empty).
    pub fn is_empty(&self) -> bool {
        self.segs.is_empty()
    }

    /// Bounding box `(lo, hi)`.
    pub fn bounds(&self) -> ([f64; 2], [f64; 2]) {
        (self.lo, self.hi)
    }

    fn build_grid(&mut self) {
        if self.segs.is_empty() {
            return;
        }
        let size = [self.hi[0] - self.lo[0], self.hi[1] - self.lo[1]];
        let n = (self.segs.len() as f64).sqrt().ceil().max(1.0);
        let cell = (size[0].max(size[1]) / n).max(1e-6);
        let dims = [
            ((size[0] / cell).floor() as usize + 1).min(4096),
            ((size[1] / cell).floor() as usize + 1).min(4096),
        ];
        let cell = cell
            .max(size[0] / dims[0] as f64)
            .max(size[1] / dims[1] as f64);
        let idx = |x: f64, k: usize| -> usize {
            (((x - self.lo[k]) / cell).floor().max(0.0) as usize).min(dims[k] - 1)
        };
        let mut counts = vec![0u32; dims[0] * dims[1] + 1];
        let mut pairs: Vec<(u32, u32)> = Vec::new();
        for (i, s) in self.segs.iter().enumerate() {
            let (x0, x1) = (idx(s[0][0].min(s[1][0]), 0), idx(s[0][0].max(s[1][0]), 0));
            let (y0, y1) = (idx(s[0][1].min(s[1][1]), 1), idx(s[0][1].max(s[1][1]), 1));
            for y in y0..=y1 {
                for x in x0..=x1 {
                    let c = (y * dims[0] + x) as u32;
                    pairs.push((c, i as u32));
                    counts[c as usize + 1] += 1;
                }
            }
        }
        for i in 1..counts.len() {
            counts[i] += counts[i - 1];
        }
        let mut items = vec![0u32; pairs.len()];
        let mut fill = counts.clone();
        for (c, i) in pairs {
            items[fill[c as usize] as usize] = i;
            fill[c as usize] += 1;
        }
        self.grid = Grid {
            origin: self.lo,
            cell,
            dims,
            start: counts,
            items,
        };
    }

    /// Crossing parity of the ray from `p` toward +x.
    pub fn contains(&self, p: [f64; 2]) -> bool {
        if self.segs.is_empty() || p[1] < self.lo[1] || p[1] > self.hi[1] || p[0] > self.hi[0] {
            return false;
        }
        let g = &self.grid;
        let y = (((p[1] - g.origin[1]) / g.cell).floor().max(0.0) as usize).min(g.dims[1] - 1);
        let x0 = (((p[0] - g.origin[0]) / g.cell).floor().max(0.0) as usize).min(g.dims[0] - 1);
        let mut inside = false;
        // A segment spanning several cells of the row is listed in each: count it once, in
        // the leftmost cell at or right of x0 that it touches.
        for x in x0..g.dims[0] {
            let c = y * g.dims[0] + x;
            for &i in &g.items[g.start[c] as usize..g.start[c + 1] as usize] {
                let s = &self.segs[i as usize];
                let (a, b) = (s[0], s[1]);
                if (a[1] > p[1]) == (b[1] > p[1]) {
                    continue;
                }
                let first_x = (((a[0].min(b[0]) - g.origin[0]) / g.cell).floor().max(0.0) as usize)
                    .min(g.dims[0] - 1)
                    .max(x0);
                if first_x != x {
                    continue;
                }
                let xc = a[0] + (p[1] - a[1]) / (b[1] - a[1]) * (b[0] - a[0]);
                if xc > p[0] {
                    inside = !inside;
                }
            }
        }
        inside
    }

    /// Distance to the nearest boundary segment (∞ for an empty shape).
    pub fn boundary_distance(&self, p: [f64; 2]) -> f64 {
        if self.segs.is_empty() {
            return f64::INFINITY;
        }
        let g = &self.grid;
        let cx = ((p[0] - g.origin[0]) / g.cell).floor();
        let cy = ((p[1] - g.origin[1]) / g.cell).floor();
        // distance from p to the grid's box, to start the ring search there
        let dx = (g.origin[0] - p[0]).max(p[0] - (g.origin[0] + g.cell * g.dims[0] as f64));
        let dy = (g.origin[1] - p[1]).max(p[1] - (g.origin[1] + g.cell * g.dims[1] as f64));
        let out = dx.max(0.0).hypot(dy.max(0.0));
        let mut best = f64::INFINITY;
        let maxr = g.dims[0].max(g.dims[1]) as i64 + (out / g.cell).ceil() as i64 + 1;
        let start_r = ((out / g.cell / std::f64::consts::SQRT_2).floor() as i64 - 1).max(0);
        for r in start_r..=maxr {
            // every cell at Chebyshev ring r around (cx, cy)
            let (ix, iy) = (cx as i64, cy as i64);
            let mut any = false;
            for y in iy - r..=iy + r {
                if y < 0 || y >= g.dims[1] as i64 {
                    continue;
                }
                let edge_row = y == iy - r || y == iy + r;
                let mut x = ix - r;
                while x <= ix + r {
                    if x >= 0 && x < g.dims[0] as i64 {
                        any = true;
                        let c = y as usize * g.dims[0] + x as usize;
                        for &i in &g.items[g.start[c] as usize..g.start[c + 1] as usize] {
                            best = best.min(seg_dist2(p, &self.segs[i as usize]));
                        }
                    }
                    x += if edge_row || r == 0 { 1 } else { 2 * r };
                }
            }
            // cells beyond ring r are at least r·cell away
            if best.is_finite() && best.sqrt() <= r as f64 * g.cell {
                break;
            }
            let _ = any;
        }
        best.sqrt()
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
    pub fn clearance(&self, p: [f64; 2]) -> f64 {
        let mut best = f64::INFINITY;
        for s in &self.shapes {
            if s.is_empty() {
                return f64::NEG_INFINITY;
            }
            best = best.min(s.signed_distance(p));
        }
        best
    }

    /// Whether the clearance at `p` is at least `need`, and if so the clearance; stops at the
    /// first shape that says no.
    pub fn clearance_at_least(&self, p: [f64; 2], need: f64) -> Option<f64> {
        let mut best = f64::INFINITY;
        for s in &self.shapes {
            if s.is_empty() || !s.contains(p) {
                return None;
            }
            best = best.min(s.boundary_distance(p));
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

/// Candidate points on a grid of step `step` over the region with clearance at least `need`,
/// each with its clearance.
pub fn candidates(region: &Region, need: f64, step: f64) -> Vec<([f64; 2], f64)> {
    let Some((lo, hi)) = region.bounds() else {
        return Vec::new();
    };
    let step = step
        .max((hi[0] - lo[0]).max(hi[1] - lo[1]) / 400.0)
        .max(1e-6);
    let mut out = Vec::new();
    let mut y = lo[1] + step / 2.0;
    while y < hi[1] {
        let mut x = lo[0] + step / 2.0;
        while x < hi[0] {
            if let Some(c) = region.clearance_at_least([x, y], need) {
                out.push(([x, y], c));
            }
            x += step;
        }
        y += step;
    }
    out
}

/// Farthest-point spreading: starting from `chosen`, repeatedly adds the candidate farthest
/// from every chosen point while that distance is at least `spacing`, up to `count` points in
/// all. Returns the indices of the candidates added, in order. O(k·c) for k added of c.
pub fn spread(
    cands: &[([f64; 2], f64)],
    chosen: &[[f64; 2]],
    spacing: f64,
    count: usize,
) -> Vec<usize> {
    let d2 = |a: [f64; 2], b: [f64; 2]| (a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2);
    let mut near: Vec<f64> = cands
        .iter()
        .map(|(p, _)| {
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
        let p = cands[i].0;
        for (k, n) in near.iter_mut().enumerate() {
            *n = n.min(d2(cands[k].0, p));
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
    fn grid_distance_matches_brute_force() {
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

    #[test]
    fn spread_respects_spacing() {
        let c: Vec<([f64; 2], f64)> = (0..100)
            .map(|i| ([(i % 10) as f64 * 3.0, (i / 10) as f64 * 3.0], 1.0))
            .collect();
        let got = spread(&c, &[[0.0, 0.0]], 10.0, 10);
        let mut pts = vec![[0.0, 0.0]];
        pts.extend(got.iter().map(|&i| c[i].0));
        for a in 0..pts.len() {
            for b in 0..a {
                let d = (pts[a][0] - pts[b][0]).hypot(pts[a][1] - pts[b][1]);
                assert!(d >= 10.0, "{d}");
            }
        }
        assert!(got.len() >= 3);
    }
}
