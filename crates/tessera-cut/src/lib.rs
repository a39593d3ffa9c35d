//! # tessera-cut
//!
//! Cuts a closed mesh with planes and curved surfaces (cylinders, spheres, sine waves) into
//! closed pieces whose cut faces (caps) are constrained Delaunay triangulations of the
//! cross-section loops — the *segment* step of Tessera's
//! pipeline (**load → repair → segment → paint → arrange → export**).
//!
//! ## Catalogue
//! - [`spec`]: cutting sets ([`CutSet`]: one plane, parallel families by offsets / count /
//!   spacing, radial wedges, grids, fit-to-bed), their CLI/recipe spellings
//!   ([`CutSet::parse`]) and resolution against a mesh ([`CutSet::resolve`]).
//! - [`surface`]: the [`Surface`] / [`Family`] plug-in interface (exact side, crossing point,
//!   2D chart for caps, side of in-surface faces) and its planar implementation
//!   ([`Plane`], [`PlaneFamily`]).
//! - [`curved`]: cylinders, spheres and waves with their charts (log-polar, stereographic,
//!   base plane), lattices and concentric / parallel families ([`curved::CurvedFamily`]).
//! - [`subdivide`]: refinement of the model near a curved surface to the chord tolerance.
//! - [`predicates`]: the workspace's exact predicates kernel ([`tessera_predicates`],
//!   re-exported): the sign of `n·p − d`, of the sphere and cylinder side functions, 2D and 3D
//!   orientation; the only place a sign decides topology (waves evaluate their side once per
//!   vertex in f64, see [`curved`]).
//! - [`engine`]: the one-pass cut of a mesh by a whole family.
//! - [`voronoi`]: 3D Voronoi sets (seeds inside, on the surface, by density, from a file;
//!   Lloyd relaxation; grout), cut in one pass by nearest seed, with planar caps on the
//!   Voronoi faces shared by both cells.
//! - [`cap`]: loops from boundary half-edges, triangulated by
//!   [`tessera_triangulate::triangulate_loops`] on exactly the cut vertices.
//! - [`origin`]: per-face provenance ([`FaceOrigin`], packed as [`OriginCode`]).
//! - [`check`]: the fast closed/manifold input check.
//!
//! ## Conventions
//! - A plane `n·p = d` has a **negative side** `n·p < d` and a **positive side** `n·p > d`.
//!   Cells of a family are numbered from the most negative: cell `j` lies between plane
//!   `j − 1` and plane `j` (offsets increasing).
//! - A vertex exactly on a plane is **shared** by both sides (it is itself the cut vertex).
//!   A triangle goes to the negative side when all its corners off the plane are negative,
//!   to the positive side when they are all positive, and is split only when it has strictly
//!   negative and strictly positive corners. A triangle lying IN the plane goes to the side
//!   its material is on (opposite to its normal). So a cube cut exactly at its top face is not
//!   cut (the set *misses*), and a stepped part cut at the step keeps the step face and caps
//!   only the real cross-section.
//! - Curved surfaces: the negative side is inside a cylinder or sphere, below a wave (along
//!   its axis); concentric families number their cells from the innermost. A triangle with all
//!   three corners on a cylinder or sphere lies inside it (convex), so it goes to the inside.
//!   Curved cuts follow [`CutOptions::chord_tolerance`]: every cap vertex lies on the surface,
//!   every cap triangle (centroid and edge midpoints) within the tolerance; the model is
//!   bisected near the surface so the cut boundary is within it too.
//! - Several sets combine: a later set cuts every cell of the earlier ones.
//! - Radial sets: the plane at the start angle splits space into two half-spaces; each half is
//!   then cut by the planes of the wedge boundaries inside it, one at a time. For an odd wedge
//!   count no plane through the axis is made of wedge boundaries only: the start plane also
//!   halves the wedge opposite the start, whose two halves are joined again by removing that
//!   plane's cap faces between them and welding the bit-identical vertices. Near the axis the
//!   halves' caps were split by different wedge planes, at crossing points that differ by
//!   rounding; the slits this leaves are closed by identifying their two sides vertex for
//!   vertex (so no near-duplicate vertices reach an `f32` file), or, where the sides do not
//!   match, with a seam of rounding-area triangles (cap faces of the start plane). A joined
//!   wedge that is not closed is refused. The start plane's [`CapInfo`] then describes only
//!   what is left of its cap (the half at the start angle). For any count, wedge `k` lies
//!   between the angles `θ0 + 360°·k/n` and `θ0 + 360°·(k + 1)/n`, counter-clockwise seen
//!   from the axis' tip.
//! - Pieces are the connected components (through shared vertices) of each final cell, with
//!   caps. They are ordered by cell (lexicographic over sets), then by bounding-box minimum
//!   (x, then y, then z), then bounding-box maximum.
//!
//! ## Robustness decisions
//! - Topology comes only from exact signs ([`predicates`]); positions of cut vertices are
//!   computed afterwards and never feed back into a decision of the same family.
//! - Rounding can still make symbolically distinct points coincide. Two rules keep the output
//!   free of duplicate and near-duplicate coordinates, and they are the one place a distance
//!   enters: a vertex that an edge's computed crossing point lands within
//!   [`engine::SNAP`] (1e-12) × the model's bounding-box diagonal of is *promoted* onto the
//!   surface (treated as on it, so the cut reuses the vertex instead of making a second one a
//!   rounding error away; the threshold is far below any printer's resolution and far above
//!   the rounding of a crossing computed near a vertex), and cut vertices of one surface with
//!   identical chart coordinates are one vertex (a zero-length edge collapse; the degenerate
//!   sliver faces vanish). After promotion every side decision is again an exact sign.
//! - Degenerate input is refused, never silently mis-capped: crossing loops (self-intersecting
//!   input), a vertex lying on another loop's edge, or a plane running along an edge where the
//!   solid touches itself (the inner corner of an L or U cut diagonally through the corner)
//!   give [`CutError::Cap`] naming the place. Zero-area cross-sections (from zero-area input
//!   triangles) are closed with zero-area triangles; pieces made only of zero-area triangles
//!   are dropped with a warning.
//! - Folds: a folded input sliver (an inverted, nearly collinear triangle, e.g. from float32
//!   rounding of a flat face, as on 3DBenchy's bottom) crossed by a plane makes the
//!   cross-section double back on itself, `a → b → c` exactly collinear and turning at `b`.
//!   When `b` is the cut vertex of exactly one crossed edge, the fold is closed with the
//!   zero-area cap triangle `(a, c, b)` ([`cap::triangulate_cap_folds`]). A fold on a face
//!   that is not axis-aligned rounds to points off the line, and loop edges `a → b` and
//!   `c → d` cross instead; the foldable one of `b`, `c` is cut off the same way (a cap
//!   triangle of the fold's own size). A vertex on a loop edge or a crossing anywhere else
//!   (self-contact, self-intersecting input) is still refused.
//! - Pieces are connected through shared vertices, except that a vertex on a cut with more
//!   than one fan is split first: parts touching only at a cut vertex are separate pieces.
//!   A component with negative volume (a cavity, e.g. left by a sphere inside the model)
//!   belongs to the smallest piece around it.
//! - Closed as written: every piece is checked as an `f32` file will hold it
//!   ([`tessera_mesh::WrittenCheck`]: rounded, welded by position). Sheets that touch along an
//!   edge or at a vertex there (an input touching itself with separate vertex copies, or cut
//!   vertices rounding together) become separate pieces ([`written`]); a piece that still is
//!   not closed — one connected sheet touching itself along an edge — fails the cut with
//!   [`CutError::PieceNotClosed`] naming its cell, box and edge, and is never returned (unless
//!   `allow_open`). Cap loops touching through separate vertex copies at one position are
//!   triangulated as touching at one vertex and get their copies back
//!   ([`cap::alias_loop_copies`]).
//!
//! ## Complexity
//! O(n) for n triangles per family (parallel classification and assembly), plus
//! O(s log s) for the s triangles crossing planes and the cap triangulations; a family of
//! parallel planes costs one pass, not one pass per plane. Set `TESSERA_CUT_PROFILE=1` to
//! print phase times to stderr.
//!
//! ```
//! use tessera_cut::{cut, CutOptions, CutSet};
//! let cube = tessera_mesh::demo::cube(20.0);
//! let sets = [CutSet::parse("slabs", "z:4").unwrap()];
//! let r = cut(&cube, &sets, &CutOptions::default()).unwrap();
//! assert_eq!(r.pieces.len(), 4);
//! let total: f64 = r.pieces.iter().map(|p| p.mesh.volume()).sum();
//! assert!((total - 8000.0).abs() < 1e-9);
//! assert!(r.pieces.iter().all(|p| tessera_mesh::topology::check_closed(&p.mesh).is_ok()));
//! assert_eq!(r.pieces[0].neighbors, vec![1]);
//! ```

