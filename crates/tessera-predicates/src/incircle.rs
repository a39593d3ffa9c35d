//! The exact in-circle test of four points in the plane.
//!
//! [`incircle`] is built for the inputs loops produce: evenly spaced points on
//! opposite sides of a cap form exactly co-circular trapezoids, where Shewchuk's filter fails
//! on many calls (about one in six on a square with 100k collinear boundary points, nearly all
//! of them then decided by stage B's exact expansion arithmetic). So `incircle` is:
//! 1. Shewchuk's stage-A floating-point filter, inline (the value returned when it decides);
//! 2. an integer stage: when all eight coordinates are multiples of one power of two spanning
//!    at most 120 bits (any coordinates of similar magnitude, e.g. all in `[2^-60, 1]`) and lie
//!    in `[2^-200, 2^200)`, the determinant is computed exactly in fixed-width two's
//!    complement (four and eight 64-bit limbs): a dozen 128-bit and three 256-bit products,
//!    several times cheaper than the expansion stages on these inputs;
//! 3. otherwise a port of Shewchuk's adaptive stages B, C and D with the same error bounds and
//!    the same floating-point operations in the same order (its results are bit-for-bit those
//!    of `robust::incircle`), with every buffer sized to Shewchuk's bound for its stage
//!    (`robust` zero-initialises two 1152-element buffers and about 2 KB of temporaries on every
//!    adaptive call, and swaps the big buffers by copying): stage D accumulates into two
//!    256-component buffers used alternately, and in the rare case its running sum could
//!    exceed them the call falls back to `robust::incircle` itself.
//!
//! Invariant: the sign is exact for all finite `f64` inputs whose intermediate products neither
//! overflow nor underflow (no epsilon anywhere), and the sign of [`incircle`] always equals
//! that of `robust::incircle` (the integer stage is only used where `robust` is exact too).
//! Each call is O(1): a fast floating-point filter, with exact arithmetic (fixed-width
//! integers, or expansions of at most 1152 components) only for nearly degenerate inputs.

use crate::expansion::{
    cross, estimate, fast_expansion_sum_zeroelim, scale_expansion_zeroelim, square, two_diff_tail,
    two_product, two_two_diff, two_two_sum, EPSILON,
};
use crate::Sign;
use robust::Coord;

#[inline(always)]
fn c(p: [f64; 2]) -> Coord<f64> {
    Coord { x: p[0], y: p[1] }
}

// Error bounds (Shewchuk, "Adaptive precision floating-point arithmetic and fast robust
// geometric predicates", 1997), written exactly as in `robust` so every bound is the same f64.
const RESULTERRBOUND: f64 = (3.0 + 8.0 * EPSILON) * EPSILON;
const ICCERRBOUND_A: f64 = (10.0 + 96.0 * EPSILON) * EPSILON;
const ICCERRBOUND_B: f64 = (4.0 + 48.0 * EPSILON) * EPSILON;
const ICCERRBOUND_C: f64 = (44.0 + 576.0 * EPSILON) * EPSILON * EPSILON;

// ---------------------------------------------------------------------------------------------
// In-circle.

/// Exact in-circle test: `Positive` if `d` lies strictly inside the circle through the
/// counter-clockwise triangle `a b c`, `Negative` if strictly outside, `Zero` if exactly
/// co-circular (for a clockwise `a b c` the signs swap).
///
/// The sign is always that of `robust::incircle(a, b, c, d)` (see the module documentation for
/// the stages).
///
/// ```
/// use tessera_predicates::{incircle, Sign};
/// let (a, b, c) = ([0.0, 0.0], [1.0, 0.0], [0.0, 1.0]);
/// assert_eq!(incircle(a, b, c, [0.5, 0.5]), Sign::Positive);
/// assert_eq!(incircle(a, b, c, [1.0, 1.0]), Sign::Zero); // the square's fourth corner
/// assert_eq!(incircle(a, b, c, [2.0, 2.0]), Sign::Negative);
/// ```
#[inline(always)]
pub fn incircle(a: [f64; 2], b: [f64; 2], c: [f64; 2], d: [f64; 2]) -> Sign {
    Sign::of(incircle_value(a, b, c, d))
}

/// [`incircle`]'s determinant: its sign is exact, its value an approximation.
#[inline(always)]
pub(crate) fn incircle_value(a: [f64; 2], b: [f64; 2], c: [f64; 2], d: [f64; 2]) -> f64 {
    incircle_capped::<FIN_CAP, true>(a, b, c, d)
}

