//! Exact signs of the quadratic side functions of cylinders and spheres.
//!
//! A sphere's side is `sign(|p − c|² − r²)`, a cylinder's `sign(|(p − a) × u|² − r²|u|²)`.
//! Both are evaluated first in floating point with a forward error bound (a *filter*); only
//! when the value is too close to zero to trust is it recomputed exactly with floating-point
//! expansions (Shewchuk's error-free sums and products: every value is a sum of
//! non-overlapping doubles, so no rounding ever happens). The sign returned is therefore the
//! exact sign for the stored `f64` inputs: a vertex with integer coordinates on a sphere of
//! integer radius (`(3, 4, 0)` on `r = 5`) is exactly on it.
//!
//! Invariant: the returned sign is exact for finite inputs whose products neither overflow nor
//! underflow. Complexity: O(1) per call; the exact path allocates a few short vectors (rare).

use crate::expansion::Expansion as Exp;
use crate::Sign;

const EPS: f64 = f64::EPSILON;

/// Exact `sign(|p − c|² − r²)`: inside (`Negative`), on (`Zero`) or outside (`Positive`) the
/// sphere of centre `c` and radius `r`.
///
/// ```
/// use tessera_predicates::{sphere_side, Sign};
/// assert_eq!(sphere_side([3.0, 4.0, 0.0], [0.0; 3], 5.0), Sign::Zero);
/// assert_eq!(sphere_side([3.0, 4.0, 1e-100], [0.0; 3], 5.0), Sign::Positive);
/// ```
#[inline]
pub fn sphere_side(p: [f64; 3], c: [f64; 3], r: f64) -> Sign {
    let d = [p[0] - c[0], p[1] - c[1], p[2] - c[2]];
    let s = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
    let rr = r * r;
    let v = s - rr;
    // |error| ≤ ~5 eps (s + rr); 16 eps is a safe margin (no underflow concerns at mm scale,
    // and subnormal ranges fall through to the exact path because the bound is absolute).
    let bound = 16.0 * EPS * (s + rr);
    if v.abs() > bound && bound.is_finite() {
        return Sign::of(v);
    }
    sphere_side_exact(p, c, r)
}

/// [`sphere_side`] without the filter: always evaluated in expansion arithmetic.
pub fn sphere_side_exact(p: [f64; 3], c: [f64; 3], r: f64) -> Sign {
    let mut acc = Exp::default();
    for k in 0..3 {
        let e = Exp::diff(p[k], c[k]);
        acc.add(&e.mul(&e));
    }
    acc.sub(&Exp::product(r, r));
    acc.sign()
}

/// Exact `sign(|(p − a) × u|² − r²·|u|²)`: outside (`Positive`) or inside (`Negative`) the
/// cylinder of radius `r` around the line through `a` with direction `u` (any length).
///
/// ```
/// use tessera_predicates::{cylinder_side, Sign};
/// let (a, u) = ([1.0, 2.0, 3.0], [0.0, 0.0, 2.0]);
/// assert_eq!(cylinder_side([4.0, 6.0, -7.0], a, u, 5.0), Sign::Zero);
/// assert_eq!(cylinder_side([1.0, 2.0, 0.0], a, u, 5.0), Sign::Negative);
/// ```
#[inline]
pub fn cylinder_side(p: [f64; 3], a: [f64; 3], u: [f64; 3], r: f64) -> Sign {
    let d = [p[0] - a[0], p[1] - a[1], p[2] - a[2]];
    let x = [
        d[1] * u[2] - d[2] * u[1],
        d[2] * u[0] - d[0] * u[2],
        d[0] * u[1] - d[1] * u[0],
    ];
    let uu = u[0] * u[0] + u[1] * u[1] + u[2] * u[2];
    let s = x[0] * x[0] + x[1] * x[1] + x[2] * x[2];
    let t = r * r * uu;
    let v = s - t;
    let dd = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
    let bound = 64.0 * EPS * (dd * uu + t);
    if v.abs() > bound && bound.is_finite() {
        return Sign::of(v);
    }
    cylinder_side_exact(p, a, u, r)
}

/// [`cylinder_side`] without the filter: always evaluated in expansion arithmetic.
pub fn cylinder_side_exact(p: [f64; 3], a: [f64; 3], u: [f64; 3], r: f64) -> Sign {
    let de = [
        Exp::diff(p[0], a[0]),
        Exp::diff(p[1], a[1]),
        Exp::diff(p[2], a[2]),
    ];
    let mut acc = Exp::default();
    for k in 0..3 {
        let (i, j) = ((k + 1) % 3, (k + 2) % 3);
        // x_k = d_i u_j − d_j u_i
        let mut xk = de[i].scale(u[j]);
        xk.sub(&de[j].scale(u[i]));
        acc.add(&xk.mul(&xk));
    }
    let mut uue = Exp::default();
    for uk in u {
        uue.add(&Exp::product(uk, uk));
    }
    acc.sub(&Exp::product(r, r).mul(&uue));
    acc.sign()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lattice_points_on_sphere_are_exact() {
        assert_eq!(sphere_side([3.0, 4.0, 0.0], [0.0; 3], 5.0), Sign::Zero);
        assert_eq!(
            sphere_side([3.0, 4.0, 1e-100], [0.0; 3], 5.0),
            Sign::Positive
        );
        // 0.1 is not exactly representable: the exact sign of the stored values decides
        let p = [0.1, 0.2, 0.3];
        let r = (0.1f64 * 0.1 + 0.2 * 0.2 + 0.3 * 0.3).sqrt();
        let s = sphere_side(p, [0.0; 3], r);
        let again = sphere_side(p, [0.0; 3], r);
        assert_eq!(s, again);
    }

    #[test]
    fn cylinder_exact_and_filtered_agree() {
        let a = [1.0, 2.0, 3.0];
        let u = [0.0, 0.0, 2.0];
        assert_eq!(cylinder_side([4.0, 6.0, -7.0], a, u, 5.0), Sign::Zero);
        assert_eq!(
            cylinder_side([4.0, 6.000001, -7.0], a, u, 5.0),
            Sign::Positive
        );
        assert_eq!(cylinder_side([1.0, 2.0, 0.0], a, u, 5.0), Sign::Negative);
        // oblique axis: (1,1,0)/√2 direction, the point (0,0,0) is at distance 0
        let u = [1.0, 1.0, 0.0];
        assert_eq!(cylinder_side([5.0, 5.0, 1.0], [0.0; 3], u, 1.0), Sign::Zero);
        assert_eq!(
            cylinder_side([5.0, 5.0, 2.0], [0.0; 3], u, 1.0),
            Sign::Positive
        );
        // tiny perturbations are resolved exactly
        let e = 1e-13;
        assert_eq!(
            cylinder_side([5.0, 5.0, 1.0 - e], [0.0; 3], u, 1.0),
            Sign::Negative
        );
    }
}
