//! Pieces as they will be written: every piece a closed surface after `f32` rounding and
//! welding by position, or a typed error.
//!
//! A piece is built over vertex indices, but an STL / 3MF file holds only `f32` positions, and
//! a slicer welds them. Two sheets of one piece that touch along an edge (the input touching
//! itself with separate vertex copies there, or two cut vertices that round to the same `f32`
//! point) then share that edge with four triangles, and two sheets touching at a point share a
//! pinched vertex. [`split_for_writing`] looks at the piece as written
//! ([`tessera_mesh::topology::WrittenCheck`]); when it is not a 2-manifold it splits the piece
//! into its *sheets* — the written triangles joined across the edges that two triangles use
//! in opposite directions, and across an edge of more triangles only between the two that
//! share that edge in memory too — and makes each sheet a piece of its own (a sheet of
//! negative volume, a cavity, stays with the smallest sheet around it).
//!
//! A part that is still not a 2-manifold as written — one connected sheet touching itself
//! along an edge or at a vertex (3DBenchy's hull and deck once cut), or two cut vertices a
//! hair apart that round to one `f32` point — has its touching copies moved apart
//! ([`tessera_mesh::pinch::separate_touching`]: each copy a few `f32` steps into its own
//! side, the triangles around it refined so that only a corner or a thin strip moves; the
//! new triangles keep their source's origin).
//!
//! Invariant: every piece returned is closed as written (each written edge on exactly two
//! triangles, used in opposite directions), and the pieces hold the input piece's triangles
//! (split where copies moved apart), so volumes are conserved up to what the separation moves
//! (about `δ · r · ℓ` per touching edge of length `ℓ`, `δ` and `r` a few and a few dozen `f32`
//! steps: far below 1e-9 of a piece). Two sheets touching at a vertex or an edge become
//! separate pieces; a single sheet touching itself is separated in place, and when that is
//! impossible a piece that is not closed is a [`PieceDefect`] naming the edge and why
//! (`unresolved`), while a single sheet pinched only at a vertex of its own stays as it is
//! (closed, every edge sound).
//!
//! Complexity: O(n) expected for a piece of n triangles (a copy, a hash weld and an edge
//! table); the split adds O(n) plus one point-in-solid test per cavity sheet and candidate
//! host; a separation O(n log t) per attempt (t triangles touched, a few attempts).

use crate::origin::OriginCode;
use tessera_mesh::pinch::Separation;
use tessera_mesh::topology::{is_degenerate, EdgeTable, UnionFind, WrittenCheck};
use tessera_mesh::Mesh;

/// Why a piece cannot be written as a closed solid.
#[derive(Clone, Debug, PartialEq)]
pub struct PieceDefect {
    /// What is wrong.
    pub kind: PieceDefectKind,
    /// Number of written edges at fault.
    pub edges: usize,
    /// One of them (endpoints as written).
    pub at: [[f64; 3]; 2],
    /// Why moving the touching sheets apart ([`tessera_mesh::pinch::separate_touching`])
    /// did not help, when it was tried.
    pub unresolved: Option<tessera_mesh::pinch::TouchingKind>,
}

/// The kinds of [`PieceDefect`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PieceDefectKind {
    /// One connected sheet touches itself along an edge (four or more triangles on it once
    /// written): no split into pieces makes it a 2-manifold.
    SelfContact,
    /// Edges of the written piece have one triangle or two in the same direction (a hole or
    /// a fold the cut could not close once rounded to `f32`).
    Open,
    /// Every triangle of a part collapses once rounded to `f32` (a sliver thinner than the
    /// file's precision): nothing of it would be written.
    Collapsed,
}

impl std::fmt::Display for PieceDefect {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let what = match self.kind {
            PieceDefectKind::SelfContact => {
                "one connected sheet touches itself along an edge (more than two triangles on it \
                 once the file is welded)"
            }
            PieceDefectKind::Open => {
                "edges on one triangle or used twice in the same direction once rounded to f32"
            }
            PieceDefectKind::Collapsed => {
                return write!(
                    f,
                    "a part of it is thinner than a file's f32 precision: all its triangles \
                     collapse once rounded, near {}",
                    tessera_mesh::fmt_point(self.at[0])
                )
            }
        };
        write!(
            f,
            "{what}: {} edge(s), e.g. {} - {}",
            self.edges,
            tessera_mesh::fmt_point(self.at[0]),
            tessera_mesh::fmt_point(self.at[1])
        )?;
        if let Some(k) = self.unresolved {
            write!(f, "; the touching sheets were not moved apart: {k}")?;
        }
        Ok(())
    }
}

