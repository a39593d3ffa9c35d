//! The cut engine: one pass over a mesh for a whole [`Family`] of disjoint surfaces.
//!
//! 1. Every vertex gets its level (cell `j` → `2j`, on surface `j` → `2j + 1`), in parallel.
//! 2. Every triangle whose levels fit in one cell is kept whole (a triangle lying IN a surface
//!    goes to the side opposite its normal). Only triangles spanning surfaces are clipped: their
//!    boundary walk (corners plus one cut vertex per crossed surface per edge) is split into
//!    the convex sub-polygons of each cell they span, which are the walk's points whose level
//!    lies in `[2j − 1, 2j + 1]` in walk order, fan-triangulated from the lexicographically
//!    smallest point (so both copies of a shared face are fanned alike in later cuts).
//! 3. Cut vertices are keyed by (original edge, surface): each crossed edge yields exactly one
//!    vertex, shared by both triangles of the edge; its position comes from the surface with
//!    the endpoints in lexicographic order (deterministic, bit-identical on both sides).
//! 4. Per surface, the negative cell's directed edges lying on the surface give the cap loops
//!    ([`crate::cap`]); the cap is added to both cells with opposite orientation.
//! 5. Per cell, vertices are compacted into a closed mesh with per-face provenance. With up
//!    to 16 cells (`SCAN_CELLS`) each cell scans a 2-byte cell array for its whole triangles, else
//!    they are counting-sorted by cell. The level array becomes the vertex map: a vertex at an
//!    even level belongs to exactly one cell, which claims its entry (concurrent cells never
//!    touch the same entry); vertices on a surface and cut vertices, shared by two cells, are
//!    mapped per cell. Memory beyond input and output: about 6 bytes per triangle and 4 per
//!    vertex at the peak.
//!
//! Invariants (closed, consistently oriented input): every output cell is closed and
//! consistently oriented; no vertex is duplicated (a vertex on a surface is shared by both
//! sides; it is itself the cut vertex). Fan triangles are never degenerate in the symbolic
//! sense: the sub-polygons are strictly convex with at most two points on each surface.
//! Complexity: O(n) for the whole-triangle path (parallel), O(s log s) for the s spanning
//! triangles and cap loops, plus the cap triangulations.

/// Relative distance (to the model's bounding-box diagonal) under which a crossing point
/// counts as landing on an edge endpoint (see the promotion step).
pub const SNAP: f64 = 1e-12;

use crate::cap::{
    alias_loop_copies, chain_loops, restore_loop_copies, triangulate_cap_touching,
    triangulate_curved_cap, CapFailure, CapFailureKind, EdgeSplit,
};
use crate::family::Family;
pub(crate) use crate::geometry::tri_area;
use crate::origin::{FaceOrigin, OriginCode};
pub(crate) use crate::profile::Prof;
use crate::surface::Side;
use crate::touch::{add_splits, split_faces, SplitMap};
use crate::{CapInfo, CutError};
use rayon::prelude::*;
use rustc_hash::{FxHashMap, FxHashSet};
use std::sync::atomic::{AtomicU32, Ordering};
use tessera_mesh::Mesh;

/// Tag given to cap faces when the input mesh carries face tags.
pub const CAP_TAG: u32 = u32::MAX;

/// A cell being cut: its mesh, per-face provenance and the cell index per family so far.
#[derive(Clone, Debug)]
pub(crate) struct Work {
    pub mesh: Mesh,
    pub origins: Vec<OriginCode>,
    pub cells: Vec<u32>,
}

/// Output of one family cut on one cell.
pub(crate) struct FamilyCut {
    /// One entry per cell of the family (`None` when empty).
    pub slabs: Vec<Option<Work>>,
    /// Caps made (one per surface that had loops).
    pub caps: Vec<CapInfo>,
    /// Chains that did not close: (surface index, first point, number of chains).
    pub open: Vec<(usize, [f64; 3], usize)>,
}

const SPAN: u32 = u32::MAX;
/// Flag on a whole triangle's cell: one of its corners lies on a surface, so it may own an
/// edge on that surface (the cap check reads those; every other whole triangle is skipped).
const TOUCH: u32 = 1 << 31;
/// Up to this many cells, each cell scans the cell array for its whole triangles.
const SCAN_CELLS: usize = 16;

/// The whole triangles of each cell: the cell array itself (few cells: each scans it), or
/// the triangles counting-sorted by cell.
enum Cells {
    /// Cell per triangle (`u16::MAX`: spanning); used for at most [`SCAN_CELLS`] cells.
    Scan(Vec<u16>),
    Sorted {
        order: Vec<u32>,
        start: Vec<usize>,
    },
}

impl Cells {
    /// Calls `f` with the whole triangles of cell `s`, in input order.
    #[inline]
    fn whole(&self, s: usize, mut f: impl FnMut(u32)) {
        match self {
            Cells::Sorted { order, start } => {
                order[start[s]..start[s + 1]].iter().for_each(|&t| f(t))
            }
            Cells::Scan(cell) => {
                for (t, &x) in cell.iter().enumerate() {
                    if x as usize == s {
                        f(t as u32);
                    }
                }
            }
        }
    }
}

#[inline]
fn lex_less(a: &[f64; 3], b: &[f64; 3]) -> bool {
    for k in 0..3 {
        match a[k].total_cmp(&b[k]) {
            std::cmp::Ordering::Less => return true,
            std::cmp::Ordering::Greater => return false,
            std::cmp::Ordering::Equal => {}
        }
    }
    false
}

#[derive(Clone, Copy)]
struct Pt {
    v: u32,
    level: u32,
}

