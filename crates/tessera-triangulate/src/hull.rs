//! Convex hull stages of the paper's construction.
//!
//! 1. [`initial_hull`]: the points with min(x−y), min(x+y), max(x−y), max(x+y), in
//!    counter-clockwise order, coincident or collinear ones removed (exact predicates).
//! 2. [`grow_hull`]: quickhull growth: for each hull edge the point farthest outside it is
//!    inserted, until no point lies strictly outside any edge. Points are partitioned to the
//!    edges they lie outside of, so the growth costs O(n log h) expected.
//!
//! The third stage, cutting the hull polygon into ears, lives in the topology module
//! (`Core::convex_delaunay`). In a strictly convex polygon no ear contains another hull point, so
//! the paper's emptiness test always succeeds and is not evaluated.
//!
//! Guarantee: the final hull is strictly convex and counter-clockwise, and every other point lies
//! inside it or on its boundary (exact orientation tests; if rounding in the "farthest"
//! selection ever produced a non-convex vertex, the hull is recomputed exactly by a monotone
//! chain over the hull vertices).

use crate::predicates::{orient2d, Sign};

/// Distinct extreme points in CCW order, reduced to a strictly convex polygon (1 to 4 vertices).
pub(crate) fn initial_hull(pts: &[[f64; 2]], cand: &[u32]) -> Vec<u32> {
    let first = cand[0];
    let (mut a, mut b, mut c, mut d) = (first, first, first, first);
    let key = |i: u32| {
        let p = pts[i as usize];
        (p[0] - p[1], p[0] + p[1])
    };
    let (mut amin, mut bmax, mut cmax, mut dmin) = {
        let (s, t) = key(first);
        (t, s, t, s)
    };
    // a = min(x+y) (bottom-left), b = max(x-y) (bottom-right), c = max(x+y), d = min(x-y)
    for &i in cand {
        let (s, t) = key(i);
        if t < amin {
            amin = t;
            a = i;
        }
        if s > bmax {
            bmax = s;
            b = i;
        }
        if t > cmax {
            cmax = t;
            c = i;
        }
        if s < dmin {
            dmin = s;
            d = i;
        }
    }
    let mut v: Vec<u32> = Vec::with_capacity(4);
    for i in [a, b, c, d] {
        if !v.iter().any(|&w| pts[w as usize] == pts[i as usize]) {
            v.push(i);
        }
    }
    let h = strict_hull(pts, &v);
    // Rotate so the min(x+y) point comes first when it survived (the paper's order).
    if let Some(pos) = h.iter().position(|&i| i == a) {
        let mut r = h[pos..].to_vec();
        r.extend_from_slice(&h[..pos]);
        return r;
    }
    h
}

/// Exact strictly convex hull (CCW, Andrew's monotone chain) of distinct points. Returns 1 or 2
/// points for degenerate inputs (all equal / all collinear: the two extremes).
pub(crate) fn strict_hull(pts: &[[f64; 2]], idx: &[u32]) -> Vec<u32> {
    let mut s: Vec<u32> = idx.to_vec();
    s.sort_unstable_by(|&i, &j| {
        let (p, q) = (pts[i as usize], pts[j as usize]);
        p[0].total_cmp(&q[0]).then(p[1].total_cmp(&q[1]))
    });
    s.dedup_by(|i, j| pts[*i as usize] == pts[*j as usize]);
    if s.len() < 3 {
        return s;
    }
    let mut h: Vec<u32> = Vec::with_capacity(s.len() + 1);
    for pass in 0..2 {
        let base = h.len();
        let it: Box<dyn Iterator<Item = &u32>> = if pass == 0 {
            Box::new(s.iter())
        } else {
            Box::new(s.iter().rev())
        };
        for &i in it {
            while h.len() >= base + 2 {
                let (p, q) = (h[h.len() - 2], h[h.len() - 1]);
                if orient2d(pts[p as usize], pts[q as usize], pts[i as usize]) != Sign::Positive {
                    h.pop();
                } else {
                    break;
                }
            }
            h.push(i);
        }
        h.pop();
    }
    if h.len() < 3 {
        // all collinear: the two extremes
        return vec![s[0], s[s.len() - 1]];
    }
    h
}

