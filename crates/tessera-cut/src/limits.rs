//! Named limits on what a cutting set may cost, checked before any cutting: wave periods
//! across the model, the wavelength in chord tolerances, and the work of a radial set.
//! A set beyond one is refused with [`CutError::SetLimit`] naming the value, the limit and
//! the fix. Complexity: O(sets) after the model's bounding box.

use crate::error::CutError;
use crate::options::CutOptions;
use crate::spec::CutSet;
use tessera_mesh::Mesh;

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
pub(crate) fn check_set_limits(
    mesh: &Mesh,
    sets: &[CutSet],
    opts: &CutOptions,
) -> Result<(), CutError> {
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
