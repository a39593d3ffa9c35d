//! Small measures the cut modules share: triangle area and the chord length of a tolerance.
//! A leaf: it depends on nothing else in the crate.
//!
//! Both are plain f64 formulas (no exactness claimed: areas are reported, chord lengths bound
//! refinement, neither decides topology). Complexity: O(1).

/// Area of a 3D triangle.
///
/// ```
/// use tessera_cut::geometry::tri_area;
/// assert_eq!(tri_area([0.0, 0.0, 0.0], [2.0, 0.0, 0.0], [0.0, 3.0, 0.0]), 3.0);
/// ```
pub fn tri_area(a: [f64; 3], b: [f64; 3], c: [f64; 3]) -> f64 {
    let u = [b[0] - a[0], b[1] - a[1], b[2] - a[2]];
    let v = [c[0] - a[0], c[1] - a[1], c[2] - a[2]];
    let x = [
        u[1] * v[2] - u[2] * v[1],
        u[2] * v[0] - u[0] * v[2],
        u[0] * v[1] - u[1] * v[0],
    ];
    0.5 * (x[0] * x[0] + x[1] * x[1] + x[2] * x[2]).sqrt()
}

/// The chord length for a tolerance and a curvature: `√(8·tol/κ)`, the longest chord of a
/// curve of curvature κ that stays within `tol` of it (∞ for a flat surface).
///
/// ```
/// use tessera_cut::geometry::chord_length;
/// assert_eq!(chord_length(0.5, 1.0), 2.0);
/// assert_eq!(chord_length(0.5, 0.0), f64::INFINITY);
/// ```
pub fn chord_length(tol: f64, curvature: f64) -> f64 {
    if curvature > 0.0 {
        (8.0 * tol / curvature).sqrt()
    } else {
        f64::INFINITY
    }
}
