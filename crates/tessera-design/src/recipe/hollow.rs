//! `[hollow]`: a Voronoi hollow-out carved before the cut.

use serde::{Deserialize, Serialize};

/// `[hollow]`: `voronoi = "count=60,rib=2,seed=3,keep=z<5"` carves a window through the wall
/// in every Voronoi cell of seeds on the surface and keeps the ribs between them
/// ([`tessera_cut::voronoi::hollow`]).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HollowEntry {
    /// The Voronoi hollow-out's keys (`count`, `rib`, `seed`, `keep`, `place`, `lloyd`,
    /// `density`, `seeds`).
    pub voronoi: String,
}
