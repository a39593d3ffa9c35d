//! The options of a cut ([`CutOptions`]) and their defaults: open and missing input allowed
//! or refused, the input check, the chord tolerance of curved cuts and the refinement limit.
//! Plain data; every other module of the crate reads it, it reads none of them.

use serde::Serialize;

/// Default [`CutOptions::chord_tolerance`] (mm).
pub const DEFAULT_CHORD_TOLERANCE: f64 = 0.05;

/// Options of [`cut`](crate::cut).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct CutOptions {
    /// Cut an open or non-manifold mesh anyway: loops that do not close are reported (not
    /// capped) and the pieces may be open.
    pub allow_open: bool,
    /// A set none of whose surfaces meets a cross-section is a warning instead of an error
    /// (surfaces that miss while others of their set cut are always only a warning).
    pub allow_miss: bool,
    /// Check that the input is closed and manifold first (O(n); on by default).
    pub check_input: bool,
    /// Largest deviation (mm) of curved cuts from their true surface: the model is refined
    /// near curved surfaces and their caps get Steiner points until both are within it
    /// (default 0.05 mm). Planar cuts are exact and ignore it.
    pub chord_tolerance: f64,
    /// The most triangles one curved surface's cut of one cell may take (the model refined
    /// near the surface, and each cap): beyond it the cut is refused with
    /// [`CutError::RefinementLimit`](crate::CutError::RefinementLimit) naming the estimate (default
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
