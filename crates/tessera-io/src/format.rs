//! The mesh file formats ([`Format`]) and what reading a file gives ([`Loaded`]): the mesh
//! and what was learnt about the file. Plain data; the format modules produce it, the
//! dispatch in the crate root picks the module.

use std::path::Path;
use tessera_mesh::Mesh;

/// Extension of `name` (lower case, no dot).
pub(crate) fn extension(name: &str) -> String {
    std::path::Path::new(name)
        .extension()
        .map(|e| e.to_string_lossy().to_ascii_lowercase())
        .unwrap_or_default()
}

/// Mesh file formats.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Format {
    /// Binary STL.
    StlBinary,
    /// ASCII STL.
    StlAscii,
    /// Wavefront OBJ.
    Obj,
    /// PLY (the encoding is in [`Loaded::format`]).
    Ply,
    /// OFF.
    Off,
    /// 3MF.
    ThreeMf,
}

impl Format {
    /// Display name: "STL-binary", "STL-ascii", "OBJ", "PLY", "OFF", "3MF". [`Loaded::format`]
    /// refines PLY to "PLY-ascii", "PLY-binary_little_endian" or "PLY-binary_big_endian".
    pub fn name(self) -> &'static str {
        match self {
            Format::StlBinary => "STL-binary",
            Format::StlAscii => "STL-ascii",
            Format::Obj => "OBJ",
            Format::Ply => "PLY",
            Format::Off => "OFF",
            Format::ThreeMf => "3MF",
        }
    }

    /// The format written for a path's extension (`.stl`, `.obj`, `.ply`, `.off`, `.3mf`;
    /// case-insensitive), or `None`. `.stl` gives [`Format::StlBinary`].
    pub fn from_extension(path: &Path) -> Option<Format> {
        match extension(&path.to_string_lossy()).as_str() {
            "stl" => Some(Format::StlBinary),
            "obj" => Some(Format::Obj),
            "ply" => Some(Format::Ply),
            "off" => Some(Format::Off),
            "3mf" => Some(Format::ThreeMf),
            _ => None,
        }
    }
}

/// A mesh read from a file, with what was learnt about the file.
#[derive(Clone, Debug, PartialEq)]
pub struct Loaded {
    /// The mesh, not welded (unless [`ReadOptions::weld_exact`](crate::ReadOptions::weld_exact) was asked for STL).
    pub mesh: Mesh,
    /// Format name for reports: "STL-binary", "STL-ascii", "OBJ", "PLY-ascii",
    /// "PLY-binary_little_endian", "PLY-binary_big_endian", "OFF", "3MF".
    pub format: String,
    /// The format as an enum.
    pub kind: Format,
    /// Triangles in the input after polygon triangulation, before any repair.
    pub input_triangles: usize,
    /// Vertices as the file lists them, before any welding (for STL, every facet's corners:
    /// so `vertices_read - mesh.positions.len()` is what a weld while reading merged).
    pub vertices_read: usize,
    /// Quirks seen (e.g. "binary STL whose header starts with 'solid'", trailing bytes, zero
    /// normals, polygons triangulated).
    pub notes: Vec<String>,
}
