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
//! Complexity: O(1) per call; the exact path allocates a few short vectors (rare).

// the error-free sum and product of the parent module (plane_side_exact)
use super::{two_product as two_prod, two_sum, Sign};

/// A floating-point expansion: an exact sum of its terms.
#[derive(Clone, Debug, Default)]
struct Exp(Vec<f64>);

impl Exp {
    #[cfg(test)]
    fn of(x: f64) -> Exp {
        Exp(vec![x])
    }
    /// `a − b` exactly.
    fn diff(a: f64, b: f64) -> Exp {
        let (s, e) = two_sum(a, -b);
        Exp(vec![e, s])
    }
    /// Adds one double (Grow-Expansion).
    fn add_f(&mut self, b: f64) {
        let mut q = b;
        let mut out = Vec::with_capacity(self.0.len() + 1);
        for &t in &self.0 {
            let (s, e) = two_sum(q, t);
            if e != 0.0 {
                out.push(e);
            }
            q = s;
        }
        out.push(q);
        self.0 = out;
    }
    fn add(&mut self, o: &Exp) {
        for &t in &o.0 {
            self.add_f(t);
        }
    }
    fn neg(mut self) -> Exp {
        for t in &mut self.0 {
            *t = -*t;
        }
        self
    }
    /// `self · b` exactly.
    fn scale(&self, b: f64) -> Exp {
        let mut out = Exp::default();
        for &t in &self.0 {
            let (p, e) = two_prod(t, b);
            out.add_f(e);
            out.add_f(p);
        }
        out
    }
    fn mul(&self, o: &Exp) -> Exp {
        let mut out = Exp::default();
        for &t in &o.0 {
            out.add(&self.scale(t));
        }
        out
    }
    fn sign(&self) -> Sign {
        // Non-overlapping terms in increasing magnitude: the largest non-zero decides.
        for &t in self.0.iter().rev() {
            if t != 0.0 {
                return Sign::of(t);
            }
        }
        Sign::Zero
    }
}

const EPS: f64 = f64::EPSILON;

/// Exact `sign(|p − c|² − r²)`.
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
    let mut acc = Exp::default();
    for k in 0..3 {
        let e = Exp::diff(p[k], c[k]);
        acc.add(&e.mul(&e));
    }
    let (hi, lo) = two_prod(r, r);
    acc.add(&Exp(vec![lo, hi]).neg());
    acc.sign()
}

/// Exact `sign(|(p − a) × u|² − r²·|u|²)`: outside (`Positive`) or inside (`Negative`) the
/// cylinder of radius `r` around the line through `a` with direction `u` (any length).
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
        xk.add(&de[j].scale(u[i]).neg());
        acc.add(&xk.mul(&xk));
    }
    let mut uue = Exp::default();
    for uk in u {
        let (hi, lo) = two_prod(uk, uk);
        uue.add(&Exp(vec![lo, hi]));
    }
    let rr = {
        let (hi, lo) = two_prod(r, r);
        Exp(vec![lo, hi])
    };
    acc.add(&rr.mul(&uue).neg());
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

    #[test]
    fn expansion_product() {
        // (2^53 + 1)^2 = 2^106 + 2^54 + 1, every term exact
        let t53 = 2f64.powi(53);
        let a = Exp::diff(t53, -1.0);
        let b = a.mul(&a);
        let mut c = b.clone();
        c.add(&Exp::of(-(2f64.powi(106))));
        c.add(&Exp::of(-(2f64.powi(54))));
        assert_eq!(c.sign(), Sign::Positive);
        c.add(&Exp::of(-1.0));
        assert_eq!(c.sign(), Sign::Zero);
        c.add(&Exp::of(-1e-300));
        assert_eq!(c.sign(), Sign::Negative);
    }
}
