//! The one-pass cut of a closed mesh by a whole Voronoi diagram.
//!
//! 1. **Labels.** Every vertex gets its nearest seed, found through a grid over the seeds
//!    and decided exactly among near-equal candidates by the bisector plane test
//!    ([`super::diagram::nearer`]: `sign((b − a)·p − (|b|² − |a|²)/2)`, exact because the
//!    seeds are snapped to a dyadic grid). A vertex exactly equidistant from two nearest
//!    seeds is a degeneracy (the caller moves the seeds by a grid step and retries).
//! 2. **Whole triangles.** A triangle whose three corners have the same nearest seed lies in
//!    that seed's (convex) cell and is kept whole: the common case, O(1) per triangle.
//! 3. **Edges.** Every edge between two differently labelled vertices is walked once, from
//!    its lower vertex id: from the cell of the start, the first bisector crossed among the
//!    candidate seeds (those that can own a point of the edge: within `d + 2·|edge|` of the
//!    start, `d` its nearest-seed distance) gives the exit point and the next cell, until the
//!    end's cell. Each crossing becomes one cut vertex shared by both triangles of the edge.
//! 4. **Mixed triangles.** Each triangle with differently labelled corners is clipped, for
//!    every candidate seed `k`, by the half-spaces nearer to `k` than to each other
//!    candidate (Sutherland–Hodgman). Vertices are named symbolically — a corner, the
//!    crossing of a triangle edge with bisector `{k, m}` (looked up in the edge walk: the
//!    bit-identical shared vertex), or the point where the Voronoi edge of `{k, l, m}`
//!    pierces the triangle (one vertex per triangle and triple, computed from the names
//!    alone). The pieces are checked to tile the triangle (every triangle edge covered once
//!    by consecutive walk points, every interior edge used once from each side); a triangle
//!    that does not tile is a degeneracy.
//! 5. **Caps.** The cap of the Voronoi face `{i, j}` is the part of the face polygon inside
//!    the solid. Its boundary is the cut's edges lying on the bisector (from cell `i`'s
//!    pieces) plus the parts of the face's Voronoi edges inside the solid: each edge is split
//!    at its pierce points, and which parts are inside follows from parity, propagated over
//!    the diagram's vertex graph from the box corners (outside). The loops are triangulated
//!    once by the constrained Delaunay triangulation on exactly these vertices
//!    ([`crate::cap::triangulate_cap`]) and emitted into both cells, opposite ways round.
//! 6. **Assembly.** Per cell: its whole triangles (counting-sorted by label), the fans of its
//!    convex sub-polygons, its caps; original vertices belong to one cell each.
//!
//! Invariant (closed, consistently oriented input, seeds in general position): every cell is
//! closed and consistently oriented, the two cells of a face hold the same cap triangles,
//! every cut vertex is shared. Degeneracies are reported, never silently mis-cut.
//! Complexity: O(n) for the n triangles (labels and whole triangles, in parallel), plus
//! O(s·k²) for the s mixed triangles with k candidate seeds each, plus the caps; not
//! O(n × cells). Extra memory: 4 bytes per vertex and per triangle, plus the mixed part.

use super::diagram::{bisector, nearer, solve3, Degenerate, Diagram};
use crate::engine::{tri_area, Work, CAP_TAG};
use crate::origin::{FaceOrigin, OriginCode};
use crate::predicates::{plane_side, Sign};
use crate::surface::{Plane, Side};
use crate::CapInfo;
use rayon::prelude::*;
use rustc_hash::FxHashMap;
use tessera_mesh::Mesh;

/// A uniform grid over the seeds for nearest and range queries.
pub struct SeedGrid {
    lo: [f64; 3],
    h: f64,
    dims: [usize; 3],
    start: Vec<u32>,
    items: Vec<u32>,
}

