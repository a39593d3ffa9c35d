//! Proximity queries in 3D for placement on curved caps: the distance from a point to the
//! nearest of a set of segments (a cap's edge), the segments within a radius of a point, and
//! the faces of a piece whose boxes meet a box (the candidates of the exact wall check).
//!
//! Both are filters in f64 that never drop an answer: [`SegTree::nearest`] returns the exact
//! minimum of the point–segment distances (as computed in f64) over all segments, and
//! [`SegTree::within`] and [`FaceBoxes::meeting`] return supersets of what they are asked for
//! (every segment whose box is within the radius; every face whose box meets the query box), so
//! the callers' decisions are those a scan over everything would make.
//!
//! Complexity: [`SegTree`] is a bounding-volume hierarchy (median splits, O(s log s) to build
//! for s segments); a nearest query is a branch-and-bound search, O(log s) typically.
//! [`FaceBoxes`] is a uniform grid of at most [`MAX_DIM`]³ cells over the faces' boxes, O(F) to
//! build; a query lists the faces of the cells the box covers (faces covering more than
//! [`MAX_CELLS`] cells are listed by every query).

use crate::geom;
use tessera_mesh::Mesh;

/// Segments per leaf of a [`SegTree`].
const LEAF: usize = 8;

/// A bounding-volume hierarchy over 3D segments; nodes in depth-first order, an inner node's
/// children are the next node and `right`.
pub(crate) struct SegTree {
    segs: Vec<[[f64; 3]; 2]>,
    nodes: Vec<Node>,
    /// Segment indices, grouped by leaf.
    order: Vec<u32>,
}

#[derive(Clone, Copy)]
struct Node {
    lo: [f64; 3],
    hi: [f64; 3],
    start: u32,
    count: u32,
    /// The second child (0: a leaf).
    right: u32,
}

/// Squared distance from `p` to the box `lo..hi` (0 inside).
fn box_dist2(p: [f64; 3], lo: [f64; 3], hi: [f64; 3]) -> f64 {
    (0..3)
        .map(|k| {
            let d = (lo[k] - p[k]).max(p[k] - hi[k]).max(0.0);
            d * d
        })
        .sum()
}

