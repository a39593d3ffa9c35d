//! Recipes: one TOML file describes one product — input, repair, cutting sets, paint, layout,
//! outputs. `docs/recipe.md` documents every key.
//!
//! Reading ([`Recipe::from_toml_str`]) is strict: every table rejects unknown keys (the TOML
//! reader's message names the key path and the line), and [`Recipe::validate`] checks every
//! value, naming the key, the value and what is allowed. Writing ([`Recipe::to_toml_string`])
//! gives text that reads back to an equal recipe. Relative paths are relative to the recipe
//! file's folder ([`Recipe::base_dir`]). Parsing is linear in the text size.

use crate::palette::{color_help, Color, Palette};
use crate::DesignError;
use serde::de::{self, MapAccess, SeqAccess, Visitor};
use serde::ser::{SerializeMap, SerializeSeq};
use serde::{Deserialize, Deserializer, Serialize, Serializer};
use std::collections::BTreeMap;
use std::fmt;
use std::path::{Path, PathBuf};
use tessera_cut::{CutError, CutOptions, CutSet};
use tessera_repair::RepairOptions;

/// A whole recipe.
///
/// ```
/// use tessera_design::Recipe;
/// let r = Recipe::from_toml_str(
///     r#"
///     [input]
///     mesh = "demo:vase?segments=64"
///     [[cut]]
///     slabs = "z:5"
///     [paint]
///     palette = "bauhaus"
///     "#,
///     ".",
/// )
/// .unwrap();
/// assert_eq!(r.cut_sets().unwrap().len(), 1);
/// assert_eq!(Recipe::from_toml_str(&r.to_toml_string().unwrap(), ".").unwrap(), r);
/// ```
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Recipe {
    /// `[input]`: the model.
    pub input: InputSpec,
    /// `[repair]`: repair steps run before cutting (absent: the defaults).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub repair: Option<RepairOptions>,
    /// `[hollow]`: a Voronoi hollow-out carved before the cut (absent: none; see
    /// docs/voronoi/README.md).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub hollow: Option<HollowEntry>,
    /// `[[cut]]`: cutting sets in order (a later set cuts the pieces of the earlier ones).
    #[serde(default, rename = "cut", skip_serializing_if = "Vec::is_empty")]
    pub cuts: Vec<CutEntry>,
    /// `[cut_options]`.
    #[serde(default)]
    pub cut_options: CutOptionsSpec,
    /// `[[connectors]]`: dowels, plugs, keys or magnet pockets on the caps, each for every
    /// cutting set or for one (`set = N`); absent: none (see docs/connectors.md).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub connectors: Vec<tessera_connect::ConnectorSpec>,
    /// `[paint]`: palette, colouring rule, explicit colours, groups.
    #[serde(default)]
    pub paint: PaintSpec,
    /// `[layout]`: assembled, exploded or print plates.
    #[serde(default)]
    pub layout: LayoutSpec,
    /// `[output]`: where and how to write.
    #[serde(default)]
    pub output: OutputSpec,
    /// The folder relative paths are resolved against (the recipe file's folder). Not part of
    /// the file.
    #[serde(skip)]
    pub base_dir: PathBuf,
}

/// `[input]`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct InputSpec {
    /// A mesh file (STL, OBJ, PLY, OFF, 3MF; relative to the recipe's folder) or a demo model
    /// `demo:NAME?key=value&…`.
    pub mesh: String,
}

/// `[hollow]`: `voronoi = "count=60,rib=2,seed=3,keep=z<5"` carves a window through the wall
/// in every Voronoi cell of seeds on the surface and keeps the ribs between them
/// ([`tessera_cut::voronoi::hollow`]).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HollowEntry {
    /// The Voronoi hollow-out's keys (`count`, `rib`, `seed`, `keep`, `place`, `lloyd`,
    /// `density`, `seeds`).
    pub voronoi: String,
}

/// Where the input mesh comes from.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum InputSource {
    /// A demo model: the text after `demo:` (for `tessera_mesh::demo::build`).
    Demo(String),
    /// A file (already joined with the recipe's folder when relative).
    File(PathBuf),
}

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

fn is_unknown_kind(message: &str) -> bool {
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
    /// A cutting set that misses the model is a warning instead of an error (default false).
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

/// `paint.palette`: a built-in palette's name, or colours given inline.
#[derive(Clone, Debug, PartialEq)]
pub enum PaletteSpec {
    /// `palette = "bauhaus"`.
    Named(String),
    /// `palette = ["red", "#1b3a6b", { name = "sky", color = "#87ceeb" }]` or
    /// `palette = { sky = "#87ceeb", sand = "#e0c9a6" }`.
    Colors(Vec<ColorEntry>),
}

impl Default for PaletteSpec {
    fn default() -> Self {
        PaletteSpec::Named("filament-basic".into())
    }
}

/// One inline palette colour: a colour (base name or hex) and an optional name.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ColorEntry {
    /// The name used in file names and materials (default: derived from `color`).
    pub name: Option<String>,
    /// A base colour name or `#rgb` / `#rrggbb`.
    pub color: String,
}

impl Serialize for ColorEntry {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        match &self.name {
            None => s.serialize_str(&self.color),
            Some(n) => {
                let mut m = s.serialize_map(Some(2))?;
                m.serialize_entry("name", n)?;
                m.serialize_entry("color", &self.color)?;
                m.end()
            }
        }
    }
}

