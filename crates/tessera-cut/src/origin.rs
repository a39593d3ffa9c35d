//! Face provenance, packed into 8 bytes per face.
//!
//! Every output face is either original surface (with the index of the input face it was cut
//! from, so colours and attributes carry through) or a cap (with the cutting set, the plane
//! and the side it closes). Invariant: `OriginCode::pack(o).unpack() == o` for every value
//! with `set < 2^15`.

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
}

/// A [`FaceOrigin`] packed into a `u64` (bit 63: cap; bits 32..47: set; bit 48: side;
/// bits 0..31: source face or plane).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct OriginCode(pub u64);

const CAP: u64 = 1 << 63;
const POSITIVE: u64 = 1 << 48;

impl OriginCode {
    /// Packs an origin (`set` is truncated to 15 bits).
    #[inline]
    pub fn pack(o: FaceOrigin) -> OriginCode {
        match o {
            FaceOrigin::Surface { source_face } => OriginCode(source_face as u64),
            FaceOrigin::Cap { set, plane, side } => OriginCode(
                CAP | ((set as u64 & 0x7fff) << 32)
                    | if side == Side::Positive { POSITIVE } else { 0 }
                    | plane as u64,
            ),
        }
    }

    /// Unpacks.
    #[inline]
    pub fn unpack(self) -> FaceOrigin {
        if self.0 & CAP == 0 {
            FaceOrigin::Surface {
                source_face: self.0 as u32,
            }
        } else {
            FaceOrigin::Cap {
                set: ((self.0 >> 32) & 0x7fff) as u16,
                plane: self.0 as u32,
                side: if self.0 & POSITIVE != 0 {
                    Side::Positive
                } else {
                    Side::Negative
                },
            }
        }
    }

    /// True for cap faces.
    #[inline]
    pub fn is_cap(self) -> bool {
        self.0 & CAP != 0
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
                source_face: u32::MAX,
            },
            FaceOrigin::Cap {
                set: 3,
                plane: 77,
                side: Side::Positive,
            },
            FaceOrigin::Cap {
                set: 0x7fff,
                plane: u32::MAX,
                side: Side::Negative,
            },
        ] {
            assert_eq!(OriginCode::pack(o).unpack(), o);
        }
    }
}
