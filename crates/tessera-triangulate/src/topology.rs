//! The triangle-with-neighbours structure shared by every algorithm of the crate, with point
//! location (stochastic visibility walk), point insertion (split a triangle into three, or an
//! edge into two or four) and Lawson edge flips.
//!
//! Layout: flat arrays, one entry per triangle, no per-triangle allocation.
//! `tris[t]` lists the vertices counter-clockwise; `nbrs[t][k]` is the triangle across the edge
//! opposite vertex `k` (edge `tris[t][k+1] -> tris[t][k+2]`), or [`NONE`] on the hull;
//! `flags[t][k]` (only when constraints exist) marks that edge as constrained
//! ([`CONSTRAINED`]) and whether crossing it toggles the inside/outside parity ([`TOGGLE`]).
//!
//! Invariants kept by every operation: all triangles strictly counter-clockwise (exact
//! `orient2d > 0`), neighbour links symmetric, the union of triangles unchanged except by
//! insertion inside it. Constrained edges are never flipped.
//!
//! Complexity: a flip or a split is O(1); a walk is O(length of the walk), O(1) expected with
//! spatially coherent insertion order.

use crate::error::{Result, TriangulateError};
use crate::predicates::{incircle, orient2d, Sign};

/// "No triangle" (hull side) marker in neighbour arrays.
pub const NONE: u32 = u32::MAX;
/// Edge flag: the edge is a constraint.
pub const CONSTRAINED: u8 = 1;
/// Edge flag: crossing the edge toggles inside/outside parity (odd multiplicity).
pub const TOGGLE: u8 = 2;

#[inline(always)]
pub(crate) fn nxt(k: usize) -> usize {
    if k == 2 {
        0
    } else {
        k + 1
    }
}
#[inline(always)]
pub(crate) fn prv(k: usize) -> usize {
    if k == 0 {
        2
    } else {
        k - 1
    }
}

/// Result of locating a point.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Loc {
    /// Strictly inside triangle.
    Inside(u32),
    /// On the open edge opposite vertex `k` of the triangle.
    OnEdge(u32, usize),
    /// Coincides with this vertex.
    OnVertex(u32),
}

/// A triangulation under construction.
#[derive(Debug, Clone, Default)]
pub(crate) struct Core {
    pub pts: Vec<[f64; 2]>,
    pub tris: Vec<[u32; 3]>,
    pub nbrs: Vec<[u32; 3]>,
    /// Empty unless constraints are present.
    pub flags: Vec<[u8; 3]>,
    pub last: u32,
    /// While building the hull polygon's triangulation: the triangle owning the hull edge that
    /// starts at each vertex (empty otherwise).
    hull_owner: Vec<u32>,
    stack: Vec<(u32, u8)>,
    rng: u64,
}

impl Core {
    pub fn new(pts: Vec<[f64; 2]>) -> Self {
        Core {
            pts,
            rng: 0x9E37_79B9_7F4A_7C15,
            ..Default::default()
        }
    }

    #[inline(always)]
    pub fn p(&self, v: u32) -> [f64; 2] {
        self.pts[v as usize]
    }

    #[inline(always)]
    fn rand3(&mut self) -> usize {
        self.rng ^= self.rng << 13;
        self.rng ^= self.rng >> 7;
        self.rng ^= self.rng << 17;
        (self.rng % 3) as usize
    }

    /// Replaces, in triangle `o`'s neighbours, `old` by `new` (no-op for the hull).
    #[inline(always)]
    pub fn relink(&mut self, o: u32, old: u32, new: u32) {
        if o == NONE {
            return;
        }
        let n = &mut self.nbrs[o as usize];
        if n[0] == old {
            n[0] = new;
        } else if n[1] == old {
            n[1] = new;
        } else if n[2] == old {
            n[2] = new;
        }
    }

    /// Index `j` in triangle `n` with `nbrs[n][j] == t`.
    #[inline(always)]
    pub fn back_index(&self, n: u32, t: u32) -> usize {
        let a = self.nbrs[n as usize];
        if a[0] == t {
            0
        } else if a[1] == t {
            1
        } else {
            2
        }
    }

