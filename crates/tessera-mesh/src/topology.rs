//! Topology report: what is wrong (or right) with a mesh, counted precisely.
//!
//! Edges are gathered once into a compressed table keyed by their smaller vertex
//! ([`EdgeTable`]); every count below is read off that table, a union-find over triangles
//! (shells) and one over triangle corners (fans around each vertex, for pinched vertices).
//!
//! Definitions (they match `../shared/corpus/README.md`):
//! - *degenerate* triangle: a vertex index repeated. Degenerate triangles are left out of all
//!   edge counts; *zero-area*: three distinct vertices that are exactly collinear (exact
//!   orientation predicates on the three coordinate planes).
//! - *boundary* edge: used by one triangle; *non-manifold* edge: used by more than two;
//!   *inconsistent* edge: used by two triangles in the same direction.
//! - *pinched* (non-manifold) vertex: its triangles form more than one edge-connected fan;
//!   `extra_fans` sums (fans − 1) over vertices.
//! - *duplicate* triangles: extra copies of a triangle with the same three vertices (any order).
//! - `closed`: at least one triangle, every edge used by exactly two triangles in opposite
//!   directions, no degenerate triangle.
//!
//! Complexity: O(n) expected for n triangles (plus a hash over the few suspicious triangles).

use crate::mesh::{cross, dot, sub};
use crate::{Aabb, Mesh};
use rustc_hash::FxHashMap;

/// A [`TopologyReport`] with the tables it was computed from ([`TopologyReport::analyze`]).
#[derive(Clone, Debug)]
pub struct Analysis {
    /// The report.
    pub report: TopologyReport,
    /// The edge table of the mesh.
    pub edges: EdgeTable,
    /// Shell label per triangle ([`shell_labels`]).
    pub labels: Vec<u32>,
    /// Number of shells.
    pub shells: usize,
}

/// The full report. All counts refer to the mesh as given (no repair).
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct TopologyReport {
    /// Number of vertex positions.
    pub vertices: usize,
    /// Vertices used by no triangle.
    pub unreferenced_vertices: usize,
    /// Number of triangles.
    pub triangles: usize,
    /// Edge-connected components.
    pub shells: usize,
    /// Edges used by exactly one triangle.
    pub boundary_edges: usize,
    /// Closed chains of boundary edges.
    pub boundary_loops: usize,
    /// Edges used by more than two triangles.
    pub nonmanifold_edges: usize,
    /// Vertices whose triangles form more than one fan.
    pub nonmanifold_vertices: usize,
    /// Sum over vertices of (fans − 1).
    pub extra_fans: usize,
    /// Edges used twice in the same direction.
    pub inconsistent_edges: usize,
    /// Triangles with a repeated vertex index.
    pub degenerate_triangles: usize,
    /// Triangles with three distinct but exactly collinear corners.
    pub zero_area_triangles: usize,
    /// Extra copies of triangles with the same three vertices.
    pub duplicate_triangles: usize,
    /// Shells with negative signed volume that are not cavities (a negative shell inside an
    /// odd number of other shells is a cavity; decided by ray parity for up to 256 shells,
    /// beyond that every negative shell counts).
    pub inside_out_shells: usize,
    /// Signed volume (mm³).
    pub volume: f64,
    /// Surface area (mm²).
    pub area: f64,
    /// Bounding box.
    pub bbox: Aabb,
    /// Every edge used by exactly two triangles in opposite directions, no degenerate triangle.
    pub closed: bool,
    /// Every edge used by exactly two triangles (in either direction), at least one triangle
    /// and no degenerate triangle: watertight, whatever the orientation. This is "closed" as
    /// `tessera info` reports it (and as `../shared/corpus/README.md` defines it); a closed but
    /// mis-oriented upload is `paired` and not `oriented`.
    pub paired: bool,
    /// No edge is used twice in the same direction and no shell is inside out (a cavity
    /// counts as right).
    pub oriented: bool,
    /// `closed` (paired and consistently oriented), no inside-out shell and a positive
    /// volume: what a slicer reads as a solid.
    pub solid: bool,
    /// Up to 5 boundary edges (endpoint positions), to say where the holes are.
    pub sample_boundary_edges: Vec<[[f64; 3]; 2]>,
    /// Up to 5 non-manifold edges (endpoint positions).
    pub sample_nonmanifold_edges: Vec<[[f64; 3]; 2]>,
}

/// All undirected edges of the non-degenerate triangles, grouped.
///
/// `entries[offsets[v]..offsets[v+1]]` are the half-edges whose smaller vertex is `v`, sorted
/// by the larger vertex; each entry is `(hi, tri << 3 | k << 1 | reversed)` where `k` is the
/// edge's index in its triangle (edge k runs from corner k to corner k + 1) and `reversed` is 1 when
/// the triangle runs hi → lo.
#[derive(Clone, Debug)]
pub struct EdgeTable {
    /// CSR offsets, one per vertex plus one.
    pub offsets: Vec<u32>,
    /// `(hi, tri << 3 | k << 1 | reversed)` (so at most 2^29 triangles; see [`Mesh::validate`]).
    pub entries: Vec<(u32, u32)>,
}

impl EdgeTable {
    /// Builds the table over the non-degenerate triangles of `mesh`.
    pub fn new(mesh: &Mesh) -> Self {
        let n = mesh.positions.len();
        let mut offsets = vec![0u32; n + 1];
        for t in &mesh.triangles {
            if is_degenerate(t) {
                continue;
            }
            for k in 0..3 {
                let (a, b) = (t[k], t[(k + 1) % 3]);
                offsets[a.min(b) as usize + 1] += 1;
            }
        }
        for i in 0..n {
            offsets[i + 1] += offsets[i];
        }
        let mut fill = offsets.clone();
        let mut entries = vec![(0u32, 0u32); offsets[n] as usize];
        crate::memory::advise_huge_pages(&entries);
        for (ti, t) in mesh.triangles.iter().enumerate() {
            if is_degenerate(t) {
                continue;
            }
            for k in 0..3 {
                let (a, b) = (t[k], t[(k + 1) % 3]);
                let lo = a.min(b) as usize;
                let slot = &mut fill[lo];
                entries[*slot as usize] = (
                    a.max(b),
                    ((ti as u32) << 3) | ((k as u32) << 1) | (a > b) as u32,
                );
                *slot += 1;
            }
        }
        for v in 0..n {
            let s = &mut entries[offsets[v] as usize..offsets[v + 1] as usize];
            if s.len() > 1 {
                s.sort_unstable_by_key(|e| e.0);
            }
        }
        EdgeTable { offsets, entries }
    }

