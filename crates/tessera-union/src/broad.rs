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
            for k in 0..3 {
                b.min[k] = b.min[k].min(q[k]);
                b.max[k] = b.max[k].max(q[k]);
            }
        }
        b
    }

    fn overlaps(&self, o: &Bx) -> bool {
        (0..3).all(|k| self.min[k] <= o.max[k] && o.min[k] <= self.max[k])
    }
}

/// Candidate pairs `(i, j)`, `i < j`, sorted.
pub(crate) fn candidate_pairs(positions: &[[f64; 3]], triangles: &[[u32; 3]]) -> Vec<(u32, u32)> {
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
    let mut cell = 2.0 * ext / (3.0 * n as f64);
    let biggest = size.iter().cloned().fold(0.0, f64::max);
    if !(cell > 0.0) || !cell.is_finite() {
        cell = biggest.max(1.0);
    }
    // cap the cell count at 4 per triangle
    loop {
        let cells: f64 = size.iter().map(|s| (s / cell).floor() + 1.0).product();
        if cells <= 4.0 * n as f64 + 8.0 {
            break;
        }
        cell *= 1.26;
    }
    let dims: [u64; 3] = std::array::from_fn(|k| ((size[k] / cell).floor() as u64) + 1);
    let cell_of = |x: f64, k: usize| -> u64 {
        let c = ((x - all.min[k]) / cell).floor();
        if c <= 0.0 {
            0
        } else {
            (c as u64).min(dims[k] - 1)
        }
    };
    let id = |c: [u64; 3]| -> u64 { (c[2] * dims[1] + c[1]) * dims[0] + c[0] };
    let mut entries: Vec<(u64, u32)> = boxes
        .par_iter()
        .enumerate()
        .flat_map_iter(|(t, b)| {
            let lo: [u64; 3] = std::array::from_fn(|k| cell_of(b.min[k], k));
            let hi: [u64; 3] = std::array::from_fn(|k| cell_of(b.max[k], k));
            let mut v = Vec::with_capacity(
                ((hi[0] - lo[0] + 1) * (hi[1] - lo[1] + 1) * (hi[2] - lo[2] + 1)) as usize,
            );
            for z in lo[2]..=hi[2] {
                for y in lo[1]..=hi[1] {
                    for x in lo[0]..=hi[0] {
                        v.push((id([x, y, z]), t as u32));
                    }
                }
            }
            v.into_iter()
        })
        .collect();
    entries.par_sort_unstable();
    // cell runs
    let mut runs: Vec<(usize, usize)> = Vec::new();
    let mut s = 0;
    for i in 1..=entries.len() {
        if i == entries.len() || entries[i].0 != entries[s].0 {
            if i - s > 1 {
                runs.push((s, i));
            }
            s = i;
        }
    }
    let mut pairs: Vec<(u32, u32)> = runs
        .par_iter()
        .flat_map_iter(|&(s, e)| {
            let c = entries[s].0;
            let mut out = Vec::new();
            for i in s..e {
                let a = entries[i].1;
                let ba = &boxes[a as usize];
                for j in i + 1..e {
                    let b = entries[j].1;
                    let bb = &boxes[b as usize];
                    if !ba.overlaps(bb) {
                        continue;
                    }
                    let m: [u64; 3] = std::array::from_fn(|k| cell_of(ba.min[k].max(bb.min[k]), k));
                    if id(m) == c {
                        out.push((a.min(b), a.max(b)));
                    }
                }
            }
            out.into_iter()
        })
        .collect();
    pairs.par_sort_unstable();
    pairs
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