impl SeedGrid {
    /// Builds the grid over the box `lo..hi` (about one seed per cell, at most 64 a side).
    pub fn new(seeds: &[[f64; 3]], lo: [f64; 3], hi: [f64; 3]) -> SeedGrid {
        let ext = [hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]];
        let vol = (ext[0] * ext[1] * ext[2]).max(1e-30);
        let mut h = (vol / seeds.len().max(1) as f64).cbrt();
        let maxe = ext[0].max(ext[1]).max(ext[2]);
        h = h.max(maxe / 64.0).max(1e-12);
        let dims = ext.map(|e| ((e / h).ceil() as usize).clamp(1, 64));
        let n_cells = dims[0] * dims[1] * dims[2];
        let mut g = SeedGrid {
            lo,
            h,
            dims,
            start: vec![0; n_cells + 1],
            items: vec![0; seeds.len()],
        };
        let cells: Vec<usize> = seeds.iter().map(|s| g.index(g.cell_of(*s))).collect();
        for &c in &cells {
            g.start[c + 1] += 1;
        }
        for c in 0..n_cells {
            g.start[c + 1] += g.start[c];
        }
        let mut fill = g.start.clone();
        for (i, &c) in cells.iter().enumerate() {
            g.items[fill[c] as usize] = i as u32;
            fill[c] += 1;
        }
        g
    }

    /// [`SeedGrid::new`] over the seeds' own bounding box.
    pub fn over(seeds: &[[f64; 3]]) -> SeedGrid {
        let mut lo = [f64::INFINITY; 3];
        let mut hi = [f64::NEG_INFINITY; 3];
        for s in seeds {
            for k in 0..3 {
                lo[k] = lo[k].min(s[k]);
                hi[k] = hi[k].max(s[k]);
            }
        }
        let ext = (0..3).map(|k| hi[k] - lo[k]).fold(0.0, f64::max).max(1e-9);
        // a flat or thin seed cloud still gets cells of a sensible size
        for k in 0..3 {
            let grow = (ext * 0.01).max(1e-9);
            lo[k] -= grow;
            hi[k] += grow;
        }
        SeedGrid::new(seeds, lo, hi)
    }

    fn cell_of(&self, p: [f64; 3]) -> [usize; 3] {
        let mut c = [0; 3];
        for k in 0..3 {
            let x = ((p[k] - self.lo[k]) / self.h).floor();
            c[k] = if x.is_nan() || x < 0.0 {
                0
            } else {
                (x as usize).min(self.dims[k] - 1)
            };
        }
        c
    }

    fn index(&self, c: [usize; 3]) -> usize {
        (c[2] * self.dims[1] + c[1]) * self.dims[0] + c[0]
    }

    /// Calls `f` with every seed within distance `r` of `p` (f64 distances).
    #[inline]
    pub fn within_each(&self, seeds: &[[f64; 3]], p: [f64; 3], r: f64, mut f: impl FnMut(u32)) {
        let a = self.cell_of([p[0] - r, p[1] - r, p[2] - r]);
        let b = self.cell_of([p[0] + r, p[1] + r, p[2] + r]);
        let r2 = r * r;
        for z in a[2]..=b[2] {
            for y in a[1]..=b[1] {
                for x in a[0]..=b[0] {
                    let c = self.index([x, y, z]);
                    for &s in &self.items[self.start[c] as usize..self.start[c + 1] as usize] {
                        if d2(seeds[s as usize], p) <= r2 {
                            f(s);
                        }
                    }
                }
            }
        }
    }

    /// Seeds within distance `r` of `p` (f64 distances), appended to `out`.
    pub fn within(&self, seeds: &[[f64; 3]], p: [f64; 3], r: f64, out: &mut Vec<u32>) {
        self.within_each(seeds, p, r, |s| out.push(s));
    }

    /// The nearest seed of `p`, decided exactly; `Err` when two seeds are exactly as near.
    /// `hint` (a seed near `p`, e.g. a neighbouring vertex's) bounds the search.
    pub fn nearest(
        &self,
        seeds: &[[f64; 3]],
        p: [f64; 3],
        hint: Option<u32>,
    ) -> Result<(u32, f64), Degenerate> {
        let mut r = match hint {
            Some(h) => d2(seeds[h as usize], p).sqrt() * (1.0 + 1e-9) + 1e-300,
            None => self.h,
        };
        // (best f64 distance², best seed, a second seed within the tie margin)
        let mut best = (f64::INFINITY, u32::MAX);
        loop {
            self.within_each(seeds, p, r, |s| {
                let d = d2(seeds[s as usize], p);
                if d < best.0 || (d == best.0 && s < best.1) {
                    best = (d, s);
                }
            });
            if best.1 != u32::MAX || r > 1e300 {
                break;
            }
            r *= 2.0;
        }
        // every seed whose f64 distance could be the smallest, decided exactly
        let lim = best.0 * (1.0 + 1e-9) + 1e-300;
        let mut winner = best.1;
        let mut close: [u32; 8] = [u32::MAX; 8];
        let mut nclose = 0usize;
        let mut overflow = false;
        self.within_each(seeds, p, lim.sqrt() * (1.0 + 1e-12), |s| {
            if s != best.1 && d2(seeds[s as usize], p) <= lim {
                if nclose < 8 {
                    close[nclose] = s;
                    nclose += 1;
                } else {
                    overflow = true;
                }
            }
        });
        if overflow {
            return Err(Degenerate(format!(
                "the point {} is (almost) as near to more than eight seeds",
                tessera_mesh::fmt_point(p)
            )));
        }
        for &c in &close[..nclose] {
            if nearer(seeds[winner as usize], seeds[c as usize], p) == Sign::Positive {
                winner = c;
            }
        }
        for &c in close[..nclose].iter().chain(std::iter::once(&best.1)) {
            if c != winner && nearer(seeds[winner as usize], seeds[c as usize], p) != Sign::Negative
            {
                return Err(Degenerate(format!(
                    "the point {} is exactly as near to seed {} as to seed {}",
                    tessera_mesh::fmt_point(p),
                    winner + 1,
                    c + 1
                )));
            }
        }
        Ok((winner, d2(seeds[winner as usize], p).sqrt()))
    }
}

#[inline]
fn d2(a: [f64; 3], b: [f64; 3]) -> f64 {
    let d = [a[0] - b[0], a[1] - b[1], a[2] - b[2]];
    d[0] * d[0] + d[1] * d[1] + d[2] * d[2]
}

#[inline]
fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

#[inline]
fn lerp(a: [f64; 3], b: [f64; 3], t: f64) -> [f64; 3] {
    [
        a[0] + t * (b[0] - a[0]),
        a[1] + t * (b[1] - a[1]),
        a[2] + t * (b[2] - a[2]),
    ]
}

