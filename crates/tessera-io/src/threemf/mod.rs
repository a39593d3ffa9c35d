//! 3MF reading and writing.
//!
//! **Writing** ([`write_3mf`]) produces one model of coloured parts in one of two [`Flavor`]s,
//! following the project's `shared/docs/3mf.md` (what the 3MF Core spec, PrusaSlicer, Bambu
//! Studio / OrcaSlicer and Cura need to open a file as *one object made of coloured parts*):
//!
//! - [`Flavor::Standard`] (Bambu Studio, OrcaSlicer, Cura, lib3mf, viewers): one mesh
//!   `<object>` per part with `pid`/`pindex` into a `<basematerials>` group (one `<base>` per
//!   distinct colour, `name` = colour name) and `cura:extruder_nr` (0-based slot) metadata, one
//!   `<components>` object referencing them with identity transforms, one build item, and
//!   `Metadata/model_settings.config` with each part's 1-based `extruder`.
//! - [`Flavor::Prusa`] (PrusaSlicer): all parts concatenated into ONE mesh object (each part a
//!   contiguous block of vertices and triangles, triangle `pid`/`p1` colours for viewers),
//!   `slic3rpe:Version3mf` = 1, and `Metadata/Slic3r_PE_model.config` with one
//!   `<volume firstid lastid>` per part carrying its `extruder`.
//!
//! Both: core namespace as the default namespace, the model at `/3D/3dmodel.model`,
//! `unit="millimeter"`, coordinates as the shortest decimal that round-trips `f32` (what every
//! consumer stores), a build item whose transform is a pure translation moving the model into
//! the positive octant resting on z = 0 (parts keep their relative placement exactly), no
//! thumbnail, no printer/project settings, `Application` = `Tessera-<version>`.
//!
//! **Reading** ([`read_3mf`], [`read_3mf_parts`]): the root model part named by the package's
//! StartPart relationship, mesh objects, `<components>` at any depth (also across model parts
//! through the Production extension's `p:path`), build items with their transforms, units,
//! colours (`basematerials`, `m:colorgroup`) and the slicers' side files
//! (`Slic3r_PE_model.config` volumes split a mesh into parts; extruders from
//! `model_settings.config`, `Slic3r_PE_model.config` or `cura:extruder_nr`).
//!
//! Invariants: written files are closed-form (every id defined before use, ids unique, each
//! part's triangles written in order so part `i` of the input is part `i` when read back);
//! the reader never panics on any input (bad zip/XML/numbers/references, cycles and
//! instancing explosions are errors). Complexity: O(triangles) for both directions.

mod read;
mod write;

pub use read::{read_3mf, read_3mf_parts, ThreeMfPart};
pub use write::{write_3mf, write_3mf_to_vec};

/// Which slicer family a 3MF file is laid out for (same geometry and colours in both).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum Flavor {
    /// One mesh object per part + one components object + `model_settings.config`
    /// (Bambu Studio, OrcaSlicer, Cura; the default).
    #[default]
    Standard,
    /// One mesh object with per-part triangle ranges in `Slic3r_PE_model.config` (PrusaSlicer).
    Prusa,
}

impl Flavor {
    /// The flavour's name as used on the command line (`standard`, `prusa`).
    pub fn name(self) -> &'static str {
        match self {
            Flavor::Standard => "standard",
            Flavor::Prusa => "prusa",
        }
    }
}

impl std::str::FromStr for Flavor {
    type Err = String;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s.trim().to_ascii_lowercase().as_str() {
            "standard" => Ok(Flavor::Standard),
            "prusa" => Ok(Flavor::Prusa),
            other => Err(format!(
                "unknown 3MF flavour \"{other}\": allowed are \"standard\" (Bambu Studio, \
                 OrcaSlicer, Cura) and \"prusa\" (PrusaSlicer)"
            )),
        }
    }
}

/// XML namespaces used by the writer and the reader.
pub(crate) mod ns {
    pub const CORE: &str = "http://schemas.microsoft.com/3dmanufacturing/core/2015/02";
    /// The pre-release core namespace of 3MF 0.9 files (still read by lib3mf).
    pub const CORE_2013: &str = "http://schemas.microsoft.com/3dmanufacturing/2013/01";
    pub const MATERIAL: &str = "http://schemas.microsoft.com/3dmanufacturing/material/2015/02";
    pub const PRODUCTION: &str = "http://schemas.microsoft.com/3dmanufacturing/production/2015/06";
    pub const SLIC3RPE: &str = "http://schemas.slic3r.org/3mf/2017/06";
    pub const CURA: &str = "http://software.ultimaker.com/xml/cura/3mf/2015/10";
    pub const START_PART: &str = "http://schemas.microsoft.com/3dmanufacturing/2013/01/3dmodel";
}

#[cfg(test)]
mod tests;
