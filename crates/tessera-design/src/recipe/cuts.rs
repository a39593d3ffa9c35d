//! `[[cut]]` and `[cut_options]`: the cutting sets, one table each with a single key naming
//! its kind (read and written through the same spelling as the command line), and the cut's
//! options.

use crate::DesignError;
use serde::de;
use serde::{Deserialize, Deserializer, Serialize, Serializer};
use tessera_cut::{CutError, CutSet};

/// The kinds of cutting set a `[[cut]]` table may hold (its single key).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum CutKind {
    /// `plane = "z=12.5"` or `"0,0,10:0,0.3,1"`.
    Plane,
    /// `slabs = "z:7"`.
    Slabs,
    /// `spacing = "z:5"` or `"z:5@2.5"`.
    Spacing,
    /// `offsets = "z:10,20,35"`.
    Offsets,
    /// `radial = "z:8"` or `"z:8@15"`.
    Radial,
    /// `grid = "x:3,y:2"`.
    Grid,
    /// `fit_bed = "180,180,180"` (also spelled `fit-bed`).
    FitBed,
    /// `cylinder = "z:r=10,20"` (curved; passed to the cutter as written).
    Cylinder,
    /// `sphere = "r=15,30"` (curved).
    Sphere,
    /// `shells = "cylinder:z:4"` (curved).
    Shells,
    /// `wave = "z:amplitude=2,wavelength=15"` (curved).
    Wave,
    /// `voronoi = "count=40,seed=7"` (3D Voronoi cells).
    Voronoi,
}

impl CutKind {
    /// Every kind, in documentation order.
    pub const ALL: [CutKind; 12] = [
        CutKind::Plane,
        CutKind::Slabs,
        CutKind::Spacing,
        CutKind::Offsets,
        CutKind::Radial,
        CutKind::Grid,
        CutKind::FitBed,
        CutKind::Cylinder,
        CutKind::Sphere,
        CutKind::Shells,
        CutKind::Wave,
        CutKind::Voronoi,
    ];

    /// The recipe key (`fit_bed` for [`CutKind::FitBed`]).
    pub fn key(self) -> &'static str {
        match self {
            CutKind::Plane => "plane",
            CutKind::Slabs => "slabs",
            CutKind::Spacing => "spacing",
            CutKind::Offsets => "offsets",
            CutKind::Radial => "radial",
            CutKind::Grid => "grid",
            CutKind::FitBed => "fit_bed",
            CutKind::Cylinder => "cylinder",
            CutKind::Sphere => "sphere",
            CutKind::Shells => "shells",
            CutKind::Wave => "wave",
            CutKind::Voronoi => "voronoi",
        }
    }

    /// The command-line option name (`fit-bed` for [`CutKind::FitBed`]), the `kind` given to
    /// [`CutSet::parse`].
    pub fn cli_name(self) -> &'static str {
        match self {
            CutKind::FitBed => "fit-bed",
            k => k.key(),
        }
    }

    /// A kind from its recipe key or option name (`fit_bed` and `fit-bed` both work).
    pub fn from_name(name: &str) -> Option<CutKind> {
        CutKind::ALL
            .into_iter()
            .find(|k| k.key() == name || k.cli_name() == name)
    }

    /// True for the curved surfaces (cylinder, sphere, shells, wave).
    pub fn is_curved(self) -> bool {
        matches!(
            self,
            CutKind::Cylinder | CutKind::Sphere | CutKind::Shells | CutKind::Wave
        )
    }
}

/// One `[[cut]]` table: exactly one key, its kind, with the same text as the command-line
/// option.
#[derive(Clone, Debug, PartialEq)]
pub struct CutEntry {
    /// Which kind of set.
    pub kind: CutKind,
    /// The spelling, e.g. `z:5`.
    pub text: String,
}

impl CutEntry {
    /// A cutting-set entry.
    pub fn new(kind: CutKind, text: impl Into<String>) -> CutEntry {
        CutEntry {
            kind,
            text: text.into(),
        }
    }

