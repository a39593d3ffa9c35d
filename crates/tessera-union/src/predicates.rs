//! The exact predicates the union decides topology with, as `-1`, `0`, `1`: thin adapters over
//! the workspace's kernel (`tessera-predicates`), plus the exact projections the union's 2D
//! work uses.
//!
//! Every function returns the exact sign for the given `f64` coordinates.

use tessera_predicates::{orient2d, orient3d, Expansion};

/// Side of `d` relative to the plane through `a, b, c`: `1` on the side the normal
/// `(b - a) × (c - a)` points to, `-1` on the other, `0` exactly on the plane.
#[inline]
pub(crate) fn side3(a: [f64; 3], b: [f64; 3], c: [f64; 3], d: [f64; 3]) -> i8 {
    // orient3d is positive when d is *below* the plane seen with a, b, c counter-clockwise
    -orient3d(a, b, c, d).as_i8()
}

/// Orientation of the 2D triangle `a, b, c`: `1` counter-clockwise, `-1` clockwise, `0`
/// collinear.
#[inline]
pub(crate) fn orient2(a: [f64; 2], b: [f64; 2], c: [f64; 2]) -> i8 {
    orient2d(a, b, c).as_i8()
}

/// The dominant axis of a normal and the projection that keeps a triangle with that normal
/// counter-clockwise: returns `(axis, swap)`; see [`project`].
pub(crate) fn projection(n: [f64; 3]) -> (usize, bool) {
    let a = [n[0].abs(), n[1].abs(), n[2].abs()];
    let axis = if a[0] >= a[1] && a[0] >= a[2] {
        0
    } else if a[1] >= a[2] {
        1
    } else {
        2
    };
    (axis, n[axis] < 0.0)
}

/// Drops coordinate `axis` (exactly: no arithmetic), keeping the cyclic order of the other two
/// (swapped when `swap`), so a triangle whose normal points along `+axis` stays
/// counter-clockwise.
#[inline]
pub(crate) fn project(p: [f64; 3], (axis, swap): (usize, bool)) -> [f64; 2] {
    let (u, v) = match axis {
        0 => (p[1], p[2]),
        1 => (p[2], p[0]),
        _ => (p[0], p[1]),
    };
    if swap {
        [v, u]
    } else {
        [u, v]
    }
}

/// `orient2d(a, b, c)`'s exact value: `(b − a) × (c − a)`.
pub(crate) fn orient2_value(a: [f64; 2], b: [f64; 2], c: [f64; 2]) -> Expansion {
    let mut x = Expansion::diff(b[0], a[0]).mul(&Expansion::diff(c[1], a[1]));
    x.sub(&Expansion::diff(b[1], a[1]).mul(&Expansion::diff(c[0], a[0])));
    x
}

/// The exact value of `det[b − a, c − a, d − a]`.
pub(crate) fn orient3_value(a: [f64; 3], b: [f64; 3], c: [f64; 3], d: [f64; 3]) -> Expansion {
    let u: [Expansion; 3] = std::array::from_fn(|k| Expansion::diff(b[k], a[k]));
    let v: [Expansion; 3] = std::array::from_fn(|k| Expansion::diff(c[k], a[k]));
    let w: [Expansion; 3] = std::array::from_fn(|k| Expansion::diff(d[k], a[k]));
    let mut out = Expansion::default();
    for (k, uk) in u.iter().enumerate() {
        let (i, j) = ((k + 1) % 3, (k + 2) % 3);
        let mut m = v[i].mul(&w[j]);
        m.sub(&v[j].mul(&w[i]));
        out.add(&uk.mul(&m));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn side_follows_the_normal() {
        let (a, b, c) = ([0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]);
        assert_eq!(side3(a, b, c, [0.2, 0.2, 1.0]), 1);
        assert_eq!(side3(a, b, c, [0.2, 0.2, -1e-300]), -1);
        assert_eq!(side3(a, b, c, [5.0, 7.0, 0.0]), 0);
    }

    #[test]
    fn projection_keeps_counter_clockwise() {
        for n in [
            [0.0, 0.0, 1.0],
            [0.0, 0.0, -1.0],
            [1.0, 0.1, 0.0],
            [-1.0, 0.1, 0.0],
            [0.0, 2.0, 1.0],
            [0.0, -2.0, 1.0],
        ] {
            // a triangle with normal n
            let (t1, t2) = tangent(n);
            let a = [0.0; 3];
            let b = t1;
            let c = t2;
            let pr = projection(n);
            assert_eq!(
                orient2(project(a, pr), project(b, pr), project(c, pr)),
                1,
                "{n:?}"
            );
        }
    }

    fn tangent(n: [f64; 3]) -> ([f64; 3], [f64; 3]) {
        let h = if n[0].abs() < 0.5 {
            [1.0, 0.0, 0.0]
        } else {
            [0.0, 1.0, 0.0]
        };
        let t1 = cross(h, n);
        let t2 = cross(n, t1);
        (t1, t2)
    }

    fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
        [
            a[1] * b[2] - a[2] * b[1],
            a[2] * b[0] - a[0] * b[2],
            a[0] * b[1] - a[1] * b[0],
        ]
    }
}