pub mod cap;
pub mod check;
pub mod curved;
pub mod engine;
mod error;
mod merge;
pub mod observe;
pub mod origin;
pub use tessera_predicates as predicates;
pub mod spec;
pub mod subdivide;
pub mod surface;
pub mod voronoi;
pub mod written;

pub use error::{fmt_cell, fmt_edges, CutError};
pub use observe::{CutObserver, Unobserved};
pub use origin::{FaceOrigin, OriginCode};
pub use spec::{CutSet, Offsets, ResolvedFamily};
pub use surface::{Family, Plane, PlaneFamily, Side, Surface};

use engine::{compact, cut_family, CapNames, Work};
use rayon::prelude::*;
use serde::Serialize;
use tessera_mesh::Mesh;

/// Default [`CutOptions::chord_tolerance`] (mm).
pub const DEFAULT_CHORD_TOLERANCE: f64 = 0.05;

/// Options of [`cut`].
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct CutOptions {
    /// Cut an open or non-manifold mesh anyway: loops that do not close are reported (not
    /// capped) and the pieces may be open.
    pub allow_open: bool,
    /// A set (or a plane of it) that meets no cross-section is a warning instead of an error.
    pub allow_miss: bool,
    /// Check that the input is closed and manifold first (O(n); on by default).
    pub check_input: bool,
    /// Largest deviation (mm) of curved cuts from their true surface: the model is refined
    /// near curved surfaces and their caps get Steiner points until both are within it
    /// (default 0.05 mm). Planar cuts are exact and ignore it.
    pub chord_tolerance: f64,
    /// The most triangles one curved surface's cut of one cell may take (the model refined
    /// near the surface, and each cap): beyond it the cut is refused with
    /// [`CutError::RefinementLimit`] naming the estimate (default
    /// [`DEFAULT_MAX_CURVED_TRIANGLES`]).
    pub max_curved_triangles: usize,
}

