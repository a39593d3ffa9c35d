//! From the last step's cells to the pieces: each cell split into its connected components
//! ([`crate::components`]), each piece made closed as written ([`crate::written`]) or the cut
//! refused (a piece thinner than f32 precision merged into its neighbour, [`crate::sliver`]),
//! cell indices combined per set, the pieces ordered (by cell, then bounding-box
//! minimum and maximum, then size) and their neighbours found (pieces holding the same cap
//! triangle); pieces of zero-area triangles only are recognised ([`is_flat`]).
//!
//! Complexity: O(n) for the components (parallel per cell), O(p log p) for the order of p
//! pieces, O(c log c) for the c cap faces' neighbour search.

use crate::components::split_components;
use crate::engine::Work;
use crate::error::CutError;
use crate::pieces::Piece;
use crate::profile;
use crate::sliver::{merge_collapsed, Collapsed};
use crate::written;
use rayon::prelude::*;
use tessera_mesh::pinch::Separation;
use tessera_mesh::Mesh;

/// Splits cells into connected pieces, combines cell indices per set, orders the pieces and
/// finds their neighbours.
///
/// Unless `allow_open`, every piece is then made closed as written
/// ([`written::split_for_writing`]: sheets touching along an edge or at a vertex become
/// separate pieces, or one sheet touching itself has its copies moved apart), or the cut
/// fails with [`CutError::PieceNotClosed`]. Returns the pieces and what the moves did.
pub(crate) fn finalize(
    works: Vec<Work>,
    steps: &[(usize, u32)],
    nsets: usize,
    allow_open: bool,
) -> Result<(Vec<Piece>, Separation), CutError> {
    let mut prof = profile::Prof::new();
    type CellOut = (Vec<Piece>, Separation, Vec<Collapsed>);
    let per_cell: Vec<Result<CellOut, CutError>> = works
        .into_par_iter()
        .map(|w| {
            // mixed radix, first family of a set varying fastest
            let mut per_set = vec![0u32; nsets];
            let mut mult = vec![1u32; nsets];
            for (&c, &(s, cells)) in w.cells.iter().zip(steps) {
                per_set[s] = per_set[s].saturating_add(c.saturating_mul(mult[s]));
                mult[s] = mult[s].saturating_mul(cells);
            }
            let mut out = Vec::new();
            let mut note = Separation::default();
            let mut slivers = Vec::new();
            for (mesh, origins) in split_components(w) {
                let parts = if allow_open {
                    vec![(mesh, origins)]
                } else {
                    let b = mesh.bbox();
                    // a piece that may collapse once rounded is kept for a merge
                    let kept = tessera_mesh::topology::rounding_welds(&mesh)
                        .then(|| (mesh.clone(), origins.clone()));
                    match written::split_for_writing_noting(mesh, origins, &mut note) {
                        Ok(parts) => parts,
                        Err(defect) => {
                            let collapsed = defect.kind == written::PieceDefectKind::Collapsed;
                            let error = CutError::PieceNotClosed {
                                cell: per_set.clone(),
                                lo: tessera_mesh::fmt_point(b.min),
                                hi: tessera_mesh::fmt_point(b.max),
                                defect: Box::new(defect),
                            };
                            match kept {
                                Some((mesh, origins)) if collapsed => {
                                    slivers.push(Collapsed {
                                        mesh,
                                        origins,
                                        error,
                                    });
                                    continue;
                                }
                                _ => return Err(error),
                            }
                        }
                    }
                };
                out.extend(parts.into_iter().map(|(mesh, origins)| Piece {
                    mesh,
                    origins,
                    cell: per_set.clone(),
                    neighbors: Vec::new(),
                }));
            }
            Ok((out, note, slivers))
        })
        .collect();
    let mut pieces: Vec<Piece> = Vec::new();
    let mut separation = Separation::default();
    let mut slivers = Vec::new();
    for r in per_cell {
        let (p, note, s) = r?;
        pieces.extend(p);
        separation.absorb(&note);
        slivers.extend(s);
    }
    // pieces thinner than f32 precision join the neighbour they share their cap with
    merge_collapsed(&mut pieces, slivers, &mut separation)?;
    prof.lap("  components");
    let keyed: Vec<([f64; 3], [f64; 3])> = pieces
        .par_iter()
        .map(|p| {
            let b = p.mesh.bbox();
            (b.min, b.max)
        })
        .collect();
    let mut idx: Vec<usize> = (0..pieces.len()).collect();
    let lex = |a: &[f64; 3], b: &[f64; 3]| {
        a[0].total_cmp(&b[0])
            .then(a[1].total_cmp(&b[1]))
            .then(a[2].total_cmp(&b[2]))
    };
    idx.sort_by(|&i, &j| {
        pieces[i]
            .cell
            .cmp(&pieces[j].cell)
            .then(lex(&keyed[i].0, &keyed[j].0))
            .then(lex(&keyed[i].1, &keyed[j].1))
            .then(
                pieces[i]
                    .mesh
                    .triangles
                    .len()
                    .cmp(&pieces[j].mesh.triangles.len()),
            )
    });
    let mut slots: Vec<Option<Piece>> = pieces.drain(..).map(Some).collect();
    let mut pieces: Vec<Piece> = idx.iter().filter_map(|&i| slots[i].take()).collect();

    prof.lap("  order");
    // Neighbours: pieces holding the same cap triangle (same corner positions). Cap faces are
    // listed by a hash of their sorted corners (16 bytes each), sorted, and runs of equal
    // hashes compared exactly.
    let corners = |pi: u32, f: u32| -> [[f64; 3]; 3] {
        let p = &pieces[pi as usize];
        let t = p.mesh.triangles[f as usize];
        let mut c = [
            p.mesh.positions[t[0] as usize],
            p.mesh.positions[t[1] as usize],
            p.mesh.positions[t[2] as usize],
        ];
        c.sort_by(|a, b| lex(a, b));
        c
    };
    let mut listed: Vec<(u64, u32, u32)> = pieces
        .par_iter()
        .enumerate()
        .flat_map_iter(|(pi, p)| {
            p.origins
                .iter()
                .enumerate()
                .filter(|(_, o)| o.is_cap())
                .map(move |(f, _)| (pi as u32, f as u32))
        })
        .map(|(pi, f)| {
            let mut h = rustc_hash::FxHasher::default();
            for c in corners(pi, f) {
                for x in c {
                    std::hash::Hasher::write_u64(&mut h, x.to_bits());
                }
            }
            (std::hash::Hasher::finish(&h), pi, f)
        })
        .collect();
    listed.par_sort_unstable();
    let mut pairs: Vec<(u32, u32)> = Vec::new();
    for run in listed.chunk_by(|a, b| a.0 == b.0) {
        for (i, a) in run.iter().enumerate() {
            for b in &run[i + 1..] {
                if a.1 != b.1 && corners(a.1, a.2) == corners(b.1, b.2) {
                    pairs.push((a.1.min(b.1), a.1.max(b.1)));
                }
            }
        }
    }
    drop(listed);
    pairs.sort_unstable();
    pairs.dedup();
    for (a, b) in pairs {
        pieces[a as usize].neighbors.push(b);
        pieces[b as usize].neighbors.push(a);
    }
    for p in &mut pieces {
        p.neighbors.sort_unstable();
        p.neighbors.dedup();
    }
    prof.lap("  neighbours");
    Ok((pieces, separation))
}

/// True when every triangle is exactly collinear or has coincident corners.
pub(crate) fn is_flat(m: &Mesh) -> bool {
    // Short-circuits at the first proper triangle, so O(1) for ordinary pieces.
    (0..m.triangles.len()).all(|t| {
        let [a, b, c] = m.corners(t);
        a == b || b == c || c == a || tessera_mesh::topology::is_collinear(a, b, c)
    })
}
