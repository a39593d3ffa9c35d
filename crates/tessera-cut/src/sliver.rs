//! Pieces thinner than a file's `f32` precision: a piece every triangle of which collapses
//! once rounded (a cut a hair from a flat face of the model leaves a sliver between them) is
//! merged into the neighbour it shares its cap with, instead of refusing the cut.
//!
//! The sliver's cap faces are the neighbour's cap faces turned over (the same corners): both
//! copies are dropped, the two pieces' other faces joined, the sliver's vertices mapped onto
//! the neighbour's at the same position, and the merged piece made closed as written again
//! ([`crate::written`]). The merged piece holds exactly both pieces' other faces, so the
//! volume is conserved (the sliver's volume moves to its neighbour: a piece of the next
//! colour grows by less than a file's precision).
//!
//! Invariant: a merged piece is closed as written; a sliver with no neighbour sharing a cap,
//! or whose merge is not closed as written, keeps its refusal.
//!
//! Complexity: O(c + n) per sliver for the c cap faces of all pieces and the n triangles of
//! the merged piece (slivers are rare).

use crate::error::CutError;
use crate::origin::OriginCode;
use crate::pieces::Piece;
use crate::written;
use rustc_hash::FxHashMap;
use tessera_mesh::pinch::Separation;
use tessera_mesh::Mesh;

/// A piece that collapsed once rounded, with the refusal it gets when it cannot be merged.
pub(crate) struct Collapsed {
    /// The piece.
    pub mesh: Mesh,
    /// Its faces' origins.
    pub origins: Vec<OriginCode>,
    /// The refusal.
    pub error: CutError,
}

/// A triangle's corners, sorted, as bits (orientation left out).
fn key(m: &Mesh, f: usize) -> [u64; 9] {
    let mut c = m.corners(f).map(|p| p.map(f64::to_bits));
    c.sort_unstable();
    [
        c[0][0], c[0][1], c[0][2], c[1][0], c[1][1], c[1][2], c[2][0], c[2][1], c[2][2],
    ]
}

/// Merges each sliver into the piece sharing most of its cap faces (see the module docs), or
/// returns the first sliver's refusal.
pub(crate) fn merge_collapsed(
    pieces: &mut Vec<Piece>,
    slivers: Vec<Collapsed>,
    note: &mut Separation,
) -> Result<(), CutError> {
    for s in slivers {
        let caps: FxHashMap<[u64; 9], usize> = s
            .origins
            .iter()
            .enumerate()
            .filter(|(_, o)| o.is_cap())
            .map(|(f, _)| (key(&s.mesh, f), f))
            .collect();
        // the neighbour with the most shared cap faces, and those faces on both sides
        let mut best: Option<(usize, Vec<usize>, Vec<usize>)> = None;
        for (pi, p) in pieces.iter().enumerate() {
            let (mut mine, mut theirs) = (Vec::new(), Vec::new());
            for (f, o) in p.origins.iter().enumerate() {
                if o.is_cap() {
                    if let Some(&g) = caps.get(&key(&p.mesh, f)) {
                        mine.push(f);
                        theirs.push(g);
                    }
                }
            }
            if !mine.is_empty() && best.as_ref().map_or(true, |b| b.1.len() < mine.len()) {
                best = Some((pi, mine, theirs));
            }
        }
        let Some((pi, mine, theirs)) = best else {
            return Err(s.error);
        };
        let p = &pieces[pi];
        let mut drop_p = vec![false; p.mesh.triangles.len()];
        for f in mine {
            drop_p[f] = true;
        }
        let mut drop_s = vec![false; s.mesh.triangles.len()];
        for g in theirs {
            drop_s[g] = true;
        }
        let mut at: FxHashMap<[u64; 3], u32> = FxHashMap::default();
        for (v, q) in p.mesh.positions.iter().enumerate() {
            at.entry(q.map(f64::to_bits)).or_insert(v as u32);
        }
        let mut positions = p.mesh.positions.clone();
        let map: Vec<u32> = s
            .mesh
            .positions
            .iter()
            .map(|q| {
                *at.entry(q.map(f64::to_bits)).or_insert_with(|| {
                    positions.push(*q);
                    (positions.len() - 1) as u32
                })
            })
            .collect();
        let mut triangles = Vec::new();
        let mut origins = Vec::new();
        let tagged = p.mesh.face_tags.is_some() && s.mesh.face_tags.is_some();
        let mut tags = Vec::new();
        for (f, t) in p.mesh.triangles.iter().enumerate() {
            if !drop_p[f] {
                triangles.push(*t);
                origins.push(p.origins[f]);
                if let (true, Some(ts)) = (tagged, &p.mesh.face_tags) {
                    tags.push(ts[f]);
                }
            }
        }
        for (g, t) in s.mesh.triangles.iter().enumerate() {
            if !drop_s[g] {
                triangles.push(t.map(|v| map[v as usize]));
                origins.push(s.origins[g]);
                if let (true, Some(ts)) = (tagged, &s.mesh.face_tags) {
                    tags.push(ts[g]);
                }
            }
        }
        let mut merged = Mesh::new(positions, triangles);
        if tagged {
            merged.face_tags = Some(tags);
        }
        merged.compact();
        let parts = match written::split_for_writing_noting(merged, origins, note) {
            Ok(parts) => parts,
            Err(_) => return Err(s.error),
        };
        let cell = pieces[pi].cell.clone();
        let mut parts = parts.into_iter();
        if let Some((mesh, origins)) = parts.next() {
            pieces[pi].mesh = mesh;
            pieces[pi].origins = origins;
        }
        for (mesh, origins) in parts {
            pieces.push(Piece {
                mesh,
                origins,
                cell: cell.clone(),
                neighbors: Vec::new(),
            });
        }
    }
    Ok(())
}
