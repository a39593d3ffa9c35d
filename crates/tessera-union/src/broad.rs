//! Broad phase: the pairs of triangles whose bounding boxes overlap, from a dense uniform
//! grid built in parallel, with the pair test fused into the walk.
//!
//! Boxes are kept in `f32`, rounded outward (so a box never shrinks: every pair whose `f64`
//! boxes overlap is found; a few more touching ones may be, and the exact tests that follow
//! decide). The cell edge is about the mean triangle box extent per axis, grown until the
//! grid has at most two cells per triangle (the grid is a dense array of counts) and the
//! triangles touch at most eight cells each on average (a few huge triangles do not blow
//! up the entries). Every triangle is entered in each cell its box touches, by a counting
//! sort (counts, a prefix sum, a fill: serial, as atomic cursors cost more than they save on
//! two cores); with each entry go three bits saying on which axes the box starts before that
//! cell. A pair is reported once, by the cell holding the minimum corner of the two boxes'
//! intersection: the one cell where, on no axis, both boxes start before it (the bits of the
//! two entries share no axis). Boxes touching at a face count as overlapping.
//!
//! The cells are walked in parallel, in chunks. In a cell the entries are swept along x
//! (sorted by box minimum), and what the pair tests read of each triangle (indices, corners,
//! plane: [`crate::filter::Tri`]) is gathered once per entry. With `cheap_reject`,
//! [`crate::filter::rejects`] (the semi-static plane filter, exact) drops the pairs the exact
//! test would reject before it runs: nearly every candidate of a clean mesh is a neighbour
//! sharing a vertex or an edge.
//!
//! With certified patches ([`crate::embed`]), only the triangles near another patch enter
//! the grid, and pairs inside one patch are skipped (they meet only in shared vertices and
//! edges).
//!
//! Guarantee: `test` runs exactly once on every pair `(i, j)`, `i < j`, whose boxes overlap
//! (and that the filter does not reject, and that is not inside one certified patch; both
//! triangles among the members), whatever the order the threads take; the result is
//! sorted, so it does not depend on the threads either. Triangle indices must be below
//! `tessera_mesh::mesh::MAX_TRIANGLES` (2^29: an entry packs the index with three bits).
//!
//! Complexity: O(n + C + k) expected for n triangles of similar size, C ≤ 2n + 64 cells and k
//! candidate pairs; a cell crowded with m triangles costs O(m log m + its box overlaps). No
//! allocation per pair (scratch buffers per thread).

use crate::filter::{rejects, Tri};
use rayon::prelude::*;

/// No neighbour / no patch (the patches' label of an uncertified triangle, see `embed`).
pub(crate) const NONE: u32 = u32::MAX;

/// An axis-aligned box in `f32`, rounded outward from the `f64` corners.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Bx {
    pub min: [f32; 3],
    pub max: [f32; 3],
}

/// The largest `f32` not above `x` (`x` not NaN).
#[inline]
fn down(x: f64) -> f32 {
    let v = x as f32;
    if (v as f64) <= x {
        return v;
    }
    // v > x: step one ulp towards -inf (v is not -inf here, and not NaN)
    if v == 0.0 {
        -f32::from_bits(1)
    } else if v > 0.0 {
        f32::from_bits(v.to_bits() - 1)
    } else {
        f32::from_bits(v.to_bits() + 1)
    }
}

/// The smallest `f32` not below `x`.
#[inline]
fn up(x: f64) -> f32 {
    -down(-x)
}

impl Bx {
    #[inline]
    pub(crate) fn of(p: &[[f64; 3]; 3]) -> Bx {
        Bx {
            min: std::array::from_fn(|k| down(p[0][k].min(p[1][k]).min(p[2][k]))),
            max: std::array::from_fn(|k| up(p[0][k].max(p[1][k]).max(p[2][k]))),
        }
    }

    #[inline]
    pub(crate) fn overlaps(&self, o: &Bx) -> bool {
        // `&` not `&&`: six comparisons without branches beat unpredictable short circuits
        (self.min[0] <= o.max[0])
            & (o.min[0] <= self.max[0])
            & (self.min[1] <= o.max[1])
            & (o.min[1] <= self.max[1])
            & (self.min[2] <= o.max[2])
            & (o.min[2] <= self.max[2])
    }
}

/// Candidate pairs `(i, j)`, `i < j`, sorted.
#[cfg(test)]
pub(crate) fn candidate_pairs(positions: &[[f64; 3]], triangles: &[[u32; 3]]) -> Vec<(u32, u32)> {
    filter_pairs(positions, triangles, false, |a, b| Some((a, b)))
        .into_iter()
        .map(|(a, b, _)| (a, b))
        .collect()
}

