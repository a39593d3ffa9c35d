//! `tessera cut INPUT <cutting options> -o OUT`: segment a mesh into closed pieces.
//!
//! The cutting options keep their command-line order: a later set cuts the pieces of the
//! earlier ones, and the pieces' cells are numbered per set in that order.

use crate::commands::design::{warn_ineffective, DesignFlags};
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
    /// A cutting set that misses the model entirely is a warning instead of an error (surfaces
    /// of a set that miss while others cut are always only a warning).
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
    crate::usage::ensure_usage!(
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
            return Err(crate::usage::usage!("--hollow {h}: {why}"));
        }
        let body = h.trim().strip_prefix("voronoi:").unwrap_or(h.trim());
        recipe.hollow = Some(tessera_design::recipe::HollowEntry {
            voronoi: body.to_string(),
        });
    }
    for (kind, text) in &sets {
        let k = CutKind::from_name(kind)
            .ok_or_else(|| crate::usage::usage!("unknown cutting set kind {kind}"))?;
        recipe.cuts.push(CutEntry::new(k, text.clone()));
    }
    recipe.cut_options.allow_open = args.allow_open;
    recipe.cut_options.allow_miss = args.allow_miss;
    if let Some(t) = args.chord_tolerance {
        recipe.cut_options.chord_tolerance = t;
    }
    for c in &args.connectors {
        let spec = tessera_connect::ConnectorSpec::parse(c)
            .map_err(|e| crate::usage::usage!("--connectors: {e}"))?;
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
            return Err(crate::usage::usage!(
                "--{} {}: {why}",
                c.kind.cli_name(),
                c.text
            ));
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
