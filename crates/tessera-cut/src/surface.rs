//! Cutting surfaces and ordered families of them.
//!
//! A [`Surface`] divides space into a negative and a positive side with an EXACT side
//! predicate, places the one new vertex of a crossed edge, and gives a 2D chart in which its
//! caps are triangulated. A [`Family`] is an ordered list of pairwise disjoint surfaces whose
//! side tests are monotone (parallel planes today; concentric cylinders or spheres later), so
//! one pass classifies every vertex by *level*:
//!
//! - level `2j` — strictly inside cell `j` (between surface `j − 1` and surface `j`);
//! - level `2j + 1` — exactly on surface `j` (shared by cells `j` and `j + 1`).
//!
//! The cut engine only looks at levels (topology) and asks the surface for positions, charts
//! and the side of a face lying in the surface; that is the whole plug-in interface for curved
//! surfaces ([`crate::curved`]).
//!
//! Complexity: [`Family::level`] of [`PlaneFamily`] is O(log planes) exact predicates.

pub use crate::family::Family;
use crate::predicates::{orient2d, plane_side, Sign};
use serde::{Deserialize, Serialize};

/// One side of a cutting surface.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Side {
    /// `n·p < d` for a plane (below it).
    Negative,
    /// `n·p > d` for a plane (above it).
    Positive,
}

/// A cutting surface: exact sides, crossing points, a chart for its caps.
pub trait Surface: Send + Sync + std::fmt::Debug {
    /// Exact side of `p` (`Zero` when exactly on the surface).
    fn side(&self, p: [f64; 3]) -> Sign;
    /// The crossing point of the segment `a → b`, whose endpoints lie strictly on opposite
    /// sides. Must be deterministic in `(a, b)`; the engine always passes the endpoints in
    /// lexicographic order so both triangles of an edge (and both copies of a shared cap in a
    /// later cut) get the bit-identical point.
    fn intersect(&self, a: [f64; 3], b: [f64; 3]) -> [f64; 3];
    /// 2D chart coordinates of a point on (or next to) the surface, for cap triangulation.
    fn chart(&self, p: [f64; 3]) -> [f64; 2];
    /// True when a counter-clockwise triangle in the chart has its normal pointing to the
    /// positive side.
    fn chart_ccw_is_positive(&self) -> bool;
    /// Unit normal at (or near) `p`, pointing to the positive side.
    fn normal_at(&self, p: [f64; 3]) -> [f64; 3];
    /// The side a triangle lying exactly in the surface belongs to: the side its material is
    /// on, i.e. opposite to its normal (normal toward the positive side → `Negative`).
    fn coplanar_side(&self, tri: [[f64; 3]; 3]) -> Side;
}

/// A plane `n·p = d`. Negative side: `n·p < d`; positive: `n·p > d`.
///
/// The normal need not be unit length: the side test is exact for the stored values, so a
/// plane given through lattice points with a small integer normal (`0,0,0:1,1,1`) contains
/// exactly the lattice points it should. Axis directions are stored as unit vectors, which
/// selects the fast path (a coordinate comparison, crossing points with the exact coordinate).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Plane {
    /// Normal (points to the positive side); not necessarily unit length.
    pub normal: [f64; 3],
    /// Offset `d` along the normal.
    pub offset: f64,
}

impl Plane {
    /// The plane through `point` with the given normal (kept as given, except that an axis
    /// direction becomes the unit axis vector). Returns `None` for a zero or non-finite
    /// normal, or an overflowing offset.
    pub fn through(point: [f64; 3], normal: [f64; 3]) -> Option<Plane> {
        let u = unit(normal)?;
        let n = if u.iter().filter(|c| **c != 0.0).count() == 1 {
            u
        } else {
            normal
        };
        let offset = n[0] * point[0] + n[1] * point[1] + n[2] * point[2];
        offset.is_finite().then_some(Plane { normal: n, offset })
    }

    /// The axis of the normal when it is exactly `±e_k`.
    fn axis(&self) -> Option<usize> {
        let n = self.normal;
        (0..3).find(|&k| n[k].abs() == 1.0 && n[(k + 1) % 3] == 0.0 && n[(k + 2) % 3] == 0.0)
    }

