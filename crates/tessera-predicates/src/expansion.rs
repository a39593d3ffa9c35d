//! Expansion arithmetic: the one exact arithmetic every predicate of this crate falls back to.
//!
//! An *expansion* is a sequence of f64 components, non-overlapping and in increasing order of
//! magnitude, whose exact (real-number) sum is the value it represents; its sign is the sign
//! of its largest non-zero component. The error-free transformations below (Knuth's two-sum,
//! Dekker's split and product, without FMA so every tail is bit-for-bit the one `robust`
//! computes) turn a sum or product of two doubles into such an expansion with no rounding at
//! all; Shewchuk's expansion sums and scalings combine them.
//!
//! Two forms of the same arithmetic:
//! - fixed buffers with zero elimination ([`fast_expansion_sum_zeroelim`],
//!   [`scale_expansion_zeroelim`]), used by the in-circle stages, allocation-free;
//! - [`Expansion`], a growable expansion with `+`, `−`, `×` for the rare exact paths of the
//!   plane, sphere and cylinder predicates and as the tests' independent oracle.
//!
//! Invariant: for finite inputs whose products neither overflow (|x| < 2^996, where Dekker's
//! split stays finite) nor underflow, every operation is exact. Complexity: two-sum and
//! two-product are O(1); an expansion sum is O(m + n), a product of expansions O(m·n) terms.

/// `2^-53`, half an ulp of 1: the relative rounding error of one operation.
pub(crate) const EPSILON: f64 = 0.000_000_000_000_000_111_022_302_462_515_65;
/// `2^27 + 1`: Dekker's splitter for f64 (53-bit significand).
const SPLITTER: f64 = 134_217_729f64;

/// Dekker's split: `a = hi + lo` exactly, each half with at most 26 significant bits.
#[inline(always)]
pub(crate) fn split(a: f64) -> (f64, f64) {
    let c = SPLITTER * a;
    let abig = c - a;
    let hi = c - abig;
    (hi, a - hi)
}

/// `a * b = x + y` exactly with `x = fl(a * b)` (Dekker; no FMA, so the tail is the same as
/// `robust`'s even where the product underflows).
#[inline(always)]
pub(crate) fn two_product(a: f64, b: f64) -> (f64, f64) {
    let (bhi, blo) = split(b);
    two_product_presplit(a, b, bhi, blo)
}

/// [`two_product`] with `b` already split into `bhi + blo`.
#[inline(always)]
pub(crate) fn two_product_presplit(a: f64, b: f64, bhi: f64, blo: f64) -> (f64, f64) {
    let x = a * b;
    let (ahi, alo) = split(a);
    let err1 = x - ahi * bhi;
    let err2 = err1 - alo * bhi;
    let err3 = err2 - ahi * blo;
    (x, alo * blo - err3)
}

/// `a * a = x + y` exactly with `x = fl(a * a)`.
#[inline(always)]
pub(crate) fn square(a: f64) -> (f64, f64) {
    let x = a * a;
    let (hi, lo) = split(a);
    let err1 = x - hi * hi;
    let err3 = err1 - (hi + hi) * lo;
    (x, lo * lo - err3)
}

/// Knuth's two-sum: `a + b = x + y` exactly with `x = fl(a + b)`, for any `a`, `b`.
#[inline(always)]
pub(crate) fn two_sum(a: f64, b: f64) -> (f64, f64) {
    let x = a + b;
    let bvirt = x - a;
    let avirt = x - bvirt;
    let bround = b - bvirt;
    let around = a - avirt;
    (x, around + bround)
}

/// Dekker's fast two-sum: `a + b = x + y` exactly, valid when `|a| >= |b|` (or `a` is zero).
#[inline(always)]
pub(crate) fn fast_two_sum(a: f64, b: f64) -> (f64, f64) {
    let x = a + b;
    let bvirt = x - a;
    (x, b - bvirt)
}

/// The rounding error of `x = fl(a - b)`: `a - b = x + two_diff_tail(a, b, x)` exactly.
#[inline(always)]
pub(crate) fn two_diff_tail(a: f64, b: f64, x: f64) -> f64 {
    let bvirt = a - x;
    let avirt = x + bvirt;
    let bround = bvirt - b;
    let around = a - avirt;
    around + bround
}

/// `a - b = x + y` exactly with `x = fl(a - b)`.
#[inline(always)]
pub(crate) fn two_diff(a: f64, b: f64) -> (f64, f64) {
    let x = a - b;
    (x, two_diff_tail(a, b, x))
}

/// `(a1 + a0) + b` as a three-component expansion `(x2, x1, x0)`, largest first.
#[inline(always)]
pub(crate) fn two_one_sum(a1: f64, a0: f64, b: f64) -> (f64, f64, f64) {
    let (i, x0) = two_sum(a0, b);
    let (x2, x1) = two_sum(a1, i);
    (x2, x1, x0)
}