/// Default [`CutOptions::max_curved_triangles`]: 4 million (about 200 MB of binary STL).
pub const DEFAULT_MAX_CURVED_TRIANGLES: usize = 4_000_000;

impl Default for CutOptions {
    fn default() -> Self {
        CutOptions {
            allow_open: false,
            allow_miss: false,
            check_input: true,
            chord_tolerance: DEFAULT_CHORD_TOLERANCE,
            max_curved_triangles: DEFAULT_MAX_CURVED_TRIANGLES,
        }
    }
}

/// One cap: the cross-section of one plane through one input cell.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct CapInfo {
    /// Cutting set index.
    pub set: usize,
    /// Plane index within the set.
    pub plane: u32,
    /// The cell indices (per family cut before) of the region this plane cut.
    pub cell: Vec<u32>,
    /// Unit normal of the cutting surface (toward its positive side) at the cap.
    pub normal: [f64; 3],
    /// Cap area (mm²), the sum of its triangles' areas.
    pub area: f64,
    /// Number of cap triangles (on each side).
    pub triangles: usize,
    /// The cross-section loops (positions), oriented as the boundary of the negative side's
    /// surface: seen from the positive side, they run clockwise around material.
    pub loops: Vec<Vec<[f64; 3]>>,
}

/// Something the user should know that did not stop the cut.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(rename_all = "snake_case", tag = "kind")]
pub enum CutWarning {
    /// Planes of a set met no cross-section (with `allow_miss`).
    Miss {
        /// Set index.
        set: usize,
        /// Which planes.
        message: String,
    },
    /// The input is open or non-manifold (with `allow_open`).
    OpenInput {
        /// The defects.
        message: String,
    },
    /// Cross-section chains that do not close and were not capped (with `allow_open`).
    OpenLoops {
        /// Set index.
        set: usize,
        /// Plane index.
        plane: u32,
        /// Number of open chains.
        chains: usize,
        /// Where the first starts.
        at: [f64; 3],
    },
    /// Pieces made only of zero-area triangles (from zero-area input slivers) were dropped.
    DroppedFlat {
        /// How many.
        count: usize,
    },
    /// A fit-to-bed set needed no cut along any axis.
    NoCutNeeded {
        /// Set index.
        set: usize,
    },
    /// A Voronoi set's grout (`gap=`) took this much of the solid away (mm³).
    Grout {
        /// Set index.
        set: usize,
        /// Volume removed (mm³).
        volume: f64,
    },
    /// A Voronoi set's seeds were in special position for this cell and were moved slightly.
    SeedsMoved {
        /// Set index.
        set: usize,
        /// Largest move per coordinate (mm).
        by: f64,
    },
}

impl std::fmt::Display for CutWarning {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            // Numbered from 1, as the user counts sets and planes.
            CutWarning::Miss { set, message } => {
                write!(f, "cutting set {}: {message}", set + 1)
            }
            CutWarning::OpenInput { message } => write!(f, "open input: {message}"),
            CutWarning::OpenLoops {
                set,
                plane,
                chains,
                at,
            } => write!(
                f,
                "cutting set {}, plane {}: {chains} open cross-section chain(s) left uncapped, \
                 first at {}",
                set + 1,
                plane + 1,
                tessera_mesh::fmt_point(*at)
            ),
            CutWarning::DroppedFlat { count } => {
                write!(
                    f,
                    "{count} piece(s) of zero-area triangles only were dropped"
                )
            }
            CutWarning::NoCutNeeded { set } => {
                write!(
                    f,
                    "cutting set {}: the model already fits, no cut needed",
                    set + 1
                )
            }
            CutWarning::Grout { set, volume } => write!(
                f,
                "cutting set {set}: the grout between the Voronoi cells removed {volume:.3} mm³"
            ),
            CutWarning::SeedsMoved { set, by } => write!(
                f,
                "cutting set {set}: Voronoi seeds in special position were moved by up to \
                 {by:.2e} mm"
            ),
        }
    }
}

/// One output piece: a closed mesh with provenance.
#[derive(Clone, Debug, PartialEq)]
pub struct Piece {
    /// The piece's mesh (closed, consistently oriented, positive volume for closed input).
    /// Face tags are carried from the input when it has them (caps get [`engine::CAP_TAG`]).
    pub mesh: Mesh,
    /// Per face provenance ([`Piece::origin`] decodes it).
    pub origins: Vec<OriginCode>,
    /// Cell index per cutting set (slab, wedge or combined grid cell).
    pub cell: Vec<u32>,
    /// Indices (into [`CutResult::pieces`]) of the pieces sharing a cap with this one.
    pub neighbors: Vec<u32>,
}

impl Piece {
    /// Provenance of face `f`.
    pub fn origin(&self, f: usize) -> FaceOrigin {
        self.origins[f].unpack()
    }

    /// Number of cap faces.
    pub fn cap_faces(&self) -> usize {
        self.origins.iter().filter(|o| o.is_cap()).count()
    }
}

