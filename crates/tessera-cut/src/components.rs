//! The connected components of a cell (through shared vertices), after splitting the cut
//! vertices where a cell's parts touch only at one ([`unpinch_cap_vertices`]); a component
//! with negative volume (a cavity) joins the smallest positive component around it.
//!
//! Guarantee: every face of the cell is in exactly one component, with its provenance and
//! tag; each component gets a compact vertex array. Complexity: O(n α(n)) for the union-find
//! plus O(C log C) for the C cap triangles' fans; the cavity search is O(k²) point-in-solid
//! tests for k components (k is small).

use crate::engine::{compact, Work};
use crate::origin::OriginCode;
use rayon::prelude::*;
use tessera_mesh::Mesh;

/// Faces, provenance and tags of one component.
type Component = (Vec<[u32; 3]>, Vec<OriginCode>, Option<Vec<u32>>);

/// Gives each fan of a cap vertex after the first its own copy of the vertex. A cut can leave
/// a cell whose parts touch only at a vertex on the cutting surface (a cross-section of two
/// loops touching at a vertex, with the parts apart elsewhere): with the vertex split, the
/// component search below sees them apart, and no piece keeps a pinched vertex there. Only
/// cap vertices whose cap triangles form more than one fan are examined (only they can be
/// pinched by the cut; a pinch of the input elsewhere stays as it was): O(C log C) for the C
/// cap triangles, plus one pass over the cell when there is such a vertex.
fn unpinch_cap_vertices(w: &mut Work) {
    let mesh = &mut w.mesh;
    // Fans among the cap triangles alone first: a vertex can be pinched by the cut only where
    // its cap triangles form more than one fan (loops touching there). Usually none, and the
    // whole cell is not read.
    let mut cap_corners: Vec<(u32, u32, u8)> = Vec::new();
    for (f, o) in w.origins.iter().enumerate() {
        if o.is_cap() {
            let t = mesh.triangles[f];
            cap_corners.extend((0..3).map(|k| (t[k], f as u32, k as u8)));
        }
    }
    let suspects: rustc_hash::FxHashSet<u32> = fans_by_vertex(&mesh.triangles, cap_corners)
        .chunk_by(|a, b| a.0 .0 == b.0 .0)
        .filter(|g| g.iter().any(|c| c.1 != 0))
        .map(|g| g[0].0 .0)
        .collect();
    if suspects.is_empty() {
        return;
    }
    // All corners at the suspects, their fans over the whole cell, and a copy of the vertex
    // for each fan after the first.
    let corners: Vec<(u32, u32, u8)> = mesh
        .triangles
        .iter()
        .enumerate()
        .flat_map(|(f, t)| (0..3).map(move |k| (t[k], f as u32, k as u8)))
        .filter(|c| suspects.contains(&c.0))
        .collect();
    let fans = fans_by_vertex(&mesh.triangles, corners);
    for group in fans.chunk_by(|a, b| a.0 .0 == b.0 .0) {
        let v = group[0].0 .0;
        // (fan, its copy of v)
        let mut copy_of: Vec<(usize, u32)> = Vec::new();
        for &((_, f, k), fan) in group {
            if fan == 0 {
                continue;
            }
            let id = match copy_of.iter().find(|x| x.0 == fan) {
                Some(x) => x.1,
                None => {
                    let id = mesh.positions.len() as u32;
                    mesh.positions.push(mesh.positions[v as usize]);
                    copy_of.push((fan, id));
                    id
                }
            };
            mesh.triangles[f as usize][k as usize] = id;
        }
    }
}

/// Sorts corners `(vertex, face, slot)` (so each vertex's corners are adjacent) and gives each
/// its fan at its vertex: 0 for the fan of the vertex's first corner, and the same number for
/// corners joined by shared edges (corner i's outgoing edge is corner j's incoming one).
fn fans_by_vertex(
    tris: &[[u32; 3]],
    mut corners: Vec<(u32, u32, u8)>,
) -> Vec<((u32, u32, u8), usize)> {
    corners.sort_unstable();
    let next = |c: &(u32, u32, u8)| tris[c.1 as usize][(c.2 as usize + 1) % 3];
    let prev = |c: &(u32, u32, u8)| tris[c.1 as usize][(c.2 as usize + 2) % 3];
    let mut out = Vec::with_capacity(corners.len());
    for group in corners.chunk_by(|a, b| a.0 == b.0) {
        // the smaller root wins, so the fan of the first corner is numbered 0
        let mut fan = tessera_mesh::topology::UnionFind::new(group.len());
        for (i, a) in group.iter().enumerate() {
            for (j, b) in group.iter().enumerate() {
                if i != j && next(a) == prev(b) {
                    fan.union(i as u32, j as u32);
                }
            }
        }
        for (i, c) in group.iter().enumerate() {
            out.push((*c, fan.find(i as u32) as usize));
        }
    }
    out
}

