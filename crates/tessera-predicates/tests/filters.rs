//! The predicates' floating-point filters at their bounds: points constructed on a plane, a
//! sphere, a cylinder and a circle (so the filter is at its least certain), nudged by a few
//! ulps, must get from the filtered predicate exactly the sign of an independent exact
//! evaluation in expansion arithmetic.

use proptest::prelude::*;
use tessera_predicates::{
    cylinder_side, cylinder_side_exact, incircle, orient2d, orient3d, plane_side, plane_side_exact,
    sphere_side, sphere_side_exact, Expansion, Sign,
};

/// `x` moved by `k` ulps (towards +∞ for k > 0).
fn nudge(x: f64, k: i32) -> f64 {
    let mut y = x;
    for _ in 0..k.unsigned_abs() {
        y = if k > 0 { next_up(y) } else { -next_up(-y) };
    }
    y
}

fn next_up(x: f64) -> f64 {
    if x == 0.0 {
        return f64::from_bits(1);
    }
    let b = x.to_bits();
    f64::from_bits(if x > 0.0 { b + 1 } else { b - 1 })
}

fn nudged3(p: [f64; 3], k: [i32; 3]) -> [f64; 3] {
    [nudge(p[0], k[0]), nudge(p[1], k[1]), nudge(p[2], k[2])]
}

/// `a·b − c·d` exactly.
fn det2(a: &Expansion, b: &Expansion, c: &Expansion, d: &Expansion) -> Expansion {
    let mut x = a.mul(b);
    x.sub(&c.mul(d));
    x
}

/// The plane oracle: `n·p − d` summed exactly.
fn plane_oracle(n: [f64; 3], p: [f64; 3], d: f64) -> Sign {
    let mut e = Expansion::default();
    for k in 0..3 {
        e.add(&Expansion::product(n[k], p[k]));
    }
    e.add_f64(-d);
    e.sign()
}

/// The in-circle determinant of the exact differences to `d`.
fn incircle_oracle(a: [f64; 2], b: [f64; 2], c: [f64; 2], d: [f64; 2]) -> Sign {
    let diff = |p: [f64; 2]| (Expansion::diff(p[0], d[0]), Expansion::diff(p[1], d[1]));
    let (ax, ay) = diff(a);
    let (bx, by) = diff(b);
    let (cx, cy) = diff(c);
    let lift = |x: &Expansion, y: &Expansion| {
        let mut l = x.mul(x);
        l.add(&y.mul(y));
        l
    };
    let mut det = lift(&ax, &ay).mul(&det2(&bx, &cy, &cx, &by));
    det.add(&lift(&bx, &by).mul(&det2(&cx, &ay, &ax, &cy)));
    det.add(&lift(&cx, &cy).mul(&det2(&ax, &by, &bx, &ay)));
    det.sign()
}

fn orient2d_oracle(a: [f64; 2], b: [f64; 2], c: [f64; 2]) -> Sign {
    let (ax, ay) = (Expansion::diff(a[0], c[0]), Expansion::diff(a[1], c[1]));
    let (bx, by) = (Expansion::diff(b[0], c[0]), Expansion::diff(b[1], c[1]));
    det2(&ax, &by, &ay, &bx).sign()
}

fn orient3d_oracle(a: [f64; 3], b: [f64; 3], c: [f64; 3], d: [f64; 3]) -> Sign {
    let e = |p: [f64; 3], k: usize| Expansion::diff(p[k], d[k]);
    let (ax, ay, az) = (e(a, 0), e(a, 1), e(a, 2));
    let (bx, by, bz) = (e(b, 0), e(b, 1), e(b, 2));
    let (cx, cy, cz) = (e(c, 0), e(c, 1), e(c, 2));
    let mut det = ax.mul(&det2(&by, &cz, &bz, &cy));
    det.sub(&ay.mul(&det2(&bx, &cz, &bz, &cx)));
    det.add(&az.mul(&det2(&bx, &cy, &by, &cx)));
    det.sign()
}

fn coord() -> impl Strategy<Value = f64> {
    prop_oneof![-200.0..200.0f64, -1e-3..1e-3f64, 1e6..1e7f64]
}

fn unit() -> impl Strategy<Value = [f64; 3]> {
    (-1.0..1.0f64, -1.0..1.0f64, -1.0..1.0f64)
        .prop_filter("not near zero", |(x, y, z)| x * x + y * y + z * z > 1e-3)
        .prop_map(|(x, y, z)| {
            let l = (x * x + y * y + z * z).sqrt();
            [x / l, y / l, z / l]
        })
}

