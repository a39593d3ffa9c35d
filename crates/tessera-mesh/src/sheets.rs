//! Non-manifold sheets: split edges used by more than two triangles and pinched vertices
//! into 2-manifold sheets, re-stitching the sheets where their orientation allows.
//!
//! Edges: the triangles around an edge used by m > 2 triangles are sorted by the angle of
//! their third vertex about the edge. A triangle that runs the edge from its smaller to its
//! larger vertex has its solid side towards decreasing angle, so it is paired with its
//! predecessor in angular order when that one runs the edge the other way: each pair bounds
//! one solid wedge, which keeps two solids that touch along an edge apart instead of joining
//! them through it. Uses left over are then re-stitched: any remaining pair of opposite
//! directions is joined (angular order first). Uses left after that become boundary edges
//! (a hole for [`crate::holes`] to fill).
//!
//! Vertices: the corners of the triangles are joined across every edge used by two triangles
//! and across every pair chosen above; a vertex whose corners form several groups (several
//! fans: a pinched vertex, or the end of a split edge) gets one copy of its position per
//! extra group. Nothing moves: copies share the position exactly.
//!
//! Guarantee: afterwards every edge (by vertex index) is used by at most two triangles and
//! every vertex's triangles form one edge-connected fan. The triangles are unchanged except
//! for the indices of split vertices. Two sheets that touch still share positions: the
//! written-piece check (`tessera-cut`'s `written`) keeps them apart as separate pieces, and
//! [`crate::pinch`] gives their copies distinct positions. (Repair's sheet step; it lives
//! here so that the pinch separation, below repair, can split an edge the cut left on four
//! triangles; `tessera_repair::sheets` re-exports it.)
//! Complexity: O(n) expected for n triangles (a corner union-find), plus O(m log m) per
//! non-manifold edge with m uses.

use crate::topology::{EdgeTable, UnionFind};
use crate::vec3::{cross, dot, sub};
use crate::Mesh;
use rustc_hash::FxHashMap;

/// What [`split_sheets`] did.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct SheetSplit {
    /// Edges used by more than two triangles that were split into sheets.
    pub edges_split: usize,
    /// Pairs of triangles joined along a split edge only by re-stitching (their wedge holds
    /// no solid by orientation, but the directions allowed joining them).
    pub restitched: usize,
    /// Edge uses left without a partner (they become boundary edges).
    pub unpaired: usize,
    /// Vertex copies added (a pinched vertex or a split edge's end gets one per extra fan).
    pub vertices_added: usize,
}

