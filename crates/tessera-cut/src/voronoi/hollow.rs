//! Voronoi hollow-out: carve a window through a product's wall in every Voronoi cell of seeds
//! on its surface, keeping ribs of a given width along the Voronoi faces — one closed solid,
//! the lattice (reference [7] of the paper: "creative hollow-out product design with 3D
//! Voronoi patterns").
//!
//! Spelling: `voronoi:count=60,rib=2.0,seed=3[,keep=z<5][,keep=z>115][,place=outer|surface]
//! [,lloyd=K][,density=..][,seeds=FILE]` ([`HollowSpec::parse`]).
//!
//! ## Construction
//! 1. **Seeds** on the surface (by area, with `density=` crowding as for `--voronoi`). With
//!    `place=outer` (the default) only where the surface faces the outside: a seed is kept
//!    when the ray along the outward normal from it leaves the solid without meeting it again.
//!    Seeds on the inside of a vase's wall too would put a Voronoi face *along* the wall and
//!    give blind pockets instead of windows; seeds on the outside only make every cell cross
//!    the wall, so its window goes through. `place=surface` keeps every surface sample.
//!    `lloyd=K` relaxes the seeds on the solid's cells (they move into the wall).
//! 2. **Cells.** The one-pass Voronoi clip ([`super::clip`]) gives each cell's piece `P_i`
//!    (closed; the Voronoi caps are shared bit-identically by the two neighbours).
//! 3. **Tiles.** `P_i` is cut by the plane of each of its Voronoi faces moved `rib / 2`
//!    toward the seed, one plane at a time with the plane engine ([`crate::engine`]), on the
//!    piece alone (what `--voronoi gap=` does). What stays on the seed's side is the tile
//!    `T_i = P_i ∩ K_i` (`K_i`: the cell shrunk by `rib / 2`); what each plane cuts off is a
//!    closed grout piece `D_k`.
//! 4. **Which cells are carved.** A tile reaching into a `keep` region is trimmed at the
//!    region's border plane with the same engine (the plane's cap becomes a window wall, the
//!    part beyond goes to the grout), so no vertex of a window lies in a kept region and the
//!    base or rim stays a clean band. A cell is carved when its (trimmed) tile is not empty,
//!    keeps at least [`MIN_TRIMMED`] of its volume, and reaches the surface (else removing
//!    it would leave a cavity). Other cells stay solid.
//! 5. **The lattice's surface** is `(∂S − ∪ K_i) ∪ (∂K_i ∩ S)`: per carved cell, the
//!    original-surface faces of its grout pieces `D_k`, and the tile's faces on the offset
//!    planes turned round (the window's walls, facing into the window); per solid cell, the
//!    original-surface faces of `P_i`. Every Voronoi cap lies in the grout on both of its
//!    sides and is dropped, as are the offset caps between grout pieces.
//! 6. **Seams.** The faces are welded by exact position (cut vertices are bit-identical
//!    wherever one computation made them). What is left open are T-junctions: an edge where a
//!    grout piece met the tile was split by the tile's later planes on one side only, and a
//!    seam where a Voronoi cap met the surface is split by each cell's own planes. Each open
//!    edge gets the open vertices lying on it (within 10⁻⁹ of the model's size: they were
//!    computed on that very segment) and its triangle is fanned through them; repeated until
//!    every edge has its twin. The result must be closed as written
//!    ([`tessera_mesh::WrittenCheck`]).
//! 7. **One solid.** The largest edge-connected component with positive volume is kept with
//!    any cavities; other bits (grout islands cut loose by windows) are dropped and counted.
//!
//! Guarantees: the lattice is closed and consistently oriented (checked, as written), every
//! point of one window is at least `rib` from every point of another (`K_i` and `K_j` lie on
//! either side of a slab of width `rib` around their bisector, and a segment between cells
//! that are not neighbours runs at least `rib / 2` through each), and no window has a vertex
//! in a `keep` region. A solid without a thin wall (mean thickness `2·volume / area` above the
//! cell size `√(area / 2 / count)`) is refused with [`HollowError::NoWall`]: carving it would
//! give a 3D frame through its inside, not windows; Tessera cannot shell a solid (yet).
//! Complexity: the Voronoi cut (O(n + cells)), then per cell O(faces × piece) for the offset
//! planes, plus O(m) hashing for the seams (m lattice triangles).
//!
//! ```
//! use tessera_cut::voronoi::hollow::{hollow, HollowSpec};
//! // a 40 × 40 × 2 mm plate, two seeds on its top: the lattice is the 2 mm rib between them
//! let mut plate = tessera_mesh::demo::cube(1.0);
//! for p in &mut plate.positions {
//!     *p = [(p[0] + 0.5) * 40.0, (p[1] + 0.5) * 40.0, p[2] * 2.0];
//! }
//! let spec = HollowSpec::parse_points("rib=2", &[[10.0, 20.0, 2.0], [30.0, 20.0, 2.0]]).unwrap();
//! let h = hollow(&plate, &spec).unwrap();
//! assert_eq!(h.report.windows, 2);
//! assert!((h.mesh.volume() - 2.0 * 40.0 * 2.0).abs() < 1e-9);
//! assert!(tessera_mesh::WrittenCheck::of(&h.mesh).closed);
//! ```