/// Connected components of a cell (through shared vertices).
pub(crate) fn split_components(mut w: Work) -> Vec<(Mesh, Vec<OriginCode>)> {
    unpinch_cap_vertices(&mut w);
    let nv = w.mesh.positions.len();
    let mut uf = tessera_mesh::topology::UnionFind::new(nv);
    for t in &w.mesh.triangles {
        uf.union(t[0], t[1]);
        uf.union(t[0], t[2]);
    }
    // Component numbers by first face, through a dense root -> component map (no hashing).
    let mut comp: Vec<u32> = vec![u32::MAX; nv];
    let mut sizes: Vec<usize> = Vec::new();
    for t in &w.mesh.triangles {
        let r = uf.find(t[0]) as usize;
        if comp[r] == u32::MAX {
            comp[r] = sizes.len() as u32;
            sizes.push(0);
        }
        sizes[comp[r] as usize] += 1;
    }
    let nc = sizes.len();
    if nc <= 1 {
        return vec![(w.mesh, w.origins)];
    }
    // The largest component stays in the cell's arrays (moved down in place); the others are
    // copied out, so the split holds the smaller components twice, not the whole cell.
    let big = (0..nc)
        .max_by_key(|&c| (sizes[c], usize::MAX - c))
        .unwrap_or(0);
    let Work {
        mesh:
            Mesh {
                mut positions,
                mut triangles,
                face_tags: mut tags,
            },
        mut origins,
        ..
    } = w;
    let mut out: Vec<Component> = sizes
        .iter()
        .enumerate()
        .map(|(c, &n)| {
            let n = if c == big { 0 } else { n };
            (
                Vec::with_capacity(n),
                Vec::with_capacity(n),
                tags.as_ref().map(|_| Vec::with_capacity(n)),
            )
        })
        .collect();
    let mut keep = 0;
    for f in 0..triangles.len() {
        let t = triangles[f];
        let c = comp[uf.find(t[0]) as usize] as usize;
        if c == big {
            triangles[keep] = t;
            origins[keep] = origins[f];
            if let Some(tg) = tags.as_mut() {
                tg[keep] = tg[f];
            }
            keep += 1;
        } else {
            let o = &mut out[c];
            o.0.push(t);
            o.1.push(origins[f]);
            if let (Some(dst), Some(src)) = (o.2.as_mut(), tags.as_ref()) {
                dst.push(src[f]);
            }
        }
    }
    triangles.truncate(keep);
    origins.truncate(keep);
    if let Some(tg) = tags.as_mut() {
        tg.truncate(keep);
    }
    drop(uf);
    // The smaller components get their own compact vertex arrays (in parallel) ...
    let mut comps: Vec<(Mesh, Vec<OriginCode>, f64)> = out
        .into_par_iter()
        .enumerate()
        .filter(|(c, _)| *c != big)
        .map(|(_, (mut faces, orig, tags))| {
            let positions = compact(&mut faces, nv, |v| positions[v as usize]);
            let mesh = Mesh {
                positions,
                triangles: faces,
                face_tags: tags,
            };
            (mesh, orig, 0.0)
        })
        .collect();
    // ... then the largest one compacts the cell's vertex array in place, in index order
    // (which is its first-use order: the cell's vertices are numbered by first use and each
    // belongs to one component).
    let map = &mut comp;
    map.fill(u32::MAX);
    for t in &triangles {
        for &v in t {
            map[v as usize] = 0;
        }
    }
    let mut k = 0u32;
    for v in 0..nv {
        if map[v] == 0 {
            map[v] = k;
            positions[k as usize] = positions[v];
            k += 1;
        }
    }
    positions.truncate(k as usize);
    positions.shrink_to_fit();
    for t in &mut triangles {
        for v in t.iter_mut() {
            *v = map[*v as usize];
        }
    }
    drop(comp);
    let main = Mesh {
        positions,
        triangles,
        face_tags: tags,
    };
    comps.insert(big.min(comps.len()), (main, origins, 0.0));
    // Volumes (signs find cavities), each over its own compact vertex array.
    comps
        .par_iter_mut()
        .for_each(|c| c.2 = tessera_mesh::mesh::volume_of(&c.0.positions, &c.0.triangles));
    // Cavities: a component with negative volume (an inward-facing shell, e.g. the hollow
    // left by a sphere cut inside the model, or a cavity of the input) belongs to the
    // smallest positive component around it, not to a piece of its own.
    if comps.iter().any(|c| c.2 < 0.0) && comps.iter().any(|c| c.2 > 0.0) {
        let mut target: Vec<Option<usize>> = vec![None; comps.len()];
        for (c, comp) in comps.iter().enumerate() {
            if comp.2 >= 0.0 {
                continue;
            }
            let p = comp.0.positions[comp.0.triangles[0][0] as usize];
            let mut best: Option<(f64, usize)> = None;
            for (o, other) in comps.iter().enumerate() {
                let w = other.2;
                if w <= 0.0 || best.is_some_and(|b| b.0 <= w) {
                    continue;
                }
                let m = &other.0;
                if tessera_mesh::inside::contains_in(&m.positions, &m.triangles, p) == Some(true) {
                    best = Some((w, o));
                }
            }
            target[c] = best.map(|b| b.1);
        }
        for c in 0..comps.len() {
            if let Some(o) = target[c] {
                let (cavity, orig, _) =
                    std::mem::replace(&mut comps[c], (Mesh::default(), Vec::new(), 0.0));
                let host = &mut comps[o];
                let shift = host.0.positions.len() as u32;
                host.0.positions.extend(cavity.positions);
                host.0
                    .triangles
                    .extend(cavity.triangles.iter().map(|t| t.map(|v| v + shift)));
                host.1.extend(orig);
                if let (Some(dst), Some(src)) = (host.0.face_tags.as_mut(), cavity.face_tags) {
                    dst.extend(src);
                }
            }
        }
        comps.retain(|c| !c.0.triangles.is_empty());
    }
    comps.into_iter().map(|(m, o, _)| (m, o)).collect()
}
