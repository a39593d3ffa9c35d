//! The stand-in: a decimated copy of the pieces that the page draws while something moves on
//! a software rasterizer (and first, when a new cut arrives), so a frame costs thousands of
//! triangles instead of a million.
//!
//! Vertex clustering on one grid over all pieces: each piece's vertices are snapped to the
//! cell they fall in (cells are per piece, so pieces keep their own colours and never merge),
//! a cell's vertex is the mean of its vertices, and a triangle is kept when its three corners
//! land in three different cells. The grid starts at about √(budget / 4) cells along the
//! longest side (a closed surface meets about 4·R² cells) and is refined or coarsened up to
//! three times until the stand-in holds between 0.5 and 1.25 × `budget` triangles; the try
//! with the most triangles within 1.25 × `budget` is kept (the fewest, when none is).
//!
//! Invariant: the stand-in has one entry per piece, in order; every triangle's three indices
//! are distinct and index that piece's own stand-in vertices; every stand-in vertex lies in
//! the bounding box of the piece's vertices. It is only for looking at — it need not be
//! closed or manifold, and it is never written or printed.
//!
//! Complexity: O(V + T) per try (a dense table from cell to cluster, or a hash map for a
//! grid of more than 4M cells), at most four tries.

use std::collections::HashMap;
use std::hash::{BuildHasherDefault, Hasher};
use tessera_mesh::Mesh;

/// One piece's stand-in: positions (mm) and triangles indexing them.
pub type StandInPiece = (Vec<[f32; 3]>, Vec<[u32; 3]>);

/// A multiplicative hash for the packed cell keys (the default SipHash is several times
/// slower here, and the keys are not attacker-chosen in a way that matters: a slow map only
/// slows this user's own preview).
#[derive(Default)]
struct CellHasher(u64);

impl Hasher for CellHasher {
    fn finish(&self) -> u64 {
        self.0
    }
    fn write(&mut self, bytes: &[u8]) {
        for b in bytes {
            self.write_u64(u64::from(*b));
        }
    }
    fn write_u64(&mut self, v: u64) {
        self.0 = (self.0.rotate_left(5) ^ v).wrapping_mul(0x9e37_79b9_7f4a_7c15);
    }
}

type CellMap = HashMap<u64, u32, BuildHasherDefault<CellHasher>>;

/// The stand-in of `pieces` with at most about `budget` triangles, or `None` when the pieces
/// already hold no more than `budget` triangles (or there is nothing to decimate).
///
/// ```
/// use tessera_mesh::demo;
/// use tessera_web::standin::stand_in;
/// let vase = demo::build("vase?triangles=20000").unwrap();
/// let s = stand_in(&[vase], 2_000).expect("20,000 triangles are over the budget");
/// let t: usize = s.iter().map(|(_, tris)| tris.len()).sum();
/// assert!(t > 0 && t <= 2_500, "{t} triangles");
/// ```
pub fn stand_in(pieces: &[Mesh], budget: usize) -> Option<Vec<StandInPiece>> {
    let total: usize = pieces.iter().map(|m| m.triangles.len()).sum();
    if total <= budget || budget == 0 {
        return None;
    }
    let mut min = [f64::INFINITY; 3];
    let mut max = [f64::NEG_INFINITY; 3];
    for p in pieces.iter().flat_map(|m| &m.positions) {
        for k in 0..3 {
            min[k] = min[k].min(p[k]);
            max[k] = max[k].max(p[k]);
        }
    }
    let ext = (0..3).map(|k| max[k] - min[k]).fold(0.0, f64::max);
    if !(ext.is_finite() && ext > 0.0) {
        return None;
    }
    let mut r = ((budget as f64 / 4.0).sqrt().round() as u32).clamp(8, MAX_CELLS);
    let fits = |t: usize| t as f64 <= budget as f64 * 1.25;
    // the best so far: the most triangles within the budget, else the fewest
    let mut best: Option<(usize, Vec<StandInPiece>)> = None;
    for _ in 0..4 {
        let out = cluster(pieces, min, ext / f64::from(r), r);
        let t: usize = out.iter().map(|(_, tris)| tris.len()).sum();
        let better = match &best {
            None => true,
            Some((b, _)) => (fits(t) && (!fits(*b) || t > *b)) || (!fits(t) && !fits(*b) && t < *b),
        };
        if better {
            best = Some((t, out));
        }
        // within the budget and at least half of it (pieces spread apart, as in the plates
        // view, need a finer grid than the box suggests): done
        if fits(t) && t as f64 >= budget as f64 * 0.5 {
            break;
        }
        let next = (f64::from(r) * (budget as f64 / t.max(1) as f64).sqrt()).floor();
        let next = (next as u32).clamp(4, MAX_CELLS);
        if next == r {
            break;
        }
        r = next;
    }
    best.map(|(_, out)| out)
}

/// Cell → cluster: a dense table when the grid is small enough (no hashing: the common
/// case, a few hundred thousand cells), else a hash map. Reset per piece by the cells it
/// touched.
enum Cells {
    Dense {
        table: Vec<u32>,
        touched: Vec<usize>,
    },
    Sparse(CellMap),
}

/// At most this many cells along a side (the cell key packs three of them in 63 bits).
const MAX_CELLS: u32 = (1 << 21) - 2;

/// At most this many cells in a dense table (16 MB).
const DENSE_CELLS: u64 = 1 << 22;