use super::{diagram, seeds, Placement, VoronoiSpec};
use crate::engine::{cut_family, CapNames, Work};
use crate::origin::FaceOrigin;
use crate::CutError;
use rayon::prelude::*;
use rustc_hash::FxHashMap;
use serde::Serialize;
use tessera_mesh::Mesh;

/// Why a hollow-out cannot be made.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum HollowError {
    /// The spelling could not be read. How to fix: use the form the message gives.
    #[error("cannot read --hollow '{text}': {message}")]
    Spec {
        /// The text given.
        text: String,
        /// What is wrong and what is allowed.
        message: String,
    },
    /// The solid has no thin wall to carve windows through. How to fix: hollow the model
    /// out first (a vase, a lamp shade, a hollow totem), or use `--voronoi ...,gap=` for
    /// separate tiles.
    #[error(
        "the solid has no thin wall to carve windows through: its mean thickness is {} mm \
         against Voronoi cells of about {} mm (a hollow-out needs a shell such as a vase or a \
         lamp shade; Tessera cannot shell a solid yet — use a hollow model, or --voronoi \
         count=N,gap=G for separate tiles)",
        tessera_mesh::fmt_num(*thickness),
        tessera_mesh::fmt_num(*cell)
    )]
    NoWall {
        /// Mean thickness `2·volume / area` (mm).
        thickness: f64,
        /// Cell size `√(area / 2 / count)` (mm).
        cell: f64,
    },
    /// The rib is as wide as the cells: nothing would be left to carve. How to fix: a
    /// thinner `rib=` or fewer cells (`count=`).
    #[error(
        "rib={} mm is too wide for cells of about {} mm: no window is left; use a thinner \
         rib or a smaller count",
        tessera_mesh::fmt_num(*rib),
        tessera_mesh::fmt_num(*cell)
    )]
    RibTooWide {
        /// The rib width asked for (mm).
        rib: f64,
        /// Cell size `√(area / 2 / count)` (mm).
        cell: f64,
    },
    /// Every window would reach a `keep` region. How to fix: a smaller `keep=` margin or
    /// more cells.
    #[error("every window would reach a keep= region ({cells} cells): nothing is carved; use a smaller keep margin or more cells")]
    AllKept {
        /// Cells that had a window.
        cells: usize,
    },
    /// The Voronoi cut or a tile's plane cut failed.
    #[error("{0}")]
    Cut(#[from] CutError),
    /// The lattice's seams could not be closed (an internal failure, reported rather than
    /// written). How to fix: another `seed=` or `count=`.
    #[error(
        "the lattice could not be closed: {open} open edge(s), the first at {}; try another \
         seed= or count=",
        tessera_mesh::fmt_point(*at)
    )]
    NotClosed {
        /// Edges left without their twin.
        open: usize,
        /// One end of the first.
        at: [f64; 3],
    },
    /// The lattice is closed but would not be once written in `f32` (two of its vertices
    /// round together). How to fix: another `seed=` or `count=`.
    #[error(
        "the lattice would not be closed as written ({bad_edges} bad edge(s) after f32 \
         rounding); try another seed= or count="
    )]
    NotWritable {
        /// Edges not used once each way after rounding.
        bad_edges: usize,
    },
}

/// Where the hollow-out's seeds go.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum HollowPlace {
    /// On the surface where it faces the outside (the default): windows go through the wall.
    Outer,
    /// Anywhere on the surface.
    Surface,
}

/// A region no window may reach: `axis < at` (`below`) or `axis > at`, in mm.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Keep {
    /// 0, 1, 2 for x, y, z.
    pub axis: u8,
    /// `true`: the region below `at`; `false`: above.
    pub below: bool,
    /// The margin's coordinate (mm).
    pub at: f64,
}