impl<'de> Deserialize<'de> for ColorEntry {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = ColorEntry;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str(
                    "a colour (\"red\", \"#1b3a6b\") or { name = \"sky\", color = \"#87ceeb\" }",
                )
            }
            fn visit_str<E: de::Error>(self, v: &str) -> Result<ColorEntry, E> {
                Ok(ColorEntry {
                    name: None,
                    color: v.to_string(),
                })
            }
            fn visit_map<A: MapAccess<'de>>(self, mut m: A) -> Result<ColorEntry, A::Error> {
                let mut name = None;
                let mut color = None;
                while let Some(k) = m.next_key::<String>()? {
                    match k.as_str() {
                        "name" => name = Some(m.next_value::<String>()?),
                        "color" | "colour" => color = Some(m.next_value::<String>()?),
                        other => return Err(de::Error::unknown_field(other, &["name", "color"])),
                    }
                }
                let color = color.ok_or_else(|| de::Error::missing_field("color"))?;
                Ok(ColorEntry { name, color })
            }
        }
        d.deserialize_any(V)
    }
}

impl Serialize for PaletteSpec {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        match self {
            PaletteSpec::Named(n) => s.serialize_str(n),
            PaletteSpec::Colors(c) => {
                let mut q = s.serialize_seq(Some(c.len()))?;
                for e in c {
                    q.serialize_element(e)?;
                }
                q.end()
            }
        }
    }
}

impl<'de> Deserialize<'de> for PaletteSpec {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = PaletteSpec;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str(
                    "a built-in palette name (\"bauhaus\"), an array of colours, or a table of name = colour",
                )
            }
            fn visit_str<E: de::Error>(self, v: &str) -> Result<PaletteSpec, E> {
                Ok(PaletteSpec::Named(v.to_string()))
            }
            fn visit_seq<A: SeqAccess<'de>>(self, mut q: A) -> Result<PaletteSpec, A::Error> {
                let mut out = Vec::new();
                while let Some(e) = q.next_element::<ColorEntry>()? {
                    out.push(e);
                }
                Ok(PaletteSpec::Colors(out))
            }
            fn visit_map<A: MapAccess<'de>>(self, mut m: A) -> Result<PaletteSpec, A::Error> {
                let mut out = Vec::new();
                while let Some((k, v)) = m.next_entry::<String, String>()? {
                    out.push(ColorEntry {
                        name: Some(k),
                        color: v,
                    });
                }
                Ok(PaletteSpec::Colors(out))
            }
        }
        d.deserialize_any(V)
    }
}

impl PaletteSpec {
    /// The palette this spec describes (built-in by name, or the inline colours, named
    /// `custom`).
    pub fn resolve(&self) -> Result<Palette, DesignError> {
        match self {
            PaletteSpec::Named(n) => Palette::builtin(n),
            PaletteSpec::Colors(entries) => {
                let mut colors = Vec::new();
                for (i, e) in entries.iter().enumerate() {
                    let key = format!("paint.palette[{}]", i + 1);
                    let mut c = Color::parse(&e.color).map_err(|_| DesignError::UnknownColor {
                        key: key.clone(),
                        value: e.color.clone(),
                        allowed: color_help(None),
                    })?;
                    if let Some(n) = &e.name {
                        c.name = n.clone();
                    }
                    colors.push(c);
                }
                Palette::new("custom", colors, "paint.palette")
            }
        }
    }
}

/// `paint.rule`: how pieces get their colours.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Rule {
    /// Piece `i` (1-based) gets palette colour `(i − 1) mod n`: cycle in cut order.
    #[default]
    Cycle,
    /// Pieces that share a cap never share a colour, with the fewest palette colours.
    #[serde(alias = "neighbours-differ")]
    NeighborsDiffer,
    /// Interpolate between two colours along an axis, by piece centroid (`[paint.gradient]`).
    Gradient,
    /// Only the colours given in `paint.pieces` and groups; every piece must get one.
    Explicit,
}

/// An axis (optionally reversed) for gradients.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub enum Axis {
    /// +x.
    #[serde(rename = "x")]
    X,
    /// +y.
    #[serde(rename = "y")]
    Y,
    /// +z (default).
    #[default]
    #[serde(rename = "z")]
    Z,
    /// −x.
    #[serde(rename = "-x")]
    NegX,
    /// −y.
    #[serde(rename = "-y")]
    NegY,
    /// −z.
    #[serde(rename = "-z")]
    NegZ,
}

impl Axis {
    /// The unit vector.
    pub fn vector(self) -> [f64; 3] {
        match self {
            Axis::X => [1.0, 0.0, 0.0],
            Axis::Y => [0.0, 1.0, 0.0],
            Axis::Z => [0.0, 0.0, 1.0],
            Axis::NegX => [-1.0, 0.0, 0.0],
            Axis::NegY => [0.0, -1.0, 0.0],
            Axis::NegZ => [0.0, 0.0, -1.0],
        }
    }
}

/// `paint.gradient`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GradientSpec {
    /// Direction of the gradient (`x`, `y`, `z`, `-x`, `-y`, `-z`; default `z`).
    #[serde(default)]
    pub axis: Axis,
    /// Colour at the lowest piece centroid (palette name, base name or hex).
    pub from: String,
    /// Colour at the highest piece centroid.
    pub to: String,
    /// Colours between `from` and `to`, evenly spaced in order (`via = ["white"]` makes
    /// red → white → blue). Default none: a straight blend.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub via: Vec<String>,
    /// Number of distinct colours (≥ 2). Absent: one colour per distinct centroid position.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub steps: Option<u32>,
}

