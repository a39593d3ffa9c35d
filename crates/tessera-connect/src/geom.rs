//! Small 3D helpers: vectors, the cap frame, and the distance between a segment and a
//! triangle (for the wall check).
//!
//! [`seg_tri_distance`] is exact up to f64 rounding: the distance between two convex sets, a
//! segment and a triangle, is zero when they intersect and otherwise attained between a
//! segment endpoint and the triangle or between the segment and a triangle edge. O(1).

/// `a − b`.
pub fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}
/// `a + b`.
pub fn add(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}
/// `s·a`.
pub fn scale(a: [f64; 3], s: f64) -> [f64; 3] {
    [a[0] * s, a[1] * s, a[2] * s]
}
/// Dot product.
pub fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}
/// Cross product.
pub fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}
/// Length.
pub fn norm(a: [f64; 3]) -> f64 {
    dot(a, a).sqrt()
}

/// A right-handed frame on a plane: `e1 × e2 = n`, origin `o` on the plane.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Frame {
    /// A point of the plane (`n · o` = the plane's offset).
    pub o: [f64; 3],
    /// First in-plane axis.
    pub e1: [f64; 3],
    /// Second in-plane axis.
    pub e2: [f64; 3],
    /// Unit normal.
    pub n: [f64; 3],
}

impl Frame {
    /// The frame of the plane `n · p = d` (`n` unit). For an axis normal the in-plane axes
    /// are coordinate axes, so points built in the frame keep the plane's coordinate exactly.
    pub fn new(n: [f64; 3], d: f64) -> Frame {
        let axis =
            (0..3).find(|&k| n[k].abs() == 1.0 && n[(k + 1) % 3] == 0.0 && n[(k + 2) % 3] == 0.0);
        let (e1, e2) = match axis {
            Some(k) => {
                let mut a = [0.0; 3];
                let mut b = [0.0; 3];
                if n[k] > 0.0 {
                    a[(k + 1) % 3] = 1.0;
                    b[(k + 2) % 3] = 1.0;
                } else {
                    a[(k + 2) % 3] = 1.0;
                    b[(k + 1) % 3] = 1.0;
                }
                (a, b)
            }
            None => {
                let k = (0..3)
                    .min_by(|&i, &j| n[i].abs().total_cmp(&n[j].abs()))
                    .unwrap_or(0);
                let mut t = [0.0; 3];
                t[k] = 1.0;
                let e1 = cross(t, n);
                let e1 = scale(e1, 1.0 / norm(e1));
                (e1, cross(n, e1))
            }
        };
        Frame {
            o: scale(n, d),
            e1,
            e2,
            n,
        }
    }

    /// The frame seen from the other side: same plane, normal reversed, still right-handed
    /// (`(x, y)` here is `(x, −y)` there).
    pub fn flipped(&self) -> Frame {
        Frame {
            o: self.o,
            e1: self.e1,
            e2: scale(self.e2, -1.0),
            n: scale(self.n, -1.0),
        }
    }

    /// Chart coordinates of `p`.
    pub fn chart(&self, p: [f64; 3]) -> [f64; 2] {
        let q = sub(p, self.o);
        [dot(q, self.e1), dot(q, self.e2)]
    }

    /// The point at chart `(x, y)`, `t` along the normal.
    pub fn point(&self, xy: [f64; 2], t: f64) -> [f64; 3] {
        let mut p = add(
            add(self.o, scale(self.e1, xy[0])),
            add(scale(self.e2, xy[1]), scale(self.n, t)),
        );
        if t == 0.0 {
            // an axis plane's coordinate stays exactly the plane's
            for (k, c) in p.iter_mut().enumerate() {
                if self.e1[k] == 0.0 && self.e2[k] == 0.0 {
                    *c = self.o[k];
                }
            }
        }
        p
    }
}