impl Keep {
    /// Parses `z<5`, `z>115`, `x<-10` (also `<=` / `>=`, the same: the kept region is
    /// open and a window may touch its border).
    ///
    /// ```
    /// use tessera_cut::voronoi::hollow::Keep;
    /// let k = Keep::parse("z<5").unwrap();
    /// assert!(k.holds([0.0, 0.0, 4.0]) && !k.holds([0.0, 0.0, 5.0]));
    /// assert!(Keep::parse("z5").is_err() && Keep::parse("w<5").is_err());
    /// ```
    pub fn parse(text: &str) -> Result<Keep, String> {
        let t = text.trim();
        let bad = || {
            format!(
                "keep '{t}' must be AXIS<MM or AXIS>MM with an axis x, y or z, e.g. keep=z<5 \
                 (no window below z = 5 mm) or keep=z>115"
            )
        };
        let mut ch = t.chars();
        let axis = match ch.next() {
            Some('x' | 'X') => 0,
            Some('y' | 'Y') => 1,
            Some('z' | 'Z') => 2,
            _ => return Err(bad()),
        };
        let rest = ch.as_str().trim_start();
        let (below, num) = if let Some(r) = rest.strip_prefix('<') {
            (true, r.strip_prefix('=').unwrap_or(r))
        } else if let Some(r) = rest.strip_prefix('>') {
            (false, r.strip_prefix('=').unwrap_or(r))
        } else {
            return Err(bad());
        };
        let at: f64 = num
            .trim()
            .parse()
            .ok()
            .filter(|v: &f64| v.is_finite())
            .ok_or_else(bad)?;
        Ok(Keep { axis, below, at })
    }

    /// True when `p` lies in the kept region.
    pub fn holds(&self, p: [f64; 3]) -> bool {
        let c = p[self.axis as usize];
        if self.below {
            c < self.at
        } else {
            c > self.at
        }
    }
}

/// A Voronoi hollow-out as specified.
#[derive(Clone, Debug, PartialEq)]
pub struct HollowSpec {
    /// The seeds' spec (count, seed, lloyd, density, explicit seeds).
    pub voronoi: VoronoiSpec,
    /// Rib width (mm, > 0).
    pub rib: f64,
    /// Regions no window may reach.
    pub keep: Vec<Keep>,
    /// Where the seeds go.
    pub place: HollowPlace,
}

/// Default rib width (mm).
pub const DEFAULT_RIB: f64 = 2.0;

impl HollowSpec {
    /// Parses `voronoi:count=N,rib=MM,seed=S,keep=AXIS<MM,place=outer|surface,lloyd=K,
    /// density=..,seeds=FILE` (the `voronoi:` prefix optional; every key optional: count 40,
    /// rib 2 mm, seed 1; `keep` repeatable).
    ///
    /// ```
    /// use tessera_cut::voronoi::hollow::HollowSpec;
    /// let s = HollowSpec::parse("voronoi:count=60,rib=2.0,seed=3,keep=z<5,keep=z>115").unwrap();
    /// assert_eq!((s.voronoi.count, s.rib, s.keep.len()), (60, 2.0, 2));
    /// assert!(HollowSpec::parse("voronoi:rib=0").is_err());
    /// assert!(HollowSpec::parse("gyroid:count=3").is_err());
    /// ```
    pub fn parse(text: &str) -> Result<HollowSpec, HollowError> {
        let err = |message: String| HollowError::Spec {
            text: text.to_string(),
            message,
        };
        let t = text.trim();
        let body = match t.split_once(':') {
            Some((kind, rest)) if !kind.contains('=') && !kind.contains(',') => {
                if kind.trim() != "voronoi" {
                    return Err(err(format!(
                        "unknown hollow-out '{}'; the one kind is voronoi, e.g. \
                         voronoi:count=60,rib=2,seed=3",
                        kind.trim()
                    )));
                }
                rest
            }
            _ if t == "voronoi" => "",
            _ => t,
        };
        let mut items: Vec<String> = Vec::new();
        for part in body.split(',') {
            match items.last_mut() {
                Some(last) if !part.contains('=') => {
                    last.push(',');
                    last.push_str(part);
                }
                _ => items.push(part.to_string()),
            }
        }
        let mut rib = DEFAULT_RIB;
        let mut keep = Vec::new();
        let mut place = HollowPlace::Outer;
        let mut rest: Vec<String> = Vec::new();
        for item in items.iter().filter(|i| !i.trim().is_empty()) {
            let Some((k, v)) = item.split_once('=') else {
                rest.push(item.clone());
                continue;
            };
            let v = v.trim();
            match k.trim() {
                "rib" => {
                    rib = v
                        .parse()
                        .ok()
                        .filter(|r: &f64| r.is_finite() && *r > 0.0)
                        .ok_or_else(|| {
                            err(format!(
                                "rib '{v}' must be a width in mm greater than 0, e.g. rib=2"
                            ))
                        })?;
                }
                "keep" => keep.push(Keep::parse(v).map_err(err)?),
                "place" => {
                    place = match v {
                        "outer" | "outside" => HollowPlace::Outer,
                        "surface" => HollowPlace::Surface,
                        other => {
                            return Err(err(format!(
                                "place '{other}' is unknown; use place=outer (seeds where the \
                                 surface faces outside, the default) or place=surface"
                            )))
                        }
                    }
                }
                "gap" => {
                    return Err(err(
                        "gap= is for --voronoi tiles; a hollow-out's rib width is rib=".into(),
                    ))
                }
                _ => rest.push(item.clone()),
            }
        }
        let mut voronoi = VoronoiSpec::parse(&rest.join(",")).map_err(|m| {
            err(m.replace(
                "expected count=N",
                "expected rib=MM,keep=AXIS<MM,place=outer|surface,count=N",
            ))
        })?;
        voronoi.place = Placement::Surface;
        voronoi.gap = rib;
        Ok(HollowSpec {
            voronoi,
            rib,
            keep,
            place,
        })
    }

