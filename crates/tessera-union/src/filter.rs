//! Cheap exact early-outs for the pair test: a semi-static filter on each triangle's plane,
//! computed once per triangle, decides the signs that reject almost every candidate pair.
//!
//! On a clean mesh nearly every pair whose boxes overlap shares a vertex or an edge, and
//! [`crate::intersect::intersect_pair`] rejects it from the signs of the non-shared vertices
//! against the other triangle's plane:
//!
//! - **shared edge** (`u v`, opposite vertices `a` of A and `b` of B): A ∩ B ⊆ plane(A) ∩ B. If
//!   `b` is off plane(A), B meets plane(A) only along the line `u v`, so A ∩ B is the shared
//!   edge: no crossing. Only `b` exactly on plane(A) (the pair is coplanar) can overlap (when
//!   folded flat onto each other), and that goes to the exact coplanar test.
//! - **shared vertex** `u`: B's other two vertices strictly on one side of plane(A) put all of B
//!   but `u` strictly on that side, so A ∩ B = {u}: no crossing.
//! - **no shared vertex**: all of B strictly on one side of plane(A), or all of A strictly on
//!   one side of plane(B), separates them.
//! - except: an edge of one lying in the other's plane (two signs 0, the third not) while
//!   the other straddles the first one's plane is kept — the surface may cross along that
//!   edge, which `intersect_pair` reports as `EdgeInPlane` for its neighbour to settle.
//!
//! [`rejects`] applies exactly these rules in the order `intersect_pair` does, so it
//! rejects a pair only when `intersect_pair` would return `PairOut::None`; every other pair
//! goes to the full exact test.
//!
//! **The filter** (Shewchuk's static bound for `orient3d`, with the per-triangle half
//! precomputed): for A = (a0, a1, a2) with pivot a0, `n = (a1 − a0) × (a2 − a0)` is stored
//! with its *permanent* `m` (each component's two products in absolute value, summed). For a
//! point p with `d = p − a0` (rounded), `det = d · n` and `perm = |d| · m` are exactly the
//! floating-point expression of the fast stage of Shewchuk's `orient3d(p, a1, a2, a0)`
//! (expanded along the row of p instead of the z column: the same error analysis), whose
//! error is at most `(7 + 56ε) ε · perm` (ε = 2⁻⁵³, round to nearest, no FMA contraction:
//! Rust never contracts). When `|det|` exceeds `8 ε · perm` its sign is the exact sign;
//! otherwise (and when `perm` is so small that underflow could void the bound, or anything is
//! not finite) the exact `orient3d` decides. The filter never changes an answer, only
//! how fast it is found.
//!
//! Complexity: O(1) per triangle gathered, O(1) per pair (at most six dot products, no
//! allocation).

use crate::predicates::side3;

/// ε of Shewchuk's error bounds: half an ulp of 1.0.
const EPS: f64 = f64::EPSILON / 2.0;
/// The bound's factor, rounded up from `7 + 56 ε`.
const ERR: f64 = 8.0 * EPS;
/// Below this permanent the products may have underflowed (the bound assumes they did not).
const TINY: f64 = 1e-280;

/// One triangle's plane: the normal `(a1 − a0) × (a2 − a0)` and its permanent.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Plane {
    n: [f64; 3],
    m: [f64; 3],
}

impl Plane {
    /// The plane of the triangle `p` (pivot `p[0]`).
    #[inline]
    pub(crate) fn of(p: &[[f64; 3]; 3]) -> Plane {
        let b = [p[1][0] - p[0][0], p[1][1] - p[0][1], p[1][2] - p[0][2]];
        let c = [p[2][0] - p[0][0], p[2][1] - p[0][1], p[2][2] - p[0][2]];
        let (yz, zy) = (b[1] * c[2], b[2] * c[1]);
        let (zx, xz) = (b[2] * c[0], b[0] * c[2]);
        let (xy, yx) = (b[0] * c[1], b[1] * c[0]);
        Plane {
            n: [yz - zy, zx - xz, xy - yx],
            m: [
                yz.abs() + zy.abs(),
                zx.abs() + xz.abs(),
                xy.abs() + yx.abs(),
            ],
        }
    }

    /// The sign of `q` against the plane through `o` (the triangle's first corner) when the
    /// filter can prove it: `1` on the side the normal points to, `-1` on the other; `None`
    /// when only the exact predicate can tell (including `q` on the plane).
    #[inline(always)]
    pub(crate) fn sign(&self, o: [f64; 3], q: [f64; 3]) -> Option<i8> {
        let d = [q[0] - o[0], q[1] - o[1], q[2] - o[2]];
        let det = d[0] * self.n[0] + d[1] * self.n[1] + d[2] * self.n[2];
        let perm = d[0].abs() * self.m[0] + d[1].abs() * self.m[1] + d[2].abs() * self.m[2];
        // perm is NaN or infinite when anything is: both comparisons fail then
        if !(perm > TINY && perm < f64::MAX) {
            return None;
        }
        let bound = ERR * perm;
        if det > bound {
            Some(1)
        } else if -det > bound {
            Some(-1)
        } else {
            None
        }
    }
}

