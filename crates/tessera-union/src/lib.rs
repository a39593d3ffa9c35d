//! # tessera-union
//!
//! Exact self-union: a mesh whose shells overlap or whose triangles cut through each other
//! becomes one solid — the boundary of the region where the input's winding number is at
//! least 1 — before Tessera cuts it. Slicers fill by non-zero winding, so this is what a
//! printer would make of the file; the cut then sees what will be printed.
//!
//! ## Catalogue
//! - [`union`]: the whole operation, with a [`UnionReport`]; [`inspect`]: the intersection
//!   test alone (what `tessera info` shows) with an [`Inspection`].
//! - `embed`: certified embedded patches (exact `orient2d`, a simple projected boundary):
//!   pairs inside one never cross, so only pairs across patches are tested.
//! - `broad`: candidate pairs from a uniform grid over triangle boxes, built in parallel.
//! - `filter`: a semi-static filter on each triangle's plane and the exact early-outs that
//!   reject neighbours (pairs sharing a vertex or an edge) without the full pair test.
//! - `intersect`: exact triangle–triangle classification (orient3d) and the shared point keys.
//! - `arrange`: intersected triangles (and coplanar clusters) re-triangulated with
//!   tessera-triangulate's CDT, the intersection segments as constraints.
//! - `coincide`: symbolic identity of constructed points on one edge (exact expansions).
//! - `winding`: generalized winding numbers (solid angles).
//! - `predicates`: the local wrapper over the exact predicates.
//!
//! ## Algorithm (choices)
//! 0. **One point per position**: vertices with bit-identical positions are welded (looked
//!    for where the patches of step 1 leave room for them; repair splits sheets touching at an edge or a vertex into copies of the vertices
//!    there; two ids at one place would be two points the arrangement cannot tell apart).
//!    Shells are still read from the input's own topology, so sheets repair separated stay
//!    separate shells for the nesting test. A mesh with nothing to do is returned as given.
//! 1. **Patches**: the surface is covered by patches certified embedded (`embed`: every
//!    triangle's exact projected orientation on one coordinate plane has one sign and the
//!    patch's boundary projects to one simple polygon, so its projection covers each point
//!    at most once and no two of its triangles meet except in shared vertices and edges).
//!    Pairs inside a patch are skipped; only triangles whose box overlaps another patch's box
//!    (and every uncertified one) enter the broad phase. A clean sphere is two hemispheres
//!    and its grid holds the triangles along the equator.
//!    **Broad phase**: a dense uniform grid over `f32` boxes rounded outward (cell ≈ the
//!    mean triangle extent, at most two cells per triangle), walked in parallel with a sweep
//!    per cell; pairs of triangles whose boxes overlap. Neighbours (a shared vertex or edge:
//!    almost every candidate of a clean mesh) and separated pairs are rejected by exact signs
//!    against each triangle's plane, a semi-static filter first (`filter`), before the full
//!    pair test. A mesh with no crossing pair and one shell stops here (what a clean mesh
//!    pays: one edge table for the patches, the shells and PWN, the patches, the boxes).
//!    Repeated positions are looked for among the grid's triangles only (elsewhere the
//!    patches prove there are none); when there are some, the pairs are searched again on the
//!    exactly welded mesh (step 0).
//! 2. **Narrow phase**: per pair, exact signs (orient3d, orient2d in the shared plane for
//!    coplanar pairs) decide whether and where they cross; the crossing's endpoints are named
//!    by point keys (vertex, edge × face, edge × edge, three faces) so a point computed once in
//!    f64 is the same vertex for every triangle using it. A point records "edge `e` crosses the
//!    plane of face `f`" only where `e` strictly crosses it (a seam edge lying in the plane
//!    would otherwise merge its distinct points as one line–plane crossing), and crossing
//!    points are placed from exact orientations rounded once. Points on one edge with
//!    different keys that are exactly one point (three edges concurrent, two planes through
//!    one point of the edge) are merged by an exact test (`coincide`). Pairs that touch without crossing
//!    are left alone, except an edge lying in another face's plane (that face crossing the
//!    edge's plane): the surface crosses the face along the edge when the edge's other face
//!    (a manifold edge) lies on the plane's other side, which no single pair shows, so the
//!    neighbours decide and the face is split along the edge.
//! 3. **Arrangement**: each intersected triangle, or each cluster of coplanar triangles with
//!    overlapping interiors, is re-triangulated in its plane by constrained Delaunay with its
//!    split edges and the intersection segments as constraints; where two intersection curves
//!    cross inside a face the three faces' common point is added (a second pass). Where the
//!    triangulator finds a point whose rounded position lies on an edge or curve piece, that
//!    piece is split at the point in every face using it (or two points at one position are
//!    merged) and the arrangement is repeated (at most `MAX_FIX_ROUNDS`): near-coincident
//!    input resolved by a rounding-sized snap that keeps the faces conforming.
//! 4. **Labels**: faces are grouped into *patches* (joined across edges that are not on an
//!    intersection curve); one generalized winding number query per patch, at a point of its
//!    largest face with the sheet through it left out, gives the winding on both sides
//!    (`w ± cover / 2`). A face is kept when one side has `w ≥ 1` and the other `w ≤ 0`,
//!    turned so that it faces the `w ≤ 0` side; coplanar copies facing the same way become
//!    one face (their cover is 2 and only one triangle exists per region), opposite copies
//!    cancel. A face of a coplanar cluster is read without the whole cluster (members not
//!    over it add exactly nothing), and cluster faces with the same cover, or of one sheet
//!    meeting in the plane, join one patch; faces with cover 0 are dropped unread.
//!    Patches of at most `LABEL_CHECK_FACES` faces are read at up to `LABEL_CHECKS` faces in
//!    different planes, which must agree. Patches whose winding is not an integer (within 0.2)
//!    lie on *flaps* of input that is not closed: they are dropped and counted; on PWN input
//!    (where that cannot happen exactly) such a patch, or disagreeing checks, is refused as
//!    [`UnionError::TooClose`] — unless all such faces are slivers narrower than `THIN` of
//!    the model, which are settled by closure (all dropped or all kept, whichever closes).
//! 5. **Weld and check**: faces share point ids, so the result is welded by construction; it
//!    is checked closed (every edge on two faces, opposite directions) or refused.
//!
//! 6. **Touching parts**: edges of the result on four faces (parts of the solid touching
//!    along an edge) are counted ([`UnionReport::touching_edges`]); the caller (the pipeline's
//!    `self_union`) splits them into sheets and moves the copies apart for writing with
//!    `tessera_mesh::pinch` ([`UnionReport::touching_separated`]).
//!
//! Guarantees: on closed, consistently oriented (PWN) input whose intersections the
//! arrangement resolves, the result is closed and consistently oriented, encloses exactly the
//! region `w ≥ 1` (up to the f64 positions of new points), and faces keep their source face's
//! tag. Otherwise a typed [`UnionError`] says where it failed; near-coincidences that `f64`
//! positions cannot carry are [`UnionError::TooClose`] with a [`Closeness`]. The result is
//! never returned open or inconsistent (the last check). A mesh with no crossing pairs and
//! no shell inside another is returned unchanged. What is not guaranteed: the labels are
//! solid-angle sums in `f64`, and a patch that no curve separates although it runs within a
//! rounding of another surface can be labelled at a point on the wrong side; the checks at
//! several faces catch that when the checked faces straddle it (property tests on rotated,
//! ulp-perturbed boxes have found no wrong volume since), but it is a check, not a proof.
//!
//! Complexity: O(n α(n)) for the patches when they certify (O(n log n) worst case), O(m)
//! expected for the broad phase (m triangles entering it), O(k) for k candidate pairs,
//! O(Σ c log c) for the arrangement of the intersected triangles, and O(P · n) for the winding
//! queries of P patches (P is small: about the number of shells and curve-bounded regions).

mod arrange;
mod broad;
mod coincide;
mod embed;
#[cfg(test)]
mod embed_tests;
mod error;
#[cfg(test)]
mod fast_path_tests;
mod filter;
mod intersect;
mod predicates;
#[cfg(test)]
mod test_corpus;
mod winding;