/// Everything a cut produces.
#[derive(Clone, Debug, PartialEq)]
pub struct CutResult {
    /// The pieces in their stable order.
    pub pieces: Vec<Piece>,
    /// Every cap made (one per plane per cut cell).
    pub caps: Vec<CapInfo>,
    /// Warnings (misses and open loops when allowed).
    pub warnings: Vec<CutWarning>,
}

/// The outcome of one step on one cell: new cells, caps, warnings.
type StepOut = (Vec<Work>, Vec<CapInfo>, Vec<CutWarning>);
/// A cell as input to a step: mesh, provenance (`None` = identity), cell indices.
type CellRef<'a> = (&'a Mesh, Option<&'a [OriginCode]>, Vec<u32>);
/// Faces, provenance and tags of one component.
type Component = (Vec<[u32; 3]>, Vec<OriginCode>, Option<Vec<u32>>);

struct Step<'a> {
    set: usize,
    family: &'a ResolvedFamily,
    plane_base: u32,
}

/// Cuts `mesh` by the cutting sets in order (a later set cuts the pieces of the earlier ones).
///
/// Errors: invalid mesh; open or non-manifold input (unless `allow_open`); a set that cannot
/// be resolved; a plane that meets no cross-section (unless `allow_miss`); a cap whose loops
/// cannot be triangulated (crossing loops from self-intersecting input).
pub fn cut(mesh: &Mesh, sets: &[CutSet], opts: &CutOptions) -> Result<CutResult, CutError> {
    cut_observed(mesh, sets, opts, &Unobserved)
}

/// [`cut`], telling `observer` how far it is (surface cuts done per family) and stopping
/// with [`CutError::Cancelled`] soon after [`CutObserver::cancelled`] turns true (see
/// [`observe`]).
pub fn cut_observed(
    mesh: &Mesh,
    sets: &[CutSet],
    opts: &CutOptions,
    observer: &dyn CutObserver,
) -> Result<CutResult, CutError> {
    let watch = observe::Watch::new(observer);
    watch.check()?;
    mesh.validate()
        .map_err(|e| CutError::InvalidMesh(e.to_string()))?;
    if mesh.triangles.is_empty() {
        return Err(CutError::InvalidMesh("the mesh has no triangles".into()));
    }
    if mesh.positions.len() >= 1 << 31 {
        return Err(CutError::TooLarge(format!(
            "{} vertices (the cut handles fewer than 2^31)",
            mesh.positions.len()
        )));
    }
    if mesh.triangles.len() >= origin::MAX_FACES {
        return Err(CutError::TooLarge(format!(
            "{} triangles (the cut handles fewer than 2^31)",
            mesh.triangles.len()
        )));
    }
    if sets.len() > origin::MAX_SETS {
        return Err(CutError::TooLarge(format!("{} cutting sets", sets.len())));
    }
    if !(opts.chord_tolerance.is_finite() && opts.chord_tolerance > 0.0) {
        return Err(CutError::BadOption(format!(
            "the chord tolerance must be a positive number of mm, got {}",
            opts.chord_tolerance
        )));
    }
    // The closed/manifold input check runs beside the cut (it is mostly sequential, the cut
    // parallel); a defect found by the check wins over whatever the cut made of the input.
    let (defects, result) = if opts.check_input {
        let (d, r) = rayon::join(
            || {
                let mut prof = engine::Prof::new();
                let d = check::input_defects(mesh);
                prof.lap("input check (beside the cut)");
                Some(d)
            },
            || cut_unchecked(mesh, sets, opts, &watch),
        );
        (d, r)
    } else {
        (None, cut_unchecked(mesh, sets, opts, &watch))
    };
    let mut open_warning = None;
    if let Some(d) = defects.filter(|d| !d.is_clean()) {
        // Two examples are enough to find the place; more make the message unreadable.
        let examples: Vec<[[f64; 3]; 2]> = d.examples.iter().take(2).copied().collect();
        let hint = "repair may help: weld near-coincident vertices with a tolerance (e.g. \
                    1e-6 of the bounding box), fill holes, remove degenerate and duplicate \
                    triangles; or cut anyway with allow_open, leaving holes"
            .to_string();
        if !opts.allow_open {
            return Err(CutError::NotClosed {
                boundary_edges: d.boundary_edges,
                nonmanifold_edges: d.nonmanifold_edges,
                degenerate_triangles: d.degenerate_triangles,
                examples: examples.clone(),
                hint,
            });
        }
        open_warning = Some(CutWarning::OpenInput {
            message: format!(
                "{} boundary edge(s), {} non-manifold edge(s), {} degenerate triangle(s){}",
                d.boundary_edges,
                d.nonmanifold_edges,
                d.degenerate_triangles,
                error::fmt_edges(&examples)
            ),
        });
    }
    let mut r = result?;
    if let Some(w) = open_warning {
        r.warnings.insert(0, w);
    }
    Ok(r)
}

/// Named limit: wave periods across the model (its bounding-box diagonal over the shortest
/// wavelength). Beyond it the surface alone needs millions of triangles.
pub const MAX_WAVE_PERIODS: f64 = 1000.0;
/// Named limit: a wavelength must be at least this many chord tolerances (below, a chord
/// cannot follow the wave at all).
pub const MIN_WAVELENGTH_CHORDS: f64 = 2.0;
/// Named limit: a radial set of N planes costs about N × (model triangles) / 4 triangle
/// visits (each plane cuts what is left of its half); refused beyond this many.
pub const MAX_RADIAL_WORK: f64 = 4e9;