    /// Parses the entry with [`CutSet::parse`]. `index` (0-based) names the entry in errors
    /// (`cut[1].slabs`, 1-based as people count). A kind the cutter does not know yet gives an
    /// error saying so.
    pub fn to_cut_set(&self, index: usize) -> Result<CutSet, DesignError> {
        CutSet::parse(self.kind.cli_name(), &self.text).map_err(|e| self.error(index, e))
    }

    fn error(&self, index: usize, e: CutError) -> DesignError {
        let key = format!("cut[{}].{}", index + 1, self.kind.key());
        let message = match &e {
            CutError::Spec { message, .. } if is_unknown_kind(message) => format!(
                "the cutter in this build does not support '{}' cuts yet ({})",
                self.kind.key(),
                message
            ),
            CutError::Spec { message, .. } => message.clone(),
            other => other.to_string(),
        };
        DesignError::Cut {
            key,
            text: self.text.clone(),
            message,
            source: Some(Box::new(e)),
        }
    }
}

pub(super) fn is_unknown_kind(message: &str) -> bool {
    message.starts_with("unknown cutting option") || message.contains("unknown kind")
}

#[derive(Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawCut {
    #[serde(default, skip_serializing_if = "Option::is_none")]
    plane: Option<String>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    slabs: Option<String>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    spacing: Option<String>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    offsets: Option<String>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    radial: Option<String>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    grid: Option<String>,
    #[serde(default, alias = "fit-bed", skip_serializing_if = "Option::is_none")]
    fit_bed: Option<String>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    cylinder: Option<String>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    sphere: Option<String>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    shells: Option<String>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    wave: Option<String>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    voronoi: Option<String>,
}

impl RawCut {
    fn slots(&mut self) -> [(CutKind, &mut Option<String>); 12] {
        [
            (CutKind::Plane, &mut self.plane),
            (CutKind::Slabs, &mut self.slabs),
            (CutKind::Spacing, &mut self.spacing),
            (CutKind::Offsets, &mut self.offsets),
            (CutKind::Radial, &mut self.radial),
            (CutKind::Grid, &mut self.grid),
            (CutKind::FitBed, &mut self.fit_bed),
            (CutKind::Cylinder, &mut self.cylinder),
            (CutKind::Sphere, &mut self.sphere),
            (CutKind::Shells, &mut self.shells),
            (CutKind::Wave, &mut self.wave),
            (CutKind::Voronoi, &mut self.voronoi),
        ]
    }
}

impl Serialize for CutEntry {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let mut raw = RawCut::default();
        for (k, slot) in raw.slots() {
            if k == self.kind {
                *slot = Some(self.text.clone());
            }
        }
        raw.serialize(s)
    }
}

impl<'de> Deserialize<'de> for CutEntry {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let mut raw = RawCut::deserialize(d)?;
        let mut found: Vec<(CutKind, String)> = Vec::new();
        for (k, slot) in raw.slots() {
            if let Some(t) = slot.take() {
                found.push((k, t));
            }
        }
        let keys = CutKind::ALL.map(|k| k.key()).join(", ");
        match found.len() {
            1 => {
                let (kind, text) = found.remove(0);
                Ok(CutEntry { kind, text })
            }
            0 => Err(de::Error::custom(format!(
                "a [[cut]] table needs exactly one key, one of: {keys}"
            ))),
            _ => Err(de::Error::custom(format!(
                "a [[cut]] table takes exactly one key but has {} ({}); write one [[cut]] table per cutting set",
                found.len(),
                found.iter().map(|(k, _)| k.key()).collect::<Vec<_>>().join(", ")
            ))),
        }
    }
}

/// `[cut_options]`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct CutOptionsSpec {
    /// Cut an open or non-manifold mesh anyway, leaving holes (default false).
    pub allow_open: bool,
    /// A cutting set that misses the model entirely is a warning instead of an error (default
    /// false); surfaces of a set that miss while others of it cut are always only a warning.
    pub allow_miss: bool,
    /// Curved cuts: largest distance (mm) of a cap from the true surface (default 0.05).
    pub chord_tolerance: f64,
}

impl Default for CutOptionsSpec {
    fn default() -> Self {
        CutOptionsSpec {
            allow_open: false,
            allow_miss: false,
            chord_tolerance: 0.05,
        }
    }
}