/// What the early-outs read of one triangle, gathered once per grid cell so the pair tests
/// of the cell touch only this (no look-ups into the mesh per pair).
#[derive(Clone, Copy, Debug)]
pub(crate) struct Tri {
    t: [u32; 3],
    p: [[f64; 3]; 3],
    plane: Plane,
}

impl Tri {
    /// Triangle `f` of the mesh.
    #[inline]
    pub(crate) fn of(pos: &[[f64; 3]], tris: &[[u32; 3]], f: u32) -> Tri {
        let t = tris[f as usize];
        let p = [pos[t[0] as usize], pos[t[1] as usize], pos[t[2] as usize]];
        Tri {
            t,
            p,
            plane: Plane::of(&p),
        }
    }

    /// Exact side of `q` against this triangle's plane (as [`crate::predicates::side3`] of
    /// its corners), the filter first.
    #[inline(always)]
    fn side(&self, q: [f64; 3]) -> i8 {
        match self.plane.sign(self.p[0], q) {
            Some(s) => s,
            None => self.exact(q),
        }
    }

    #[cold]
    #[inline(never)]
    fn exact(&self, q: [f64; 3]) -> i8 {
        side3(self.p[0], self.p[1], self.p[2], q)
    }
}

/// True when the pair `(a, b)` surely does not cross or overlap:
/// [`crate::intersect::intersect_pair`] would return `PairOut::None` (whichever of the two is
/// first). False means "run the full exact test".
#[inline]
pub(crate) fn rejects(a: &Tri, b: &Tri) -> bool {
    let (ta, tb) = (a.t, b.t);
    let in_a = [
        ta.contains(&tb[0]),
        ta.contains(&tb[1]),
        ta.contains(&tb[2]),
    ];
    let shared = in_a.iter().filter(|&&x| x).count();
    if shared == 3 {
        return false;
    }
    let mut sb = [0i8; 3];
    for i in 0..3 {
        if !in_a[i] {
            sb[i] = a.side(b.p[i]);
            if shared == 2 {
                // the opposite vertex off A's plane: they meet along the edge only
                return sb[i] != 0;
            }
        }
    }
    if sb == [0, 0, 0] {
        return false; // coplanar: the exact test
    }
    let straddles = |s: &[i8; 3]| s.contains(&1) && s.contains(&-1);
    let edge_on = |s: &[i8; 3]| s.iter().filter(|&&x| x == 0).count() == 2;
    if !(straddles(&sb) || edge_on(&sb)) {
        return true;
    }
    let mut sa = [0i8; 3];
    for i in 0..3 {
        if !tb.contains(&ta[i]) {
            sa[i] = b.side(a.p[i]);
        }
    }
    // crossing, or an edge of one in the other's plane while the other crosses its plane
    // (intersect_pair's `EdgeInPlane`, settled with the edge's neighbour)
    let (xa, xb) = (straddles(&sa), straddles(&sb));
    let crossing = (xb && (xa || edge_on(&sa))) || (xa && edge_on(&sb));
    !crossing
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn filter_agrees_with_the_exact_sign_or_abstains() {
        let mut s = 99u64;
        let mut r = || {
            s ^= s << 13;
            s ^= s >> 7;
            s ^= s << 17;
            (s % 2_000_001) as f64 / 1_000_000.0 - 1.0
        };
        let mut decided = 0;
        for i in 0..20_000 {
            let t = [[r(), r(), r()], [r(), r(), r()], [r(), r(), r()]];
            // every fourth query is (nearly) on the plane: a combination of the corners
            let q = if i % 4 == 0 {
                let (u, v) = (r().abs(), r().abs() * 0.5);
                let mut q = [0.0; 3];
                for k in 0..3 {
                    q[k] = t[0][k] + u * (t[1][k] - t[0][k]) + v * (t[2][k] - t[0][k]);
                }
                q
            } else {
                [r(), r(), r()]
            };
            let exact = side3(t[0], t[1], t[2], q);
            if let Some(f) = Plane::of(&t).sign(t[0], q) {
                decided += 1;
                assert_eq!(f, exact, "{t:?} {q:?}");
            }
        }
        assert!(decided > 10_000, "the filter decides most signs: {decided}");
    }

    #[test]
    fn filter_abstains_on_the_plane_and_on_bad_input() {
        let t = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]];
        let p = Plane::of(&t);
        assert_eq!(p.sign(t[0], [0.3, 0.3, 0.0]), None);
        assert_eq!(p.sign(t[0], [0.3, 0.3, 1.0]), Some(1));
        assert_eq!(p.sign(t[0], [0.3, 0.3, -1e-300]), None); // underflow: exact decides
        assert_eq!(p.sign(t[0], [f64::NAN, 0.0, 1.0]), None);
        assert_eq!(p.sign(t[0], [0.0, 0.0, f64::INFINITY]), None);
        // a degenerate triangle: no plane, no decision
        let d = [[0.0, 0.0, 0.0], [1.0, 1.0, 1.0], [2.0, 2.0, 2.0]];
        assert_eq!(Plane::of(&d).sign(d[0], [5.0, 0.0, 0.0]), None);
    }
}