/// `(a1 + a0) - b` as a three-component expansion `(x2, x1, x0)`, largest first.
#[inline(always)]
pub(crate) fn two_one_diff(a1: f64, a0: f64, b: f64) -> (f64, f64, f64) {
    let (i, x0) = two_diff(a0, b);
    let (x2, x1) = two_sum(a1, i);
    (x2, x1, x0)
}

/// `(a1 + a0) + (b1 + b0)` as the expansion `[x0, x1, x2, x3]` (increasing order).
#[inline(always)]
pub(crate) fn two_two_sum(a1: f64, a0: f64, b1: f64, b0: f64) -> [f64; 4] {
    let (j, r0, x0) = two_one_sum(a1, a0, b0);
    let (x3, x2, x1) = two_one_sum(j, r0, b1);
    [x0, x1, x2, x3]
}

/// `(a1 + a0) - (b1 + b0)` as the expansion `[x0, x1, x2, x3]` (increasing order).
#[inline(always)]
pub(crate) fn two_two_diff(a1: f64, a0: f64, b1: f64, b0: f64) -> [f64; 4] {
    let (j, r0, x0) = two_one_diff(a1, a0, b0);
    let (x3, x2, x1) = two_one_diff(j, r0, b1);
    [x0, x1, x2, x3]
}

/// `a1 * b1 - a2 * b2` exactly, as a four-component expansion.
#[inline(always)]
pub(crate) fn cross(a1: f64, b1: f64, a2: f64, b2: f64) -> [f64; 4] {
    let (p1, p0) = two_product(a1, b1);
    let (q1, q0) = two_product(a2, b2);
    two_two_diff(p1, p0, q1, q0)
}

/// `h = e * b` exactly, zero components eliminated; returns the length of `h`
/// (at most `2 * e.len()`, at least 1). `e` must not be empty.
#[inline]
pub(crate) fn scale_expansion_zeroelim(e: &[f64], b: f64, h: &mut [f64]) -> usize {
    let (bhi, blo) = split(b);
    let (mut q, hh) = two_product_presplit(e[0], b, bhi, blo);
    let mut n = 0;
    push_nonzero(h, &mut n, hh);
    for &enow in &e[1..] {
        let (product1, product0) = two_product_presplit(enow, b, bhi, blo);
        let (sum, hh) = two_sum(q, product0);
        push_nonzero(h, &mut n, hh);
        let (new_q, hh) = fast_two_sum(product1, sum);
        q = new_q;
        push_nonzero(h, &mut n, hh);
    }
    finish(h, n, q)
}

/// Ends an expansion being built with its last (largest) component `q`: kept when non-zero,
/// or when it is all there is (an expansion has at least one component). Returns the length.
#[inline]
pub(crate) fn finish(h: &mut [f64], n: usize, q: f64) -> usize {
    if q != 0.0 || n == 0 {
        h[n] = q;
        n + 1
    } else {
        n
    }
}

/// Appends a non-zero component to an expansion being built (zero elimination).
#[inline]
pub(crate) fn push_nonzero(h: &mut [f64], n: &mut usize, x: f64) {
    if x != 0.0 {
        h[*n] = x;
        *n += 1;
    }
}

/// `h = e + f` exactly (Shewchuk's fast expansion sum), zero components eliminated; returns
/// the length of `h` (at most `e.len() + f.len()`, at least 1). Neither input may be empty.
#[inline]
pub(crate) fn fast_expansion_sum_zeroelim(e: &[f64], f: &[f64], h: &mut [f64]) -> usize {
    let (elen, flen) = (e.len(), f.len());
    // the smaller in magnitude of the next components of e and f (e's on ties), taken
    let next = |ei: &mut usize, fi: &mut usize| -> f64 {
        let (enow, fnow) = (e[*ei], f[*fi]);
        if (fnow > enow) == (fnow > -enow) {
            *ei += 1;
            enow
        } else {
            *fi += 1;
            fnow
        }
    };
    let (mut ei, mut fi) = (0, 0);
    let mut q = next(&mut ei, &mut fi);
    let mut n = 0;
    if ei < elen && fi < flen {
        let (qn, hh) = fast_two_sum(next(&mut ei, &mut fi), q);
        q = qn;
        push_nonzero(h, &mut n, hh);
        while ei < elen && fi < flen {
            let (qn, hh) = two_sum(q, next(&mut ei, &mut fi));
            q = qn;
            push_nonzero(h, &mut n, hh);
        }
    }
    for &x in e[ei..].iter().chain(&f[fi..]) {
        let (qn, hh) = two_sum(q, x);
        q = qn;
        push_nonzero(h, &mut n, hh);
    }
    finish(h, n, q)
}