pub use arrange::MAX_CLUSTER;
pub use error::{Closeness, UnionError};

use arrange::{arrange, three_planes, ClusterOut, Ctx, Failure, Fix, SegRef};
use intersect::{collinear_edges, edge, intersect_pair, Edge, Key, PairOut};
use rayon::prelude::*;
use rustc_hash::{FxHashMap, FxHashSet};
use tessera_mesh::topology::{EdgeTable, UnionFind};
use tessera_mesh::{Mesh, TopologyReport};

/// Options of [`union`].
#[derive(Clone, Debug, PartialEq)]
pub struct UnionOptions {
    /// The most intersecting pairs to resolve (a named limit against runaway inputs).
    pub max_pairs: usize,
}

/// The default limit of intersecting pairs.
pub const MAX_PAIRS: usize = 2_000_000;

/// The most rounds of arrangement fixes (see [`UnionReport::arrangement_fixes`]).
const MAX_FIX_ROUNDS: usize = 8;

/// Faces narrower than this fraction of the model's diagonal whose winding reads fractional
/// are decided by closure (see [`UnionReport::sliver_faces_settled`]).
const THIN: f64 = 1e-9;

/// The most vertices of a shell the nesting test reads the other shells' winding at.
const NEST_TRIES: usize = 16;

/// The most faces a patch is labelled at (in different planes): they must agree.
const LABEL_CHECKS: usize = 4;
/// Patches with more faces than this are labelled at their largest face only (large smooth
/// patches, far from the intersection curves; the checks cost one winding query each).
const LABEL_CHECK_FACES: usize = 256;

impl Default for UnionOptions {
    fn default() -> Self {
        UnionOptions {
            max_pairs: MAX_PAIRS,
        }
    }
}

/// What [`inspect`] found.
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize)]
pub struct Inspection {
    /// Pairs of triangles that cross (a segment of positive length in common).
    pub intersecting_pairs: usize,
    /// Pairs of coplanar triangles whose interiors overlap.
    pub coplanar_overlaps: usize,
    /// Shells (edge-connected components) that cross another shell or lie inside one.
    pub overlapping_shells: usize,
    /// Every edge is used as often in one direction as in the other: the winding number is
    /// piecewise constant, so the winding-number union is well defined.
    pub pwn: bool,
}

impl Inspection {
    /// The union has something to do.
    pub fn needs_union(&self) -> bool {
        self.intersecting_pairs > 0 || self.coplanar_overlaps > 0 || self.overlapping_shells > 0
    }
}

/// What [`union`] did.
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize)]
pub struct UnionReport {
    /// The intersection test's findings on the input.
    pub inspection: Inspection,
    /// Input triangles re-triangulated along intersection curves.
    pub triangles_split: usize,
    /// Points where three faces meet (two curves crossing inside a face).
    pub triple_points: usize,
    /// Patches labelled (one winding-number query each).
    pub patches: usize,
    /// Faces dropped because they lie inside the solid (winding ≥ 1 on both sides) or between
    /// cancelling copies.
    pub faces_dropped: usize,
    /// Faces dropped because their winding number is not an integer (flaps of non-PWN input).
    pub flap_faces_trimmed: usize,
    /// Edges of the result on four (or more) faces: parts of the solid touching along an
    /// edge (the result is still PWN; the pipeline splits them into sheets and moves the
    /// copies apart, [`touching_separated`](Self::touching_separated)).
    pub touching_edges: usize,
    /// How the touching edges and vertices were moved apart so that the solid is a
    /// 2-manifold as written ([`tessera_mesh::pinch::separate_touching`]; filled by the step
    /// that runs it after the union, the pipeline's `self_union`).
    pub touching_separated: Option<tessera_mesh::pinch::Separation>,
    /// Inside-out shells crossing another shell, turned outward first (a shell crossing
    /// another cannot be a cavity).
    pub shells_turned_outward: usize,
    /// Input shells contributing no face to the result (inside another).
    pub shells_swallowed: usize,
    /// Rounds of the arrangement repeated because a point's rounded position fell onto an
    /// edge or curve piece (that piece split there everywhere) or two points fell on one
    /// position (merged): near-coincident input resolved by a rounding-sized snap.
    pub arrangement_fixes: usize,
    /// Faces a rounding thin (slivers between near-coincident pieces) whose winding number
    /// could not be read, decided by closure: all dropped or all kept, whichever closes the
    /// result (the volume at stake is below a rounding).
    pub sliver_faces_settled: usize,
    /// Triangles in / out.
    pub triangles_in: usize,
    /// Triangles written.
    pub triangles_out: usize,
    /// Whether the mesh changed.
    pub changed: bool,
}

impl UnionReport {
    /// Lines describing what the union did, for people (empty when nothing changed).
    pub fn lines(&self) -> Vec<String> {
        let mut l = Vec::new();
        if !self.changed {
            return l;
        }
        let i = &self.inspection;
        l.push(format!(
            "self-union: {} crossing triangle pairs, {} coplanar overlaps, {} overlapping shells resolved",
            i.intersecting_pairs, i.coplanar_overlaps, i.overlapping_shells
        ));
        l.push(format!(
            "self-union: {} triangles split, {} inner faces dropped, {} shells inside others removed, {} -> {} triangles",
            self.triangles_split, self.faces_dropped, self.shells_swallowed, self.triangles_in, self.triangles_out
        ));
        if self.flap_faces_trimmed > 0 {
            l.push(format!(
                "self-union: {} faces of open flaps trimmed (the input is not PWN)",
                self.flap_faces_trimmed
            ));
        }
        if self.touching_edges > 0 {
            l.push(format!(
                "self-union: {} edges where parts of the solid touch (four faces on one edge)",
                self.touching_edges
            ));
        }
        if let Some(s) = &self.touching_separated {
            l.push(format!(
                "self-union: {} touching points moved apart by {} mm into their own side                  ({} triangles added, {} mm3 of volume moved)",
                s.points,
                tessera_mesh::fmt_num(s.shift),
                s.triangles_added,
                tessera_mesh::fmt_num(s.volume_moved)
            ));
        }
        l
    }
}

/// Renames the constructed points of the edge lists and segments by `canon` (merged points
/// take one name): each edge's points sorted and deduplicated, segments that became one point
/// dropped.
fn rename_points(
    edge_pts: &mut FxHashMap<Edge, Vec<u32>>,
    segs: &mut FxHashMap<u32, Vec<SegRef>>,
    canon: impl Fn(u32) -> u32,
) {
    for l in edge_pts.values_mut() {
        for x in l.iter_mut() {
            *x = canon(*x);
        }
        l.sort_unstable();
        l.dedup();
    }
    for l in segs.values_mut() {
        for sg in l.iter_mut() {
            sg.p = canon(sg.p);
            sg.q = canon(sg.q);
        }
        l.retain(|sg| sg.p != sg.q);
    }
}

/// Everything the narrow phase found, merged into shared ids.
struct Found {
    points: Vec<[f64; 3]>,
    edge_pts: FxHashMap<Edge, Vec<u32>>,
    segs: FxHashMap<u32, Vec<SegRef>>,
    rep: Vec<u32>,
    intersecting_pairs: usize,
    coplanar_overlaps: usize,
    /// Pairs of faces that cross or overlap.
    pairs: Vec<(u32, u32)>,
}

/// Every pair of triangles that crosses, overlaps or touches in one plane (the exact pair
/// test on the broad phase's candidates, neighbours rejected by the plane filter first).
/// What the intersection test found: the pairs (as [`pair_outs`] gives them, on `welded`
/// when that is `Some`, else on the mesh itself) and the input's shells.
struct Scan {
    welded: Option<Mesh>,
    outs: Vec<(u32, u32, PairOut)>,
    shells: Shells,
}