/// Refuses sets whose cost would run away ([`CutError::SetLimit`]), before any cutting.
fn check_set_limits(mesh: &Mesh, sets: &[CutSet], opts: &CutOptions) -> Result<(), CutError> {
    let diag = mesh.bbox().diagonal();
    for (set, s) in sets.iter().enumerate() {
        match s {
            CutSet::Wave(w) => {
                let l = w
                    .wavelength2
                    .map_or(w.wavelength, |l2| l2.min(w.wavelength));
                if l < MIN_WAVELENGTH_CHORDS * opts.chord_tolerance {
                    return Err(CutError::SetLimit {
                        set,
                        what: "the wavelength in chord tolerances",
                        value: l / opts.chord_tolerance,
                        limit: MIN_WAVELENGTH_CHORDS,
                        hint: "use a longer wavelength or a smaller chord tolerance",
                    });
                }
                if diag / l > MAX_WAVE_PERIODS {
                    return Err(CutError::SetLimit {
                        set,
                        what: "the number of wave periods across the model",
                        value: diag / l,
                        limit: MAX_WAVE_PERIODS,
                        hint: "use a longer wavelength",
                    });
                }
            }
            CutSet::Radial { count, .. } => {
                let work = *count as f64 * mesh.triangles.len() as f64 / 4.0;
                if work > MAX_RADIAL_WORK {
                    return Err(CutError::SetLimit {
                        set,
                        what: "the radial cut's cost (planes × triangles / 4)",
                        value: work,
                        limit: MAX_RADIAL_WORK,
                        hint: "use fewer radial planes or a coarser model",
                    });
                }
            }
            _ => {}
        }
    }
    Ok(())
}