/// `paint.groups`: how pieces not in a `[[paint.group]]` are grouped.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum GroupMode {
    /// One group per colour, named after the colour (default).
    #[default]
    #[serde(alias = "by-colour")]
    ByColor,
    /// Every piece in one group named `all`.
    Single,
    /// One group per piece, named `piece-001`, ….
    PerPiece,
}

/// One `[[paint.group]]`: a named set of pieces, optionally with one colour for all of them.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GroupSpec {
    /// Group name (letters, digits, `-`, `_`).
    pub name: String,
    /// Piece numbers (1-based).
    pub pieces: Vec<usize>,
    /// Colour of every piece of the group (overrides the rule; `paint.pieces` overrides this).
    #[serde(default, skip_serializing_if = "Option::is_none", alias = "colour")]
    pub color: Option<String>,
}

/// `[paint]`.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct PaintSpec {
    /// The palette (default `filament-basic`).
    pub palette: PaletteSpec,
    /// The colouring rule (default `cycle`).
    pub rule: Rule,
    /// Gradient settings (used by `rule = "gradient"`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub gradient: Option<GradientSpec>,
    /// Explicit colours: key a piece number (`"3"`) or range (`"4-6"`), value a colour.
    /// Overrides the rule and group colours.
    #[serde(skip_serializing_if = "BTreeMap::is_empty")]
    pub pieces: BTreeMap<String, String>,
    /// Automatic grouping of pieces not in a `[[paint.group]]` (default `by-color`).
    pub groups: GroupMode,
    /// Named groups (`[[paint.group]]`).
    #[serde(rename = "group", skip_serializing_if = "Vec::is_empty")]
    pub group: Vec<GroupSpec>,
    /// The colour budget: at most this many filaments (`max_colors`; default 4 with the
    /// default palette — what an AMS holds — and no limit when a palette is given).
    #[serde(
        skip_serializing_if = "Option::is_none",
        alias = "max_colours",
        alias = "max-colors"
    )]
    pub max_colors: Option<usize>,
}

/// The colour budget when neither `max_colors` nor a palette is given: an AMS unit's four
/// slots (an MMU3 holds five, an XL five heads).
pub const DEFAULT_MAX_COLORS: usize = 4;

impl PaintSpec {
    /// The colour budget in force: `max_colors`, else [`DEFAULT_MAX_COLORS`] with the default
    /// palette, else none (a palette given explicitly is the user's choice of colours).
    pub fn color_budget(&self) -> Option<usize> {
        match self.max_colors {
            Some(m) => Some(m),
            None if self.palette == PaletteSpec::default() => Some(DEFAULT_MAX_COLORS),
            None => None,
        }
    }

    /// The explicit per-piece colours of `paint.pieces`, expanded (piece number → colour
    /// text), in key order. Errors name the key.
    pub fn explicit_pieces(&self) -> Result<Vec<(usize, &str)>, DesignError> {
        let mut out: Vec<(usize, &str)> = Vec::new();
        for (k, v) in &self.pieces {
            let key = format!("paint.pieces.{k}");
            let (a, b) = parse_piece_key(k).ok_or_else(|| {
                DesignError::invalid(
                    &key,
                    format!("{v:?}"),
                    "keys of [paint.pieces] are piece numbers from 1 (\"3\") or ranges (\"4-6\")",
                )
            })?;
            for p in a..=b {
                if out.iter().any(|(q, _)| *q == p) {
                    return Err(DesignError::invalid(
                        &key,
                        format!("{v:?}"),
                        format!("piece {p} is given a colour twice in [paint.pieces]"),
                    ));
                }
                out.push((p, v.as_str()));
            }
        }
        out.sort_by_key(|(p, _)| *p);
        Ok(out)
    }
}

/// Most pieces a range key in `paint.pieces` may span.
const MAX_RANGE: usize = 100_000;

fn parse_piece_key(k: &str) -> Option<(usize, usize)> {
    let k = k.trim();
    let (a, b) = match k.split_once('-') {
        Some((a, b)) => (a.trim().parse().ok()?, b.trim().parse().ok()?),
        None => {
            let a: usize = k.parse().ok()?;
            (a, a)
        }
    };
    (a >= 1 && b >= a && b - a < MAX_RANGE).then_some((a, b))
}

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

impl Recipe {
    /// A recipe with defaults for everything but the input (what `tessera cut` starts from
    /// before `--save-recipe`).
    pub fn new(mesh: impl Into<String>) -> Recipe {
        Recipe {
            input: InputSpec { mesh: mesh.into() },
            repair: None,
            hollow: None,
            cuts: Vec::new(),
            cut_options: CutOptionsSpec::default(),
            connectors: Vec::new(),
            paint: PaintSpec::default(),
            layout: LayoutSpec::default(),
            output: OutputSpec::default(),
            base_dir: PathBuf::from("."),
        }
    }

    /// Parses and validates a recipe; relative paths will resolve against `base_dir`.
    pub fn from_toml_str(text: &str, base_dir: impl AsRef<Path>) -> Result<Recipe, DesignError> {
        Recipe::parse_named(text, base_dir, "recipe")
    }

