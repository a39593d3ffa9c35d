//! Broad phase: the pairs of triangles whose bounding boxes overlap, from a uniform grid.
//!
//! The grid's cell edge is twice the mean triangle box extent (so a typical triangle touches
//! one to eight cells), its cell count capped at four per triangle. Every triangle is entered
//! in each cell its box touches; each pair is reported once, by the cell holding the minimum
//! corner of the two boxes' intersection. Boxes touching at a face count as overlapping (the
//! exact tests that follow decide).
//!
//! Complexity: O(n + k) expected for n triangles and k reported pairs on meshes whose
//! triangles are of similar size; a cell crowded with m triangles costs O(m²).

use rayon::prelude::*;

/// An axis-aligned box.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Bx {
    pub min: [f64; 3],
    pub max: [f64; 3],
}

impl Bx {
    fn of(p: &[[f64; 3]; 3]) -> Bx {
        let mut b = Bx {
            min: p[0],
            max: p[0],
        };
        for q in &p[1..] {
            for (k, &c) in q.iter().enumerate() {
                b.min[k] = b.min[k].min(c);
                b.max[k] = b.max[k].max(c);
            }
        }
        b
    }

    fn overlaps(&self, o: &Bx) -> bool {
        (0..3).all(|k| self.min[k] <= o.max[k] && o.min[k] <= self.max[k])
    }
}

/// Candidate pairs `(i, j)`, `i < j`, sorted.
#[cfg(test)]
pub(crate) fn candidate_pairs(positions: &[[f64; 3]], triangles: &[[u32; 3]]) -> Vec<(u32, u32)> {
    let mut v: Vec<(u32, u32)> = filter_pairs(positions, triangles, |a, b| Some((a, b)))
        .into_iter()
        .map(|(a, b, _)| (a, b))
        .collect();
    v.sort_unstable();
    v
}

/// Runs `test` on every candidate pair `(i, j)`, `i < j` (in parallel) and returns the pairs
/// it keeps, sorted. Fusing the test into the grid walk saves materialising the candidates
/// (most of them are neighbours sharing a vertex, which the test rejects at once).
pub(crate) fn filter_pairs<T: Send>(
    positions: &[[f64; 3]],
    triangles: &[[u32; 3]],
    test: impl Fn(u32, u32) -> Option<T> + Sync,
) -> Vec<(u32, u32, T)> {
    let n = triangles.len();
    if n < 2 {
        return Vec::new();
    }
    let boxes: Vec<Bx> = triangles
        .par_iter()
        .map(|t| {
            Bx::of(&[
                positions[t[0] as usize],
                positions[t[1] as usize],
                positions[t[2] as usize],
            ])
        })
        .collect();
    let mut all = boxes[0];
    let mut ext = 0.0;
    for b in &boxes {
        for k in 0..3 {
            all.min[k] = all.min[k].min(b.min[k]);
            all.max[k] = all.max[k].max(b.max[k]);
            ext += b.max[k] - b.min[k];
        }
    }
    let size: [f64; 3] = std::array::from_fn(|k| (all.max[k] - all.min[k]).max(0.0));
    let mut cell = ext / (3.0 * n as f64);
    let biggest = size.iter().cloned().fold(0.0, f64::max);
    if cell.is_nan() || cell <= 0.0 || !cell.is_finite() {
        cell = biggest.max(1.0);
    }
    // at most 2^20 cells per axis (the ids fit a u64)
    cell = cell.max(biggest / (1u64 << 20) as f64);
    let dims: [u64; 3] = std::array::from_fn(|k| ((size[k] / cell).floor() as u64) + 1);
    let inv = 1.0 / cell;
    let cell_of = |x: f64, k: usize| -> u64 {
        let c = ((x - all.min[k]) * inv).floor();
        if c <= 0.0 {
            0
        } else {
            (c as u64).min(dims[k] - 1)
        }
    };
    let id = |c: [u64; 3]| -> u64 { (c[2] * dims[1] + c[1]) * dims[0] + c[0] };
    let range = |b: &Bx| -> ([u64; 3], [u64; 3]) {
        (
            std::array::from_fn(|k| cell_of(b.min[k], k)),
            std::array::from_fn(|k| cell_of(b.max[k], k)),
        )
    };
    // occupied cells only (a surface fills few cells of its box): compact indices by hash,
    // then a counting sort of (cell, triangle)
    let mut slot: rustc_hash::FxHashMap<u64, u32> = rustc_hash::FxHashMap::default();
    let mut count: Vec<u32> = Vec::new();
    let mut lows: Vec<[u32; 3]> = Vec::with_capacity(n);
    for b in &boxes {
        let (lo, hi) = range(b);
        lows.push([lo[0] as u32, lo[1] as u32, lo[2] as u32]);
        for z in lo[2]..=hi[2] {
            for y in lo[1]..=hi[1] {
                for x in lo[0]..=hi[0] {
                    let k = id([x, y, z]);
                    let next = count.len() as u32;
                    let s = *slot.entry(k).or_insert(next);
                    if s == next {
                        count.push(0);
                    }
                    count[s as usize] += 1;
                }
            }
        }
    }
    let ncell = count.len();
    let mut start = vec![0u32; ncell + 1];
    for i in 0..ncell {
        start[i + 1] = start[i] + count[i];
    }
    let mut fill = start.clone();
    let mut entries = vec![0u32; start[ncell] as usize];
    let mut cell_key = vec![0u64; ncell];
    for (t, b) in boxes.iter().enumerate() {
        let (lo, hi) = range(b);
        for z in lo[2]..=hi[2] {
            for y in lo[1]..=hi[1] {
                for x in lo[0]..=hi[0] {
                    let k = id([x, y, z]);
                    let c = slot[&k] as usize;
                    cell_key[c] = k;
                    entries[fill[c] as usize] = t as u32;
                    fill[c] += 1;
                }
            }
        }
    }
    let busy: Vec<usize> = (0..ncell)
        .filter(|&c| start[c + 1] - start[c] > 1)
        .collect();
    let mut out: Vec<(u32, u32, T)> = busy
        .par_iter()
        .flat_map_iter(|&c| {
            let run = &entries[start[c] as usize..start[c + 1] as usize];
            let key = cell_key[c];
            let mut out = Vec::new();
            for (i, &a) in run.iter().enumerate() {
                let ba = &boxes[a as usize];
                for &b in &run[i + 1..] {
                    let bb = &boxes[b as usize];
                    if !ba.overlaps(bb) {
                        continue;
                    }
                    let (la, lb) = (&lows[a as usize], &lows[b as usize]);
                    let m: [u64; 3] = std::array::from_fn(|k| la[k].max(lb[k]) as u64);
                    if id(m) != key {
                        continue;
                    }
                    let (x, y) = (a.min(b), a.max(b));
                    if let Some(r) = test(x, y) {
                        out.push((x, y, r));
                    }
                }
            }
            out.into_iter()
        })
        .collect();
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
        assert!(!want.is_empty());
        assert_eq!(got, want);
    }
}