fn ulps3() -> impl Strategy<Value = [i32; 3]> {
    [-4..=4i32, -4..=4i32, -4..=4i32]
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(2000))]

    #[test]
    fn plane_filter_matches_exact_on_the_plane(
        n in unit(), p0 in [coord(), coord(), coord()], k in ulps3()
    ) {
        let d = n[0] * p0[0] + n[1] * p0[1] + n[2] * p0[2];
        let p = nudged3(p0, k);
        let want = plane_oracle(n, p, d);
        prop_assert_eq!(plane_side(n, p, d), want);
        prop_assert_eq!(plane_side_exact(n, p, d), want);
    }

    #[test]
    fn sphere_filter_matches_exact_on_the_sphere(
        c in [coord(), coord(), coord()], dir in unit(), r in 0.01..500.0f64, k in ulps3()
    ) {
        let p0 = [c[0] + r * dir[0], c[1] + r * dir[1], c[2] + r * dir[2]];
        let p = nudged3(p0, k);
        let want = sphere_side_exact(p, c, r);
        prop_assert_eq!(sphere_side(p, c, r), want);
        // independent oracle: |p − c|² − r² from exact differences
        let mut e = Expansion::default();
        for i in 0..3 {
            let di = Expansion::diff(p[i], c[i]);
            e.add(&di.mul(&di));
        }
        e.sub(&Expansion::product(r, r));
        prop_assert_eq!(e.sign(), want);
    }

    #[test]
    fn cylinder_filter_matches_exact_on_the_cylinder(
        a in [coord(), coord(), coord()], u in unit(), w in unit(), t in -100.0..100.0f64,
        r in 0.01..300.0f64, k in ulps3()
    ) {
        // a point at distance r from the axis: a + t·u + r·(w without its u component)
        let dot = w[0] * u[0] + w[1] * u[1] + w[2] * u[2];
        let v = [w[0] - dot * u[0], w[1] - dot * u[1], w[2] - dot * u[2]];
        let l = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
        prop_assume!(l > 1e-3);
        let p0 = [
            a[0] + t * u[0] + r * v[0] / l,
            a[1] + t * u[1] + r * v[1] / l,
            a[2] + t * u[2] + r * v[2] / l,
        ];
        let p = nudged3(p0, k);
        prop_assert_eq!(cylinder_side(p, a, u, r), cylinder_side_exact(p, a, u, r));
    }

    #[test]
    fn incircle_matches_exact_on_a_circle(
        c in [coord(), coord()], r in 0.01..500.0f64,
        angles in [0.0..std::f64::consts::TAU, 0.0..std::f64::consts::TAU,
                   0.0..std::f64::consts::TAU, 0.0..std::f64::consts::TAU],
        k in [-4..=4i32, -4..=4i32]
    ) {
        let on = |t: f64| [c[0] + r * t.cos(), c[1] + r * t.sin()];
        let (a, b, cc) = (on(angles[0]), on(angles[1]), on(angles[2]));
        let d0 = on(angles[3]);
        let d = [nudge(d0[0], k[0]), nudge(d0[1], k[1])];
        prop_assert_eq!(incircle(a, b, cc, d), incircle_oracle(a, b, cc, d));
    }

    #[test]
    fn orientation_matches_exact_on_a_line_and_a_plane(
        a in [coord(), coord(), coord()], u in unit(), w in unit(),
        s in [-50.0..50.0f64, -50.0..50.0f64, -50.0..50.0f64], k in ulps3()
    ) {
        // 2D: c on the line a→b, nudged
        let a2 = [a[0], a[1]];
        let b2 = [a[0] + u[0], a[1] + u[1]];
        let c2 = [nudge(a[0] + s[0] * u[0], k[0]), nudge(a[1] + s[0] * u[1], k[1])];
        prop_assert_eq!(orient2d(a2, b2, c2), orient2d_oracle(a2, b2, c2));
        // 3D: d in the plane of a, b, c (spanned by u and w), nudged
        let b3 = [a[0] + u[0], a[1] + u[1], a[2] + u[2]];
        let c3 = [a[0] + w[0], a[1] + w[1], a[2] + w[2]];
        let d0 = [
            a[0] + s[1] * u[0] + s[2] * w[0],
            a[1] + s[1] * u[1] + s[2] * w[1],
            a[2] + s[1] * u[2] + s[2] * w[2],
        ];
        let d = nudged3(d0, k);
        prop_assert_eq!(orient3d(a, b3, c3, d), orient3d_oracle(a, b3, c3, d));
    }
}

#[test]
fn lattice_points_are_exactly_on() {
    assert_eq!(sphere_side([3.0, 4.0, 12.0], [0.0; 3], 13.0), Sign::Zero);
    assert_eq!(
        cylinder_side([3.0, 4.0, 99.0], [0.0; 3], [0.0, 0.0, 1.0], 5.0),
        Sign::Zero
    );
    assert_eq!(
        incircle([5.0, 0.0], [0.0, 5.0], [-5.0, 0.0], [3.0, -4.0]),
        Sign::Zero
    );
    assert_eq!(
        plane_side([0.0, 0.0, 1.0], [7.0, -2.0, 0.125], 0.125),
        Sign::Zero
    );
    // and one ulp off each is not
    assert_eq!(
        sphere_side([3.0, 4.0, next_up(12.0)], [0.0; 3], 13.0),
        Sign::Positive
    );
    assert_eq!(
        incircle([5.0, 0.0], [0.0, 5.0], [-5.0, 0.0], [3.0, -next_up(4.0)]),
        Sign::Negative
    );
}