    fn parse_named(
        text: &str,
        base_dir: impl AsRef<Path>,
        origin: &str,
    ) -> Result<Recipe, DesignError> {
        let mut r: Recipe = toml::from_str(text).map_err(|e| DesignError::Toml {
            origin: origin.to_string(),
            message: e.to_string().trim_end().to_string(),
        })?;
        r.base_dir = base_dir.as_ref().to_path_buf();
        if let Some(slicer) = r.output.slicer {
            let flavor_given = toml::from_str::<toml::Table>(text)
                .ok()
                .and_then(|t| t.get("output")?.get("flavor").cloned())
                .is_some();
            if flavor_given && r.output.flavor != Flavor::for_slicer(slicer) {
                return Err(DesignError::invalid(
                    "output.slicer",
                    format!("\"{}\"", slicer.name()),
                    "either output.slicer or output.flavor (output.slicer alone is enough)",
                ));
            }
            r.output.flavor = Flavor::for_slicer(slicer);
        }
        r.validate()?;
        Ok(r)
    }

    /// Reads, parses and validates a recipe file (relative paths resolve against its folder).
    pub fn from_file(path: impl AsRef<Path>) -> Result<Recipe, DesignError> {
        let path = path.as_ref();
        let text = std::fs::read_to_string(path).map_err(|e| DesignError::Io {
            path: path.display().to_string(),
            message: e.to_string(),
        })?;
        let base = match path.parent() {
            Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
            _ => PathBuf::from("."),
        };
        Recipe::parse_named(&text, base, &path.display().to_string())
    }

    /// The recipe as TOML text; [`Recipe::from_toml_str`] reads it back to an equal recipe
    /// (given the same base folder).
    pub fn to_toml_string(&self) -> Result<String, DesignError> {
        let text = toml::to_string(self).map_err(|e| DesignError::Toml {
            origin: "writing the recipe".into(),
            message: e.to_string(),
        })?;
        // One blank line before each table header (outside multi-line strings) for reading,
        // never two (the TOML writer puts one before some tables itself).
        let mut out = String::with_capacity(text.len() + 64);
        let mut in_string = false;
        let mut blank_before = true;
        for line in text.lines() {
            if !in_string {
                if line.trim().is_empty() {
                    if !blank_before {
                        out.push('\n');
                    }
                    blank_before = true;
                    continue;
                }
                if line.starts_with('[') && !blank_before {
                    out.push('\n');
                }
            }
            blank_before = false;
            let delimiters = line.matches("'''").count() + line.matches("\"\"\"").count();
            if delimiters & 1 == 1 {
                in_string = !in_string;
            }
            out.push_str(line);
            out.push('\n');
        }
        Ok(out)
    }

    /// Checks every value: input, cutting sets (parsed by the cutter; curved kinds the cutter
    /// does not know yet are passed through), cut options, palette, colours, piece numbers,
    /// groups, layout and output.
    pub fn validate(&self) -> Result<(), DesignError> {
        if self.input.mesh.trim().is_empty() {
            return Err(DesignError::invalid(
                "input.mesh",
                "\"\"",
                "a mesh file path or a demo model like \"demo:vase?segments=256\"",
            ));
        }
        if let Some(rep) = &self.repair {
            if let Some(t) = rep.weld_tolerance {
                if !(t.is_finite() && t >= 0.0) {
                    return Err(DesignError::invalid(
                        "repair.weld_tolerance",
                        t.to_string(),
                        "a distance in mm, zero or positive",
                    ));
                }
            }
        }
        self.hollow_spec()?;
        for (i, c) in self.cuts.iter().enumerate() {
            if let Err(e) = c.to_cut_set(i) {
                let pass = c.kind.is_curved()
                    && matches!(&e, DesignError::Cut { source: Some(b), .. } if matches!(b.as_ref(), CutError::Spec { message, .. } if is_unknown_kind(message)));
                if !pass {
                    return Err(e);
                }
                if c.text.trim().is_empty() {
                    return Err(DesignError::invalid(
                        format!("cut[{}].{}", i + 1, c.kind.key()),
                        "\"\"",
                        "a cutting-set spelling (see docs/recipe.md)",
                    ));
                }
            }
        }
        for (i, c) in self.connectors.iter().enumerate() {
            if let Err(e) = c.validate() {
                return Err(DesignError::invalid(
                    format!("connectors[{}]", i + 1),
                    format!("\"{}\"", c.spelling()),
                    e.to_string(),
                ));
            }
            if let Some(set) = c.set {
                if set == 0 || set as usize > self.cuts.len() {
                    return Err(DesignError::invalid(
                        format!("connectors[{}].set", i + 1),
                        set.to_string(),
                        format!(
                            "a cutting set number from 1 to {} (the [[cut]] tables in order)",
                            self.cuts.len()
                        ),
                    ));
                }
            }
        }
        let tol = self.cut_options.chord_tolerance;
        if !(tol.is_finite() && tol > 0.0) {
            return Err(DesignError::invalid(
                "cut_options.chord_tolerance",
                tol.to_string(),
                "a positive distance in mm (e.g. 0.05)",
            ));
        }
        self.validate_paint()?;
        self.layout.validate()?;
        self.validate_output()
    }

