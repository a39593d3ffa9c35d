//! Symbolic identity of constructed points on one input edge: two points with different keys
//! (say edge `e` crossing line `g`, and `e` crossing line `h`) are one point when `g` and `h`
//! pass through the same point of `e` — three edges concurrent, or two planes meeting `e`
//! at one point. The keys cannot tell (each pair test sees two elements), and the points'
//! `f64` positions, rounded separately, may differ by an ulp: kept apart, they are two
//! vertices a rounding apart, and the triangulator finds a constraint passing through one
//! of them.
//!
//! Each point on edge `e = (p, q)` is defined by what crosses `e` there: the plane of a face
//! (`EF` keys) or the line of another edge (`EE` keys: two edges meeting are coplanar). The
//! definer gives an affine function `A` along `e` — `orient3d` against the face's corners,
//! or `orient2d` against the other edge in a coordinate plane where the two lines are not
//! parallel — and the point is at parameter `A(p) / (A(p) − A(q))`. Two points `A`, `B` are
//! one exactly when `A(p)·B(q) = B(p)·A(q)`, evaluated with exact expansion arithmetic
//! (`tessera_predicates::Expansion`: products of two exact determinants, no rounding).
//!
//! Invariant: points are merged only when they are exactly the same point of the plane or
//! space (no tolerance). Complexity: O(k²) exact tests on an edge holding k constructed
//! points (k is a handful; edges with more than [`ALL_PAIRS`] points compare each point with
//! its nearest [`WINDOW`] neighbours along the edge).

use crate::intersect::Edge;
use crate::predicates::{orient2_value, orient3_value, projection};
use tessera_mesh::mesh::{cross, dot, sub};
use tessera_predicates::{Expansion, Sign};

/// Edges with at most this many constructed points compare every pair.
const ALL_PAIRS: usize = 12;
/// Otherwise each point is compared with this many neighbours along the edge.
const WINDOW: usize = 4;

/// What crosses an edge at a constructed point.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum Definer {
    /// The plane through three points (a face's corners).
    Plane([[f64; 3]; 3]),
    /// The line through two points (another edge meeting this one).
    Line([f64; 3], [f64; 3]),
}

/// The definer's values at the edge's two ends, or `None` when it does not cross the edge's
/// line at one point (parallel, or the line lying in the plane).
fn ends(d: &Definer, p: [f64; 3], q: [f64; 3]) -> Option<(Expansion, Expansion)> {
    let (a, b) = match *d {
        Definer::Plane([x, y, z]) => (orient3_value(x, y, z, p), orient3_value(x, y, z, q)),
        Definer::Line(g0, g1) => {
            // a coordinate plane where the two lines are not parallel: the dominant axis of
            // the normal of the plane they span
            let n = cross(sub(q, p), sub(g1, g0));
            if dot(n, n) == 0.0 {
                return None;
            }
            let pr = projection(n);
            let f = |x: [f64; 3]| crate::predicates::project(x, pr);
            (
                orient2_value(f(g0), f(g1), f(p)),
                orient2_value(f(g0), f(g1), f(q)),
            )
        }
    };
    let mut d = a.clone();
    d.sub(&b);
    (d.sign() != Sign::Zero).then_some((a, b))
}

/// Pairs of points `(i, j)` among `pts` (constructed points on edge `e`, each with its
/// definer) that are exactly one point. `points`: all point positions (to read `e`'s ends
/// and order the points along it).
pub(crate) fn coincident_on_edge(
    points: &[[f64; 3]],
    e: Edge,
    pts: &[(u32, Definer)],
) -> Vec<(u32, u32)> {
    let (p, q) = (points[e.0 as usize], points[e.1 as usize]);
    let dir = sub(q, p);
    let mut vals: Vec<(f64, u32, Expansion, Expansion)> = pts
        .iter()
        .filter_map(|&(id, d)| {
            let (a, b) = ends(&d, p, q)?;
            Some((dot(sub(points[id as usize], p), dir), id, a, b))
        })
        .collect();
    vals.sort_by(|x, y| x.0.total_cmp(&y.0).then(x.1.cmp(&y.1)));
    let n = vals.len();
    let window = if n <= ALL_PAIRS { n } else { WINDOW };
    let mut out = Vec::new();
    for i in 0..n {
        for j in i + 1..n.min(i + 1 + window) {
            let (_, ia, a0, a1) = &vals[i];
            let (_, ib, b0, b1) = &vals[j];
            if ia == ib {
                continue;
            }
            // A(p)·B(q) − B(p)·A(q) = 0 exactly
            let mut x = a0.mul(b1);
            x.sub(&b0.mul(a1));
            if x.sign() == Sign::Zero {
                out.push((*ia, *ib));
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn three_concurrent_lines_meet_at_one_point() {
        // in the plane x = 1: e from (y, z) = (0, 1) to (1, 4) (z = 1 + 3y), g from (0, 3) to
        // (1, 3) (z = 3), h from (0, 2) to (2, 5) (z = 2 + 1.5y): all through (2/3, 3), which
        // f64 rounds differently along each construction
        let points = vec![[1.0, 0.0, 1.0], [1.0, 1.0, 4.0]];
        let g = Definer::Line([1.0, 0.0, 3.0], [1.0, 1.0, 3.0]);
        let h = Definer::Line([1.0, 0.0, 2.0], [1.0, 2.0, 5.0]);
        // k misses the point by a little: z = 3 + 1e-15
        let k = Definer::Line([1.0, 0.0, 3.0 + 1e-15], [1.0, 1.0, 3.0 + 1e-15]);
        let mut points = points;
        for _ in 0..3 {
            points.push([1.0, 2.0 / 3.0, 3.0]);
        }
        let got = coincident_on_edge(&points, (0, 1), &[(2, g), (3, h), (4, k)]);
        assert_eq!(got, vec![(2, 3)]);
    }

    #[test]
    fn two_planes_through_one_point_of_an_edge() {
        // the edge along x; the planes 3x + z = 1 and 3x + y = 1 both cross it at x = 1/3
        // (not a double), 3x + y = 1 + 2^-40 just beside it
        let points = vec![
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [1.0 / 3.0, 0.0, 0.0],
            [1.0 / 3.0, 0.0, 0.0],
            [1.0 / 3.0, 0.0, 0.0],
        ];
        let a = Definer::Plane([[0.0, 0.0, 1.0], [0.0, 1.0, 1.0], [1.0, 0.0, -2.0]]);
        let b = Definer::Plane([[0.0, 1.0, 0.0], [0.0, 1.0, 1.0], [1.0, -2.0, 0.0]]);
        let eps = 2f64.powi(-40);
        let c = Definer::Plane([
            [0.0, 1.0 + eps, 0.0],
            [0.0, 1.0 + eps, 1.0],
            [1.0, -2.0 + eps, 0.0],
        ]);
        let got = coincident_on_edge(&points, (0, 1), &[(2, a), (3, b), (4, c)]);
        assert_eq!(got, vec![(2, 3)]);
    }
}