/// The intersection test. Pairs inside one certified embedded patch (`embed`) are skipped:
/// they meet only in shared vertices and edges, so the pair test would report nothing for
/// them; only the triangles near other patches enter the grid. One edge table gives the
/// patches' neighbours, the PWN test and the shells (shells as the input has them: sheets
/// repair split apart stay apart). Two vertex ids at one position (the patches tell where
/// they can be: among the grid's triangles) send the pairs to the exactly welded mesh, as
/// before the patches; the shells stay the input's.
fn scan(mesh: &Mesh) -> Scan {
    let (pos, tris) = (&mesh.positions, &mesh.triangles);
    let (edges, boxes) = rayon::join(|| EdgeTable::new(mesh), || broad::boxes_of(pos, tris));
    let adj = embed::Adjacency::of(tris.len(), &edges);
    let patches = embed::certify(pos, tris, &adj.nb, &boxes);
    let members = embed::candidates(&patches, &boxes);
    let members = (members.len() < tris.len()).then_some(members);
    if embed::duplicate_positions(pos, tris, members.as_deref()) {
        if let Some(w) = welded_exactly(mesh) {
            let shells = Shells::from(mesh, &edges);
            drop((edges, adj, patches, boxes, members));
            let outs = pair_outs(&w);
            return Scan {
                welded: Some(w),
                outs,
                shells,
            };
        }
    }
    let shells = if tris.iter().any(tessera_mesh::topology::is_degenerate) {
        Shells::from(mesh, &edges)
    } else {
        let (label, count) = embed::shell_labels(&adj, &patches);
        Shells {
            label,
            count,
            pwn: adj.balanced && !tris.is_empty(),
            // no edge used by more than a manifold pair (the joins are those edges' uses)
            manifold: adj.joins.is_empty(),
        }
    };
    drop((edges, adj));
    let outs = search(mesh, boxes, members, &patches);
    Scan {
        welded: None,
        outs,
        shells,
    }
}

/// The pair search over `members` (all when `None`), pairs inside one certified patch
/// skipped, `EdgeInPlane` pairs settled.
fn search(
    mesh: &Mesh,
    boxes: Vec<broad::Bx>,
    members: Option<Vec<u32>>,
    patches: &embed::Patches,
) -> Vec<(u32, u32, PairOut)> {
    let (pos, tris) = (&mesh.positions, &mesh.triangles);
    let outs = broad::filter_pairs_in(
        pos,
        tris,
        true,
        boxes,
        members,
        Some(&patches.label),
        |a, b| match intersect_pair(pos, tris, a, b) {
            PairOut::None => None,
            o => Some(o),
        },
    );
    edges_crossing_planes(pos, tris, outs)
}

/// Every pair of triangles that crosses, overlaps or touches in one plane (the exact pair
/// test on the broad phase's candidates, neighbours rejected by the plane filter first,
/// pairs inside one certified patch skipped).
fn pair_outs(mesh: &Mesh) -> Vec<(u32, u32, PairOut)> {
    let (pos, tris) = (&mesh.positions, &mesh.triangles);
    let edges = EdgeTable::new(mesh);
    let adj = embed::Adjacency::of(tris.len(), &edges);
    drop(edges);
    let boxes = broad::boxes_of(pos, tris);
    let patches = embed::certify(pos, tris, &adj.nb, &boxes);
    drop(adj);
    let members = embed::candidates(&patches, &boxes);
    let members = (members.len() < tris.len()).then_some(members);
    search(mesh, boxes, members, &patches)
}

/// [`pair_outs`] without the patches: every box-overlapping pair goes through the filter and
/// the exact test (the reference the patches are tested against).
#[cfg(test)]
fn pair_outs_unpatched(mesh: &Mesh) -> Vec<(u32, u32, PairOut)> {
    let (pos, tris) = (&mesh.positions, &mesh.triangles);
    let outs = broad::filter_pairs(pos, tris, true, |a, b| {
        match intersect_pair(pos, tris, a, b) {
            PairOut::None => None,
            o => Some(o),
        }
    });
    edges_crossing_planes(pos, tris, outs)
}