    fn validate_paint(&self) -> Result<(), DesignError> {
        let palette = self.paint.palette.resolve()?;
        for (p, c) in self.paint.explicit_pieces()? {
            palette.resolve(c, &format!("paint.pieces.{p}"))?;
        }
        if self.paint.max_colors == Some(0) {
            return Err(DesignError::invalid(
                "paint.max_colors",
                "0",
                "at least 1 (the number of filaments the printer holds)",
            ));
        }
        if let Some(g) = &self.paint.gradient {
            palette.resolve(&g.from, "paint.gradient.from")?;
            palette.resolve(&g.to, "paint.gradient.to")?;
            for (i, v) in g.via.iter().enumerate() {
                palette.resolve(v, &format!("paint.gradient.via[{}]", i + 1))?;
            }
            if let Some(s) = g.steps {
                if s < 2 {
                    return Err(DesignError::invalid(
                        "paint.gradient.steps",
                        s.to_string(),
                        "at least 2 (or leave it out for one colour per position)",
                    ));
                }
            }
        } else if self.paint.rule == Rule::Gradient {
            return Err(DesignError::invalid(
                "paint.rule",
                "\"gradient\"",
                "rule = \"gradient\" needs paint.gradient = { axis = \"z\", from = \"...\", to = \"...\" }",
            ));
        }
        let mut seen: Vec<usize> = Vec::new();
        for (i, g) in self.paint.group.iter().enumerate() {
            let key = format!("paint.group[{}]", i + 1);
            if !crate::palette::is_valid_name(&g.name.to_ascii_lowercase()) {
                return Err(DesignError::invalid(
                    format!("{key}.name"),
                    format!("{:?}", g.name),
                    "a group name of 1-40 letters, digits, '-' or '_'",
                ));
            }
            if self.paint.group[..i].iter().any(|h| h.name == g.name) {
                return Err(DesignError::invalid(
                    format!("{key}.name"),
                    format!("{:?}", g.name),
                    "group names must be unique",
                ));
            }
            if g.pieces.is_empty() {
                return Err(DesignError::invalid(
                    format!("{key}.pieces"),
                    "[]",
                    "at least one piece number (from 1)",
                ));
            }
            for &p in &g.pieces {
                if p == 0 {
                    return Err(DesignError::invalid(
                        format!("{key}.pieces"),
                        "0",
                        "piece numbers start at 1",
                    ));
                }
                if seen.contains(&p) {
                    return Err(DesignError::invalid(
                        format!("{key}.pieces"),
                        p.to_string(),
                        "each piece may be in one group only",
                    ));
                }
                seen.push(p);
            }
            if let Some(c) = &g.color {
                palette.resolve(c, &format!("{key}.color"))?;
            }
        }
        Ok(())
    }

    fn validate_output(&self) -> Result<(), DesignError> {
        let o = &self.output;
        if o.path.trim().is_empty() || OutputFormat::of_path(&o.path).is_none() {
            return Err(DesignError::invalid(
                "output.path",
                format!("{:?}", o.path),
                "a folder (per-piece STL) or a file ending in .3mf, .obj, .ply, .glb or .stl (not a \
                 picture, archive or text file)",
            ));
        }
        if !(o.density.is_finite() && o.density > 0.0 && o.density < 100.0) {
            return Err(DesignError::invalid(
                "output.density",
                o.density.to_string(),
                "a density in g/cm³ between 0 and 100 (PLA 1.24, PETG 1.27, ABS 1.04)",
            ));
        }
        Ok(())
    }

    /// Where the input comes from (file paths joined with the recipe's folder).
    pub fn input_source(&self) -> InputSource {
        let m = self.input.mesh.trim();
        match m.strip_prefix("demo:") {
            Some(d) => InputSource::Demo(d.to_string()),
            None => InputSource::File(self.resolve_path(m)),
        }
    }

    /// The output path, joined with the recipe's folder when relative.
    pub fn output_path(&self) -> PathBuf {
        self.resolve_path(&self.output.path)
    }

    /// The output format `output.path` asks for ([`OutputFormat::Folder`] if unknown, which
    /// [`Recipe::validate`] rejects).
    pub fn output_format(&self) -> OutputFormat {
        OutputFormat::of_path(&self.output.path).unwrap_or(OutputFormat::Folder)
    }

    fn resolve_path(&self, p: &str) -> PathBuf {
        let path = Path::new(p);
        if path.is_absolute() {
            path.to_path_buf()
        } else {
            self.base_dir.join(path)
        }
    }

    /// The cutting sets, parsed by [`CutSet::parse`]; an error names the `[[cut]]` entry
    /// (and says so when the cutter does not support a kind yet).
    pub fn cut_sets(&self) -> Result<Vec<CutSet>, DesignError> {
        self.cuts
            .iter()
            .enumerate()
            .map(|(i, c)| c.to_cut_set(i))
            .collect()
    }

    /// The hollow-out of `[hollow]`, parsed (`None` without one); an error names the key.
    pub fn hollow_spec(
        &self,
    ) -> Result<Option<tessera_cut::voronoi::hollow::HollowSpec>, DesignError> {
        let Some(h) = &self.hollow else {
            return Ok(None);
        };
        tessera_cut::voronoi::hollow::HollowSpec::parse(&h.voronoi)
            .map(Some)
            .map_err(|e| {
                let message = match &e {
                    tessera_cut::voronoi::hollow::HollowError::Spec { message, .. } => {
                        message.clone()
                    }
                    other => other.to_string(),
                };
                DesignError::invalid("hollow.voronoi", format!("{:?}", h.voronoi), message)
            })
    }

    /// The cutter's options.
    pub fn cut_options(&self) -> CutOptions {
        CutOptions {
            allow_open: self.cut_options.allow_open,
            allow_miss: self.cut_options.allow_miss,
            chord_tolerance: self.cut_options.chord_tolerance,
            ..CutOptions::default()
        }
    }