/// [`incircle`] with stage D's accumulation buffers holding `CAP` components each, and the
/// integer stage on or off (tests use other capacities to exercise the fallback and the
/// worst-case bound, and turn the integer stage off to compare the port with `robust` bit
/// for bit).
#[inline(always)]
fn incircle_capped<const CAP: usize, const INT: bool>(
    a: [f64; 2],
    b: [f64; 2],
    c: [f64; 2],
    d: [f64; 2],
) -> f64 {
    // Stage A: the floating-point determinant with Shewchuk's static-relative error bound.
    let adx = a[0] - d[0];
    let bdx = b[0] - d[0];
    let cdx = c[0] - d[0];
    let ady = a[1] - d[1];
    let bdy = b[1] - d[1];
    let cdy = c[1] - d[1];

    let bdxcdy = bdx * cdy;
    let cdxbdy = cdx * bdy;
    let alift = adx * adx + ady * ady;

    let cdxady = cdx * ady;
    let adxcdy = adx * cdy;
    let blift = bdx * bdx + bdy * bdy;

    let adxbdy = adx * bdy;
    let bdxady = bdx * ady;
    let clift = cdx * cdx + cdy * cdy;

    let det = alift * (bdxcdy - cdxbdy) + blift * (cdxady - adxcdy) + clift * (adxbdy - bdxady);
    let permanent = (bdxcdy.abs() + cdxbdy.abs()) * alift
        + (cdxady.abs() + adxcdy.abs()) * blift
        + (adxbdy.abs() + bdxady.abs()) * clift;
    let errbound = ICCERRBOUND_A * permanent;
    if det > errbound || -det > errbound {
        stage(Stage::A);
        return det;
    }
    incircle_adapt::<CAP, INT>(a, b, c, d, permanent)
}

/// Where an in-circle call returned (recorded in tests only, to check the tests reach every
/// stage; a no-op otherwise).
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
enum Stage {
    A,
    Integer,
    B,
    ExactDifferences,
    C,
    D,
    Fallback,
}

#[cfg(test)]
thread_local! {
    /// Per test thread: how many calls returned at each [`Stage`].
    static STAGES: std::cell::Cell<[u32; 7]> = const { std::cell::Cell::new([0; 7]) };
}

#[cfg(test)]
fn stage(s: Stage) {
    STAGES.with(|c| {
        let mut v = c.get();
        v[s as usize] += 1;
        c.set(v);
    });
}

#[cfg(not(test))]
#[inline(always)]
fn stage(_: Stage) {}

/// One point's differences to `d` and their rounding errors: `p - d = (dx + dxt, dy + dyt)`.
#[derive(Clone, Copy)]
struct Diff {
    dx: f64,
    dy: f64,
    dxt: f64,
    dyt: f64,
}

/// The exact stages after the stage-A filter failed: the integer stage when the coordinates
/// allow it (and `INT`), otherwise Shewchuk's stages B, C and D.
#[inline(never)]
fn incircle_adapt<const CAP: usize, const INT: bool>(
    a: [f64; 2],
    b: [f64; 2],
    c: [f64; 2],
    d: [f64; 2],
    permanent: f64,
) -> f64 {
    if INT {
        if let Some(v) = incircle_integer(a, b, c, d) {
            stage(Stage::Integer);
            return v;
        }
    }
    let adx = a[0] - d[0];
    let bdx = b[0] - d[0];
    let cdx = c[0] - d[0];
    let ady = a[1] - d[1];
    let bdy = b[1] - d[1];
    let cdy = c[1] - d[1];

    // Stage B: the determinant of the rounded differences, exactly.
    let bc = cross(bdx, cdy, cdx, bdy);
    let ca = cross(cdx, ady, adx, cdy);
    let ab = cross(adx, bdy, bdx, ady);
    let mut adet = [0f64; 32];
    let alen = lift_times(&bc, adx, ady, &mut adet);
    let mut bdet = [0f64; 32];
    let blen = lift_times(&ca, bdx, bdy, &mut bdet);
    let mut cdet = [0f64; 32];
    let clen = lift_times(&ab, cdx, cdy, &mut cdet);
    let mut abdet = [0f64; 64];
    let ablen = fast_expansion_sum_zeroelim(&adet[..alen], &bdet[..blen], &mut abdet);
    let mut fin = [0f64; 96];
    let finlen = fast_expansion_sum_zeroelim(&abdet[..ablen], &cdet[..clen], &mut fin);

    let mut det = estimate(&fin[..finlen]);
    let errbound = ICCERRBOUND_B * permanent;
    if det >= errbound || -det >= errbound {
        stage(Stage::B);
        return det;
    }

    let adxtail = two_diff_tail(a[0], d[0], adx);
    let adytail = two_diff_tail(a[1], d[1], ady);
    let bdxtail = two_diff_tail(b[0], d[0], bdx);
    let bdytail = two_diff_tail(b[1], d[1], bdy);
    let cdxtail = two_diff_tail(c[0], d[0], cdx);
    let cdytail = two_diff_tail(c[1], d[1], cdy);
    if adxtail == 0.0
        && bdxtail == 0.0
        && cdxtail == 0.0
        && adytail == 0.0
        && bdytail == 0.0
        && cdytail == 0.0
    {
        // The differences were exact, so `fin` is the exact determinant.
        stage(Stage::ExactDifferences);
        return det;
    }

    // Stage C: a first-order correction for the differences' rounding errors.
    let errbound = ICCERRBOUND_C * permanent + RESULTERRBOUND * det.abs();
    det += ((adx * adx + ady * ady)
        * ((bdx * cdytail + cdy * bdxtail) - (bdy * cdxtail + cdx * bdytail))
        + 2.0 * (adx * adxtail + ady * adytail) * (bdx * cdy - bdy * cdx))
        + ((bdx * bdx + bdy * bdy)
            * ((cdx * adytail + ady * cdxtail) - (cdy * adxtail + adx * cdytail))
            + 2.0 * (bdx * bdxtail + bdy * bdytail) * (cdx * ady - cdy * adx))
        + ((cdx * cdx + cdy * cdy)
            * ((adx * bdytail + bdy * adxtail) - (ady * bdxtail + bdx * adytail))
            + 2.0 * (cdx * cdxtail + cdy * cdytail) * (adx * bdy - ady * bdx));
    if det >= errbound || -det >= errbound {
        stage(Stage::C);
        return det;
    }

    // Stage D: the exact determinant including every tail term.
    let pa = Diff {
        dx: adx,
        dy: ady,
        dxt: adxtail,
        dyt: adytail,
    };
    let pb = Diff {
        dx: bdx,
        dy: bdy,
        dxt: bdxtail,
        dyt: bdytail,
    };
    let pc = Diff {
        dx: cdx,
        dy: cdy,
        dxt: cdxtail,
        dyt: cdytail,
    };
    match stage_d::<CAP>(&fin[..finlen], [pa, pb, pc], [bc, ca, ab]) {
        Some(v) => {
            stage(Stage::D);
            v
        }
        None => {
            stage(Stage::Fallback);
            robust::incircle(self::c(a), self::c(b), self::c(c), self::c(d))
        }
    }
}

