//! 3MF reading and writing.
//!
//! **Writing** ([`write_3mf`]) produces one model of coloured parts in one of two [`Flavor`]s
//! ([`write_3mf_objects`] / [`write_3mf_plates`]: several objects, e.g. one per piece on
//! plates placed apart),
//! following the project's `shared/docs/3mf.md` (what the 3MF Core spec, PrusaSlicer, Bambu
//! Studio / OrcaSlicer and Cura need to open a file as *one object made of coloured parts*):
//!
//! - [`Flavor::Universal`] (the default; PrusaSlicer, Bambu Studio, OrcaSlicer): the PrusaSlicer
//!   layout below with `Application` = `Tessera-<version> (PrusaSlicer 3MF layout)`; Bambu
//!   Studio and OrcaSlicer send a file whose text after the `Application` metadata contains
//!   "PrusaSlicer" to their PrusaSlicer importer, which reads the same volumes and extruders.
//! - [`Flavor::Standard`] (Bambu Studio, OrcaSlicer, Cura, lib3mf, viewers): one mesh
//!   `<object>` per part with `pid`/`pindex` into a `<basematerials>` group (one `<base>` per
//!   distinct colour, `name` = colour name) and `cura:extruder_nr` (0-based slot) metadata, one
//!   `<components>` object referencing them with identity transforms, one build item, and
//!   `Metadata/model_settings.config` with each part's 1-based `extruder`.
//! - PrusaSlicer layout (of [`Flavor::Universal`]): all parts concatenated into ONE mesh object (each part a
//!   contiguous block of vertices and triangles, triangle `pid`/`p1` colours for viewers),
//!   `slic3rpe:Version3mf` = 1, and `Metadata/Slic3r_PE_model.config` with one
//!   `<volume firstid lastid>` per part carrying its `extruder`.
//!
//! Both: core namespace as the default namespace, the model at `/3D/3dmodel.model`,
//! `unit="millimeter"`, coordinates as the shortest decimal that round-trips `f32` (what every
//! consumer stores), a build item whose transform is a pure translation moving the model into
//! the positive octant resting on z = 0 (parts keep their relative placement exactly), no
//! thumbnail, no printer/project settings, `Application` = `Tessera-<version>` (standard).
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
pub use write::{
    plate_origin, write_3mf, write_3mf_objects, write_3mf_objects_to_vec, write_3mf_plates,
    write_3mf_to_vec, ThreeMfObject,
};

/// Which 3MF layout a file is written in (same geometry and colours in all of them).
///
/// See `docs/slicers.md` for the evidence (the slicers' importers, by file and function).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum Flavor {
    /// The default: PrusaSlicer's layout (one mesh object per object, its parts as triangle
    /// ranges with an `extruder` each in `Metadata/Slic3r_PE_model.config`) with an
    /// `Application` text naming that layout, which makes Bambu Studio and OrcaSlicer (and
    /// their forks) load the file with their PrusaSlicer importer: one object of parts with one
    /// filament per part in PrusaSlicer, Bambu Studio and OrcaSlicer. Cura sees one part.
    #[default]
    Universal,
    /// One mesh object per part + one components object + `model_settings.config` and
    /// `cura:extruder_nr` (Bambu Studio's and OrcaSlicer's native layout, Cura, lib3mf,
    /// viewers). PrusaSlicer sees one object per part.
    Standard,
}

#[allow(non_upper_case_globals)]
impl Flavor {
    /// The old name of [`Flavor::Universal`] (`--flavor prusa`): the same file.
    pub const Prusa: Flavor = Flavor::Universal;

    /// The flavour's name as used on the command line (`universal`, `standard`).
    pub fn name(self) -> &'static str {
        match self {
            Flavor::Universal => "universal",
            Flavor::Standard => "standard",
        }
    }

    /// The slicers that open a file of this flavour as one object of parts with one
    /// filament / extruder per part.
    pub fn slicers(self) -> &'static [Slicer] {
        match self {
            Flavor::Universal => &[Slicer::Prusa, Slicer::Bambu, Slicer::Orca],
            Flavor::Standard => &[Slicer::Bambu, Slicer::Orca, Slicer::Cura],
        }
    }
}

impl std::str::FromStr for Flavor {
    type Err = String;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s.trim().to_ascii_lowercase().as_str() {
            "universal" | "prusa" => Ok(Flavor::Universal),
            "standard" => Ok(Flavor::Standard),
            other => Err(format!(
                "unknown 3MF flavour \"{other}\": allowed are \"universal\" (PrusaSlicer, \
                 Bambu Studio, OrcaSlicer; the default; \"prusa\" is the same) and \"standard\" \
                 (Bambu Studio, OrcaSlicer, Cura)"
            )),
        }
    }
}