fn narrow(mesh: &Mesh, outs: Vec<(u32, u32, PairOut)>) -> Found {
    let (pos, tris) = (&mesh.positions, &mesh.triangles);
    let nt = tris.len();
    let mut cl = UnionFind::new(nt);
    let mut coplanar_overlaps = 0;
    for (a, b, o) in &outs {
        if let PairOut::Coplanar(_) = o {
            cl.union(*a, *b);
            coplanar_overlaps += 1;
        }
    }
    // representative: the smallest face of the cluster
    let mut rep: Vec<u32> = (0..nt as u32).collect();
    let mut root_min: FxHashMap<u32, u32> = FxHashMap::default();
    if coplanar_overlaps > 0 {
        for f in 0..nt as u32 {
            let r = cl.find(f);
            let m = root_min.entry(r).or_insert(f);
            rep[f as usize] = *m;
        }
    }
    // edges on one line: a crossing of that line is one point whichever edge names it
    let mut line_ix: FxHashMap<Edge, u32> = FxHashMap::default();
    let mut line_pairs: Vec<(u32, u32)> = Vec::new();
    for (a, b, _) in &outs {
        for (e, g) in collinear_edges(pos, tris, *a, *b) {
            let n = line_ix.len() as u32;
            let i = *line_ix.entry(e).or_insert(n);
            let n = line_ix.len() as u32;
            let j = *line_ix.entry(g).or_insert(n);
            line_pairs.push((i, j));
        }
    }
    let mut line_of: FxHashMap<Edge, Edge> = FxHashMap::default();
    if !line_pairs.is_empty() {
        let mut luf = UnionFind::new(line_ix.len());
        for &(i, j) in &line_pairs {
            luf.union(i, j);
        }
        let mut by_root: FxHashMap<u32, Edge> = FxHashMap::default();
        let mut edges: Vec<(Edge, u32)> = line_ix.iter().map(|(e, &i)| (*e, i)).collect();
        edges.sort_unstable();
        for (e, i) in edges {
            let r = luf.find(i);
            let first = *by_root.entry(r).or_insert(e);
            line_of.insert(e, first);
        }
    }
    let line = |e: Edge| line_of.get(&e).copied().unwrap_or(e);
    let canon_key = |k: Key| match k {
        Key::EF(e, f) => Key::EF(line(e), rep[f as usize]),
        Key::EE(a, b) => {
            let (a, b) = (line(a), line(b));
            if a <= b {
                Key::EE(a, b)
            } else {
                Key::EE(b, a)
            }
        }
        k => k,
    };
    let mut points: Vec<[f64; 3]> = pos.clone();
    let mut ids: FxHashMap<Key, u32> = FxHashMap::default();
    let mut alias_uf: Vec<u32> = Vec::new(); // over new points, offset by nv
    let nv = pos.len() as u32;
    let mut id_of =
        |k: Key, p: [f64; 3], points: &mut Vec<[f64; 3]>, alias_uf: &mut Vec<u32>| -> u32 {
            if let Key::V(v) = k {
                return v;
            }
            *ids.entry(canon_key(k)).or_insert_with(|| {
                points.push(p);
                alias_uf.push((points.len() - 1) as u32);
                (points.len() - 1) as u32
            })
        };
    fn root(uf: &[u32], nv: u32, mut x: u32) -> u32 {
        while x >= nv && uf[(x - nv) as usize] != x {
            x = uf[(x - nv) as usize];
        }
        x
    }
    let mut edge_pts: FxHashMap<Edge, Vec<u32>> = FxHashMap::default();
    let mut segs: FxHashMap<u32, Vec<SegRef>> = FxHashMap::default();
    let mut plane_alias: FxHashMap<(Edge, u32), u32> = FxHashMap::default();
    let mut intersecting_pairs = 0;
    let mut pairs = Vec::new();
    // what crosses each edge at each constructed point on it (see coincide)
    let mut defs: Vec<(Edge, u32, coincide::Definer)> = Vec::new();
    let corner = |v: u32| pos[v as usize];
    let define =
        |key: Key, id: u32, on: &[Edge], defs: &mut Vec<(Edge, u32, coincide::Definer)>| {
            for &e in on {
                let d = match key {
                    Key::EF(_, f) => {
                        let t = tris[f as usize];
                        coincide::Definer::Plane([corner(t[0]), corner(t[1]), corner(t[2])])
                    }
                    Key::EE(a, b) => {
                        let g = if a == e { b } else { a };
                        coincide::Definer::Line(corner(g.0), corner(g.1))
                    }
                    Key::V(_) => continue,
                };
                defs.push((e, id, d));
            }
        };
    // faces around the edges of coplanar crossings: where another line crosses such an edge
    // it crosses those faces' planes too (the same point as an edge-face crossing)
    let mut around: FxHashMap<Edge, Vec<u32>> = FxHashMap::default();
    for (_, _, o) in &outs {
        if let PairOut::Coplanar(pts) | PairOut::Touch(pts) = o {
            for p in pts {
                if let Key::EE(..) = p.key {
                    for &e in &p.on_edges {
                        around.entry(e).or_default();
                    }
                }
            }
        }
    }
    if !around.is_empty() {
        for (f, t) in tris.iter().enumerate() {
            for k in 0..3 {
                if let Some(v) = around.get_mut(&edge(t[k], t[(k + 1) % 3])) {
                    v.push(f as u32);
                }
            }
        }
    }
    let mut alias = |id: u32, planes: &[(Edge, u32)], alias_uf: &mut Vec<u32>| -> u32 {
        let mut id = id;
        for &(e, f) in planes {
            let k = (line(e), rep[f as usize]);
            match plane_alias.get(&k) {
                Some(&other) => {
                    // the same crossing of one line with one plane, keyed twice: one point
                    // (the smaller id wins, so an input vertex wins)
                    let (x, y) = (root(alias_uf, nv, other), root(alias_uf, nv, id));
                    if x != y {
                        let (keep, drop) = if x < y { (x, y) } else { (y, x) };
                        if drop >= nv {
                            alias_uf[(drop - nv) as usize] = keep;
                        }
                        id = keep;
                    }
                }
                None => {
                    plane_alias.insert(k, id);
                }
            }
        }
        id
    };
    for (a, b, o) in outs {
        let overlap = matches!(o, PairOut::Coplanar(_));
        match o {
            // settled by edges_crossing_planes
            PairOut::None | PairOut::EdgeInPlane { .. } => {}
            PairOut::Touch(pts) | PairOut::Coplanar(pts) => {
                if overlap {
                    pairs.push((a, b));
                }
                for p in pts {
                    let mut id = id_of(p.key, p.pos, &mut points, &mut alias_uf);
                    if let Key::EE(..) = p.key {
                        let mut planes = Vec::new();
                        for (i, &e) in p.on_edges.iter().enumerate() {
                            let other = p.on_edges[1 - i.min(1)];
                            for &f in around.get(&other).map(|v| v.as_slice()).unwrap_or(&[]) {
                                // only a plane the edge crosses (not one it lies in)
                                let t = tris[f as usize];
                                let c = |v: u32| pos[v as usize];
                                let s0 = predicates::side3(c(t[0]), c(t[1]), c(t[2]), c(e.0));
                                let s1 = predicates::side3(c(t[0]), c(t[1]), c(t[2]), c(e.1));
                                if s0 * s1 < 0 {
                                    planes.push((e, f));
                                }
                            }
                        }
                        id = alias(id, &planes, &mut alias_uf);
                    }
                    define(p.key, id, &p.on_edges, &mut defs);
                    for e in p.on_edges {
                        edge_pts.entry(e).or_default().push(id);
                    }
                }
            }
            PairOut::Segment {
                p,
                q,
                along_a,
                along_b,
            } => {
                intersecting_pairs += 1;
                pairs.push((a, b));
                let mut ends = [0u32; 2];
                for (slot, r) in [p, q].into_iter().enumerate() {
                    let id = id_of(r.key, r.pos, &mut points, &mut alias_uf);
                    let id = alias(id, &r.plane, &mut alias_uf);
                    define(r.key, id, &r.on_edges, &mut defs);
                    for e in r.on_edges {
                        edge_pts.entry(e).or_default().push(id);
                    }
                    ends[slot] = id;
                }
                segs.entry(a).or_default().push(SegRef {
                    other: b,
                    p: ends[0],
                    q: ends[1],
                    along: along_a,
                });
                segs.entry(b).or_default().push(SegRef {
                    other: a,
                    p: ends[0],
                    q: ends[1],
                    along: along_b,
                });
            }
        }
    }
    // points whose f64 positions coincide are one vertex (two keys the exact tests tell apart
    // but whose constructions round to the same place: keeping both would give the
    // triangulator two points at one position)
    let mut at: FxHashMap<[u64; 3], u32> = FxHashMap::default();
    for v in 0..nv {
        at.entry(points[v as usize].map(f64::to_bits)).or_insert(v);
    }
    for id in nv..points.len() as u32 {
        let b = points[id as usize].map(|x| (x + 0.0).to_bits());
        match at.get(&b) {
            Some(&o) => {
                let (x, y) = (root(&alias_uf, nv, o), root(&alias_uf, nv, id));
                let (keep, drop) = if x < y { (x, y) } else { (y, x) };
                if drop >= nv && keep != drop {
                    alias_uf[(drop - nv) as usize] = keep;
                }
            }
            None => {
                at.insert(b, id);
            }
        }
    }
    // constructed points on one edge that are exactly one point (three edges concurrent, two
    // planes meeting the edge at one point): one vertex
    if !defs.is_empty() {
        let mut by_edge: FxHashMap<Edge, Vec<(u32, coincide::Definer)>> = FxHashMap::default();
        for (e, id, d) in defs {
            by_edge
                .entry(e)
                .or_default()
                .push((root(&alias_uf, nv, id), d));
        }
        let mut edges: Vec<Edge> = by_edge.keys().copied().collect();
        edges.sort_unstable();
        for e in edges {
            let list = &by_edge[&e];
            if list.len() < 2 {
                continue;
            }
            for (a, b) in coincide::coincident_on_edge(&points, e, list) {
                let (x, y) = (root(&alias_uf, nv, a), root(&alias_uf, nv, b));
                let (keep, drop) = if x < y { (x, y) } else { (y, x) };
                if drop >= nv && keep != drop {
                    alias_uf[(drop - nv) as usize] = keep;
                }
            }
        }
    }
    // resolve aliases
    if !alias_uf.is_empty() {
        rename_points(&mut edge_pts, &mut segs, |x| root(&alias_uf, nv, x));
    }
    Found {
        points,
        edge_pts,
        segs,
        rep,
        intersecting_pairs,
        coplanar_overlaps,
        pairs,
    }
}

/// The mesh with its vertices at one position merged, or `None` when every position is
/// distinct. Repair splits sheets touching at a vertex or an edge into separate copies of
/// the vertices there; for the union a position is one point (two ids at one place would
/// be two points the arrangement cannot tell apart), and the winding number does not see
/// the difference. The union's result may then have edges on four faces where solids
/// touch ([`UnionReport::touching_edges`]), which the cut's written check separates.
fn welded_exactly(mesh: &Mesh) -> Option<Mesh> {
    let (_, kept) = tessera_mesh::weld::weld_map_exact(&mesh.positions);
    if kept == mesh.positions.len() {
        return None;
    }
    let mut m = mesh.clone();
    tessera_mesh::weld::weld(&mut m, None);
    debug_assert_eq!(m.positions.len(), kept);
    Some(m)
}

