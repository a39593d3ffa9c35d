//! Recipes: one TOML file describes one product — input, repair, cutting sets, paint, layout,
//! outputs. `docs/recipe.md` documents every key.
//!
//! Reading ([`Recipe::from_toml_str`]) is strict: every table rejects unknown keys (the TOML
//! reader's message names the key path and the line), and [`Recipe::validate`] checks every
//! value, naming the key, the value and what is allowed. Writing ([`Recipe::to_toml_string`])
//! gives text that reads back to an equal recipe. Relative paths are relative to the recipe
//! file's folder ([`Recipe::base_dir`]). Parsing is linear in the text size.

//!
//! The sections, one module each: `input` (`[input]`), `hollow` (`[hollow]`), `cuts`
//! (`[[cut]]`, `[cut_options]`),
//! `paint` (`[paint]`), `layout` (`[layout]`), `output` (`[output]`); `[repair]` is
//! [`RepairOptions`] and `[[connectors]]` [`tessera_connect::ConnectorSpec`]. This module
//! holds the whole [`Recipe`]: reading, writing, validation and the accessors the pipeline
//! uses.

mod cuts;
mod hollow;
mod input;
mod layout;
mod output;
mod paint;

use cuts::is_unknown_kind;
pub use cuts::{CutEntry, CutKind, CutOptionsSpec};
pub use hollow::HollowEntry;
pub use input::{InputSource, InputSpec};
pub use layout::{LayoutMode, LayoutSpec, LayoutWarning};
pub use output::{Flavor, OutputFormat, OutputSpec, Slicer};
pub use paint::{
    Axis, ColorEntry, GradientSpec, GroupMode, GroupSpec, PaintSpec, PaletteSpec, Rule,
    DEFAULT_MAX_COLORS,
};

use crate::palette::Palette;
use crate::DesignError;
use serde::{Deserialize, Serialize};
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
mod tests;
