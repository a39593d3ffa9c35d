//! Exact geometric predicates: the single place where a sign decides topology.
//!
//! Thin wrappers over the `robust` crate (Shewchuk's adaptive-precision predicates). Every
//! orientation and in-circle decision of this crate goes through here; the results' signs are
//! exact for all finite `f64` inputs (no epsilon anywhere). Each call is O(1) (a fast floating-point
//! filter, with an exact fallback only for nearly degenerate inputs).

use robust::Coord;

#[inline(always)]
fn c(p: [f64; 2]) -> Coord<f64> {
    Coord { x: p[0], y: p[1] }
}

/// Twice the signed area of triangle `a b c`, with the exact sign:
/// `> 0` if `a b c` turn counter-clockwise (c left of the directed line a→b), `< 0` if clockwise,
/// `0` if exactly collinear.
#[inline(always)]
pub fn orient2d(a: [f64; 2], b: [f64; 2], p: [f64; 2]) -> f64 {
    robust::orient2d(c(a), c(b), c(p))
}

/// Exact in-circle test: `> 0` if `d` lies strictly inside the circle through the
/// counter-clockwise triangle `a b c`, `< 0` if strictly outside, `0` if exactly co-circular.
#[inline(always)]
pub fn incircle(a: [f64; 2], b: [f64; 2], c_: [f64; 2], d: [f64; 2]) -> f64 {
    robust::incircle(c(a), c(b), c(c_), c(d))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn signs() {
        assert!(orient2d([0.0, 0.0], [1.0, 0.0], [0.0, 1.0]) > 0.0);
        assert!(orient2d([0.0, 0.0], [1.0, 0.0], [0.0, -1.0]) < 0.0);
        assert_eq!(orient2d([0.0, 0.0], [1.0, 1.0], [3.0, 3.0]), 0.0);
        // Nearly collinear: naive evaluation gets this wrong, the exact one must not.
        let a = [0.5, 0.5];
        let b = [12.0, 12.0];
        let p = [24.0, 24.0 + f64::EPSILON * 32.0];
        assert!(orient2d(a, b, p) > 0.0);
        assert!(incircle([0.0, 0.0], [2.0, 0.0], [0.0, 2.0], [1.0, 1.0]) > 0.0);
        assert_eq!(
            incircle([0.0, 0.0], [2.0, 0.0], [2.0, 2.0], [0.0, 2.0]),
            0.0
        );
        assert!(incircle([0.0, 0.0], [2.0, 0.0], [0.0, 2.0], [3.0, 3.0]) < 0.0);
    }
}