    /// Calls `f(lo, hi, uses)` for every undirected edge, `uses` being its entries.
    pub fn for_each_edge(&self, mut f: impl FnMut(u32, u32, &[(u32, u32)])) {
        for v in 0..self.offsets.len().saturating_sub(1) {
            let s = &self.entries[self.offsets[v] as usize..self.offsets[v + 1] as usize];
            let mut i = 0;
            while i < s.len() {
                let mut j = i + 1;
                while j < s.len() && s[j].0 == s[i].0 {
                    j += 1;
                }
                f(v as u32, s[i].0, &s[i..j]);
                i = j;
            }
        }
    }
}

/// True when a vertex index repeats.
#[inline]
pub fn is_degenerate(t: &[u32; 3]) -> bool {
    t[0] == t[1] || t[1] == t[2] || t[0] == t[2]
}

/// Exact test: three distinct points on one line.
pub fn is_collinear(a: [f64; 3], b: [f64; 3], c: [f64; 3]) -> bool {
    // Quick reject: a clearly non-zero cross product.
    let n = cross(sub(b, a), sub(c, a));
    let scale = dot(sub(b, a), sub(b, a)).max(dot(sub(c, a), sub(c, a)));
    if dot(n, n) > 1e-20 * scale * scale {
        return false;
    }
    let o = |i: usize, j: usize| {
        tessera_predicates::orient2d([a[i], a[j]], [b[i], b[j]], [c[i], c[j]])
            == tessera_predicates::Sign::Zero
    };
    o(0, 1) && o(1, 2) && o(2, 0)
}

/// A union-find with path halving.
pub struct UnionFind {
    parent: Vec<u32>,
}

impl UnionFind {
    /// `n` singletons.
    pub fn new(n: usize) -> Self {
        UnionFind {
            parent: (0..n as u32).collect(),
        }
    }
    /// Representative of `x`.
    pub fn find(&mut self, mut x: u32) -> u32 {
        while self.parent[x as usize] != x {
            let g = self.parent[self.parent[x as usize] as usize];
            self.parent[x as usize] = g;
            x = g;
        }
        x
    }
    /// Joins the sets of `a` and `b` (the smaller root wins, so results are deterministic).
    pub fn union(&mut self, a: u32, b: u32) {
        let (ra, rb) = (self.find(a), self.find(b));
        if ra != rb {
            let (lo, hi) = if ra < rb { (ra, rb) } else { (rb, ra) };
            self.parent[hi as usize] = lo;
        }
    }
}

/// Shell labels for triangles: edge-connected components over the non-degenerate triangles
/// (degenerate triangles join the shell of a neighbour through a shared vertex when there is
/// one). Returns `(label per triangle, number of shells)`, labels numbered by first triangle.
pub fn shell_labels(mesh: &Mesh, edges: &EdgeTable) -> (Vec<u32>, usize) {
    let nt = mesh.triangles.len();
    let mut uf = UnionFind::new(nt);
    edges.for_each_edge(|_, _, uses| {
        for w in uses.windows(2) {
            uf.union(w[0].1 >> 3, w[1].1 >> 3);
        }
    });
    attach_degenerate(mesh, &mut uf);
    labels_of(&mut uf, nt)
}

impl TopologyReport {
    /// Computes the report.
    ///
    /// ```
    /// use tessera_mesh::{demo, topology::TopologyReport};
    /// let r = TopologyReport::of(&demo::cube(10.0));
    /// assert!(r.closed);
    /// assert_eq!(r.shells, 1);
    /// assert!((r.volume - 1000.0).abs() < 1e-9);
    /// ```
    pub fn of(mesh: &Mesh) -> TopologyReport {
        Self::analyze(mesh).report
    }