/// The grid: cell size, origin, dimensions.
struct Grid {
    origin: [f64; 3],
    inv: f64,
    dims: [u64; 3],
}

impl Grid {
    #[inline]
    fn coord(&self, x: f32, k: usize) -> u64 {
        let c = (x as f64 - self.origin[k]) * self.inv;
        // truncation is the floor for c >= 0 (`as` saturates; NaN gives 0)
        if c >= 0.0 {
            (c as u64).min(self.dims[k] - 1)
        } else {
            0
        }
    }

    #[inline]
    fn range(&self, b: &Bx) -> ([u64; 3], [u64; 3]) {
        (
            std::array::from_fn(|k| self.coord(b.min[k], k)),
            std::array::from_fn(|k| self.coord(b.max[k], k)),
        )
    }

    #[inline]
    fn id(&self, x: u64, y: u64, z: u64) -> usize {
        ((z * self.dims[1] + y) * self.dims[0] + x) as usize
    }

    fn cells(&self) -> usize {
        (self.dims[0] * self.dims[1] * self.dims[2]) as usize
    }

    /// Calls `f(cell, axes_started_before)` for every cell of the box.
    #[inline]
    fn each(&self, b: &Bx, mut f: impl FnMut(usize, u32)) {
        let (lo, hi) = self.range(b);
        for z in lo[2]..=hi[2] {
            let fz = ((z > lo[2]) as u32) << 2;
            for y in lo[1]..=hi[1] {
                let fy = ((y > lo[1]) as u32) << 1;
                for x in lo[0]..=hi[0] {
                    f(self.id(x, y, z), fz | fy | (x > lo[0]) as u32);
                }
            }
        }
    }

    /// A grid over `boxes` with at most `2 n + 64` cells.
    fn over(boxes: &[Bx]) -> Grid {
        let n = boxes.len();
        let id = || ([f64::INFINITY; 3], [f64::NEG_INFINITY; 3], 0.0f64);
        let (min, max, ext) = boxes
            .par_iter()
            .fold(id, |(mut lo, mut hi, mut e), b| {
                for k in 0..3 {
                    lo[k] = lo[k].min(b.min[k] as f64);
                    hi[k] = hi[k].max(b.max[k] as f64);
                    e += (b.max[k] - b.min[k]) as f64;
                }
                (lo, hi, e)
            })
            .reduce(id, |a, b| {
                (
                    std::array::from_fn(|k| a.0[k].min(b.0[k])),
                    std::array::from_fn(|k| a.1[k].max(b.1[k])),
                    a.2 + b.2,
                )
            });
        let size: [f64; 3] = std::array::from_fn(|k| {
            let s = max[k] - min[k];
            if s.is_finite() && s > 0.0 {
                s
            } else {
                0.0
            }
        });
        let biggest = size.iter().cloned().fold(0.0, f64::max);
        let mut cell = ext / (3.0 * n as f64);
        if !(cell.is_finite() && cell > 0.0) {
            cell = biggest.max(1.0);
        }
        let origin = std::array::from_fn(|k| if min[k].is_finite() { min[k] } else { 0.0 });
        let cap = 2 * n as u64 + 64;
        let max_entries = 8 * n as u64 + 1024;
        loop {
            // at most 2^20 cells per axis before the cap applies (no overflow below)
            cell = cell.max(biggest / (1u64 << 20) as f64);
            let dims: [u64; 3] = std::array::from_fn(|k| ((size[k] / cell).floor() as u64) + 1);
            let total = dims[0] * dims[1] * dims[2];
            if total > cap {
                cell *= (total as f64 / cap as f64).cbrt().max(1.01);
                continue;
            }
            let g = Grid {
                origin,
                inv: 1.0 / cell,
                dims,
            };
            if total == 1 || g.entries(boxes) <= max_entries {
                return g;
            }
            cell *= 2.0;
        }
    }

    /// How many entries the boxes make.
    fn entries(&self, boxes: &[Bx]) -> u64 {
        boxes
            .par_iter()
            .map(|b| {
                let (lo, hi) = self.range(b);
                (0..3).map(|k| hi[k] - lo[k] + 1).product::<u64>()
            })
            .sum()
    }
}

/// Runs `test` on every candidate pair `(i, j)`, `i < j` (in parallel) and returns the pairs
/// it keeps, sorted. With `cheap_reject`, pairs the exact plane filter proves apart are
/// dropped first (see the module docs). Fusing the test into the grid walk saves
/// materialising the candidates.
#[cfg(test)]
pub(crate) fn filter_pairs<T: Send>(
    positions: &[[f64; 3]],
    triangles: &[[u32; 3]],
    cheap_reject: bool,
    test: impl Fn(u32, u32) -> Option<T> + Sync,
) -> Vec<(u32, u32, T)> {
    let boxes = boxes_of(positions, triangles);
    filter_pairs_in(positions, triangles, cheap_reject, boxes, None, None, test)
}