/// Settles the pairs where an edge of one face lies in the other's plane
/// ([`PairOut::EdgeInPlane`]): the surface crosses that plane along the edge when a face on
/// the edge's other side (a manifold edge) has its third vertex strictly on the plane's other side (a ridge
/// poking through a face exactly along its edge, which no single pair sees as a crossing);
/// such a pair becomes its segment (the plane's face is split along the edge), any other is
/// a touch from one side and is dropped. One pass over the faces, only when such pairs exist.
fn edges_crossing_planes(
    pos: &[[f64; 3]],
    tris: &[[u32; 3]],
    outs: Vec<(u32, u32, PairOut)>,
) -> Vec<(u32, u32, PairOut)> {
    let mut around: FxHashMap<Edge, Vec<u32>> = FxHashMap::default();
    for (_, _, o) in &outs {
        if let PairOut::EdgeInPlane { edge, .. } = o {
            around.entry(*edge).or_default();
        }
    }
    if around.is_empty() {
        return outs;
    }
    for (f, t) in tris.iter().enumerate() {
        for k in 0..3 {
            if let Some(v) = around.get_mut(&edge(t[k], t[(k + 1) % 3])) {
                v.push(f as u32);
            }
        }
    }
    let third = |f: u32, e: Edge| {
        let t = tris[f as usize];
        t.into_iter()
            .find(|&v| v != e.0 && v != e.1)
            .unwrap_or(t[0])
    };
    outs.into_iter()
        .filter_map(|(a, b, o)| match o {
            PairOut::EdgeInPlane {
                segment,
                face,
                edge: e,
                plane,
            } => {
                let t = tris[plane as usize];
                let c = |v: u32| pos[v as usize];
                let side = |v: u32| predicates::side3(c(t[0]), c(t[1]), c(t[2]), c(v));
                let mine = side(third(face, e));
                // only across a manifold edge: on an edge with more faces (sheets touching)
                // the face continuing this one's sheet is not known
                let faces = &around[&e];
                let crosses = faces.len() == 2
                    && faces
                        .iter()
                        .any(|&g| g != face && side(third(g, e)) * mine < 0);
                // a segment along an edge of the plane's face too is an edge-to-edge contact
                // at that face's boundary, not a crossing of its interior
                let inside = match &*segment {
                    PairOut::Segment {
                        along_a, along_b, ..
                    } => (if plane == a { along_a } else { along_b }).is_none(),
                    _ => false,
                };
                (crosses && inside).then_some((a, b, *segment))
            }
            o => Some((a, b, o)),
        })
        .collect()
}

/// Every edge is used as often in one direction as in the other (by vertex index): the
/// winding number is piecewise constant, so the union's solid (`w ≥ 1`) is well defined even
/// where sheets overlap or touch along edges on more than two faces. A mesh with an open
/// edge or two faces running one edge the same way is not.
///
/// ```
/// use tessera_mesh::demo;
/// let mut m = demo::cube(2.0);
/// tessera_mesh::weld::weld(&mut m, None);
/// assert!(tessera_union::is_pwn(&m));
/// m.triangles.pop();
/// assert!(!tessera_union::is_pwn(&m));
/// ```
pub fn is_pwn(mesh: &Mesh) -> bool {
    is_pwn_from(mesh, &EdgeTable::new(mesh))
}

/// [`is_pwn`] from the mesh's edge table (which leaves out triangles repeating a vertex: their
/// edges cancel, `a b a` uses `a b` once each way).
fn is_pwn_from(mesh: &Mesh, edges: &EdgeTable) -> bool {
    let mut balanced = true;
    edges.for_each_edge(|_, _, uses| {
        let back = uses.iter().filter(|u| u.1 & 1 == 1).count();
        balanced &= 2 * back == uses.len();
    });
    !mesh.triangles.is_empty() && balanced
}

/// Every edge on exactly two faces.
fn is_manifold_from(edges: &EdgeTable) -> bool {
    let mut two = true;
    edges.for_each_edge(|_, _, uses| two &= uses.len() == 2);
    two
}

/// Shells (edge-connected components) and whether the mesh is PWN, from one edge table.
struct Shells {
    label: Vec<u32>,
    count: usize,
    pwn: bool,
    /// Every edge on exactly two faces (then one shell cannot hold a sheet nested in another).
    manifold: bool,
}

impl Shells {
    #[cfg(test)]
    fn of(mesh: &Mesh) -> Shells {
        Shells::from(mesh, &EdgeTable::new(mesh))
    }

    fn from(mesh: &Mesh, edges: &EdgeTable) -> Shells {
        let (label, count) = tessera_mesh::topology::shell_labels(mesh, edges);
        Shells {
            pwn: is_pwn_from(mesh, edges),
            manifold: is_manifold_from(edges),
            label,
            count,
        }
    }

    /// Triangles per shell.
    fn members(&self) -> Vec<Vec<u32>> {
        let mut out = vec![Vec::new(); self.count];
        for (t, &l) in self.label.iter().enumerate() {
            out[l as usize].push(t as u32);
        }
        out
    }
}

/// Shells (edge-connected) and, per shell, whether it crosses another or lies inside one
/// (outward shell at winding ≥ 1 of the others, or an inward one at winding ≤ 0).
fn shell_overlaps(mesh: &Mesh, pairs: &[(u32, u32)], shells: &Shells) -> (Vec<u32>, Vec<bool>) {
    let shell = shells.label.clone();
    let mut over = vec![false; shells.count];
    if shells.count <= 1 {
        return (shell, over); // one shell: nothing to cross or lie in
    }
    let comps = shells.members();
    for &(a, b) in pairs {
        let (sa, sb) = (shell[a as usize], shell[b as usize]);
        if sa != sb {
            over[sa as usize] = true;
            over[sb as usize] = true;
        }
    }
    if comps.len() > 1 {
        let boxes: Vec<tessera_mesh::Aabb> = comps
            .iter()
            .map(|c| {
                let mut b = tessera_mesh::Aabb::EMPTY;
                for &t in c {
                    for &v in &mesh.triangles[t as usize] {
                        b.include(mesh.positions[v as usize]);
                    }
                }
                b
            })
            .collect();
        let flags: Vec<bool> = (0..comps.len())
            .into_par_iter()
            .map(|s| {
                if over[s] {
                    return true;
                }
                // the others' winding at a vertex of this shell; a vertex lying on another
                // shell (a shared corner, a face within a rounding of another's) reads a
                // fraction, so the next vertex is tried; a shell none of whose first
                // NEST_TRIES vertices reads clearly is unioned in full (the labels decide)
                let winding_at = |q: [f64; 3]| {
                    let mut w = 0.0;
                    for (o, c) in comps.iter().enumerate() {
                        if o == s || !inside_box(&boxes[o], q) {
                            continue;
                        }
                        let tris: Vec<[u32; 3]> =
                            c.iter().map(|&t| mesh.triangles[t as usize]).collect();
                        w += winding::winding_number(&mesh.positions, &tris, q, &[]);
                    }
                    w
                };
                let mut tried: Vec<u32> = Vec::new();
                let mut clear = None;
                'find: for &t in &comps[s] {
                    for v in mesh.triangles[t as usize] {
                        if tried.contains(&v) {
                            continue;
                        }
                        if tried.len() == NEST_TRIES {
                            break 'find;
                        }
                        tried.push(v);
                        let w = winding_at(mesh.positions[v as usize]);
                        if (w - w.round()).abs() < 0.1 {
                            clear = Some(w.round());
                            break 'find;
                        }
                    }
                }
                let Some(w) = clear else {
                    return true;
                };
                let own: Vec<usize> = comps[s].iter().map(|&t| t as usize).collect();
                let vol = mesh.submesh(&own).volume();
                (vol > 0.0 && w >= 1.0) || (vol < 0.0 && w <= 0.0 && w != 0.0)
            })
            .collect();
        over = flags;
    }
    (shell, over)
}

/// Shells with negative volume that cross another shell (sorted shell indices).
fn outward_crossing_shells(mesh: &Mesh, found: &Found, shell: &[u32]) -> Vec<usize> {
    let mut crossing: Vec<usize> = found
        .pairs
        .iter()
        .filter(|&&(a, b)| shell[a as usize] != shell[b as usize])
        .flat_map(|&(a, b)| [shell[a as usize] as usize, shell[b as usize] as usize])
        .collect();
    crossing.sort_unstable();
    crossing.dedup();
    crossing
        .into_iter()
        .filter(|&s| {
            let tris: Vec<[u32; 3]> = mesh
                .triangles
                .iter()
                .zip(shell)
                .filter(|(_, &l)| l as usize == s)
                .map(|(t, _)| *t)
                .collect();
            tessera_mesh::mesh::volume_of(&mesh.positions, &tris) < 0.0
        })
        .collect()
}

fn inside_box(b: &tessera_mesh::Aabb, q: [f64; 3]) -> bool {
    (0..3).all(|k| b.min[k] <= q[k] && q[k] <= b.max[k])
}