/// Parameters naming the caps of this family.
pub(crate) struct CapNames<'a> {
    pub set: u16,
    /// Plane id per family surface (for provenance and [`CapInfo::plane`]).
    pub plane_ids: &'a [u32],
    /// Chord tolerance of curved caps (mm).
    pub chord: f64,
    /// The most triangles a curved cap may get ([`crate::CutOptions::max_curved_triangles`]).
    pub max_triangles: usize,
    /// Progress and cancellation: each surface's cap is one surface cut.
    pub watch: &'a crate::observe::Watch<'a>,
}

/// Cuts `mesh` (with provenance `origins`, `None` = identity) by every surface of `fam`.
///
/// The phases, in order, each a method of [`Cutter`] (the module documentation's steps):
/// [`Cutter::vertex_levels`], [`Cutter::classify_triangles`], [`Cutter::promote_vertices`],
/// [`Cutter::surface_edges`] and [`index_cells`], [`Cutter::split_spanning`],
/// [`Cutter::caps`], [`Cutter::assemble`].
pub(crate) fn cut_family(
    mesh: &Mesh,
    origins: Option<&[OriginCode]>,
    cells: &[u32],
    fam: &dyn Family,
    names: &CapNames<'_>,
    allow_open: bool,
) -> Result<FamilyCut, CutError> {
    let c = Cutter::new(mesh, origins, cells, fam, names, allow_open);
    let mut prof = Prof::new();
    let mut levels = c.vertex_levels();
    prof.lap("levels");
    if c.np >= (TOUCH / 4) as usize {
        return Err(CutError::TooLarge(format!(
            "{} surfaces in one family",
            c.np
        )));
    }
    let mut classes = c.classify_triangles(&levels);
    prof.lap("slab_of");
    c.promote_vertices(&mut levels, &mut classes);
    let levels = levels;
    prof.lap("promotion");
    prof.lap("cells");
    let Classes {
        slab_of,
        counts,
        touching,
        spanning,
    } = classes;
    let whole = c.whole_surface_edges(&levels, &slab_of, &touching);
    drop(touching);
    let by_cell = index_cells(slab_of, &counts, c.ns, c.tris.len() - spanning.len());
    let mut edges = SurfaceEdges {
        neg: vec![Vec::new(); c.np],
        pos: vec![Vec::new(); c.np],
    };
    for (neg, k, a, b) in whole {
        if neg {
            edges.neg[k as usize].push((a, b));
        } else {
            edges.pos[k as usize].push((a, b));
        }
    }
    prof.lap("whole edges");
    let mut spanned = c.split_spanning(&levels, &spanning, &mut edges)?;
    prof.lap("spanning");
    let caps = c.caps(&mut spanned, edges)?;
    prof.lap("caps");
    let slabs = c.assemble(levels, &by_cell, &counts, spanned, &caps.tris, &caps.splits)?;
    prof.lap("assemble");
    Ok(FamilyCut {
        slabs,
        caps: caps.infos,
        open: caps.open,
    })
}

/// Per triangle: its cell (flagged [`TOUCH`]) or [`SPAN`], the number of whole triangles per
/// cell, and the touching and spanning triangles in ascending order.
struct Classes {
    slab_of: Vec<u32>,
    /// Whole triangles per cell (`ns + 1` entries: the last counts the spanning ones).
    counts: Vec<usize>,
    touching: Vec<u32>,
    spanning: Vec<u32>,
}

/// Per chunk of the cell array: the counts per bucket, the touching and the spanning
/// triangles.
type Lists = (Vec<usize>, Vec<u32>, Vec<u32>);

/// Directed edges on surface k from the faces of cell k (its negative side: the cap loops)
/// and of cell k + 1 (its positive side, only used to check the caps).
struct SurfaceEdges {
    neg: Vec<Vec<(u32, u32)>>,
    pos: Vec<Vec<(u32, u32)>>,
}

/// What splitting the spanning triangles made.
struct Spanned {
    /// Positions of the vertices from `nv` on: cut vertices, then (after the caps) the caps'
    /// own points.
    new_pos: Vec<[f64; 3]>,
    /// Per cell: the fan triangles and the spanning triangle each comes from.
    split: Vec<Vec<([u32; 3], u32)>>,
    /// Cut vertices that more than one crossed edge rounded onto (never a fold's tip).
    merged: FxHashSet<u32>,
}

/// The caps of a family: per surface its triangles (negative side's orientation), the caps
/// made and the chains that did not close.
struct Caps {
    tris: Vec<Vec<[u32; 3]>>,
    /// Loop edges split where loops touch: the faces along them are split in every cell.
    splits: SplitMap,
    infos: Vec<CapInfo>,
    open: Vec<(usize, [f64; 3], usize)>,
}

/// One surface's cap: its triangles, its own new points (ids from `base`), what it is and
/// the chains that did not close.
struct SurfaceCap {
    tris: Vec<[u32; 3]>,
    points: Vec<[f64; 3]>,
    splits: Vec<EdgeSplit>,
    info: Option<CapInfo>,
    open: Option<(usize, [f64; 3], usize)>,
}

impl SurfaceCap {
    const NONE: SurfaceCap = SurfaceCap {
        tris: Vec::new(),
        points: Vec::new(),
        splits: Vec::new(),
        info: None,
        open: None,
    };
}

/// The position of vertex `v`: an input vertex below `nv`, else a new one.
#[inline]
fn point(pos: &[[f64; 3]], new_pos: &[[f64; 3]], v: u32) -> [f64; 3] {
    let nv = pos.len();
    if (v as usize) < nv {
        pos[v as usize]
    } else {
        new_pos[v as usize - nv]
    }
}

