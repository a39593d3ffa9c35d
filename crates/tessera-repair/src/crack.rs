//! Cracks: boundary vertices a hair apart welded with a tolerance chosen from the mesh.
//!
//! When an exact weld leaves boundary edges, the vertices on those edges are welded to each
//! other (never to interior vertices) within `tol = min(1e-5 × bbox diagonal, ¼ × shortest
//! non-degenerate edge)`, so no edge of the model collapses. The weld is kept only when it
//! lowers the number of boundary edges without adding a non-manifold edge; otherwise the
//! mesh is left exactly as it was.
//!
//! Guarantee: only boundary vertices move, each onto another boundary vertex within `tol`;
//! triangles that the weld makes degenerate are dropped (and counted). Complexity: O(n)
//! expected (one edge table, a grid weld of the boundary vertices, one more edge table).

use tessera_mesh::topology::{is_degenerate, EdgeTable};
use tessera_mesh::vec3::{dot, sub};
use tessera_mesh::Mesh;

/// The tolerance [`close_cracks`] uses for `mesh`: 1e-5 of the bounding-box diagonal, at
/// most a quarter of the shortest non-degenerate edge (`None` for an empty mesh).
pub fn crack_tolerance(mesh: &Mesh) -> Option<f64> {
    let diag = mesh.bbox().diagonal();
    let mut shortest = f64::INFINITY;
    for t in 0..mesh.triangles.len() {
        let c = mesh.corners(t);
        for k in 0..3 {
            let d = sub(c[k], c[(k + 1) % 3]);
            let l = dot(d, d);
            if l > 0.0 && l < shortest {
                shortest = l;
            }
        }
    }
    let tol = (1e-5 * diag).min(0.25 * shortest.sqrt());
    (tol.is_finite() && tol > 0.0).then_some(tol)
}

/// What [`close_cracks`] did.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct CrackWeld {
    /// The tolerance used (mm).
    pub tolerance: f64,
    /// Vertices merged.
    pub welded: usize,
    /// Boundary edges closed (before minus after).
    pub edges_closed: usize,
    /// Triangles the weld made degenerate, dropped.
    pub degenerate_removed: usize,
}

fn counts(mesh: &Mesh) -> (usize, usize, Vec<bool>) {
    let edges = EdgeTable::new(mesh);
    let (mut boundary, mut nonmanifold) = (0, 0);
    let mut on = vec![false; mesh.positions.len()];
    edges.for_each_edge(|lo, hi, uses| match uses.len() {
        1 => {
            boundary += 1;
            on[lo as usize] = true;
            on[hi as usize] = true;
        }
        2 => {}
        _ => nonmanifold += 1,
    });
    (boundary, nonmanifold, on)
}

/// Welds boundary vertices within [`crack_tolerance`] when that closes boundary edges
/// (see the module docs); `None` when nothing was changed.
///
/// ```
/// use tessera_mesh::{demo, topology::TopologyReport};
/// let mut m = demo::cube(10.0);
/// // a crack: the cube's corner 0 listed a second time, 1e-6 mm off, for one triangle
/// let p = m.positions[0];
/// m.positions.push([p[0] + 1e-6, p[1], p[2]]);
/// let t = m.triangles.iter().position(|t| t.contains(&0)).unwrap();
/// for v in m.triangles[t].iter_mut() { if *v == 0 { *v = 8; } }
/// assert!(!TopologyReport::of(&m).closed);
/// let w = tessera_repair::crack::close_cracks(&mut m).unwrap();
/// assert_eq!(w.welded, 1);
/// assert!(TopologyReport::of(&m).closed);
/// ```
pub fn close_cracks(mesh: &mut Mesh) -> Option<CrackWeld> {
    let (b0, nm0, on) = counts(mesh);
    if b0 == 0 {
        return None;
    }
    let tol = crack_tolerance(mesh)?;
    let ids: Vec<u32> = (0..mesh.positions.len() as u32)
        .filter(|&v| on[v as usize])
        .collect();
    let pts: Vec<[f64; 3]> = ids.iter().map(|&v| mesh.positions[v as usize]).collect();
    let (map, _) = tessera_mesh::weld::weld_map_tolerance(&pts, tol);
    // boundary vertex ids[i] goes to ids[first vertex of its group]
    let mut first = vec![u32::MAX; pts.len()];
    let mut remap: Vec<u32> = (0..mesh.positions.len() as u32).collect();
    let mut welded = 0;
    for (i, &g) in map.iter().enumerate() {
        let f = &mut first[g as usize];
        if *f == u32::MAX {
            *f = ids[i];
        } else {
            remap[ids[i] as usize] = *f;
            welded += 1;
        }
    }
    if welded == 0 {
        return None;
    }
    let mut trial = mesh.clone();
    for t in &mut trial.triangles {
        for v in t.iter_mut() {
            *v = remap[*v as usize];
        }
    }
    let flags: Vec<bool> = trial.triangles.iter().map(|t| !is_degenerate(t)).collect();
    let degenerate = flags.iter().filter(|k| !**k).count();
    let mut i = 0;
    trial.triangles.retain(|_| {
        i += 1;
        flags[i - 1]
    });
    if let Some(tags) = &mut trial.face_tags {
        let mut i = 0;
        tags.retain(|_| {
            i += 1;
            flags[i - 1]
        });
    }
    let (b1, nm1, _) = counts(&trial);
    if b1 >= b0 || nm1 > nm0 {
        return None;
    }
    *mesh = trial;
    Some(CrackWeld {
        tolerance: tol,
        welded,
        edges_closed: b0 - b1,
        degenerate_removed: degenerate,
    })
}
