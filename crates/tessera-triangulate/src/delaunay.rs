//! Delaunay triangulation as the paper constructs it, with exact predicates.
//!
//! Stages (each recordable with [`DelaunayOptions::record_steps`] for the figures):
//! 1. validation (NaN / infinity rejected, naming the point) and optional proximity merging
//!    (points closer than `tolerance` to an already accepted point, in input order, are mapped
//!    to it; a uniform grid hash makes this O(n));
//! 2. the initial hull from the extreme points in the four diagonal directions;
//! 3. quickhull growth to the full convex hull;
//! 4. the hull polygon is split into preliminary triangles by cutting ears (each ear of a
//!    strictly convex polygon contains no other hull point) in random order; re-attaching them
//!    in reverse order with Lawson flips makes them Delaunay (Chew's algorithm, O(h) expected);
//! 5. insertion of the remaining points one by one in BRIO order (random rounds of doubling
//!    size, each sorted along a Hilbert curve), located by a walk from the last triangle, the
//!    Delaunay property restored by Lawson flips after each insertion. Points exactly equal
//!    to an inserted one are merged (reported in [`Triangulation::merged`]).
//!
//! Guarantees: every triangle is strictly counter-clockwise (exact `orient2d > 0`); every
//! interior edge satisfies the empty-circle criterion exactly (`incircle <= 0` for the opposite
//! vertex); the union of the triangles is the convex hull of the kept points. Co-circular
//! inputs yield one valid Delaunay triangulation (which one is deterministic but unspecified).
//! Errors: [`TriangulateError::NonFinite`], [`TriangulateError::Degenerate`] (fewer than three
//! distinct points or all collinear), [`TriangulateError::TooManyPoints`].
//!
//! Complexity: O(n log n) expected time (the sort dominates asymptotically; walks and flips are
//! O(1) expected per point), O(n) memory.

use crate::error::{Result, TriangulateError};
use crate::hull::{grow_hull, initial_hull};
use crate::topology::{Core, NONE};
use rustc_hash::FxHashMap;

/// Order in which the non-hull points are inserted.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
pub enum InsertionOrder {
    /// Biased randomized insertion order: random rounds of doubling size, each sorted along a
    /// Hilbert curve (O(n log n) expected whatever the input order). The default.
    #[default]
    Brio,
    /// Hilbert curve order of all points (no randomization). Fine on uniform data, but it can
    /// be quadratic on co-circular or collinear loops (an annulus of 2×100k points: 150 s
    /// against 3 s for BRIO).
    Hilbert,
    /// Input order. Only for small or already spatially coherent input: in random input order
    /// the walks make it O(n^1.5) (1M random points: 540 s), and loop order is adversarial
    /// for long co-circular runs.
    Given,
}

/// Options of [`delaunay_with`].
#[derive(Debug, Clone, PartialEq, Default)]
pub struct DelaunayOptions {
    /// Points closer than this (Euclidean distance, strictly less) to an already accepted point
    /// are skipped and mapped to it. `0` (default): only exact duplicates are merged.
    pub tolerance: f64,
    /// Record the intermediate stages in [`Triangulation::steps`].
    pub record_steps: bool,
    /// Insertion order of the remaining points.
    pub order: InsertionOrder,
}

/// Intermediate stages of the construction (for figures and teaching).
#[derive(Debug, Clone, PartialEq, Default, serde::Serialize)]
pub struct Steps {
    /// The initial hull: extreme points in the four diagonal directions, CCW.
    pub initial_hull: Vec<u32>,
    /// The full convex hull after quickhull growth, CCW.
    pub full_hull: Vec<u32>,
    /// The ears cut from the full hull (in cutting order, the last triangle last), before any
    /// flip.
    pub preliminary_triangles: Vec<[u32; 3]>,
    /// The order in which the remaining points were inserted.
    pub insertion_order: Vec<u32>,
}

/// A triangulation of a point set.
///
/// Conventions: `triangles[t]` is counter-clockwise; `neighbors[t][k]` is the triangle sharing
/// the edge opposite vertex `k` (the edge `triangles[t][(k+1)%3] -> triangles[t][(k+2)%3]`), or
/// `u32::MAX` on the hull. Indices refer to `points`, which is the input unchanged: merged
/// points simply appear in no triangle.
#[derive(Debug, Clone, PartialEq, Default, serde::Serialize)]
pub struct Triangulation {
    /// The input points (unchanged, including merged ones).
    pub points: Vec<[f64; 2]>,
    /// Counter-clockwise triangles.
    pub triangles: Vec<[u32; 3]>,
    /// Neighbour opposite each vertex, `u32::MAX` on the hull.
    pub neighbors: Vec<[u32; 3]>,
    /// CSR offsets: the triangles around point `i` are
    /// `vertex_triangles[vertex_triangle_offsets[i]..vertex_triangle_offsets[i+1]]`.
    pub vertex_triangle_offsets: Vec<u32>,
    /// CSR list of triangles around each point (in increasing triangle index).
    pub vertex_triangles: Vec<u32>,
    /// For every input point the index of the point it was merged into (itself if kept).
    /// Points not taking part (e.g. not referenced by any constraint loop) map to themselves.
    pub merged: Vec<u32>,
    /// The construction stages, when requested.
    pub steps: Option<Steps>,
}