    /// [`TopologyReport::of`], also returning the edge table and the shell labels it was
    /// computed from, so a caller that goes on to walk the same mesh (repair's orientation
    /// step) does not build them again. They describe the mesh as it is now: any change to
    /// its triangles makes them stale.
    ///
    /// ```
    /// use tessera_mesh::{demo, topology::TopologyReport};
    /// let cube = demo::cube(10.0);
    /// let a = TopologyReport::analyze(&cube);
    /// assert_eq!((a.report.shells, a.shells), (1, 1));
    /// assert_eq!(a.labels.len(), cube.triangles.len());
    /// ```
    pub fn analyze(mesh: &Mesh) -> Analysis {
        let nv = mesh.positions.len();
        let nt = mesh.triangles.len();
        let bbox = mesh.bbox();
        let c = bbox.center();
        let c = if c.iter().all(|x| x.is_finite()) {
            c
        } else {
            [0.0; 3]
        };
        // The geometric pass (area, volume terms, zero-area) and the edge table are
        // independent: run them on both cores.
        let ((vol_terms, area, zero_area, degenerate), edges) =
            rayon::join(|| geometry_pass(mesh, c), || EdgeTable::new(mesh));

        // Shells (a triangle union-find over the edges, then labels and volumes) and the
        // unreferenced vertices beside the edge walk and the fans: both only read the edge
        // table.
        let shells_task = || {
            let mut referenced = vec![false; nv];
            for t in &mesh.triangles {
                for &v in t {
                    if (v as usize) < nv {
                        referenced[v as usize] = true;
                    }
                }
            }
            let unreferenced = referenced.iter().filter(|r| !**r).count();
            drop(referenced);
            let (labels, shells) = shell_labels(mesh, &edges);
            let mut shell_volume = vec![0.0f64; shells];
            for (t, &l) in labels.iter().enumerate() {
                shell_volume[l as usize] += vol_terms[t];
            }
            (labels, shells, shell_volume, unreferenced)
        };
        let walk_task = || {
            let mut boundary = Vec::new();
            let mut nonmanifold = 0usize;
            let mut inconsistent = 0usize;
            let mut samples_nm = Vec::new();
            let mut suspicious: Vec<u32> = Vec::new();
            let third = |t: u32, lo: u32, hi: u32| -> u32 {
                let tri = mesh.triangles[t as usize];
                (tri[0] as u64 + tri[1] as u64 + tri[2] as u64 - lo as u64 - hi as u64) as u32
            };
            // Fans (corner index = 3 * tri + slot): where every edge is used twice in opposite
            // directions, "the corner of v in the triangle across v's outgoing edge" is a
            // permutation of v's corners whose cycles are v's fans; it is filled by two stores per
            // edge and its cycles counted in one walk. Any other edge (boundary, non-manifold,
            // inconsistent) sends the count to a corner union-find instead (a second walk).
            const NO: u32 = u32::MAX;
            // advised before the fill touches the pages (vec![NO; n] would fill them at once)
            let mut next = Vec::with_capacity(3 * nt);
            crate::memory::advise_huge_capacity(&next);
            next.resize(3 * nt, NO);
            let mut simple = true;
            // Corner of the smaller / larger endpoint of an edge entry.
            let lo_corner = |e: u32| -> u32 {
                let (t, k, rev) = (e >> 3, (e >> 1) & 3, e & 1);
                3 * t + if rev == 0 { k } else { (k + 1) % 3 }
            };
            let hi_corner = |e: u32| -> u32 {
                let (t, k, rev) = (e >> 3, (e >> 1) & 3, e & 1);
                3 * t + if rev == 0 { (k + 1) % 3 } else { k }
            };
            edges.for_each_edge(|lo, hi, uses| {
                match uses.len() {
                    1 => boundary.push((lo, hi)),
                    2 => {
                        let (t0, t1) = (uses[0].1 >> 3, uses[1].1 >> 3);
                        if (uses[0].1 & 1) == (uses[1].1 & 1) {
                            inconsistent += 1;
                            suspicious.extend([t0, t1]);
                        } else if third(t0, lo, hi) == third(t1, lo, hi) {
                            suspicious.extend([t0, t1]);
                        }
                    }
                    _ => {
                        nonmanifold += 1;
                        if samples_nm.len() < 5 {
                            samples_nm
                                .push([mesh.positions[lo as usize], mesh.positions[hi as usize]]);
                        }
                        suspicious.extend(uses.iter().map(|u| u.1 >> 3));
                    }
                }
                if uses.len() == 2 && (uses[0].1 & 1) != (uses[1].1 & 1) {
                    let (e0, e1) = (uses[0].1, uses[1].1);
                    let (t0, k0) = (e0 >> 3, (e0 >> 1) & 3);
                    let (t1, k1) = (e1 >> 3, (e1 >> 1) & 3);
                    next[(3 * t0 + k0) as usize] = 3 * t1 + (k1 + 1) % 3;
                    next[(3 * t1 + k1) as usize] = 3 * t0 + (k0 + 1) % 3;
                } else {
                    simple = false;
                }
            });

            let mut fans = vec![0u32; nv];
            if simple {
                // Cycles of the fan permutation, one walk over the corners.
                let mut seen = vec![false; 3 * nt];
                for (t, tri) in mesh.triangles.iter().enumerate() {
                    if is_degenerate(tri) {
                        continue;
                    }
                    for (k, &v) in tri.iter().enumerate() {
                        let c0 = 3 * t + k;
                        if seen[c0] {
                            continue;
                        }
                        fans[v as usize] += 1;
                        let mut c = c0;
                        while !seen[c] {
                            seen[c] = true;
                            c = next[c] as usize;
                            if c == NO as usize {
                                break;
                            }
                        }
                    }
                }
            } else {
                drop(next);
                // Corner union-find: corners of one vertex joined across every shared edge.
                let mut corners = UnionFind::new(3 * nt);
                edges.for_each_edge(|_, _, uses| {
                    for w in uses.windows(2) {
                        corners.union(lo_corner(w[0].1), lo_corner(w[1].1));
                        corners.union(hi_corner(w[0].1), hi_corner(w[1].1));
                    }
                });
                // Fans: one root corner per fan.
                for (t, tri) in mesh.triangles.iter().enumerate() {
                    if is_degenerate(tri) {
                        continue;
                    }
                    for (k, &v) in tri.iter().enumerate() {
                        let c = 3 * t as u32 + k as u32;
                        if corners.find(c) == c {
                            fans[v as usize] += 1;
                        }
                    }
                }
            }
            let nonmanifold_vertices = fans.iter().filter(|&&f| f > 1).count();
            let extra_fans: usize = fans.iter().map(|&f| f.saturating_sub(1) as usize).sum();
            (
                boundary,
                nonmanifold,
                inconsistent,
                samples_nm,
                suspicious,
                nonmanifold_vertices,
                extra_fans,
            )
        };
        let (
            (
                boundary,
                nonmanifold,
                inconsistent,
                samples_nm,
                mut suspicious,
                nonmanifold_vertices,
                extra_fans,
            ),
            (labels, shells, shell_volume, unreferenced),
        ) = rayon::join(walk_task, shells_task);

        // Duplicates among suspicious triangles.
        suspicious.sort_unstable();
        suspicious.dedup();
        let mut seen: FxHashMap<[u32; 3], u32> = FxHashMap::default();
        let mut duplicates = 0usize;
        for &t in &suspicious {
            let mut k = mesh.triangles[t as usize];
            k.sort_unstable();
            let c = seen.entry(k).or_insert(0);
            if *c > 0 {
                duplicates += 1;
            }
            *c += 1;
        }

        let boundary_loops = count_loops(&boundary);
        // A negative shell enclosed by an odd number of other shells is a cavity (a hollow
        // inside a solid), not inside out. Decided by ray parity when there are few shells.
        let negative = shell_volume.iter().filter(|&&v| v < 0.0).count();
        let inside_out = if negative > 0 && (2..=256).contains(&shells) {
            let mut tris: Vec<Vec<usize>> = vec![Vec::new(); shells];
            for (t, &l) in labels.iter().enumerate() {
                tris[l as usize].push(t);
            }
            (0..shells)
                .filter(|&s| shell_volume[s] < 0.0)
                .filter(|&s| {
                    let p = mesh.positions[mesh.triangles[tris[s][0]][0] as usize];
                    let depth = (0..shells)
                        .filter(|&o| o != s && crate::inside::shell_contains(mesh, &tris[o], p))
                        .count();
                    depth % 2 == 0
                })
                .count()
        } else {
            negative
        };

        let report = TopologyReport {
            vertices: nv,
            unreferenced_vertices: unreferenced,
            triangles: nt,
            shells,
            boundary_edges: boundary.len(),
            boundary_loops,
            nonmanifold_edges: nonmanifold,
            nonmanifold_vertices,
            extra_fans,
            inconsistent_edges: inconsistent,
            degenerate_triangles: degenerate,
            zero_area_triangles: zero_area,
            duplicate_triangles: duplicates,
            inside_out_shells: inside_out,
            volume: shell_volume.iter().sum(),
            area,
            bbox,
            closed: nt > 0
                && boundary.is_empty()
                && nonmanifold == 0
                && inconsistent == 0
                && degenerate == 0,
            paired: nt > 0 && boundary.is_empty() && nonmanifold == 0 && degenerate == 0,
            oriented: inconsistent == 0 && inside_out == 0,
            solid: nt > 0
                && boundary.is_empty()
                && nonmanifold == 0
                && inconsistent == 0
                && degenerate == 0
                && inside_out == 0
                && shell_volume.iter().sum::<f64>() > 0.0,
            sample_boundary_edges: boundary
                .iter()
                .take(5)
                .map(|&(a, b)| [mesh.positions[a as usize], mesh.positions[b as usize]])
                .collect(),
            sample_nonmanifold_edges: samples_nm,
        };
        Analysis {
            report,
            edges,
            labels,
            shells,
        }
    }