/// One family cut: the input, read-only, that every phase reads.
struct Cutter<'a> {
    mesh: &'a Mesh,
    pos: &'a [[f64; 3]],
    tris: &'a [[u32; 3]],
    origins: Option<&'a [OriginCode]>,
    /// The cell indices of the piece being cut, per family so far.
    cells: &'a [u32],
    fam: &'a dyn Family,
    names: &'a CapNames<'a>,
    allow_open: bool,
    /// Input vertices.
    nv: usize,
    /// Surfaces.
    np: usize,
    /// Cells (`np + 1`).
    ns: usize,
    /// Triangles per chunk of the classification (at least four per cell, so the chunks'
    /// counts take at most 2 bytes per triangle however many planes).
    chunk_len: usize,
}

impl<'a> Cutter<'a> {
    fn new(
        mesh: &'a Mesh,
        origins: Option<&'a [OriginCode]>,
        cells: &'a [u32],
        fam: &'a dyn Family,
        names: &'a CapNames<'a>,
        allow_open: bool,
    ) -> Self {
        let np = fam.len();
        let ns = np + 1;
        Cutter {
            mesh,
            pos: &mesh.positions,
            tris: &mesh.triangles,
            origins,
            cells,
            fam,
            names,
            allow_open,
            nv: mesh.positions.len(),
            np,
            ns,
            chunk_len: (1usize << 16).max(4 * (ns + 1)),
        }
    }

    /// The provenance of input triangle `t`.
    fn origin_of(&self, t: usize) -> OriginCode {
        match self.origins {
            Some(o) => o[t],
            None => OriginCode::pack(FaceOrigin::Surface {
                source_face: t as u32,
            }),
        }
    }

    /// Step 1: every vertex's level (cell `j` → `2j`, on surface `j` → `2j + 1`), in parallel.
    fn vertex_levels(&self) -> Vec<u32> {
        self.pos
            .par_iter()
            .with_min_len(4096)
            .map(|p| self.fam.level(*p))
            .collect()
    }

    /// The cell of triangle `t` (a triangle lying in a surface goes to the side opposite its
    /// normal), or [`SPAN`] when it spans a surface.
    fn classify(&self, t: &[u32; 3], levels: &[u32]) -> u32 {
        let pos = self.pos;
        let l = [
            levels[t[0] as usize],
            levels[t[1] as usize],
            levels[t[2] as usize],
        ];
        let lo = l[0].min(l[1]).min(l[2]);
        let hi = l[0].max(l[1]).max(l[2]);
        if lo == hi && lo & 1 == 1 {
            let k = (lo / 2) as usize;
            let c = [pos[t[0] as usize], pos[t[1] as usize], pos[t[2] as usize]];
            match self.fam.surface(k).coplanar_side(c) {
                Side::Negative => k as u32,
                Side::Positive => k as u32 + 1,
            }
        } else {
            let s_lo = lo.div_ceil(2);
            let s_hi = hi / 2;
            if s_lo == s_hi {
                s_lo
            } else {
                SPAN
            }
        }
    }

    /// [`Self::classify`] with the [`TOUCH`] flag on a whole triangle with a corner on a
    /// surface (the or of the levels is odd iff some corner is on a surface).
    fn cell_of(&self, t: &[u32; 3], levels: &[u32]) -> u32 {
        let s = self.classify(t, levels);
        let odd = (levels[t[0] as usize] | levels[t[1] as usize] | levels[t[2] as usize]) & 1;
        if s != SPAN && odd == 1 {
            s | TOUCH
        } else {
            s
        }
    }

    /// The counting bucket of a cell entry (spanning triangles: the last bucket).
    fn bucket(&self, s: u32) -> usize {
        if s == SPAN {
            self.ns
        } else {
            (s & !TOUCH) as usize
        }
    }

    /// The counts and lists of chunk `ci` of the cell array.
    fn scan(&self, ci: usize, chunk: &[u32]) -> Lists {
        let mut c = vec![0usize; self.ns + 1];
        let (mut touching, mut spanning) = (Vec::new(), Vec::new());
        for (i, &s) in chunk.iter().enumerate() {
            c[self.bucket(s)] += 1;
            if s == SPAN {
                spanning.push((ci * self.chunk_len + i) as u32);
            } else if s & TOUCH != 0 {
                touching.push((ci * self.chunk_len + i) as u32);
            }
        }
        (c, touching, spanning)
    }

    /// The chunks' counts and lists joined in order (so both lists ascend).
    fn join(&self, per_chunk: Vec<Lists>) -> (Vec<usize>, Vec<u32>, Vec<u32>) {
        let mut counts = vec![0usize; self.ns + 1];
        let (mut touching, mut spanning) = (Vec::new(), Vec::new());
        for (c, t, sp) in per_chunk {
            for (x, y) in counts.iter_mut().zip(c) {
                *x += y;
            }
            touching.extend(t);
            spanning.extend(sp);
        }
        (counts, touching, spanning)
    }

    /// Step 2: every triangle's cell, and the whole triangles counted by cell with the
    /// spanning triangles and those touching a surface listed apart, in one parallel pass.
    fn classify_triangles(&self, levels: &[u32]) -> Classes {
        let mut slab_of: Vec<u32> = vec![0; self.tris.len()];
        let (counts, touching, spanning) = self.join(
            slab_of
                .par_chunks_mut(self.chunk_len)
                .zip(self.tris.par_chunks(self.chunk_len))
                .enumerate()
                .map(|(ci, (out, ts))| {
                    for (o, t) in out.iter_mut().zip(ts) {
                        *o = self.cell_of(t, levels);
                    }
                    self.scan(ci, out)
                })
                .collect(),
        );
        Classes {
            slab_of,
            counts,
            touching,
            spanning,
        }
    }

