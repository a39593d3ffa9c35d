//! What a cut produces: the pieces ([`Piece`]: a closed mesh, per-face provenance, cell
//! indices, neighbours), the caps ([`CapInfo`]: one per surface per cut cell) and the whole
//! result ([`CutResult`]). Plain data with small accessors.

use crate::origin::{FaceOrigin, OriginCode};
use crate::warning::CutWarning;
use serde::Serialize;
use tessera_mesh::Mesh;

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

/// One output piece: a closed mesh with provenance.
#[derive(Clone, Debug, PartialEq)]
pub struct Piece {
    /// The piece's mesh (closed, consistently oriented, positive volume for closed input).
    /// Face tags are carried from the input when it has them (caps get [`CAP_TAG`](crate::engine::CAP_TAG)).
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

    /// The connector this piece is the pin of (every face made by that one connector), or
    /// `None` for a piece of the model.
    pub fn pin_of(&self) -> Option<u32> {
        let mut it = self.origins.iter().map(|o| o.unpack());
        match it.next() {
            Some(FaceOrigin::Connector { connector }) => it
                .all(|o| o == FaceOrigin::Connector { connector })
                .then_some(connector),
            _ => None,
        }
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