/// The slicer a 3MF is meant for (`--slicer`, `output.slicer`): picks the [`Flavor`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Slicer {
    /// PrusaSlicer (2.4 and later read the Slic3r_PE_model.config volumes).
    Prusa,
    /// Bambu Studio.
    Bambu,
    /// OrcaSlicer (and its forks).
    Orca,
    /// UltiMaker Cura.
    Cura,
    /// Any spec-following 3MF reader (lib3mf, viewers).
    Generic,
}

impl Slicer {
    /// All slicers, in the order of the command line help.
    pub const ALL: [Slicer; 5] = [
        Slicer::Prusa,
        Slicer::Bambu,
        Slicer::Orca,
        Slicer::Cura,
        Slicer::Generic,
    ];

    /// The command-line spelling (`prusa`, `bambu`, `orca`, `cura`, `generic`).
    pub fn name(self) -> &'static str {
        match self {
            Slicer::Prusa => "prusa",
            Slicer::Bambu => "bambu",
            Slicer::Orca => "orca",
            Slicer::Cura => "cura",
            Slicer::Generic => "generic",
        }
    }

    /// Every command-line spelling, in the order of [`Slicer::ALL`].
    pub fn names() -> [&'static str; 5] {
        Slicer::ALL.map(Slicer::name)
    }

    /// The program's name for people.
    pub fn display(self) -> &'static str {
        match self {
            Slicer::Prusa => "PrusaSlicer",
            Slicer::Bambu => "Bambu Studio",
            Slicer::Orca => "OrcaSlicer",
            Slicer::Cura => "Cura",
            Slicer::Generic => "other 3MF readers",
        }
    }

    /// The flavour written for this slicer. PrusaSlicer gets the universal file (Bambu
    /// Studio and OrcaSlicer read it too); Bambu Studio and OrcaSlicer get their own native
    /// layout, which Cura and plain 3MF readers read as well.
    pub fn flavor(self) -> Flavor {
        match self {
            Slicer::Prusa => Flavor::Universal,
            Slicer::Bambu | Slicer::Orca | Slicer::Cura | Slicer::Generic => Flavor::Standard,
        }
    }
}

impl std::str::FromStr for Slicer {
    type Err = String;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        let t = s.trim().to_ascii_lowercase();
        let t = t.as_str();
        Ok(match t {
            "prusa" | "prusaslicer" => Slicer::Prusa,
            "bambu" | "bambustudio" | "bambu-studio" => Slicer::Bambu,
            "orca" | "orcaslicer" => Slicer::Orca,
            "cura" => Slicer::Cura,
            "generic" => Slicer::Generic,
            _ => {
                return Err(format!(
                    "unknown slicer \"{t}\": allowed are {}",
                    Slicer::names().join(", ")
                ))
            }
        })
    }
}

/// The one line to tell the user which slicers a 3MF of `flavor` is for and how to get a
/// file for the others. `how` spells the choice the way the user can type it: `"--slicer"`
/// on the command line, `"output.slicer ="` in a recipe.
///
/// ```
/// use tessera_io::threemf::{slicer_hint, Flavor};
/// assert_eq!(
///     slicer_hint(Flavor::Universal, "--slicer"),
///     "this 3MF opens as one object with a filament per part in PrusaSlicer, Bambu Studio \
///      and OrcaSlicer; for Cura use --slicer cura"
/// );
/// assert!(slicer_hint(Flavor::Standard, "output.slicer =").ends_with(
///     "for PrusaSlicer use output.slicer = \"prusa\""));
/// ```
pub fn slicer_hint(flavor: Flavor, how: &str) -> String {
    let names: Vec<&str> = flavor.slicers().iter().map(|s| s.display()).collect();
    let list = match names.as_slice() {
        [] => String::new(),
        [a] => a.to_string(),
        [init @ .., last] => format!("{} and {last}", init.join(", ")),
    };
    let other = match flavor {
        Flavor::Universal => Slicer::Cura,
        Flavor::Standard => Slicer::Prusa,
    };
    let choice = if how.trim_end().ends_with('=') {
        format!("{} \"{}\"", how.trim_end(), other.name())
    } else {
        format!("{how} {}", other.name())
    };
    format!(
        "this 3MF opens as one object with a filament per part in {list}; for {} use {choice}",
        other.display()
    )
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