/// Candidate radius for a region of diameter `diam` around a point at nearest-seed distance
/// `d` (with a margin for the f64 distances).
#[inline]
fn reach(d: f64, diam: f64) -> f64 {
    (d + 2.0 * diam) * (1.0 + 1e-9) + 1e-12 * (1.0 + d)
}

/// Symbolic name of a sub-polygon vertex of one triangle.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Sym {
    Corner(u8),
    /// Crossing of triangle edge `e` (corner e → e + 1) with bisector `{a, b}` (a < b).
    Cross(u8, u32, u32),
    /// Pierce point of the Voronoi edge of the sorted triple.
    Triple([u32; 3]),
}

/// What a sub-polygon edge lies on.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Lab {
    Edge(u8),
    Bis(u32),
}

#[derive(Clone, Copy, Debug)]
struct SV {
    sym: Sym,
    p: [f64; 3],
    lab: Lab,
}

/// Sutherland–Hodgman: the part of the triangle nearer to seed `k` than to every other
/// candidate. Corner sides are exact; constructed points are tested in f64 (the result is
/// verified as a tiling afterwards).
fn clip_triangle(c: [[f64; 3]; 3], cand: &[u32], k: u32, seeds: &[[f64; 3]]) -> Vec<SV> {
    let mut poly: Vec<SV> = (0..3)
        .map(|i| SV {
            sym: Sym::Corner(i as u8),
            p: c[i],
            lab: Lab::Edge(i as u8),
        })
        .collect();
    let mut out: Vec<SV> = Vec::with_capacity(8);
    let mut g: Vec<f64> = Vec::with_capacity(8);
    for &m in cand {
        if m == k {
            continue;
        }
        let (n, d) = bisector(seeds[k as usize], seeds[m as usize]);
        g.clear();
        let mut any_out = false;
        for v in &poly {
            let x = dot(n, v.p) - d;
            let inside = match v.sym {
                Sym::Corner(_) => plane_side(n, v.p, d) == Sign::Negative,
                _ => x < 0.0,
            };
            // the sign decides; the value only places the crossing
            any_out |= !inside;
            g.push(if inside {
                x.min(-f64::MIN_POSITIVE)
            } else {
                x.max(f64::MIN_POSITIVE)
            });
        }
        if !any_out {
            continue;
        }
        out.clear();
        let len = poly.len();
        for i in 0..len {
            let j = (i + 1) % len;
            let (iu, iv) = (g[i] < 0.0, g[j] < 0.0);
            if iu {
                out.push(poly[i]);
            }
            if iu != iv {
                let t = g[i] / (g[i] - g[j]);
                let p = lerp(poly[i].p, poly[j].p, t.clamp(0.0, 1.0));
                let sym = match poly[i].lab {
                    Lab::Edge(e) => Sym::Cross(e, k.min(m), k.max(m)),
                    Lab::Bis(l) => {
                        let mut t3 = [k, l, m];
                        t3.sort_unstable();
                        Sym::Triple(t3)
                    }
                };
                let lab = if iu { Lab::Bis(m) } else { poly[i].lab };
                out.push(SV { sym, p, lab });
            }
        }
        std::mem::swap(&mut poly, &mut out);
        if poly.len() < 3 {
            return Vec::new();
        }
    }
    poly
}

/// A vertex reference in a triangle's output: a global id, or `LOCAL | i` for the
/// triangle's i-th pierce point.
const LOCAL: u32 = 1 << 31;

/// The split of one mixed triangle.
struct TriOut {
    t: u32,
    /// (cell, convex polygon)
    polys: Vec<(u32, Vec<u32>)>,
    /// pierce points: triple and position
    triples: Vec<([u32; 3], [f64; 3])>,
    /// edges of cell i's polygons on the bisector with j > i: ((i, j), from, to)
    cap_edges: Vec<((u32, u32), u32, u32)>,
}

/// Crossings of the edges walked in step 3.
struct Edges {
    /// (lower vertex, higher vertex) → (first crossing, count)
    index: FxHashMap<(u32, u32), (u32, u32)>,
    /// per crossing: the two cells (ascending), ordered from the lower vertex
    pairs: Vec<(u32, u32)>,
    pos: Vec<[f64; 3]>,
}

/// The crossings of one walked edge: (cells, ascending) and position, from its lower vertex.
type Walk = Vec<((u32, u32), [f64; 3])>;
/// One face's cap: face index, triangles, description.
type FaceCap = Option<(usize, Vec<[u32; 3]>, CapInfo)>;

