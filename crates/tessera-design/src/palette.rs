//! Named colours and palettes.
//!
//! A [`Color`] is a name (used in file names, 3MF materials and summaries) and an sRGB triple.
//! Colours are written as a base name (`red`, `sky`, … see [`BASE_COLORS`]), `#rgb` or
//! `#rrggbb`. A [`Palette`] is an ordered list of distinct colours: a built-in one
//! ([`Palette::builtin`], names in [`BUILTIN_PALETTES`]) or one given in the recipe.
//!
//! Guarantees: parsing never panics; every colour name is non-empty and made of lowercase
//! ASCII letters, digits, `-` and `_` (safe in file names); names are unique within a palette.
//! Look-ups are O(palette size + base colours).

use crate::DesignError;

/// A named sRGB colour.
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
pub struct Color {
    /// Name (lowercase, file-name safe).
    pub name: String,
    /// sRGB components.
    pub rgb: [u8; 3],
}

/// Base colour names accepted everywhere a colour is (CSS values where CSS has the name).
pub const BASE_COLORS: &[(&str, [u8; 3])] = &[
    ("red", [0xff, 0x00, 0x00]),
    ("dark-red", [0x8b, 0x00, 0x00]),
    ("maroon", [0x80, 0x00, 0x00]),
    ("crimson", [0xdc, 0x14, 0x3c]),
    ("coral", [0xff, 0x7f, 0x50]),
    ("salmon", [0xfa, 0x80, 0x72]),
    ("orange", [0xff, 0xa5, 0x00]),
    ("gold", [0xff, 0xd7, 0x00]),
    ("yellow", [0xff, 0xff, 0x00]),
    ("khaki", [0xf0, 0xe6, 0x8c]),
    ("beige", [0xf5, 0xf5, 0xdc]),
    ("tan", [0xd2, 0xb4, 0x8c]),
    ("brown", [0xa5, 0x2a, 0x2a]),
    ("chocolate", [0xd2, 0x69, 0x1e]),
    ("olive", [0x80, 0x80, 0x00]),
    ("lime", [0x00, 0xff, 0x00]),
    ("green", [0x00, 0x80, 0x00]),
    ("dark-green", [0x00, 0x64, 0x00]),
    ("mint", [0x98, 0xff, 0x98]),
    ("teal", [0x00, 0x80, 0x80]),
    ("turquoise", [0x40, 0xe0, 0xd0]),
    ("cyan", [0x00, 0xff, 0xff]),
    ("aqua", [0x00, 0xff, 0xff]),
    ("sky", [0x87, 0xce, 0xeb]),
    ("blue", [0x00, 0x00, 0xff]),
    ("navy", [0x00, 0x00, 0x80]),
    ("indigo", [0x4b, 0x00, 0x82]),
    ("purple", [0x80, 0x00, 0x80]),
    ("violet", [0xee, 0x82, 0xee]),
    ("lavender", [0xe6, 0xe6, 0xfa]),
    ("magenta", [0xff, 0x00, 0xff]),
    ("pink", [0xff, 0xc0, 0xcb]),
    ("white", [0xff, 0xff, 0xff]),
    ("ivory", [0xff, 0xff, 0xf0]),
    ("silver", [0xc0, 0xc0, 0xc0]),
    ("light-grey", [0xd3, 0xd3, 0xd3]),
    ("grey", [0x80, 0x80, 0x80]),
    ("gray", [0x80, 0x80, 0x80]),
    ("dark-grey", [0x40, 0x40, 0x40]),
    ("black", [0x00, 0x00, 0x00]),
];

type Builtin = (
    &'static str,
    &'static str,
    &'static [(&'static str, &'static str)],
);

