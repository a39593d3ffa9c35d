//! The exact side of a point with respect to a plane: the sign of `n·p − d`.
//!
//! A fast f64 evaluation with a conservative forward error bound (the *filter*) answers almost
//! every call; when the value is too close to zero to trust, the expression is re-evaluated
//! exactly with error-free transformations summed into a non-overlapping expansion
//! ([`crate::expansion`]), whose sign is that of its most significant non-zero component.
//!
//! Invariant: for finite inputs whose products neither overflow nor underflow, the sign is the
//! sign of the real-number expression, so every decision built on it is consistent (a family of
//! parallel planes with increasing offsets classifies a point monotonically). Complexity: O(1);
//! the exact path costs a few dozen flops and never allocates.

use crate::expansion::{two_product, two_sum};
use crate::Sign;

/// Adds `b` to the non-overlapping expansion `e` (Shewchuk's Grow-Expansion); `e` stays
/// non-overlapping with increasing magnitude (zeros kept).
fn grow(e: &mut [f64; 8], len: &mut usize, b: f64) {
    let mut q = b;
    for item in e.iter_mut().take(*len) {
        let (s, h) = two_sum(q, *item);
        *item = h;
        q = s;
    }
    e[*len] = q;
    *len += 1;
}

/// Exact sign of `n·p − d` by expansion arithmetic (see module docs).
pub fn plane_side_exact(n: [f64; 3], p: [f64; 3], d: f64) -> Sign {
    let mut e = [0.0; 8];
    let mut len = 0;
    for k in 0..3 {
        let (hi, lo) = two_product(n[k], p[k]);
        grow(&mut e, &mut len, lo);
        grow(&mut e, &mut len, hi);
    }
    grow(&mut e, &mut len, -d);
    e[..len]
        .iter()
        .rev()
        .find(|x| **x != 0.0)
        .map_or(Sign::Zero, |x| Sign::of(*x))
}

/// Exact sign of `n·p − d`: negative below the plane `n·p = d`, positive above.
///
/// ```
/// use tessera_predicates::{plane_side, Sign};
/// // 0.1 + 0.2 != 0.3 in f64, but the sign is still exact for the given f64 values.
/// assert_eq!(plane_side([1.0, 1.0, 0.0], [0.1, 0.2, 5.0], 0.3), Sign::Positive);
/// assert_eq!(plane_side([0.0, 0.0, 1.0], [3.0, 4.0, 12.5], 12.5), Sign::Zero);
/// ```
#[inline]
pub fn plane_side(n: [f64; 3], p: [f64; 3], d: f64) -> Sign {
    let a = n[0] * p[0];
    let b = n[1] * p[1];
    let c = n[2] * p[2];
    let s = a + b + c - d;
    let mag = a.abs() + b.abs() + c.abs() + d.abs();
    // Forward error of the 4-term evaluation is below 4u·mag (u = 2^-53); 16u leaves margin.
    if s.abs() > 8.0 * f64::EPSILON * mag {
        Sign::of(s)
    } else {
        plane_side_exact(n, p, d)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn exact_agrees_with_filter_on_easy_cases() {
        let n = [0.3, -0.5, 0.8];
        for i in 0..200 {
            let p = [
                i as f64 * 0.37 - 30.0,
                (i * 7 % 13) as f64,
                (i % 5) as f64 - 2.0,
            ];
            let d = 0.123 * i as f64;
            let s = n[0] * p[0] + n[1] * p[1] + n[2] * p[2] - d;
            if s.abs() > 1e-9 {
                assert_eq!(plane_side_exact(n, p, d), Sign::of(s));
                assert_eq!(plane_side(n, p, d), Sign::of(s));
            }
        }
    }

    #[test]
    fn near_zero_is_exact() {
        // 0.1*1 + 0.2*1 - 0.3: real value of the f64 inputs is positive (5.55e-17).
        assert_eq!(
            plane_side_exact([0.1, 0.2, 0.0], [1.0, 1.0, 0.0], 0.3),
            Sign::Positive
        );
        // x*y - x*y exactly zero with catastrophic cancellation
        let x = 1.0 + f64::EPSILON;
        assert_eq!(plane_side([x, -x, 0.0], [x, x, 7.0], 0.0), Sign::Zero);
        // tiny perturbations around a plane through a representable point
        let n = [0.6, 0.8, 0.0];
        let p = [3.0, 4.0, 1.0];
        let d = 5.0;
        assert_eq!(plane_side(n, p, d), plane_side_exact(n, p, d));
        let up = [3.0, f64::from_bits(4.0f64.to_bits() + 1), 1.0];
        let down = [3.0, f64::from_bits(4.0f64.to_bits() - 1), 1.0];
        assert!(plane_side(n, up, d) as u8 >= plane_side(n, p, d) as u8);
        assert!(plane_side(n, down, d) as u8 <= plane_side(n, p, d) as u8);
    }

    #[test]
    fn monotone_in_offset() {
        let n = [0.48, 0.6, 0.64];
        let p = [1.1, -2.3, 7.7];
        let v = n[0] * p[0] + n[1] * p[1] + n[2] * p[2];
        let mut d = v - 1e-13;
        let mut last = Sign::Positive;
        for _ in 0..2000 {
            let s = plane_side(n, p, d);
            let rank = |s: Sign| match s {
                Sign::Positive => 2,
                Sign::Zero => 1,
                Sign::Negative => 0,
            };
            assert!(rank(s) <= rank(last));
            last = s;
            d = f64::from_bits(d.to_bits() + 1);
        }
        assert_eq!(last, Sign::Negative);
    }
}