/// Splits non-manifold edges and vertices in place (see the module docs).
///
/// ```
/// use tessera_mesh::{demo, topology::TopologyReport};
/// // two cubes sharing an edge, welded: four triangles on that edge
/// let mut m = demo::cube(10.0);
/// let mut b = demo::cube(10.0);
/// b.translate([10.0, 10.0, 0.0]);
/// m.append(&b);
/// tessera_mesh::weld::weld(&mut m, None);
/// assert_eq!(TopologyReport::of(&m).nonmanifold_edges, 1);
/// let s = tessera_mesh::sheets::split_sheets(&mut m);
/// assert_eq!(s.edges_split, 1);
/// let r = TopologyReport::of(&m);
/// assert!(r.closed && r.nonmanifold_vertices == 0 && r.shells == 2);
/// ```
pub fn split_sheets(mesh: &mut Mesh) -> SheetSplit {
    let mut out = SheetSplit::default();
    let nt = mesh.triangles.len();
    let edges = EdgeTable::new(mesh);
    let corner = |e: u32, lo_end: bool| -> u32 {
        let (t, k, rev) = (e >> 3, (e >> 1) & 3, e & 1);
        // edge k runs from corner k to corner k + 1; rev = 1 when it runs hi -> lo
        let at_lo = if rev == 0 { k } else { (k + 1) % 3 };
        let at_hi = if rev == 0 { (k + 1) % 3 } else { k };
        3 * t + if lo_end { at_lo } else { at_hi }
    };
    let mut corners = UnionFind::new(3 * nt);
    let pos = &mesh.positions;
    let tris = &mesh.triangles;
    edges.for_each_edge(|lo, hi, uses| {
        if uses.len() <= 2 {
            for w in uses.windows(2) {
                corners.union(corner(w[0].1, true), corner(w[1].1, true));
                corners.union(corner(w[0].1, false), corner(w[1].1, false));
            }
            return;
        }
        out.edges_split += 1;
        let (a, b) = (pos[lo as usize], pos[hi as usize]);
        let d = sub(b, a);
        let dn = dot(d, d).sqrt();
        let d = [d[0] / dn, d[1] / dn, d[2] / dn];
        let t0 = if d[0].abs() < 0.9 {
            [1.0, 0.0, 0.0]
        } else {
            [0.0, 1.0, 0.0]
        };
        let u = cross(d, t0);
        let un = dot(u, u).sqrt();
        let u = [u[0] / un, u[1] / un, u[2] / un];
        let v = cross(d, u);
        let mut around: Vec<(f64, u32)> = uses
            .iter()
            .map(|&(_, e)| {
                let tri = tris[(e >> 3) as usize];
                let c = (tri[0] as u64 + tri[1] as u64 + tri[2] as u64 - lo as u64 - hi as u64)
                    as usize;
                let w = sub(pos[c], a);
                (dot(w, v).atan2(dot(w, u)), e)
            })
            .collect();
        around.sort_by(|x, y| x.0.total_cmp(&y.0).then(x.1.cmp(&y.1)));
        let m = around.len();
        let mut paired = vec![false; m];
        let join = |i: usize, j: usize, corners: &mut UnionFind| {
            corners.union(corner(around[i].1, true), corner(around[j].1, true));
            corners.union(corner(around[i].1, false), corner(around[j].1, false));
        };
        // forward uses (rev = 0) pair with their reversed predecessor: one solid wedge each
        for i in 0..m {
            let j = (i + m - 1) % m;
            if around[i].1 & 1 == 0 && around[j].1 & 1 == 1 && !paired[i] && !paired[j] {
                paired[i] = true;
                paired[j] = true;
                join(i, j, &mut corners);
            }
        }
        // re-stitch what is left where the directions are opposite
        for i in 0..m {
            if paired[i] || around[i].1 & 1 != 0 {
                continue;
            }
            if let Some(j) = (1..m)
                .map(|s| (i + m - s) % m)
                .find(|&j| !paired[j] && around[j].1 & 1 == 1)
            {
                paired[i] = true;
                paired[j] = true;
                join(i, j, &mut corners);
                out.restitched += 1;
            }
        }
        out.unpaired += paired.iter().filter(|p| !**p).count();
    });
    // One vertex per corner group: the first group of a vertex keeps its index.
    let mut first_root: Vec<u32> = vec![u32::MAX; mesh.positions.len()];
    let mut extra: FxHashMap<u32, u32> = FxHashMap::default();
    let mut new_tris = mesh.triangles.clone();
    for (t, tri) in mesh.triangles.iter().enumerate() {
        if crate::topology::is_degenerate(tri) {
            continue;
        }
        for (k, &vtx) in tri.iter().enumerate() {
            let root = corners.find((3 * t + k) as u32);
            let f = &mut first_root[vtx as usize];
            if *f == u32::MAX {
                *f = root;
            } else if *f != root {
                let idx = *extra.entry(root).or_insert_with(|| {
                    mesh.positions.push(mesh.positions[vtx as usize]);
                    out.vertices_added += 1;
                    (mesh.positions.len() - 1) as u32
                });
                new_tris[t][k] = idx;
            }
        }
    }
    mesh.triangles = new_tris;
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{demo, topology::TopologyReport};

    #[test]
    fn cubes_sharing_a_vertex_become_two_closed_shells() {
        let mut m = demo::cube(10.0);
        let mut b = demo::cube(10.0);
        b.translate([10.0, 10.0, 10.0]);
        m.append(&b);
        crate::weld::weld(&mut m, None);
        let r = TopologyReport::of(&m);
        assert_eq!((r.nonmanifold_edges, r.nonmanifold_vertices), (0, 1));
        let s = split_sheets(&mut m);
        assert_eq!((s.edges_split, s.vertices_added), (0, 1));
        let r = TopologyReport::of(&m);
        assert!(r.closed && r.nonmanifold_vertices == 0, "{r:?}");
        assert!((m.volume() - 2000.0).abs() < 1e-9);
    }

    #[test]
    fn clean_mesh_is_untouched() {
        let mut m = demo::sphere(5.0, 12);
        let before = m.clone();
        assert_eq!(split_sheets(&mut m), SheetSplit::default());
        assert_eq!(m, before);
    }

    #[test]
    fn three_sheets_on_one_edge_leave_one_boundary_use() {
        // a cube plus one extra triangle hanging off one of its edges (a fin)
        let mut m = demo::cube(10.0);
        let edge = (m.triangles[0][0], m.triangles[0][1]);
        let n = m.positions.len() as u32;
        let p = m.positions[edge.0 as usize];
        m.positions.push([p[0] - 5.0, p[1] - 5.0, p[2] - 5.0]);
        m.triangles.push([edge.0, edge.1, n]);
        let s = split_sheets(&mut m);
        assert_eq!((s.edges_split, s.unpaired), (1, 1));
        let r = TopologyReport::of(&m);
        assert_eq!(r.nonmanifold_edges, 0);
        assert_eq!(r.nonmanifold_vertices, 0);
    }
}
