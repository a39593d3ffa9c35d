//! Connected components of a mesh.
//!
//! Components are edge-connected (two triangles are in one component when they share an
//! edge), so two solids touching at a single vertex are two components. O(n) expected.

use crate::topology::{shell_labels, EdgeTable};
use crate::Mesh;

/// Triangles of each edge-connected component, components ordered by their first triangle.
pub fn face_components(mesh: &Mesh) -> Vec<Vec<u32>> {
    let edges = EdgeTable::new(mesh);
    let (labels, n) = shell_labels(mesh, &edges);
    let mut out = vec![Vec::new(); n];
    for (t, &l) in labels.iter().enumerate() {
        out[l as usize].push(t as u32);
    }
    out
}

/// Splits a mesh into one mesh per component (vertices compacted, tags carried).
pub fn split_components(mesh: &Mesh) -> Vec<Mesh> {
    face_components(mesh)
        .iter()
        .map(|tris| {
            let t: Vec<usize> = tris.iter().map(|&t| t as usize).collect();
            mesh.submesh(&t)
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::demo;

    #[test]
    fn two_cubes_two_components() {
        let mut m = demo::cube(1.0);
        let mut b = demo::cube(1.0);
        b.translate([5.0, 0.0, 0.0]);
        m.append(&b);
        let parts = split_components(&m);
        assert_eq!(parts.len(), 2);
        assert!(parts.iter().all(|p| (p.volume() - 1.0).abs() < 1e-12));
    }
}