/// [`cut`] after validation, without the input check.
fn cut_unchecked(
    mesh: &Mesh,
    sets: &[CutSet],
    opts: &CutOptions,
    watch: &observe::Watch<'_>,
) -> Result<CutResult, CutError> {
    let mut warnings = Vec::new();
    let mut prof = engine::Prof::new();
    // Resolve every set against the input (extents are those of the whole model).
    let resolved: Vec<Vec<ResolvedFamily>> = sets
        .iter()
        .enumerate()
        .map(|(i, s)| s.resolve(mesh, i))
        .collect::<Result<_, _>>()?;
    check_set_limits(mesh, sets, opts)?;
    let mut steps = Vec::new();
    let mut planes_per_set: Vec<u32> = Vec::new();
    for (set, fams) in resolved.iter().enumerate() {
        let mut base = 0u32;
        for family in fams {
            let planes = match family {
                ResolvedFamily::Parallel(f) => f.len() as u32,
                ResolvedFamily::Radial(r) => r.count,
                ResolvedFamily::Curved(f) => f.len() as u32,
                ResolvedFamily::Voronoi(d) => d.faces.len() as u32,
            };
            if planes > 0 {
                steps.push(Step {
                    set,
                    family,
                    plane_base: base,
                });
            }
            base += planes;
        }
        if base as usize > origin::MAX_SURFACES_PER_SET {
            return Err(CutError::TooLarge(format!(
                "{base} surfaces in cutting set {} (at most {})",
                set + 1,
                origin::MAX_SURFACES_PER_SET
            )));
        }
        if base == 0 {
            if matches!(sets[set], CutSet::FitBed { .. }) {
                warnings.push(CutWarning::NoCutNeeded { set });
            } else {
                let message = "no plane of the set lies inside the model's extent".to_string();
                if !opts.allow_miss {
                    return Err(CutError::Miss { set, message });
                }
                warnings.push(CutWarning::Miss { set, message });
            }
        }
        planes_per_set.push(base);
    }

    let mut works: Option<Vec<Work>> = None;
    let mut caps: Vec<CapInfo> = Vec::new();
    let mut open = Vec::new();
    for step in &steps {
        let input: Vec<CellRef<'_>> = match &works {
            None => vec![(mesh, None, Vec::new())],
            Some(ws) => ws
                .iter()
                .map(|w| (&w.mesh, Some(w.origins.as_slice()), w.cells.clone()))
                .collect(),
        };
        watch.check()?;
        let surfaces = match step.family {
            ResolvedFamily::Parallel(f) => f.len() as u64,
            ResolvedFamily::Radial(r) => r.count as u64,
            ResolvedFamily::Curved(f) => f.len() as u64,
            // one Voronoi cut of a whole cell is one unit
            ResolvedFamily::Voronoi(_) => 1,
        };
        watch.begin(step.set, input.len() as u64 * surfaces);
        let outs: Vec<Result<StepOut, CutError>> = input
            .par_iter()
            .map(|(m, o, c)| cut_step(m, *o, c, step, opts, watch))
            .collect();
        let mut next = Vec::new();
        for r in outs {
            let (w, c, o) = r?;
            next.extend(w);
            caps.extend(c);
            open.extend(o);
        }
        works = Some(next);
    }
    // one grout figure per set (each cell reported its own)
    let mut grout: Vec<(usize, f64)> = Vec::new();
    for w in &open {
        if let CutWarning::Grout { set, volume } = w {
            match grout.iter_mut().find(|g| g.0 == *set) {
                Some(g) => g.1 += volume,
                None => grout.push((*set, *volume)),
            }
        }
    }
    open.retain(|w| !matches!(w, CutWarning::Grout { .. }));
    warnings.extend(open);
    warnings.extend(
        grout
            .into_iter()
            .map(|(set, volume)| CutWarning::Grout { set, volume }),
    );
    let works = match works {
        Some(w) => w,
        None => vec![Work {
            mesh: mesh.clone(),
            origins: (0..mesh.triangles.len() as u32)
                .map(|f| OriginCode::pack(FaceOrigin::Surface { source_face: f }))
                .collect(),
            cells: Vec::new(),
        }],
    };

    // Misses: planes without any cap.
    for (set, &np) in planes_per_set.iter().enumerate() {
        // Voronoi faces outside the solid are normal, not misses
        if np == 0 || matches!(sets[set], CutSet::Voronoi(_)) {
            continue;
        }
        let curved_set = matches!(
            sets[set],
            CutSet::Cylinder { .. } | CutSet::Sphere { .. } | CutSet::Wave(_)
        );
        let mut hit = vec![false; np as usize];
        for c in caps.iter().filter(|c| c.set == set) {
            if let Some(h) = hit.get_mut(c.plane as usize) {
                *h = true;
            }
        }
        // With allow_open, a plane that met only open chains did cut the model (its chains
        // are reported as OpenLoops warnings): not a miss.
        if opts.allow_open {
            for w in &warnings {
                if let CutWarning::OpenLoops { set: s, plane, .. } = w {
                    if let (true, Some(h)) = (*s == set, hit.get_mut(*plane as usize)) {
                        *h = true;
                    }
                }
            }
        }
        // A radial set's start plane also carries the wedge boundary opposite to it (even
        // counts; for odd counts that half of the plane is no boundary).
        if let CutSet::Radial { count, .. } = sets[set] {
            let h0 = hit[0];
            if let (0, Some(h)) = (count % 2, hit.get_mut(count as usize / 2)) {
                *h = *h || h0;
            }
        }
        // Numbered from 1, as the user counts them.
        let missing: Vec<String> = (0..np as usize)
            .filter(|&i| !hit[i])
            .map(|i| (i + 1).to_string())
            .collect();
        if !missing.is_empty() {
            let what = if curved_set { "surface" } else { "plane" };
            let message = if missing.len() == 1 {
                format!(
                    "{what} {} of {np} meets no cross-section (outside the model, tangent to \
                     it, or lying on a flat face)",
                    missing[0]
                )
            } else {
                format!(
                    "{what}s {} of {np} meet no cross-section (outside the model, tangent to \
                     it, or lying on a flat face)",
                    missing.join(", ")
                )
            };
            if !opts.allow_miss {
                return Err(CutError::Miss { set, message });
            }
            warnings.push(CutWarning::Miss { set, message });
        }
    }

    let step_cells: Vec<(usize, u32)> = steps
        .iter()
        .map(|st| {
            let cells = match st.family {
                ResolvedFamily::Parallel(f) => f.len() as u32 + 1,
                ResolvedFamily::Radial(r) => r.count,
                ResolvedFamily::Curved(f) => f.len() as u32 + 1,
                ResolvedFamily::Voronoi(d) => d.len() as u32,
            };
            (st.set, cells)
        })
        .collect();
    prof.lap("steps");
    watch.check()?;
    let mut pieces = finalize(works, &step_cells, sets.len(), opts.allow_open)?;
    prof.lap("finalize");
    // Pieces made only of zero-area triangles (cut off zero-area input slivers) are dropped.
    let before = pieces.len();
    let keep: Vec<bool> = pieces.par_iter().map(|p| !is_flat(&p.mesh)).collect();
    if keep.iter().any(|k| !k) {
        let mut old_to_new = vec![u32::MAX; before];
        let mut n = 0u32;
        for (i, &k) in keep.iter().enumerate() {
            if k {
                old_to_new[i] = n;
                n += 1;
            }
        }
        let mut it = keep.iter();
        pieces.retain(|_| *it.next().unwrap_or(&true));
        for p in &mut pieces {
            p.neighbors = p
                .neighbors
                .iter()
                .map(|&q| old_to_new[q as usize])
                .filter(|&q| q != u32::MAX)
                .collect();
        }
        warnings.push(CutWarning::DroppedFlat {
            count: before - pieces.len(),
        });
    }
    prof.lap("flat check");
    Ok(CutResult {
        pieces,
        caps,
        warnings,
    })
}