/// The intersection test alone: crossing pairs, coplanar overlaps, overlapping shells, PWN.
///
/// ```
/// use tessera_mesh::demo;
/// let mut two = demo::sphere(10.0, 24);
/// let mut other = demo::sphere(10.0, 24);
/// other.translate([8.0, 0.0, 0.0]);
/// two.append(&other);
/// let i = tessera_union::inspect(&two);
/// assert!(i.intersecting_pairs > 0 && i.overlapping_shells == 2 && i.pwn);
/// ```
pub fn inspect(mesh: &Mesh) -> Inspection {
    // the counts need the pairs only, not the shared points the union builds from them.
    // Shells as the input has them: sheets repair split apart stay apart (the weld joins
    // them at their common edges, which would hide a shell nested against another's wall)
    let Scan {
        welded,
        outs,
        shells,
    } = scan(mesh);
    let mesh = welded.as_ref().unwrap_or(mesh);
    let (mut intersecting_pairs, mut coplanar_overlaps) = (0, 0);
    let mut pairs = Vec::new();
    for (a, b, o) in &outs {
        match o {
            PairOut::Segment { .. } => intersecting_pairs += 1,
            PairOut::Coplanar(_) => coplanar_overlaps += 1,
            _ => continue,
        }
        pairs.push((*a, *b));
    }
    let (_, over) = shell_overlaps(mesh, &pairs, &shells);
    Inspection {
        intersecting_pairs,
        coplanar_overlaps,
        overlapping_shells: over.iter().filter(|&&o| o).count(),
        pwn: shells.pwn,
    }
}