/// Distance from `p` to the segment `s`.
pub(crate) fn seg_distance(p: [f64; 3], s: &[[f64; 3]; 2]) -> f64 {
    let (a, b) = (s[0], s[1]);
    let d = geom::sub(b, a);
    let l2 = geom::dot(d, d);
    let t = if l2 > 0.0 {
        (geom::dot(geom::sub(p, a), d) / l2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    geom::norm(geom::sub(p, geom::add(a, geom::scale(d, t))))
}

impl SegTree {
    /// The tree over `segs`.
    pub fn new(segs: Vec<[[f64; 3]; 2]>) -> SegTree {
        let mut t = SegTree {
            order: (0..segs.len() as u32).collect(),
            segs,
            nodes: Vec::new(),
        };
        if !t.segs.is_empty() {
            let n = t.order.len();
            t.build(0, n);
        }
        t
    }

    fn build(&mut self, start: usize, end: usize) -> u32 {
        let (mut lo, mut hi) = ([f64::INFINITY; 3], [f64::NEG_INFINITY; 3]);
        for &i in &self.order[start..end] {
            for q in self.segs[i as usize] {
                for k in 0..3 {
                    lo[k] = lo[k].min(q[k]);
                    hi[k] = hi[k].max(q[k]);
                }
            }
        }
        let id = self.nodes.len() as u32;
        self.nodes.push(Node {
            lo,
            hi,
            start: start as u32,
            count: (end - start) as u32,
            right: 0,
        });
        if end - start > LEAF {
            let axis = (0..3)
                .max_by(|&a, &b| (hi[a] - lo[a]).total_cmp(&(hi[b] - lo[b])))
                .unwrap_or(0);
            let mid = (start + end) / 2;
            let segs = &self.segs;
            let key = |i: &u32| {
                let s = segs[*i as usize];
                s[0][axis] + s[1][axis]
            };
            self.order[start..end]
                .select_nth_unstable_by(mid - start, |a, b| key(a).total_cmp(&key(b)));
            self.build(start, mid);
            let right = self.build(mid, end);
            self.nodes[id as usize].right = right;
        }
        id
    }

    /// Distance from `p` to the nearest segment (∞ with no segments).
    pub fn nearest(&self, p: [f64; 3]) -> f64 {
        if self.segs.is_empty() {
            return f64::INFINITY;
        }
        let mut best = f64::INFINITY;
        let mut stack: Vec<(u32, f64)> = vec![(0, 0.0)];
        while let Some((id, d2)) = stack.pop() {
            if d2 >= best * best {
                continue;
            }
            let n = self.nodes[id as usize];
            if n.right == 0 {
                for &i in &self.order[n.start as usize..(n.start + n.count) as usize] {
                    best = best.min(seg_distance(p, &self.segs[i as usize]));
                }
                continue;
            }
            let (l, r) = (id + 1, n.right);
            let dl = box_dist2(p, self.nodes[l as usize].lo, self.nodes[l as usize].hi);
            let dr = box_dist2(p, self.nodes[r as usize].lo, self.nodes[r as usize].hi);
            // the nearer child on top, searched first
            if dl <= dr {
                stack.push((r, dr));
                stack.push((l, dl));
            } else {
                stack.push((l, dl));
                stack.push((r, dr));
            }
        }
        best
    }

    /// The segments whose boxes come within `radius` of `p` (a superset of those within
    /// `radius`).
    pub fn within(&self, p: [f64; 3], radius: f64) -> Vec<[[f64; 3]; 2]> {
        let mut out = Vec::new();
        if self.segs.is_empty() {
            return out;
        }
        let r2 = radius * radius;
        let mut stack = vec![0u32];
        while let Some(id) = stack.pop() {
            let n = self.nodes[id as usize];
            if box_dist2(p, n.lo, n.hi) > r2 {
                continue;
            }
            if n.right == 0 {
                out.extend(
                    self.order[n.start as usize..(n.start + n.count) as usize]
                        .iter()
                        .map(|&i| self.segs[i as usize]),
                );
            } else {
                stack.push(n.right);
                stack.push(id + 1);
            }
        }
        out
    }
}

/// Most cells along a side of a [`FaceBoxes`] grid.
pub const MAX_DIM: usize = 96;

/// Most cells a face is listed in; larger faces are listed by every query instead.
pub const MAX_CELLS: usize = 64;

/// A piece's faces bucketed by their boxes in a uniform 3D grid.
pub(crate) struct FaceBoxes {
    lo: [f64; 3],
    cell: f64,
    dims: [usize; 3],
    /// Face indices per cell (CSR: `items[start[c]..start[c + 1]]`).
    start: Vec<u32>,
    items: Vec<u32>,
    /// Faces covering more than [`MAX_CELLS`] cells.
    big: Vec<u32>,
}

impl FaceBoxes {
    /// Buckets every face of `mesh` in cells of at least `cell` mm (about the radius the
    /// queries will ask for; coarser where the grid would have more than [`MAX_DIM`] cells
    /// along a side).
    pub fn new(mesh: &Mesh, cell: f64) -> FaceBoxes {
        let (mut lo, mut hi) = ([f64::INFINITY; 3], [f64::NEG_INFINITY; 3]);
        for p in &mesh.positions {
            for k in 0..3 {
                lo[k] = lo[k].min(p[k]);
                hi[k] = hi[k].max(p[k]);
            }
        }
        let span = (0..3).map(|k| hi[k] - lo[k]).fold(0.0, f64::max);
        let cell = if cell.is_finite() && cell > 0.0 {
            cell.max(span / MAX_DIM as f64)
        } else {
            span / MAX_DIM as f64
        };
        if mesh.triangles.is_empty() || !(span.is_finite() && cell > 0.0) {
            // nothing to bucket (or a degenerate box): every face listed by every query
            return FaceBoxes {
                lo: [0.0; 3],
                cell: 1.0,
                dims: [1; 3],
                start: vec![0, 0],
                items: Vec::new(),
                big: (0..mesh.triangles.len() as u32).collect(),
            };
        }
        let dims = [0, 1, 2].map(|k| (((hi[k] - lo[k]) / cell) as usize + 1).min(MAX_DIM));
        let cell_of = |x: f64, k: usize| (((x - lo[k]) / cell) as usize).min(dims[k] - 1);
        let face_cells = |t: &[u32; 3]| {
            let p = t.map(|v| mesh.positions[v as usize]);
            let a = [0, 1, 2].map(|k| cell_of(p[0][k].min(p[1][k]).min(p[2][k]), k));
            let b = [0, 1, 2].map(|k| cell_of(p[0][k].max(p[1][k]).max(p[2][k]), k));
            (a, b)
        };
        let index = |x: usize, y: usize, z: usize| (z * dims[1] + y) * dims[0] + x;
        let ncells = dims[0] * dims[1] * dims[2];
        let mut count = vec![0u32; ncells + 1];
        let mut big = Vec::new();
        let covered =
            |a: [usize; 3], b: [usize; 3]| (0..3).map(|k| b[k] - a[k] + 1).product::<usize>();
        for (f, t) in mesh.triangles.iter().enumerate() {
            let (a, b) = face_cells(t);
            if covered(a, b) > MAX_CELLS {
                big.push(f as u32);
                continue;
            }
            for z in a[2]..=b[2] {
                for y in a[1]..=b[1] {
                    for x in a[0]..=b[0] {
                        count[index(x, y, z) + 1] += 1;
                    }
                }
            }
        }
        for c in 0..ncells {
            count[c + 1] += count[c];
        }
        let mut fill = count.clone();
        let mut items = vec![0u32; count[ncells] as usize];
        for (f, t) in mesh.triangles.iter().enumerate() {
            let (a, b) = face_cells(t);
            if covered(a, b) > MAX_CELLS {
                continue;
            }
            for z in a[2]..=b[2] {
                for y in a[1]..=b[1] {
                    for x in a[0]..=b[0] {
                        let c = index(x, y, z);
                        items[fill[c] as usize] = f as u32;
                        fill[c] += 1;
                    }
                }
            }
        }
        FaceBoxes {
            lo,
            cell,
            dims,
            start: count,
            items,
            big,
        }
    }

    /// The faces whose boxes may meet the box `lo..hi` (each once, in increasing order).
    pub fn meeting(&self, lo: [f64; 3], hi: [f64; 3]) -> Vec<u32> {
        let mut out = self.big.clone();
        // clamped to the grid (faces beyond its last cell are listed in it), a NaN box
        // lists every cell
        let range = |k: usize| -> (usize, usize) {
            let last = self.dims[k] - 1;
            let at = |x: f64| {
                let c = ((x - self.lo[k]) / self.cell).floor();
                if c.is_nan() {
                    None
                } else {
                    Some(c.clamp(0.0, last as f64) as usize)
                }
            };
            match (at(lo[k]), at(hi[k])) {
                (Some(a), Some(b)) => (a, b),
                _ => (0, last),
            }
        };
        let (x, y, z) = (range(0), range(1), range(2));
        for zz in z.0..=z.1 {
            for yy in y.0..=y.1 {
                for xx in x.0..=x.1 {
                    let c = (zz * self.dims[1] + yy) * self.dims[0] + xx;
                    out.extend_from_slice(
                        &self.items[self.start[c] as usize..self.start[c + 1] as usize],
                    );
                }
            }
        }
        out.sort_unstable();
        out.dedup();
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A small deterministic generator (no dependency for a test).
    fn lcg(s: &mut u64) -> f64 {
        *s = s
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (*s >> 11) as f64 / (1u64 << 53) as f64
    }

    #[test]
    fn nearest_and_within_agree_with_a_scan() {
        let mut s = 7u64;
        let p3 = |s: &mut u64| [lcg(s) * 50.0, lcg(s) * 20.0, lcg(s) * 5.0];
        let segs: Vec<[[f64; 3]; 2]> = (0..500)
            .map(|_| {
                let a = p3(&mut s);
                let d = [lcg(&mut s) - 0.5, lcg(&mut s) - 0.5, lcg(&mut s) - 0.5];
                [a, geom::add(a, d)]
            })
            .collect();
        let tree = SegTree::new(segs.clone());
        for _ in 0..300 {
            let q = [
                lcg(&mut s) * 70.0 - 10.0,
                lcg(&mut s) * 30.0 - 5.0,
                lcg(&mut s) * 9.0 - 2.0,
            ];
            let scan = segs
                .iter()
                .map(|g| seg_distance(q, g))
                .fold(f64::INFINITY, f64::min);
            assert_eq!(tree.nearest(q), scan);
            let r = lcg(&mut s) * 4.0;
            let near = tree.within(q, r);
            for g in &segs {
                if seg_distance(q, g) <= r {
                    assert!(near.contains(g), "{g:?} within {r} of {q:?} not listed");
                }
            }
        }
        assert_eq!(SegTree::new(Vec::new()).nearest([0.0; 3]), f64::INFINITY);
    }

    #[test]
    fn faces_meeting_a_box_are_all_listed() {
        let m = tessera_mesh::demo::build("sphere?triangles=5000").expect("sphere");
        let grid = FaceBoxes::new(&m, 3.0);
        let mut s = 11u64;
        for _ in 0..200 {
            let c = [0, 1, 2].map(|_| lcg(&mut s) * 120.0 - 60.0);
            let r = lcg(&mut s) * 8.0;
            let (lo, hi) = (c.map(|x| x - r), c.map(|x| x + r));
            let got = grid.meeting(lo, hi);
            for (f, t) in m.triangles.iter().enumerate() {
                let p = t.map(|v| m.positions[v as usize]);
                let meets = (0..3).all(|k| {
                    p.iter().map(|q| q[k]).fold(f64::INFINITY, f64::min) <= hi[k]
                        && p.iter().map(|q| q[k]).fold(f64::NEG_INFINITY, f64::max) >= lo[k]
                });
                if meets {
                    assert!(got.binary_search(&(f as u32)).is_ok(), "face {f} missed");
                }
            }
        }
    }
}