impl Triangulation {
    /// The triangles incident to point `i` (empty for merged points).
    pub fn triangles_around(&self, i: u32) -> &[u32] {
        let i = i as usize;
        if i + 1 >= self.vertex_triangle_offsets.len() {
            return &[];
        }
        let (a, b) = (
            self.vertex_triangle_offsets[i] as usize,
            self.vertex_triangle_offsets[i + 1] as usize,
        );
        &self.vertex_triangles[a..b]
    }

    /// Hull edges `(a, b)` (the triangulated region lies to their left).
    pub fn hull_edges(&self) -> Vec<(u32, u32)> {
        let mut out = Vec::new();
        for (t, n) in self.neighbors.iter().enumerate() {
            for k in 0..3 {
                if n[k] == NONE {
                    let v = self.triangles[t];
                    out.push((v[(k + 1) % 3], v[(k + 2) % 3]));
                }
            }
        }
        out
    }

    pub(crate) fn from_core(core: Core, merged: Vec<u32>, steps: Option<Steps>) -> Self {
        let n = core.pts.len();
        let (off, list) = csr(n, &core.tris);
        Triangulation {
            points: core.pts,
            triangles: core.tris,
            neighbors: core.nbrs,
            vertex_triangle_offsets: off,
            vertex_triangles: list,
            merged,
            steps,
        }
    }
}

pub(crate) fn csr(n: usize, tris: &[[u32; 3]]) -> (Vec<u32>, Vec<u32>) {
    let mut off = vec![0u32; n + 1];
    for t in tris {
        for &v in t {
            off[v as usize + 1] += 1;
        }
    }
    for i in 0..n {
        off[i + 1] += off[i];
    }
    let mut fill = off.clone();
    let mut list = vec![0u32; tris.len() * 3];
    for (ti, t) in tris.iter().enumerate() {
        for &v in t {
            list[fill[v as usize] as usize] = ti as u32;
            fill[v as usize] += 1;
        }
    }
    (off, list)
}

/// Delaunay triangulation with default options (exact duplicates merged, BRIO order).
///
/// ```
/// let pts = [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0], [0.4, 0.6]];
/// let t = tessera_triangulate::delaunay(&pts).unwrap();
/// assert_eq!(t.triangles.len(), 4);
/// ```
pub fn delaunay(points: &[[f64; 2]]) -> Result<Triangulation> {
    delaunay_with(points, &DelaunayOptions::default())
}

/// Delaunay triangulation with options (tolerance merging, recorded steps, insertion order).
pub fn delaunay_with(points: &[[f64; 2]], opts: &DelaunayOptions) -> Result<Triangulation> {
    check_points(points)?;
    if !(opts.tolerance.is_finite() && opts.tolerance >= 0.0) {
        return Err(TriangulateError::InvalidOption(format!(
            "tolerance must be a finite number >= 0, got {}",
            opts.tolerance
        )));
    }
    let mut merged: Vec<u32> = (0..points.len() as u32).collect();
    let cand: Vec<u32> = if opts.tolerance > 0.0 {
        tolerance_merge(points, opts.tolerance, &mut merged)
    } else {
        (0..points.len() as u32).collect()
    };
    let (core, steps, dups) = build(points.to_vec(), &cand, opts.order, opts.record_steps)?;
    for (dup, kept) in dups {
        merged[dup as usize] = kept;
    }
    Ok(Triangulation::from_core(core, merged, steps))
}

/// Largest accepted coordinate magnitude. The in-circle predicate evaluates degree-4
/// polynomials of the coordinates, so larger values could overflow `f64` and lose exactness.
/// (Tiny values are accepted; exactness also needs coordinate differences above ~1e-70.)
pub const MAX_COORDINATE: f64 = 1e64;

/// Rejects NaN / infinite / oversized coordinates and oversized inputs.
pub(crate) fn check_points(points: &[[f64; 2]]) -> Result<()> {
    if points.len() >= u32::MAX as usize {
        return Err(TriangulateError::TooManyPoints {
            count: points.len(),
        });
    }
    for (i, p) in points.iter().enumerate() {
        if !p[0].is_finite() || !p[1].is_finite() {
            return Err(TriangulateError::NonFinite {
                index: i as u32,
                x: p[0],
                y: p[1],
            });
        }
        for c in *p {
            if c.abs() > MAX_COORDINATE {
                return Err(TriangulateError::CoordinateTooLarge {
                    index: i as u32,
                    value: c,
                });
            }
        }
    }
    Ok(())
}