    /// Step 2b, promotion: a vertex that misses a surface by less than the crossing
    /// computation can resolve (the crossing point of one of its edges rounds onto it) is
    /// promoted onto the surface, so the cut never creates a second vertex at its
    /// coordinates. Rare; only spanning triangles are examined, and only triangles around
    /// promoted vertices are reclassified. "Rounds onto it" means: lands within [`SNAP`] ×
    /// the model's size of it (1e-12: far below any printer's resolution, far above the
    /// rounding of a crossing computed near a vertex).
    fn promote_vertices(&self, levels: &mut [u32], classes: &mut Classes) {
        let (pos, tris, fam) = (self.pos, self.tris, self.fam);
        let snap2 = {
            let d = SNAP * self.mesh.bbox().diagonal();
            d * d
        };
        let near = move |x: [f64; 3], p: [f64; 3]| -> bool {
            let d = [x[0] - p[0], x[1] - p[1], x[2] - p[2]];
            d[0] * d[0] + d[1] * d[1] + d[2] * d[2] <= snap2
        };
        let mut promoted: Vec<(u32, u32)> = {
            let levels = &*levels;
            classes
                .spanning
                .par_iter()
                .with_min_len(256)
                .flat_map_iter(|&t| {
                    let tri = tris[t as usize];
                    (0..3).flat_map(move |e| {
                        let (a, b) = (tri[e], tri[(e + 1) % 3]);
                        let (la, lb) = (levels[a as usize], levels[b as usize]);
                        let (lo, hi) = (la.min(lb), la.max(lb));
                        (lo.div_ceil(2)..hi / 2).filter_map(move |k| {
                            let (pa, pb) = (pos[a as usize], pos[b as usize]);
                            let (p, q) = if lex_less(&pb, &pa) {
                                (pb, pa)
                            } else {
                                (pa, pb)
                            };
                            let x = fam.surface(k as usize).intersect(p, q);
                            if near(x, pa) {
                                Some((a, 2 * k + 1))
                            } else if near(x, pb) {
                                Some((b, 2 * k + 1))
                            } else {
                                None
                            }
                        })
                    })
                })
                .collect()
        };
        if promoted.is_empty() {
            return;
        }
        promoted.sort_unstable();
        promoted.dedup_by_key(|p| p.0);
        let mut mark = vec![false; self.nv];
        for &(v, l) in &promoted {
            // only to an adjacent surface (always the case unless offsets are < 1 ulp apart)
            if levels[v as usize].abs_diff(l) == 1 {
                levels[v as usize] = l;
                mark[v as usize] = true;
            }
        }
        let levels = &*levels;
        classes
            .slab_of
            .par_iter_mut()
            .zip(tris.par_iter())
            .for_each(|(s, t)| {
                if t.iter().any(|&v| mark[v as usize]) {
                    *s = self.cell_of(t, levels);
                }
            });
        (classes.counts, classes.touching, classes.spanning) = self.join(
            classes
                .slab_of
                .par_chunks(self.chunk_len)
                .enumerate()
                .map(|(ci, c)| self.scan(ci, c))
                .collect(),
        );
    }

    /// Step 4, whole triangles' part: the directed edges on a surface of the whole
    /// triangles touching it, as (negative side?, surface, a, b). Only whole triangles with
    /// a corner on a surface can own an edge on it.
    fn whole_surface_edges(
        &self,
        levels: &[u32],
        slab_of: &[u32],
        touching: &[u32],
    ) -> Vec<(bool, u32, u32, u32)> {
        let (tris, np) = (self.tris, self.np);
        touching
            .par_iter()
            .with_min_len(1024)
            .flat_map_iter(|&t| {
                let s = slab_of[t as usize] & !TOUCH;
                let up = 2 * s + 1;
                let down = (2 * s).wrapping_sub(1);
                let tri = tris[t as usize];
                (0..3).filter_map(move |e| {
                    let (a, b) = (tri[e], tri[(e + 1) % 3]);
                    let (la, lb) = (levels[a as usize], levels[b as usize]);
                    if la != lb {
                        None
                    } else if (s as usize) < np && la == up {
                        Some((true, s, a, b))
                    } else if s > 0 && la == down {
                        Some((false, s - 1, a, b))
                    } else {
                        None
                    }
                })
            })
            .collect()
    }