/// Quickhull growth from the strictly convex (or 2-point) `init`. Returns the final hull (CCW)
/// and the points not on it (inside or on its boundary).
pub(crate) fn grow_hull(pts: &[[f64; 2]], cand: &[u32], init: &[u32]) -> (Vec<u32>, Vec<u32>) {
    let m = init.len();
    let mut interior: Vec<u32> = Vec::with_capacity(cand.len());
    // bucket points by the first initial edge they lie strictly outside of
    let mut group: Vec<u8> = Vec::with_capacity(cand.len());
    let mut counts = [0usize; 5];
    let is_init = |i: u32| init.contains(&i);
    let mut rest: Vec<u32> = Vec::with_capacity(cand.len());
    for &i in cand {
        if is_init(i) {
            continue;
        }
        let p = pts[i as usize];
        let mut g = 4u8;
        for e in 0..m {
            let (u, v) = (init[e], init[(e + 1) % m]);
            if orient2d(pts[u as usize], pts[v as usize], p) == Sign::Negative {
                g = e as u8;
                break;
            }
        }
        if g == 4 {
            interior.push(i);
        } else {
            counts[g as usize] += 1;
            group.push(g);
            rest.push(i);
        }
    }
    let mut starts = [0usize; 5];
    for e in 1..5 {
        starts[e] = starts[e - 1] + counts[e - 1];
    }
    let mut buf = vec![0u32; rest.len()];
    let mut fill = starts;
    for (i, &g) in rest.iter().zip(&group) {
        buf[fill[g as usize]] = *i;
        fill[g as usize] += 1;
    }
    // explicit stack of (u, v, start, end), in-order traversal emits the hull CCW
    let mut stack: Vec<(u32, u32, usize, usize)> = Vec::new();
    for e in (0..m).rev() {
        stack.push((init[e], init[(e + 1) % m], starts[e], starts[e] + counts[e]));
    }
    let mut hull: Vec<u32> = Vec::with_capacity(m * 2);
    let mut scratch: Vec<u32> = Vec::new();
    while let Some((u, v, s, e)) = stack.pop() {
        if s == e {
            hull.push(u);
            continue;
        }
        let (pu, pv) = (pts[u as usize], pts[v as usize]);
        let (dx, dy) = (pv[0] - pu[0], pv[1] - pu[1]);
        let mut best = s;
        let mut bd = f64::INFINITY;
        for (k, &i) in buf[s..e].iter().enumerate() {
            let p = pts[i as usize];
            let cr = dx * (p[1] - pu[1]) - dy * (p[0] - pu[0]);
            if cr < bd {
                bd = cr;
                best = s + k;
            }
        }
        let f = buf[best];
        let pf = pts[f as usize];
        let mut na = s;
        scratch.clear();
        for k in s..e {
            if k == best {
                continue;
            }
            let i = buf[k];
            let p = pts[i as usize];
            if orient2d(pu, pf, p) == Sign::Negative {
                buf[na] = i;
                na += 1;
            } else if orient2d(pf, pv, p) == Sign::Negative {
                scratch.push(i);
            } else {
                interior.push(i);
            }
        }
        let nb = na + scratch.len();
        buf[na..nb].copy_from_slice(&scratch);
        stack.push((f, v, na, nb));
        stack.push((u, f, s, na));
    }
    // exactness guard
    let h = hull.len();
    if h >= 3 {
        let convex = (0..h).all(|i| {
            let (a, b, c) = (hull[(i + h - 1) % h], hull[i], hull[(i + 1) % h]);
            orient2d(pts[a as usize], pts[b as usize], pts[c as usize]) == Sign::Positive
        });
        if !convex {
            let fixed = strict_hull(pts, &hull);
            for &i in &hull {
                if !fixed.contains(&i) {
                    interior.push(i);
                }
            }
            return (fixed, interior);
        }
    }
    (hull, interior)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn square_with_inner_points() {
        let pts = [
            [0.0, 0.0],
            [1.0, 0.0],
            [1.0, 1.0],
            [0.0, 1.0],
            [0.5, 0.5],
            [0.5, 0.0],
        ];
        let cand: Vec<u32> = (0..6).collect();
        let init = initial_hull(&pts, &cand);
        assert_eq!(init, vec![0, 1, 2, 3]);
        let (h, inner) = grow_hull(&pts, &cand, &init);
        assert_eq!(h, vec![0, 1, 2, 3]);
        let mut inner = inner;
        inner.sort();
        assert_eq!(inner, vec![4, 5]);
    }

    #[test]
    fn collinear_initial() {
        let pts = [[0.0, 0.0], [1.0, 1.0], [2.0, 2.0], [3.0, 3.0]];
        let cand: Vec<u32> = (0..4).collect();
        let init = initial_hull(&pts, &cand);
        assert_eq!(init.len(), 2);
    }
}
