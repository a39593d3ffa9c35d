//! Cutting sets: what the user asks for ([`CutSet`]), how it is spelled on the command line
//! and in recipes ([`CutSet::parse`]), and how it is resolved against a mesh into concrete
//! plane families ([`CutSet::resolve`]).
//!
//! Spellings (`DIR` is an axis letter `x`/`y`/`z` or a vector `dx,dy,dz`):
//!
//! | kind | text | meaning |
//! |---|---|---|
//! | `plane` | `z=12.5`, `0,0,10:0,0.3,1` | axis plane, or point:normal |
//! | `slabs` | `z:7`, `0,1,1:5` | N equal slabs over the model's extent along DIR |
//! | `spacing` | `z:5`, `z:5@2.5` | planes every STEP (through OFFSET, default 0) |
//! | `offsets` | `z:10,20,35`, `0,1,1:5,9` | planes at the given offsets along DIR |
//! | `radial` | `z:8`, `z:8@15`, `10,0,0:z:6` | N wedges around an axis through the bbox centre (or a point), first cut at the start angle in degrees |
//! | `grid` | `x:3,y:2`, `x:2,y:2,z:3` | equal slabs along two or three axes at once |
//! | `fit-bed` | `180,180,180` | fewest equal grid slabs so every piece fits the build volume (mm) |
//! | `cylinder` | `z:r=10,20`, `0,1,1:r=5`, `10,0,0:z:r=5`, `z:count=3`, `z:step=5@2.5` | concentric cylinders around an axis through the bbox centre (or a point) |
//! | `sphere` | `r=15,30`, `0,0,20:r=15`, `count=4`, `step=10` | concentric spheres around the bbox centre (or a point) |
//! | `shells` | `cylinder:z:4`, `cylinder:10,0,0:z:4`, `sphere:4`, `sphere:0,0,20:4` | N concentric surfaces evenly over the model's radial extent |
//! | `voronoi` | `count=40,seed=7`, `count=60,place=surface,lloyd=3`, `density=0,0,10:15`, `seeds=points.txt` | the solid ∩ each 3D Voronoi cell of seeds inside the solid (or on its surface, denser near a point or axis, from a file), optionally relaxed by Lloyd steps ([`crate::voronoi`]) |
//! | `wave` | `z:amplitude=2,wavelength=15`, `z:amplitude=1.5,wavelength=20,wavelength2=20,at=30,phase=90,direction=y` | a sine-wave surface over the plane across AXIS |
//!
//! Radii of `count=N` (and `shells`) are `r_min + (r_max − r_min)·i/(N + 1)`, `i = 1..N`:
//! N + 1 equally thick shells of material. `r_max` is the largest distance of a vertex from
//! the axis (centre); `r_min` is 0 when the axis (centre) runs through the solid, else the
//! smallest vertex distance (a torus is cut through its tube, not its hole).
//! A wave is `AXIS·p = at + A·sin(2π·u/λ + phase)` (times `sin(2π·v/λ₂)` with `wavelength2`,
//! an egg-crate of knobs), `u` along `direction` (default: x for a z axis, y for x, z for y),
//! `at` defaulting to the bbox centre.
//!
//! Resolution is O(n) in the mesh size (one pass for the extent along a direction).

//!
//! The types live here; reading them is [`CutSet::parse`] (`parse.rs`), resolving them
//! against a mesh [`CutSet::resolve`] (`resolve.rs`).

mod parse;
mod resolve;

pub use resolve::extent;

use crate::curved::CurvedFamily;
use crate::surface::{Plane, PlaneFamily};
use serde::{Deserialize, Serialize};

/// Most planes one set may resolve to (a guard against `--spacing z:1e-9`).
pub const MAX_PLANES: usize = 100_000;

/// Where the planes of a parallel family go.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Offsets {
    /// Planes at these offsets (`n·p = offset`).
    Explicit(Vec<f64>),
    /// `n` equal slabs over the mesh's extent along the direction (`n − 1` planes).
    Count(u32),
    /// Planes at `offset + k·step` for every integer `k` strictly inside the extent.
    Spacing {
        /// Distance between planes (mm, > 0).
        step: f64,
        /// One plane goes through this offset.
        offset: f64,
    },
}