    /// A one-line list of what keeps the mesh from being closed ("" when closed).
    pub fn defects(&self) -> String {
        let mut d = Vec::new();
        if self.triangles == 0 {
            d.push("no triangles".to_string());
        }
        if self.boundary_edges > 0 {
            d.push(format!(
                "{} boundary edges in {} open loop(s)",
                self.boundary_edges, self.boundary_loops
            ));
        }
        if self.nonmanifold_edges > 0 {
            d.push(format!(
                "{} non-manifold edges (used by more than two triangles)",
                self.nonmanifold_edges
            ));
        }
        if self.inconsistent_edges > 0 {
            d.push(format!(
                "{} inconsistently oriented edges",
                self.inconsistent_edges
            ));
        }
        if self.degenerate_triangles > 0 {
            d.push(format!(
                "{} degenerate triangles",
                self.degenerate_triangles
            ));
        }
        d.join("; ")
    }
}

/// A mesh's size: signed volume, surface area and bounding box, computed the way
/// [`TopologyReport`] computes them but without its edge table and shells (one parallel
/// geometric pass). For a mesh of one shell the three values are bit-identical to the
/// report's; with several shells the volume is the same sum taken in triangle order
/// instead of shell by shell (equal up to rounding).
///
/// ```
/// use tessera_mesh::{demo, topology::{Measures, TopologyReport}};
/// let cube = demo::cube(10.0);
/// let m = Measures::of(&cube);
/// let r = TopologyReport::of(&cube);
/// assert_eq!((m.volume, m.area, m.bbox), (r.volume, r.area, r.bbox));
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Measures {
    /// Signed volume (mm³).
    pub volume: f64,
    /// Surface area (mm²).
    pub area: f64,
    /// Bounding box of all positions.
    pub bbox: Aabb,
}

impl Measures {
    /// Measures `mesh`. O(T) work in parallel chunks, deterministic on any number of cores.
    pub fn of(mesh: &Mesh) -> Measures {
        let bbox = mesh.bbox();
        let c = bbox.center();
        let c = if c.iter().all(|x| x.is_finite()) {
            c
        } else {
            [0.0; 3]
        };
        let (vol_terms, area, _, _) = geometry_pass(mesh, c);
        // in triangle order, as the report sums one shell
        let volume = vol_terms.iter().fold(0.0, |acc, v| acc + v);
        Measures { volume, area, bbox }
    }
}

/// Per-triangle signed volume terms (about `c`), total area, zero-area and degenerate counts,
/// in parallel chunks. One cross product per triangle serves area, volume and the quick
/// collinearity reject; the exact test runs only on near-zero normals.
fn geometry_pass(mesh: &Mesh, c: [f64; 3]) -> (Vec<f64>, f64, usize, usize) {
    use rayon::prelude::*;
    const CHUNK: usize = 1 << 14;
    let mut vol = vec![0.0f64; mesh.triangles.len()];
    let (area, za, dg) = vol
        .par_chunks_mut(CHUNK)
        .zip(mesh.triangles.par_chunks(CHUNK))
        .map(|(vs, ts)| {
            let (mut area, mut za, mut dg) = (0.0f64, 0usize, 0usize);
            for (v, t) in vs.iter_mut().zip(ts) {
                let [a, b, d] = [
                    mesh.positions[t[0] as usize],
                    mesh.positions[t[1] as usize],
                    mesh.positions[t[2] as usize],
                ];
                let n = cross(sub(b, a), sub(d, a));
                let nn = dot(n, n);
                area += 0.5 * nn.sqrt();
                *v = dot(sub(a, c), n) / 6.0;
                if is_degenerate(t) {
                    dg += 1;
                } else if nn == 0.0 || nn < 1e-20 * max_edge2(a, b, d).powi(2) {
                    za += is_collinear(a, b, d) as usize;
                }
            }
            (area, za, dg)
        })
        .collect::<Vec<_>>()
        .into_iter()
        // summed in chunk order: the same area on any number of cores
        .fold((0.0, 0, 0), |x, y| (x.0 + y.0, x.1 + y.1, x.2 + y.2));
    (vol, area, za, dg)
}

fn max_edge2(a: [f64; 3], b: [f64; 3], c: [f64; 3]) -> f64 {
    let e = |p: [f64; 3], q: [f64; 3]| dot(sub(p, q), sub(p, q));
    e(a, b).max(e(b, c)).max(e(c, a))
}

/// Joins each degenerate triangle to a non-degenerate one through a shared vertex.
fn attach_degenerate(mesh: &Mesh, uf: &mut UnionFind) {
    if !mesh.triangles.iter().any(is_degenerate) {
        return;
    }
    let mut owner = vec![u32::MAX; mesh.positions.len()];
    for (ti, t) in mesh.triangles.iter().enumerate() {
        if !is_degenerate(t) {
            for &v in t {
                owner[v as usize] = ti as u32;
            }
        }
    }
    for (ti, t) in mesh.triangles.iter().enumerate() {
        if is_degenerate(t) {
            if let Some(&o) = t
                .iter()
                .map(|&v| &owner[v as usize])
                .find(|&&o| o != u32::MAX)
            {
                uf.union(ti as u32, o);
            }
        }
    }
}

/// Component labels numbered by first element, and the number of components.
fn labels_of(uf: &mut UnionFind, n: usize) -> (Vec<u32>, usize) {
    let mut root_label = vec![u32::MAX; n];
    let mut label = vec![0u32; n];
    let mut next = 0u32;
    for (t, l) in label.iter_mut().enumerate() {
        let r = uf.find(t as u32) as usize;
        if root_label[r] == u32::MAX {
            root_label[r] = next;
            next += 1;
        }
        *l = root_label[r];
    }
    (label, next as usize)
}

