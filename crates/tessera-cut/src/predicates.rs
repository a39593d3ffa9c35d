//! Exact geometric predicates: the only place in the crate where a sign decides topology.
//!
//! - [`plane_side`]: the exact sign of `n·p − d` for f64 inputs. A fast f64 evaluation with a
//!   conservative forward error bound answers almost every call; when the value is too close to
//!   zero to trust, the expression is re-evaluated exactly with error-free transformations
//!   (TwoProduct via `f64::mul_add`, TwoSum) summed into a non-overlapping expansion, whose sign
//!   is that of its most significant non-zero component.
//! - [`orient2d`]: the exact 2D orientation (the `robust` crate, Shewchuk's adaptive predicate).
//! - [`quadric`]: the exact sides of spheres and cylinders (`|p − c|² − r²` and
//!   `|(p − a) × u|² − r²|u|²`), filtered, with an expansion-arithmetic fallback.
//!
//! Invariant: for finite inputs whose products neither overflow nor underflow, the returned
//! signs are the signs of the real-number expressions, so every decision built on them is
//! consistent (e.g. a family of parallel planes with increasing offsets classifies a point
//! monotonically). Complexity: O(1) per call; the exact path costs a few dozen flops.

#[path = "quadric.rs"]
pub mod quadric;

/// The sign of a real number.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Sign {
    /// Strictly below zero.
    Negative,
    /// Exactly zero.
    Zero,
    /// Strictly above zero.
    Positive,
}

impl Sign {
    /// The sign of an f64 (`NaN` counts as zero).
    #[inline]
    pub fn of(x: f64) -> Sign {
        if x > 0.0 {
            Sign::Positive
        } else if x < 0.0 {
            Sign::Negative
        } else {
            Sign::Zero
        }
    }
}

#[inline]
fn two_sum(a: f64, b: f64) -> (f64, f64) {
    let x = a + b;
    let bv = x - a;
    let av = x - bv;
    (x, (a - av) + (b - bv))
}

#[inline]
fn two_product(a: f64, b: f64) -> (f64, f64) {
    let x = a * b;
    (x, a.mul_add(b, -x))
}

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
/// use tessera_cut::predicates::{plane_side, Sign};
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

/// Exact sign of the 2D orientation of `a, b, c` (positive for counter-clockwise).
#[inline]
pub fn orient2d(a: [f64; 2], b: [f64; 2], c: [f64; 2]) -> Sign {
    let r = robust::orient2d(
        robust::Coord { x: a[0], y: a[1] },
        robust::Coord { x: b[0], y: b[1] },
        robust::Coord { x: c[0], y: c[1] },
    );
    Sign::of(r)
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

    #[test]
    fn orient() {
        assert_eq!(orient2d([0.0, 0.0], [1.0, 0.0], [0.0, 1.0]), Sign::Positive);
        assert_eq!(orient2d([0.0, 0.0], [1.0, 1.0], [2.0, 2.0]), Sign::Zero);
    }
}
