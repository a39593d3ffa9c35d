//! `[paint]`: palette (a named one or explicit colours), the colouring rule, explicit
//! colours per piece, groups and gradients.

use crate::palette::{color_help, Color, Palette};
use crate::DesignError;
use serde::de::{self, MapAccess, SeqAccess, Visitor};
use serde::ser::{SerializeMap, SerializeSeq};
use serde::{Deserialize, Deserializer, Serialize, Serializer};
use std::collections::BTreeMap;
use std::fmt;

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
