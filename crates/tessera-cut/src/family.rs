//! Ordered families of disjoint cutting surfaces: the [`Family`] interface the cut engine
//! reads, implemented for [`PlaneFamily`] (parallel planes) and [`CurvedFamily`] (concentric
//! cylinders or spheres, parallel waves).
//!
//! A family's surfaces are pairwise disjoint and its side tests monotone, so one pass
//! classifies every vertex by *level* (`2j` strictly inside cell `j`, `2j + 1` exactly on
//! surface `j`). A curved family also hands out each surface's [`Curved`] interface (chart,
//! curvature, lattice), a sub-trait of [`Surface`]: the engine asks the family, never the
//! surface, so the planar surface module knows nothing of curved ones. The levels
//! themselves are computed by the families' own modules; this module only connects them.
//!
//! Complexity: [`Family::level`] is O(log surfaces) exact side tests.

use crate::curved::{Curved, CurvedFamily};
use crate::surface::{PlaneFamily, Surface};

/// An ordered family of disjoint surfaces with monotone side tests (see module docs).
pub trait Family: Send + Sync {
    /// Number of surfaces; there are `len() + 1` cells.
    fn len(&self) -> usize;
    /// True when the family has no surface.
    fn is_empty(&self) -> bool {
        self.len() == 0
    }
    /// Level of a point: `2j` inside cell `j`, `2j + 1` exactly on surface `j`.
    fn level(&self, p: [f64; 3]) -> u32;
    /// Surface `j`.
    fn surface(&self, j: usize) -> &dyn Surface;
    /// Surface `j`'s curved interface; `None` for a plane.
    fn curved(&self, _j: usize) -> Option<&dyn Curved> {
        None
    }
}

impl Family for PlaneFamily {
    fn len(&self) -> usize {
        PlaneFamily::len(self)
    }

    #[inline]
    fn level(&self, p: [f64; 3]) -> u32 {
        PlaneFamily::level(self, p)
    }

    fn surface(&self, j: usize) -> &dyn Surface {
        PlaneFamily::surface(self, j)
    }
}

impl Family for CurvedFamily {
    fn len(&self) -> usize {
        CurvedFamily::len(self)
    }

    fn level(&self, p: [f64; 3]) -> u32 {
        CurvedFamily::level(self, p)
    }

    fn surface(&self, j: usize) -> &dyn Surface {
        CurvedFamily::surface(self, j)
    }

    fn curved(&self, j: usize) -> Option<&dyn Curved> {
        Some(CurvedFamily::curved(self, j))
    }
}