// ---------------------------------------------------------------------------------------------
// Integer stage.

/// Largest bit span (from the lowest set bit of any coordinate to the highest) that the
/// integer stage accepts: the differences then have at most 121 bits, the 2×2 determinants
/// and squared lengths at most 243 bits (four 64-bit limbs), the determinant at most 488 bits
/// (eight limbs).
const INT_MAX_SPAN: i32 = 120;
/// The integer stage is used only for coordinates in `[2^-200, 2^200)` in magnitude (or 0):
/// there every product of up to four differences or rounding errors that `robust` forms is a
/// nonzero multiple of `2^-800` or zero, so none of its operations underflows or overflows and
/// its sign is exact, hence equal to this stage's.
const INT_MIN_EXP: i32 = -200;
const INT_MAX_EXP: i32 = 200;

/// `x = ±m · 2^e` with `m` odd: `(m, e, x < 0)`, `m == 0` for zero, `None` for NaN and
/// infinities.
#[inline(always)]
fn decompose(x: f64) -> Option<(u64, i32, bool)> {
    let bits = x.to_bits();
    let field = ((bits >> 52) & 0x7ff) as i32;
    let frac = bits & ((1u64 << 52) - 1);
    let (m, e) = match field {
        0x7ff => return None,
        0 => (frac, -1074),
        _ => (frac | (1u64 << 52), field - 1075),
    };
    if m == 0 {
        return Some((0, 0, false));
    }
    let tz = m.trailing_zeros();
    Some((m >> tz, e + tz as i32, bits >> 63 != 0))
}

/// The full 256-bit product of two 128-bit magnitudes, as little-endian limbs.
#[inline(always)]
fn mul_128(a: u128, b: u128) -> [u64; 4] {
    let (a0, a1) = (a as u64 as u128, a >> 64);
    let (b0, b1) = (b as u64 as u128, b >> 64);
    let p00 = a0 * b0;
    let p01 = a0 * b1;
    let p10 = a1 * b0;
    let p11 = a1 * b1;
    let mid = (p00 >> 64) + (p01 as u64 as u128) + (p10 as u64 as u128);
    let hi = (mid >> 64) + (p01 >> 64) + (p10 >> 64) + (p11 as u64 as u128);
    [
        p00 as u64,
        mid as u64,
        hi as u64,
        ((hi >> 64) + (p11 >> 64)) as u64,
    ]
}

/// The full 512-bit product of two 256-bit magnitudes (schoolbook), little-endian limbs.
#[inline(always)]
fn mul_256(a: &[u64; 4], b: &[u64; 4]) -> [u64; 8] {
    let mut r = [0u64; 8];
    for i in 0..4 {
        let mut carry = 0u128;
        for j in 0..4 {
            let t = a[i] as u128 * b[j] as u128 + r[i + j] as u128 + carry;
            r[i + j] = t as u64;
            carry = t >> 64;
        }
        r[i + 4] = carry as u64;
    }
    r
}

/// `a + b` in N-limb two's complement (wrapping).
#[inline(always)]
fn add_limbs<const N: usize>(a: &[u64; N], b: &[u64; N]) -> [u64; N] {
    let mut r = [0u64; N];
    let mut carry = false;
    for i in 0..N {
        let (s, c1) = a[i].overflowing_add(b[i]);
        let (s, c2) = s.overflowing_add(carry as u64);
        r[i] = s;
        carry = c1 || c2;
    }
    r
}

/// `-a` in N-limb two's complement (wrapping).
#[inline(always)]
fn neg_limbs<const N: usize>(a: &[u64; N]) -> [u64; N] {
    let mut r = [0u64; N];
    let mut carry = true;
    for i in 0..N {
        let (s, c) = (!a[i]).overflowing_add(carry as u64);
        r[i] = s;
        carry = c;
    }
    r
}

/// Is the N-limb two's complement number negative?
#[inline(always)]
fn is_neg<const N: usize>(a: &[u64; N]) -> bool {
    a[N - 1] >> 63 != 0
}

/// `a · b` as 4-limb two's complement, `|a|, |b| < 2^121`.
#[inline(always)]
fn mul_signed(a: i128, b: i128) -> [u64; 4] {
    let m = mul_128(a.unsigned_abs(), b.unsigned_abs());
    if (a < 0) != (b < 0) {
        neg_limbs(&m)
    } else {
        m
    }
}

