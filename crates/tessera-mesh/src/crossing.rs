//! Do two triangles of one surface cross? An exact test on a pair, beyond what the two share
//! by index or by position (repair's sheet copies and the written-pinch separation's vertex
//! copies share positions).
//!
//! Triangles sharing an edge cross only when they fold onto each other (coplanar, on one side
//! of the edge); triangles sharing a vertex `v` cross when the opposite edge of one meets the
//! other (closed: touching counts) — along any line through `v` that both contain, the
//! shorter of their two chords ends on an opposite edge inside the other; triangles sharing
//! nothing cross when an edge of one meets the other. A triangle with two corners at one
//! position is a segment and crosses nothing (callers skip it). Every decision is a sign of
//! the exact predicates (`orient3d`; `orient2d` in the dominant coordinate plane for coplanar
//! contacts), so the answer is exact for the `f64` input.
//!
//! Complexity: O(1) predicates per pair.

use tessera_predicates::{orient2d, orient3d};

type P = [f64; 3];

/// Whether two triangles (indices into `pos`) cross beyond what they share by index or by
/// position (see the module docs).
///
/// ```
/// use tessera_mesh::crossing::triangles_cross;
/// let pos = vec![[0.0, 0.0, 0.0], [2.0, 0.0, 0.0], [0.0, 2.0, 0.0], [0.5, 0.5, -1.0],
///                [0.5, 0.5, 1.0], [3.0, 3.0, 0.0], [0.0, 0.0, 1.0]];
/// // one pierces the other
/// assert!(triangles_cross(&pos, [0, 1, 2], [3, 4, 5]));
/// // a corner of a tetrahedron: two faces sharing an edge, apart otherwise
/// assert!(!triangles_cross(&pos, [0, 1, 2], [0, 6, 1]));
/// ```
pub fn triangles_cross(pos: &[[f64; 3]], s: [u32; 3], t: [u32; 3]) -> bool {
    let c = |v: u32| pos[v as usize];
    let ps = s.map(c);
    let pt = t.map(c);
    // shared by position, not only by index: repair's sheet copies share positions, and a
    // fill meeting itself at such a point touches there without crossing
    let common: Vec<u32> = s
        .iter()
        .copied()
        .filter(|&v| t.iter().any(|&w| w == v || c(w) == c(v)))
        .collect();
    match common.len() {
        3 => true, // the same triangle twice
        2 => {
            let (u, w) = (c(common[0]), c(common[1]));
            let x = s.iter().copied().find(|v| !common.contains(v)).map(c);
            let y = t.map(c).into_iter().find(|&p| p != u && p != w);
            let (Some(x), Some(y)) = (x, y) else {
                return false;
            };
            if orient3d(u, w, x, y).as_i8() != 0 {
                return false;
            }
            // coplanar: a fold when x and y lie on one side of the edge line
            let Some(pr) = projection(&[u, w, x]) else {
                return false;
            };
            let (u2, w2, x2, y2) = (pr(u), pr(w), pr(x), pr(y));
            orient2d(u2, w2, x2).as_i8() * orient2d(u2, w2, y2).as_i8() > 0
        }
        1 => {
            let v = c(common[0]);
            let opp = |tri: [u32; 3]| {
                let k = tri.iter().position(|&x| c(x) == v).unwrap_or(0);
                (c(tri[(k + 1) % 3]), c(tri[(k + 2) % 3]))
            };
            let (s1, s2) = opp(s);
            let (t1, t2) = opp(t);
            segment_meets(s1, s2, pt) || segment_meets(t1, t2, ps)
        }
        _ => (0..3).any(|k| {
            segment_meets(ps[k], ps[(k + 1) % 3], pt) || segment_meets(pt[k], pt[(k + 1) % 3], ps)
        }),
    }
}

/// The exact projection dropping the dominant coordinate of the triangle's normal, or `None`
/// for a degenerate triangle.
fn projection(t: &[P; 3]) -> Option<impl Fn(P) -> [f64; 2]> {
    let (a, b, c) = (t[0], t[1], t[2]);
    let u = [b[0] - a[0], b[1] - a[1], b[2] - a[2]];
    let w = [c[0] - a[0], c[1] - a[1], c[2] - a[2]];
    let n = [
        (u[1] * w[2] - u[2] * w[1]).abs(),
        (u[2] * w[0] - u[0] * w[2]).abs(),
        (u[0] * w[1] - u[1] * w[0]).abs(),
    ];
    if n == [0.0; 3] {
        return None;
    }
    let axis = if n[0] >= n[1] && n[0] >= n[2] {
        0
    } else if n[1] >= n[2] {
        1
    } else {
        2
    };
    Some(move |p: P| match axis {
        0 => [p[1], p[2]],
        1 => [p[2], p[0]],
        _ => [p[0], p[1]],
    })
}

/// Whether the closed segment `p q` meets the closed triangle `t`.
fn segment_meets(p: P, q: P, t: [P; 3]) -> bool {
    let (a, b, c) = (t[0], t[1], t[2]);
    let sp = orient3d(a, b, c, p).as_i8();
    let sq = orient3d(a, b, c, q).as_i8();
    if sp * sq > 0 {
        return false;
    }
    if sp == 0 && sq == 0 {
        let Some(pr) = projection(&t) else {
            return false;
        };
        let (a2, b2, c2, p2, q2) = (pr(a), pr(b), pr(c), pr(p), pr(q));
        return inside2(p2, [a2, b2, c2])
            || inside2(q2, [a2, b2, c2])
            || segments_meet2(p2, q2, a2, b2)
            || segments_meet2(p2, q2, b2, c2)
            || segments_meet2(p2, q2, c2, a2);
    }
    // the segment meets the plane in one point: inside the triangle when the line p q passes
    // on one side of (or through) all three edges
    let o = [
        orient3d(p, q, a, b).as_i8(),
        orient3d(p, q, b, c).as_i8(),
        orient3d(p, q, c, a).as_i8(),
    ];
    !(o.contains(&1) && o.contains(&-1))
}

/// Whether `x` lies in the closed 2D triangle `t`.
fn inside2(x: [f64; 2], t: [[f64; 2]; 3]) -> bool {
    let o = [
        orient2d(t[0], t[1], x).as_i8(),
        orient2d(t[1], t[2], x).as_i8(),
        orient2d(t[2], t[0], x).as_i8(),
    ];
    !(o.contains(&1) && o.contains(&-1))
}

/// Whether the closed 2D segments `p q` and `r s` meet.
fn segments_meet2(p: [f64; 2], q: [f64; 2], r: [f64; 2], s: [f64; 2]) -> bool {
    let o1 = orient2d(p, q, r).as_i8();
    let o2 = orient2d(p, q, s).as_i8();
    let o3 = orient2d(r, s, p).as_i8();
    let o4 = orient2d(r, s, q).as_i8();
    if o1 * o2 < 0 && o3 * o4 < 0 {
        return true;
    }
    let within = |a: [f64; 2], b: [f64; 2], x: [f64; 2]| {
        x[0] >= a[0].min(b[0])
            && x[0] <= a[0].max(b[0])
            && x[1] >= a[1].min(b[1])
            && x[1] <= a[1].max(b[1])
    };
    (o1 == 0 && within(p, q, r))
        || (o2 == 0 && within(p, q, s))
        || (o3 == 0 && within(r, s, p))
        || (o4 == 0 && within(r, s, q))
}