/// Counts boundary loops: connected components of the boundary-edge graph (two holes that
/// touch at a pinched vertex count as one loop, as in the corpus manifest).
pub fn count_loops(edges: &[(u32, u32)]) -> usize {
    let mut ids: FxHashMap<u32, u32> = FxHashMap::default();
    for &(a, b) in edges {
        for v in [a, b] {
            let n = ids.len() as u32;
            ids.entry(v).or_insert(n);
        }
    }
    let mut uf = UnionFind::new(ids.len());
    for &(a, b) in edges {
        uf.union(ids[&a], ids[&b]);
    }
    (0..ids.len() as u32).filter(|&i| uf.find(i) == i).count()
}

/// Splits undirected edges into chains (each a vertex list, closed when first == last is
/// implied by the walk returning to its start). Greedy at vertices of degree > 2.
pub fn boundary_chains(edges: &[(u32, u32)]) -> Vec<Vec<u32>> {
    let mut adj: FxHashMap<u32, Vec<usize>> = FxHashMap::default();
    for (i, &(a, b)) in edges.iter().enumerate() {
        adj.entry(a).or_default().push(i);
        adj.entry(b).or_default().push(i);
    }
    let mut used = vec![false; edges.len()];
    let mut chains = Vec::new();
    for start in 0..edges.len() {
        if used[start] {
            continue;
        }
        used[start] = true;
        let (s, mut cur) = edges[start];
        let mut chain = vec![s, cur];
        while cur != s {
            let next = adj
                .get(&cur)
                .and_then(|l| l.iter().copied().find(|&e| !used[e]));
            match next {
                Some(e) => {
                    used[e] = true;
                    let (a, b) = edges[e];
                    cur = if a == cur { b } else { a };
                    chain.push(cur);
                }
                None => break,
            }
        }
        if chain.last() == Some(&s) {
            chain.pop();
        }
        chains.push(chain);
    }
    chains
}

/// `Ok` when the mesh is closed and consistently oriented (see module docs); otherwise the
/// defects in words.
pub fn check_closed(mesh: &Mesh) -> Result<(), String> {
    let r = TopologyReport::of(mesh);
    if r.closed {
        Ok(())
    } else {
        Err(r.defects())
    }
}

/// The topology of a mesh **as a file with `f32` coordinates holds it** (STL, 3MF, GLB): the
/// check behind every `closed` flag Tessera reports for a written piece.
///
/// The mesh is first turned into what the writers write ([`Mesh::quantized_f32`]): positions
/// rounded to `f32`, vertices welded by exact `f32` position (whatever their indices were),
/// triangles that rounding collapsed dropped (counted in
/// [`collapsed_triangles`](Self::collapsed_triangles)). Then every undirected edge is
/// counted: it is sound when exactly two triangles use it, in opposite directions. So two
/// sheets of a piece that touch along an edge (four triangles on it once the file is read
/// back and welded) make the piece not closed, even when the sheets have separate vertex
/// indices in memory.
///
/// Invariant: `closed` ⇔ at least one triangle is written and `bad_edges == 0`;
/// `manifold` ⇔ `closed` and no written vertex is pinched (its triangles form one fan).
/// Complexity: O(n) expected for n triangles (one copy, one hash weld, one edge table).
///
/// ```
/// use tessera_mesh::{demo, topology::WrittenCheck, Mesh};
/// assert!(WrittenCheck::of(&demo::cube(10.0)).closed);
/// // two cubes sharing an edge, with separate vertex indices: closed in memory, but the
/// // written file has four triangles on the shared edge
/// let mut m = demo::cube(10.0);
/// let mut b = demo::cube(10.0);
/// let s = b.bbox().size();
/// b.translate([s[0], s[1], 0.0]);
/// m.append(&b);
/// assert!(tessera_mesh::topology::check_closed(&m).is_ok());
/// let w = WrittenCheck::of(&m);
/// assert!(!w.closed);
/// assert!(w.nonmanifold_edges > 0 && w.bad_edges >= w.nonmanifold_edges);
/// ```
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct WrittenCheck {
    /// Every written edge is used by exactly two triangles in opposite directions (and at
    /// least one triangle is written).
    pub closed: bool,
    /// `closed`, and no written vertex is pinched (a 2-manifold surface).
    pub manifold: bool,
    /// Triangles written (after rounding dropped the collapsed ones).
    pub triangles: usize,
    /// Written edges not used exactly once in each direction (the sum of the three kinds
    /// below).
    pub bad_edges: usize,
    /// Written edges used by one triangle.
    pub boundary_edges: usize,
    /// Written edges used by more than two triangles (sheets touching along an edge).
    pub nonmanifold_edges: usize,
    /// Written edges used by two triangles in the same direction.
    pub inconsistent_edges: usize,
    /// Triangles that `f32` rounding collapsed (a repeated vertex once welded, or a pair of
    /// opposite triangles on the same three vertices): left out of the file.
    pub collapsed_triangles: usize,
    /// Written triangles with three distinct but exactly collinear corners.
    pub zero_area_triangles: usize,
    /// Written vertices whose triangles form more than one edge-connected fan (sheets
    /// touching at a vertex).
    pub pinched_vertices: usize,
    /// One bad edge's endpoints (as written), to say where.
    pub sample_bad_edge: Option<[[f64; 3]; 2]>,
    /// One pinched vertex (as written).
    pub sample_pinched_vertex: Option<[f64; 3]>,
}

impl WrittenCheck {
    /// Checks `mesh` as the `f32` writers will write it (see the type's docs).
    pub fn of(mesh: &Mesh) -> WrittenCheck {
        if !rounding_welds(mesh) {
            // no two vertices round onto one f32 point: the file's topology is the mesh's own
            return WrittenCheck::of_written(mesh, 0);
        }
        let (written, kept) = mesh.quantized_f32_kept();
        WrittenCheck::of_written(&written, mesh.triangles.len() - kept.len())
    }