    /// [`HollowSpec::parse`] with explicit seeds instead of generated ones.
    pub fn parse_points(text: &str, seeds: &[[f64; 3]]) -> Result<HollowSpec, HollowError> {
        let mut s = HollowSpec::parse(text)?;
        if seeds.len() < 2 {
            return Err(HollowError::Spec {
                text: text.to_string(),
                message: "at least two seeds are needed".into(),
            });
        }
        s.voronoi.seeds = Some(seeds.to_vec());
        Ok(s)
    }
}

/// What the hollow-out did.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct HollowReport {
    /// Voronoi cells that hold part of the solid.
    pub cells: usize,
    /// Windows carved (cells whose tile was removed).
    pub windows: usize,
    /// Cells left solid because their window lies (almost) wholly in a `keep` region.
    pub kept: usize,
    /// Cells left solid because the rib leaves no tile, or the tile would be a cavity.
    pub solid: usize,
    /// Rib width (mm).
    pub rib: f64,
    /// Volume of the input (mm³).
    pub input_volume: f64,
    /// Volume of the lattice (mm³).
    pub volume: f64,
    /// Loose bits of grout cut free by the windows and dropped.
    pub dropped_bits: usize,
    /// Their volume (mm³).
    pub dropped_volume: f64,
    /// The seeds used (after snapping and relaxation).
    pub seeds: Vec<[f64; 3]>,
}

/// No window: [`Hollowed::wall`] of a face of the original surface.
pub const NO_WINDOW: u32 = u32::MAX;

/// The lattice and what it is made of.
#[derive(Clone, Debug)]
pub struct Hollowed {
    /// The closed lattice.
    pub mesh: Mesh,
    /// Per face: the cell whose window it walls, or [`NO_WINDOW`] (original surface).
    pub wall: Vec<u32>,
    /// Per face: the Voronoi cell it lies in (its rib region).
    pub region: Vec<u32>,
    /// Counts and volumes.
    pub report: HollowReport,
}

/// A window trimmed by a `keep` margin to less than this share of its volume stays solid.
pub const MIN_TRIMMED: f64 = 0.2;

/// The faces one cell contributes: positions of the three corners, window, region.
type CellFaces = Vec<([[f64; 3]; 3], u32)>;

enum CellKind {
    Window,
    Kept,
    Solid,
}