fn closest_on_segment(p: [f64; 3], a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    let d = sub(b, a);
    let l2 = dot(d, d);
    let t = if l2 > 0.0 {
        (dot(sub(p, a), d) / l2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    add(a, scale(d, t))
}

/// Distance from `p` to the triangle `t`.
pub fn point_tri_distance(p: [f64; 3], t: [[f64; 3]; 3]) -> f64 {
    let n = cross(sub(t[1], t[0]), sub(t[2], t[0]));
    let l = norm(n);
    if l > 0.0 {
        let n = scale(n, 1.0 / l);
        let h = dot(sub(p, t[0]), n);
        let q = sub(p, scale(n, h));
        // inside the triangle (all edge tests on the same side as the normal)?
        let inside = (0..3).all(|i| dot(cross(sub(t[(i + 1) % 3], t[i]), sub(q, t[i])), n) >= 0.0);
        if inside {
            return h.abs();
        }
    }
    (0..3)
        .map(|i| norm(sub(p, closest_on_segment(p, t[i], t[(i + 1) % 3]))))
        .fold(f64::INFINITY, f64::min)
}

/// Distance between segments `p0 p1` and `q0 q1` (Ericson, *Real-Time Collision Detection*
/// 5.1.9).
pub fn seg_seg_distance(p0: [f64; 3], p1: [f64; 3], q0: [f64; 3], q1: [f64; 3]) -> f64 {
    let d1 = sub(p1, p0);
    let d2 = sub(q1, q0);
    let r = sub(p0, q0);
    let a = dot(d1, d1);
    let e = dot(d2, d2);
    let f = dot(d2, r);
    let (s, t);
    if a <= 0.0 && e <= 0.0 {
        return norm(r);
    }
    if a <= 0.0 {
        s = 0.0;
        t = (f / e).clamp(0.0, 1.0);
    } else {
        let c = dot(d1, r);
        if e <= 0.0 {
            t = 0.0;
            s = (-c / a).clamp(0.0, 1.0);
        } else {
            let b = dot(d1, d2);
            let den = a * e - b * b;
            let mut s0 = if den > 0.0 {
                ((b * f - c * e) / den).clamp(0.0, 1.0)
            } else {
                0.0
            };
            let mut t0 = (b * s0 + f) / e;
            if t0 < 0.0 {
                t0 = 0.0;
                s0 = (-c / a).clamp(0.0, 1.0);
            } else if t0 > 1.0 {
                t0 = 1.0;
                s0 = ((b - c) / a).clamp(0.0, 1.0);
            }
            s = s0;
            t = t0;
        }
    }
    norm(sub(add(p0, scale(d1, s)), add(q0, scale(d2, t))))
}

/// Distance between the segment `a b` and the triangle `t` (0 when they meet).
pub fn seg_tri_distance(a: [f64; 3], b: [f64; 3], t: [[f64; 3]; 3]) -> f64 {
    // crossing: the endpoints on opposite sides of the plane and the crossing point inside
    let n = cross(sub(t[1], t[0]), sub(t[2], t[0]));
    let (da, db) = (dot(sub(a, t[0]), n), dot(sub(b, t[0]), n));
    if (da <= 0.0) != (db <= 0.0) {
        let s = da / (da - db);
        let q = add(a, scale(sub(b, a), s));
        if (0..3).all(|i| dot(cross(sub(t[(i + 1) % 3], t[i]), sub(q, t[i])), n) >= 0.0) {
            return 0.0;
        }
    }
    let mut best = point_tri_distance(a, t).min(point_tri_distance(b, t));
    for i in 0..3 {
        best = best.min(seg_seg_distance(a, b, t[i], t[(i + 1) % 3]));
    }
    best
}

/// Distance between two triangles (0 when they meet): the smallest distance between an edge
/// of one and the other triangle.
pub fn tri_tri_distance(a: [[f64; 3]; 3], b: [[f64; 3]; 3]) -> f64 {
    let mut best = f64::INFINITY;
    for i in 0..3 {
        best = best.min(seg_tri_distance(a[i], a[(i + 1) % 3], b));
        best = best.min(seg_tri_distance(b[i], b[(i + 1) % 3], a));
        if best == 0.0 {
            break;
        }
    }
    best
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn distances() {
        let t = [[0.0, 0.0, 0.0], [10.0, 0.0, 0.0], [0.0, 10.0, 0.0]];
        assert_eq!(point_tri_distance([1.0, 1.0, 3.0], t), 3.0);
        assert!((point_tri_distance([-3.0, -4.0, 0.0], t) - 5.0).abs() < 1e-12);
        assert_eq!(seg_tri_distance([1.0, 1.0, -1.0], [1.0, 1.0, 1.0], t), 0.0);
        assert!((seg_tri_distance([1.0, 1.0, 2.0], [1.0, 1.0, 5.0], t) - 2.0).abs() < 1e-12);
        assert!((seg_tri_distance([-2.0, -1.0, 0.0], [-2.0, 5.0, 0.0], t) - 2.0).abs() < 1e-12);
        // parallel segment above an edge
        assert!(
            (seg_seg_distance([0.0, -1.0, 1.0], [5.0, -1.0, 1.0], t[0], t[1]) - 2f64.sqrt()).abs()
                < 1e-12
        );
    }

    #[test]
    fn frames_are_right_handed() {
        for n in [
            [0.0, 0.0, 1.0],
            [0.0, 0.0, -1.0],
            [1.0, 0.0, 0.0],
            [0.6, 0.0, 0.8],
            [0.48, 0.6, 0.64],
        ] {
            let f = Frame::new(n, 3.0);
            for g in [f, f.flipped()] {
                let c = cross(g.e1, g.e2);
                assert!(norm(sub(c, g.n)) < 1e-12);
                let p = g.point([1.5, -2.0], 0.0);
                assert!((dot(p, n) - 3.0).abs() < 1e-12);
                let q = g.chart(p);
                assert!((q[0] - 1.5).abs() < 1e-12 && (q[1] + 2.0).abs() < 1e-12);
            }
        }
    }
}