    /// Index of the normal's largest component (the coordinate dropped by the chart).
    fn dominant(&self) -> usize {
        let n = self.normal;
        let mut k = 0;
        for i in 1..3 {
            if n[i].abs() > n[k].abs() {
                k = i;
            }
        }
        k
    }

    /// `n·p − d` in f64 (not exact; a signed distance when `n` is unit; for positions only).
    #[inline]
    pub fn distance(&self, p: [f64; 3]) -> f64 {
        let n = self.normal;
        n[0] * p[0] + n[1] * p[1] + n[2] * p[2] - self.offset
    }
}

/// Normalises a vector; `None` for zero or non-finite input.
pub fn unit(v: [f64; 3]) -> Option<[f64; 3]> {
    let l = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
    if !(l.is_finite() && l > 0.0) {
        return None;
    }
    let mut n = [v[0] / l, v[1] / l, v[2] / l];
    // Snap exact axis directions so `z` and `0,0,5` give the same (fast-path) plane.
    for k in 0..3 {
        if v[(k + 1) % 3] == 0.0 && v[(k + 2) % 3] == 0.0 {
            n = [0.0; 3];
            n[k] = v[k].signum();
        }
    }
    Some(n)
}

/// The values sorted with exact duplicates dropped; `None` if one is not finite. Families
/// keep their surfaces in this order.
pub(crate) fn sorted_distinct(mut v: Vec<f64>) -> Option<Vec<f64>> {
    if v.iter().any(|x| !x.is_finite()) {
        return None;
    }
    v.sort_by(f64::total_cmp);
    v.dedup();
    Some(v)
}

impl Surface for Plane {
    #[inline]
    fn side(&self, p: [f64; 3]) -> Sign {
        match self.axis() {
            Some(k) => {
                let s = Sign::of(p[k] - self.offset * self.normal[k]);
                if self.normal[k] > 0.0 {
                    s
                } else {
                    match s {
                        Sign::Negative => Sign::Positive,
                        Sign::Positive => Sign::Negative,
                        Sign::Zero => Sign::Zero,
                    }
                }
            }
            None => plane_side(self.normal, p, self.offset),
        }
    }

    fn intersect(&self, a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
        let sa = self.distance(a);
        let sb = self.distance(b);
        let den = sa - sb;
        let t = if den != 0.0 { sa / den } else { 0.5 };
        let t = t.clamp(0.0, 1.0);
        let mut p = [
            a[0] + t * (b[0] - a[0]),
            a[1] + t * (b[1] - a[1]),
            a[2] + t * (b[2] - a[2]),
        ];
        if let Some(k) = self.axis() {
            p[k] = self.offset * self.normal[k];
        }
        p
    }

    #[inline]
    fn chart(&self, p: [f64; 3]) -> [f64; 2] {
        let k = self.dominant();
        [p[(k + 1) % 3], p[(k + 2) % 3]]
    }

    fn chart_ccw_is_positive(&self) -> bool {
        self.normal[self.dominant()] > 0.0
    }

    fn normal_at(&self, _p: [f64; 3]) -> [f64; 3] {
        unit(self.normal).unwrap_or(self.normal)
    }

    fn coplanar_side(&self, tri: [[f64; 3]; 3]) -> Side {
        // The triangle's normal is parallel to n; the sign of its dominant component is the
        // exact 2D orientation in the chart.
        let o = orient2d(self.chart(tri[0]), self.chart(tri[1]), self.chart(tri[2]));
        let along = match o {
            Sign::Positive => self.chart_ccw_is_positive(),
            Sign::Negative => !self.chart_ccw_is_positive(),
            Sign::Zero => true,
        };
        if along {
            Side::Negative
        } else {
            Side::Positive
        }
    }
}

/// Parallel planes sharing one normal, offsets strictly increasing.
#[derive(Clone, Debug, PartialEq)]
pub struct PlaneFamily {
    planes: Vec<Plane>,
    /// `Some(k)` when the normal is `+e_k` (levels by coordinate comparison).
    axis: Option<usize>,
    offsets: Vec<f64>,
}

impl PlaneFamily {
    /// Planes with the unit normal along `normal` (normalised here) at the given offsets
    /// (millimetres along that unit direction); offsets are
    /// sorted and exact duplicates dropped. `None` for a bad normal or a non-finite offset.
    pub fn new(normal: [f64; 3], offsets: Vec<f64>) -> Option<PlaneFamily> {
        let n = unit(normal)?;
        let offsets = sorted_distinct(offsets)?;
        Some(PlaneFamily::from_planes(
            offsets
                .into_iter()
                .map(|offset| Plane { normal: n, offset })
                .collect(),
        ))
    }

