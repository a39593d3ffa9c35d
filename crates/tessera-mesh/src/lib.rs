//! # tessera-mesh
//!
//! The triangle mesh at the bottom of Tessera's pipeline (**load → repair → segment → paint →
//! arrange → export**). Everything above works on [`Mesh`].
//!
//! - [`mesh`]: the [`Mesh`] type, bounding boxes, volume, area, transforms.
//! - [`weld`]: merging vertices — exact (bit-identical, `-0.0 == +0.0`) or within a tolerance.
//! - [`topology`]: the [`TopologyReport`] — shells, boundary loops, non-manifold edges and
//!   vertices, orientation, degenerate and duplicate triangles, and `closed`.
//! - [`inside`]: exact point-in-solid (ray parity), for whole meshes and single shells.
//!
//! Repair (welding plus the clean-up, hole filling and orientation steps) lives in the
//! `tessera-repair` crate, which builds on this one and on `tessera-triangulate`.
//! - [`components`]: connected components (shells) of a mesh.
//! - [`demo`]: procedurally generated closed demo models (`demo:vase?segments=512`).

pub mod components;
pub mod crossing;
pub mod demo;
pub mod inside;
pub mod memory;
pub mod mesh;
pub mod pinch;
pub mod quantize;
pub mod sheets;
pub mod topology;
pub mod vec3;
pub mod weld;

pub use mesh::{Aabb, Mesh};
pub use topology::{TopologyReport, WrittenCheck};

/// A point for messages: `(x, y, z)` in mm, each coordinate to 0.0001 mm and at most 6
/// significant digits (`1.5`, `-12`, `0` for `3.4e-7`), never a debug dump like `Some([..])`.
///
/// ```
/// assert_eq!(tessera_mesh::fmt_point([1.5, -12.0, 3.4e-7]), "(1.5, -12, 0)");
/// assert_eq!(tessera_mesh::fmt_point([13.313812, 5.399981, 23.00021]), "(13.3138, 5.39998, 23.0002)");
/// ```
pub fn fmt_point(p: [f64; 3]) -> String {
    let c = |x: f64| fmt_num(if x.abs() < 5e-5 { 0.0 } else { x });
    format!("({}, {}, {})", c(p[0]), c(p[1]), c(p[2]))
}

/// A number for messages, rounded to 6 significant digits (no float noise such as
/// `12.300000000000001`): plain for ordinary magnitudes, exponent notation below 1e-4 or from
/// 1e9 on.
///
/// ```
/// assert_eq!(tessera_mesh::fmt_num(12.300000000000001), "12.3");
/// assert_eq!(tessera_mesh::fmt_num(-0.123456789), "-0.123457");
/// assert_eq!(tessera_mesh::fmt_num(2.5e-7), "2.5e-7");
/// ```
pub fn fmt_num(x: f64) -> String {
    let a = x.abs();
    if x != 0.0 && a.is_finite() && !(1e-4..1e9).contains(&a) {
        let s = format!("{x:.5e}");
        match s.split_once('e') {
            Some((m, e)) if m.contains('.') => {
                format!("{}e{e}", m.trim_end_matches('0').trim_end_matches('.'))
            }
            _ => s,
        }
    } else if x == 0.0 || !a.is_finite() {
        format!("{}", if x == 0.0 { 0.0 } else { x })
    } else {
        let decimals = (5 - a.log10().floor() as i32).clamp(0, 9) as usize;
        let s = format!("{x:.decimals$}");
        let s = if s.contains('.') {
            s.trim_end_matches('0').trim_end_matches('.').to_string()
        } else {
            s
        };
        if s == "-0" {
            "0".to_string()
        } else {
            s
        }
    }
}

/// What stops [`pinch::separate_touching`] (see [`MeshError::Touching`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
pub enum TouchingKind {
    /// An edge of the mesh is not used by exactly two triangles in opposite directions (by
    /// vertex index): the sheets cannot be told apart.
    NotClosed,
    /// The surface at the touching point is flat (or folds back on itself): there is no side
    /// to move into.
    NoSide,
    /// Moving the touching sheets apart would make the surface cross itself (features there
    /// are thinner than a few `f32` steps).
    WouldCross,
    /// The sheets stay joined once rounded to `f32` even at the largest shift (edges there
    /// are shorter than the file's precision and their collapse pinches the surface).
    StillJoined,
    /// The shift that separates the sheets would change the volume by more than
    /// [`pinch::MAX_VOLUME_MOVED`] of the mesh's.
    VolumeMoved,
}

impl std::fmt::Display for TouchingKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            TouchingKind::NotClosed => "the surface is not closed by its own vertex indices",
            TouchingKind::NoSide => {
                "the surface is flat where its sheets touch: there is no side to move them into"
            }
            TouchingKind::WouldCross => {
                "moving the touching sheets a few f32 steps apart would make the surface cross \
                 itself"
            }
            TouchingKind::VolumeMoved => {
                "moving the touching sheets apart would change the volume by more than 1e-10 of it"
            }
            TouchingKind::StillJoined => {
                "the touching sheets stay joined once rounded to f32 even moved apart (edges \
                 there are shorter than the file's precision)"
            }
        })
    }
}

/// Errors of the mesh crate.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum MeshError {
    /// A coordinate is NaN or infinite. How to fix: the file is corrupt or was written by a
    /// broken exporter; re-export it.
    #[error("vertex {vertex} has a non-finite coordinate {position:?}")]
    NonFinite {
        /// Vertex index.
        vertex: usize,
        /// Its position.
        position: [f64; 3],
    },
    /// A triangle refers to a vertex that does not exist.
    #[error(
        "triangle {triangle} refers to vertex {index}, but there are only {vertices} vertices"
    )]
    IndexOutOfRange {
        /// Triangle index.
        triangle: usize,
        /// The bad index.
        index: u32,
        /// Number of vertices.
        vertices: usize,
    },
    /// Face tags do not match the triangles.
    #[error("{tags} face tags for {triangles} triangles")]
    TagCount {
        /// Number of tags.
        tags: usize,
        /// Number of triangles.
        triangles: usize,
    },
    /// The mesh has more vertices than a `u32` index can address.
    #[error("mesh too large: {0} vertices exceed the u32 index range")]
    TooLarge(usize),
    /// More triangles than [`mesh::MAX_TRIANGLES`].
    #[error("mesh too large: {0} triangles exceed the limit of 2^29")]
    TooManyTriangles(usize),
    /// Sheets of a solid touch once rounded to `f32` and [`pinch::separate_touching`] could
    /// not move them apart. How to fix: the kind says what stops it; moving the cut (or the
    /// part) a little usually clears a contact the cut made.
    #[error("sheets touching near {} cannot be moved apart: {kind}", fmt_point(*at))]
    Touching {
        /// What stops the separation.
        kind: TouchingKind,
        /// Where (mm).
        at: [f64; 3],
    },
    /// A demo model name or parameter is wrong.
    #[error("{0}")]
    Demo(String),
}