/// A floating-point approximation of an expansion's value (summed smallest first, as Shewchuk).
#[inline]
pub(crate) fn estimate(e: &[f64]) -> f64 {
    let mut q = e[0];
    for &x in &e[1..] {
        q += x;
    }
    q
}

/// A growable expansion: an exact sum of its components (non-overlapping, increasing
/// magnitude, zeros dropped).
///
/// ```
/// use tessera_predicates::{Expansion, Sign};
/// // (0.1 + 0.2) − 0.3 in exact arithmetic on the stored doubles is positive (5.55e-17).
/// let mut e = Expansion::from(0.1);
/// e.add_f64(0.2);
/// e.add_f64(-0.3);
/// assert_eq!(e.sign(), Sign::Positive);
/// ```
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Expansion(Vec<f64>);

impl std::ops::Neg for Expansion {
    type Output = Expansion;
    /// `−self`, exactly.
    fn neg(mut self) -> Expansion {
        for t in &mut self.0 {
            *t = -*t;
        }
        self
    }
}

impl From<f64> for Expansion {
    fn from(x: f64) -> Self {
        Expansion(if x == 0.0 { Vec::new() } else { vec![x] })
    }
}

impl Expansion {
    /// `a − b` exactly.
    pub fn diff(a: f64, b: f64) -> Expansion {
        let (x, y) = two_diff(a, b);
        Expansion([y, x].into_iter().filter(|t| *t != 0.0).collect())
    }

    /// `a · b` exactly.
    pub fn product(a: f64, b: f64) -> Expansion {
        let (x, y) = two_product(a, b);
        Expansion([y, x].into_iter().filter(|t| *t != 0.0).collect())
    }

    /// Adds one double (Shewchuk's Grow-Expansion, zeros eliminated).
    pub fn add_f64(&mut self, b: f64) {
        let mut q = b;
        let mut out = Vec::with_capacity(self.0.len() + 1);
        for &t in &self.0 {
            let (s, e) = two_sum(q, t);
            if e != 0.0 {
                out.push(e);
            }
            q = s;
        }
        if q != 0.0 {
            out.push(q);
        }
        self.0 = out;
    }

    /// `self += o` exactly.
    pub fn add(&mut self, o: &Expansion) {
        for &t in &o.0 {
            self.add_f64(t);
        }
    }

    /// `self −= o` exactly.
    pub fn sub(&mut self, o: &Expansion) {
        for &t in &o.0 {
            self.add_f64(-t);
        }
    }

    /// `self · b` exactly.
    pub fn scale(&self, b: f64) -> Expansion {
        let mut out = Expansion::default();
        for &t in &self.0 {
            let (p, e) = two_product(t, b);
            out.add_f64(e);
            out.add_f64(p);
        }
        out
    }

    /// `self · o` exactly.
    pub fn mul(&self, o: &Expansion) -> Expansion {
        let mut out = Expansion::default();
        for &t in &o.0 {
            out.add(&self.scale(t));
        }
        out
    }

    /// The exact sign of the value.
    pub fn sign(&self) -> crate::Sign {
        // Non-overlapping components in increasing magnitude: the largest non-zero decides.
        self.0
            .iter()
            .rev()
            .find(|t| **t != 0.0)
            .map_or(crate::Sign::Zero, |t| crate::Sign::of(*t))
    }

    /// The value rounded to a double (components summed smallest first).
    pub fn approx(&self) -> f64 {
        self.0.iter().sum()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Sign;

    #[test]
    fn product_of_expansions_is_exact() {
        // (2^53 + 1)^2 = 2^106 + 2^54 + 1, every term exact
        let t53 = 2f64.powi(53);
        let a = Expansion::diff(t53, -1.0);
        let b = a.mul(&a);
        let mut c = b.clone();
        c.add_f64(-(2f64.powi(106)));
        c.add_f64(-(2f64.powi(54)));
        assert_eq!(c.sign(), Sign::Positive);
        c.add_f64(-1.0);
        assert_eq!(c.sign(), Sign::Zero);
        c.add_f64(-1e-300);
        assert_eq!(c.sign(), Sign::Negative);
    }

    #[test]
    fn two_sum_and_product_are_error_free() {
        let (x, y) = two_sum(1.0, 1e-20);
        assert_eq!((x, y), (1.0, 1e-20));
        let a = 1.0 + f64::EPSILON;
        let (p, e) = two_product(a, a);
        // a² = 1 + 2ε + ε²: the tail holds ε² exactly
        assert_eq!(p, 1.0 + 2.0 * f64::EPSILON);
        assert_eq!(e, f64::EPSILON * f64::EPSILON);
    }
}
