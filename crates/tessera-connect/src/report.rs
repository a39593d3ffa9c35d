//! What [`crate::connect`] reports: the connectors placed, and the caps that got none with
//! the reason.

use crate::spec::Kind;
use serde::Serialize;

/// One connector placed.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Connector {
    /// Its index (the faces' [`FaceOrigin::Connector`] provenance).
    pub index: u32,
    /// Dowel, plug, key or magnet.
    pub kind: Kind,
    /// Shape spelling (`cylinder`, `square`, `hex`, ...).
    pub shape: String,
    /// Cutting set (0-based, as in [`tessera_cut::CapInfo`]).
    pub set: usize,
    /// Plane within the set (0-based).
    pub plane: u32,
    /// The pieces (indices into the cut's pieces): below the plane (negative side), above.
    pub pieces: [u32; 2],
    /// Centre on the cap (mm).
    pub position: [f64; 3],
    /// Unit axis, the plane's normal (from the first piece toward the second).
    pub axis: [f64; 3],
    /// Nominal diameter of the pin, peg or magnet (mm; across flats for prisms).
    pub size: f64,
    /// Depth per side (mm; the magnet's height for magnets).
    pub depth: f64,
    /// Clearance per side (mm).
    pub clearance: f64,
    /// Taper of the walls from the axis (degrees; 0: straight).
    pub taper: f64,
    /// Minimum wall kept around it (mm).
    pub wall: f64,
    /// Hole depth in each piece (0: a peg on that side).
    pub hole_depth: [f64; 2],
    /// Volume removed from each piece (holes).
    pub removed: [f64; 2],
    /// Volume added to each piece (pegs).
    pub added: [f64; 2],
    /// The pin's piece index and volume, for dowels.
    pub pin: Option<(u32, f64)>,
}

/// Why a cap got no connector.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(rename_all = "snake_case", tag = "reason")]
pub enum SkipReason {
    /// The cap (with the cross-sections at the connector's depth) is too small: its deepest
    /// point is `room` mm from an edge, the connector needs `needed` mm.
    TooSmall {
        /// Largest distance from the region's edges (mm; negative: no common region).
        room: f64,
        /// Outer radius plus wall (mm).
        needed: f64,
    },
    /// A curved cap with room enough from its edge, where every place tried leaves less than
    /// the wall around a hole (the pieces are too thin there for the hole's depth).
    NoWall {
        /// Places tried.
        tried: usize,
        /// The wall asked for (mm).
        wall: f64,
    },
    /// The cap is curved: the planar placement hands it to the curved one (which reports
    /// its own reasons), so a report does not hold this.
    Curved,
    /// The cap could not be rebuilt around the connectors (it is left as cut).
    Build {
        /// What went wrong.
        message: String,
    },
}

/// A cap that got no connector.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Skipped {
    /// Cutting set (0-based).
    pub set: usize,
    /// Plane (0-based).
    pub plane: u32,
    /// The two pieces.
    pub pieces: [u32; 2],
    /// Why.
    #[serde(flatten)]
    pub reason: SkipReason,
}

/// A cap with a single round connector: the two pieces can still turn about it.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct CapRef {
    /// Cutting set (0-based).
    pub set: usize,
    /// Plane (0-based).
    pub plane: u32,
    /// The two pieces.
    pub pieces: [u32; 2],
}

/// What [`connect`] did.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct ConnectReport {
    /// Every connector, in order of their indices.
    pub connectors: Vec<Connector>,
    /// Caps that got none.
    pub skipped: Vec<Skipped>,
    /// Caps with one round connector only.
    pub can_turn: Vec<CapRef>,
    /// Pieces of the cut before the pins were appended (pins are `pieces[cut_pieces..]`).
    pub cut_pieces: usize,
}

impl ConnectReport {
    /// The volume each piece gained minus what it lost (pins: their whole volume), indexed
    /// like the pieces after [`connect`].
    pub fn volume_change(&self, pieces: usize) -> Vec<f64> {
        let mut v = vec![0.0; pieces];
        for c in &self.connectors {
            for s in 0..2 {
                if let Some(x) = v.get_mut(c.pieces[s] as usize) {
                    *x += c.added[s] - c.removed[s];
                }
            }
            if let Some((p, vol)) = c.pin {
                if let Some(x) = v.get_mut(p as usize) {
                    *x += vol;
                }
            }
        }
        v
    }
}