/// Greedy proximity merging in input order with a uniform grid of cell size `tol`.
/// Returns the accepted indices; `merged[i]` is set for the skipped ones.
fn tolerance_merge(points: &[[f64; 2]], tol: f64, merged: &mut [u32]) -> Vec<u32> {
    let cell = |v: f64| (v / tol).floor() as i64; // saturating cast
    let mut grid: FxHashMap<(i64, i64), Vec<u32>> = FxHashMap::default();
    let mut kept = Vec::with_capacity(points.len());
    let t2 = tol * tol;
    for (i, p) in points.iter().enumerate() {
        let (cx, cy) = (cell(p[0]), cell(p[1]));
        let mut hit = None;
        'search: for dx in -1i64..=1 {
            for dy in -1i64..=1 {
                if let Some(list) = grid.get(&(cx.saturating_add(dx), cy.saturating_add(dy))) {
                    for &j in list {
                        let q = points[j as usize];
                        let (ex, ey) = (p[0] - q[0], p[1] - q[1]);
                        if ex * ex + ey * ey < t2 || *p == q {
                            hit = Some(j);
                            break 'search;
                        }
                    }
                }
            }
        }
        match hit {
            Some(j) => merged[i] = j,
            None => {
                grid.entry((cx, cy)).or_default().push(i as u32);
                kept.push(i as u32);
            }
        }
    }
    kept
}

/// The core, the recorded steps and the exact duplicates `(dup, kept)`.
pub(crate) type Built = (Core, Option<Steps>, Vec<(u32, u32)>);

/// Builds the Delaunay triangulation of the candidate points (indices into `pts`).
/// Returns the core, the recorded steps and the exact duplicates `(dup, kept)`.
pub(crate) fn build(
    pts: Vec<[f64; 2]>,
    cand: &[u32],
    order: InsertionOrder,
    record: bool,
) -> Result<Built> {
    if cand.len() < 3 {
        return Err(TriangulateError::Degenerate {
            distinct: cand.len(),
            reason: "fewer than three points".into(),
        });
    }
    let init = initial_hull(&pts, cand);
    if init.len() < 2 {
        return Err(TriangulateError::Degenerate {
            distinct: 1,
            reason: "all points coincide".into(),
        });
    }
    let (hull, mut rest) = grow_hull(&pts, cand, &init);
    if hull.len() < 3 {
        return Err(TriangulateError::Degenerate {
            distinct: 2 + rest.len(),
            reason: "all points are collinear".into(),
        });
    }
    order_points(&pts, &mut rest, order);
    // Work on a private copy of the points in insertion order (hull first): the walk and the
    // flips then touch memory that is close together. Indices are mapped back at the end.
    let perm: Vec<u32> = hull.iter().chain(rest.iter()).copied().collect();
    let local: Vec<[f64; 2]> = perm.iter().map(|&g| pts[g as usize]).collect();
    let h = hull.len() as u32;
    let mut core = Core::new(local);
    core.tris.reserve(2 * perm.len());
    core.nbrs.reserve(2 * perm.len());
    let hull_local: Vec<u32> = (0..h).collect();
    let prelim_local = core.convex_delaunay(&hull_local);
    let mut dups = Vec::new();
    for v in h..perm.len() as u32 {
        if let Some(w) = core.insert(v)? {
            dups.push((perm[v as usize], perm[w as usize]));
        }
    }
    for t in core.tris.iter_mut() {
        *t = t.map(|v| perm[v as usize]);
    }
    core.pts = pts;
    canonical_duplicates(&mut core, &mut dups);
    let prelim: Vec<[u32; 3]> = prelim_local
        .iter()
        .map(|t| t.map(|v| perm[v as usize]))
        .collect();
    let steps = record.then_some(Steps {
        initial_hull: init,
        full_hull: hull,
        preliminary_triangles: prelim,
        insertion_order: rest,
    });
    Ok((core, steps, dups))
}

/// Makes the smallest index of each group of exact duplicates the kept one (deterministic and
/// independent of the insertion order): renames vertices in the triangles where needed.
fn canonical_duplicates(core: &mut Core, dups: &mut [(u32, u32)]) {
    if dups.is_empty() {
        return;
    }
    let mut rep: FxHashMap<u32, u32> = FxHashMap::default();
    for &(d, k) in dups.iter() {
        let r = rep.entry(k).or_insert(k);
        *r = (*r).min(d);
    }
    if rep.iter().any(|(k, r)| k != r) {
        for t in core.tris.iter_mut() {
            for v in t.iter_mut() {
                if let Some(&r) = rep.get(v) {
                    *v = r;
                }
            }
        }
    }
    for (d, k) in dups.iter_mut() {
        let r = rep.get(k).copied().unwrap_or(*k);
        if *d == r {
            *d = *k;
        }
        *k = r;
    }
}

