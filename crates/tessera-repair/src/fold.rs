//! Does a hole fill cross itself? An exact test over the pairs of a fill's triangles, for the
//! fallback fills ([`crate::holes`]: minimal area, advancing front), which — unlike the CDT
//! of a simple projection — can fold over themselves on a twisted loop.
//!
//! Two triangles of one fill *cross* when they have a point in common beyond the vertices and
//! the edge they share (by index or by position: repair's sheet copies share positions); the
//! pair test is [`tessera_mesh::crossing::triangles_cross`] (exact predicates). A triangle
//! with two corners at one position is a segment and crosses nothing.
//!
//! Complexity: O(k²) box tests for a fill of k triangles, and O(1) predicates per pair whose
//! boxes overlap.

use tessera_mesh::crossing::triangles_cross;

/// Whether the fill `tris` (indices into `pos`) crosses itself (see the module docs).
///
/// ```
/// use tessera_repair::fold::crosses_itself;
/// let pos = vec![[0.0, 0.0, 0.0], [2.0, 0.0, 0.0], [0.0, 2.0, 0.0], [0.5, 0.5, -1.0],
///                [0.5, 0.5, 1.0], [3.0, 3.0, 0.0]];
/// // two triangles piercing each other
/// assert!(crosses_itself(&pos, &[[0, 1, 2], [3, 4, 5]]));
/// // a flat square in two triangles
/// let sq = vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [1.0, 1.0, 0.0], [0.0, 1.0, 0.0]];
/// assert!(!crosses_itself(&sq, &[[0, 1, 2], [0, 2, 3]]));
/// ```
pub fn crosses_itself(pos: &[[f64; 3]], tris: &[[u32; 3]]) -> bool {
    let boxes: Vec<([f64; 3], [f64; 3])> = tris
        .iter()
        .map(|t| {
            let mut lo = [f64::INFINITY; 3];
            let mut hi = [f64::NEG_INFINITY; 3];
            for &v in t {
                let p = pos[v as usize];
                for k in 0..3 {
                    lo[k] = lo[k].min(p[k]);
                    hi[k] = hi[k].max(p[k]);
                }
            }
            (lo, hi)
        })
        .collect();
    // a triangle with two corners at one position (a loop passing twice through a point
    // repair split) is a segment: it has no interior to cross with
    let flat: Vec<bool> = tris
        .iter()
        .map(|t| {
            let p = t.map(|v| pos[v as usize]);
            p[0] == p[1] || p[1] == p[2] || p[2] == p[0]
        })
        .collect();
    for i in 0..tris.len() {
        if flat[i] {
            continue;
        }
        for j in i + 1..tris.len() {
            if flat[j] {
                continue;
            }
            let (a, b) = (boxes[i], boxes[j]);
            if (0..3).any(|k| a.1[k] < b.0[k] || b.1[k] < a.0[k]) {
                continue;
            }
            if triangles_cross(pos, tris[i], tris[j]) {
                return true;
            }
        }
    }
    false
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_fold_along_a_shared_edge_crosses() {
        // two triangles on the edge 0-1, both on the +y side, in one plane
        let pos = vec![
            [0.0, 0.0, 0.0],
            [2.0, 0.0, 0.0],
            [1.0, 1.0, 0.0],
            [1.0, 2.0, 0.0],
        ];
        assert!(crosses_itself(&pos, &[[0, 1, 2], [1, 0, 3]]));
        // the same, the second on the -y side: a flat pair, no fold
        let mut flat = pos.clone();
        flat[3] = [1.0, -2.0, 0.0];
        assert!(!crosses_itself(&flat, &[[0, 1, 2], [1, 0, 3]]));
        // a hinge out of the plane: no fold
        let mut hinge = pos;
        hinge[3] = [1.0, 1.0, 1.0];
        assert!(!crosses_itself(&hinge, &[[0, 1, 2], [1, 0, 3]]));
    }

    #[test]
    fn triangles_sharing_a_vertex() {
        let v = [0.0, 0.0, 0.0];
        // two triangles of a fan in one plane, apart but for the vertex
        let pos = vec![
            v,
            [1.0, 0.0, 0.0],
            [1.0, 1.0, 0.0],
            [0.0, 1.0, 0.0],
            [-1.0, 1.0, 0.0],
        ];
        assert!(!crosses_itself(&pos, &[[0, 1, 2], [0, 3, 4]]));
        // a fan of three around the vertex (the middle one shares edges with both)
        assert!(!crosses_itself(&pos, &[[0, 1, 2], [0, 2, 3], [0, 3, 4]]));
        // overlapping wedges in one plane
        let pos = vec![
            v,
            [2.0, 0.0, 0.0],
            [2.0, 1.0, 0.0],
            [2.0, 0.5, 0.0],
            [1.0, 2.0, 0.0],
        ];
        assert!(crosses_itself(&pos, &[[0, 1, 2], [0, 3, 4]]));
        // one pierces the other away from the vertex
        let pos = vec![
            v,
            [2.0, 0.0, 0.0],
            [0.0, 2.0, 0.0],
            [1.0, 0.2, -1.0],
            [0.2, 1.0, 1.0],
        ];
        assert!(crosses_itself(&pos, &[[0, 1, 2], [0, 3, 4]]));
        // meeting only at the vertex, in different planes
        let pos = vec![
            v,
            [2.0, 0.0, 0.0],
            [0.0, 2.0, 0.0],
            [1.0, 0.2, 1.0],
            [0.2, 1.0, 1.0],
        ];
        assert!(!crosses_itself(&pos, &[[0, 1, 2], [0, 3, 4]]));
    }

    #[test]
    fn disjoint_and_touching_triangles() {
        let pos = vec![
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [0.0, 1.0, 0.0],
            [0.0, 0.0, 1.0],
            [1.0, 0.0, 1.0],
            [0.0, 1.0, 1.0],
            // a vertex exactly on the first triangle's edge
            [0.5, 0.5, 0.0],
            [0.5, 0.5, 1.0],
            [1.0, 1.0, 1.0],
        ];
        assert!(!crosses_itself(&pos, &[[0, 1, 2], [3, 4, 5]]));
        assert!(crosses_itself(&pos, &[[0, 1, 2], [6, 7, 8]]));
    }
}