/// Walks the edge `u → w` (u the lower id) through the cells of the candidates.
fn walk_edge(
    pu: [f64; 3],
    pw: [f64; 3],
    lu: u32,
    lw: u32,
    cand: &[u32],
    seeds: &[[f64; 3]],
) -> Result<Walk, Degenerate> {
    let mut out = Vec::new();
    let mut cur = lu;
    let mut t_cur = 0.0f64;
    for _ in 0..=cand.len() {
        // (exit parameter, next cell), smallest first
        let mut best: Option<(f64, u32)> = None;
        let mut second = f64::INFINITY;
        for &m in cand {
            if m == cur {
                continue;
            }
            let (n, d) = bisector(seeds[cur as usize], seeds[m as usize]);
            let gu = dot(n, pu) - d;
            let gw = dot(n, pw) - d;
            if gw <= gu {
                continue;
            }
            let t = (gu / (gu - gw)).max(t_cur);
            if t >= 1.0 {
                continue;
            }
            match best {
                Some((bt, _)) if t >= bt => second = second.min(t),
                _ => {
                    if let Some((bt, _)) = best {
                        second = second.min(bt);
                    }
                    best = Some((t, m));
                }
            }
        }
        let tie = best.is_some_and(|(bt, _)| second - bt <= 1e-12);
        let Some((t, m)) = best else { break };
        if tie {
            return Err(Degenerate(format!(
                "a Voronoi edge passes (almost) through the mesh edge {} - {}",
                tessera_mesh::fmt_point(pu),
                tessera_mesh::fmt_point(pw)
            )));
        }
        // the crossing point from the pair's own bisector, so it lies on it as well as f64 can
        let (a, b) = (cur.min(m), cur.max(m));
        let (n, d) = bisector(seeds[a as usize], seeds[b as usize]);
        let (gu, gw) = (dot(n, pu) - d, dot(n, pw) - d);
        let tt = if gu != gw { gu / (gu - gw) } else { t };
        out.push(((a, b), lerp(pu, pw, tt.clamp(0.0, 1.0))));
        cur = m;
        t_cur = t;
    }
    if cur != lw {
        return Err(Degenerate(format!(
            "the cells along the mesh edge {} - {} cannot be resolved",
            tessera_mesh::fmt_point(pu),
            tessera_mesh::fmt_point(pw)
        )));
    }
    Ok(out)
}

/// The result of cutting one cell (mesh) by a diagram.
pub(crate) struct VoronoiCut {
    pub works: Vec<Work>,
    pub caps: Vec<CapInfo>,
}