/// Applies one family step to one cell. Returns the new cells (with the family's cell index
/// appended), caps and open-loop warnings.
fn cut_step(
    mesh: &Mesh,
    origins: Option<&[OriginCode]>,
    cells: &[u32],
    step: &Step<'_>,
    opts: &CutOptions,
    watch: &observe::Watch<'_>,
) -> Result<StepOut, CutError> {
    let allow_open = opts.allow_open;
    let chord = opts.chord_tolerance;
    let set16 = step.set as u16;
    let warn = |open: Vec<(usize, [f64; 3], usize)>, ids: &[u32]| -> Vec<CutWarning> {
        open.into_iter()
            .map(|(k, at, chains)| CutWarning::OpenLoops {
                set: step.set,
                plane: ids[k],
                chains,
                at,
            })
            .collect()
    };
    match step.family {
        ResolvedFamily::Voronoi(d) => {
            let r = voronoi::cut_step(mesh, origins, cells, d, step.set, opts.allow_open, watch);
            watch.tick();
            r
        }
        ResolvedFamily::Parallel(f) => {
            let ids: Vec<u32> = (0..f.len() as u32).map(|i| i + step.plane_base).collect();
            let names = CapNames {
                set: set16,
                plane_ids: &ids,
                chord,
                max_triangles: opts.max_curved_triangles,
                watch,
            };
            let r = cut_family(mesh, origins, cells, f, &names, allow_open)?;
            let w = warn(r.open, &ids);
            Ok((r.slabs.into_iter().flatten().collect(), r.caps, w))
        }
        ResolvedFamily::Curved(f) => {
            let ids: Vec<u32> = (0..f.len() as u32).map(|i| i + step.plane_base).collect();
            let names = CapNames {
                set: set16,
                plane_ids: &ids,
                chord,
                max_triangles: opts.max_curved_triangles,
                watch,
            };
            let limit = mesh.triangles.len() + opts.max_curved_triangles;
            // Loops that cross in the cap's chart come from boundary chords whose sagitta
            // exceeds the loops' separation, and a cap that cannot be refined to the tolerance
            // from boundary chords too long for it: refine the model finer (sagitta / 9) and
            // retry.
            // A retry whose finer model would pass the refinement limit reports the failure
            // that asked for it (crossing loops usually mean self-intersecting input, which no
            // refinement fixes), not the limit.
            let mut max_edge = f.max_edge(chord);
            let mut attempt = 0;
            let mut retried_for: Option<CutError> = None;
            let r = loop {
                let refined = subdivide::refine_near(mesh, origins, f, max_edge, limit);
                if matches!(refined, Err(CutError::RefinementLimit { .. })) {
                    if let Some(first) = retried_for.take() {
                        return Err(first);
                    }
                }
                let refined = refined.map_err(|e| match e {
                    // named here: the family's first surface, this set, this tolerance
                    CutError::RefinementLimit { triangles, .. } => CutError::RefinementLimit {
                        set: step.set,
                        surface: step.plane_base,
                        part: "model near the surface",
                        triangles,
                        limit,
                        chord_tolerance: chord,
                    },
                    other => other,
                })?;
                let r = match &refined {
                    Some((m, o)) => cut_family(m, Some(o), cells, f, &names, allow_open),
                    None => cut_family(mesh, origins, cells, f, &names, allow_open),
                };
                match r {
                    Err(
                        e @ CutError::Cap {
                            kind:
                                cap::CapFailureKind::LoopsCross | cap::CapFailureKind::RefineFailed,
                            ..
                        },
                    ) if attempt < 2 => {
                        attempt += 1;
                        max_edge /= 3.0;
                        retried_for.get_or_insert(e);
                    }
                    other => break other?,
                }
            };
            let w = warn(r.open, &ids);
            Ok((r.slabs.into_iter().flatten().collect(), r.caps, w))
        }
        ResolvedFamily::Radial(fan) => {
            let n = fan.count;
            let mut caps = Vec::new();
            let mut warns = Vec::new();
            let mut out = Vec::new();
            let one = |m: &Mesh,
                       o: Option<&[OriginCode]>,
                       j: u32,
                       caps: &mut Vec<CapInfo>,
                       warns: &mut Vec<CutWarning>|
             -> Result<(Option<Work>, Option<Work>), CutError> {
                let fam = PlaneFamily::single(fan.plane(j));
                let ids = [j + step.plane_base];
                let names = CapNames {
                    set: set16,
                    plane_ids: &ids,
                    chord,
                    max_triangles: opts.max_curved_triangles,
                    watch,
                };
                let r = cut_family(m, o, cells, &fam, &names, allow_open)?;
                caps.extend(r.caps);
                warns.extend(warn(r.open, &ids));
                let mut it = r.slabs.into_iter();
                let neg = it.next().flatten();
                let pos = it.next().flatten();
                Ok((neg, pos))
            };
            let (b, a) = one(mesh, origins, 0, &mut caps, &mut warns)?;
            let wedge = |w: Work, k: u32, out: &mut Vec<Work>| {
                let mut w = w;
                w.cells = cells.to_vec();
                w.cells.push(k);
                out.push(w);
            };
            // half A: angles (θ0, θ0 + 180°): wedges 0 .. ⌈n/2⌉ − 1
            // half B: angles (θ0 + 180°, θ0 + 360°): wedges ⌊n/2⌋ .. n − 1
            // (for odd n, wedge ⌊n/2⌋ straddles θ0 + 180° and comes out of both halves)
            for (half, first, last) in [(a, 1, n.div_ceil(2)), (b, n / 2 + 1, n)] {
                let mut rem = half;
                for j in first..last {
                    let Some(r) = rem.take() else { break };
                    let (neg, pos) = one(&r.mesh, Some(&r.origins), j, &mut caps, &mut warns)?;
                    if let Some(nw) = neg {
                        wedge(nw, j - 1, &mut out);
                    }
                    rem = pos;
                }
                if let Some(r) = rem {
                    wedge(r, last - 1, &mut out);
                }
            }
            if n % 2 == 1 {
                join_odd_wedge(&mut out, &mut caps, step, allow_open)?;
            }
            Ok((out, caps, warns))
        }
    }
}