/// Carves `mesh` (closed, as the cut needs) by `spec` (see the module docs).
///
/// # Errors
/// [`HollowError`]: no thin wall, a rib too wide for the cells, every window kept, a failed
/// Voronoi or plane cut, or a lattice that cannot be closed (reported, never returned open).
pub fn hollow(mesh: &Mesh, spec: &HollowSpec) -> Result<Hollowed, HollowError> {
    let area = mesh.area();
    let volume = mesh.volume();
    let count = spec
        .voronoi
        .seeds
        .as_ref()
        .map_or(spec.voronoi.count as usize, |s| s.len())
        .max(1);
    let cell = (area / 2.0 / count as f64).sqrt();
    let thickness = if area > 0.0 { 2.0 * volume / area } else { 0.0 };
    if thickness > cell {
        return Err(HollowError::NoWall { thickness, cell });
    }
    if spec.rib >= cell {
        return Err(HollowError::RibTooWide {
            rib: spec.rib,
            cell,
        });
    }
    let mut vs = spec.voronoi.clone();
    if vs.seeds.is_none() {
        vs.seeds = Some(place_seeds(mesh, spec).map_err(|m| HollowError::Spec {
            text: vs.describe(),
            message: m,
        })?);
    }
    let diag = super::resolve(&vs, mesh, 0)?;
    let (vc, _retries) =
        super::cut_retrying(mesh, None, &[], &diag, 0).map_err(|e| CutError::Voronoi {
            set: 0,
            message: e.0,
        })?;
    let mut faces_of: Vec<Vec<(usize, u32)>> = vec![Vec::new(); diag.len()];
    for (fi, ((i, j), _)) in diag.faces.iter().enumerate() {
        faces_of[*i as usize].push((fi, *j));
        faces_of[*j as usize].push((fi, *i));
    }
    let cells = vc.works.len();
    let outs: Vec<Result<(CellKind, CellFaces), HollowError>> = vc
        .works
        .into_par_iter()
        .map(|w| carve(w, &diag, &faces_of, spec))
        .collect();
    let mut all: Vec<([[f64; 3]; 3], u32, u32)> = Vec::new();
    let (mut windows, mut kept, mut solid) = (0, 0, 0);
    for (k, o) in outs.into_iter().enumerate() {
        let (kind, faces) = o?;
        match kind {
            CellKind::Window => windows += 1,
            CellKind::Kept => kept += 1,
            CellKind::Solid => solid += 1,
        }
        let _ = k;
        all.extend(faces.into_iter().map(|(f, w)| (f, w, NO_WINDOW)));
    }
    if windows == 0 {
        return Err(if kept > 0 {
            HollowError::AllKept { cells: kept }
        } else {
            HollowError::RibTooWide {
                rib: spec.rib,
                cell,
            }
        });
    }
    let tol = 1e-9 * mesh.bbox().diagonal().max(1e-9);
    let (mut lattice, mut wall) = close_seams(&all, tol)?;
    let mut region = vec![0u32; lattice.triangles.len()];
    // regions: the cell of each face's centroid, by nearest seed
    let grid = super::clip::SeedGrid::over(&diag.seeds);
    for (t, r) in region.iter_mut().enumerate() {
        let [a, b, c] = lattice.corners(t);
        let m = [
            (a[0] + b[0] + c[0]) / 3.0,
            (a[1] + b[1] + c[1]) / 3.0,
            (a[2] + b[2] + c[2]) / 3.0,
        ];
        *r = grid.nearest(&diag.seeds, m, None).map_or(0, |x| x.0);
    }
    let (dropped_bits, dropped_volume) = keep_one_solid(&mut lattice, &mut wall, &mut region);
    let check = tessera_mesh::WrittenCheck::of(&lattice);
    if !check.closed {
        return Err(HollowError::NotWritable {
            bad_edges: check.bad_edges,
        });
    }
    let report = HollowReport {
        cells,
        windows,
        kept,
        solid,
        rib: spec.rib,
        input_volume: volume,
        volume: lattice.volume(),
        dropped_bits,
        dropped_volume,
        seeds: diag.seeds.clone(),
    };
    Ok(Hollowed {
        mesh: lattice,
        wall,
        region,
        report,
    })
}

/// The seeds for `spec` on `mesh` (see the module docs, step 1).
fn place_seeds(mesh: &Mesh, spec: &HollowSpec) -> Result<Vec<[f64; 3]>, String> {
    let want = spec.voronoi.count as usize;
    let mut rng = seeds::Rng::new(spec.voronoi.seed);
    let centre = mesh.bbox().center();
    let diag = mesh.bbox().diagonal().max(1e-9);
    let normals: Vec<[f64; 3]> = (0..mesh.triangles.len())
        .map(|t| {
            let [a, b, c] = mesh.corners(t);
            tessera_mesh::vec3::normalize(tessera_mesh::vec3::cross(
                tessera_mesh::vec3::sub(b, a),
                tessera_mesh::vec3::sub(c, a),
            ))
            .unwrap_or([0.0; 3])
        })
        .collect();
    let mut out = Vec::with_capacity(want);
    for _ in 0..32 {
        let need = want - out.len();
        let batch = 2 * need + 16;
        let cand = seeds::surface_samples(mesh, &mut rng, batch);
        if cand.is_empty() {
            return Err("the surface has no area to place seeds on".into());
        }
        let keep: Vec<bool> = cand
            .par_iter()
            .map(|&(t, p)| {
                spec.place == HollowPlace::Surface || escapes(mesh, t, p, normals[t], diag)
            })
            .collect();
        for ((_, p), k) in cand.into_iter().zip(keep) {
            let dens = match &spec.voronoi.density {
                None => true,
                Some(d) => rng.next_f64() < seeds::density_weight(d, centre, p),
            };
            if k && dens && out.len() < want {
                out.push(p);
            }
        }
        if out.len() >= want {
            return Ok(out);
        }
    }
    Err(format!(
        "only {} of {want} seeds could be placed where the surface faces outside (is the \
         density's falloff far too small? place=surface places them anywhere)",
        out.len()
    ))
}

/// Does the ray from `p` (on triangle `t`) along `n` leave the solid without meeting it?
fn escapes(mesh: &Mesh, t: usize, p: [f64; 3], n: [f64; 3], diag: f64) -> bool {
    let eps = 1e-9 * diag;
    for u in 0..mesh.triangles.len() {
        if u == t {
            continue;
        }
        let [a, b, c] = mesh.corners(u);
        // Möller–Trumbore
        let e1 = [b[0] - a[0], b[1] - a[1], b[2] - a[2]];
        let e2 = [c[0] - a[0], c[1] - a[1], c[2] - a[2]];
        let h = tessera_mesh::vec3::cross(n, e2);
        let det = tessera_mesh::vec3::dot(e1, h);
        if det.abs() < 1e-300 {
            continue;
        }
        let s = [p[0] - a[0], p[1] - a[1], p[2] - a[2]];
        let uu = tessera_mesh::vec3::dot(s, h) / det;
        if !(0.0..=1.0).contains(&uu) {
            continue;
        }
        let q = tessera_mesh::vec3::cross(s, e1);
        let vv = tessera_mesh::vec3::dot(n, q) / det;
        if vv < 0.0 || uu + vv > 1.0 {
            continue;
        }
        if tessera_mesh::vec3::dot(e2, q) / det > eps {
            return false;
        }
    }
    true
}