    /// Step 3: the spanning triangles (sequential: they are few). Each one's boundary walk
    /// (corners plus one cut vertex per crossed surface per edge, keyed by (edge, surface) so
    /// both triangles of an edge share it) is split into the convex sub-polygon of each cell
    /// it spans, fan-triangulated from its lexicographically smallest point; the
    /// sub-polygons' edges on a surface go to `edges`.
    fn split_spanning(
        &self,
        levels: &[u32],
        spanning: &[u32],
        edges: &mut SurfaceEdges,
    ) -> Result<Spanned, CutError> {
        let (pos, tris, fam, nv, np) = (self.pos, self.tris, self.fam, self.nv, self.np);
        let mut new_pos: Vec<[f64; 3]> = Vec::new();
        let mut cut_map: FxHashMap<(u32, u32, u32), u32> = FxHashMap::default();
        let mut split: Vec<Vec<([u32; 3], u32)>> = vec![Vec::new(); self.ns];
        // Positions on each surface: its original on-surface vertices, then the cut vertices.
        let mut at_pos: FxHashMap<(u32, [u64; 2]), u32> = levels
            .par_iter()
            .enumerate()
            .filter(|(_, l)| *l & 1 == 1)
            .map(|(v, l)| {
                let c = fam.surface((l / 2) as usize).chart(pos[v]);
                ((l / 2, [c[0].to_bits(), c[1].to_bits()]), v as u32)
            })
            .collect::<Vec<_>>()
            .into_iter()
            .collect();
        let mut merged: FxHashSet<u32> = FxHashSet::default();
        let mut pts: Vec<Pt> = Vec::with_capacity(16);
        let mut poly: Vec<Pt> = Vec::with_capacity(16);
        if nv as u64 + 1 >= u32::MAX as u64 {
            return Err(CutError::TooLarge(format!("{nv} vertices")));
        }
        for &t in spanning {
            let tri = tris[t as usize];
            pts.clear();
            for e in 0..3 {
                let (a, b) = (tri[e], tri[(e + 1) % 3]);
                let (la, lb) = (levels[a as usize], levels[b as usize]);
                pts.push(Pt { v: a, level: la });
                if la == lb {
                    continue;
                }
                let (lo, hi) = (la.min(lb), la.max(lb));
                let ks = lo.div_ceil(2)..hi / 2;
                let mut mk = |k: u32| -> Result<Pt, CutError> {
                    let key = (a.min(b), a.max(b), k);
                    let id = match cut_map.get(&key) {
                        Some(&id) => id,
                        None => {
                            let (pa, pb) = (pos[a as usize], pos[b as usize]);
                            let (p, q) = if lex_less(&pb, &pa) {
                                (pb, pa)
                            } else {
                                (pa, pb)
                            };
                            let x = fam.surface(k as usize).intersect(p, q);
                            // Symbolically distinct points on one surface may round to the
                            // same chart coordinates (an edge crossing next to a vertex that
                            // misses the plane by 1e-16): they are one vertex (a zero-length
                            // edge collapse).
                            let surf = fam.surface(k as usize);
                            let ch = surf.chart(x);
                            let pk = (k, [ch[0].to_bits(), ch[1].to_bits()]);
                            let id = match at_pos.get(&pk) {
                                Some(&id) => {
                                    merged.insert(id);
                                    id
                                }
                                None => {
                                    let id = nv + new_pos.len();
                                    if id as u64 >= u32::MAX as u64 {
                                        return Err(CutError::TooLarge(
                                            "too many cut vertices".into(),
                                        ));
                                    }
                                    new_pos.push(x);
                                    at_pos.insert(pk, id as u32);
                                    id as u32
                                }
                            };
                            cut_map.insert(key, id);
                            id
                        }
                    };
                    Ok(Pt {
                        v: id,
                        level: 2 * k + 1,
                    })
                };
                if la < lb {
                    for k in ks {
                        let p = mk(k)?;
                        pts.push(p);
                    }
                } else {
                    for k in ks.rev() {
                        let p = mk(k)?;
                        pts.push(p);
                    }
                }
            }
            let lo = pts.iter().map(|p| p.level).min().unwrap_or(0);
            let hi = pts.iter().map(|p| p.level).max().unwrap_or(0);
            let at = |v: u32| point(pos, &new_pos, v);
            for s in lo.div_ceil(2)..=hi / 2 {
                let lo_s = (2 * s).saturating_sub(1);
                let hi_s = 2 * s + 1;
                poly.clear();
                for p in pts.iter().filter(|p| p.level >= lo_s && p.level <= hi_s) {
                    if poly.last().map(|l| l.v) != Some(p.v) {
                        poly.push(*p);
                    }
                }
                while poly.len() > 1 && poly.first().map(|p| p.v) == poly.last().map(|p| p.v) {
                    poly.pop();
                }
                let m = poly.len();
                if m < 3 {
                    continue;
                }
                let mut st = 0;
                for i in 1..m {
                    if lex_less(&at(poly[i].v), &at(poly[st].v)) {
                        st = i;
                    }
                }
                for i in 1..m - 1 {
                    let (b, c) = (poly[(st + i) % m].v, poly[(st + i + 1) % m].v);
                    if b == poly[st].v || c == poly[st].v || b == c {
                        continue;
                    }
                    split[s as usize].push((
                        [poly[st].v, poly[(st + i) % m].v, poly[(st + i + 1) % m].v],
                        t,
                    ));
                }
                for i in 0..m {
                    let (p, q) = (poly[i], poly[(i + 1) % m]);
                    if p.level != q.level {
                        continue;
                    }
                    if (s as usize) < np && p.level == hi_s {
                        edges.neg[s as usize].push((p.v, q.v));
                    } else if s > 0 && p.level == 2 * s - 1 {
                        edges.pos[s as usize - 1].push((p.v, q.v));
                    }
                }
            }
        }
        Ok(Spanned {
            new_pos,
            split,
            merged,
        })
    }

    /// The cap error of surface `k` (a refinement limit is its own error).
    fn cap_err(&self, k: usize, f: CapFailure) -> CutError {
        let names = self.names;
        match f.kind {
            CapFailureKind::RefinementLimit { triangles } => CutError::RefinementLimit {
                set: names.set as usize,
                surface: names.plane_ids[k],
                part: "cap",
                triangles,
                limit: names.max_triangles,
                chord_tolerance: names.chord,
            },
            kind => CutError::Cap {
                set: names.set as usize,
                plane: names.plane_ids[k],
                kind,
                message: f.message,
                at: f.at,
            },
        }
    }

