//! Vector helpers on `[f64; 3]`: the one set every crate uses (no crate re-declares them).
//!
//! Plain floating-point arithmetic, no decisions: anything whose *sign* decides topology goes
//! through `tessera-predicates` instead. Each function is O(1).
//!
//! ```
//! use tessera_mesh::vec3::{cross, dot, norm, normalize, sub};
//! let n = cross([1.0, 0.0, 0.0], [0.0, 1.0, 0.0]);
//! assert_eq!(n, [0.0, 0.0, 1.0]);
//! assert_eq!(dot(sub([3.0, 4.0, 0.0], [0.0; 3]), [1.0, 0.0, 0.0]), 3.0);
//! assert_eq!(norm([3.0, 4.0, 0.0]), 5.0);
//! assert_eq!(normalize([0.0, 0.0, 2.0]), Some([0.0, 0.0, 1.0]));
//! assert_eq!(normalize([0.0; 3]), None);
//! ```

/// `a + b`.
#[inline]
pub fn add(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}

/// `a - b`.
#[inline]
pub fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

/// `a · s`.
#[inline]
pub fn scale(a: [f64; 3], s: f64) -> [f64; 3] {
    [a[0] * s, a[1] * s, a[2] * s]
}

/// Dot product.
#[inline]
pub fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// Cross product.
#[inline]
pub fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

/// Euclidean length.
#[inline]
pub fn norm(a: [f64; 3]) -> f64 {
    dot(a, a).sqrt()
}

/// `a` scaled to unit length; `None` for a zero or non-finite vector.
#[inline]
pub fn normalize(a: [f64; 3]) -> Option<[f64; 3]> {
    let l = norm(a);
    (l > 0.0 && l.is_finite()).then(|| scale(a, 1.0 / l))
}

/// `a + t · (b − a)`.
#[inline]
pub fn lerp(a: [f64; 3], b: [f64; 3], t: f64) -> [f64; 3] {
    [
        a[0] + t * (b[0] - a[0]),
        a[1] + t * (b[1] - a[1]),
        a[2] + t * (b[2] - a[2]),
    ]
}

/// An orthonormal frame `(u, v)` of the plane with unit normal `n`, right-handed with it
/// (`u × v = n`): `u` is perpendicular to `n` and to the x axis (the y axis when `n` is near
/// x). For a zero normal, `u` is the x axis.
///
/// ```
/// use tessera_mesh::vec3::{cross, dot, plane_frame};
/// let (u, v) = plane_frame([0.0, 0.0, 1.0]);
/// assert_eq!(dot(u, [0.0, 0.0, 1.0]), 0.0);
/// assert_eq!(cross(u, v), [0.0, 0.0, 1.0]);
/// ```
pub fn plane_frame(n: [f64; 3]) -> ([f64; 3], [f64; 3]) {
    let a = if n[0].abs() < 0.9 {
        [1.0, 0.0, 0.0]
    } else {
        [0.0, 1.0, 0.0]
    };
    let u = normalize(cross(a, n)).unwrap_or(a);
    (u, cross(n, u))
}