/// `2^k` for `-1022 <= k <= 1023`.
#[inline(always)]
fn pow2(k: i32) -> f64 {
    f64::from_bits(((k + 1023) as u64) << 52)
}

/// Exact in-circle determinant in fixed-width integer arithmetic, when all eight coordinates
/// are integer multiples of one power of two `2^e` spanning at most [`INT_MAX_SPAN`] bits and
/// lie in the range where `robust` is exact (see [`INT_MIN_EXP`]); `None` otherwise.
///
/// Returns a value with the exact sign of the determinant (an approximation of it, from its
/// two leading limbs), `0.0` exactly when the points are co-circular. O(1): 12 products of
/// 128-bit numbers and 3 of 256-bit numbers.
#[inline(always)]
fn incircle_integer(a: [f64; 2], b: [f64; 2], c: [f64; 2], d: [f64; 2]) -> Option<f64> {
    let coords = [a[0], a[1], b[0], b[1], c[0], c[1], d[0], d[1]];
    let mut parts = [(0u64, 0i32, false); 8];
    let (mut lo, mut hi) = (i32::MAX, i32::MIN);
    for (part, &x) in parts.iter_mut().zip(&coords) {
        *part = decompose(x)?;
        let (m, e, _) = *part;
        if m != 0 {
            lo = lo.min(e);
            hi = hi.max(e + (64 - m.leading_zeros()) as i32);
        }
    }
    if lo == i32::MAX {
        return Some(0.0); // all coordinates zero: four equal points
    }
    if lo < INT_MIN_EXP || hi > INT_MAX_EXP || hi - lo > INT_MAX_SPAN {
        return None;
    }
    // Each coordinate as an integer multiple of 2^lo: |v| < 2^INT_MAX_SPAN.
    let v = parts.map(|(m, e, neg)| {
        let v = if m == 0 { 0 } else { (m as i128) << (e - lo) };
        if neg {
            -v
        } else {
            v
        }
    });
    let (adx, ady) = (v[0] - v[6], v[1] - v[7]);
    let (bdx, bdy) = (v[2] - v[6], v[3] - v[7]);
    let (cdx, cdy) = (v[4] - v[6], v[5] - v[7]);

    // term = (dx² + dy²) · cross, as 8-limb two's complement.
    let term = |dx: i128, dy: i128, cross: [u64; 4]| -> [u64; 8] {
        let lift = add_limbs(
            &mul_128(dx.unsigned_abs(), dx.unsigned_abs()),
            &mul_128(dy.unsigned_abs(), dy.unsigned_abs()),
        );
        if is_neg(&cross) {
            neg_limbs(&mul_256(&lift, &neg_limbs(&cross)))
        } else {
            mul_256(&lift, &cross)
        }
    };
    let sub = |p: [u64; 4], q: [u64; 4]| add_limbs(&p, &neg_limbs(&q));
    let bc = sub(mul_signed(bdx, cdy), mul_signed(cdx, bdy));
    let ca = sub(mul_signed(cdx, ady), mul_signed(adx, cdy));
    let ab = sub(mul_signed(adx, bdy), mul_signed(bdx, ady));
    let det = add_limbs(
        &add_limbs(&term(adx, ady, bc), &term(bdx, bdy, ca)),
        &term(cdx, cdy, ab),
    );

    let neg = is_neg(&det);
    let mag = if neg { neg_limbs(&det) } else { det };
    let Some(top) = mag.iter().rposition(|&l| l != 0) else {
        return Some(0.0);
    };
    // |det| < 2^488 · 2^(4 lo), and 4 lo >= -800: the scale factors below are normal floats.
    let mut approx = mag[top] as f64 * pow2(64 * top as i32 + 4 * lo);
    if top > 0 {
        approx += mag[top - 1] as f64 * pow2(64 * (top as i32 - 1) + 4 * lo);
    }
    Some(if neg { -approx } else { approx })
}

/// `h = e * (dx² + dy²)` exactly, computed as `(e·dx)·dx + (e·dy)·dy` like Shewchuk;
/// `e` has at most 4 components, `h` at most 32. Returns the length of `h`.
#[inline(always)]
fn lift_times(e: &[f64; 4], dx: f64, dy: f64, h: &mut [f64; 32]) -> usize {
    let mut exx = [0f64; 16];
    let exxlen = scale2(e, dx, dx, &mut exx);
    let mut eyy = [0f64; 16];
    let eyylen = scale2(e, dy, dy, &mut eyy);
    fast_expansion_sum_zeroelim(&exx[..exxlen], &eyy[..eyylen], h)
}

/// Capacity of each of stage D's two accumulation buffers. Shewchuk's worst-case bound is
/// 1152 components; after zero elimination real sums are far shorter (a few dozen on
/// co-circular grids), and a sum that could exceed this makes the caller fall back to
/// `robust::incircle`.
const FIN_CAP: usize = 256;

/// The running exact sum of stage D, in two buffers used alternately (no copying).
struct Accumulator<const CAP: usize> {
    buf: [[f64; CAP]; 2],
    cur: usize,
    len: usize,
}

impl<const CAP: usize> Accumulator<CAP> {
    /// `self += e` exactly; `None` if the result might not fit.
    #[inline(always)]
    fn add(&mut self, e: &[f64]) -> Option<()> {
        if self.len + e.len() > CAP {
            return None;
        }
        let [b0, b1] = &mut self.buf;
        let (src, dst) = if self.cur == 0 { (b0, b1) } else { (b1, b0) };
        self.len = fast_expansion_sum_zeroelim(&src[..self.len], e, dst);
        self.cur ^= 1;
        Some(())
    }

