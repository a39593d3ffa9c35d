//! The exact predicates the union decides topology with: a small local wrapper so the kernel
//! behind them (today the `robust` crate for 3D and tessera-triangulate's `orient2d` for 2D)
//! can be swapped in one place.
//!
//! Every function returns the exact sign (`-1`, `0`, `1`) for the given `f64` coordinates.

/// Side of `d` relative to the plane through `a, b, c`: `1` on the side the normal
/// `(b - a) × (c - a)` points to, `-1` on the other, `0` exactly on the plane.
#[inline]
pub(crate) fn side3(a: [f64; 3], b: [f64; 3], c: [f64; 3], d: [f64; 3]) -> i8 {
    // robust::orient3d is positive when d is *below* the plane seen with a, b, c counter-clockwise
    sign(-robust::orient3d(co(a), co(b), co(c), co(d)))
}

/// Orientation of the 2D triangle `a, b, c`: `1` counter-clockwise, `-1` clockwise, `0`
/// collinear.
#[inline]
pub(crate) fn orient2(a: [f64; 2], b: [f64; 2], c: [f64; 2]) -> i8 {
    sign(tessera_triangulate::predicates::orient2d(a, b, c))
}

#[inline]
fn sign(x: f64) -> i8 {
    if x > 0.0 {
        1
    } else if x < 0.0 {
        -1
    } else {
        0
    }
}

#[inline]
fn co(p: [f64; 3]) -> robust::Coord3D<f64> {
    robust::Coord3D {
        x: p[0],
        y: p[1],
        z: p[2],
    }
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