    fn from_planes(planes: Vec<Plane>) -> PlaneFamily {
        let axis = planes
            .first()
            .and_then(|p| p.axis())
            .filter(|&k| planes[0].normal[k] > 0.0);
        let offsets = planes.iter().map(|p| p.offset).collect();
        PlaneFamily {
            planes,
            axis,
            offsets,
        }
    }

    /// One plane.
    pub fn single(plane: Plane) -> PlaneFamily {
        PlaneFamily::from_planes(vec![plane])
    }

    /// The planes in increasing offset order.
    pub fn planes(&self) -> &[Plane] {
        &self.planes
    }
}

/// The [`Family`](crate::family::Family) interface of a plane family (its implementation
/// delegates here).
impl PlaneFamily {
    /// Number of planes; there are `len() + 1` cells.
    pub fn len(&self) -> usize {
        self.planes.len()
    }

    /// True when the family has no plane.
    pub fn is_empty(&self) -> bool {
        self.planes.is_empty()
    }

    /// Level of a point: `2j` inside cell `j`, `2j + 1` exactly on plane `j`.
    #[inline]
    pub fn level(&self, p: [f64; 3]) -> u32 {
        if let Some(k) = self.axis {
            // Axis planes: exact coordinate comparisons.
            let x = p[k];
            let j = self.offsets.partition_point(|&d| d < x);
            return if j < self.offsets.len() && self.offsets[j] == x {
                2 * j as u32 + 1
            } else {
                2 * j as u32
            };
        }
        // side(p, plane_j) is non-increasing in j (exact predicates), so binary search.
        let j = self
            .planes
            .partition_point(|pl| pl.side(p) == Sign::Positive);
        if j < self.planes.len() && self.planes[j].side(p) == Sign::Zero {
            2 * j as u32 + 1
        } else {
            2 * j as u32
        }
    }

    /// Plane `j` as a surface.
    pub fn surface(&self, j: usize) -> &dyn Surface {
        &self.planes[j]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn levels() {
        let f = PlaneFamily::new([0.0, 0.0, 2.0], vec![10.0, 0.0, 5.0]).unwrap();
        assert_eq!(f.level([0.0, 0.0, -1.0]), 0);
        assert_eq!(f.level([0.0, 0.0, 0.0]), 1);
        assert_eq!(f.level([0.0, 0.0, 3.0]), 2);
        assert_eq!(f.level([0.0, 0.0, 5.0]), 3);
        assert_eq!(f.level([0.0, 0.0, 7.0]), 4);
        assert_eq!(f.level([0.0, 0.0, 10.0]), 5);
        assert_eq!(f.level([0.0, 0.0, 11.0]), 6);
        let g = PlaneFamily::new([1.0, 1.0, 0.0], vec![0.0]).unwrap();
        assert_eq!(g.level([1.0, -1.0, 4.0]), 1);
        assert_eq!(g.level([1.0, -0.9, 4.0]), 2);
    }

    #[test]
    fn negative_axis_and_intersection() {
        let p = Plane::through([0.0, 0.0, 3.0], [0.0, 0.0, -1.0]).unwrap();
        assert_eq!(p.side([0.0, 0.0, 4.0]), Sign::Negative);
        assert_eq!(p.side([0.0, 0.0, 3.0]), Sign::Zero);
        let x = p.intersect([1.0, 0.0, 0.0], [1.0, 2.0, 6.0]);
        assert_eq!(x, [1.0, 1.0, 3.0]);
        assert!(!p.chart_ccw_is_positive());
    }

    #[test]
    fn coplanar() {
        let p = Plane::through([0.0, 0.0, 1.0], [0.0, 0.0, 1.0]).unwrap();
        let up = [[0.0, 0.0, 1.0], [1.0, 0.0, 1.0], [0.0, 1.0, 1.0]];
        assert_eq!(p.coplanar_side(up), Side::Negative);
        let down = [up[0], up[2], up[1]];
        assert_eq!(p.coplanar_side(down), Side::Positive);
    }
}