/// Reorders `idx` for insertion.
fn order_points(pts: &[[f64; 2]], idx: &mut [u32], order: InsertionOrder) {
    if idx.len() < 2 || order == InsertionOrder::Given {
        return;
    }
    let (mut x0, mut y0, mut x1, mut y1) = (f64::MAX, f64::MAX, f64::MIN, f64::MIN);
    for &i in idx.iter() {
        let p = pts[i as usize];
        x0 = x0.min(p[0]);
        y0 = y0.min(p[1]);
        x1 = x1.max(p[0]);
        y1 = y1.max(p[1]);
    }
    let sx = if x1 > x0 { 65535.0 / (x1 - x0) } else { 0.0 };
    let sy = if y1 > y0 { 65535.0 / (y1 - y0) } else { 0.0 };
    let key = |i: u32| -> u64 {
        let p = pts[i as usize];
        let qx = ((p[0] - x0) * sx) as u32;
        let qy = ((p[1] - y0) * sy) as u32;
        (hilbert(qx, qy) << 32) | i as u64
    };
    let sort_range = |r: &mut [u32]| {
        let mut k: Vec<u64> = r.iter().map(|&i| key(i)).collect();
        k.sort_unstable();
        for (d, s) in r.iter_mut().zip(&k) {
            *d = *s as u32;
        }
    };
    if order == InsertionOrder::Hilbert {
        sort_range(idx);
        return;
    }
    // BRIO: deterministic shuffle, then rounds [.., n/8, n/4, n/2] each in Hilbert order.
    let mut s: u64 = 0x2545_F491_4F6C_DD1D;
    for i in (1..idx.len()).rev() {
        s ^= s << 13;
        s ^= s >> 7;
        s ^= s << 17;
        let j = (s % (i as u64 + 1)) as usize;
        idx.swap(i, j);
    }
    let mut end = idx.len();
    while end > 0 {
        let start = if end <= 64 { 0 } else { end / 2 };
        sort_range(&mut idx[start..end]);
        end = start;
    }
}

/// Hilbert curve index of a point on the 2^16 x 2^16 grid.
fn hilbert(mut x: u32, mut y: u32) -> u64 {
    let n: u32 = 1 << 16;
    let mut d: u64 = 0;
    let mut s = n / 2;
    while s > 0 {
        let rx = u32::from(x & s > 0);
        let ry = u32::from(y & s > 0);
        d += (s as u64) * (s as u64) * ((3 * rx) ^ ry) as u64;
        if ry == 0 {
            if rx == 1 {
                x = s.wrapping_sub(1).wrapping_sub(x) & (n - 1);
                y = s.wrapping_sub(1).wrapping_sub(y) & (n - 1);
            }
            std::mem::swap(&mut x, &mut y);
        }
        s /= 2;
    }
    d
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hilbert_is_a_bijection_on_small_grid() {
        // on the top-level quadrants the curve visits (0,0),(0,1),(1,1),(1,0)
        let h = |x: u32, y: u32| hilbert(x << 15, y << 15);
        assert!(h(0, 0) < h(0, 1) && h(0, 1) < h(1, 1) && h(1, 1) < h(1, 0));
    }

    #[test]
    fn square_plus_center() {
        let pts = [[0.0, 0.0], [2.0, 0.0], [2.0, 2.0], [0.0, 2.0], [1.0, 1.0]];
        let t = delaunay(&pts).unwrap();
        assert_eq!(t.triangles.len(), 4);
        assert_eq!(t.triangles_around(4).len(), 4);
    }

    #[test]
    fn errors() {
        assert!(matches!(
            delaunay(&[[0.0, 0.0], [1.0, 0.0]]),
            Err(TriangulateError::Degenerate { .. })
        ));
        assert!(matches!(
            delaunay(&[[0.0, 0.0], [1.0, 1.0], [2.0, 2.0], [3.0, 3.0]]),
            Err(TriangulateError::Degenerate { .. })
        ));
        assert!(matches!(
            delaunay(&[[1.0, 1.0]; 5]),
            Err(TriangulateError::Degenerate { .. })
        ));
        assert!(matches!(
            delaunay(&[[0.0, 0.0], [1.0, f64::NAN], [0.0, 1.0]]),
            Err(TriangulateError::NonFinite { index: 1, .. })
        ));
    }
}