    /// Checks a mesh that already is in written form (positions exactly representable in
    /// `f32`, welded by position); `collapsed` is carried into the report.
    pub fn of_written(written: &Mesh, collapsed: usize) -> WrittenCheck {
        let edges = EdgeTable::new(written);
        let (mut boundary, mut nonmanifold, mut inconsistent) = (0usize, 0usize, 0usize);
        let mut sample_bad_edge = None;
        let nt = written.triangles.len();
        // corner fans: corners at the same vertex joined across the edges they share
        let mut fans = UnionFind::new(3 * nt);
        let corner = |e: u32, at_lo: bool| -> u32 {
            let (t, k, rev) = (e >> 3, (e >> 1) & 3, e & 1);
            // edge k runs from corner k to corner k + 1; `rev` when it runs hi -> lo
            let lo_slot = if rev == 0 { k } else { (k + 1) % 3 };
            let hi_slot = if rev == 0 { (k + 1) % 3 } else { k };
            3 * t + if at_lo { lo_slot } else { hi_slot }
        };
        edges.for_each_edge(|lo, hi, uses| {
            let bad = match uses.len() {
                1 => {
                    boundary += 1;
                    true
                }
                2 if (uses[0].1 & 1) == (uses[1].1 & 1) => {
                    inconsistent += 1;
                    true
                }
                2 => false,
                _ => {
                    nonmanifold += 1;
                    true
                }
            };
            if bad && sample_bad_edge.is_none() {
                sample_bad_edge = Some([
                    written.positions[lo as usize],
                    written.positions[hi as usize],
                ]);
            }
            for w in uses.windows(2) {
                fans.union(corner(w[0].1, true), corner(w[1].1, true));
                fans.union(corner(w[0].1, false), corner(w[1].1, false));
            }
        });
        // fans per vertex: distinct corner roots
        let mut first_root = vec![u32::MAX; written.positions.len()];
        let mut pinched_flag = vec![false; written.positions.len()];
        for (t, tri) in written.triangles.iter().enumerate() {
            if is_degenerate(tri) {
                continue;
            }
            for (k, &v) in tri.iter().enumerate() {
                let r = fans.find((3 * t + k) as u32);
                let f = &mut first_root[v as usize];
                if *f == u32::MAX {
                    *f = r;
                } else if *f != r {
                    pinched_flag[v as usize] = true;
                }
            }
        }
        let pinched_vertices = pinched_flag.iter().filter(|&&p| p).count();
        let sample_pinched_vertex = pinched_flag
            .iter()
            .position(|&p| p)
            .map(|v| written.positions[v]);
        let degenerate = written
            .triangles
            .iter()
            .filter(|t| is_degenerate(t))
            .count();
        let zero_area_triangles = written
            .triangles
            .iter()
            .filter(|t| !is_degenerate(t))
            .filter(|t| {
                let [a, b, c] = t.map(|v| written.positions[v as usize]);
                is_collinear(a, b, c)
            })
            .count();
        let bad_edges = boundary + nonmanifold + inconsistent;
        let closed = nt > degenerate && bad_edges == 0;
        WrittenCheck {
            closed,
            manifold: closed && pinched_vertices == 0,
            triangles: nt - degenerate,
            bad_edges,
            boundary_edges: boundary,
            nonmanifold_edges: nonmanifold,
            inconsistent_edges: inconsistent,
            collapsed_triangles: collapsed + degenerate,
            zero_area_triangles,
            pinched_vertices,
            sample_bad_edge,
            sample_pinched_vertex,
        }
    }

    /// A one-line list of what keeps the written mesh from being closed ("" when closed).
    ///
    /// (Positions in the sample are the mesh's own when rounding welded nothing.)
    pub fn defects(&self) -> String {
        let mut d = Vec::new();
        if self.triangles == 0 {
            d.push("no triangles written".to_string());
        }
        if self.nonmanifold_edges > 0 {
            d.push(format!(
                "{} edge(s) on more than two triangles (sheets touching along an edge)",
                self.nonmanifold_edges
            ));
        }
        if self.boundary_edges > 0 {
            d.push(format!("{} boundary edge(s)", self.boundary_edges));
        }
        if self.inconsistent_edges > 0 {
            d.push(format!(
                "{} edge(s) used twice in the same direction",
                self.inconsistent_edges
            ));
        }
        let mut s = d.join("; ");
        if let Some([a, b]) = self.sample_bad_edge {
            s.push_str(&format!(
                " (e.g. the edge {} - {})",
                crate::fmt_point(a),
                crate::fmt_point(b)
            ));
        }
        s
    }
}

/// True when rounding to `f32` makes two vertices of `mesh` one (bit-identical f32 point,
/// `-0.0 == +0.0`): only then does the file's topology differ from the mesh's. One hash pass
/// over the vertices.
pub fn rounding_welds(mesh: &Mesh) -> bool {
    let rounded: Vec<[f64; 3]> = mesh
        .positions
        .iter()
        .map(|p| p.map(|c| c as f32 as f64))
        .collect();
    crate::weld::weld_map_exact(&rounded).1 < mesh.positions.len()
}

#[cfg(test)]
mod tests {

    /// Shells by definition: triangles joined across shared edges (a hash map of edges).
    fn shells_by_edges(m: &Mesh) -> usize {
        let mut uf = UnionFind::new(m.triangles.len());
        let mut first: std::collections::HashMap<(u32, u32), u32> = Default::default();
        for (t, tri) in m.triangles.iter().enumerate() {
            for k in 0..3 {
                let (a, b) = (tri[k], tri[(k + 1) % 3]);
                let e = (a.min(b), a.max(b));
                match first.get(&e) {
                    Some(&o) => uf.union(o, t as u32),
                    None => {
                        first.insert(e, t as u32);
                    }
                }
            }
        }
        (0..m.triangles.len() as u32)
            .filter(|&t| uf.find(t) == t)
            .count()
    }

