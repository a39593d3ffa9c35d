//! One step of the driver: one family of one cutting set applied to one cell. Parallel
//! planes are one family cut; curved families first refine the model near the surfaces
//! ([`crate::subdivide`]) and retry finer when a cap's loops cross or cannot be refined
//! (twice everywhere, then up to three times only around the crossings and where loops come
//! closer than the chords' sagitta);
//! radial sets go to [`crate::radial`], Voronoi sets to [`crate::voronoi`].
//!
//! Complexity: that of the family cut (see [`crate::engine`]), times the retries (at most
//! five) of a curved family.

use crate::cap;
use crate::engine::{cut_family, CapNames, Work};
use crate::error::CutError;
use crate::observe::Watch;
use crate::options::CutOptions;
use crate::origin::OriginCode;
use crate::pieces::CapInfo;
use crate::radial::cut_radial;
use crate::spec::ResolvedFamily;
use crate::subdivide;
use crate::voronoi;
use crate::warning::CutWarning;
use tessera_mesh::Mesh;

/// Local refinements around crossing loops tried after the two global ones (each 4 times
/// finer around every crossing seen so far).
const LOCAL_RETRIES: u32 = 3;

/// The outcome of one step on one cell: new cells, caps, warnings.
pub(crate) type StepOut = (Vec<Work>, Vec<CapInfo>, Vec<CutWarning>);
/// A cell as input to a step: mesh, provenance (`None` = identity), cell indices.
pub(crate) type CellRef<'a> = (&'a Mesh, Option<&'a [OriginCode]>, Vec<u32>);

/// One family of one set, with the index of its first surface in the set.
pub(crate) struct Step<'a> {
    pub(crate) set: usize,
    pub(crate) family: &'a ResolvedFamily,
    pub(crate) plane_base: u32,
}

/// Applies one family step to one cell. Returns the new cells (with the family's cell index
/// appended), caps and open-loop warnings.
pub(crate) fn cut_step(
    mesh: &Mesh,
    origins: Option<&[OriginCode]>,
    cells: &[u32],
    step: &Step<'_>,
    opts: &CutOptions,
    watch: &Watch<'_>,
) -> Result<StepOut, CutError> {
    let allow_open = opts.allow_open;
    let chord = opts.chord_tolerance;
    let set16 = step.set as u16;
    // The global plane ids of the family's surfaces, and the cap naming that carries them.
    let surfaces = match step.family {
        ResolvedFamily::Parallel(f) => f.len(),
        ResolvedFamily::Curved(f) => f.len(),
        ResolvedFamily::Voronoi(_) | ResolvedFamily::Radial(_) => 0,
    };
    let ids: Vec<u32> = (0..surfaces as u32).map(|i| i + step.plane_base).collect();
    let names = CapNames {
        set: set16,
        plane_ids: &ids,
        chord,
        max_triangles: opts.max_curved_triangles,
        watch,
    };
    match step.family {
        ResolvedFamily::Voronoi(d) => {
            let r = voronoi::cut_step(mesh, origins, cells, d, step.set, opts.allow_open, watch);
            watch.tick();
            r
        }
        ResolvedFamily::Parallel(f) => {
            let r = cut_family(mesh, origins, cells, f, &names, allow_open)?;
            let w = CutWarning::open_loops(step.set, r.open, &ids);
            Ok((r.slabs.into_iter().flatten().collect(), r.caps, w))
        }
        ResolvedFamily::Curved(f) => {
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
            // Loops still crossing after the two global retries: two walls of the model closer
            // to each other than the chords' sagitta (or touching, or the input crossing
            // itself). The model is refined around the crossings only, 4 times finer each
            // time (the sagitta 16 times smaller), up to LOCAL_RETRIES times.
            let mut focus = subdivide::Focus::default();
            let r = loop {
                let refined =
                    subdivide::refine_near_focused(mesh, origins, f, max_edge, &focus, limit);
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
                    Err(CutError::Cap {
                        kind: cap::CapFailureKind::LoopsCross,
                        at,
                        ..
                    }) if attempt < 2 + LOCAL_RETRIES && !at.is_empty() => {
                        attempt += 1;
                        let edge = if focus.points.is_empty() {
                            max_edge
                        } else {
                            focus.max_edge
                        };
                        // the model's triangles near the surface are at most `max_edge` long
                        // there: those whose box, grown by twice that, holds a crossing's end
                        focus.radius = 2.0 * max_edge;
                        focus.max_edge = edge / 4.0;
                        focus.points.extend(at);
                    }
                    other => break other?,
                }
            };
            let w = CutWarning::open_loops(step.set, r.open, &ids);
            Ok((r.slabs.into_iter().flatten().collect(), r.caps, w))
        }
        ResolvedFamily::Radial(fan) => cut_radial(
            mesh,
            origins,
            cells,
            fan,
            step.set,
            step.plane_base,
            opts,
            watch,
        ),
    }
}