/// Step 3–5 of the module docs on one cell's piece.
fn carve(
    w: Work,
    diag: &super::Diagram,
    faces_of: &[Vec<(usize, u32)>],
    spec: &HollowSpec,
) -> Result<(CellKind, CellFaces), HollowError> {
    let k = *w.cells.last().unwrap_or(&0) as usize;
    let observer = crate::Unobserved;
    let watch = crate::observe::Watch::new(&observer);
    let mut rest = Some(w.clone());
    // (`w` stays whole for a cell left solid)
    let mut grout: Vec<Work> = Vec::new();
    for &(fi, m) in &faces_of[k] {
        let Some(piece) = rest.take() else { break };
        let (n, d) = diagram::bisector(diag.seeds[k], diag.seeds[m as usize]);
        let len = (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt();
        let plane = crate::Plane {
            normal: n.map(|x| x / len),
            offset: d / len - spec.rib / 2.0,
        };
        let fam = crate::PlaneFamily::single(plane);
        let ids = [fi as u32];
        let names = CapNames {
            set: 1,
            plane_ids: &ids,
            chord: crate::DEFAULT_CHORD_TOLERANCE,
            max_triangles: crate::DEFAULT_MAX_CURVED_TRIANGLES,
            watch: &watch,
        };
        let r = cut_family(&piece.mesh, Some(&piece.origins), &[], &fam, &names, false)?;
        let mut s = r.slabs.into_iter();
        rest = s.next().flatten();
        if let Some(g) = s.next().flatten() {
            grout.push(g);
        }
    }
    let surface = |o: crate::OriginCode| matches!(o.unpack(), FaceOrigin::Surface { .. });
    let faces_where = |w: &Work, f: &dyn Fn(crate::OriginCode) -> bool, flip: bool| {
        let mut out = Vec::new();
        for (t, tri) in w.mesh.triangles.iter().enumerate() {
            if f(w.origins[t]) {
                let c = tri.map(|v| w.mesh.positions[v as usize]);
                out.push(if flip { [c[0], c[2], c[1]] } else { c });
            }
        }
        out
    };
    let whole = |kind| {
        let f = faces_where(&w, &surface, false);
        Ok((kind, f.into_iter().map(|c| (c, NO_WINDOW)).collect()))
    };
    let Some(mut tile) = rest else {
        return whole(CellKind::Solid);
    };
    // trim the window at each keep margin it crosses (the margin's plane becomes its wall)
    let untrimmed = tile.mesh.volume();
    let mut trimmed = false;
    for kp in &spec.keep {
        if !tile.mesh.positions.iter().any(|p| kp.holds(*p)) {
            continue;
        }
        let mut normal = [0.0; 3];
        normal[kp.axis as usize] = if kp.below { -1.0 } else { 1.0 };
        let plane = crate::Plane {
            normal,
            offset: if kp.below { -kp.at } else { kp.at },
        };
        let fam = crate::PlaneFamily::single(plane);
        let ids = [diag.faces.len() as u32];
        let names = CapNames {
            set: 1,
            plane_ids: &ids,
            chord: crate::DEFAULT_CHORD_TOLERANCE,
            max_triangles: crate::DEFAULT_MAX_CURVED_TRIANGLES,
            watch: &watch,
        };
        let r = cut_family(&tile.mesh, Some(&tile.origins), &[], &fam, &names, false)?;
        let mut s = r.slabs.into_iter();
        let (keep_side, beyond) = (s.next().flatten(), s.next().flatten());
        grout.extend(beyond);
        match keep_side {
            Some(t) => tile = t,
            None => return whole(CellKind::Kept),
        }
        trimmed = true;
    }
    // a window trimmed to a sliver stays solid
    if trimmed && tile.mesh.volume() < MIN_TRIMMED * untrimmed {
        return whole(CellKind::Kept);
    }
    if !tile.origins.iter().any(|&o| surface(o)) {
        return whole(CellKind::Solid);
    }
    let offset_cap = |o: crate::OriginCode| matches!(o.unpack(), FaceOrigin::Cap { set: 1, .. });
    let mut out: CellFaces = Vec::new();
    for g in &grout {
        out.extend(
            faces_where(g, &surface, false)
                .into_iter()
                .map(|c| (c, NO_WINDOW)),
        );
    }
    out.extend(
        faces_where(&tile, &offset_cap, true)
            .into_iter()
            .map(|c| (c, k as u32)),
    );
    Ok((CellKind::Window, out))
}

fn key(p: [f64; 3]) -> [u64; 3] {
    p.map(|c| (c + 0.0).to_bits())
}

/// Welds the faces by exact position and closes the T-junctions (step 6 of the module docs).
fn close_seams(
    faces: &[([[f64; 3]; 3], u32, u32)],
    tol: f64,
) -> Result<(Mesh, Vec<u32>), HollowError> {
    let mut id: FxHashMap<[u64; 3], u32> = FxHashMap::default();
    let mut pos: Vec<[f64; 3]> = Vec::new();
    let mut tris: Vec<[u32; 3]> = Vec::with_capacity(faces.len());
    let mut wall: Vec<u32> = Vec::with_capacity(faces.len());
    for (f, w, _) in faces {
        let t = f.map(|p| {
            *id.entry(key(p)).or_insert_with(|| {
                pos.push(p);
                (pos.len() - 1) as u32
            })
        });
        if t[0] != t[1] && t[1] != t[2] && t[2] != t[0] {
            tris.push(t);
            wall.push(*w);
        }
    }
    drop(id);
    let mut alive = vec![true; tris.len()];
    // directed edge → triangle
    let mut owner: FxHashMap<(u32, u32), u32> = FxHashMap::default();
    for (t, tri) in tris.iter().enumerate() {
        for e in 0..3 {
            owner.insert((tri[e], tri[(e + 1) % 3]), t as u32);
        }
    }
    for _round in 0..16 {
        let mut open: Vec<(u32, u32)> = owner
            .keys()
            .filter(|(a, b)| !owner.contains_key(&(*b, *a)))
            .copied()
            .collect();
        if open.is_empty() {
            break;
        }
        open.sort_unstable();
        let mut verts: Vec<u32> = open.iter().flat_map(|&(a, b)| [a, b]).collect();
        verts.sort_unstable();
        verts.dedup();
        // a grid over the open vertices
        let mut lo = [f64::INFINITY; 3];
        let mut hi = [f64::NEG_INFINITY; 3];
        for &v in &verts {
            for k in 0..3 {
                lo[k] = lo[k].min(pos[v as usize][k]);
                hi[k] = hi[k].max(pos[v as usize][k]);
            }
        }
        let mean_len = open
            .iter()
            .map(|&(a, b)| {
                tessera_mesh::vec3::norm(tessera_mesh::vec3::sub(pos[a as usize], pos[b as usize]))
            })
            .sum::<f64>()
            / open.len() as f64;
        let h = mean_len.max(tol * 16.0);
        let cell =
            |p: [f64; 3]| -> [i64; 3] { [0, 1, 2].map(|k| ((p[k] - lo[k]) / h).floor() as i64) };
        let mut grid: FxHashMap<[i64; 3], Vec<u32>> = FxHashMap::default();
        for &v in &verts {
            grid.entry(cell(pos[v as usize])).or_default().push(v);
        }
        // (edge, its split points: parameter and vertex)
        type EdgeSplits = ((u32, u32), Vec<(f64, u32)>);
        let mut splits: Vec<EdgeSplits> = Vec::new();
        for &(a, b) in &open {
            let (pa, pb) = (pos[a as usize], pos[b as usize]);
            let d = tessera_mesh::vec3::sub(pb, pa);
            let l2 = tessera_mesh::vec3::dot(d, d);
            if l2 <= 0.0 {
                continue;
            }
            let l = l2.sqrt();
            let c0 = cell([
                pa[0].min(pb[0]) - tol,
                pa[1].min(pb[1]) - tol,
                pa[2].min(pb[2]) - tol,
            ]);
            let c1 = cell([
                pa[0].max(pb[0]) + tol,
                pa[1].max(pb[1]) + tol,
                pa[2].max(pb[2]) + tol,
            ]);
            let mut on: Vec<(f64, u32)> = Vec::new();
            for x in c0[0]..=c1[0] {
                for y in c0[1]..=c1[1] {
                    for z in c0[2]..=c1[2] {
                        let Some(vs) = grid.get(&[x, y, z]) else {
                            continue;
                        };
                        for &v in vs {
                            if v == a || v == b {
                                continue;
                            }
                            let pv = pos[v as usize];
                            let t =
                                tessera_mesh::vec3::dot(tessera_mesh::vec3::sub(pv, pa), d) / l2;
                            if t * l <= tol || (1.0 - t) * l <= tol {
                                continue;
                            }
                            let q = [pa[0] + t * d[0], pa[1] + t * d[1], pa[2] + t * d[2]];
                            if tessera_mesh::vec3::norm(tessera_mesh::vec3::sub(q, pv)) <= tol {
                                on.push((t, v));
                            }
                        }
                    }
                }
            }
            if !on.is_empty() {
                on.sort_by(|x, y| x.0.total_cmp(&y.0));
                on.dedup_by_key(|x| x.1);
                splits.push(((a, b), on));
            }
        }
        if splits.is_empty() {
            break;
        }
        for ((a, b), on) in splits {
            let Some(&t) = owner.get(&(a, b)) else {
                continue;
            };
            let tri = tris[t as usize];
            let r = (0..3).find(|&e| tri[e] == a && tri[(e + 1) % 3] == b);
            let Some(r) = r else { continue };
            let c = tri[(r + 2) % 3];
            for e in 0..3 {
                owner.remove(&(tri[e], tri[(e + 1) % 3]));
            }
            alive[t as usize] = false;
            let w = wall[t as usize];
            let mut chain = vec![a];
            chain.extend(on.iter().map(|x| x.1));
            chain.push(b);
            for s in chain.windows(2) {
                let nt = [s[0], s[1], c];
                let id = tris.len() as u32;
                tris.push(nt);
                wall.push(w);
                alive.push(true);
                for e in 0..3 {
                    owner.insert((nt[e], nt[(e + 1) % 3]), id);
                }
            }
        }
    }
    let open: Vec<(u32, u32)> = owner
        .keys()
        .filter(|(a, b)| !owner.contains_key(&(*b, *a)))
        .copied()
        .collect();
    let used: usize = alive.iter().filter(|a| **a).count() * 3;
    if !open.is_empty() || used != owner.len() {
        let at = open.iter().min().map_or([0.0; 3], |e| pos[e.0 as usize]);
        return Err(HollowError::NotClosed {
            open: open.len().max(used.abs_diff(owner.len())),
            at,
        });
    }
    let mut out_t = Vec::with_capacity(used / 3);
    let mut out_w = Vec::with_capacity(used / 3);
    for (t, tri) in tris.into_iter().enumerate() {
        if alive[t] {
            out_t.push(tri);
            out_w.push(wall[t]);
        }
    }
    let mut mesh = Mesh {
        positions: pos,
        triangles: out_t,
        face_tags: None,
    };
    compact_unused(&mut mesh);
    Ok((mesh, out_w))
}

fn compact_unused(mesh: &mut Mesh) {
    let mut map = vec![u32::MAX; mesh.positions.len()];
    let mut pos = Vec::new();
    for t in &mut mesh.triangles {
        for v in t.iter_mut() {
            if map[*v as usize] == u32::MAX {
                map[*v as usize] = pos.len() as u32;
                pos.push(mesh.positions[*v as usize]);
            }
            *v = map[*v as usize];
        }
    }
    mesh.positions = pos;
}

/// Keeps the largest component of positive volume and every cavity (negative volume);
/// returns the dropped bits' count and volume.
fn keep_one_solid(mesh: &mut Mesh, wall: &mut Vec<u32>, region: &mut Vec<u32>) -> (usize, f64) {
    let comps = tessera_mesh::components::face_components(mesh);
    if comps.len() <= 1 {
        return (0, 0.0);
    }
    let vol: Vec<f64> = comps
        .iter()
        .map(|c| {
            let t: Vec<[u32; 3]> = c.iter().map(|&t| mesh.triangles[t as usize]).collect();
            tessera_mesh::mesh::volume_of(&mesh.positions, &t)
        })
        .collect();
    let main = (0..comps.len())
        .max_by(|&a, &b| vol[a].total_cmp(&vol[b]))
        .unwrap_or(0);
    let mut keep = vec![false; mesh.triangles.len()];
    let (mut bits, mut dropped) = (0usize, 0.0);
    for (c, tris) in comps.iter().enumerate() {
        if c == main || vol[c] < 0.0 {
            for &t in tris {
                keep[t as usize] = true;
            }
        } else {
            bits += 1;
            dropped += vol[c];
        }
    }
    let mut it = keep.iter();
    mesh.triangles.retain(|_| *it.next().unwrap_or(&true));
    let mut it = keep.iter();
    wall.retain(|_| *it.next().unwrap_or(&true));
    let mut it = keep.iter();
    region.retain(|_| *it.next().unwrap_or(&true));
    compact_unused(mesh);
    (bits, dropped)
}

/// Faces of the lattice on the walls of each window: `(cell, triangles)`.
pub fn window_walls(h: &Hollowed) -> Vec<(u32, Vec<[[f64; 3]; 3]>)> {
    let mut by: FxHashMap<u32, Vec<[[f64; 3]; 3]>> = FxHashMap::default();
    for (t, &w) in h.wall.iter().enumerate() {
        if w != NO_WINDOW {
            by.entry(w).or_default().push(h.mesh.corners(t));
        }
    }
    let mut v: Vec<_> = by.into_iter().collect();
    v.sort_by_key(|x| x.0);
    v
}
