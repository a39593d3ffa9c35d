//! Paint, layout and output options shared by `tessera cut`, `tessera run` and `tessera
//! connectors` ([`DesignFlags`]), how they fill a recipe, and the warning for the ones a job
//! cannot use.

use anyhow::Result;
use clap::Args;
use tessera_design::Recipe;

/// Paint, layout and output options shared by `cut` and `run`.
#[derive(Args, Debug, Clone, Default)]
pub struct DesignFlags {
    /// Palette: a built-in name (bauhaus, pastel, earth, ocean, mono, filament-basic) or a list of
    /// colours `red,#1b3a6b,#f2c14e`. Giving one also puts colour names in per-piece file names.
    #[arg(long, value_name = "NAME|COLOURS", help_heading = "Paint and layout")]
    pub palette: Option<String>,
    /// Colouring rule [default: cycle, or gradient with --gradient]: `gradient` needs
    /// --gradient, `explicit` a --color for every piece.
    #[arg(
        long,
        value_name = "RULE",
        help_heading = "Paint and layout",
        value_parser = clap::builder::PossibleValuesParser::new([
            clap::builder::PossibleValue::new("cycle"),
            clap::builder::PossibleValue::new("neighbors-differ").alias("neighbours-differ"),
            clap::builder::PossibleValue::new("gradient"),
            clap::builder::PossibleValue::new("explicit"),
        ])
    )]
    pub rule: Option<String>,
    /// A colour gradient along an axis through two or more colours, by piece position:
    /// `z:red,blue`, `-x:red,white,blue` (sets --rule gradient).
    #[arg(
        long,
        value_name = "AXIS:C1,C2[,..]",
        allow_hyphen_values = true,
        help_heading = "Paint and layout"
    )]
    pub gradient: Option<String>,
    /// The colour of one piece (numbered from 1 as in the summary) or a range:
    /// `3=red`, `4-6=#00ff00`; repeatable. Overrides the rule for those pieces.
    #[arg(
        long = "color",
        visible_alias = "colour",
        value_name = "N=COLOUR",
        help_heading = "Paint and layout"
    )]
    pub color: Vec<String>,
    /// Colour budget: at most N filaments [default: 4 without --palette, no limit with one].
    #[arg(long, value_name = "N", help_heading = "Paint and layout")]
    pub max_colors: Option<usize>,
    /// Layout [default: assembled]: pieces where they are, moved apart, or laid flat on
    /// print beds.
    #[arg(
        long,
        value_name = "MODE",
        help_heading = "Paint and layout",
        value_parser = ["assembled", "exploded", "plates"]
    )]
    pub layout: Option<String>,
    /// Exploded layout: gap between pieces (mm).
    #[arg(
        long,
        value_name = "MM",
        allow_hyphen_values = true,
        help_heading = "Paint and layout"
    )]
    pub gap: Option<f64>,
    /// Plates layout: bed size X,Y,Z (mm).
    #[arg(long, value_name = "X,Y,Z", help_heading = "Paint and layout")]
    pub bed: Option<String>,
    /// The slicer the 3MF is for [default: none: one universal file that PrusaSlicer,
    /// Bambu Studio and OrcaSlicer all open]; picks the --flavor.
    #[arg(
        long,
        value_name = "SLICER",
        help_heading = "Paint and layout",
        ignore_case = true,
        value_parser = clap::builder::PossibleValuesParser::new(tessera_design::Slicer::names())
    )]
    pub slicer: Option<String>,
    /// 3MF flavour [default: universal]: universal (PrusaSlicer, Bambu Studio, OrcaSlicer;
    /// `prusa` is the same) or standard (Bambu Studio, OrcaSlicer, Cura).
    #[arg(
        long,
        value_name = "FLAVOR",
        help_heading = "Paint and layout",
        value_parser = ["universal", "standard", "prusa"]
    )]
    pub flavor: Option<String>,
    /// Filament density for the mass estimate (g/cm³) [default: 1.24, PLA].
    #[arg(
        long,
        value_name = "G_CM3",
        allow_hyphen_values = true,
        help_heading = "Paint and layout"
    )]
    pub density: Option<f64>,
    /// Do not write preview.png and assembly.png.
    #[arg(long, help_heading = "Paint and layout")]
    pub no_preview: bool,
}