/// The triangles' boxes (in parallel).
pub(crate) fn boxes_of(positions: &[[f64; 3]], triangles: &[[u32; 3]]) -> Vec<Bx> {
    triangles
        .par_iter()
        .map(|t| {
            Bx::of(&[
                positions[t[0] as usize],
                positions[t[1] as usize],
                positions[t[2] as usize],
            ])
        })
        .collect()
}

/// [`filter_pairs`] over the triangles `members` only (all when `None`; `all` holds every
/// triangle's box), skipping every pair inside one patch of `label` (a label other than
/// [`NONE`] shared by both: a certified patch, whose triangles meet only in shared vertices
/// and edges, see [`crate::embed`]).
pub(crate) fn filter_pairs_in<T: Send>(
    positions: &[[f64; 3]],
    triangles: &[[u32; 3]],
    cheap_reject: bool,
    all: Vec<Bx>,
    members: Option<Vec<u32>>,
    label: Option<&[u32]>,
    test: impl Fn(u32, u32) -> Option<T> + Sync,
) -> Vec<(u32, u32, T)> {
    // the grid's entries: local indices into `members`
    let boxes: Vec<Bx> = match &members {
        Some(m) => m.par_iter().map(|&t| all[t as usize]).collect(),
        None => all,
    };
    if boxes.len() < 2 {
        return Vec::new();
    }
    let global = |x: u32| match &members {
        Some(m) => m[x as usize],
        None => x,
    };
    let same_patch = |a: u32, b: u32| match label {
        Some(l) => l[a as usize] != NONE && l[a as usize] == l[b as usize],
        None => false,
    };
    let grid = Grid::over(&boxes);
    let ncell = grid.cells();
    // counting sort of (cell, triangle): counts, prefix sums, cursors
    let mut start = vec![0u32; ncell + 1];
    for b in &boxes {
        grid.each(b, |c, _| start[c + 1] += 1);
    }
    let mut acc = 0u32;
    for s in start.iter_mut() {
        acc += *s;
        *s = acc;
    }
    // the fill, serial too: atomic cursors bounce cache lines between the threads (neighbours
    // share cells) and cost more than they save on two cores; the order in a cell is then
    // the triangles' order
    let mut cursor = start[..ncell].to_vec();
    let mut entries = vec![0u32; acc as usize];
    for (t, b) in boxes.iter().enumerate() {
        grid.each(b, |c, flags| {
            entries[cursor[c] as usize] = ((t as u32) << 3) | flags;
            cursor[c] += 1;
        });
    }
    drop(cursor);
    type Buf = (Vec<(u32, Bx)>, Vec<Tri>);
    let walk = |(buf, tri): &mut Buf, out: &mut Vec<(u32, u32, T)>, c: usize| {
        let (s, e) = (start[c] as usize, start[c + 1] as usize);
        if let Some(l) = label {
            // a cell holding one certified patch only has no pair to test
            let first = l[global(entries[s] >> 3) as usize];
            if first != NONE
                && entries[s + 1..e]
                    .iter()
                    .all(|&x| l[global(x >> 3) as usize] == first)
            {
                return;
            }
        }
        buf.clear();
        buf.extend(entries[s..e].iter().map(|&x| (x, boxes[(x >> 3) as usize])));
        // sweep along x: a crowded cell (a fan of slivers at a pole) costs O(m log m + k)
        buf.sort_unstable_by(|p, q| p.1.min[0].total_cmp(&q.1.min[0]));
        // everything the pair tests read, gathered once per entry (not once per pair)
        tri.clear();
        tri.extend(
            buf.iter()
                .map(|&(x, _)| Tri::of(positions, triangles, global(x >> 3))),
        );
        for (i, &(ea, ba)) in buf.iter().enumerate() {
            let ra = &tri[i];
            for (j, &(eb, bb)) in buf.iter().enumerate().skip(i + 1) {
                let rb = &tri[j];
                if bb.min[0] > ba.max[0] {
                    break;
                }
                if ea & eb & 7 != 0 || !ba.overlaps(&bb) {
                    continue;
                }
                let (a, b) = (global(ea >> 3), global(eb >> 3));
                if same_patch(a, b) {
                    continue;
                }
                let (x, y) = (a.min(b), a.max(b));
                let (rx, ry) = if a < b { (ra, rb) } else { (rb, ra) };
                if cheap_reject && rejects(rx, ry) {
                    continue;
                }
                if let Some(r) = test(x, y) {
                    out.push((x, y, r));
                }
            }
        }
    };
    // chunks of cells, each walked in a tight loop that skips cells with fewer than two
    // entries (most cells of a surface's grid are empty)
    const CHUNK: usize = 2048;
    let mut out: Vec<(u32, u32, T)> = (0..ncell.div_ceil(CHUNK))
        .into_par_iter()
        .fold(
            || ((Vec::new(), Vec::new()), Vec::new()),
            |(mut bufs, mut out), k| {
                let hi = ((k + 1) * CHUNK).min(ncell);
                for c in k * CHUNK..hi {
                    if start[c + 1] - start[c] >= 2 {
                        walk(&mut bufs, &mut out, c);
                    }
                }
                (bufs, out)
            },
        )
        .map(|(_, out)| out)
        .reduce(Vec::new, |mut a, mut b| {
            if a.len() < b.len() {
                std::mem::swap(&mut a, &mut b);
            }
            a.append(&mut b);
            a
        });
    out.par_sort_unstable_by_key(|&(a, b, _)| (a, b));
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pairs_match_brute_force() {
        let mut pos = Vec::new();
        let mut tris = Vec::new();
        let mut s = 12345u64;
        let mut r = || {
            s ^= s << 13;
            s ^= s >> 7;
            s ^= s << 17;
            (s % 10_000) as f64 / 1000.0
        };
        for i in 0..300u32 {
            let o = [r(), r(), r()];
            for _ in 0..3 {
                pos.push([o[0] + r() / 5.0, o[1] + r() / 5.0, o[2] + r() / 5.0]);
            }
            tris.push([3 * i, 3 * i + 1, 3 * i + 2]);
        }
        let got = candidate_pairs(&pos, &tris);
        let want = brute_force_pairs(&pos, &tris);
        assert!(!want.is_empty());
        assert_eq!(got, want);
    }

    /// Every pair whose boxes overlap, by trying all pairs.
    fn brute_force_pairs(pos: &[[f64; 3]], tris: &[[u32; 3]]) -> Vec<(u32, u32)> {
        let boxes: Vec<Bx> = tris
            .iter()
            .map(|t| Bx::of(&[pos[t[0] as usize], pos[t[1] as usize], pos[t[2] as usize]]))
            .collect();
        let mut want = Vec::new();
        for i in 0..tris.len() {
            for j in i + 1..tris.len() {
                if boxes[i].overlaps(&boxes[j]) {
                    want.push((i as u32, j as u32));
                }
            }
        }
        want
    }

    /// Two huge triangles over a field of small ones (the grid grows its cells rather than
    /// entering the huge ones in every cell), slivers and exactly touching boxes.
    #[test]
    fn huge_tiny_and_touching_boxes_match_brute_force() {
        let mut pos = vec![
            [-10.0, -10.0, 0.5],
            [10.0, -10.0, 0.5],
            [0.0, 10.0, 0.6],
            [-10.0, 0.0, -1.0],
            [10.0, 0.0, 2.0],
            [0.0, 0.1, 0.5],
        ];
        let mut tris = vec![[0, 1, 2], [3, 4, 5]];
        let mut s = 777u64;
        let mut r = || {
            s ^= s << 13;
            s ^= s >> 7;
            s ^= s << 17;
            (s % 1000) as f64 / 100.0 - 5.0
        };
        for i in 0..1500u32 {
            let o = [r(), r(), r() / 5.0];
            let k = pos.len() as u32;
            // every third one a sliver, every fifth one touching the previous box exactly
            let d = if i % 3 == 0 { 1e-12 } else { 0.05 };
            pos.push(o);
            pos.push([o[0] + 0.05, o[1], o[2]]);
            pos.push([o[0], o[1] + d, o[2] + d]);
            tris.push([k, k + 1, k + 2]);
            if i % 5 == 0 {
                let q = [o[0] + 0.05, o[1] + 0.05, o[2]];
                pos.push(q);
                pos.push([q[0] + 0.05, q[1], q[2]]);
                pos.push([q[0], q[1] + 0.05, q[2] + 0.05]);
                tris.push([k + 3, k + 4, k + 5]);
            }
        }
        let got = candidate_pairs(&pos, &tris);
        let want = brute_force_pairs(&pos, &tris);
        assert!(want.len() > 300, "{}", want.len());
        assert!(want.iter().filter(|p| p.0 < 2).count() > 100);
        assert_eq!(got, want);
    }

    #[test]
    fn f32_boxes_never_shrink() {
        for x in [
            0.1, -0.1, 1e-40, -1e-40, 3.0e38, -3.0e38, 1e39, -1e39, 0.0, -0.0, 123.456,
        ] {
            assert!((down(x) as f64) <= x && (up(x) as f64) >= x, "{x}");
        }
    }
}
