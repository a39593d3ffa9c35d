//! The mesh as a file with `f32` coordinates (STL, 3MF, GLB) holds it: positions rounded to
//! `f32`, bit-identical vertices welded, triangles that rounding made degenerate dropped, and
//! the opposite pairs such a collapse leaves cancelled. What the writers write and what the
//! "closed as written" checks read.
//!
//! **Invariant.** The result's triangles are exactly the input's, renumbered onto the welded
//! rounded vertices, minus the dropped ones (reported in order). **Complexity.** O(V + T)
//! expected (hashing), plus a sort-free pass over the triangles at welded vertices.

use crate::topology::is_degenerate;
use crate::weld::weld_map_exact;
use crate::Mesh;

impl Mesh {
    /// The mesh as a file with `f32` coordinates (STL, 3MF, GLB) will hold it: positions
    /// rounded to `f32`, bit-identical vertices welded, and the triangles that rounding made
    /// degenerate (a repeated vertex) dropped, and pairs of opposite triangles on the same
    /// three vertices that such a collapse leaves cancelled (only at vertices that rounding
    /// welded: a pair the mesh already had stays). Cut points a hair away from a
    /// mesh vertex collapse onto it this way instead of leaving zero-area slivers in the file.
    /// Returns the mesh and the number of triangles dropped.
    pub fn quantized_f32(&self) -> (Mesh, usize) {
        let (m, kept) = self.quantized_f32_kept();
        let dropped = self.triangles.len() - kept.len();
        (m, dropped)
    }

    /// [`Mesh::quantized_f32`] with, for each triangle of the result, the index of the
    /// triangle of `self` it comes from (increasing; the triangles missing from the list are
    /// the ones rounding dropped).
    pub fn quantized_f32_kept(&self) -> (Mesh, Vec<usize>) {
        let rounded: Vec<[f64; 3]> = self
            .positions
            .iter()
            .map(|p| p.map(|c| c as f32 as f64))
            .collect();
        let (map, nkept) = weld_map_exact(&rounded);
        let merged = self.positions.len() - nkept;
        let mut positions = vec![[0.0; 3]; nkept];
        let mut set = vec![false; nkept];
        for (i, &m) in map.iter().enumerate() {
            if !set[m as usize] {
                set[m as usize] = true;
                positions[m as usize] = rounded[i];
            }
        }
        drop(set);
        drop(rounded);
        let m = Mesh {
            positions,
            triangles: self
                .triangles
                .iter()
                .map(|t| t.map(|v| map[v as usize]))
                .collect(),
            face_tags: self.face_tags.clone(),
        };
        let before = m.triangles.len();
        let mut drop: Vec<bool> = m.triangles.iter().map(is_degenerate).collect();
        if merged > 0 {
            // Collapsing a short edge can leave two triangles on the same three vertices with
            // opposite orientation (a zero-volume fin): they cancel, which keeps the mesh closed.
            // Only triangles at a welded vertex (one that several vertices rounded onto) can
            // have become such a pair, so only they are looked at.
            let mut members = vec![0u8; nkept];
            for &v in &map {
                members[v as usize] = members[v as usize].saturating_add(1);
            }
            let mut seen: rustc_hash::FxHashMap<[u32; 3], Vec<(usize, bool)>> =
                rustc_hash::FxHashMap::default();
            for (t, tri) in m.triangles.iter().enumerate() {
                if drop[t] || tri.iter().all(|&v| members[v as usize] < 2) {
                    continue;
                }
                let mut k = *tri;
                // parity of the sorting permutation = orientation
                let mut odd = false;
                for i in 0..3 {
                    for j in 0..2 - i {
                        if k[j] > k[j + 1] {
                            k.swap(j, j + 1);
                            odd = !odd;
                        }
                    }
                }
                seen.entry(k).or_default().push((t, odd));
            }
            for uses in seen.values().filter(|u| u.len() > 1) {
                let (mut pos, mut neg): (Vec<usize>, Vec<usize>) = (Vec::new(), Vec::new());
                for &(t, odd) in uses {
                    if odd {
                        neg.push(t);
                    } else {
                        pos.push(t);
                    }
                }
                for (a, b) in pos.iter().zip(neg.iter()) {
                    drop[*a] = true;
                    drop[*b] = true;
                }
            }
        }
        let keep: Vec<usize> = (0..m.triangles.len()).filter(|&t| !drop[t]).collect();
        if keep.len() == before {
            return (m, keep);
        }
        let out = m.submesh(&keep);
        (out, keep)
    }
}