    #[test]
    fn shells_are_the_edge_connected_components() {
        let tet = |o: [f64; 3]| {
            Mesh::new(
                vec![
                    o,
                    [o[0] + 1.0, o[1], o[2]],
                    [o[0], o[1] + 1.0, o[2]],
                    [o[0], o[1], o[2] + 1.0],
                ],
                vec![[0, 2, 1], [0, 1, 3], [1, 2, 3], [0, 3, 2]],
            )
        };
        // two tetrahedra sharing one vertex: one vertex shell, two edge shells
        let mut pinched = tet([0.0; 3]);
        let mut b = tet([-1.0, -1.0, -1.0]);
        b.positions[0] = [0.0, 0.0, 0.0];
        // mirror b through the shared corner so it lies on the other side of it
        for p in &mut b.positions[1..] {
            *p = [-p[0] - 1.0, -p[1] - 1.0, -p[2] - 1.0];
        }
        let off = pinched.positions.len() as u32;
        pinched.positions.extend(&b.positions[1..]);
        for t in &b.triangles {
            // b's corner 0 is pinched's vertex 0
            let map = |v: u32| if v == 0 { 0 } else { v - 1 + off };
            pinched.triangles.push([map(t[0]), map(t[2]), map(t[1])]);
        }
        let mut apart = crate::demo::build("sphere?triangles=70000").unwrap();
        let mut other = apart.clone();
        other.transform(
            [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]],
            [500.0, 0.0, 0.0],
        );
        apart.append(&other);
        for (name, m) in [
            ("pinched tetrahedra", pinched),
            ("two spheres", apart),
            ("torus", crate::demo::build("torus?segments=40").unwrap()),
        ] {
            let r = TopologyReport::of(&m);
            assert_eq!(r.shells, shells_by_edges(&m), "{name}");
            assert_eq!(r.degenerate_triangles, 0, "{name}");
            assert!(r.closed && r.volume > 0.0, "{name}");
            let want = match name {
                "pinched tetrahedra" => (2, 1),
                "two spheres" => (2, 0),
                _ => (1, 0),
            };
            assert_eq!((r.shells, r.nonmanifold_vertices), want, "{name}");
        }
        let r = TopologyReport::of(&{
            let mut p = tet([0.0; 3]);
            p.triangles.clear();
            p
        });
        assert_eq!(r.shells, 0);
    }

    #[test]
    fn two_core_report_equals_one_core() {
        // a big mesh with defects of every kind: the report's tasks run beside each other
        let mut m = crate::demo::build("torus?triangles=80000").unwrap();
        let nt = m.triangles.len();
        m.triangles.swap_remove(nt / 3); // a hole
        m.triangles[nt / 2].swap(0, 1); // a flipped face
        let t = m.triangles[7];
        m.triangles.push(t); // a duplicate (non-manifold edges)
        m.triangles[100][2] = m.triangles[100][0]; // a degenerate face
        m.positions.push([1e3, 1e3, 1e3]); // an unreferenced vertex
        let one = rayon::ThreadPoolBuilder::new()
            .num_threads(1)
            .build()
            .unwrap();
        let two = rayon::ThreadPoolBuilder::new()
            .num_threads(2)
            .build()
            .unwrap();
        let (e1, r1) = one.install(|| (EdgeTable::new(&m), TopologyReport::of(&m)));
        let (e2, r2) = two.install(|| (EdgeTable::new(&m), TopologyReport::of(&m)));
        assert_eq!(e1.offsets, e2.offsets);
        assert_eq!(e1.entries, e2.entries);
        assert_eq!(format!("{r1:?}"), format!("{r2:?}"));
        assert!(!r2.closed && r2.boundary_edges > 0 && r2.nonmanifold_edges > 0);
        assert_eq!(r2.unreferenced_vertices, 1);
        assert_eq!(r2.degenerate_triangles, 1);
    }

    use super::*;
    use crate::demo;

    fn tetra() -> Mesh {
        Mesh::new(
            vec![
                [0.0, 0.0, 0.0],
                [1.0, 0.0, 0.0],
                [0.0, 1.0, 0.0],
                [0.0, 0.0, 1.0],
            ],
            vec![[0, 2, 1], [0, 1, 3], [1, 2, 3], [0, 3, 2]],
        )
    }

    #[test]
    fn written_check_sees_what_the_file_holds() {
        let cube = demo::cube(10.0);
        let w = WrittenCheck::of(&cube);
        assert!(w.closed && w.manifold, "{w:?}");
        assert_eq!(w.triangles, cube.triangles.len());
        let s = cube.bbox().size();
        let pair = |shift: [f64; 3]| {
            let mut m = cube.clone();
            let mut b = cube.clone();
            b.translate(shift);
            m.append(&b);
            m
        };
        // sharing an edge (separate indices in memory): four triangles on it once written
        let edge = pair([s[0], s[1], 0.0]);
        assert!(check_closed(&edge).is_ok());
        let w = WrittenCheck::of(&edge);
        assert!(!w.closed && !w.manifold, "{w:?}");
        assert!(w.nonmanifold_edges >= 1 && w.boundary_edges == 0, "{w:?}");
        assert!(w.sample_bad_edge.is_some());
        assert!(
            w.defects().contains("touching along an edge"),
            "{}",
            w.defects()
        );
        // sharing a vertex: closed (every edge sound) but pinched
        let vertex = pair(s);
        let w = WrittenCheck::of(&vertex);
        assert!(w.closed && !w.manifold, "{w:?}");
        assert_eq!(w.pinched_vertices, 1);
        // apart: fine
        assert!(WrittenCheck::of(&pair([2.0 * s[0], 0.0, 0.0])).manifold);
        // a vertex a hair off another (same f32): welded when written, so a cube whose top
        // corner is split into two copies 1e-12 apart is still closed as written ...
        let mut hair = cube.clone();
        let v = hair.triangles[0][0];
        let mut p = hair.positions[v as usize];
        p[0] += 1e-12;
        hair.positions.push(p);
        let copy = hair.positions.len() as u32 - 1;
        hair.triangles[0][0] = copy;
        assert!(check_closed(&hair).is_err());
        assert!(WrittenCheck::of(&hair).closed);
        // ... and an open mesh is open
        let mut open = cube.clone();
        open.triangles.pop();
        let w = WrittenCheck::of(&open);
        assert!(!w.closed && w.boundary_edges == 3, "{w:?}");
        // a flipped face: inconsistent
        let mut flipped = cube.clone();
        flipped.triangles[0].swap(1, 2);
        assert_eq!(WrittenCheck::of(&flipped).inconsistent_edges, 3);
        assert!(!WrittenCheck::of(&Mesh::default()).closed);
    }

    #[test]
    fn tetra_is_closed() {
        let r = TopologyReport::of(&tetra());
        assert!(r.closed, "{r:?}");
        assert_eq!(r.shells, 1);
        assert!((r.volume - 1.0 / 6.0).abs() < 1e-15);
    }

    #[test]
    fn pinched_vertex_of_a_closed_mesh() {
        // Two closed tetrahedra sharing vertex 0 only: every edge is manifold (the fan
        // permutation path), vertex 0 has two fans.
        let m = Mesh::new(
            vec![
                [0.0, 0.0, 0.0],
                [1.0, 0.0, 0.0],
                [0.0, 1.0, 0.0],
                [0.0, 0.0, 1.0],
                [-1.0, 0.0, 0.0],
                [0.0, -1.0, 0.0],
                [0.0, 0.0, -1.0],
            ],
            vec![
                [0, 2, 1],
                [0, 1, 3],
                [0, 3, 2],
                [1, 2, 3],
                [0, 5, 4],
                [0, 4, 6],
                [0, 6, 5],
                [4, 5, 6],
            ],
        );
        let r = TopologyReport::of(&m);
        assert!(r.closed, "{r:?}");
        assert_eq!((r.nonmanifold_vertices, r.extra_fans, r.shells), (1, 1, 2));
        // the same through the union-find path (one boundary edge makes it non-simple)
        let mut open = m.clone();
        open.triangles.pop();
        let r = TopologyReport::of(&open);
        assert_eq!((r.nonmanifold_vertices, r.extra_fans), (1, 1));
    }

    #[test]
    fn measures_match_the_report() {
        // one shell: bit-identical; a shell with a cavity: the same sum in another order
        for spec in ["sphere?triangles=70000", "torus?segments=40", "vase"] {
            let m = crate::demo::build(spec).unwrap();
            let (a, r) = (Measures::of(&m), TopologyReport::of(&m));
            assert_eq!(
                (a.volume, a.area, a.bbox),
                (r.volume, r.area, r.bbox),
                "{spec}"
            );
        }
        let mut outer = crate::demo::sphere(10.0, 24);
        let mut inner = crate::demo::sphere(5.0, 24);
        inner.flip();
        outer.append(&inner);
        let (a, r) = (Measures::of(&outer), TopologyReport::of(&outer));
        assert_eq!((a.area, a.bbox), (r.area, r.bbox));
        assert!((a.volume - r.volume).abs() <= 1e-12 * r.volume.abs() && r.volume > 0.0);
    }

    #[test]
    fn cavity_is_not_inside_out() {
        let mut outer = crate::demo::sphere(10.0, 24);
        let mut inner = crate::demo::sphere(5.0, 24);
        inner.translate([0.0, 0.0, 5.0]);
        inner.flip();
        outer.append(&inner);
        let r = TopologyReport::of(&outer);
        assert_eq!((r.shells, r.inside_out_shells), (2, 0), "{r:?}");
        // the same inner sphere outside the outer one is inside out
        let mut apart = crate::demo::sphere(10.0, 24);
        inner.translate([0.0, 0.0, 50.0]);
        apart.append(&inner);
        assert_eq!(TopologyReport::of(&apart).inside_out_shells, 1);
    }

    #[test]
    fn open_tetra_has_one_loop() {
        let mut m = tetra();
        m.triangles.pop();
        let r = TopologyReport::of(&m);
        assert!(!r.closed);
        assert_eq!(r.boundary_edges, 3);
        assert_eq!(r.boundary_loops, 1);
    }

    #[test]
    fn flipped_face_is_inconsistent() {
        let mut m = tetra();
        m.triangles[0].swap(1, 2);
        let r = TopologyReport::of(&m);
        assert_eq!(r.inconsistent_edges, 3);
        assert!(!r.closed);
        // watertight, but not oriented: not "open"
        assert!(r.paired && !r.oriented && !r.solid, "{r:?}");
        let good = TopologyReport::of(&tetra());
        assert!(good.paired && good.oriented && good.solid);
        // inside out: closed and paired, consistently wound, but not oriented outward
        let mut inv = tetra();
        inv.flip();
        let r = TopologyReport::of(&inv);
        assert!(r.closed && r.paired && !r.oriented && !r.solid, "{r:?}");
        // open: not paired, still oriented
        let mut open = tetra();
        open.triangles.pop();
        let r = TopologyReport::of(&open);
        assert!(!r.paired && r.oriented && !r.solid);
    }

    #[test]
    fn duplicate_and_degenerate_and_pinched() {
        let mut m = tetra();
        m.triangles.push([0, 2, 1]);
        m.triangles.push([1, 1, 2]);
        let r = TopologyReport::of(&m);
        assert_eq!(r.duplicate_triangles, 1);
        assert_eq!(r.degenerate_triangles, 1);
        assert_eq!(r.nonmanifold_edges, 3);
        // Two tetrahedra sharing one vertex: a pinched vertex.
        let mut a = tetra();
        let mut b = tetra();
        b.transform(
            [[-1.0, 0.0, 0.0], [0.0, -1.0, 0.0], [0.0, 0.0, -1.0]],
            [0.0; 3],
        );
        a.append(&b);
        crate::weld::weld(&mut a, None);
        let r = TopologyReport::of(&a);
        assert!(r.closed);
        assert_eq!(r.shells, 2);
        assert_eq!(r.nonmanifold_vertices, 1);
        assert_eq!(r.extra_fans, 1);
    }

    #[test]
    fn zero_area_is_exact() {
        assert!(is_collinear([0.0; 3], [1.0, 1.0, 1.0], [3.0, 3.0, 3.0]));
        assert!(!is_collinear(
            [0.0; 3],
            [1.0, 1.0, 1.0],
            [3.0, 3.0, 3.0 + 1e-12]
        ));
    }

    #[test]
    fn demo_models_are_closed() {
        for name in demo::NAMES {
            let m = demo::build(name.0).unwrap();
            let r = TopologyReport::of(&m);
            assert!(r.closed, "{}: {}", name.0, r.defects());
            assert!(r.volume > 0.0, "{}", name.0);
            assert_eq!(r.nonmanifold_vertices, 0, "{}", name.0);
            assert_eq!(r.zero_area_triangles, 0, "{}", name.0);
        }
    }
}

#[cfg(test)]
mod written_bench {
    #[test]
    #[ignore = "timing only: cargo test -p tessera-mesh --release --lib written_bench -- --ignored --nocapture"]
    fn written_check_timing() {
        let m = crate::demo::build("sphere?triangles=1400000").unwrap();
        let t = std::time::Instant::now();
        let (q, kept) = m.quantized_f32_kept();
        let t1 = t.elapsed();
        let w = super::WrittenCheck::of_written(&q, m.triangles.len() - kept.len());
        let t2 = t.elapsed();
        let r = super::TopologyReport::of(&m);
        let t3 = t.elapsed();
        eprintln!(
            "{} tris: quantize {t1:?}, check {:?}, topology report {:?} ({} {})",
            m.triangles.len(),
            t2 - t1,
            t3 - t2,
            w.closed,
            r.closed
        );
    }
}