    /// Step 4: the cap of every surface, in parallel (cancellation checked and progress
    /// ticked per surface), then the caps' own new points appended to `spanned.new_pos` with
    /// their triangles renumbered.
    fn caps(&self, spanned: &mut Spanned, edges: SurfaceEdges) -> Result<Caps, CutError> {
        let (pos, nv, np) = (self.pos, self.nv, self.np);
        // Ids from `base` on name a cap's own new points (curved caps' Steiner points, whole
        // closed surfaces); they are renumbered after all caps are made.
        let base = nv + spanned.new_pos.len();
        if base as u64 >= (u32::MAX / 2) as u64 {
            return Err(CutError::TooLarge(format!("{base} vertices")));
        }
        let base = base as u32;
        let caps: Vec<Result<SurfaceCap, CutError>> = {
            let new_pos = &spanned.new_pos;
            let merged = &spanned.merged;
            let at = |v: u32| point(pos, new_pos, v);
            edges
                .neg
                .into_par_iter()
                .zip(edges.pos.into_par_iter())
                .enumerate()
                .map(|(k, (neg, pos_side))| {
                    self.names.watch.check()?;
                    self.surface_cap(k, &neg, &pos_side, at, base, merged)
                })
                .inspect(|r| {
                    if r.is_ok() {
                        self.names.watch.tick()
                    }
                })
                .collect()
        };
        let new_pos = &mut spanned.new_pos;
        let mut tris: Vec<Vec<[u32; 3]>> = Vec::with_capacity(np);
        let mut infos = Vec::new();
        let mut open = Vec::new();
        let mut splits = SplitMap::default();
        for c in caps {
            let SurfaceCap {
                tris: mut t,
                points: extra,
                splits: s,
                info: i,
                open: o,
            } = c?;
            add_splits(&mut splits, &s);
            if !extra.is_empty() {
                let shift = (nv + new_pos.len()) as u32 - base;
                if (nv + new_pos.len() + extra.len()) as u64 >= u32::MAX as u64 {
                    return Err(CutError::TooLarge("too many cap vertices".into()));
                }
                for tri in &mut t {
                    for v in tri.iter_mut() {
                        if *v >= base {
                            *v += shift;
                        }
                    }
                }
                new_pos.extend(extra);
            }
            tris.push(t);
            infos.extend(i);
            open.extend(o);
        }
        Ok(Caps {
            tris,
            splits,
            infos,
            open,
        })
    }

    /// The cap of surface `k` from its negative side's directed edges `neg` (the positive
    /// side's `pos_side` only check it): loops chained, touching copies aliased, planar caps
    /// by the fold-aware CDT, curved ones in the surface's chart; an edge used more than
    /// twice on a side is refused. A closed surface meeting no edge is
    /// [`Self::whole_surface_cap`].
    fn surface_cap(
        &self,
        k: usize,
        neg: &[(u32, u32)],
        pos_side: &[(u32, u32)],
        at: impl Fn(u32) -> [f64; 3] + Copy,
        base: u32,
        merged: &FxHashSet<u32>,
    ) -> Result<SurfaceCap, CutError> {
        let (nv, names) = (self.nv, self.names);
        let surf = self.fam.surface(k);
        if neg.is_empty() {
            return self.whole_surface_cap(k, base);
        }
        let loops = chain_loops(neg);
        let open = (!loops.open.is_empty()).then(|| {
            (
                k,
                at(loops.open[0].first().copied().unwrap_or(0)),
                loops.open.len(),
            )
        });
        if open.is_some() && !self.allow_open {
            return Err(self.cap_err(
                k,
                format!(
                    "{} cross-section chain(s) do not close (first at {}); the input is open",
                    loops.open.len(),
                    tessera_mesh::fmt_point(open.map(|o| o.1).unwrap_or_default())
                )
                .into(),
            ));
        }
        if loops.closed.is_empty() {
            return Ok(SurfaceCap {
                open,
                ..SurfaceCap::NONE
            });
        }
        // Loops touching through separate vertex copies at one position (the model touches
        // itself there): triangulated as touching at one vertex, each cap fan then gets its
        // loop's copy back.
        let aliased = alias_loop_copies(&loops.closed, at);
        let tri_loops = aliased.as_ref().map_or(&loops.closed, |a| &a.0);
        // Loops touching (a vertex on another loop's edge: the model touches itself on the
        // surface) come back with the edges they split; the faces along them are split in
        // both cells at assembly.
        let (mut tris, extra, splits) = if let Some(cv) = self.fam.curved(k) {
            let c =
                triangulate_curved_cap(cv, tri_loops, at, base, names.chord, names.max_triangles)
                    .map_err(|m| self.cap_err(k, m))?;
            (c.tris, c.points, c.splits)
        } else {
            // A fold may turn only at the cut vertex of one crossed edge (see cap.rs).
            let foldable = |v: u32| v as usize >= nv && !merged.contains(&v);
            let (t, s) = triangulate_cap_touching(surf, tri_loops, at, foldable)
                .map_err(|m| self.cap_err(k, m))?;
            (t, Vec::new(), s)
        };
        if let Some((_, alias)) = &aliased {
            restore_loop_copies(&mut tris, &loops.closed, alias).map_err(|(u, v)| {
                self.cap_err(
                    k,
                    format!(
                        "the surface runs along an edge where the model touches itself \
                         ({} - {}); shift it slightly",
                        tessera_mesh::fmt_point(at(u)),
                        tessera_mesh::fmt_point(at(v))
                    )
                    .into(),
                )
            })?;
        }
        let at2 = |v: u32| -> [f64; 3] {
            if v >= base {
                extra[(v - base) as usize]
            } else {
                at(v)
            }
        };
        if let Some((u, v)) = overused_edge(&tris, neg).or(overused_edge(&tris, pos_side)) {
            return Err(self.cap_err(
                k,
                format!(
                    "the surface runs along an edge where the model touches itself \
                     ({} - {}, e.g. the inner corner of an L or U cut diagonally through \
                     the corner); shift it slightly",
                    tessera_mesh::fmt_point(at2(u)),
                    tessera_mesh::fmt_point(at2(v))
                )
                .into(),
            ));
        }
        let area: f64 = tris
            .iter()
            .map(|t| tri_area(at2(t[0]), at2(t[1]), at2(t[2])))
            .sum();
        let info = CapInfo {
            set: names.set as usize,
            plane: names.plane_ids[k],
            cell: self.cells.to_vec(),
            normal: surf.normal_at(at(loops.closed[0][0])),
            area,
            triangles: tris.len(),
            loops: loops
                .closed
                .iter()
                .map(|l| l.iter().map(|&v| at(v)).collect())
                .collect(),
        };
        Ok(SurfaceCap {
            tris,
            points: extra,
            splits,
            info: Some(info),
            open,
        })
    }

