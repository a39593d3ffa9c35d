//! `tessera cut INPUT <cutting options> -o OUT`: segment a mesh into closed pieces.
//!
//! The cutting options keep their command-line order: a later set cuts the pieces of the
//! earlier ones, and the pieces' cells are numbered per set in that order.

use crate::commands::repair::RepairFlags;
use crate::terms::{self, Origin};
use anyhow::Result;
use clap::{ArgMatches, Args};
use std::io::Write;
use std::path::PathBuf;
use tessera_design::recipe::{CutEntry, CutKind};
use tessera_design::Recipe;

/// Arguments of `tessera cut`.
#[derive(Args, Debug)]
#[command(after_long_help = CUT_EXAMPLES)]
pub struct CutArgs {
    /// Input mesh (STL, OBJ, PLY, OFF, 3MF) or demo:NAME.
    pub input: String,
    /// One plane: `z=12.5` (axis and offset) or `X,Y,Z:NX,NY,NZ` (a point and a normal).
    #[arg(
        long,
        allow_hyphen_values = true,
        value_name = "PLANE",
        help_heading = "Cutting sets (repeatable, in order)"
    )]
    pub plane: Vec<String>,
    /// N equal slabs over the model's extent: `z:7`, or any direction `0,1,1:5`.
    #[arg(
        long,
        allow_hyphen_values = true,
        value_name = "DIR:N",
        help_heading = "Cutting sets (repeatable, in order)"
    )]
    pub slabs: Vec<String>,
    /// Planes every STEP mm: `z:5`, with an offset `z:5@2.5`.
    #[arg(
        long,
        allow_hyphen_values = true,
        value_name = "DIR:STEP[@OFFSET]",
        help_heading = "Cutting sets (repeatable, in order)"
    )]
    pub spacing: Vec<String>,
    /// Planes at explicit offsets along a direction: `z:10,20,35`.
    #[arg(
        long,
        allow_hyphen_values = true,
        value_name = "DIR:D1,D2,..",
        help_heading = "Cutting sets (repeatable, in order)"
    )]
    pub offsets: Vec<String>,
    /// N wedges (any N ≥ 2, odd too) around an axis through the model's centre: `z:8`,
    /// start angle `z:8@15`, through a point `10,0,0:z:5`.
    #[arg(
        long,
        allow_hyphen_values = true,
        value_name = "AXIS:N[@DEG]",
        help_heading = "Cutting sets (repeatable, in order)"
    )]
    pub radial: Vec<String>,
    /// Equal slabs along two or three axes at once: `x:3,y:2`.
    #[arg(
        long,
        allow_hyphen_values = true,
        value_name = "AXIS:N,AXIS:N",
        help_heading = "Cutting sets (repeatable, in order)"
    )]
    pub grid: Vec<String>,
    /// The fewest grid cuts so every piece fits a build volume: `180,180,180` (mm).
    #[arg(
        long,
        allow_hyphen_values = true,
        value_name = "X,Y,Z",
        help_heading = "Cutting sets (repeatable, in order)"
    )]
    pub fit_bed: Vec<String>,
    /// Concentric cylinders around an axis through the model's centre: `z:r=10,20`; through a
    /// point `10,0,0:z:r=5`; any direction `0,1,1:r=5`; evenly `z:count=3`, `z:step=5`.
    #[arg(
        long,
        allow_hyphen_values = true,
        value_name = "AXIS:r=R1,R2",
        help_heading = "Curved cutting sets (repeatable, in order)"
    )]
    pub cylinder: Vec<String>,
    /// Concentric spheres around the model's centre: `r=15,30`; around a point `0,0,20:r=15`;
    /// evenly `count=4`, `step=10`.
    #[arg(
        long,
        allow_hyphen_values = true,
        value_name = "[CENTER:]r=R1,R2",
        help_heading = "Curved cutting sets (repeatable, in order)"
    )]
    pub sphere: Vec<String>,
    /// N concentric surfaces evenly over the model's radial extent: `cylinder:z:4`, `sphere:4`
    /// (N + 1 equally thick shells).
    #[arg(
        long,
        allow_hyphen_values = true,
        value_name = "cylinder:AXIS:N|sphere:N",
        help_heading = "Curved cutting sets (repeatable, in order)"
    )]
    pub shells: Vec<String>,
    /// A sine-wave surface across an axis (a wavy, interlocking split):
    /// `z:amplitude=2,wavelength=15`; keys `wavelength2=` (egg-crate), `at=` (offset along
    /// the axis, default the centre), `phase=` (degrees), `direction=x|y|z`.
    #[arg(
        long,
        allow_hyphen_values = true,
        value_name = "AXIS:amplitude=A,wavelength=L",
        help_heading = "Curved cutting sets (repeatable, in order)"
    )]
    pub wave: Vec<String>,
    /// 3D Voronoi cells (a mosaic): `count=40,seed=7`; keys `place=inside|surface`,
    /// `lloyd=K` (relaxation steps), `density=X,Y,Z:FALLOFF` or `AXIS:FALLOFF` (more cells
    /// there), `seeds=FILE` (one `x y z` per line).
    #[arg(
        long,
        allow_hyphen_values = true,
        value_name = "count=N,seed=S",
        help_heading = "Voronoi cutting sets (repeatable, in order)"
    )]
    pub voronoi: Vec<String>,
    /// Voronoi hollow-out, carved before any cutting set: a window through the wall in every
    /// Voronoi cell of seeds on the surface, ribs RIB mm wide between them, one closed
    /// lattice: `voronoi:count=60,rib=2,seed=3`; keys `keep=z<5` (no window there;
    /// repeatable, any axis, `<` or `>`), `place=outer|surface`, `lloyd=K`, `density=..`,
    /// `seeds=FILE` (see docs/voronoi/README.md).
    #[arg(
        long,
        allow_hyphen_values = true,
        value_name = "voronoi:count=N,rib=MM",
        help_heading = "Voronoi cutting sets (repeatable, in order)"
    )]
    pub hollow: Option<String>,
    /// Curved cuts: largest deviation from the true surface, in mm (default 0.05).
    #[arg(long, value_name = "MM", allow_hyphen_values = true)]
    pub chord_tolerance: Option<f64>,
    /// Connectors on every flat cap (repeatable): `dowel:d=5,depth=6,clearance=0.15`,
    /// `plug:d=4`, `key:shape=hex`, `magnet:d=6,h=3`; keys `d`, `depth`, `clearance`, `wall`,
    /// `chamfer`, `spacing`, `count`, `shape`, `set`, `plane` (see docs/connectors.md).
    #[arg(long, value_name = "KIND:key=value,...")]
    pub connectors: Vec<String>,
    /// Output: a folder (per-piece STL + summary.json), or NAME.3mf / .obj / .ply / .glb / .stl
    /// (with summary.json beside it).
    #[arg(short, long, value_name = "OUT")]
    pub output: PathBuf,
    /// Also print the summary JSON to stdout.
    #[arg(long)]
    pub json: bool,
    /// Cut an open or non-manifold mesh anyway (holes are left, and reported).
    #[arg(long)]
    pub allow_open: bool,
    /// A cutting set that misses the model is a warning instead of an error.
    #[arg(long)]
    pub allow_miss: bool,
    #[command(flatten)]
    pub repair: RepairFlags,
    #[command(flatten)]
    pub design: DesignFlags,
    /// Write the equivalent recipe (TOML) to this file; `tessera run FILE` repeats the job.
    #[arg(long, value_name = "FILE")]
    pub save_recipe: Option<PathBuf>,
}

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
        value_parser = ["prusa", "bambu", "orca", "cura", "generic"]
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
                .map_err(|e| crate::usage!("--{key} {value}: {e}"))?;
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
                .map_err(|e| crate::usage!("--palette {p}: {e}"))?;
        }
        if let Some(n) = self.max_colors {
            if n == 0 {
                return Err(crate::usage!(
                    "--max-colors 0: give the number of filaments the printer holds (1 or more)"
                ));
            }
            r.paint.max_colors = Some(n);
        }
        if let Some(x) = &self.rule {
            r.paint.rule = toml::Value::String(x.clone()).try_into().map_err(|_| {
                crate::usage!("--rule {x}: allowed: cycle, neighbors-differ, gradient, explicit")
            })?;
        }
        if let Some(g) = &self.gradient {
            if let Some(x) = self.rule.as_deref().filter(|x| *x != "gradient") {
                return Err(crate::usage!(
                    "--gradient {g} and --rule {x} disagree: --gradient alone is enough"
                ));
            }
            r.paint.gradient = Some(parse_gradient(g)?);
            r.paint.rule = tessera_design::recipe::Rule::Gradient;
        }
        if self.rule.as_deref() == Some("gradient") && r.paint.gradient.is_none() {
            return Err(crate::usage!(
                "--rule gradient needs the colours: add e.g. --gradient z:red,blue"
            ));
        }
        for c in &self.color {
            let (key, colour) = parse_color(c)?;
            if r.paint.pieces.insert(key.clone(), colour).is_some() {
                return Err(crate::usage!(
                    "--color {c}: piece {key} is given a colour twice"
                ));
            }
        }
        if let Some(x) = &self.layout {
            r.layout.mode = toml::Value::String(x.clone())
                .try_into()
                .map_err(|_| crate::usage!("--layout {x}: allowed: assembled, exploded, plates"))?;
        }
        if let Some(g) = self.gap {
            r.layout.gap = g;
        }
        if let Some(b) = &self.bed {
            let v: Vec<f64> = b
                .split(',')
                .map(|t| t.trim().parse::<f64>())
                .collect::<Result<_, _>>()
                .map_err(|_| crate::usage!("--bed {b}: expected X,Y,Z in mm, e.g. 220,220,250"))?;
            crate::ensure_usage!(
                v.len() == 3,
                "--bed {b}: expected three numbers X,Y,Z in mm"
            );
            r.layout.bed = [v[0], v[1], v[2]];
        }
        if let Some(f) = &self.flavor {
            r.output.flavor = toml::Value::String(f.clone())
                .try_into()
                .map_err(|_| crate::usage!("--flavor {f}: allowed: universal, standard"))?;
        }
        if let Some(x) = &self.slicer {
            let s: tessera_design::Slicer = toml::Value::String(x.trim().to_ascii_lowercase())
                .try_into()
                .map_err(|_| {
                    crate::usage!("--slicer {x}: allowed: prusa, bambu, orca, cura, generic")
                })?;
            if self.flavor.is_some()
                && r.output.flavor != tessera_design::recipe::Flavor::for_slicer(s)
            {
                return Err(crate::usage!(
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
    let bad = |why: &str| crate::usage!("--gradient {text}: {why}");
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
        crate::usage!(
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

/// Examples shown by `tessera cut --help`.
pub const CUT_EXAMPLES: &str = "\
Examples:
  tessera cut demo:vase --slabs z:5 -o out/vase
  tessera cut model.stl --plane z=12.5 -o out/halves
  tessera cut model.stl --plane 0,0,10:0,0.3,1 -o out/tilted
  tessera cut demo:totem --radial z:8 --spacing z:40 -o out/totem
  tessera cut demo:torus --grid x:3,y:2 -o out/grid
  tessera cut big.stl --fit-bed 180,180,180 -o out/fits
  tessera cut demo:vase --shells cylinder:z:2 --slabs z:3 -o out/rings
  tessera cut demo:sphere --sphere r=10 --slabs z:4 -o out/bands
  tessera cut demo:totem --wave z:amplitude=3,wavelength=20 -o out/wavy
  tessera cut demo:totem --voronoi count=40,seed=7,place=surface -o out/mosaic
  tessera cut demo:vase --hollow voronoi:count=60,rib=2,seed=3,keep=z<5,keep=z>115 -o out/lamp.3mf
  tessera cut demo:totem --slabs z:3 --connectors dowel:d=5,depth=6,clearance=0.15 -o out/pegged

Sets apply in the order given: a later set cuts the pieces of the earlier ones.";

/// The cutting sets in command-line order as (kind, text).
pub fn ordered_sets(m: &ArgMatches) -> Vec<(String, String)> {
    let mut all = Vec::new();
    for (id, kind) in [
        ("plane", "plane"),
        ("slabs", "slabs"),
        ("spacing", "spacing"),
        ("offsets", "offsets"),
        ("radial", "radial"),
        ("grid", "grid"),
        ("fit_bed", "fit-bed"),
        ("cylinder", "cylinder"),
        ("sphere", "sphere"),
        ("shells", "shells"),
        ("wave", "wave"),
        ("voronoi", "voronoi"),
    ] {
        if let (Some(idx), Some(vals)) = (m.indices_of(id), m.get_many::<String>(id)) {
            for (i, v) in idx.zip(vals) {
                all.push((i, kind.to_string(), v.clone()));
            }
        }
    }
    all.sort_by_key(|a| a.0);
    all.into_iter().map(|(_, k, v)| (k, v)).collect()
}

/// Runs `tessera cut`.
pub fn run(args: &CutArgs, matches: &ArgMatches, quiet: bool) -> Result<()> {
    let sets = ordered_sets(matches);
    crate::ensure_usage!(
        !sets.is_empty() || args.hollow.is_some(),
        "no cutting set given: add e.g. --plane z=12.5 or --slabs z:5 (see tessera cut --help)"
    );
    let mut recipe = Recipe::new(args.input.clone());
    recipe.repair = Some(args.repair.options()?);
    if let Some(h) = &args.hollow {
        if let Err(e) = tessera_cut::voronoi::hollow::HollowSpec::parse(h) {
            let why = match e {
                tessera_cut::voronoi::hollow::HollowError::Spec { message, .. } => message,
                other => other.to_string(),
            };
            return Err(crate::usage!("--hollow {h}: {why}"));
        }
        let body = h.trim().strip_prefix("voronoi:").unwrap_or(h.trim());
        recipe.hollow = Some(tessera_design::recipe::HollowEntry {
            voronoi: body.to_string(),
        });
    }
    for (kind, text) in &sets {
        let k = CutKind::from_name(kind)
            .ok_or_else(|| crate::usage!("unknown cutting set kind {kind}"))?;
        recipe.cuts.push(CutEntry::new(k, text.clone()));
    }
    recipe.cut_options.allow_open = args.allow_open;
    recipe.cut_options.allow_miss = args.allow_miss;
    if let Some(t) = args.chord_tolerance {
        recipe.cut_options.chord_tolerance = t;
    }
    for c in &args.connectors {
        let spec = tessera_connect::ConnectorSpec::parse(c)
            .map_err(|e| crate::usage!("--connectors: {e}"))?;
        recipe.connectors.push(spec);
    }
    recipe.output.path = args.output.display().to_string();
    args.design.apply(&mut recipe)?;
    // Validate the cutting sets before anything is read or written.
    // Said once, in the option's own spelling.
    for (i, c) in recipe.cuts.iter().enumerate() {
        if let Err(e) = c.to_cut_set(i) {
            let why = match &e {
                tessera_design::DesignError::Cut { message, .. } => message.clone(),
                other => other.to_string(),
            };
            return Err(crate::usage!("--{} {}: {why}", c.kind.cli_name(), c.text));
        }
    }
    warn_ineffective(&args.design, &recipe, quiet);
    // Messages in option terms, not the recipe's keys.
    let cli_terms = |e: anyhow::Error| terms::rephrase(e, &recipe, Origin::Cli);
    recipe.validate().map_err(|e| cli_terms(e.into()))?;
    if let Some(path) = &args.save_recipe {
        save_recipe(&recipe, path)?;
    }
    let summary =
        crate::commands::run::run_recipe(&recipe, args.design.palette.is_some(), "--slicer", quiet)
            .map_err(cli_terms)?;
    if args.json {
        writeln!(std::io::stdout().lock(), "{}", summary.to_json_string()?)?;
    }
    Ok(())
}

/// Writes `recipe` as TOML with its input and output paths relative to the recipe file's
/// folder (how `tessera run` reads them), so the recipe can be moved together with its mesh
/// and shared; `demo:` inputs are kept as they are.
pub fn save_recipe(recipe: &Recipe, path: &std::path::Path) -> Result<()> {
    let mut r = recipe.clone();
    let here = std::env::current_dir()?;
    let dir = normalize(&here.join(path.parent().unwrap_or(std::path::Path::new(""))));
    let rel = |p: &str| {
        let abs = normalize(&here.join(p));
        relative_to(&abs, &dir).display().to_string()
    };
    if !r.input.mesh.starts_with("demo:") {
        r.input.mesh = rel(&r.input.mesh);
    }
    r.output.path = rel(&r.output.path);
    let text = r.to_toml_string()?;
    if !dir.as_os_str().is_empty() {
        std::fs::create_dir_all(&dir).map_err(|e| {
            anyhow::anyhow!(
                "--save-recipe {}: cannot create its folder: {e}",
                path.display()
            )
        })?;
    }
    tessera_pipeline::write_text(path, &text)?;
    Ok(())
}

/// `p` without `.` and with each `..` folded into its parent (lexically; no file is read).
fn normalize(p: &std::path::Path) -> PathBuf {
    use std::path::Component;
    let mut out = PathBuf::new();
    for c in p.components() {
        match c {
            Component::CurDir => {}
            Component::ParentDir => {
                if !out.pop() {
                    out.push("..");
                }
            }
            other => out.push(other.as_os_str()),
        }
    }
    out
}

/// The path from folder `base` to `target` (both absolute and normalized): `../mesh.stl`.
fn relative_to(target: &std::path::Path, base: &std::path::Path) -> PathBuf {
    let t: Vec<_> = target.components().collect();
    let b: Vec<_> = base.components().collect();
    let common = t.iter().zip(&b).take_while(|(x, y)| x == y).count();
    if common == 0 {
        // different roots (another drive): nothing relative to say
        return target.to_path_buf();
    }
    let mut out = PathBuf::new();
    for _ in common..b.len() {
        out.push("..");
    }
    for c in &t[common..] {
        out.push(c.as_os_str());
    }
    if out.as_os_str().is_empty() {
        out.push(".");
    }
    out
}
