//! `[output]`: the path, the format (3MF flavour / slicer, STL folder, OBJ, PLY, GLB) and
//! previews.

use serde::{Deserialize, Serialize};
use std::path::Path;

/// `output.flavor`: the 3MF dialect.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Flavor {
    /// Bambu Studio, OrcaSlicer, Cura: one object per piece plus an assembly.
    Standard,
    /// The universal file (default; `"universal"` is the same): PrusaSlicer's layout, one
    /// object with per-piece volumes and extruders, which Bambu Studio and OrcaSlicer read
    /// too (see docs/slicers.md).
    #[default]
    #[serde(alias = "universal")]
    Prusa,
}

/// `output.slicer`: the slicer the 3MF is for (tessera-io's list); picks [`Flavor`] (see
/// [`Flavor::for_slicer`]).
pub use tessera_io::threemf::Slicer;

impl Flavor {
    /// The flavour written for a slicer: the recipe's name for tessera-io's choice.
    pub fn for_slicer(slicer: Slicer) -> Flavor {
        match slicer.flavor() {
            tessera_io::threemf::Flavor::Universal => Flavor::Prusa,
            tessera_io::threemf::Flavor::Standard => Flavor::Standard,
        }
    }
}

/// What `output.path` asks for, by its form.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum OutputFormat {
    /// A folder (no extension, or a trailing `/`): per-piece STL files.
    Folder,
    /// `.3mf`.
    ThreeMf,
    /// `.obj` (with an `.mtl`).
    Obj,
    /// `.ply` (face colours).
    Ply,
    /// `.glb` (binary glTF).
    Glb,
    /// `.stl`: one file with every piece (no colours).
    Stl,
}

impl OutputFormat {
    /// The format for an output path: by extension (case-insensitive), a folder otherwise.
    /// `None` for an extension that is not a known format.
    pub fn of_path(path: &str) -> Option<OutputFormat> {
        if path.ends_with('/') || path.ends_with('\\') {
            return Some(OutputFormat::Folder);
        }
        let ext = Path::new(path)
            .extension()
            .map(|e| e.to_string_lossy().to_ascii_lowercase());
        match ext.as_deref() {
            None => Some(OutputFormat::Folder),
            Some("3mf") => Some(OutputFormat::ThreeMf),
            Some("obj") => Some(OutputFormat::Obj),
            Some("ply") => Some(OutputFormat::Ply),
            Some("glb") => Some(OutputFormat::Glb),
            Some("stl") => Some(OutputFormat::Stl),
            // `-o run.v2` is a folder named so, not an unknown file type; image and other
            // well-known file extensions stay errors (they would never be a folder on purpose).
            Some(
                "png" | "jpg" | "jpeg" | "svg" | "gif" | "webp" | "json" | "toml" | "zip" | "txt"
                | "md" | "csv" | "xml" | "html" | "pdf" | "doc" | "docx" | "gcode" | "bgcode"
                | "step" | "stp" | "off" | "amf",
            ) => None,
            Some(_) => Some(OutputFormat::Folder),
        }
    }
}

/// `[output]`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct OutputSpec {
    /// Output file or folder, relative to the recipe's folder (default `out/model.3mf`).
    pub path: String,
    /// 3MF flavour (default `prusa`, the universal file); `slicer` sets it when given.
    pub flavor: Flavor,
    /// The slicer the 3MF is for (`prusa`, `bambu`, `orca`, `cura`, `generic`); sets
    /// `flavor`. Not given: the universal file (PrusaSlicer, Bambu Studio, OrcaSlicer).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub slicer: Option<Slicer>,
    /// Write `preview.png` beside the output (default true).
    pub preview: bool,
    /// Filament density in g/cm³ for the mass estimate (default 1.24, PLA).
    pub density: f64,
}

impl Default for OutputSpec {
    fn default() -> Self {
        OutputSpec {
            path: "out/model.3mf".into(),
            flavor: Flavor::Prusa,
            slicer: None,
            preview: true,
            density: 1.24,
        }
    }
}