/// The built-in palettes: name, one-line description, colours in order.
pub const BUILTIN_PALETTES: &[Builtin] = &[
    (
        "filament-basic",
        "common PLA filament colours (the default)",
        &[
            ("white", "#ffffff"),
            ("black", "#000000"),
            ("red", "#c12e1f"),
            ("blue", "#0a2989"),
            ("yellow", "#f4ee2a"),
            ("green", "#00ae42"),
            ("orange", "#ff6a13"),
            ("grey", "#8e9089"),
            ("purple", "#5e43b7"),
            ("brown", "#9d432c"),
        ],
    ),
    (
        "bauhaus",
        "primary red, yellow, blue with black and white",
        &[
            ("red", "#c1272d"),
            ("yellow", "#f2c100"),
            ("blue", "#1f4e9c"),
            ("black", "#1a1a1a"),
            ("white", "#f2f0eb"),
        ],
    ),
    (
        "pastel",
        "soft light tones",
        &[
            ("pink", "#f4b6c2"),
            ("mint", "#b5ead7"),
            ("lavender", "#c7ceea"),
            ("peach", "#ffdac1"),
            ("lemon", "#fff5ba"),
            ("sky", "#a0d8ef"),
        ],
    ),
    (
        "earth",
        "terracotta, ochre and greens",
        &[
            ("terracotta", "#c0583a"),
            ("ochre", "#cc8e35"),
            ("olive", "#6b7b3a"),
            ("sand", "#d8c3a5"),
            ("umber", "#5b3a29"),
            ("moss", "#4a5d23"),
        ],
    ),
    (
        "ocean",
        "navy to seafoam, with sand and coral",
        &[
            ("navy", "#0b2545"),
            ("teal", "#13837f"),
            ("aqua", "#5cc8d7"),
            ("seafoam", "#9fe2bf"),
            ("sand", "#e8d8b0"),
            ("coral", "#ff7f50"),
        ],
    ),
    (
        "rainbow",
        "the seven rainbow colours in order",
        &[
            ("red", "#e40303"),
            ("orange", "#ff8c00"),
            ("yellow", "#ffed00"),
            ("green", "#008026"),
            ("blue", "#004dff"),
            ("indigo", "#4b0082"),
            ("violet", "#750787"),
        ],
    ),
    (
        "mono",
        "white, black and greys",
        &[
            ("white", "#f5f5f5"),
            ("black", "#1a1a1a"),
            ("grey", "#8c8c8c"),
            ("light-grey", "#c8c8c8"),
            ("dark-grey", "#4d4d4d"),
        ],
    ),
];

/// Parses `#rgb` or `#rrggbb` (the `#` is required; case-insensitive).
///
/// ```
/// assert_eq!(tessera_design::palette::parse_hex("#f80"), Some([0xff, 0x88, 0x00]));
/// assert_eq!(tessera_design::palette::parse_hex("#1b3a6b"), Some([0x1b, 0x3a, 0x6b]));
/// assert_eq!(tessera_design::palette::parse_hex("1b3a6b"), None);
/// ```
pub fn parse_hex(text: &str) -> Option<[u8; 3]> {
    let h = text.trim().strip_prefix('#')?;
    if !h.bytes().all(|b| b.is_ascii_hexdigit()) {
        return None;
    }
    let d = |s: &str| u8::from_str_radix(s, 16).ok();
    match h.len() {
        3 => {
            let mut out = [0u8; 3];
            for (k, c) in h.chars().enumerate() {
                let v = d(&c.to_string())?;
                out[k] = v * 17;
            }
            Some(out)
        }
        6 => Some([d(&h[0..2])?, d(&h[2..4])?, d(&h[4..6])?]),
        _ => None,
    }
}

/// `#rrggbb` (lowercase) for an sRGB triple.
pub fn hex(rgb: [u8; 3]) -> String {
    format!("#{:02x}{:02x}{:02x}", rgb[0], rgb[1], rgb[2])
}

/// The sRGB value of a base colour name (case-insensitive; `_` and spaces count as `-`).
pub fn base_color(name: &str) -> Option<[u8; 3]> {
    let n = normalize_name(name);
    BASE_COLORS.iter().find(|(k, _)| *k == n).map(|(_, v)| *v)
}

fn normalize_name(name: &str) -> String {
    name.trim()
        .to_ascii_lowercase()
        .chars()
        .map(|c| if c == '_' || c == ' ' { '-' } else { c })
        .collect()
}

/// True if `name` can be a colour name: non-empty, at most 40 characters, lowercase ASCII
/// letters, digits, `-` and `_`.
pub fn is_valid_name(name: &str) -> bool {
    !name.is_empty()
        && name.len() <= 40
        && name
            .bytes()
            .all(|b| b.is_ascii_lowercase() || b.is_ascii_digit() || b == b'-' || b == b'_')
}

impl Color {
    /// A colour from a name and an sRGB triple (the name is not checked; see [`is_valid_name`]).
    pub fn new(name: impl Into<String>, rgb: [u8; 3]) -> Color {
        Color {
            name: name.into(),
            rgb,
        }
    }

    /// `#rrggbb`.
    pub fn hex(&self) -> String {
        hex(self.rgb)
    }

