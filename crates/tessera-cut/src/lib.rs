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
//! - [`surface`]: the [`Surface`] plug-in interface (exact side, crossing point, 2D chart for
//!   caps, side of in-surface faces) and its planar implementation ([`Plane`],
//!   [`PlaneFamily`]).
//! - [`curved`]: the [`curved::Curved`] sub-trait of [`Surface`], cylinders, spheres and waves
//!   with their charts (log-polar, stereographic, base plane), lattices and concentric /
//!   parallel families ([`curved::CurvedFamily`]).
//! - [`family`]: the [`Family`] interface the engine reads (levels, surfaces, and a curved
//!   family's [`curved::Curved`] surfaces), for plane and curved families.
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
//! - [`touch`]: loops that touch (the model touching itself on a cutting surface): the
//!   touching vertex inserted into the edge it lies on, and the faces along that edge split
//!   alike on both sides.
//! - [`origin`]: per-face provenance ([`FaceOrigin`], packed as [`OriginCode`]).
//! - [`check`]: the fast closed/manifold input check.
//! - [`geometry`]: triangle area and chord length, the small measures the modules share.
//! - What a cut produces: [`Piece`], [`CapInfo`], [`CutResult`] and [`CutWarning`]; its
//!   options: [`CutOptions`]; named limits on a set's cost: [`MAX_WAVE_PERIODS`],
//!   [`MIN_WAVELENGTH_CHORDS`], [`MAX_RADIAL_WORK`].
//! - The driver below ([`cut`], [`cut_observed`]) runs each family of each set over every
//!   cell (private modules `step`, `radial` for wedges and the odd-count join), then
//!   `finalize` (pieces closed as written, ordered, neighbours) over `components`
//!   (connected components of a cell, cavities joined to their host).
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
//! - Loops that touch: where the model touches itself exactly on a surface, a vertex of one
//!   loop lies on an edge of another (or of its own loop, not next to it). The vertex is
//!   inserted into that edge, the faces along the edge are split at it alike in both cells
//!   ([`touch`]), and the touching region is capped; the parts meeting only there become
//!   separate pieces (components, then the written check).
//! - Curved caps whose loops cross in the chart (two walls closer than the chords' sagitta):
//!   the model is refined finer, twice everywhere, then up to three times only around every
//!   crossing and every place where two loops come closer than the chords' sagitta (four
//!   times finer each time), until the loops are told apart.
//! - Degenerate input is refused, never silently mis-capped: crossing loops (self-intersecting
//!   input, or walls touching on a curved surface), a cross-section running back along itself
//!   (two faces of the model lying on each other, facing opposite ways:
//!   [`cap::CapFailureKind::FaceContact`]), or a plane running along an edge where the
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
//!   triangle of the fold's own size). A vertex on a loop edge is then a contact (above); a
//!   crossing anywhere else (self-intersecting input) is still refused.
//! - Pieces are connected through shared vertices, except that a vertex on a cut with more
//!   than one fan is split first: parts touching only at a cut vertex are separate pieces.
//!   A component with negative volume (a cavity, e.g. left by a sphere inside the model)
//!   belongs to the smallest piece around it.
//! - Closed as written: every piece is checked as an `f32` file will hold it
//!   ([`tessera_mesh::WrittenCheck`]: rounded, welded by position). Sheets that touch along an
//!   edge or at a vertex there (an input touching itself with separate vertex copies, or cut
//!   vertices rounding together) become separate pieces ([`written`]); one connected sheet
//!   touching itself along an edge or at a vertex has its copies moved a few `f32` steps
//!   apart, each into its own side ([`tessera_mesh::pinch`], [`CutWarning::TouchingMoved`]);
//!   a piece thinner than `f32` precision (all its triangles collapse once rounded) is merged
//!   into the neighbour it shares its cap with (`sliver`). A piece that still is not closed
//!   fails the cut with [`CutError::PieceNotClosed`] naming its cell, box, edge and why, and
//!   is never returned (unless `allow_open`). Cap loops touching through separate vertex copies at one position are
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
mod components;
pub mod curved;
pub mod engine;
mod error;
pub mod family;
mod finalize;
pub mod geometry;
mod limits;
mod merge;
pub mod observe;
mod options;
pub mod origin;
mod pieces;
pub use tessera_predicates as predicates;
mod profile;
mod radial;
mod sliver;
pub mod spec;
mod step;
pub mod subdivide;
pub mod surface;
pub mod touch;
pub mod voronoi;
mod warning;
pub mod written;

