//! Input check: is the mesh closed and edge-manifold, so that every cross-section closes?
//!
//! Every directed edge `u → v` must occur exactly once and its twin `v → u` exactly once, and
//! no triangle may repeat a vertex. Implemented with a compressed adjacency (per source vertex)
//! instead of a hash map, checked in parallel: O(n) time, about 4 bytes per half-edge.

use rayon::prelude::*;
use tessera_mesh::Mesh;

/// What is wrong with an input mesh, counted.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct InputDefects {
    /// Directed edges without an opposite twin.
    pub boundary_edges: usize,
    /// Directed edges occurring more than once (non-manifold or inconsistently oriented).
    pub nonmanifold_edges: usize,
    /// Triangles with a repeated vertex index.
    pub degenerate_triangles: usize,
    /// Up to five defective edges (endpoint positions).
    pub examples: Vec<[[f64; 3]; 2]>,
}

impl InputDefects {
    /// True when nothing is wrong.
    pub fn is_clean(&self) -> bool {
        self.boundary_edges == 0 && self.nonmanifold_edges == 0 && self.degenerate_triangles == 0
    }
}

/// Checks closedness and edge-manifoldness (see module docs). Assumes valid indices.
pub fn input_defects(mesh: &Mesh) -> InputDefects {
    let nv = mesh.positions.len();
    let tris = &mesh.triangles;
    let mut deg = 0;
    let mut start = vec![0u32; nv + 1];
    for t in tris {
        if t[0] == t[1] || t[1] == t[2] || t[2] == t[0] {
            deg += 1;
        }
        for &v in t {
            start[v as usize + 1] += 1;
        }
    }
    for i in 0..nv {
        start[i + 1] += start[i];
    }
    let mut dst = vec![0u32; start[nv] as usize];
    {
        let mut fill: Vec<u32> = start[..nv].to_vec();
        for t in tris {
            for e in 0..3 {
                let (a, b) = (t[e] as usize, t[(e + 1) % 3]);
                dst[fill[a] as usize] = b;
                fill[a] += 1;
            }
        }
    }
    let out = |u: usize| &dst[start[u] as usize..start[u + 1] as usize];
    let (boundary, nonman, examples) = (0..nv)
        .into_par_iter()
        .with_min_len(2048)
        .fold(
            || (0usize, 0usize, Vec::new()),
            |mut acc, u| {
                let o = out(u);
                for (i, &v) in o.iter().enumerate() {
                    let dup = o[..i].contains(&v);
                    let twins = out(v as usize).iter().filter(|&&w| w as usize == u).count();
                    let bad = if dup {
                        acc.1 += 1;
                        true
                    } else if twins == 0 {
                        acc.0 += 1;
                        true
                    } else if twins > 1 {
                        acc.1 += 1;
                        true
                    } else {
                        false
                    };
                    if bad {
                        // keep the five smallest (u, v): deterministic whatever the order
                        acc.2.push((u as u32, v));
                        if acc.2.len() > 5 {
                            acc.2.sort_unstable();
                            acc.2.truncate(5);
                        }
                    }
                }
                acc
            },
        )
        .reduce(
            || (0, 0, Vec::new()),
            |mut a, b| {
                a.0 += b.0;
                a.1 += b.1;
                a.2.extend(b.2);
                a.2.sort_unstable();
                a.2.truncate(5);
                a
            },
        );
    InputDefects {
        boundary_edges: boundary,
        nonmanifold_edges: nonman,
        degenerate_triangles: deg,
        examples: examples
            .into_iter()
            .map(|(u, v)| [mesh.positions[u as usize], mesh.positions[v as usize]])
            .collect(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cube_is_clean_and_open_cube_is_not() {
        let m = tessera_mesh::demo::cube(1.0);
        assert!(input_defects(&m).is_clean());
        let mut o = m.clone();
        o.triangles.pop();
        let d = input_defects(&o);
        assert_eq!(d.boundary_edges, 3);
        assert!(!d.examples.is_empty());
        let mut f = m.clone();
        f.triangles[0].swap(1, 2);
        let d = input_defects(&f);
        assert!(d.nonmanifold_edges > 0 || d.boundary_edges > 0);
    }
}