    /// Parses a base colour name or a hex code. A hex code is named after the base colour with
    /// exactly that value if there is one, otherwise after its digits (`#1b3a6b` → `1b3a6b`).
    ///
    /// ```
    /// use tessera_design::Color;
    /// assert_eq!(Color::parse("Red").unwrap(), Color::new("red", [255, 0, 0]));
    /// assert_eq!(Color::parse("#00f").unwrap().name, "blue");
    /// assert_eq!(Color::parse("#1b3a6b").unwrap().name, "1b3a6b");
    /// assert!(Color::parse("reddish").is_err());
    /// ```
    pub fn parse(text: &str) -> Result<Color, DesignError> {
        if let Some(rgb) = base_color(text) {
            return Ok(Color::new(normalize_name(text), rgb));
        }
        if let Some(rgb) = parse_hex(text) {
            return Ok(Color::new(name_for_rgb(rgb), rgb));
        }
        Err(DesignError::UnknownColor {
            key: "colour".into(),
            value: text.to_string(),
            allowed: color_help(None),
        })
    }

    /// Relative luminance in 0..=1 (for choosing outline and label colours).
    pub fn luminance(&self) -> f64 {
        let lin = |c: u8| {
            let c = c as f64 / 255.0;
            if c <= 0.04045 {
                c / 12.92
            } else {
                ((c + 0.055) / 1.055).powf(2.4)
            }
        };
        0.2126 * lin(self.rgb[0]) + 0.7152 * lin(self.rgb[1]) + 0.0722 * lin(self.rgb[2])
    }
}

/// The name given to a hex colour: the first base colour with that value, else its digits.
pub fn name_for_rgb(rgb: [u8; 3]) -> String {
    BASE_COLORS
        .iter()
        .find(|(_, v)| *v == rgb)
        .map(|(k, _)| k.to_string())
        .unwrap_or_else(|| hex(rgb)[1..].to_string())
}

/// What a colour may be, for error messages; lists the palette's names when given.
pub fn color_help(palette: Option<&Palette>) -> String {
    let base: Vec<&str> = BASE_COLORS.iter().map(|(k, _)| *k).collect();
    match palette {
        Some(p) if !p.colors.is_empty() => format!(
            "a colour of palette '{}' ({}), a base colour ({}), or #rgb / #rrggbb",
            p.name,
            p.names().join(", "),
            base.join(", ")
        ),
        _ => format!("a base colour ({}), or #rgb / #rrggbb", base.join(", ")),
    }
}

/// An ordered list of distinct named colours.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Palette {
    /// The palette's name (`custom` for palettes given inline).
    pub name: String,
    /// The colours in order (cycle order, and the order "neighbours differ" uses them).
    pub colors: Vec<Color>,
}

impl Palette {
    /// A built-in palette by name (case-insensitive).
    ///
    /// ```
    /// let p = tessera_design::Palette::builtin("bauhaus").unwrap();
    /// assert_eq!(p.colors[0].name, "red");
    /// assert!(tessera_design::Palette::builtin("nope").is_err());
    /// ```
    pub fn builtin(name: &str) -> Result<Palette, DesignError> {
        let n = normalize_name(name);
        let (pname, _, cols) = BUILTIN_PALETTES
            .iter()
            .find(|(k, _, _)| *k == n)
            .ok_or_else(|| DesignError::UnknownPalette {
                name: name.to_string(),
                allowed: Palette::builtin_names().join(", "),
            })?;
        let colors = cols
            .iter()
            .filter_map(|(k, h)| parse_hex(h).map(|rgb| Color::new(*k, rgb)))
            .collect();
        Ok(Palette {
            name: pname.to_string(),
            colors,
        })
    }