/// The union of everything the mesh encloses (winding number ≥ 1), as one closed mesh.
///
/// ```
/// use tessera_mesh::demo;
/// let mut m = demo::cube(2.0);
/// tessera_mesh::weld::weld(&mut m, None);
/// let mut b = m.clone();
/// b.translate([1.0, 1.0, 1.0]);
/// m.append(&b);
/// let (u, report) = tessera_union::union(&m, &Default::default()).unwrap();
/// assert!((u.volume() - (8.0 + 8.0 - 1.0)).abs() < 1e-9);
/// assert!(report.changed && tessera_mesh::TopologyReport::of(&u).closed);
/// ```
pub fn union(mesh: &Mesh, opts: &UnionOptions) -> Result<(Mesh, UnionReport), UnionError> {
    let original = mesh;
    // shells as the input has them (see inspect)
    let Scan {
        mut welded,
        mut outs,
        shells,
    } = scan(mesh);
    if !(outs.is_empty() && shells.count <= 1) && welded.is_none() {
        // positions repeated only by vertices no triangle uses: the scan's pairs are those
        // of the welded mesh up to the vertex numbering, but the union is built on the
        // welded mesh's numbering, as before (a rare case: search again)
        if let Some(w) = welded_exactly(mesh) {
            outs = pair_outs(&w);
            welded = Some(w);
        }
    }
    let mesh = welded.as_ref().unwrap_or(mesh);
    // One edge-connected shell with an edge on more than two faces can hold a sheet inside
    // another (a box nested in a box, joined at a common edge) with no pair crossing: its
    // sheets are labelled like shells. (The weld may join sheets repair split.)
    let manifold = match &welded {
        Some(w) => is_manifold_from(&EdgeTable::new(w)),
        None => shells.manifold,
    };
    if outs.is_empty() && shells.count <= 1 && manifold {
        // nothing crosses and no shell can lie inside another: what a clean mesh pays
        let n = mesh.triangles.len();
        let report = UnionReport {
            inspection: Inspection {
                pwn: shells.pwn,
                ..Default::default()
            },
            triangles_in: n,
            triangles_out: n,
            ..Default::default()
        };
        return Ok((original.clone(), report));
    }
    let found = narrow(mesh, outs);
    let (mut shell, mut over) = shell_overlaps(mesh, &found.pairs, &shells);
    // A shell that crosses another cannot be a cavity (a cavity lies strictly inside its
    // solid): if it is inside-out (repair takes a shell whose first vertex is inside another
    // for a cavity), it is turned outward before the labels are read.
    let flipped = outward_crossing_shells(mesh, &found, &shell);
    let turned;
    let mesh = if flipped.is_empty() {
        mesh
    } else {
        let mut m = mesh.clone();
        for (t, tri) in m.triangles.iter_mut().enumerate() {
            if flipped.binary_search(&(shell[t] as usize)).is_ok() {
                tri.swap(1, 2);
            }
        }
        // the narrow phase's findings do not depend on orientation (point keys name edges
        // by their sorted vertices); only the shells' nesting is read again
        // (shells are edge-connected components: turning one keeps the labels)
        (shell, over) = shell_overlaps(&m, &found.pairs, &shells);
        turned = m;
        &turned
    };
    let inspection = Inspection {
        intersecting_pairs: found.intersecting_pairs,
        coplanar_overlaps: found.coplanar_overlaps,
        overlapping_shells: over.iter().filter(|&&o| o).count(),
        pwn: if flipped.is_empty() {
            shells.pwn
        } else {
            is_pwn(mesh)
        },
    };
    let mut report = UnionReport {
        inspection: inspection.clone(),
        shells_turned_outward: flipped.len(),
        triangles_in: mesh.triangles.len(),
        ..Default::default()
    };
    if !inspection.needs_union() && manifold {
        report.triangles_out = original.triangles.len();
        if flipped.is_empty() {
            return Ok((original.clone(), report));
        }
        return Ok((mesh.clone(), report));
    }
    if found.intersecting_pairs > opts.max_pairs {
        return Err(UnionError::TooManyPairs {
            pairs: found.intersecting_pairs,
            limit: opts.max_pairs,
        });
    }
    let (pos, tris) = (&mesh.positions, &mesh.triangles);
    // The arrangement, repeated while clusters report a point their rounded position put on
    // a constraint (or two points at one position): the fix is made for every cluster at
    // once (the edge or curve split at that point everywhere, the points merged), so the
    // arrangement stays conforming; a rounding-sized move of a curve, never of the topology
    // the exact tests found elsewhere.
    let mut edge_pts = found.edge_pts.clone();
    let mut segs = found.segs.clone();
    let mut on_curve: FxHashMap<(u32, u32), Vec<u32>> = FxHashMap::default();
    let mut round = 0;
    let (affected, outs, points) = loop {
        let (affected, cl_list, outs, points, n_triples) =
            arrange_all(pos, tris, &found, &edge_pts, &segs, &on_curve);
        report.triangles_split = cl_list.iter().map(|c| c.len()).sum();
        report.triple_points = n_triples;
        let fixes: Vec<Fix> = outs
            .iter()
            .filter_map(|o| match o {
                Err(Failure::Fix(f, _)) => Some(*f),
                _ => None,
            })
            .collect();
        if fixes.is_empty() || round == MAX_FIX_ROUNDS {
            break (affected, outs, points);
        }
        round += 1;
        let mut changed = false;
        let mut merge: FxHashMap<u32, u32> = FxHashMap::default();
        // triple points are numbered afresh each round: fixes naming them are not kept
        let lasting = |x: u32| (x as usize) < found.points.len();
        for f in fixes {
            let ok = match f {
                Fix::SplitEdge(_, c) => lasting(c),
                Fix::SplitCurve { point, .. } => lasting(point),
                Fix::Merge(a, b) => lasting(a) && lasting(b),
            };
            if !ok {
                continue;
            }
            match f {
                Fix::SplitEdge(e, c) => {
                    let l = edge_pts.entry(e).or_default();
                    if c != e.0 && c != e.1 && !l.contains(&c) {
                        l.push(c);
                        changed = true;
                    }
                }
                Fix::SplitCurve {
                    cluster,
                    group,
                    point,
                } => {
                    for k in [(cluster, group), (group, cluster)] {
                        let l = on_curve.entry(k).or_default();
                        if !l.contains(&point) {
                            l.push(point);
                            changed = true;
                        }
                    }
                }
                Fix::Merge(a, b) if a != b => {
                    let (keep, drop) = (a.min(b), a.max(b));
                    if drop >= mesh.positions.len() as u32 {
                        merge.insert(drop, keep);
                        changed = true;
                    }
                }
                Fix::Merge(..) => {}
            }
        }
        if !merge.is_empty() {
            let canon = |mut x: u32| {
                while let Some(&y) = merge.get(&x) {
                    x = y;
                }
                x
            };
            rename_points(&mut edge_pts, &mut segs, canon);
            for l in on_curve.values_mut() {
                for x in l.iter_mut() {
                    *x = canon(*x);
                }
            }
        }
        if !changed {
            break (affected, outs, points);
        }
    };
    report.arrangement_fixes = round;
    // assemble the arranged faces
    let mut faces: Vec<[u32; 3]> = Vec::new();
    let mut cover: Vec<i32> = Vec::new();
    let mut skip: Vec<Vec<u32>> = Vec::new(); // members covering each face (sorted)
    let mut src: Vec<u32> = Vec::new();
    let mut curve: FxHashSet<Edge> = FxHashSet::default();
    for (t, tri) in tris.iter().enumerate() {
        if !affected[t] {
            faces.push(*tri);
            cover.push(1);
            skip.push(vec![t as u32]);
            src.push(t as u32);
        }
    }
    for o in outs {
        let o = o.map_err(|f| match f {
            Failure::Fix(_, e) | Failure::Error(e) => e,
        })?;
        if !o.crossings.is_empty() {
            return Err(UnionError::TooClose {
                point: pos[tris[o.members[0] as usize][0] as usize],
                what: Closeness::CurvesCross,
            });
        }
        for ((f, c), by) in o.faces.iter().zip(&o.cover).zip(&o.covered_by) {
            let ms: Vec<u32> = by.iter().map(|&i| o.members[i as usize]).collect();
            faces.push(*f);
            cover.push(*c);
            src.push(ms[0]);
            // the winding is read without the whole cluster: members not covering the face
            // add exactly 0 at a point of their plane outside them, but a point of a sliver
            // rounded into a neighbour member would add half a turn (o.members is sorted)
            skip.push(if o.members.len() > 1 {
                o.members.clone()
            } else {
                ms
            });
        }
        curve.extend(o.curve);
    }
    // patches: faces joined across non-curve edges with exactly two faces
    let nf = faces.len();
    let mut by_edge: FxHashMap<Edge, (u32, u32, u32)> = FxHashMap::default(); // first, second, count
    for (i, f) in faces.iter().enumerate() {
        for k in 0..3 {
            let e = edge(f[k], f[(k + 1) % 3]);
            let en = by_edge.entry(e).or_insert((i as u32, u32::MAX, 0));
            if en.2 == 1 {
                en.1 = i as u32;
            }
            en.2 += 1;
        }
    }
    let mut uf = UnionFind::new(nf);
    for (e, &(a, b, n)) in &by_edge {
        if n == 2 && !curve.contains(e) {
            uf.union(a, b);
        }
    }
    let mut patch_of = vec![0u32; nf];
    let normal = |f: &[u32; 3]| {
        let (a, b, c) = (
            points[f[0] as usize],
            points[f[1] as usize],
            points[f[2] as usize],
        );
        tessera_mesh::mesh::cross(tessera_mesh::mesh::sub(b, a), tessera_mesh::mesh::sub(c, a))
    };
    let mut members: FxHashMap<u32, Vec<u32>> = FxHashMap::default();
    for (i, p) in patch_of.iter_mut().enumerate() {
        let r = uf.find(i as u32);
        *p = r;
        members.entry(r).or_default().push(i as u32);
    }
    // the faces each patch is labelled at: its largest, and for small patches (the pieces
    // between intersection curves) up to LABEL_CHECKS - 1 more in other planes, which must
    // agree (a patch running through a place where two surfaces nearly coincide, whose
    // crossing no pair test saw, gets two labels there and is refused instead of guessed)
    let reps: Vec<(u32, Vec<u32>)> = members
        .into_iter()
        .map(|(r, mut fs)| {
            // faces under members cancelling each other (signed cover 0) have the same
            // winding on both sides: never kept, whatever a query near them reads
            fs.retain(|&f| cover[f as usize] != 0);
            if fs.is_empty() {
                return (r, Vec::new());
            }
            let nrm = |i: u32| normal(&faces[i as usize]);
            let ar = |i: u32| tessera_mesh::mesh::norm(nrm(i));
            fs.sort_by(|&x, &y| ar(y).total_cmp(&ar(x)).then(x.cmp(&y)));
            let mut at: Vec<u32> = vec![fs[0]];
            if fs.len() <= LABEL_CHECK_FACES {
                for &f in &fs[1..] {
                    if at.len() >= LABEL_CHECKS {
                        break;
                    }
                    let n = nrm(f);
                    let new_plane = at.iter().all(|&g| {
                        let m = nrm(g);
                        let c = tessera_mesh::mesh::norm(tessera_mesh::mesh::cross(n, m));
                        c > 1e-6 * tessera_mesh::mesh::norm(n) * tessera_mesh::mesh::norm(m)
                    });
                    if new_plane {
                        at.push(f);
                    }
                }
            }
            (r, at)
        })
        .collect();
    report.patches = reps.len();
    let label_at = |f: u32| {
        let fc = faces[f as usize];
        let (a, b, c) = (
            points[fc[0] as usize],
            points[fc[1] as usize],
            points[fc[2] as usize],
        );
        let p = [
            (a[0] + b[0] + c[0]) / 3.0,
            (a[1] + b[1] + c[1]) / 3.0,
            (a[2] + b[2] + c[2]) / 3.0,
        ];
        let w = winding::winding_number(pos, tris, p, &skip[f as usize]);
        let half = cover[f as usize] as f64 / 2.0;
        Label::of(w - half, w + half)
    };
    let labels: FxHashMap<u32, Label> = reps
        .par_iter()
        .map(|(r, at)| {
            let Some(&a0) = at.first() else {
                return (*r, Label::Drop);
            };
            let first = label_at(a0);
            if at[1..].iter().any(|&f| label_at(f) != first) {
                return (*r, Label::Flap);
            }
            (*r, first)
        })
        .collect();
    // Faces whose winding reads fractional on PWN input: when every one of them is thin (a
    // sliver between near-coincident pieces, narrower than THIN of the model), they are
    // decided by closure — all dropped, or all kept (facing as their cover says) — whichever
    // closes the result; their area, hence the volume at stake, is below a rounding. Any
    // other fractional face is refused.
    let diag = {
        let b = mesh.bbox();
        tessera_mesh::mesh::norm(tessera_mesh::mesh::sub(b.max, b.min))
    };
    let thin = |f: &[u32; 3]| {
        let p: [[f64; 3]; 3] = std::array::from_fn(|k| points[f[k] as usize]);
        let long = (0..3)
            .map(|k| tessera_mesh::mesh::norm(tessera_mesh::mesh::sub(p[(k + 1) % 3], p[k])))
            .fold(0.0, f64::max);
        let a2 = tessera_mesh::mesh::norm(tessera_mesh::mesh::cross(
            tessera_mesh::mesh::sub(p[1], p[0]),
            tessera_mesh::mesh::sub(p[2], p[0]),
        ));
        long == 0.0 || a2 / long < THIN * diag
    };
    let mut face_label: Vec<Label> = (0..nf)
        .map(|i| {
            if cover[i] == 0 {
                Label::Drop
            } else {
                labels[&patch_of[i]]
            }
        })
        .collect();
    let unsettled: Vec<usize> = if inspection.pwn {
        (0..nf).filter(|&i| face_label[i] == Label::Flap).collect()
    } else {
        Vec::new()
    };
    if let Some(&i) = unsettled.iter().find(|&&i| !thin(&faces[i])) {
        // closed, consistent input winds an integer number of times everywhere off its
        // surface: a fractional label is a face too thin (or too near another) to read
        return Err(UnionError::TooClose {
            point: points[faces[i][0] as usize],
            what: Closeness::UnsettledWinding,
        });
    }
    let tries: &[bool] = if unsettled.is_empty() {
        &[false]
    } else {
        &[false, true]
    };
    let mut last = None;
    for &keep_thin in tries {
        for &i in &unsettled {
            face_label[i] = match (keep_thin, cover[i] > 0) {
                (false, _) => Label::Drop,
                (true, true) => Label::Keep,
                (true, false) => Label::Flip,
            };
        }
        let untouched = report.triangles_split == 0
            && report.shells_turned_outward == 0
            && face_label.iter().all(|&l| l == Label::Keep);
        if untouched {
            // only the sheets of a non-manifold shell were labelled, and every face stays
            report.triangles_out = original.triangles.len();
            return Ok((original.clone(), report));
        }
        match assemble(
            mesh,
            &faces,
            &src,
            &face_label,
            &points,
            &shell,
            over.len(),
            inspection.pwn,
        ) {
            Ok((out, counts)) => {
                report.faces_dropped = counts.0;
                report.flap_faces_trimmed = counts.1;
                report.shells_swallowed = counts.2;
                report.sliver_faces_settled = unsettled.len();
                report.triangles_out = out.triangles.len();
                report.changed = true;
                report.touching_edges = counts.3;
                return Ok((out, report));
            }
            Err(e) => last = Some(e),
        }
    }
    Err(last.unwrap_or(UnionError::TooClose {
        point: [0.0; 3],
        what: Closeness::FacesDisagree,
    }))
}

