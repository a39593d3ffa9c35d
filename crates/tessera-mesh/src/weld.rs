//! Vertex welding: merging vertices that share a position.
//!
//! - Exact welding (the default) merges vertices whose coordinates are bit-identical after
//!   normalising `-0.0` to `+0.0`. It never moves a vertex.
//! - Tolerance welding merges a vertex into the first earlier kept vertex within `tol`
//!   (Euclidean) found through a uniform grid of cell size `tol`; deterministic (input order).
//!
//! Invariant: kept vertices are numbered in order of their first occurrence in `positions`;
//! triangles are remapped, nothing else is removed (degenerate triangles that welding creates
//! are left for `tessera-repair` to drop). Complexity: O(n) expected (hashing).

use crate::Mesh;
use rustc_hash::FxHashMap;

#[inline]
fn key(p: &[f64; 3]) -> [u64; 3] {
    // +0.0 turns -0.0 into +0.0 and leaves every other value as is.
    [
        (p[0] + 0.0).to_bits(),
        (p[1] + 0.0).to_bits(),
        (p[2] + 0.0).to_bits(),
    ]
}

/// Welds the mesh in place. `tolerance: None` (or `Some(0.0)`) welds exactly; otherwise
/// vertices within `tolerance` of an earlier kept vertex merge into it.
/// Returns the number of vertices removed.
///
/// ```
/// use tessera_mesh::{Mesh, weld::weld};
/// let mut m = Mesh::new(
///     vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [-0.0, 0.0, 0.0]],
///     vec![[0, 1, 2], [3, 2, 1]],
/// );
/// assert_eq!(weld(&mut m, None), 1);
/// assert_eq!(m.triangles[1], [0, 2, 1]);
/// ```
pub fn weld(mesh: &mut Mesh, tolerance: Option<f64>) -> usize {
    let map = match tolerance {
        Some(t) if t > 0.0 && t.is_finite() => weld_map_tolerance(&mesh.positions, t),
        _ => weld_map_exact(&mesh.positions),
    };
    apply_map(mesh, &map)
}

/// Exact weld map: `map[i]` is the new index of vertex `i`, and the number of kept vertices.
///
/// An open-addressing hash table (linear probing, at most half full) of kept-vertex indices;
/// keys are compared on the normalised bit patterns, so a lookup costs one hash and usually
/// one probe.
pub fn weld_map_exact(positions: &[[f64; 3]]) -> (Vec<u32>, usize) {
    #[inline]
    fn hash(k: &[u64; 3]) -> u64 {
        let h = (k[0].wrapping_mul(0x9E37_79B9_7F4A_7C15)
            ^ k[1].wrapping_mul(0xC2B2_AE3D_27D4_EB4F)
            ^ k[2].wrapping_mul(0x1656_67B1_9E37_79F9))
        .wrapping_mul(0xBF58_476D_1CE4_E5B9);
        h ^ (h >> 31)
    }
    // Sized for a quarter of the inputs being distinct (a triangle soup of a closed mesh has
    // about one in six) and doubled whenever it would pass half full: a table four times
    // smaller than one sized for the worst case, so far fewer cache misses and page faults.
    let mut cap = (positions.len() / 2).max(16).next_power_of_two();
    let mut shift = 64 - cap.trailing_zeros();
    let mut mask = cap - 1;
    // slot = kept index + 1 (0 = free)
    let mut slots = vec![0u32; cap];
    let mut keys: Vec<[u64; 3]> = Vec::with_capacity(positions.len() / 4 + 16);
    let mut map = Vec::with_capacity(positions.len());
    for p in positions {
        let k = key(p);
        let mut i = (hash(&k) >> shift) as usize;
        let id = loop {
            let s = slots[i];
            if s == 0 {
                let id = keys.len() as u32;
                keys.push(k);
                slots[i] = id + 1;
                break id;
            }
            if keys[(s - 1) as usize] == k {
                break s - 1;
            }
            i = (i + 1) & mask;
        };
        map.push(id);
        if 2 * keys.len() > cap {
            cap *= 2;
            shift = 64 - cap.trailing_zeros();
            mask = cap - 1;
            slots = vec![0u32; cap];
            for (j, k) in keys.iter().enumerate() {
                let mut i = (hash(k) >> shift) as usize;
                while slots[i] != 0 {
                    i = (i + 1) & mask;
                }
                slots[i] = j as u32 + 1;
            }
        }
    }
    (map, keys.len())
}

/// Tolerance weld map (see module docs).
pub fn weld_map_tolerance(positions: &[[f64; 3]], tol: f64) -> (Vec<u32>, usize) {
    let inv = 1.0 / tol;
    let cell = |p: &[f64; 3]| -> [i64; 3] {
        [
            (p[0] * inv).floor() as i64,
            (p[1] * inv).floor() as i64,
            (p[2] * inv).floor() as i64,
        ]
    };
    let mut grid: FxHashMap<[i64; 3], Vec<u32>> = FxHashMap::default();
    let mut kept: Vec<[f64; 3]> = Vec::new();
    let mut map = Vec::with_capacity(positions.len());
    let tol2 = tol * tol;
    for p in positions {
        let c = cell(p);
        let mut found = None;
        'search: for dx in -1..=1 {
            for dy in -1..=1 {
                for dz in -1..=1 {
                    if let Some(list) = grid.get(&[c[0] + dx, c[1] + dy, c[2] + dz]) {
                        for &k in list {
                            let q = kept[k as usize];
                            let d = [p[0] - q[0], p[1] - q[1], p[2] - q[2]];
                            if d[0] * d[0] + d[1] * d[1] + d[2] * d[2] <= tol2 {
                                found = Some(k);
                                break 'search;
                            }
                        }
                    }
                }
            }
        }
        let id = match found {
            Some(k) => k,
            None => {
                let k = kept.len() as u32;
                kept.push(*p);
                grid.entry(c).or_default().push(k);
                k
            }
        };
        map.push(id);
    }
    (map, kept.len())
}

/// Applies a weld map: the kept vertex of each class is its first occurrence.
fn apply_map(mesh: &mut Mesh, (map, kept): &(Vec<u32>, usize)) -> usize {
    let before = mesh.positions.len();
    let mut out = vec![[0.0; 3]; *kept];
    let mut set = vec![false; *kept];
    for (i, &m) in map.iter().enumerate() {
        if !set[m as usize] {
            set[m as usize] = true;
            out[m as usize] = mesh.positions[i];
        }
    }
    for tri in &mut mesh.triangles {
        for v in tri.iter_mut() {
            *v = map[*v as usize];
        }
    }
    mesh.positions = out;
    before - kept
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tolerance_weld_closes_cracks() {
        let mut m = Mesh::new(
            vec![
                [0.0, 0.0, 0.0],
                [1.0, 0.0, 0.0],
                [1e-7, 0.0, 0.0],
                [2.0, 0.0, 0.0],
            ],
            vec![[0, 1, 3], [2, 3, 1]],
        );
        let mut exact = m.clone();
        assert_eq!(weld(&mut exact, None), 0);
        assert_eq!(weld(&mut m, Some(1e-6)), 1);
        assert_eq!(m.triangles[1], [0, 2, 1]);
        assert_eq!(m.positions.len(), 3);
    }

    #[test]
    fn negative_zero_equals_positive_zero() {
        let (map, n) = weld_map_exact(&[[0.0, -0.0, 1.0], [-0.0, 0.0, 1.0], [0.0, 0.0, -1.0]]);
        assert_eq!(map, vec![0, 0, 1]);
        assert_eq!(n, 2);
    }
}