fn defect_of(w: &WrittenCheck, mesh: &Mesh) -> PieceDefect {
    if w.triangles == 0 {
        let at = mesh.positions.first().copied().unwrap_or([0.0; 3]);
        return PieceDefect {
            kind: PieceDefectKind::Collapsed,
            edges: 0,
            at: [at, at],
            unresolved: None,
        };
    }
    let kind = if w.nonmanifold_edges > 0 {
        PieceDefectKind::SelfContact
    } else {
        PieceDefectKind::Open
    };
    PieceDefect {
        kind,
        edges: w.bad_edges.max(1),
        at: w.sample_bad_edge.unwrap_or([[f64::NAN; 3]; 2]),
        unresolved: None,
    }
}

/// A part that is not a 2-manifold as written, with its touching sheets moved apart
/// ([`tessera_mesh::pinch::separate_touching`]: each copy of a touching edge or vertex a few
/// `f32` steps into its own side); the new triangles keep their source's origin. A part that
/// is closed as written but pinched at a vertex of its own stays as it is when that fails;
/// one that is not closed is a defect naming why.
fn separated(
    mesh: Mesh,
    origins: Vec<OriginCode>,
    check: &WrittenCheck,
    note: &mut Separation,
) -> Result<(Mesh, Vec<OriginCode>), PieceDefect> {
    match tessera_mesh::pinch::separate_touching(&mesh) {
        Ok(s) => {
            let o = s.source.iter().map(|&f| origins[f as usize]).collect();
            note.absorb(&s.report);
            Ok((s.mesh, o))
        }
        Err(_) if check.closed => Ok((mesh, origins)),
        Err(e) => {
            let mut d = defect_of(check, &mesh);
            if let tessera_mesh::MeshError::Touching { kind, .. } = e {
                d.unresolved = Some(kind);
            }
            Err(d)
        }
    }
}

/// Splits a piece so that each part is closed as written (see the module docs). Returns the
/// parts (the piece itself, unchanged, when it already is a written 2-manifold).
pub fn split_for_writing(
    mesh: Mesh,
    origins: Vec<OriginCode>,
) -> Result<Vec<(Mesh, Vec<OriginCode>)>, PieceDefect> {
    split_for_writing_noting(mesh, origins, &mut Separation::default())
}