/// Cuts `mesh` by `diag` (see the module docs). `cells` are the cell indices of earlier sets.
pub(crate) fn cut_by_diagram(
    mesh: &Mesh,
    origins: Option<&[OriginCode]>,
    cells: &[u32],
    diag: &Diagram,
    set: u16,
) -> Result<VoronoiCut, Degenerate> {
    let pos = &mesh.positions;
    let tris = &mesh.triangles;
    let nv = pos.len();
    let seeds = &diag.seeds;
    let ns = seeds.len();
    let grid = SeedGrid::over(seeds);
    let origin_of = |t: usize| -> OriginCode {
        match origins {
            Some(o) => o[t],
            None => OriginCode::pack(FaceOrigin::Surface {
                source_face: t as u32,
            }),
        }
    };

    let mut prof = crate::engine::Prof::new();
    // 1. labels
    // the nearest seed only (4 bytes a vertex): its distance is recomputed where needed
    let lab: Vec<u32> = pos
        .par_chunks(4096)
        .map(|chunk| {
            // neighbouring vertices mostly share a seed: the last one bounds the search
            let mut hint = None;
            chunk
                .iter()
                .map(|p| {
                    let r = grid.nearest(seeds, *p, hint).map(|x| x.0);
                    if let Ok(s) = r {
                        hint = Some(s);
                    }
                    r
                })
                .collect::<Result<Vec<_>, _>>()
        })
        .collect::<Result<Vec<Vec<_>>, _>>()?
        .concat();
    let label = |v: u32| lab[v as usize];
    prof.lap("voronoi labels");

    // 2. whole and mixed triangles
    const MIXED: u32 = u32::MAX;
    let cell_of: Vec<u32> = tris
        .par_iter()
        .with_min_len(4096)
        .map(|t| {
            let (a, b, c) = (label(t[0]), label(t[1]), label(t[2]));
            if a == b && b == c {
                a
            } else {
                MIXED
            }
        })
        .collect();
    let mixed: Vec<u32> = (0..tris.len() as u32)
        .filter(|&t| cell_of[t as usize] == MIXED)
        .collect();

    // 3. edges between differently labelled vertices, walked once each
    let mut ekeys: Vec<(u32, u32)> = mixed
        .iter()
        .flat_map(|&t| {
            let tri = tris[t as usize];
            (0..3).filter_map(move |e| {
                let (u, w) = (tri[e], tri[(e + 1) % 3]);
                (label(u) != label(w)).then_some((u.min(w), u.max(w)))
            })
        })
        .collect();
    ekeys.par_sort_unstable();
    ekeys.dedup();
    let walks: Vec<Walk> = ekeys
        .par_iter()
        .map(|&(u, w)| {
            let (pu, pw) = (pos[u as usize], pos[w as usize]);
            let mut cand = Vec::new();
            grid.within(
                seeds,
                pu,
                reach(d2(pu, seeds[label(u) as usize]).sqrt(), d2(pu, pw).sqrt()),
                &mut cand,
            );
            cand.sort_unstable();
            walk_edge(pu, pw, label(u), label(w), &cand, seeds)
        })
        .collect::<Result<_, _>>()?;
    let mut edges = Edges {
        index: FxHashMap::default(),
        pairs: Vec::new(),
        pos: Vec::new(),
    };
    for (k, w) in ekeys.iter().zip(walks) {
        edges
            .index
            .insert(*k, (edges.pairs.len() as u32, w.len() as u32));
        for (pair, p) in w {
            edges.pairs.push(pair);
            edges.pos.push(p);
        }
    }
    prof.lap("voronoi edge walks");
    let cross_base = nv as u32;
    if nv as u64 + edges.pos.len() as u64 >= (LOCAL as u64) / 2 {
        return Err(Degenerate("too many cut vertices".into()));
    }
    // the walk of a triangle edge from corner u to corner w: global ids in order u → w
    let edge_ids = |u: u32, w: u32| -> Vec<u32> {
        let key = (u.min(w), u.max(w));
        let mut ids: Vec<u32> = match edges.index.get(&key) {
            Some(&(s, c)) => (s..s + c).map(|i| cross_base + i).collect(),
            None => Vec::new(),
        };
        if u > w {
            ids.reverse();
        }
        ids
    };

    // 4. mixed triangles
    let outs: Vec<TriOut> = mixed
        .par_iter()
        .with_min_len(64)
        .map(|&t| split_triangle(t, mesh, &lab, diag, &grid, &edges, cross_base, &edge_ids))
        .collect::<Result<_, _>>()?;

    prof.lap("voronoi mixed triangles");
    // pierce points get ids; their Voronoi edges learn them
    // the walks' crossings are the first new vertices; the walk index is done with
    let mut new_pos: Vec<[f64; 3]> = std::mem::take(&mut edges.pos);
    drop(edges);
    let mut pierce: Vec<Vec<u32>> = vec![Vec::new(); diag.edges.len()];
    let mut polys: Vec<Vec<(u32, Vec<u32>)>> = vec![Vec::new(); ns];
    let mut surf_edges: FxHashMap<(u32, u32), Vec<(u32, u32)>> = FxHashMap::default();
    for o in outs {
        let base = nv as u32 + new_pos.len() as u32;
        if base as u64 + o.triples.len() as u64 >= LOCAL as u64 {
            return Err(Degenerate("too many cut vertices".into()));
        }
        for (k3, p) in &o.triples {
            let Some(&e) = diag.edge_of.get(k3) else {
                return Err(Degenerate(format!(
                    "seeds {}, {}, {} meet on the surface at {} but share no Voronoi edge",
                    k3[0] + 1,
                    k3[1] + 1,
                    k3[2] + 1,
                    tessera_mesh::fmt_point(*p)
                )));
            };
            pierce[e as usize].push(nv as u32 + new_pos.len() as u32);
            new_pos.push(*p);
        }
        let fix = |v: u32| {
            if v & LOCAL != 0 {
                base + (v & !LOCAL)
            } else {
                v
            }
        };
        for (k, poly) in o.polys {
            polys[k as usize].push((o.t, poly.into_iter().map(fix).collect()));
        }
        for (f, a, b) in o.cap_edges {
            surf_edges.entry(f).or_default().push((fix(a), fix(b)));
        }
    }
    let at = |v: u32, new_pos: &[[f64; 3]]| -> [f64; 3] {
        if (v as usize) < nv {
            pos[v as usize]
        } else {
            new_pos[v as usize - nv]
        }
    };

    // 5a. which Voronoi vertices lie inside the solid: parity over the vertex graph
    let nvv = diag.vkeys.len();
    let mut adj: Vec<Vec<(u32, bool)>> = vec![Vec::new(); nvv];
    for (e, (_, [a, b])) in diag.edges.iter().enumerate() {
        let odd = pierce[e].len() % 2 == 1;
        adj[*a as usize].push((*b, odd));
        adj[*b as usize].push((*a, odd));
    }
    let mut inside: Vec<i8> = vec![-1; nvv];
    let mut stack: Vec<u32> = Vec::new();
    for (v, k) in diag.vkeys.iter().enumerate() {
        if diag.is_box(k[3]) {
            inside[v] = 0;
            stack.push(v as u32);
        }
    }
    while let Some(v) = stack.pop() {
        let s = inside[v as usize];
        for &(w, odd) in &adj[v as usize] {
            let want = if odd { 1 - s } else { s };
            match inside[w as usize] {
                -1 => {
                    inside[w as usize] = want;
                    stack.push(w);
                }
                x if x != want => {
                    return Err(Degenerate(format!(
                        "the surface crossings of the Voronoi edges near {} do not add up (a \
                         Voronoi vertex on or very near the surface)",
                        tessera_mesh::fmt_point(diag.vpos[w as usize])
                    )))
                }
                _ => {}
            }
        }
    }
    // ids of the Voronoi vertices inside
    let mut vv_id: Vec<u32> = vec![u32::MAX; nvv];
    for v in 0..nvv {
        if inside[v] == 1 {
            vv_id[v] = nv as u32 + new_pos.len() as u32;
            new_pos.push(diag.vpos[v]);
        }
    }
    // 5b. the parts of each Voronoi edge inside the solid
    let seg_of: Vec<Vec<(u32, u32)>> = diag
        .edges
        .par_iter()
        .enumerate()
        .map(|(e, (_, [a, b]))| {
            let (pa, pb) = (diag.vpos[*a as usize], diag.vpos[*b as usize]);
            let dir = [pb[0] - pa[0], pb[1] - pa[1], pb[2] - pa[2]];
            let mut pts: Vec<(f64, u32)> = pierce[e]
                .iter()
                .map(|&v| {
                    let p = at(v, &new_pos);
                    (dot([p[0] - pa[0], p[1] - pa[1], p[2] - pa[2]], dir), v)
                })
                .collect();
            pts.sort_by(|x, y| x.0.total_cmp(&y.0));
            let mut seq: Vec<Option<u32>> = Vec::with_capacity(pts.len() + 2);
            seq.push((inside[*a as usize] == 1).then_some(vv_id[*a as usize]));
            seq.extend(pts.iter().map(|x| Some(x.1)));
            seq.push((inside[*b as usize] == 1).then_some(vv_id[*b as usize]));
            let mut segs = Vec::new();
            let mut ins = inside[*a as usize] == 1;
            for w in seq.windows(2) {
                if ins {
                    if let (Some(x), Some(y)) = (w[0], w[1]) {
                        segs.push((x, y));
                    }
                }
                ins = !ins;
            }
            // the first window starts at a; after it the status flips at each pierce
            segs
        })
        .collect();

    // 5c. caps per face
    let new_pos = new_pos;
    let caps: Vec<FaceCap> = diag
        .faces
        .par_iter()
        .enumerate()
        .map(|(fi, ((i, j), ring))| {
            let mut bnd: Vec<(u32, u32)> = surf_edges.get(&(*i, *j)).cloned().unwrap_or_default();
            for w in 0..ring.len() {
                let (va, vb) = (ring[w], ring[(w + 1) % ring.len()]);
                let (ka, kb) = (diag.vkeys[va as usize], diag.vkeys[vb as usize]);
                let common: Vec<u32> = ka.iter().copied().filter(|x| kb.contains(x)).collect();
                if let Ok(k3) = <[u32; 3]>::try_from(common) {
                    if let Some(&e) = diag.edge_of.get(&k3) {
                        bnd.extend(seg_of[e as usize].iter().copied());
                    }
                }
            }
            if bnd.is_empty() {
                return Ok(None);
            }
            let loops = undirected_loops(&bnd).ok_or_else(|| {
                Degenerate(format!(
                    "the cap between cells {} and {} touches itself",
                    i + 1,
                    j + 1
                ))
            })?;
            let (n, d) = bisector(seeds[*i as usize], seeds[*j as usize]);
            let plane = Plane {
                normal: n,
                offset: d,
            };
            let tri =
                crate::cap::triangulate_cap(&plane, &loops, |v| at(v, &new_pos)).map_err(|m| {
                    Degenerate(format!(
                        "the cap between cells {} and {} cannot be triangulated: {m}",
                        i + 1,
                        j + 1
                    ))
                })?;
            // loops run against the cap triangles (clockwise around material seen from j,
            // as CapInfo documents): reverse those that run with them
            let mut loops = loops;
            let dir: rustc_hash::FxHashSet<(u32, u32)> = tri
                .iter()
                .flat_map(|t| [(t[0], t[1]), (t[1], t[2]), (t[2], t[0])])
                .collect();
            for l in &mut loops {
                if dir.contains(&(l[0], l[1])) {
                    l.reverse();
                }
            }
            let area = tri
                .iter()
                .map(|t| tri_area(at(t[0], &new_pos), at(t[1], &new_pos), at(t[2], &new_pos)))
                .sum();
            let len = dot(n, n).sqrt();
            let info = CapInfo {
                set: set as usize,
                plane: fi as u32,
                cell: cells.to_vec(),
                normal: n.map(|x| x / len),
                area,
                triangles: tri.len(),
                loops: loops
                    .iter()
                    .map(|l| l.iter().map(|&v| at(v, &new_pos)).collect())
                    .collect(),
            };
            Ok(Some((fi, tri, info)))
        })
        .collect::<Result<_, Degenerate>>()?;
    // the loops' raw material is done with: free it before the output is built
    drop((surf_edges, seg_of, pierce, adj, inside, vv_id));
    prof.lap("voronoi caps");
    let mut cap_of_cell: Vec<Vec<(usize, bool)>> = vec![Vec::new(); ns];
    let mut cap_tris: Vec<Vec<[u32; 3]>> = vec![Vec::new(); diag.faces.len()];
    let mut infos = Vec::new();
    for (fi, t, info) in caps.into_iter().flatten() {
        let (i, j) = diag.faces[fi].0;
        cap_of_cell[i as usize].push((fi, false));
        cap_of_cell[j as usize].push((fi, true));
        cap_tris[fi] = t;
        infos.push(info);
    }

    // 6. assemble: whole triangles by cell (counting sort), local numbers of own vertices
    let mut start = vec![0u32; ns + 1];
    for &c in &cell_of {
        if c != MIXED {
            start[c as usize + 1] += 1;
        }
    }
    for k in 0..ns {
        start[k + 1] += start[k];
    }
    let mut order = vec![0u32; start[ns] as usize];
    {
        let mut fill = start.clone();
        for (t, &c) in cell_of.iter().enumerate() {
            if c != MIXED {
                order[fill[c as usize] as usize] = t as u32;
                fill[c as usize] += 1;
            }
        }
    }
    drop(cell_of);
    let mut vstart = vec![0u32; ns + 1];
    for &l in &lab {
        vstart[l as usize + 1] += 1;
    }
    for k in 0..ns {
        vstart[k + 1] += vstart[k];
    }
    let mut local = vec![0u32; nv];
    let mut vorder = vec![0u32; nv];
    {
        let mut fill = vstart.clone();
        for (v, &l) in lab.iter().enumerate() {
            let k = l as usize;
            local[v] = fill[k] - vstart[k];
            vorder[fill[k] as usize] = v as u32;
            fill[k] += 1;
        }
    }
    drop(lab);
    let tags = mesh.face_tags.as_ref();
    let works: Vec<Option<Work>> = polys
        .into_par_iter()
        .enumerate()
        .map(|(k, polys)| {
            let whole = &order[start[k] as usize..start[k + 1] as usize];
            // (a cell wholly inside the solid is made of caps only)
            if whole.is_empty() && polys.is_empty() && cap_of_cell[k].is_empty() {
                return None;
            }
            let own = &vorder[vstart[k] as usize..vstart[k + 1] as usize];
            // room for the shared (cut) vertices at most once each: no doubling growth
            let shared_max: usize = polys.iter().map(|(_, p)| p.len()).sum::<usize>()
                + cap_of_cell[k]
                    .iter()
                    .map(|&(fi, _)| 3 * cap_tris[fi].len())
                    .sum::<usize>();
            let mut positions: Vec<[f64; 3]> = Vec::with_capacity(own.len() + shared_max);
            positions.extend(own.iter().map(|&v| pos[v as usize]));
            let mut shared: FxHashMap<u32, u32> = FxHashMap::default();
            let mut map = |v: u32, positions: &mut Vec<[f64; 3]>| -> u32 {
                if (v as usize) < nv {
                    local[v as usize]
                } else {
                    *shared.entry(v).or_insert_with(|| {
                        positions.push(new_pos[v as usize - nv]);
                        (positions.len() - 1) as u32
                    })
                }
            };
            let mut faces: Vec<[u32; 3]> = Vec::with_capacity(whole.len() + 4 * polys.len());
            let mut orig: Vec<OriginCode> = Vec::with_capacity(faces.capacity());
            let mut ftags: Option<Vec<u32>> = tags.map(|_| Vec::with_capacity(faces.capacity()));
            for &t in whole {
                let tri = tris[t as usize];
                faces.push(tri.map(|v| local[v as usize]));
                orig.push(origin_of(t as usize));
                if let (Some(ft), Some(tg)) = (ftags.as_mut(), tags) {
                    ft.push(tg[t as usize]);
                }
            }
            for (t, poly) in &polys {
                let ids: Vec<u32> = poly.iter().map(|&v| map(v, &mut positions)).collect();
                for w in 1..ids.len() - 1 {
                    faces.push([ids[0], ids[w], ids[w + 1]]);
                    orig.push(origin_of(*t as usize));
                    if let (Some(ft), Some(tg)) = (ftags.as_mut(), tags) {
                        ft.push(tg[*t as usize]);
                    }
                }
            }
            for &(fi, reversed) in &cap_of_cell[k] {
                let o = OriginCode::pack(FaceOrigin::Cap {
                    set,
                    plane: fi as u32,
                    side: if reversed {
                        Side::Positive
                    } else {
                        Side::Negative
                    },
                });
                for t in &cap_tris[fi] {
                    let m = t.map(|v| map(v, &mut positions));
                    faces.push(if reversed { [m[0], m[2], m[1]] } else { m });
                    orig.push(o);
                    if let Some(ft) = ftags.as_mut() {
                        ft.push(CAP_TAG);
                    }
                }
            }
            let mut c = cells.to_vec();
            c.push(k as u32);
            // the output is what stays: no spare capacity (big blocks shrink in place)
            positions.shrink_to_fit();
            faces.shrink_to_fit();
            orig.shrink_to_fit();
            if let Some(ft) = ftags.as_mut() {
                ft.shrink_to_fit();
            }
            Some(Work {
                mesh: Mesh {
                    positions,
                    triangles: faces,
                    face_tags: ftags,
                },
                origins: orig,
                cells: c,
            })
        })
        .collect();
    prof.lap("voronoi assemble");
    Ok(VoronoiCut {
        works: works.into_iter().flatten().collect(),
        caps: infos,
    })
}