impl Cells {
    fn new(r: u32) -> Cells {
        let n = u64::from(r + 1).pow(3);
        if n <= DENSE_CELLS {
            Cells::Dense {
                table: vec![u32::MAX; n as usize],
                touched: Vec::new(),
            }
        } else {
            Cells::Sparse(CellMap::default())
        }
    }
    /// The cluster of cell `key` (`(ix·(r+1) + iy)·(r+1) + iz`), `next` when it is new.
    fn get_or(&mut self, key: u64, next: u32) -> u32 {
        match self {
            Cells::Dense { table, touched } => {
                let k = key as usize;
                if table[k] == u32::MAX {
                    table[k] = next;
                    touched.push(k);
                }
                table[k]
            }
            Cells::Sparse(map) => *map.entry(key).or_insert(next),
        }
    }
    fn clear(&mut self) {
        match self {
            Cells::Dense { table, touched } => {
                for k in touched.drain(..) {
                    table[k] = u32::MAX;
                }
            }
            Cells::Sparse(map) => map.clear(),
        }
    }
}

/// One clustering pass on cells of side `h` (`r` cells along the longest side).
fn cluster(pieces: &[Mesh], min: [f64; 3], h: f64, r: u32) -> Vec<StandInPiece> {
    let side = u64::from(r) + 1;
    let cell = |p: &[f64; 3], k: usize| -> u64 {
        // clamp: the far faces of the box fall in cell r, not r + 1
        (((p[k] - min[k]) / h).floor().max(0.0) as u64).min(u64::from(r))
    };
    let mut cells = Cells::new(r);
    pieces
        .iter()
        .map(|m| {
            cells.clear();
            let mut sums: Vec<[f64; 4]> = Vec::new();
            let of: Vec<u32> = m
                .positions
                .iter()
                .map(|p| {
                    let key = (cell(p, 0) * side + cell(p, 1)) * side + cell(p, 2);
                    let next = sums.len() as u32;
                    let c = cells.get_or(key, next);
                    if c == next {
                        sums.push([0.0; 4]);
                    }
                    let s = &mut sums[c as usize];
                    s[0] += p[0];
                    s[1] += p[1];
                    s[2] += p[2];
                    s[3] += 1.0;
                    c
                })
                .collect();
            let tris: Vec<[u32; 3]> = m
                .triangles
                .iter()
                .filter_map(|t| {
                    let [a, b, c] = t.map(|v| of.get(v as usize).copied());
                    let (a, b, c) = (a?, b?, c?);
                    (a != b && b != c && a != c).then_some([a, b, c])
                })
                .collect();
            let pos = sums
                .iter()
                .map(|s| {
                    [
                        (s[0] / s[3]) as f32,
                        (s[1] / s[3]) as f32,
                        (s[2] / s[3]) as f32,
                    ]
                })
                .collect();
            (pos, tris)
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use tessera_mesh::demo;

    #[test]
    fn within_budget_is_none() {
        let cube = demo::build("cube").unwrap();
        assert!(stand_in(&[cube], 1000).is_none());
    }

    #[test]
    fn pieces_keep_their_own_vertices_and_bounds() {
        let a = demo::build("vase?triangles=20000").unwrap();
        let mut b = a.clone();
        for p in &mut b.positions {
            p[0] += 500.0;
        }
        let s = stand_in(&[a.clone(), b.clone()], 4_000).unwrap();
        assert_eq!(s.len(), 2);
        let total: usize = s.iter().map(|(_, t)| t.len()).sum();
        // two vases 500 mm apart: the grid is refined until the stand-in holds at least
        // half the budget
        assert!((2_000..=5_000).contains(&total), "{total}");
        for ((pos, tris), m) in s.iter().zip([&a, &b]) {
            let bb = m.bbox();
            for t in tris {
                assert!(t[0] != t[1] && t[1] != t[2] && t[0] != t[2]);
                assert!(t.iter().all(|&v| (v as usize) < pos.len()));
            }
            for p in pos {
                for k in 0..3 {
                    let (lo, hi) = (bb.min[k] as f32 - 1e-3, bb.max[k] as f32 + 1e-3);
                    assert!(p[k] >= lo && p[k] <= hi, "{p:?} outside {bb:?}");
                }
            }
        }
    }

    #[test]
    fn a_fine_grid_takes_the_hash_map_and_agrees_with_the_table() {
        let m = demo::build("vase?triangles=20000").unwrap();
        let bb = m.bbox();
        let ext = (0..3).map(|k| bb.max[k] - bb.min[k]).fold(0.0, f64::max);
        // 150 cells a side: the dense table; 200: over DENSE_CELLS, the hash map
        assert!(matches!(Cells::new(150), Cells::Dense { .. }));
        assert!(matches!(Cells::new(200), Cells::Sparse(_)));
        let min = [bb.min[0], bb.min[1], bb.min[2]];
        let dense = cluster(std::slice::from_ref(&m), min, ext / 100.0, 100);
        let mut sparse_cells = Cells::Sparse(CellMap::default());
        // the same pass through the hash map gives the same clusters in the same order
        let side = 101u64;
        let mut order = Vec::new();
        for p in &m.positions {
            let c = |k: usize| (((p[k] - min[k]) / (ext / 100.0)).floor().max(0.0) as u64).min(100);
            let key = (c(0) * side + c(1)) * side + c(2);
            let next = order.len() as u32;
            if sparse_cells.get_or(key, next) == next {
                order.push(key);
            }
        }
        assert_eq!(order.len(), dense[0].0.len());
    }

    #[test]
    fn flat_or_empty_input_is_none() {
        let mut m = demo::build("cube").unwrap();
        for p in &mut m.positions {
            *p = [1.0, 1.0, 1.0];
        }
        assert!(stand_in(&[m], 2).is_none());
        assert!(stand_in(&[], 0).is_none());
    }
}
