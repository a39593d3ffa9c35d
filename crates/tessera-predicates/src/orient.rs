//! Exact orientation of three points in the plane and four points in space.
//!
//! Both are Shewchuk's adaptive-precision predicates from the `robust` crate (a floating-point
//! filter, then exact expansion stages only when the filter cannot decide), returned as a
//! [`Sign`] so no caller compares a determinant's value.
//!
//! Invariant: the sign is that of the real-number determinant of the given doubles, for finite
//! inputs whose products neither overflow nor underflow. Complexity: O(1) per call.

use crate::Sign;

/// The exact orientation of `a, b, c`: `Positive` if they turn counter-clockwise (`c` left of
/// the directed line `a → b`), `Negative` if clockwise, `Zero` if exactly collinear.
///
/// ```
/// use tessera_predicates::{orient2d, Sign};
/// assert_eq!(orient2d([0.0, 0.0], [1.0, 0.0], [0.0, 1.0]), Sign::Positive);
/// assert_eq!(orient2d([0.0, 0.0], [1.0, 1.0], [3.0, 3.0]), Sign::Zero);
/// // nearly collinear: a naive evaluation gets this wrong, the exact one does not
/// let p = [24.0, 24.0 + f64::EPSILON * 32.0];
/// assert_eq!(orient2d([0.5, 0.5], [12.0, 12.0], p), Sign::Positive);
/// ```
#[inline(always)]
pub fn orient2d(a: [f64; 2], b: [f64; 2], c: [f64; 2]) -> Sign {
    let p = |v: [f64; 2]| robust::Coord { x: v[0], y: v[1] };
    Sign::of(robust::orient2d(p(a), p(b), p(c)))
}

/// The exact orientation of `d` with respect to the plane through `a, b, c` (Shewchuk's
/// convention): `Positive` if `d` lies on the side from which `a, b, c` appear clockwise (below
/// a triangle that turns counter-clockwise seen from above), `Negative` on the other side,
/// `Zero` if the four points are exactly coplanar.
///
/// ```
/// use tessera_predicates::{orient3d, Sign};
/// let (a, b, c) = ([0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]);
/// assert_eq!(orient3d(a, b, c, [0.0, 0.0, -1.0]), Sign::Positive);
/// assert_eq!(orient3d(a, b, c, [0.0, 0.0, 1.0]), Sign::Negative);
/// assert_eq!(orient3d(a, b, c, [5.0, 7.0, 0.0]), Sign::Zero);
/// ```
#[inline(always)]
pub fn orient3d(a: [f64; 3], b: [f64; 3], c: [f64; 3], d: [f64; 3]) -> Sign {
    let p = |v: [f64; 3]| robust::Coord3D {
        x: v[0],
        y: v[1],
        z: v[2],
    };
    Sign::of(robust::orient3d(p(a), p(b), p(c), p(d)))
}