    /// The largest component: the exact sign of the sum.
    fn top(&self) -> f64 {
        self.buf[self.cur][self.len - 1]
    }
}

/// `h = (e · s) · t` exactly, `e` with at most 4 components, `h` at most 16.
#[inline(always)]
fn scale2(e: &[f64], s: f64, t: f64, h: &mut [f64; 16]) -> usize {
    let mut tmp = [0f64; 8];
    let n = scale_expansion_zeroelim(e, s, &mut tmp);
    scale_expansion_zeroelim(&tmp[..n], t, h)
}

/// Stage D: adds to the stage-B expansion `fin` every term of the exact determinant that
/// involves a tail, in `robust`'s order, and returns the exact result's largest component
/// (`None` if the running sum might exceed `CAP` components). `p` holds points a, b, c's
/// differences; `cross[i]` is the 2×2 determinant of the two points other than `p[i]`
/// (bc, ca, ab), exact from stage B. The three points play cyclic roles `(p, q, r)`.
#[inline(never)]
fn stage_d<const CAP: usize>(fin: &[f64], p: [Diff; 3], cross: [[f64; 4]; 3]) -> Option<f64> {
    if fin.len() > CAP {
        return None;
    }
    let mut acc = Accumulator::<CAP> {
        buf: [[0f64; CAP]; 2],
        cur: 0,
        len: fin.len(),
    };
    acc.buf[0][..fin.len()].copy_from_slice(fin);

    // Squared lengths dx² + dy², exactly (used only where the tails they multiply are nonzero).
    let lift = p.map(|d| {
        let (x1, x0) = square(d.dx);
        let (y1, y0) = square(d.dy);
        two_two_sum(x1, x0, y1, y0)
    });

    let mut t8 = [0f64; 8];
    let mut t16a = [0f64; 16];
    let mut t16b = [0f64; 16];
    let mut t16c = [0f64; 16];
    let mut t32a = [0f64; 32];
    let mut t32b = [0f64; 32];
    let mut t48 = [0f64; 48];
    let mut t64 = [0f64; 64];

    // Per role and axis (x, then y): qr * pdxt and qr * pdyt, reused by the second-order terms.
    let mut t_qr = [[[0f64; 8]; 3]; 2];
    let mut t_qr_len = [[0usize; 3]; 2];

    // First-order tail terms, x then y for each role (robust's order).
    for i in 0..3 {
        let (pi, qi, ri) = (i, (i + 1) % 3, (i + 2) % 3);
        let (pp, q, r) = (p[pi], p[qi], p[ri]);
        // (tail, coordinate, then the two lifted points and the factors they take)
        let axes = [
            (pp.dxt, pp.dx, (ri, q.dy), (qi, -r.dy)),
            (pp.dyt, pp.dy, (qi, r.dx), (ri, -q.dx)),
        ];
        for (axis, (dt, dd, (lb_at, sb), (lc_at, sc))) in axes.into_iter().enumerate() {
            if dt == 0.0 {
                continue;
            }
            let tqr = &mut t_qr[axis][i];
            let n = scale_expansion_zeroelim(&cross[i], dt, tqr);
            t_qr_len[axis][i] = n;
            let la = scale_expansion_zeroelim(&tqr[..n], 2.0 * dd, &mut t16a);
            let lb = scale2(&lift[lb_at], dt, sb, &mut t16b);
            let lc = scale2(&lift[lc_at], dt, sc, &mut t16c);
            let l32 = fast_expansion_sum_zeroelim(&t16a[..la], &t16b[..lb], &mut t32a);
            let l48 = fast_expansion_sum_zeroelim(&t16c[..lc], &t32a[..l32], &mut t48);
            acc.add(&t48[..l48])?;
        }
    }

    // Second- and third-order tail terms.
    for i in 0..3 {
        let (pi, qi, ri) = (i, (i + 1) % 3, (i + 2) % 3);
        let (pp, q, r) = (p[pi], p[qi], p[ri]);
        if pp.dxt == 0.0 && pp.dyt == 0.0 {
            continue;
        }
        // qrt: the first-order tail part of the qr determinant; qrtt: the tail × tail part.
        let mut qrt = [0f64; 8];
        let qrtlen;
        let mut qrtt = [0f64; 4];
        let qrttlen;
        if q.dxt != 0.0 || q.dyt != 0.0 || r.dxt != 0.0 || r.dyt != 0.0 {
            let (ti1, ti0) = two_product(q.dxt, r.dy);
            let (tj1, tj0) = two_product(q.dx, r.dyt);
            let u = two_two_sum(ti1, ti0, tj1, tj0);
            let (ti1, ti0) = two_product(r.dxt, -q.dy);
            let (tj1, tj0) = two_product(r.dx, -q.dyt);
            let v = two_two_sum(ti1, ti0, tj1, tj0);
            qrtlen = fast_expansion_sum_zeroelim(&u, &v, &mut qrt);
            let (ti1, ti0) = two_product(q.dxt, r.dyt);
            let (tj1, tj0) = two_product(r.dxt, q.dyt);
            qrtt = two_two_diff(ti1, ti0, tj1, tj0);
            qrttlen = 4;
        } else {
            qrtlen = 1;
            qrttlen = 1;
        }

        for (dt, dd, tqr, tqrlen, is_x) in [
            (pp.dxt, pp.dx, &t_qr[0][i], t_qr_len[0][i], true),
            (pp.dyt, pp.dy, &t_qr[1][i], t_qr_len[1][i], false),
        ] {
            if dt == 0.0 {
                continue;
            }
            let la = scale_expansion_zeroelim(&tqr[..tqrlen], dt, &mut t16a);
            let mut tqrt = [0f64; 16];
            let tqrtlen = scale_expansion_zeroelim(&qrt[..qrtlen], dt, &mut tqrt);
            let l32 = scale_expansion_zeroelim(&tqrt[..tqrtlen], 2.0 * dd, &mut t32a);
            let l48 = fast_expansion_sum_zeroelim(&t16a[..la], &t32a[..l32], &mut t48);
            acc.add(&t48[..l48])?;

            if is_x {
                if q.dyt != 0.0 {
                    let n = scale_expansion_zeroelim(&lift[ri], pp.dxt, &mut t8);
                    let la = scale_expansion_zeroelim(&t8[..n], q.dyt, &mut t16a);
                    acc.add(&t16a[..la])?;
                }
                if r.dyt != 0.0 {
                    let n = scale_expansion_zeroelim(&lift[qi], -pp.dxt, &mut t8);
                    let la = scale_expansion_zeroelim(&t8[..n], r.dyt, &mut t16a);
                    acc.add(&t16a[..la])?;
                }
            }

            let l32a = scale_expansion_zeroelim(&tqrt[..tqrtlen], dt, &mut t32a);
            let mut tqrtt = [0f64; 8];
            let tqrttlen = scale_expansion_zeroelim(&qrtt[..qrttlen], dt, &mut tqrtt);
            let la = scale_expansion_zeroelim(&tqrtt[..tqrttlen], 2.0 * dd, &mut t16a);
            let lb = scale_expansion_zeroelim(&tqrtt[..tqrttlen], dt, &mut t16b);
            let l32b = fast_expansion_sum_zeroelim(&t16a[..la], &t16b[..lb], &mut t32b);
            let l64 = fast_expansion_sum_zeroelim(&t32a[..l32a], &t32b[..l32b], &mut t64);
            acc.add(&t64[..l64])?;
        }
    }
    Some(acc.top())
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn robust_incircle(a: [f64; 2], b: [f64; 2], c_: [f64; 2], d: [f64; 2]) -> f64 {
        robust::incircle(c(a), c(b), c(c_), c(d))
    }

    /// Ours against `robust` on `q` and on all its orderings that matter (the three cyclic
    /// rotations of the circle triangle, its reflection, and `d` swapped into the triangle):
    /// [`incircle_value`] and the integer stage alone (wherever it applies, even where the filter
    /// would decide) must give `robust`'s sign; the port of Shewchuk's stages (integer stage
    /// off) must give `robust`'s value bit for bit, with every buffer capacity.
    fn check(q: [[f64; 2]; 4]) {
        let [a, b, c_, d] = q;
        for (a, b, c_, d) in [
            (a, b, c_, d),
            (b, c_, a, d),
            (c_, a, b, d),
            (a, c_, b, d),
            (d, b, c_, a),
            (a, d, c_, b),
        ] {
            let theirs = robust_incircle(a, b, c_, d);
            let sign = theirs.partial_cmp(&0.0);
            let ours = incircle_value(a, b, c_, d);
            assert_eq!(
                ours.partial_cmp(&0.0),
                sign,
                "incircle_value({a:?}, {b:?}, {c_:?}, {d:?}) = {ours:e}, robust: {theirs:e}"
            );
            if let Some(v) = incircle_integer(a, b, c_, d) {
                assert_eq!(
                    v.partial_cmp(&0.0),
                    sign,
                    "integer stage({a:?}, {b:?}, {c_:?}, {d:?}) = {v:e}, robust: {theirs:e}"
                );
            }
            for (cap, ours) in [
                (FIN_CAP, incircle_capped::<FIN_CAP, false>(a, b, c_, d)),
                (16, incircle_capped::<16, false>(a, b, c_, d)),
                (1152, incircle_capped::<1152, false>(a, b, c_, d)),
            ] {
                assert!(
                    ours.to_bits() == theirs.to_bits() || (ours == 0.0 && theirs == 0.0),
                    "port({a:?}, {b:?}, {c_:?}, {d:?}) = {ours:e} (cap {cap}), \
                     robust: {theirs:e}"
                );
            }
        }
    }

    /// How many calls of this test thread returned at each stage so far.
    fn stages() -> [u32; 7] {
        STAGES.with(|c| c.get())
    }

    /// Asserts that this test thread's calls reached each of `want` at least `min` times.
    fn assert_reached(want: &[Stage], min: u32) {
        let got = stages();
        for &s in want {
            assert!(got[s as usize] >= min, "stage {s:?} reached {got:?}");
        }
    }

    /// A small deterministic xorshift generator.
    struct Rng(u64);
    impl Rng {
        fn next(&mut self) -> u64 {
            self.0 ^= self.0 << 13;
            self.0 ^= self.0 >> 7;
            self.0 ^= self.0 << 17;
            self.0
        }
        fn below(&mut self, n: u64) -> u64 {
            self.next() % n
        }
        fn unit(&mut self) -> f64 {
            (self.next() >> 11) as f64 / (1u64 << 53) as f64
        }
    }

    /// `x` moved by `k` ulps (`k` may be negative; crosses zero correctly for small `k`).
    fn ulps(x: f64, k: i64) -> f64 {
        let mut y = x;
        for _ in 0..k.unsigned_abs() {
            y = if k > 0 { next_up(y) } else { -next_up(-y) };
        }
        y
    }

    fn next_up(x: f64) -> f64 {
        if x.is_nan() || x == f64::INFINITY {
            return x;
        }
        if x == 0.0 {
            return f64::from_bits(1);
        }
        let b = x.to_bits();
        f64::from_bits(if x > 0.0 { b + 1 } else { b - 1 })
    }

    #[test]
    fn signs() {
        assert!(incircle_value([0.0, 0.0], [2.0, 0.0], [0.0, 2.0], [1.0, 1.0]) > 0.0);
        assert_eq!(
            incircle_value([0.0, 0.0], [2.0, 0.0], [2.0, 2.0], [0.0, 2.0]),
            0.0
        );
        assert!(incircle_value([0.0, 0.0], [2.0, 0.0], [0.0, 2.0], [3.0, 3.0]) < 0.0);
    }

    #[test]
    fn near_cocircular_signs_are_exact() {
        // d one ulp inside / outside the unit circle through three exact points.
        let (a, b, c_) = ([1.0, 0.0], [0.0, 1.0], [-1.0, 0.0]);
        assert_eq!(incircle_value(a, b, c_, [0.0, -1.0]), 0.0);
        assert!(incircle_value(a, b, c_, [0.0, -1.0 + f64::EPSILON / 2.0]) > 0.0);
        assert!(incircle_value(a, b, c_, [0.0, -1.0 - f64::EPSILON]) < 0.0);
        // The same far from the origin, where the differences are rounded (stage D).
        let o = [1e15 + 0.5, 3.0e15 + 0.25];
        let m = |p: [f64; 2]| [p[0] + o[0], p[1] + o[1]];
        check([m(a), m(b), m(c_), m([0.0, -1.0])]);
        check([[0.1, 0.3], [0.7, 0.3], [0.7, 0.9], [0.1, 0.9]]);
    }

    #[test]
    fn random_points_match_robust() {
        let mut r = Rng(0x9E37_79B9_7F4A_7C15);
        for _ in 0..4000 {
            let scale = [1.0, 1e-3, 1e6, 3.7][r.below(4) as usize];
            let mut q = [[0.0; 2]; 4];
            for p in &mut q {
                *p = [(r.unit() - 0.5) * scale, (r.unit() - 0.5) * scale];
            }
            check(q);
        }
        // Random points in a window a few dozen ulps wide far from the origin (still mostly
        // decided by the filter: the adversarial cases are in the tests below).
        for _ in 0..2000 {
            let mut q = [[0.0; 2]; 4];
            for p in &mut q {
                *p = [
                    ulps(1e3, r.below(64) as i64 - 32) + r.unit() * 1e-11,
                    ulps(7.0, r.below(64) as i64 - 32),
                ];
            }
            check(q);
        }
        assert_reached(&[Stage::A], 1000);
    }

    #[test]
    fn cocircular_grids_and_trapezoids_match_robust() {
        let mut r = Rng(12345);
        let scales = [1.0, 1e-300, 1e150, 0.1, 3.0, 1.0 / 3.0, 1e-20, 7e10];
        let mut n = 0;
        // Integer grid points on common circles (Pythagorean radii): exactly co-circular.
        let circle: Vec<[f64; 2]> = [
            (5, 0),
            (4, 3),
            (3, 4),
            (0, 5),
            (-3, 4),
            (-4, 3),
            (-5, 0),
            (-4, -3),
            (-3, -4),
            (0, -5),
            (3, -4),
            (4, -3),
        ]
        .iter()
        .map(|&(x, y)| [x as f64, y as f64])
        .collect();
        for &s in &scales {
            for _ in 0..150 {
                let mut q = [[0.0; 2]; 4];
                let (ox, oy) = (r.below(7) as f64 - 3.0, r.below(7) as f64 - 3.0);
                for p in &mut q {
                    let g = circle[r.below(circle.len() as u64) as usize];
                    *p = [(g[0] + ox) * s, (g[1] + oy) * s];
                }
                check(q);
                n += 1;
            }
        }
        // Isosceles trapezoids from evenly spaced points on two parallel lines, with
        // non-power-of-two steps (k * 0.1, i / m): the benchmark's loops.
        for &m in &[10u32, 3, 7, 25_000, 1000] {
            for _ in 0..300 {
                let i = r.below(m as u64) as f64;
                let j = r.below(m as u64) as f64;
                let h = [1.0, 0.1, 1.0 / 3.0][r.below(3) as usize];
                let f = |k: f64| k / m as f64;
                let g = |k: f64| k * 0.1;
                let pick: &dyn Fn(f64) -> f64 = if r.below(2) == 0 { &f } else { &g };
                let (x0, x1) = (pick(i), pick(j));
                // The mirror images about x = 0.5 (as the square's opposite sides give).
                let q = [[x0, 0.0], [x1, 0.0], [1.0 - x1, h], [1.0 - x0, h]];
                check(q);
                let q = [[x0, 0.0], [1.0, x1], [1.0 - x1, 1.0], [0.0, 1.0 - x0]];
                check(q);
                n += 2;
            }
        }
        assert!(n > 2000);
        use Stage::*;
        assert_reached(&[A, Integer, B, ExactDifferences, C, D, Fallback], 100);
    }

    #[test]
    fn perturbed_collinear_duplicate_and_mixed_magnitudes_match_robust() {
        let mut r = Rng(0xDEAD_BEEF);
        let bases: [[[f64; 2]; 4]; 5] = [
            [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]],
            [[0.1, 0.2], [0.7, 0.2], [0.7, 0.8], [0.1, 0.8]],
            [
                [1e15, 1e15],
                [1e15 + 3.0, 1e15],
                [1e15 + 3.0, 1e15 + 4.0],
                [1e15, 1e15 + 4.0],
            ],
            [[-0.3, 0.4], [0.5, 0.0], [0.3, -0.4], [-0.5, 0.0]],
            [[1e-300, 0.0], [0.0, 1e-300], [-1e-300, 0.0], [0.0, -1e-300]],
        ];
        for base in bases {
            for _ in 0..400 {
                let mut q = base;
                // One or more coordinates moved by a few ulps (the stage B/C/D boundaries).
                for _ in 0..1 + r.below(4) {
                    let (p, k) = (r.below(4) as usize, r.below(2) as usize);
                    q[p][k] = ulps(q[p][k], r.below(7) as i64 - 3);
                }
                check(q);
            }
        }
        for _ in 0..1500 {
            // Collinear triples (including d on the line) and duplicate points.
            let (x, y) = (r.unit(), r.unit());
            let (dx, dy) = (r.unit() - 0.5, r.unit() - 0.5);
            let t = [0.0, 1.0, 2.0, 0.5, -3.0, 0.1];
            let on = |k: usize| [x + t[k] * dx, y + t[k] * dy];
            let other = [r.unit(), r.unit()];
            check([on(0), on(1), on(2), other]);
            check([on(0), on(1), other, on(5)]);
            check([on(0), on(0), other, on(3)]);
            check([other, on(4), other, on(1)]);
            check([on(1), on(1), on(1), on(1)]);
        }
        for _ in 0..1500 {
            // Huge and tiny coordinates mixed in one call.
            let mag = |r: &mut Rng| {
                let e = [1e-300, 1e-150, 1e-20, 1.0, 1e20, 1e150][r.below(6) as usize];
                (r.unit() - 0.5) * e
            };
            let mut q = [[0.0; 2]; 4];
            for p in &mut q {
                *p = [mag(&mut r), mag(&mut r)];
            }
            check(q);
            // A tiny perturbation of a large co-circular configuration.
            let s = 1e150;
            let mut q = [[s, 0.0], [0.0, s], [-s, 0.0], [0.0, -s]];
            q[r.below(4) as usize][r.below(2) as usize] += mag(&mut r);
            check(q);
        }
        use Stage::*;
        assert_reached(&[A, Integer, B, ExactDifferences, C, D, Fallback], 100);
    }

    /// Points of the circle of radius 65 through 12 integer points per quadrant pair.
    const PYTHAGOREAN_65: [(i32, i32); 8] = [
        (65, 0),
        (63, 16),
        (60, 25),
        (56, 33),
        (52, 39),
        (39, 52),
        (33, 56),
        (25, 60),
    ];

    fn coord() -> impl Strategy<Value = f64> {
        prop_oneof![
            (-1000i32..1000).prop_map(|k| k as f64 * 0.1),
            (-1000i32..1000).prop_map(|k| k as f64),
            -1.0..1.0f64,
            (-1000i32..1000).prop_map(|k| 1e12 + k as f64 * 0.25),
        ]
    }

    /// Four points of one circle (exactly co-circular before scaling; scaling by a
    /// non-power of two and offsetting rounds them off it by a few ulps at most).
    fn cocircular() -> impl Strategy<Value = [[f64; 2]; 4]> {
        (
            proptest::array::uniform4((0usize..8, 0u8..4)),
            (coord(), coord()),
            prop_oneof![
                Just(1.0),
                Just(0.1),
                Just(1.0 / 3.0),
                Just(2f64.powi(-20)),
                Just(1e10)
            ],
        )
            .prop_map(|(pick, (ox, oy), s)| {
                pick.map(|(i, quadrant)| {
                    let (x, y) = PYTHAGOREAN_65[i];
                    let (x, y) = match quadrant {
                        0 => (x, y),
                        1 => (-y, x),
                        2 => (-x, -y),
                        _ => (y, -x),
                    };
                    [x as f64 * s + ox, y as f64 * s + oy]
                })
            })
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(2000))]

        #[test]
        fn prop_matches_robust(
            q in proptest::array::uniform4((coord(), coord())),
            nudge in proptest::array::uniform2(-2i64..3),
        ) {
            let mut q = q.map(|(x, y)| [x, y]);
            q[3][0] = ulps(q[3][0], nudge[0]);
            q[3][1] = ulps(q[3][1], nudge[1]);
            check(q);
        }

        #[test]
        fn prop_cocircular_matches_robust(
            q in cocircular(),
            which in 0usize..8,
            nudge in -2i64..3,
        ) {
            let mut q = q;
            q[which / 2][which % 2] = ulps(q[which / 2][which % 2], nudge);
            check(q);
        }
    }
}