impl DesignFlags {
    /// Applies the flags to a recipe (each flag overrides the recipe's value).
    pub fn apply(&self, r: &mut Recipe) -> Result<()> {
        let set = |key: &str, value: &str| -> Result<toml::Value> {
            let doc: toml::Table = toml::from_str(&format!("{key} = {value}"))
                .map_err(|e| crate::usage::usage!("--{key} {value}: {e}"))?;
            Ok(doc[key].clone())
        };
        if let Some(p) = &self.palette {
            let v = if p.contains(',') || p.contains('#') {
                let items: Vec<String> = p.split(',').map(|c| format!("{:?}", c.trim())).collect();
                set("palette", &format!("[{}]", items.join(",")))?
            } else {
                toml::Value::String(p.clone())
            };
            r.paint.palette = v
                .try_into()
                .map_err(|e| crate::usage::usage!("--palette {p}: {e}"))?;
        }
        if let Some(n) = self.max_colors {
            if n == 0 {
                return Err(crate::usage::usage!(
                    "--max-colors 0: give the number of filaments the printer holds (1 or more)"
                ));
            }
            r.paint.max_colors = Some(n);
        }
        if let Some(x) = &self.rule {
            r.paint.rule = toml::Value::String(x.clone()).try_into().map_err(|_| {
                crate::usage::usage!(
                    "--rule {x}: allowed: cycle, neighbors-differ, gradient, explicit"
                )
            })?;
        }
        if let Some(g) = &self.gradient {
            if let Some(x) = self.rule.as_deref().filter(|x| *x != "gradient") {
                return Err(crate::usage::usage!(
                    "--gradient {g} and --rule {x} disagree: --gradient alone is enough"
                ));
            }
            r.paint.gradient = Some(parse_gradient(g)?);
            r.paint.rule = tessera_design::recipe::Rule::Gradient;
        }
        if self.rule.as_deref() == Some("gradient") && r.paint.gradient.is_none() {
            return Err(crate::usage::usage!(
                "--rule gradient needs the colours: add e.g. --gradient z:red,blue"
            ));
        }
        for c in &self.color {
            let (key, colour) = parse_color(c)?;
            if r.paint.pieces.insert(key.clone(), colour).is_some() {
                return Err(crate::usage::usage!(
                    "--color {c}: piece {key} is given a colour twice"
                ));
            }
        }
        if let Some(x) = &self.layout {
            r.layout.mode = toml::Value::String(x.clone()).try_into().map_err(|_| {
                crate::usage::usage!("--layout {x}: allowed: assembled, exploded, plates")
            })?;
        }
        if let Some(g) = self.gap {
            r.layout.gap = g;
        }
        if let Some(b) = &self.bed {
            let v: Vec<f64> = b
                .split(',')
                .map(|t| t.trim().parse::<f64>())
                .collect::<Result<_, _>>()
                .map_err(|_| {
                    crate::usage::usage!("--bed {b}: expected X,Y,Z in mm, e.g. 220,220,250")
                })?;
            crate::usage::ensure_usage!(
                v.len() == 3,
                "--bed {b}: expected three numbers X,Y,Z in mm"
            );
            r.layout.bed = [v[0], v[1], v[2]];
        }
        if let Some(f) = &self.flavor {
            r.output.flavor = toml::Value::String(f.clone())
                .try_into()
                .map_err(|_| crate::usage::usage!("--flavor {f}: allowed: universal, standard"))?;
        }
        if let Some(x) = &self.slicer {
            let s: tessera_design::Slicer = x
                .parse()
                .map_err(|e| crate::usage::usage!("--slicer {x}: {e}"))?;
            if self.flavor.is_some()
                && r.output.flavor != tessera_design::recipe::Flavor::for_slicer(s)
            {
                return Err(crate::usage::usage!(
                    "--slicer {x} and --flavor disagree: --slicer alone is enough"
                ));
            }
            r.output.slicer = Some(s);
            r.output.flavor = tessera_design::recipe::Flavor::for_slicer(s);
        }
        if let Some(d) = self.density {
            r.output.density = d;
        }
        if self.no_preview {
            r.output.preview = false;
        }
        Ok(())
    }
}

/// `--gradient AXIS:C1,C2[,..]` as the recipe's gradient (colours checked later, against the
/// palette).
fn parse_gradient(text: &str) -> Result<tessera_design::recipe::GradientSpec> {
    let bad = |why: &str| crate::usage::usage!("--gradient {text}: {why}");
    let (axis, colours) = text.split_once(':').ok_or_else(|| {
        bad("expected AXIS:COLOUR,COLOUR (an axis x, y, z, -x, -y or -z, then two or more colours), e.g. z:red,blue")
    })?;
    let axis: tessera_design::recipe::Axis = toml::Value::String(axis.trim().to_ascii_lowercase())
        .try_into()
        .map_err(|_| bad(&format!("unknown axis '{axis}'; use x, y, z, -x, -y or -z")))?;
    let mut stops: Vec<String> = colours.split(',').map(|c| c.trim().to_string()).collect();
    if stops.len() < 2 || stops.iter().any(|c| c.is_empty()) {
        return Err(bad(
            "give two or more colours after the axis, separated by commas, e.g. z:red,blue",
        ));
    }
    let from = stops.remove(0);
    let to = stops.pop().unwrap_or_default();
    Ok(tessera_design::recipe::GradientSpec {
        axis,
        from,
        to,
        via: stops,
        steps: None,
    })
}

/// `--color N=COLOUR` or `--color A-B=COLOUR` as a `paint.pieces` entry (key, colour).
fn parse_color(text: &str) -> Result<(String, String)> {
    let bad = || {
        crate::usage::usage!(
            "--color {text}: expected PIECE=COLOUR with a piece number from 1 (as in the \
             summary) or a range, e.g. --color 3=red or --color 4-6=#00ff00"
        )
    };
    let (k, c) = text.split_once('=').ok_or_else(bad)?;
    let (k, c) = (k.trim(), c.trim());
    let piece = |t: &str| t.trim().parse::<usize>().ok().filter(|&n| n >= 1);
    let ok = match k.split_once('-') {
        Some((a, b)) => matches!((piece(a), piece(b)), (Some(a), Some(b)) if b >= a),
        None => piece(k).is_some(),
    };
    if !ok || c.is_empty() {
        return Err(bad());
    }
    Ok((k.to_string(), c.to_string()))
}

/// Options given that cannot change this job are warnings, not silence.
pub fn warn_ineffective(d: &DesignFlags, recipe: &Recipe, quiet: bool) {
    use tessera_design::recipe::{LayoutMode, OutputFormat};
    let warn = |m: &str| {
        if !quiet {
            eprintln!("warning: {m}");
        }
    };
    if d.gap.is_some() && recipe.layout.mode != LayoutMode::Exploded {
        warn("--gap only moves pieces apart with --layout exploded; ignored");
    }
    if d.bed.is_some() && recipe.layout.mode != LayoutMode::Plates {
        warn("--bed only sizes plates with --layout plates; ignored");
    }
    if d.flavor.is_some() && recipe.output_format() != OutputFormat::ThreeMf {
        warn("--flavor only applies to a .3mf output; ignored");
    }
}