    /// Locates `p` by a stochastic visibility walk from `self.last` (terminates in any
    /// triangulation with probability 1; falls back to a full scan after a long walk).
    pub fn locate(&mut self, p: [f64; 2]) -> Result<Loc> {
        let mut t = self.last;
        if t as usize >= self.tris.len() {
            t = 0;
        }
        let mut from = NONE;
        let limit = self.tris.len() * 4 + 64;
        let mut steps = 0usize;
        'walk: loop {
            steps += 1;
            if steps > limit {
                return self.locate_scan(p);
            }
            let v = self.tris[t as usize];
            let n = self.nbrs[t as usize];
            let r = self.rand3();
            let mut zeros = [0usize; 3];
            let mut nz = 0;
            for i in 0..3 {
                let k = (r + i) % 3;
                if from != NONE && n[k] == from {
                    continue;
                }
                let o = orient2d(self.p(v[nxt(k)]), self.p(v[prv(k)]), p);
                if o == Sign::Negative {
                    if n[k] == NONE {
                        return Err(TriangulateError::Internal(
                            "point location left the triangulated domain",
                        ));
                    }
                    from = t;
                    t = n[k];
                    continue 'walk;
                }
                if o == Sign::Zero {
                    zeros[nz] = k;
                    nz += 1;
                }
            }
            self.last = t;
            return Ok(match nz {
                0 => Loc::Inside(t),
                1 => Loc::OnEdge(t, zeros[0]),
                _ => Loc::OnVertex(v[3 - zeros[0] - zeros[1]]),
            });
        }
    }

    fn locate_scan(&mut self, p: [f64; 2]) -> Result<Loc> {
        for t in 0..self.tris.len() {
            let v = self.tris[t];
            let mut zeros = [0usize; 3];
            let mut nz = 0;
            let mut inside = true;
            for k in 0..3 {
                let o = orient2d(self.p(v[nxt(k)]), self.p(v[prv(k)]), p);
                if o == Sign::Negative {
                    inside = false;
                    break;
                }
                if o == Sign::Zero {
                    zeros[nz] = k;
                    nz += 1;
                }
            }
            if inside {
                self.last = t as u32;
                return Ok(match nz {
                    0 => Loc::Inside(t as u32),
                    1 => Loc::OnEdge(t as u32, zeros[0]),
                    _ => Loc::OnVertex(v[3 - zeros[0] - zeros[1]]),
                });
            }
        }
        Err(TriangulateError::Internal(
            "point outside the triangulated domain",
        ))
    }

    /// Inserts vertex `v` (already in `pts`) and restores the (constrained) Delaunay property.
    /// Returns `Some(w)` without inserting if `v` coincides with vertex `w`.
    pub fn insert(&mut self, v: u32) -> Result<Option<u32>> {
        let p = self.p(v);
        match self.locate(p)? {
            Loc::OnVertex(w) => return Ok(Some(w)),
            Loc::Inside(t) => self.split_triangle(t, v),
            Loc::OnEdge(t, k) => self.split_edge(t, k, v),
        }
        self.legalize();
        Ok(None)
    }

    /// Inserts vertex `v` at an already computed location (not `OnVertex`, and not on a
    /// constrained edge) and restores the constrained Delaunay property.
    pub fn insert_at(&mut self, v: u32, loc: Loc) {
        match loc {
            Loc::OnVertex(_) => return,
            Loc::Inside(t) => self.split_triangle(t, v),
            Loc::OnEdge(t, k) => self.split_edge(t, k, v),
        }
        self.legalize();
    }

    fn split_triangle(&mut self, t: u32, p: u32) {
        let ti = t as usize;
        let [a, b, c] = self.tris[ti];
        let [n0, n1, n2] = self.nbrs[ti];
        let t1 = self.tris.len() as u32;
        let t2 = t1 + 1;
        self.tris[ti] = [a, b, p];
        self.nbrs[ti] = [t1, t2, n2];
        self.tris.push([b, c, p]);
        self.nbrs.push([t2, t, n0]);
        self.tris.push([c, a, p]);
        self.nbrs.push([t, t1, n1]);
        if !self.flags.is_empty() {
            let f = self.flags[ti];
            self.flags[ti] = [0, 0, f[2]];
            self.flags.push([0, 0, f[0]]);
            self.flags.push([0, 0, f[1]]);
        }
        self.relink(n0, t, t1);
        self.relink(n1, t, t2);
        self.last = t;
        self.stack.push((t, 2));
        self.stack.push((t1, 2));
        self.stack.push((t2, 2));
    }

    fn split_edge(&mut self, t: u32, k: usize, p: u32) {
        let ti = t as usize;
        let tv = self.tris[ti];
        let tn = self.nbrs[ti];
        let (a, b, c) = (tv[k], tv[nxt(k)], tv[prv(k)]);
        let (ta, tb) = (tn[nxt(k)], tn[prv(k)]);
        let n = tn[k];
        let hasf = !self.flags.is_empty();
        let tf = if hasf { self.flags[ti] } else { [0; 3] };
        let fbc = tf[k];
        let t1 = self.tris.len() as u32;
        if n == NONE {
            self.tris[ti] = [a, b, p];
            self.nbrs[ti] = [NONE, t1, tb];
            self.tris.push([a, p, c]);
            self.nbrs.push([NONE, ta, t]);
            if hasf {
                self.flags[ti] = [fbc, 0, tf[prv(k)]];
                self.flags.push([fbc, tf[nxt(k)], 0]);
            }
            self.relink(ta, t, t1);
            self.last = t;
            self.stack.push((t, 2));
            self.stack.push((t1, 1));
            return;
        }
        let ni = n as usize;
        let j = self.back_index(n, t);
        let nv = self.tris[ni];
        let nn = self.nbrs[ni];
        let d = nv[j];
        let (nc, nb) = (nn[nxt(j)], nn[prv(j)]);
        let nf = if hasf { self.flags[ni] } else { [0; 3] };
        let n1 = t1 + 1;
        self.tris[ti] = [a, b, p];
        self.nbrs[ti] = [n1, t1, tb];
        self.tris.push([a, p, c]);
        self.nbrs.push([n, ta, t]);
        self.tris[ni] = [d, c, p];
        self.nbrs[ni] = [t1, n1, nb];
        self.tris.push([d, p, b]);
        self.nbrs.push([t, nc, n]);
        if hasf {
            self.flags[ti] = [fbc, 0, tf[prv(k)]];
            self.flags.push([fbc, tf[nxt(k)], 0]);
            self.flags[ni] = [fbc, 0, nf[prv(j)]];
            self.flags.push([fbc, nf[nxt(j)], 0]);
        }
        self.relink(ta, t, t1);
        self.relink(nc, n, n1);
        self.last = t;
        self.stack.push((t, 2));
        self.stack.push((t1, 1));
        self.stack.push((n, 2));
        self.stack.push((n1, 1));
    }

    /// Flips the edge opposite vertex `k` of `t` (neighbour `n`, back index `j`).
    /// Afterwards `tris[t] = [p, x, d]` and `tris[n] = [p, d, y]` with `p` the old `tris[t][k]`.
    fn flip(&mut self, t: u32, k: usize, n: u32, j: usize) {
        let (ti, ni) = (t as usize, n as usize);
        let tv = self.tris[ti];
        let tn = self.nbrs[ti];
        let nv = self.tris[ni];
        let nn = self.nbrs[ni];
        let (p, x, y) = (tv[k], tv[nxt(k)], tv[prv(k)]);
        let d = nv[j];
        let (ea, eb) = (tn[nxt(k)], tn[prv(k)]);
        let (ec, ed) = (nn[nxt(j)], nn[prv(j)]);
        self.tris[ti] = [p, x, d];
        self.nbrs[ti] = [ec, n, eb];
        self.tris[ni] = [p, d, y];
        self.nbrs[ni] = [ed, ea, t];
        if !self.flags.is_empty() {
            let tf = self.flags[ti];
            let nf = self.flags[ni];
            self.flags[ti] = [nf[nxt(j)], 0, tf[prv(k)]];
            self.flags[ni] = [nf[prv(j)], tf[nxt(k)], 0];
        }
        self.relink(ec, n, t);
        self.relink(ea, t, n);
        if !self.hull_owner.is_empty() {
            if ec == NONE {
                self.hull_owner[x as usize] = t;
            }
            if eb == NONE {
                self.hull_owner[p as usize] = t;
            }
            if ed == NONE {
                self.hull_owner[d as usize] = n;
            }
            if ea == NONE {
                self.hull_owner[y as usize] = n;
            }
        }
    }

    /// Is the edge opposite `k` of `t` locally Delaunay (or constrained / hull)? If not, returns
    /// the neighbour and its back index.
    #[inline(always)]
    fn illegal(&self, t: u32, k: usize) -> Option<(u32, usize)> {
        let n = self.nbrs[t as usize][k];
        if n == NONE {
            return None;
        }
        if !self.flags.is_empty() && self.flags[t as usize][k] != 0 {
            return None;
        }
        let j = self.back_index(n, t);
        let v = self.tris[t as usize];
        let d = self.tris[n as usize][j];
        if incircle(self.p(v[0]), self.p(v[1]), self.p(v[2]), self.p(d)) == Sign::Positive {
            Some((n, j))
        } else {
            None
        }
    }

    /// Lawson flips from the pending stack (edges opposite a freshly inserted point).
    fn legalize(&mut self) {
        while let Some((t, k)) = self.stack.pop() {
            if let Some((n, j)) = self.illegal(t, k as usize) {
                self.flip(t, k as usize, n, j);
                self.stack.push((t, 0));
                self.stack.push((n, 0));
            }
        }
    }

    /// Delaunay triangulation of the strictly convex CCW polygon `hull` (Chew's randomized
    /// algorithm): ears are cut in a random order, then re-attached in reverse order, each
    /// followed by Lawson flips. Returns the ears in cutting order (plus the last triangle):
    /// the preliminary triangles. O(h) expected. `self.tris` must be empty.
    pub fn convex_delaunay(&mut self, hull: &[u32]) -> Vec<[u32; 3]> {
        let h = hull.len();
        let mut prev: Vec<usize> = (0..h).map(|i| (i + h - 1) % h).collect();
        let mut next: Vec<usize> = (0..h).map(|i| (i + 1) % h).collect();
        let mut order: Vec<usize> = (0..h).collect();
        let mut s: u64 = 0x853C_49E6_748F_EA9B;
        for i in (1..h).rev() {
            s ^= s << 13;
            s ^= s >> 7;
            s ^= s << 17;
            order.swap(i, (s % (i as u64 + 1)) as usize);
        }
        let mut removed: Vec<(usize, usize, usize)> = Vec::with_capacity(h.saturating_sub(3));
        let mut ears = Vec::with_capacity(h.saturating_sub(2));
        for &v in order.iter().take(h.saturating_sub(3)) {
            let (p, n) = (prev[v], next[v]);
            ears.push([hull[p], hull[v], hull[n]]);
            removed.push((v, p, n));
            next[p] = n;
            prev[n] = p;
        }
        let a = order[h - 1];
        let (b, c) = (next[a], next[next[a]]);
        let (a, b, c) = (hull[a], hull[b], hull[c]);
        ears.push([a, b, c]);
        self.tris.push([a, b, c]);
        self.nbrs.push([NONE; 3]);
        self.hull_owner = vec![NONE; self.pts.len()];
        for v in [a, b, c] {
            self.hull_owner[v as usize] = 0;
        }
        for &(v, p, n) in removed.iter().rev() {
            let (v, p, n) = (hull[v], hull[p], hull[n]);
            let t = self.hull_owner[p as usize];
            let tv = self.tris[t as usize];
            let k = (0..3).find(|&k| tv[nxt(k)] == p).unwrap_or(0);
            let nt = self.tris.len() as u32;
            self.tris.push([v, n, p]);
            self.nbrs.push([t, NONE, NONE]);
            self.nbrs[t as usize][k] = nt;
            self.hull_owner[p as usize] = nt;
            self.hull_owner[v as usize] = nt;
            self.stack.push((nt, 0));
            self.legalize();
        }
        self.hull_owner = Vec::new();
        ears
    }

    /// Exhaustive structural check (tests): CCW triangles, symmetric links, matching edges.
    #[cfg(test)]
    pub fn check(&self) -> std::result::Result<(), String> {
        for (t, v) in self.tris.iter().enumerate() {
            if orient2d(self.p(v[0]), self.p(v[1]), self.p(v[2])) != Sign::Positive {
                return Err(format!("triangle {t} {v:?} not CCW"));
            }
            for k in 0..3 {
                let n = self.nbrs[t][k];
                if n == NONE {
                    continue;
                }
                let j = self.back_index(n, t as u32);
                if self.nbrs[n as usize][j] != t as u32 {
                    return Err(format!("link {t}->{n} not symmetric"));
                }
                let nv = self.tris[n as usize];
                if nv[nxt(j)] != v[prv(k)] || nv[prv(j)] != v[nxt(k)] {
                    return Err(format!("edge mismatch {t} {n}"));
                }
                if !self.flags.is_empty() && self.flags[t][k] != self.flags[n as usize][j] {
                    return Err(format!("flag mismatch {t} {n}"));
                }
            }
        }
        Ok(())
    }
}