    /// The repair options (the defaults when `[repair]` is absent).
    pub fn repair_options(&self) -> RepairOptions {
        self.repair.clone().unwrap_or_default()
    }

    /// The palette of `[paint]`.
    pub fn palette(&self) -> Result<Palette, DesignError> {
        self.paint.palette.resolve()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn any_text() -> impl Strategy<Value = String> {
        proptest::string::string_regex("[ -~\n\t'\"\\\\é]{0,12}").unwrap()
    }

    fn any_recipe() -> impl Strategy<Value = Recipe> {
        let cuts = proptest::collection::vec((0usize..11, any_text()), 0..4);
        let palette = prop_oneof![
            any_text().prop_map(PaletteSpec::Named),
            proptest::collection::vec((proptest::option::of(any_text()), any_text()), 0..4)
                .prop_map(|v| PaletteSpec::Colors(
                    v.into_iter()
                        .map(|(name, color)| ColorEntry { name, color })
                        .collect()
                )),
        ];
        let pieces = proptest::collection::btree_map(any_text(), any_text(), 0..3);
        let groups = proptest::collection::vec(
            (
                any_text(),
                proptest::collection::vec(0usize..50, 0..4),
                proptest::option::of(any_text()),
            ),
            0..3,
        );
        let nums = (
            -1e6f64..1e6,
            -1e3f64..1e3,
            0.0f64..1e3,
            proptest::option::of(0.0f64..50.0),
        );
        let flags = (
            any::<bool>(),
            any::<bool>(),
            any::<bool>(),
            0usize..4,
            0usize..3,
            0usize..3,
        );
        (
            any_text(),
            cuts,
            palette,
            pieces,
            groups,
            nums,
            flags,
            proptest::option::of((any_text(), any_text(), proptest::option::of(0u32..9))),
        )
            .prop_map(|(mesh, cuts, palette, pieces, groups, nums, flags, grad)| {
                let mut r = Recipe::new(mesh);
                r.cuts = cuts
                    .into_iter()
                    .map(|(k, t)| CutEntry::new(CutKind::ALL[k], t))
                    .collect();
                r.paint.palette = palette;
                r.paint.pieces = pieces;
                r.paint.group = groups
                    .into_iter()
                    .map(|(name, pieces, color)| GroupSpec {
                        name,
                        pieces,
                        color,
                    })
                    .collect();
                r.paint.rule = [
                    Rule::Cycle,
                    Rule::NeighborsDiffer,
                    Rule::Gradient,
                    Rule::Explicit,
                ][flags.3];
                r.paint.groups =
                    [GroupMode::ByColor, GroupMode::Single, GroupMode::PerPiece][flags.4];
                r.paint.gradient = grad.map(|(from, to, steps)| GradientSpec {
                    axis: Axis::NegY,
                    from,
                    to,
                    via: Vec::new(),
                    steps,
                });
                r.layout.gap = nums.0;
                r.layout.margin = nums.1;
                r.layout.bed = [nums.2, nums.1, nums.0];
                r.layout.spacing = nums.3;
                r.layout.mode = [
                    LayoutMode::Assembled,
                    LayoutMode::Exploded,
                    LayoutMode::Plates,
                ][flags.5];
                r.cut_options.allow_open = flags.0;
                r.cut_options.allow_miss = flags.1;
                r.output.preview = flags.2;
                r.output.density = nums.2;
                r.repair = flags.0.then(|| RepairOptions {
                    fill_holes: Some(flags.3),
                    weld_tolerance: nums.3,
                    ..RepairOptions::default()
                });
                r
            })
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(64))]
        /// Writing then reading gives the same recipe, whatever the strings and numbers hold.
        #[test]
        fn toml_round_trip(r in any_recipe()) {
            let text = r.to_toml_string().unwrap();
            let mut back: Recipe = toml::from_str(&text).map_err(|e| TestCaseError::fail(format!("{e}\n{text}")))?;
            back.base_dir = r.base_dir.clone();
            prop_assert_eq!(back, r, "{}", text);
        }
    }

    fn parse(t: &str) -> Result<Recipe, DesignError> {
        Recipe::from_toml_str(t, "/base")
    }

    const MIN: &str = "[input]\nmesh = \"demo:cube\"\n";

    #[test]
    fn slicer_picks_the_flavour_and_the_default_is_universal() {
        // The bug: the default file was the standard flavour (PrusaSlicer: loose objects,
        // no extruders). The default is now the universal file.
        assert_eq!(parse(MIN).unwrap().output.flavor, Flavor::Prusa);
        for (s, f) in [
            ("prusa", Flavor::Prusa),
            ("bambu", Flavor::Standard),
            ("orca", Flavor::Standard),
            ("cura", Flavor::Standard),
            ("generic", Flavor::Standard),
        ] {
            let r = parse(&format!("{MIN}[output]\nslicer = \"{s}\"\n")).unwrap();
            assert_eq!(r.output.flavor, f, "{s}");
            assert_eq!(r.output.slicer.map(Slicer::name), Some(s));
        }
        let r = parse(&format!("{MIN}[output]\nflavor = \"universal\"\n")).unwrap();
        assert_eq!(r.output.flavor, Flavor::Prusa);
        // flavor keeps working; agreeing with slicer is fine, disagreeing is an error.
        let r = parse(&format!("{MIN}[output]\nflavor = \"standard\"\n")).unwrap();
        assert_eq!(r.output.flavor, Flavor::Standard);
        assert!(parse(&format!(
            "{MIN}[output]\nflavor = \"standard\"\nslicer = \"cura\"\n"
        ))
        .is_ok());
        let e = parse(&format!(
            "{MIN}[output]\nflavor = \"standard\"\nslicer = \"prusa\"\n"
        ))
        .unwrap_err()
        .to_string();
        assert!(e.contains("output.slicer"), "{e}");
        assert!(parse(&format!("{MIN}[output]\nslicer = \"simplify3d\"\n")).is_err());
    }

    #[test]
    fn minimal_defaults() {
        let r = parse(MIN).unwrap();
        assert_eq!(r.paint.rule, Rule::Cycle);
        assert_eq!(r.layout, LayoutSpec::default());
        assert_eq!(r.input_source(), InputSource::Demo("cube".into()));
        assert_eq!(r.output_path(), PathBuf::from("/base/out/model.3mf"));
        assert_eq!(r.output_format(), OutputFormat::ThreeMf);
        assert_eq!(r.repair_options(), RepairOptions::default());
    }

    #[test]
    fn relative_input_joins_base() {
        let r = parse("[input]\nmesh = \"models/a.stl\"\n").unwrap();
        assert_eq!(
            r.input_source(),
            InputSource::File(PathBuf::from("/base/models/a.stl"))
        );
        let r = parse("[input]\nmesh = \"/abs/a.stl\"\n").unwrap();
        assert_eq!(
            r.input_source(),
            InputSource::File(PathBuf::from("/abs/a.stl"))
        );
    }

    #[test]
    fn unknown_keys_are_named() {
        for (text, key) in [
            ("[input]\nmesh = \"a.stl\"\nmeshh = 1\n", "meshh"),
            (
                "[input]\nmesh = \"a.stl\"\n[paint]\npallete = \"x\"\n",
                "pallete",
            ),
            ("[input]\nmesh = \"a.stl\"\n[layout]\nbedd = 1\n", "bedd"),
            (
                "[input]\nmesh = \"a.stl\"\n[[cut]]\nslab = \"z:3\"\n",
                "slab",
            ),
            (
                "[input]\nmesh = \"a.stl\"\n[repair]\nweld_tol = 1\n",
                "weld_tol",
            ),
            ("[input]\nmesh = \"a.stl\"\n[extra]\n", "extra"),
        ] {
            let e = parse(text).unwrap_err().to_string();
            assert!(e.contains(key) && e.contains("line"), "{e}");
        }
    }

    #[test]
    fn cut_tables_take_one_key() {
        let e = parse(&format!(
            "{MIN}[[cut]]\nslabs = \"z:3\"\nradial = \"z:4\"\n"
        ))
        .unwrap_err()
        .to_string();
        assert!(
            e.contains("exactly one key") && e.contains("slabs, radial"),
            "{e}"
        );
        let e = parse(&format!("{MIN}[[cut]]\n")).unwrap_err().to_string();
        assert!(e.contains("exactly one key"), "{e}");
        let r = parse(&format!("{MIN}[[cut]]\nfit-bed = \"100,100,100\"\n")).unwrap();
        assert_eq!(r.cuts[0].kind, CutKind::FitBed);
    }

    #[test]
    fn bad_cut_text_names_entry() {
        let e = parse(&format!(
            "{MIN}[[cut]]\nslabs = \"z:3\"\n[[cut]]\nslabs = \"w:3\"\n"
        ))
        .unwrap_err()
        .to_string();
        assert!(e.contains("cut[2].slabs") && e.contains("w:3"), "{e}");
    }

    #[test]
    fn curved_kinds_parse_into_cut_sets() {
        for (k, v) in [
            ("cylinder", "z:r=10,20"),
            ("sphere", "0,0,20:r=15"),
            ("shells", "cylinder:z:4"),
            ("wave", "z:amplitude=2,wavelength=15"),
        ] {
            let r = parse(&format!("{MIN}[[cut]]\n{k} = \"{v}\"\n")).unwrap();
            assert_eq!(r.cut_sets().unwrap().len(), 1, "{k}");
        }
        assert!(parse(&format!("{MIN}[[cut]]\nwave = \" \"\n")).is_err());
        let e = parse(&format!("{MIN}[[cut]]\nwave = \"z:amplitude=2\"\n"))
            .unwrap_err()
            .to_string();
        assert!(e.contains("wavelength"), "{e}");
    }

    #[test]
    fn value_errors_name_key_value_and_allowed() {
        for (extra, key, value) in [
            ("[layout]\ngap = -1.0\n", "layout.gap", "-1"),
            ("[layout]\nmargin = 200.0\n", "layout.margin", "200"),
            ("[layout]\nbed = [0.0, 10.0, 10.0]\n", "layout.bed", "0.0"),
            ("[paint]\npalette = \"nope\"\n", "nope", "pastel"),
            ("[paint]\npalette = [\"#12\"]\n", "paint.palette[1]", "#12"),
            ("[paint]\npieces = { 3 = \"reddish\" }\n", "paint.pieces.3", "reddish"),
            ("[paint]\npieces = { x = \"red\" }\n", "paint.pieces.x", "piece numbers"),
            ("[paint]\nrule = \"gradient\"\n", "paint.rule", "gradient"),
            ("[paint]\nrule = \"random\"\n", "rule", "neighbors-differ"),
            ("[output]\nflavor = \"bambu\"\n", "flavor", "prusa"),
            ("[output]\npath = \"x.docx\"\n", "output.path", "x.docx"),
            ("[output]\ndensity = 0.0\n", "output.density", "0"),
            ("[cut_options]\nchord_tolerance = 0.0\n", "chord_tolerance", "0"),
            (
                "[[paint.group]]\nname = \"a\"\npieces = [1]\n[[paint.group]]\nname = \"b\"\npieces = [1]\n",
                "paint.group[2].pieces",
                "one group",
            ),
            (
                "[[paint.group]]\nname = \"a b\"\npieces = [1]\n",
                "paint.group[1].name",
                "a b",
            ),
        ] {
            let e = parse(&format!("{MIN}{extra}")).unwrap_err().to_string();
            assert!(e.contains(key) && e.contains(value), "{extra}: {e}");
        }
    }

    #[test]
    fn palette_forms() {
        let r = parse(&format!(
            "{MIN}[paint]\npalette = [\"red\", \"#1b3a6b\", {{ name = \"sky\", color = \"#87ceeb\" }}]\n"
        ))
        .unwrap();
        let p = r.palette().unwrap();
        assert_eq!(p.names(), vec!["red", "1b3a6b", "sky"]);
        let r = parse(&format!(
            "{MIN}[paint]\npalette = {{ zeta = \"#000\", alpha = \"#fff\" }}\n"
        ))
        .unwrap();
        assert_eq!(r.palette().unwrap().names(), vec!["zeta", "alpha"]);
        let e = parse(&format!("{MIN}[paint]\npalette = 3\n"))
            .unwrap_err()
            .to_string();
        assert!(e.contains("built-in palette name"), "{e}");
        assert!(parse(&format!("{MIN}[paint]\npalette = [\"red\", \"red\"]\n")).is_err());
    }

    #[test]
    fn piece_ranges() {
        let r = parse(&format!(
            "{MIN}[paint]\npieces = {{ \"2-4\" = \"red\", 7 = \"blue\" }}\n"
        ))
        .unwrap();
        let got: Vec<usize> = r
            .paint
            .explicit_pieces()
            .unwrap()
            .iter()
            .map(|x| x.0)
            .collect();
        assert_eq!(got, vec![2, 3, 4, 7]);
        assert!(parse(&format!(
            "{MIN}[paint]\npieces = {{ \"2-4\" = \"red\", 3 = \"blue\" }}\n"
        ))
        .is_err());
        assert!(parse(&format!("{MIN}[paint]\npieces = {{ \"0\" = \"red\" }}\n")).is_err());
        assert!(parse(&format!("{MIN}[paint]\npieces = {{ \"5-2\" = \"red\" }}\n")).is_err());
    }

    #[test]
    fn output_formats() {
        for (p, f) in [
            ("out", Some(OutputFormat::Folder)),
            ("out/", Some(OutputFormat::Folder)),
            ("a/b.3MF", Some(OutputFormat::ThreeMf)),
            ("x.obj", Some(OutputFormat::Obj)),
            ("x.ply", Some(OutputFormat::Ply)),
            ("x.glb", Some(OutputFormat::Glb)),
            ("x.stl", Some(OutputFormat::Stl)),
            ("x.zip", None),
            ("x.png", None),
            ("run.v2", Some(OutputFormat::Folder)),
            ("out/2026.12.22", Some(OutputFormat::Folder)),
        ] {
            assert_eq!(OutputFormat::of_path(p), f, "{p}");
        }
    }

    #[test]
    fn round_trip_full() {
        let text = r##"
[input]
mesh = "demo:vase?segments=64"
[repair]
fill_holes = 64
weld_tolerance = 0.001
[[cut]]
slabs = "z:5"
[[cut]]
radial = "z:6@15"
[[cut]]
sphere = "r=15,30"
[cut_options]
allow_open = true
chord_tolerance = 0.02
[paint]
palette = ["red", { name = "deep", color = "#1b3a6b" }]
rule = "neighbours-differ"
gradient = { axis = "-x", from = "red", to = "deep", via = ["#ffffff"], steps = 4 }
pieces = { 3 = "red", "5-6" = "#00f" }
groups = "per-piece"
[[paint.group]]
name = "base"
pieces = [1, 2]
color = "#123456"
[layout]
mode = "plates"
gap = 3.5
bed = [180.0, 180.0, 180.0]
margin = 2.0
spacing = 4.0
[output]
path = "out/vase.3mf"
flavor = "prusa"
preview = false
density = 1.27
"##;
        let r = parse(text).unwrap();
        assert_eq!(r.paint.rule, Rule::NeighborsDiffer);
        assert_eq!(r.paint.gradient.as_ref().unwrap().axis, Axis::NegX);
        assert_eq!(r.paint.gradient.as_ref().unwrap().via, ["#ffffff"]);
        assert_eq!(r.cuts.len(), 3);
        let out = r.to_toml_string().unwrap();
        let back = parse(&out).unwrap();
        assert_eq!(back, r, "{out}");
        // one blank line between tables, never two
        assert!(!out.contains("\n\n\n"), "{out}");
        assert!(out.contains("\n\n[paint]"), "{out}");
        let min = parse(MIN).unwrap();
        assert_eq!(parse(&min.to_toml_string().unwrap()).unwrap(), min);
    }
}
