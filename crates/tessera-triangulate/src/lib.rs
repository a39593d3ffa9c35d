//! # tessera-triangulate
//!
//! Exact 2D triangulation for Tessera: every cap the cutter builds and every Voronoi feature
//! stands on this crate.
//!
//! ## Catalogue
//! - [`predicates`]: the workspace's exact predicates kernel ([`tessera_predicates`], re-exported):
//!   `orient2d` and `incircle`, answering a [`predicates::Sign`], are the only place a sign decides
//!   topology.
//! - [`delaunay`](mod@delaunay): the paper's Delaunay construction (extreme-point hull, quickhull
//!   growth, ear clipping, BRIO insertion with Lawson flips), proximity merging, recorded steps.
//! - [`cdt`]: constrained Delaunay triangulation ([`Cdt`] builder) and [`triangulate_loops`] for
//!   closed loops with holes and islands to any depth (crossing parity, no Steiner points).
//! - [`refine`]: interior Steiner refinement of loop triangulations (max edge, min angle),
//!   boundary untouched.
//! - [`svg`]: figures of every construction stage; [`points_io`]: points text, random points,
//!   JSON output.
//! - [`voronoi`]: Voronoi diagram (circumcentres, bisector edges and rays, clipped cells),
//!   Lloyd relaxation.
//!
//! ## Pipeline
//! points → validation/merging → initial hull → full hull → preliminary triangles → Delaunay
//! → (constraints → parity classification) → outputs.

pub mod cdt;
pub mod delaunay;
pub mod error;
mod hull;
pub mod points_io;
pub use tessera_predicates as predicates;
pub mod refine;
pub mod svg;
mod topology;
pub mod voronoi;

pub use cdt::{triangulate_loops, Cdt, CdtTriangulation};
pub use delaunay::{
    delaunay, delaunay_with, DelaunayOptions, InsertionOrder, Steps, Triangulation, MAX_COORDINATE,
};
pub use error::{Result, TriangulateError};
pub use refine::{triangulate_loops_refined, RefineOptions};
pub use voronoi::{lloyd, voronoi, Clip, Voronoi};