/// Radii of a concentric family (cylinders or spheres).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Radii {
    /// These radii (mm, > 0).
    Explicit(Vec<f64>),
    /// `n` surfaces evenly over `(r_min, r_max)`: radii `r_min + (r_max − r_min)·i/(n + 1)`,
    /// `r_min` being 0 when the axis / centre runs through the solid, else the nearest vertex.
    Count(u32),
    /// Radii `offset + k·step` inside `(0, r_max)`.
    Spacing {
        /// Distance between surfaces (mm, > 0).
        step: f64,
        /// One surface has this radius (or would, extended).
        offset: f64,
    },
}

/// A wave cutting surface as specified (see the module docs).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct WaveSpec {
    /// The axis across whose base plane the wave runs (its "up").
    pub axis: [f64; 3],
    /// Offset of the base plane along the axis; default the bbox centre.
    pub at: Option<f64>,
    /// Amplitude (mm, > 0).
    pub amplitude: f64,
    /// Wavelength (mm, > 0).
    pub wavelength: f64,
    /// Second wavelength (across `direction`) for an egg-crate.
    pub wavelength2: Option<f64>,
    /// Direction the wave runs along (perpendicular to the axis).
    pub direction: Option<[f64; 3]>,
    /// Phase in degrees.
    pub phase_deg: f64,
}

/// One cutting set, as the user specifies it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum CutSet {
    /// One plane.
    Plane(Plane),
    /// Parallel planes along a direction.
    Parallel {
        /// Common normal (normalised on resolution).
        direction: [f64; 3],
        /// Where the planes go.
        offsets: Offsets,
    },
    /// `count` wedges around an axis (planes through the axis).
    Radial {
        /// A point on the axis; default the bounding-box centre.
        point: Option<[f64; 3]>,
        /// Axis direction.
        axis: [f64; 3],
        /// Number of wedges (≥ 2).
        count: u32,
        /// Angle of the first cut in degrees, measured from the axis' reference direction
        /// (`x` for a `z` axis, `y` for `x`, `z` for `y`; otherwise a fixed perpendicular).
        start_deg: f64,
    },
    /// Equal slabs along several directions at once (cells are combined indices).
    Grid(Vec<([f64; 3], u32)>),
    /// The fewest equal x/y/z slabs so every piece fits in a build volume of `size` mm.
    FitBed {
        /// Build volume (mm).
        size: [f64; 3],
    },
    /// Concentric cylinders around an axis.
    Cylinder {
        /// A point on the axis; default the bounding-box centre.
        point: Option<[f64; 3]>,
        /// Axis direction.
        axis: [f64; 3],
        /// Radii.
        radii: Radii,
    },
    /// Concentric spheres.
    Sphere {
        /// Centre; default the bounding-box centre.
        center: Option<[f64; 3]>,
        /// Radii.
        radii: Radii,
    },
    /// A sine-wave surface.
    Wave(WaveSpec),
    /// A 3D Voronoi diagram (see [`crate::voronoi`]).
    Voronoi(crate::voronoi::VoronoiSpec),
}

/// A cutting set resolved against a mesh.
#[derive(Clone, Debug, PartialEq)]
pub enum ResolvedFamily {
    /// Parallel planes cut in one pass.
    Parallel(PlaneFamily),
    /// Wedges around an axis.
    Radial(RadialFan),
    /// Curved surfaces cut in one pass.
    Curved(CurvedFamily),
    /// A Voronoi diagram cut in one pass.
    Voronoi(Box<crate::voronoi::Diagram>),
}

/// `count` half-planes around an axis at angles `start + 360°·i/count`.
#[derive(Clone, Debug, PartialEq)]
pub struct RadialFan {
    /// A point on the axis.
    pub center: [f64; 3],
    /// Unit axis.
    pub axis: [f64; 3],
    /// Unit reference direction perpendicular to the axis (angle 0).
    pub u: [f64; 3],
    /// `axis × u`.
    pub v: [f64; 3],
    /// Number of wedges.
    pub count: u32,
    /// Start angle (degrees).
    pub start_deg: f64,
}

impl RadialFan {
    /// The full plane through the axis containing the half-plane at angle index `i`; its
    /// positive side holds the angles `(θ_i, θ_i + 180°)`.
    pub fn plane(&self, i: u32) -> Plane {
        let th = (self.start_deg + 360.0 * i as f64 / self.count as f64).to_radians();
        let (s, c) = th.sin_cos();
        let m = [
            -s * self.u[0] + c * self.v[0],
            -s * self.u[1] + c * self.v[1],
            -s * self.u[2] + c * self.v[2],
        ];
        Plane::through(self.center, m).unwrap_or(Plane {
            normal: self.v,
            offset: 0.0,
        })
    }
}

#[cfg(test)]
mod tests;
