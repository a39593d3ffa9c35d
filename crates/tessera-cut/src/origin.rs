//! Face provenance, packed into 4 bytes per face.
//!
//! Every output face is either original surface (with the index of the input face it was cut
//! from, so colours and attributes carry through), a cap (with the cutting set, the plane
//! and the side it closes), or part of a connector added after the cut (a hole's wall and
//! floor, a peg, a pin; with the connector's index). Invariant: `OriginCode::pack(o).unpack()
//! == o` for every value with `source_face < 2^31`, `set <` [`MAX_SETS`], `plane <`
//! [`MAX_SURFACES_PER_SET`] and `connector <` [`MAX_CONNECTORS`] ([`cut`](crate::cut)
//! refuses inputs beyond these limits). Connectors use the set number [`MAX_SETS`], which no
//! cut produces.

use crate::surface::Side;
use serde::Serialize;

/// Where an output face comes from.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize)]
#[serde(rename_all = "snake_case", tag = "kind")]
pub enum FaceOrigin {
    /// Part of input face `source_face` (index into the mesh given to [`cut`](crate::cut)).
    Surface {
        /// Input face index.
        source_face: u32,
    },
    /// Part of the cap of plane `plane` of cutting set `set`, closing the `side` piece.
    Cap {
        /// Cutting set index (0-based, in the order given).
        set: u16,
        /// Plane index within the set (for radial sets: the wedge boundary's angle index).
        plane: u32,
        /// The side of the plane the piece lies on.
        side: Side,
    },
    /// A face of connector `connector` (its index in the connector list that added it): a
    /// hole's wall or floor, a peg, or a pin. Not a cap: a cap keeps its flat faces only.
    Connector {
        /// Connector index.
        connector: u32,
    },
}

/// A [`FaceOrigin`] packed into a `u32` (bit 31: cap; surface faces: bits 0..30 the source
/// face; caps: bit 30 the side, bits 19..29 the set, bits 0..18 the plane).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct OriginCode(pub u32);

/// Cutting sets one cut can take (the set index has 11 bits; the last value marks
/// connector faces).
pub const MAX_SETS: usize = (1 << 11) - 1;
/// Connectors one product can have (their index has 19 bits).
pub const MAX_CONNECTORS: usize = 1 << 19;
/// Surfaces (planes) one cutting set can have (the plane index has 19 bits).
pub const MAX_SURFACES_PER_SET: usize = 1 << 19;
/// Input faces a cut can take (the source face index has 31 bits).
pub const MAX_FACES: usize = 1 << 31;

const CAP: u32 = 1 << 31;
const POSITIVE: u32 = 1 << 30;
const SET_SHIFT: u32 = 19;
const PLANE_MASK: u32 = (1 << SET_SHIFT) - 1;
const SET_MASK: u32 = (1 << 11) - 1;
const CONNECTOR_SET: u32 = SET_MASK;

impl OriginCode {
    /// Packs an origin (values beyond the limits above are truncated).
    #[inline]
    pub fn pack(o: FaceOrigin) -> OriginCode {
        match o {
            FaceOrigin::Surface { source_face } => OriginCode(source_face & !CAP),
            FaceOrigin::Cap { set, plane, side } => OriginCode(
                CAP | ((set as u32 & SET_MASK) << SET_SHIFT)
                    | if side == Side::Positive { POSITIVE } else { 0 }
                    | (plane & PLANE_MASK),
            ),
            FaceOrigin::Connector { connector } => {
                OriginCode(CAP | (CONNECTOR_SET << SET_SHIFT) | (connector & PLANE_MASK))
            }
        }
    }

    /// Unpacks.
    #[inline]
    pub fn unpack(self) -> FaceOrigin {
        if self.0 & CAP == 0 {
            FaceOrigin::Surface {
                source_face: self.0,
            }
        } else if (self.0 >> SET_SHIFT) & SET_MASK == CONNECTOR_SET {
            FaceOrigin::Connector {
                connector: self.0 & PLANE_MASK,
            }
        } else {
            FaceOrigin::Cap {
                set: ((self.0 >> SET_SHIFT) & SET_MASK) as u16,
                plane: self.0 & PLANE_MASK,
                side: if self.0 & POSITIVE != 0 {
                    Side::Positive
                } else {
                    Side::Negative
                },
            }
        }
    }

    /// True for cap faces (not connector faces).
    #[inline]
    pub fn is_cap(self) -> bool {
        self.0 & CAP != 0 && (self.0 >> SET_SHIFT) & SET_MASK != CONNECTOR_SET
    }

    /// True for connector faces.
    #[inline]
    pub fn is_connector(self) -> bool {
        self.0 & CAP != 0 && (self.0 >> SET_SHIFT) & SET_MASK == CONNECTOR_SET
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn roundtrip() {
        for o in [
            FaceOrigin::Surface { source_face: 0 },
            FaceOrigin::Surface {
                source_face: (MAX_FACES - 1) as u32,
            },
            FaceOrigin::Cap {
                set: 3,
                plane: 77,
                side: Side::Positive,
            },
            FaceOrigin::Cap {
                set: (MAX_SETS - 1) as u16,
                plane: (MAX_SURFACES_PER_SET - 1) as u32,
                side: Side::Negative,
            },
            FaceOrigin::Cap {
                set: 0,
                plane: 0,
                side: Side::Positive,
            },
            FaceOrigin::Connector { connector: 0 },
            FaceOrigin::Connector {
                connector: (MAX_CONNECTORS - 1) as u32,
            },
        ] {
            let c = OriginCode::pack(o);
            assert_eq!(c.unpack(), o);
            assert_eq!(c.is_cap(), matches!(o, FaceOrigin::Cap { .. }));
            assert_eq!(c.is_connector(), matches!(o, FaceOrigin::Connector { .. }));
        }
    }
}