    /// The cap of a surface meeting no edge: a closed surface (sphere) is either outside the
    /// material or entirely inside it, and then the whole surface is the cap (the exact
    /// point-in-solid test decides; a probe it cannot decide is an error).
    fn whole_surface_cap(&self, k: usize, base: u32) -> Result<SurfaceCap, CutError> {
        let names = self.names;
        let surf = self.fam.surface(k);
        let Some(cv) = self.fam.curved(k).filter(|c| c.is_closed()) else {
            return Ok(SurfaceCap::NONE);
        };
        let Some((wp, wt)) = cv.whole(names.chord) else {
            return Ok(SurfaceCap::NONE);
        };
        let probe = wp[0];
        match tessera_mesh::inside::contains(self.mesh, probe) {
            Some(true) => {
                let tris: Vec<[u32; 3]> = wt
                    .iter()
                    .map(|t| [base + t[0], base + t[1], base + t[2]])
                    .collect();
                let area = wt
                    .iter()
                    .map(|t| tri_area(wp[t[0] as usize], wp[t[1] as usize], wp[t[2] as usize]))
                    .sum();
                let info = CapInfo {
                    set: names.set as usize,
                    plane: names.plane_ids[k],
                    cell: self.cells.to_vec(),
                    normal: surf.normal_at(probe),
                    area,
                    triangles: tris.len(),
                    loops: Vec::new(),
                };
                Ok(SurfaceCap {
                    tris,
                    points: wp,
                    splits: Vec::new(),
                    info: Some(info),
                    open: None,
                })
            }
            Some(false) => Ok(SurfaceCap::NONE),
            None => Err(self.cap_err(
                k,
                "cannot decide whether the sphere lies inside the model \
                 (every probe ray grazes an edge); change its radius slightly"
                    .to_string()
                    .into(),
            )),
        }
    }

    /// Step 5: every cell compacted into a closed mesh with per-face provenance (whole
    /// triangles, fan triangles, the caps of the surfaces below and above it), in parallel.
    /// The level array becomes the vertex map of the cells: a vertex at an even level 2s
    /// belongs to cell s alone, which records its local number there (flagged); vertices on
    /// a surface and cut vertices are shared by two cells and mapped per cell.
    fn assemble(
        &self,
        levels: Vec<u32>,
        by_cell: &Cells,
        counts: &[usize],
        spanned: Spanned,
        cap_tris: &[Vec<[u32; 3]>],
        splits: &SplitMap,
    ) -> Result<Vec<Option<Work>>, CutError> {
        let (pos, tris, np, names) = (self.pos, self.tris, self.np, self.names);
        let Spanned { new_pos, split, .. } = spanned;
        let at = |v: u32| point(pos, &new_pos, v);
        let local: Vec<AtomicU32> = levels.into_iter().map(AtomicU32::new).collect();
        let tags = self.mesh.face_tags.as_ref();
        // (each cell consumes its split faces, so they are freed as the cells are built)
        split
            .into_par_iter()
            .enumerate()
            .map(|(s, split)| {
                let nf = counts[s]
                    + split.len()
                    + if s < np { cap_tris[s].len() } else { 0 }
                    + if s > 0 { cap_tris[s - 1].len() } else { 0 };
                if nf == 0 {
                    return None;
                }
                let mut faces: Vec<[u32; 3]> = Vec::with_capacity(nf);
                let mut orig: Vec<OriginCode> = Vec::with_capacity(nf);
                let mut ftags: Option<Vec<u32>> = tags.map(|_| Vec::with_capacity(nf));
                by_cell.whole(s, |t| {
                    faces.push(tris[t as usize]);
                    orig.push(self.origin_of(t as usize));
                    if let (Some(ft), Some(tg)) = (ftags.as_mut(), tags) {
                        ft.push(tg[t as usize]);
                    }
                });
                for &(f, t) in &split {
                    faces.push(f);
                    orig.push(self.origin_of(t as usize));
                    if let (Some(ft), Some(tg)) = (ftags.as_mut(), tags) {
                        ft.push(tg[t as usize]);
                    }
                }
                drop(split);
                if s < np {
                    let o = OriginCode::pack(FaceOrigin::Cap {
                        set: names.set,
                        plane: names.plane_ids[s],
                        side: Side::Negative,
                    });
                    for f in &cap_tris[s] {
                        faces.push(*f);
                        orig.push(o);
                    }
                    if let Some(ft) = ftags.as_mut() {
                        ft.extend(std::iter::repeat(CAP_TAG).take(cap_tris[s].len()));
                    }
                }
                if s > 0 {
                    let o = OriginCode::pack(FaceOrigin::Cap {
                        set: names.set,
                        plane: names.plane_ids[s - 1],
                        side: Side::Positive,
                    });
                    for f in &cap_tris[s - 1] {
                        faces.push([f[0], f[2], f[1]]);
                        orig.push(o);
                    }
                    if let Some(ft) = ftags.as_mut() {
                        ft.extend(std::iter::repeat(CAP_TAG).take(cap_tris[s - 1].len()));
                    }
                }
                if !splits.is_empty() {
                    let fits = split_faces(&mut faces, splits, at, |f| {
                        orig.push(orig[f]);
                        if let Some(ft) = ftags.as_mut() {
                            ft.push(ft[f]);
                        }
                    });
                    if !fits {
                        return Some(Err(CutError::Cap {
                            set: names.set as usize,
                            plane: names.plane_ids[s.min(np - 1)],
                            kind: CapFailureKind::Other,
                            message: "the model touches itself on the surface, and a face \
                                      along the contact could not be split to meet the cap; \
                                      shift the surface slightly"
                                .into(),
                            at: Vec::new(),
                        }));
                    }
                }
                let positions = compact_cell(&mut faces, &local, at);
                let mut c = self.cells.to_vec();
                c.push(s as u32);
                Some(Ok(Work {
                    mesh: Mesh {
                        positions,
                        triangles: faces,
                        face_tags: ftags,
                    },
                    origins: orig,
                    cells: c,
                }))
            })
            .map(Option::transpose)
            .collect()
    }
}

