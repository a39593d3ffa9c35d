//! The generalized winding number of a triangle soup at a point (Jacobson et al. 2013):
//! the sum of the signed solid angles of the triangles seen from the point, over 4π.
//!
//! For a closed, consistently oriented (PWN) mesh it is an integer away from the surface —
//! the number of times the surface winds around the point, 1 inside an outward solid, 0
//! outside, 2 where two shells overlap — and it jumps by ±1 across each sheet. For other
//! input it is fractional near the open parts, which is how the union tells *flaps*.
//!
//! Each solid angle uses the Van Oosterom–Strackee formula (`atan2`), stable for points near
//! but off a triangle's plane; a point in the plane but outside a triangle gets 0.
//! Complexity: O(n) per query; the union asks once per patch (faces not separated by an
//! intersection curve), in parallel.

use tessera_mesh::mesh::{cross, dot, norm, sub};

/// The signed solid angle of triangle `a b c` seen from `p`, over 4π.
#[inline]
pub(crate) fn triangle_winding(p: [f64; 3], a: [f64; 3], b: [f64; 3], c: [f64; 3]) -> f64 {
    let (a, b, c) = (sub(a, p), sub(b, p), sub(c, p));
    let (la, lb, lc) = (norm(a), norm(b), norm(c));
    let det = dot(a, cross(b, c));
    let den = la * lb * lc + dot(a, b) * lc + dot(b, c) * la + dot(c, a) * lb;
    if det == 0.0 && den >= 0.0 {
        return 0.0;
    }
    2.0 * det.atan2(den) / (4.0 * std::f64::consts::PI)
}

/// The winding number of `tris` at `p`, leaving out the triangles `skip` (sorted) — the
/// sheet `p` lies on, whose half contribution the caller adds per side.
pub(crate) fn winding_number(
    pos: &[[f64; 3]],
    tris: &[[u32; 3]],
    p: [f64; 3],
    skip: &[u32],
) -> f64 {
    let mut w = 0.0;
    for (i, t) in tris.iter().enumerate() {
        if !skip.is_empty() && skip.binary_search(&(i as u32)).is_ok() {
            continue;
        }
        w += triangle_winding(
            p,
            pos[t[0] as usize],
            pos[t[1] as usize],
            pos[t[2] as usize],
        );
    }
    w
}

#[cfg(test)]
mod tests {
    use super::*;
    use tessera_mesh::demo;

    #[test]
    fn cube_winds_once_inside_and_not_outside() {
        let m = demo::cube(2.0);
        let w_in = winding_number(&m.positions, &m.triangles, [0.5, -0.3, 1.5], &[]);
        let w_out = winding_number(&m.positions, &m.triangles, [3.0, 1.0, 1.5], &[]);
        assert!((w_in - 1.0).abs() < 1e-9, "{w_in}");
        assert!(w_out.abs() < 1e-9, "{w_out}");
    }
}