/// [`split_for_writing`], adding what the separation of touching sheets did to `note`.
pub fn split_for_writing_noting(
    mesh: Mesh,
    origins: Vec<OriginCode>,
    note: &mut Separation,
) -> Result<Vec<(Mesh, Vec<OriginCode>)>, PieceDefect> {
    if !tessera_mesh::topology::rounding_welds(&mesh) {
        // the file's topology is the piece's own: check it without building the file's mesh
        let check = WrittenCheck::of_written(&mesh, 0);
        if check.manifold {
            return Ok(vec![(mesh, origins)]);
        }
    }
    let (q, kept) = mesh.quantized_f32_kept();
    let check = WrittenCheck::of_written(&q, mesh.triangles.len() - kept.len());
    if check.manifold {
        return Ok(vec![(mesh, origins)]);
    }
    // Sheets over the written triangles.
    let nq = q.triangles.len();
    let mut uf = UnionFind::new(nq);
    let edges = EdgeTable::new(&q);
    let mut group: Vec<((u32, u32), u32)> = Vec::new();
    edges.for_each_edge(|_, _, uses| {
        if uses.len() == 2 {
            if (uses[0].1 & 1) != (uses[1].1 & 1) {
                uf.union(uses[0].1 >> 3, uses[1].1 >> 3);
            }
            return;
        }
        if uses.len() < 2 {
            return;
        }
        // More than two written triangles: join only pairs that share the edge in memory too
        // (the same two vertex indices) and run it in opposite directions.
        group.clear();
        for &(_, e) in uses {
            let (t, k) = (e >> 3, ((e >> 1) & 3) as usize);
            let tri = mesh.triangles[kept[t as usize]];
            let (a, b) = (tri[k], tri[(k + 1) % 3]);
            group.push(((a.min(b), a.max(b)), e));
        }
        group.sort_unstable();
        for run in group.chunk_by(|x, y| x.0 == y.0) {
            if let [x, y] = run {
                if (x.1 & 1) != (y.1 & 1) {
                    uf.union(x.1 >> 3, y.1 >> 3);
                }
            }
        }
    });
    // Sheet label per written triangle, numbered by first triangle.
    let mut label = vec![u32::MAX; nq];
    let mut root_label = vec![u32::MAX; nq];
    let mut nsheets = 0u32;
    for (t, (l, tri)) in label.iter_mut().zip(&q.triangles).enumerate() {
        if is_degenerate(tri) {
            continue;
        }
        let r = uf.find(t as u32) as usize;
        if root_label[r] == u32::MAX {
            root_label[r] = nsheets;
            nsheets += 1;
        }
        *l = root_label[r];
    }
    if nsheets <= 1 {
        // one sheet touching itself: its copies moved apart, or the reason
        return Ok(vec![separated(mesh, origins, &check, note)?]);
    }
    // Sheet of every triangle of the piece: kept ones by their written triangle, the ones
    // rounding dropped by a vertex they share with a kept one (they are not written anyway).
    let nt = mesh.triangles.len();
    let mut sheet = vec![u32::MAX; nt];
    let mut vertex_sheet = vec![u32::MAX; mesh.positions.len()];
    for (t, &f) in kept.iter().enumerate() {
        if label[t] != u32::MAX {
            sheet[f] = label[t];
            for &v in &mesh.triangles[f] {
                if vertex_sheet[v as usize] == u32::MAX {
                    vertex_sheet[v as usize] = label[t];
                }
            }
        }
    }
    for (s, tri) in sheet.iter_mut().zip(&mesh.triangles) {
        if *s == u32::MAX {
            *s = tri
                .iter()
                .map(|&v| vertex_sheet[v as usize])
                .find(|&s| s != u32::MAX)
                .unwrap_or(0);
        }
    }
    let ns = nsheets as usize;
    let mut faces: Vec<Vec<usize>> = vec![Vec::new(); ns];
    for (f, &s) in sheet.iter().enumerate() {
        faces[s as usize].push(f);
    }
    let vol: Vec<f64> = faces
        .iter()
        .map(|fs| {
            let tris: Vec<[u32; 3]> = fs.iter().map(|&f| mesh.triangles[f]).collect();
            tessera_mesh::mesh::volume_of(&mesh.positions, &tris)
        })
        .collect();
    // Cavities (negative sheets) join the smallest positive sheet around them.
    let mut owner: Vec<usize> = (0..ns).collect();
    for s in 0..ns {
        if vol[s] >= 0.0 {
            continue;
        }
        let p = mesh.positions[mesh.triangles[faces[s][0]][0] as usize];
        let mut best: Option<(f64, usize)> = None;
        for o in 0..ns {
            if vol[o] <= 0.0 || best.is_some_and(|b| b.0 <= vol[o]) {
                continue;
            }
            let tris: Vec<[u32; 3]> = faces[o].iter().map(|&f| mesh.triangles[f]).collect();
            if tessera_mesh::inside::contains_in(&mesh.positions, &tris, p) == Some(true) {
                best = Some((vol[o], o));
            }
        }
        if let Some((_, o)) = best {
            owner[s] = o;
        }
    }
    let mut parts: Vec<Vec<usize>> = vec![Vec::new(); ns];
    for s in 0..ns {
        parts[owner[s]].extend(&faces[s]);
    }
    let mut out = Vec::new();
    for mut fs in parts.into_iter().filter(|p| !p.is_empty()) {
        fs.sort_unstable();
        let mut m = mesh.submesh(&fs);
        m.compact();
        let w = WrittenCheck::of(&m);
        let o = fs.iter().map(|&f| origins[f]).collect();
        if w.manifold {
            out.push((m, o));
        } else {
            out.push(separated(m, o, &w, note)?);
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::origin::FaceOrigin;

    fn surface_origins(m: &Mesh) -> Vec<OriginCode> {
        (0..m.triangles.len() as u32)
            .map(|f| OriginCode::pack(FaceOrigin::Surface { source_face: f }))
            .collect()
    }

    #[test]
    fn cubes_touching_along_an_edge_become_two_pieces() {
        let a = tessera_mesh::demo::cube(10.0);
        let s = a.bbox().size();
        for shift in [[s[0], s[1], 0.0], s] {
            let mut m = a.clone();
            let mut b = a.clone();
            b.translate(shift);
            m.append(&b);
            // separate indices in memory, one edge (or one vertex) shared once written
            let o = surface_origins(&m);
            let parts = split_for_writing(m.clone(), o).unwrap();
            assert_eq!(parts.len(), 2);
            let total: f64 = parts.iter().map(|p| p.0.volume()).sum();
            assert!((total - m.volume()).abs() < 1e-9 * m.volume());
            for (p, o) in &parts {
                assert!(WrittenCheck::of(p).manifold);
                assert_eq!(o.len(), p.triangles.len());
            }
        }
        // a sound piece comes back as it is
        let o = surface_origins(&a);
        let parts = split_for_writing(a.clone(), o).unwrap();
        assert_eq!(parts.len(), 1);
        assert_eq!(parts[0].0, a);
    }

    #[test]
    fn a_hole_is_a_defect() {
        let mut m = tessera_mesh::demo::cube(10.0);
        m.triangles.pop();
        let o = surface_origins(&m);
        let e = split_for_writing(m, o).unwrap_err();
        assert_eq!(e.kind, PieceDefectKind::Open);
        assert!(e.to_string().contains("e.g. ("), "{e}");
    }
}
