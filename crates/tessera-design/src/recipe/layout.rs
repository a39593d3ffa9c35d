//! `[layout]`: assembled, exploded or print plates, with their spacing and bed, and the
//! warnings a layout gives.

use crate::DesignError;
use serde::{Deserialize, Serialize};

/// `layout.mode`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum LayoutMode {
    /// Pieces where they were (multi-material printing in one go).
    #[default]
    Assembled,
    /// Pieces moved apart along their cut normals by `gap` (previews, assembly sheets).
    Exploded,
    /// Each piece on its largest flat cap, packed on beds, one set of plates per group.
    Plates,
}

/// `[layout]`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct LayoutSpec {
    /// The mode (default `assembled`).
    pub mode: LayoutMode,
    /// Exploded: distance (mm) between neighbouring pieces across each cut (default 8).
    pub gap: f64,
    /// Plates: bed size x, y and the printer's maximum height, in mm (default 220, 220, 250).
    pub bed: [f64; 3],
    /// Plates: free border (mm) along the bed's edges (default 5).
    pub margin: f64,
    /// Plates: least distance (mm) between two pieces (default: the margin).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub spacing: Option<f64>,
    /// Exploded: also write the print file exploded (default false: exploded is a picture,
    /// the print file is assembled; see [`LayoutSpec::for_print`]).
    #[serde(skip_serializing_if = "std::ops::Not::not")]
    pub print_exploded: bool,
}

impl Default for LayoutSpec {
    fn default() -> Self {
        LayoutSpec {
            mode: LayoutMode::Assembled,
            gap: 8.0,
            bed: [220.0, 220.0, 250.0],
            margin: 5.0,
            spacing: None,
            print_exploded: false,
        }
    }
}

/// Why a print file's layout is not the one asked for, or is one to think twice about.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum LayoutWarning {
    /// `mode = "exploded"` without `print_exploded`: previews are exploded, the print file
    /// assembled.
    ExplodedIsAPicture,
    /// `print_exploded = true`: the print file has pieces floating apart (they print as
    /// separate objects dropped to the bed, or with supports).
    ExplodedPrintFile,
}

impl std::fmt::Display for LayoutWarning {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            LayoutWarning::ExplodedIsAPicture => write!(
                f,
                "exploded is for pictures: the print file is assembled (to print it exploded \
                 anyway, ask for it: layout.print_exploded = true)"
            ),
            LayoutWarning::ExplodedPrintFile => write!(
                f,
                "the print file is exploded as asked: its pieces float apart, so a slicer \
                 drops them to the bed or needs supports"
            ),
        }
    }
}

impl LayoutSpec {
    /// The layout for the print file (3MF, STL, per-piece files) and what to tell the user:
    /// assembled and plates as they are; exploded becomes assembled (previews stay
    /// exploded) unless `print_exploded` asks for an exploded print file, with a warning
    /// either way.
    pub fn for_print(&self) -> (LayoutSpec, Option<LayoutWarning>) {
        match self.mode {
            LayoutMode::Exploded if !self.print_exploded => (
                LayoutSpec {
                    mode: LayoutMode::Assembled,
                    ..self.clone()
                },
                Some(LayoutWarning::ExplodedIsAPicture),
            ),
            LayoutMode::Exploded => (self.clone(), Some(LayoutWarning::ExplodedPrintFile)),
            _ => (self.clone(), None),
        }
    }

    /// The distance between pieces on a plate (`spacing`, or the margin).
    pub fn piece_spacing(&self) -> f64 {
        self.spacing.unwrap_or(self.margin)
    }

    /// Checks the values (finite, non-negative gap and margin, a bed with room inside the
    /// margins).
    pub fn validate(&self) -> Result<(), DesignError> {
        let num = |key: &str, v: f64| -> Result<(), DesignError> {
            if v.is_finite() && v >= 0.0 {
                Ok(())
            } else {
                Err(DesignError::invalid(
                    key,
                    v.to_string(),
                    "a distance in mm, zero or positive",
                ))
            }
        };
        num("layout.gap", self.gap)?;
        num("layout.margin", self.margin)?;
        if let Some(s) = self.spacing {
            num("layout.spacing", s)?;
        }
        let b = self.bed;
        if b.iter().any(|v| !(v.is_finite() && *v > 0.0)) {
            return Err(DesignError::invalid(
                "layout.bed",
                format!("{b:?}"),
                "three positive sizes in mm: [x, y, max height]",
            ));
        }
        if b[0] <= 2.0 * self.margin || b[1] <= 2.0 * self.margin {
            return Err(DesignError::invalid(
                "layout.margin",
                self.margin.to_string(),
                format!(
                    "a margin smaller than half the bed ({} x {} mm)",
                    b[0], b[1]
                ),
            ));
        }
        Ok(())
    }
}