/// Step 4, index: the whole triangles of each cell, from the cell array `slab_of` (`counts`
/// per cell, `whole` triangles in all). With up to [`SCAN_CELLS`] cells each cell later scans
/// a 2-byte cell array for its own (cheaper than sorting); with more, a counting sort lists
/// them once.
fn index_cells(slab_of: Vec<u32>, counts: &[usize], ns: usize, whole: usize) -> Cells {
    if ns > SCAN_CELLS {
        let mut start = vec![0usize; ns + 2];
        for i in 0..=ns {
            start[i + 1] = start[i] + counts[i];
        }
        let mut order = vec![0u32; whole];
        let mut fill = start.clone();
        for (t, &s) in slab_of.iter().enumerate() {
            if s != SPAN {
                let b = (s & !TOUCH) as usize;
                order[fill[b]] = t as u32;
                fill[b] += 1;
            }
        }
        drop(slab_of);
        Cells::Sorted { order, start }
    } else {
        // two bytes per triangle from here on (the flags are no longer needed)
        let cells: Vec<u16> = slab_of
            .par_iter()
            .map(|&s| {
                if s == SPAN {
                    u16::MAX
                } else {
                    (s & !TOUCH) as u16
                }
            })
            .collect();
        drop(slab_of);
        Cells::Scan(cells)
    }
}

/// An edge of the cap that would be used more than twice on one side (cap triangles plus that
/// side's surface faces lying on the surface), if any.
fn overused_edge(cap: &[[u32; 3]], surface: &[(u32, u32)]) -> Option<(u32, u32)> {
    let key = |a: u32, b: u32| (a.min(b), a.max(b));
    let mut count: FxHashMap<(u32, u32), u32> = FxHashMap::default();
    for t in cap {
        for e in 0..3 {
            *count.entry(key(t[e], t[(e + 1) % 3])).or_insert(0) += 1;
        }
    }
    for &(a, b) in surface {
        if let Some(c) = count.get_mut(&key(a, b)) {
            *c += 1;
        }
    }
    count.into_iter().find(|(_, c)| *c > 2).map(|(e, _)| e)
}

/// Flag on an entry of the cell vertex map: the vertex's local number is already assigned.
const MAPPED: u32 = 1 << 31;

/// [`compact`] for one cell of a family cut, through the shared map `local` (see step 5 of
/// [`cut_family`]): entries of the cell's own vertices (even level) are claimed by this cell
/// only, so concurrent cells never touch the same entry; shared vertices use a small hash map.
fn compact_cell(
    faces: &mut [[u32; 3]],
    local: &[AtomicU32],
    at: impl Fn(u32) -> [f64; 3],
) -> Vec<[f64; 3]> {
    let mut out = Vec::with_capacity(faces.len() / 2 + 16);
    let mut shared: FxHashMap<u32, u32> = FxHashMap::default();
    for f in faces.iter_mut() {
        for v in f.iter_mut() {
            let own = local
                .get(*v as usize)
                .map(|e| (e, e.load(Ordering::Relaxed)));
            *v = match own {
                Some((_, x)) if x & MAPPED != 0 => x & !MAPPED,
                Some((e, x)) if x & 1 == 0 => {
                    let id = out.len() as u32;
                    out.push(at(*v));
                    e.store(id | MAPPED, Ordering::Relaxed);
                    id
                }
                _ => *shared.entry(*v).or_insert_with(|| {
                    out.push(at(*v));
                    (out.len() - 1) as u32
                }),
            };
        }
    }
    out.shrink_to_fit();
    out
}

/// Renumbers the vertices of `faces` densely in first-use order; returns their positions.
pub(crate) fn compact(
    faces: &mut [[u32; 3]],
    total_v: usize,
    at: impl Fn(u32) -> [f64; 3],
) -> Vec<[f64; 3]> {
    // A closed mesh has about half as many vertices as faces: reserve that, not a doubling.
    let mut out = Vec::with_capacity(faces.len() / 2 + 16);
    if faces.len() * 8 >= total_v {
        let mut map = vec![u32::MAX; total_v];
        for f in faces.iter_mut() {
            for v in f.iter_mut() {
                let m = &mut map[*v as usize];
                if *m == u32::MAX {
                    *m = out.len() as u32;
                    out.push(at(*v));
                }
                *v = *m;
            }
        }
    } else {
        let mut map: FxHashMap<u32, u32> = FxHashMap::default();
        for f in faces.iter_mut() {
            for v in f.iter_mut() {
                let id = *map.entry(*v).or_insert_with(|| {
                    out.push(at(*v));
                    (out.len() - 1) as u32
                });
                *v = id;
            }
        }
    }
    out.shrink_to_fit();
    out
}