/// Odd radial counts: joins the two halves of the wedge opposite the start angle (the last
/// wedge of half A and the first of half B, see [`cut_step`]) across the start plane's cap,
/// and reduces that cap's [`CapInfo`] to what is left of it (the half-plane at the start
/// angle). With `allow_open` unset, a joined wedge that is not closed is refused.
fn join_odd_wedge(
    out: &mut Vec<Work>,
    caps: &mut Vec<CapInfo>,
    step: &Step<'_>,
    allow_open: bool,
) -> Result<(), CutError> {
    let ResolvedFamily::Radial(fan) = step.family else {
        return Ok(());
    };
    let m = fan.count / 2;
    let plane = step.plane_base;
    let code = |side| {
        OriginCode::pack(FaceOrigin::Cap {
            set: step.set as u16,
            plane,
            side,
        })
    };
    let halves: Vec<usize> = (0..out.len())
        .filter(|&i| out[i].cells.last() == Some(&m))
        .collect();
    if let [i, j] = halves[..] {
        let b = out.remove(j);
        let a = out.remove(i);
        let (pos, neg) = (code(Side::Positive), code(Side::Negative));
        // the seam along the axis counts as the positive side's (it has rounding area)
        let w = merge::join_across_cap(a, b, pos, neg, fan.axis, pos);
        if !allow_open {
            if let Err(e) = tessera_mesh::topology::check_closed(&w.mesh) {
                return Err(CutError::Cap {
                    set: step.set,
                    plane,
                    kind: cap::CapFailureKind::Other,
                    message: format!(
                        "the two halves of wedge {m} (an odd wedge count) do not join into a \
                         closed piece ({e}); use an even count or another start angle"
                    ),
                });
            }
        }
        out.insert(i, w);
    }
    // What is left of the start plane's cap, seen from its negative side.
    let neg = code(Side::Negative);
    let mut area = 0.0;
    let mut triangles = 0;
    let mut loops = Vec::new();
    for w in out.iter() {
        let mut edges = Vec::new();
        for (f, o) in w.origins.iter().enumerate() {
            if *o == neg {
                let t = w.mesh.triangles[f];
                area += w.mesh.triangle_area(f);
                triangles += 1;
                // the surface runs against the cap: its boundary reversed
                edges.extend([(t[1], t[0]), (t[2], t[1]), (t[0], t[2])]);
            }
        }
        for l in cap::chain_loops(&edges).closed {
            loops.push(l.iter().map(|&v| w.mesh.positions[v as usize]).collect());
        }
    }
    if let Some(k) = caps
        .iter()
        .position(|c| c.set == step.set && c.plane == plane)
    {
        if triangles == 0 {
            caps.remove(k);
        } else {
            let c = &mut caps[k];
            c.area = area;
            c.triangles = triangles;
            c.loops = loops;
        }
    }
    Ok(())
}

/// Splits cells into connected pieces, combines cell indices per set, orders the pieces and
/// finds their neighbours.
///
/// Unless `allow_open`, every piece is then made closed as written
/// ([`written::split_for_writing`]: sheets touching along an edge or at a vertex become
/// separate pieces), or the cut fails with [`CutError::PieceNotClosed`].
fn finalize(
    works: Vec<Work>,
    steps: &[(usize, u32)],
    nsets: usize,
    allow_open: bool,
) -> Result<Vec<Piece>, CutError> {
    let mut prof = engine::Prof::new();
    let per_cell: Vec<Result<Vec<Piece>, CutError>> = works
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
            for (mesh, origins) in split_components(w) {
                let parts = if allow_open {
                    vec![(mesh, origins)]
                } else {
                    let b = mesh.bbox();
                    written::split_for_writing(mesh, origins).map_err(|defect| {
                        CutError::PieceNotClosed {
                            cell: per_set.clone(),
                            lo: tessera_mesh::fmt_point(b.min),
                            hi: tessera_mesh::fmt_point(b.max),
                            defect: Box::new(defect),
                        }
                    })?
                };
                out.extend(parts.into_iter().map(|(mesh, origins)| Piece {
                    mesh,
                    origins,
                    cell: per_set.clone(),
                    neighbors: Vec::new(),
                }));
            }
            Ok(out)
        })
        .collect();
    let mut pieces: Vec<Piece> = Vec::new();
    for r in per_cell {
        pieces.extend(r?);
    }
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
    Ok(pieces)
}

/// True when every triangle is exactly collinear or has coincident corners.
fn is_flat(m: &Mesh) -> bool {
    // Short-circuits at the first proper triangle, so O(1) for ordinary pieces.
    (0..m.triangles.len()).all(|t| {
        let [a, b, c] = m.corners(t);
        a == b || b == c || c == a || tessera_mesh::topology::is_collinear(a, b, c)
    })
}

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
fn split_components(mut w: Work) -> Vec<(Mesh, Vec<OriginCode>)> {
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