    /// Names of the built-in palettes.
    pub fn builtin_names() -> Vec<&'static str> {
        BUILTIN_PALETTES.iter().map(|(k, _, _)| *k).collect()
    }

    /// A palette from colours; checks names (valid, unique) and that it is not empty.
    /// `key` names the recipe key in errors.
    pub fn new(name: &str, colors: Vec<Color>, key: &str) -> Result<Palette, DesignError> {
        if colors.is_empty() {
            return Err(DesignError::invalid(
                key,
                "[]",
                "a palette needs at least one colour",
            ));
        }
        for (i, c) in colors.iter().enumerate() {
            if !is_valid_name(&c.name) {
                return Err(DesignError::invalid(
                    format!("{key}[{}].name", i + 1),
                    format!("{:?}", c.name),
                    "a colour name of 1-40 lowercase letters, digits, '-' or '_'",
                ));
            }
            if colors[..i].iter().any(|d| d.name == c.name) {
                return Err(DesignError::invalid(
                    format!("{key}[{}].name", i + 1),
                    format!("{:?}", c.name),
                    "colour names must be unique within a palette",
                ));
            }
        }
        Ok(Palette {
            name: name.to_string(),
            colors,
        })
    }

    /// The colour names in order.
    pub fn names(&self) -> Vec<&str> {
        self.colors.iter().map(|c| c.name.as_str()).collect()
    }

    /// Number of colours.
    pub fn len(&self) -> usize {
        self.colors.len()
    }

    /// True if the palette has no colour.
    pub fn is_empty(&self) -> bool {
        self.colors.is_empty()
    }

    /// The colour with this name, if in the palette.
    pub fn get(&self, name: &str) -> Option<&Color> {
        let n = normalize_name(name);
        self.colors.iter().find(|c| c.name == n)
    }

    /// Index of the palette colour with this sRGB value, if any.
    pub fn index_of_rgb(&self, rgb: [u8; 3]) -> Option<usize> {
        self.colors.iter().position(|c| c.rgb == rgb)
    }

    /// Resolves a colour reference: a palette colour's name first, then a base colour name,
    /// then a hex code (named after the palette colour with that value, if any). `key` names
    /// the recipe key in errors.
    ///
    /// ```
    /// let p = tessera_design::Palette::builtin("bauhaus").unwrap();
    /// assert_eq!(p.resolve("red", "k").unwrap().rgb, [0xc1, 0x27, 0x2d]); // the palette's red
    /// assert_eq!(p.resolve("pink", "k").unwrap().rgb, [0xff, 0xc0, 0xcb]); // a base colour
    /// assert_eq!(p.resolve("#1f4e9c", "k").unwrap().name, "blue");       // named from the palette
    /// ```
    pub fn resolve(&self, text: &str, key: &str) -> Result<Color, DesignError> {
        if let Some(c) = self.get(text) {
            return Ok(c.clone());
        }
        if let Some(rgb) = parse_hex(text) {
            if let Some(i) = self.index_of_rgb(rgb) {
                return Ok(self.colors[i].clone());
            }
            return Ok(Color::new(name_for_rgb(rgb), rgb));
        }
        if let Some(rgb) = base_color(text) {
            return Ok(Color::new(normalize_name(text), rgb));
        }
        Err(DesignError::UnknownColor {
            key: key.to_string(),
            value: text.to_string(),
            allowed: color_help(Some(self)),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hex_forms() {
        assert_eq!(parse_hex("#FFF"), Some([255, 255, 255]));
        assert_eq!(parse_hex("#000000"), Some([0, 0, 0]));
        for bad in ["#ff", "#fffff", "#ggg", "fff", "#", "#ff00001", "#+ff"] {
            assert_eq!(parse_hex(bad), None, "{bad}");
        }
        assert_eq!(hex([0x1b, 0x3a, 0x6b]), "#1b3a6b");
    }

    #[test]
    fn builtins_are_valid_and_distinct() {
        for name in Palette::builtin_names() {
            let p = Palette::builtin(name).unwrap();
            assert_eq!(
                p.colors.len(),
                BUILTIN_PALETTES
                    .iter()
                    .find(|b| b.0 == name)
                    .unwrap()
                    .2
                    .len(),
                "{name}: a colour failed to parse"
            );
            let again = Palette::new(name, p.colors.clone(), "p").unwrap();
            assert_eq!(again, p);
            for (i, c) in p.colors.iter().enumerate() {
                assert!(
                    p.colors[..i].iter().all(|d| d.rgb != c.rgb),
                    "{name}: duplicate value"
                );
            }
        }
        let e = Palette::builtin("bauhau").unwrap_err().to_string();
        assert!(e.contains("bauhau") && e.contains("pastel"), "{e}");
    }

    #[test]
    fn base_names_are_valid() {
        for (k, _) in BASE_COLORS {
            assert!(is_valid_name(k), "{k}");
        }
        assert_eq!(base_color("Light Grey"), Some([0xd3, 0xd3, 0xd3]));
        assert_eq!(base_color("gray"), base_color("grey"));
    }

    #[test]
    fn resolve_errors_list_choices() {
        let p = Palette::builtin("pastel").unwrap();
        let e = p.resolve("blu", "paint.pieces.3").unwrap_err().to_string();
        assert!(
            e.contains("paint.pieces.3") && e.contains("'blu'") && e.contains("mint"),
            "{e}"
        );
    }

    #[test]
    fn palette_new_rejects_bad_names() {
        let c = |n: &str| Color::new(n, [1, 2, 3]);
        assert!(Palette::new("x", vec![], "k").is_err());
        assert!(Palette::new("x", vec![c("Red")], "k").is_err());
        assert!(Palette::new("x", vec![c("a/b")], "k").is_err());
        assert!(Palette::new("x", vec![c("a"), c("a")], "k").is_err());
        assert!(Palette::new("x", vec![c("a"), c("b")], "k").is_ok());
    }
}
