//! What a cut tells the user without stopping: [`CutWarning`] (missed planes, open input and
//! chains, dropped flat pieces, fit-to-bed sets that needed no cut, Voronoi grout and moved
//! seeds, touching sheets moved apart for writing), with its message numbered as the user counts sets and planes (from 1).

use serde::Serialize;

/// Something the user should know that did not stop the cut.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(rename_all = "snake_case", tag = "kind")]
pub enum CutWarning {
    /// Surfaces of a set met no cross-section: some of a multi-surface set while others cut
    /// (the cells on both sides of a missing surface hold what they would hold without it), or
    /// the whole set with `allow_miss`.
    Miss {
        /// Set index.
        set: usize,
        /// The surfaces that missed (0-based, in the set's order; empty when the set had no
        /// surface inside the model's extent at all).
        surfaces: Vec<u32>,
        /// Which surfaces, for the user (numbered from 1).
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
    /// Sheets of pieces touching along an edge or at a vertex once rounded to `f32` were
    /// moved apart, each copy a few `f32` steps into its own side, so that every piece is a
    /// 2-manifold as written ([`tessera_mesh::pinch::separate_touching`]).
    TouchingMoved(tessera_mesh::pinch::Separation),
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
            CutWarning::Miss { set, message, .. } => {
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
            CutWarning::TouchingMoved(s) => write!(
                f,
                "{} point(s) where a piece touched itself once rounded to f32 were moved apart \
                 by {} mm into each sheet's own side ({} mm³ of volume moved)",
                s.points,
                tessera_mesh::fmt_num(s.shift),
                tessera_mesh::fmt_num(s.volume_moved)
            ),
            CutWarning::SeedsMoved { set, by } => write!(
                f,
                "cutting set {set}: Voronoi seeds in special position were moved by up to \
                 {by:.2e} mm"
            ),
        }
    }
}

impl CutWarning {
    /// The open-loop warnings of one family cut of set `set`: `open` lists (surface index in
    /// the family, first point, chains), `ids` the surfaces' indices in the set.
    pub(crate) fn open_loops(
        set: usize,
        open: Vec<(usize, [f64; 3], usize)>,
        ids: &[u32],
    ) -> Vec<CutWarning> {
        open.into_iter()
            .map(|(k, at, chains)| CutWarning::OpenLoops {
                set,
                plane: ids[k],
                chains,
                at,
            })
            .collect()
    }
}