pub use error::{fmt_cell, fmt_edges, CutError};
pub use family::Family;
pub use limits::{MAX_RADIAL_WORK, MAX_WAVE_PERIODS, MIN_WAVELENGTH_CHORDS};
pub use observe::{CutObserver, Unobserved};
pub use options::{CutOptions, DEFAULT_CHORD_TOLERANCE, DEFAULT_MAX_CURVED_TRIANGLES};
pub use origin::{FaceOrigin, OriginCode};
pub use pieces::{CapInfo, CutResult, Piece};
pub use spec::{CutSet, Offsets, ResolvedFamily};
pub use surface::{Plane, PlaneFamily, Side, Surface};
pub use warning::CutWarning;

use engine::Work;
use finalize::{finalize, is_flat};
use limits::check_set_limits;
use rayon::prelude::*;
use step::{cut_step, CellRef, Step, StepOut};
use tessera_mesh::Mesh;

/// Cuts `mesh` by the cutting sets in order (a later set cuts the pieces of the earlier ones).
///
/// Errors: invalid mesh; open or non-manifold input (unless `allow_open`); a set that cannot
/// be resolved; a set none of whose surfaces meets a cross-section (unless `allow_miss`; a
/// set some of whose surfaces cut is a cut, the others named by [`CutWarning::Miss`]); a cap whose loops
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
                let mut prof = profile::Prof::new();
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

/// [`cut`] after validation, without the input check.
fn cut_unchecked(
    mesh: &Mesh,
    sets: &[CutSet],
    opts: &CutOptions,
    watch: &observe::Watch<'_>,
) -> Result<CutResult, CutError> {
    let mut warnings = Vec::new();
    let mut prof = profile::Prof::new();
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
                warnings.push(CutWarning::Miss {
                    set,
                    surfaces: Vec::new(),
                    message,
                });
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
        let missed: Vec<u32> = (0..np).filter(|&i| !hit[i as usize]).collect();
        if !missed.is_empty() {
            let what = if curved_set { "surface" } else { "plane" };
            let numbers: Vec<String> = missed.iter().map(|i| (i + 1).to_string()).collect();
            let why = "(outside the model, tangent to it, or lying on a flat face)";
            let mut message = if missed.len() == 1 {
                format!("{what} {} of {np} meets no cross-section {why}", numbers[0])
            } else {
                format!(
                    "{what}s {} of {np} meet no cross-section {why}",
                    numbers.join(", ")
                )
            };
            // A set that misses entirely did not cut the model: refused unless allow_miss. A
            // set of several surfaces of which some cut is still a cut; the surfaces that
            // missed leave the cells on both sides as one (nothing crosses them), and the
            // warning names them.
            let partial = (missed.len() as u32) < np;
            if partial {
                message.push_str(
                    "; the other surfaces cut, and the cells on both sides of each missing \
                     one stay whole",
                );
            } else if !opts.allow_miss {
                return Err(CutError::Miss { set, message });
            }
            warnings.push(CutWarning::Miss {
                set,
                surfaces: missed,
                message,
            });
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
    let (mut pieces, separation) = finalize(works, &step_cells, sets.len(), opts.allow_open)?;
    if separation.points > 0 {
        warnings.push(CutWarning::TouchingMoved(separation));
    }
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