/// Splits one mixed triangle (step 4 of the module docs).
#[allow(clippy::too_many_arguments)]
fn split_triangle(
    t: u32,
    mesh: &Mesh,
    lab: &[u32],
    diag: &Diagram,
    grid: &SeedGrid,
    edges: &Edges,
    cross_base: u32,
    edge_ids: &(dyn Fn(u32, u32) -> Vec<u32> + Sync),
) -> Result<TriOut, Degenerate> {
    let seeds = &diag.seeds;
    let tri = mesh.triangles[t as usize];
    let c = tri.map(|v| mesh.positions[v as usize]);
    let here = || tessera_mesh::fmt_point(c[0]);
    if tessera_mesh::topology::is_collinear(c[0], c[1], c[2]) {
        return Err(Degenerate(format!(
            "a zero-area triangle at {} crosses a Voronoi face (repair the mesh first)",
            here()
        )));
    }
    let diam = d2(c[0], c[1])
        .max(d2(c[1], c[2]))
        .max(d2(c[2], c[0]))
        .sqrt();
    let mut cand = Vec::new();
    let d0 = d2(c[0], seeds[lab[tri[0] as usize] as usize]).sqrt();
    grid.within(seeds, c[0], reach(d0, diam), &mut cand);
    cand.sort_unstable();
    // the triangle's plane, for its pierce points
    let u = [c[1][0] - c[0][0], c[1][1] - c[0][1], c[1][2] - c[0][2]];
    let w = [c[2][0] - c[0][0], c[2][1] - c[0][1], c[2][2] - c[0][2]];
    let nt = [
        u[1] * w[2] - u[2] * w[1],
        u[2] * w[0] - u[0] * w[2],
        u[0] * w[1] - u[1] * w[0],
    ];
    let dt = dot(nt, c[0]);
    let mut out = TriOut {
        t,
        polys: Vec::new(),
        triples: Vec::new(),
        cap_edges: Vec::new(),
    };
    // (edge, from, to) boundary pieces and (cell, other cell, from, to) interior edges
    let mut boundary: Vec<(u8, u32, u32)> = Vec::new();
    let mut interior: Vec<(u32, u32, u32, u32)> = Vec::new();
    let bad = |what: &str| Degenerate(format!("{what} in the triangle at {}", here()));
    for &k in &cand {
        let poly = clip_triangle(c, &cand, k, seeds);
        if poly.is_empty() {
            continue;
        }
        let mut ids = Vec::with_capacity(poly.len());
        for v in &poly {
            let id = match v.sym {
                Sym::Corner(i) => {
                    if lab[tri[i as usize] as usize] != k {
                        return Err(bad("a corner's cell disagrees with its clipping"));
                    }
                    tri[i as usize]
                }
                Sym::Cross(e, a, b) => {
                    let (p, q) = (tri[e as usize], tri[(e as usize + 1) % 3]);
                    let key = (p.min(q), p.max(q));
                    let (s, n) = edges
                        .index
                        .get(&key)
                        .copied()
                        .ok_or_else(|| bad("a crossing on an edge without crossings"))?;
                    let i = (s..s + n)
                        .find(|&i| edges.pairs[i as usize] == (a, b))
                        .ok_or_else(|| bad("a crossing missing from its edge"))?;
                    cross_base + i
                }
                Sym::Triple(k3) => {
                    let i = match out.triples.iter().position(|x| x.0 == k3) {
                        Some(i) => i,
                        None => {
                            let (n1, d1) = bisector(seeds[k3[0] as usize], seeds[k3[1] as usize]);
                            let (n2, d2_) = bisector(seeds[k3[0] as usize], seeds[k3[2] as usize]);
                            let p = solve3([nt, n1, n2], [dt, d1, d2_])
                                .ok_or_else(|| bad("a Voronoi edge parallel to the surface"))?;
                            out.triples.push((k3, p));
                            out.triples.len() - 1
                        }
                    };
                    LOCAL | i as u32
                }
            };
            ids.push(id);
        }
        let m = ids.len();
        for i in 0..m {
            let (a, b) = (ids[i], ids[(i + 1) % m]);
            if a == b {
                return Err(bad("a repeated vertex"));
            }
            match poly[i].lab {
                Lab::Edge(e) => boundary.push((e, a, b)),
                Lab::Bis(o) => {
                    interior.push((k, o, a, b));
                    if k < o {
                        out.cap_edges.push(((k, o), a, b));
                    }
                }
            }
        }
        out.polys.push((k, ids));
    }
    // tiling check: boundary = consecutive points of the three edge walks
    let mut expect: Vec<(u8, u32, u32)> = Vec::new();
    for e in 0..3u8 {
        let (p, q) = (tri[e as usize], tri[(e as usize + 1) % 3]);
        let mut seq = vec![p];
        seq.extend(edge_ids(p, q));
        seq.push(q);
        for w in seq.windows(2) {
            expect.push((e, w[0], w[1]));
        }
    }
    boundary.sort_unstable();
    expect.sort_unstable();
    if boundary != expect {
        return Err(bad("the cells do not cover the triangle's edges"));
    }
    // interior: each edge once from each side
    let mut fwd: Vec<(u32, u32, u32, u32)> = interior
        .iter()
        .filter(|x| x.0 < x.1)
        .map(|&(k, o, a, b)| (k, o, a, b))
        .collect();
    let mut back: Vec<(u32, u32, u32, u32)> = interior
        .iter()
        .filter(|x| x.0 > x.1)
        .map(|&(k, o, a, b)| (o, k, b, a))
        .collect();
    fwd.sort_unstable();
    back.sort_unstable();
    if fwd != back {
        return Err(bad("the cells do not meet edge to edge"));
    }
    Ok(out)
}

/// Chains undirected edges into closed loops; `None` when a vertex is not met by exactly two.
fn undirected_loops(edges: &[(u32, u32)]) -> Option<Vec<Vec<u32>>> {
    let mut adj: FxHashMap<u32, Vec<u32>> = FxHashMap::default();
    for &(a, b) in edges {
        if a == b {
            return None;
        }
        adj.entry(a).or_default().push(b);
        adj.entry(b).or_default().push(a);
    }
    if adj.values().any(|n| n.len() != 2) {
        return None;
    }
    let mut keys: Vec<u32> = adj.keys().copied().collect();
    keys.sort_unstable();
    let mut seen: FxHashMap<u32, bool> = FxHashMap::default();
    let mut loops = Vec::new();
    for s in keys {
        if seen.contains_key(&s) {
            continue;
        }
        let mut lp = vec![s];
        seen.insert(s, true);
        let mut prev = s;
        let mut cur = adj[&s][0];
        while cur != s {
            if seen.insert(cur, true).is_some() {
                return None;
            }
            lp.push(cur);
            let n = &adj[&cur];
            let next = if n[0] == prev { n[1] } else { n[0] };
            prev = cur;
            cur = next;
        }
        loops.push(lp);
    }
    Some(loops)
}