/// What [`assemble`] counted: faces dropped, flap faces trimmed, shells swallowed, edges on
/// more than two faces.
type Counts = (usize, usize, usize, usize);

/// The result from the faces' labels: faces kept or turned, the mesh compacted and checked
/// closed. Returns it with the counts (faces dropped, flap faces trimmed, shells swallowed,
/// edges on more than two faces).
#[allow(clippy::too_many_arguments)]
fn assemble(
    mesh: &Mesh,
    faces: &[[u32; 3]],
    src: &[u32],
    face_label: &[Label],
    points: &[[f64; 3]],
    shell: &[u32],
    shells: usize,
    pwn: bool,
) -> Result<(Mesh, Counts), UnionError> {
    let nf = faces.len();
    let mut out_tris = Vec::with_capacity(nf);
    let mut out_src = Vec::with_capacity(nf);
    let (mut dropped, mut flaps) = (0, 0);
    for (i, f) in faces.iter().enumerate() {
        match face_label[i] {
            Label::Keep => {
                out_tris.push(*f);
                out_src.push(src[i]);
            }
            Label::Flip => {
                out_tris.push([f[0], f[2], f[1]]);
                out_src.push(src[i]);
            }
            Label::Drop => dropped += 1,
            Label::Flap => flaps += 1,
        }
    }
    // shells swallowed: input shells none of whose faces survive
    let mut survives = vec![false; shells];
    for &s in &out_src {
        survives[shell[s as usize] as usize] = true;
    }
    let swallowed = survives.iter().filter(|&&s| !s).count();
    let mut out = Mesh::new(points.to_vec(), out_tris);
    if let Some(tags) = &mesh.face_tags {
        out.face_tags = Some(out_src.iter().map(|&s| tags[s as usize]).collect());
    }
    out.compact();
    let topo = TopologyReport::of(&out);
    if !(topo.closed || (topo.boundary_edges == 0 && is_pwn(&out))) {
        if pwn {
            let at = topo
                .sample_boundary_edges
                .first()
                .or(topo.sample_nonmanifold_edges.first())
                .map_or(out.positions.first().copied().unwrap_or_default(), |e| e[0]);
            return Err(UnionError::TooClose {
                point: at,
                what: Closeness::FacesDisagree,
            });
        }
        return Err(UnionError::NotClosed {
            boundary_edges: topo.boundary_edges,
            nonmanifold_edges: topo.nonmanifold_edges,
        });
    }
    Ok((out, (dropped, flaps, swallowed, topo.nonmanifold_edges)))
}

/// The arranged clusters (one round): affected faces, the clusters (sorted member lists),
/// their outputs, the points (with the triple points added) and the number of triple points.
#[allow(clippy::type_complexity)]
fn arrange_all(
    pos: &[[f64; 3]],
    tris: &[[u32; 3]],
    found: &Found,
    edge_pts: &FxHashMap<Edge, Vec<u32>>,
    segs: &FxHashMap<u32, Vec<SegRef>>,
    on_curve: &FxHashMap<(u32, u32), Vec<u32>>,
) -> (
    Vec<bool>,
    Vec<Vec<u32>>,
    Vec<Result<ClusterOut, Failure>>,
    Vec<[f64; 3]>,
    usize,
) {
    let nt = tris.len();
    // affected faces, grouped by cluster representative
    let mut affected = vec![false; nt];
    for &(a, b) in &found.pairs {
        affected[a as usize] = true;
        affected[b as usize] = true;
    }
    for (t, tri) in tris.iter().enumerate() {
        if !affected[t] && (0..3).any(|k| edge_pts.contains_key(&edge(tri[k], tri[(k + 1) % 3]))) {
            affected[t] = true;
        }
    }
    let mut clusters: FxHashMap<u32, Vec<u32>> = FxHashMap::default();
    for (t, _) in affected.iter().enumerate().filter(|(_, &a)| a) {
        clusters.entry(found.rep[t]).or_default().push(t as u32);
    }
    let mut cl_list: Vec<Vec<u32>> = clusters.into_values().collect();
    for c in &mut cl_list {
        c.sort_unstable();
    }
    cl_list.sort_unstable();
    // the input faces on each edge of an affected face
    let mut edge_faces: FxHashMap<Edge, Vec<u32>> = FxHashMap::default();
    for (t, tri) in tris.iter().enumerate() {
        if affected[t] {
            for k in 0..3 {
                edge_faces
                    .entry(edge(tri[k], tri[(k + 1) % 3]))
                    .or_default();
            }
        }
    }
    for (t, tri) in tris.iter().enumerate() {
        for k in 0..3 {
            if let Some(v) = edge_faces.get_mut(&edge(tri[k], tri[(k + 1) % 3])) {
                v.push(t as u32);
            }
        }
    }
    let mut points = found.points.clone();
    let ctx = Ctx {
        pos,
        tris,
        points: &points,
        edge_pts,
        segs,
        rep: &found.rep,
        on_curve,
        edge_faces: &edge_faces,
    };
    let mut outs: Vec<Result<ClusterOut, Failure>> =
        cl_list.par_iter().map(|c| arrange(&ctx, c, &[])).collect();
    // triple points where curves cross
    let mut triples: Vec<[u32; 3]> = Vec::new();
    for (c, o) in cl_list.iter().zip(&outs) {
        if let Ok(o) = o {
            for &(g, h) in &o.crossings {
                let mut k = [c[0], g, h];
                k.sort_unstable();
                triples.push(k);
            }
        }
    }
    triples.sort_unstable();
    triples.dedup();
    if !triples.is_empty() {
        let mut by_rep: FxHashMap<u32, Vec<(u32, u32, u32)>> = FxHashMap::default();
        for k in &triples {
            let p = three_planes(pos, tris, *k);
            points.push(p);
            let id = (points.len() - 1) as u32;
            by_rep.entry(k[0]).or_default().push((k[1], k[2], id));
            by_rep.entry(k[1]).or_default().push((k[0], k[2], id));
            by_rep.entry(k[2]).or_default().push((k[0], k[1], id));
        }
        let ctx = Ctx {
            pos,
            tris,
            points: &points,
            edge_pts,
            segs,
            rep: &found.rep,
            on_curve,
            edge_faces: &edge_faces,
        };
        let redo: Vec<(usize, Result<ClusterOut, Failure>)> = cl_list
            .par_iter()
            .enumerate()
            .filter_map(|(i, c)| by_rep.get(&c[0]).map(|extra| (i, arrange(&ctx, c, extra))))
            .collect();
        for (i, o) in redo {
            outs[i] = o;
        }
    }
    (affected, cl_list, outs, points, triples.len())
}

/// What to do with a patch, from the winding numbers in front of and behind it.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Label {
    Keep,
    Flip,
    Drop,
    Flap,
}

impl Label {
    fn of(front: f64, back: f64) -> Label {
        let (rf, rb) = (front.round(), back.round());
        if (front - rf).abs() > 0.2 || (back - rb).abs() > 0.2 {
            return Label::Flap;
        }
        match (rb >= 1.0, rf >= 1.0) {
            (true, false) => Label::Keep,
            (false, true) => Label::Flip,
            _ => Label::Drop,
        }
    }
}
