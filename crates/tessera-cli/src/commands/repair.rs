//! `tessera repair INPUT -o OUTPUT`: run the repair steps and write the result.

use anyhow::Result;
use clap::Args;
use std::path::PathBuf;
use tessera_repair::{RepairOptions, UnionMode};

/// Repair switches shared by every command that processes a mesh.
#[derive(Args, Debug, Clone, Default)]
pub struct RepairFlags {
    /// Weld vertices within this distance (mm) instead of exactly (closes cracked CAD exports).
    #[arg(long, value_name = "MM", allow_hyphen_values = true)]
    pub weld_tolerance: Option<f64>,
    /// Do not weld vertices.
    #[arg(long)]
    pub no_weld: bool,
    /// Keep degenerate triangles (a repeated vertex).
    #[arg(long)]
    pub keep_degenerate: bool,
    /// Keep duplicate triangles.
    #[arg(long)]
    pub keep_duplicates: bool,
    /// Do not make the orientation consistent.
    #[arg(long)]
    pub no_orient: bool,
    /// Keep zero-area triangles (by default they are removed by edge flips).
    #[arg(long)]
    pub keep_zero_area: bool,
    /// Do not flip inside-out shells.
    #[arg(long)]
    pub no_flip: bool,
    /// Fill only holes whose boundary has at most N edges (0: fill none). By default every
    /// hole is filled, whatever its size; a bare `--fill-holes` also means every hole.
    #[arg(long, value_name = "N", num_args = 0..=1, default_missing_value = "18446744073709551615")]
    pub fill_holes: Option<usize>,
    /// Do not close cracks by the automatic tolerance weld of boundary vertices.
    #[arg(long)]
    pub no_crack_weld: bool,
    /// Keep non-manifold edges and vertices (do not split them into sheets).
    #[arg(long)]
    pub keep_nonmanifold: bool,
    /// Refuse instead of repairing: fail, naming the defects, unless the mesh is already a
    /// closed, oriented solid.
    #[arg(long)]
    pub strict: bool,
    /// Resolve self-intersections and overlapping shells into one solid (exact self-union by
    /// winding number): `auto` when the repaired mesh is closed and something crosses (the
    /// default of cut and run), `always`, or `never` (the default of repair; `--union` alone
    /// means `always`; a value needs `=`: `--union=never`).
    #[arg(long, value_name = "WHEN", num_args = 0..=1, require_equals = true, default_missing_value = "always")]
    pub union: Option<UnionWhen>,
}

/// When the self-union runs (`--union`).
#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum UnionWhen {
    /// When the repaired mesh is closed and has crossing triangles or nested shells.
    Auto,
    /// Always.
    Always,
    /// Never.
    Never,
}

impl UnionWhen {
    fn mode(self) -> UnionMode {
        match self {
            UnionWhen::Auto => UnionMode::Auto,
            UnionWhen::Always => UnionMode::Always,
            UnionWhen::Never => UnionMode::Never,
        }
    }
}

impl RepairFlags {
    /// The library options these flags describe (the self-union `auto` unless asked).
    pub fn options(&self) -> Result<RepairOptions> {
        self.options_union_default(UnionMode::Auto)
    }

    /// [`RepairFlags::options`] with `default` when `--union` is not given.
    pub fn options_union_default(&self, default: UnionMode) -> Result<RepairOptions> {
        if let Some(t) = self.weld_tolerance {
            crate::usage::ensure_usage!(
                (0.0..1e3).contains(&t),
                "--weld-tolerance {t}: expected a distance in mm from 0 to 1000"
            );
        }
        Ok(RepairOptions {
            weld: !self.no_weld,
            weld_tolerance: self.weld_tolerance,
            drop_degenerate: !self.keep_degenerate,
            drop_duplicates: !self.keep_duplicates,
            orient: !self.no_orient,
            flip_zero_area: !self.keep_zero_area,
            flip_inside_out: !self.no_flip,
            fill_holes: self.fill_holes.filter(|&n| n != usize::MAX),
            close_cracks: !self.no_crack_weld,
            split_nonmanifold: !self.keep_nonmanifold,
            strict: self.strict,
            union: self.union.map(UnionWhen::mode).unwrap_or(default),
            ..RepairOptions::default()
        })
    }
}

/// Arguments of `tessera repair`.
#[derive(Args, Debug)]
pub struct RepairArgs {
    /// Input mesh (file or demo:NAME).
    pub input: String,
    /// Output mesh; the format follows the extension (.stl, .obj, .ply, .off).
    #[arg(short, long)]
    pub output: PathBuf,
    /// Write ASCII STL / PLY instead of binary.
    #[arg(long)]
    pub ascii: bool,
    #[command(flatten)]
    pub repair: RepairFlags,
}

/// Runs `tessera repair`.
pub fn run(args: &RepairArgs, quiet: bool) -> Result<()> {
    let opts = args.repair.options_union_default(UnionMode::Never)?;
    tessera_io::ensure_not_input(
        &args.output,
        &tessera_pipeline::input::file_inputs([args.input.as_str()]),
    )?;
    let (mut inp, mut report) = tessera_pipeline::input::load_repaired(&args.input, &opts)?;
    let union = tessera_pipeline::input::self_union(&mut inp.mesh, &mut report, opts.union)
        .map_err(|source| tessera_pipeline::PipelineError::Union {
            input: args.input.clone(),
            source,
        })?;
    tessera_io::write_path(
        &args.output,
        &inp.mesh,
        &tessera_io::WriteOptions { ascii: args.ascii },
    )?;
    if !quiet {
        eprintln!("{}: {} triangles read", args.input, inp.input_triangles);
        for l in report.lines() {
            eprintln!("  {l}");
        }
        match &union {
            Some(u) if u.changed => {
                for l in u.lines() {
                    eprintln!("  {l}");
                }
            }
            Some(_) => eprintln!("  self-union: nothing crosses, no shell inside another"),
            None if opts.union != UnionMode::Never => {
                eprintln!("  self-union: not run (the repaired mesh is not closed)")
            }
            None => {}
        }
        if report.strict {
            eprintln!("  strict: nothing to repair");
        } else if report.remaining.is_empty() {
            eprintln!("  closed: yes");
        } else {
            eprintln!("  still not closed: {}", report.remaining);
            if !tessera_union::is_pwn(&inp.mesh) {
                eprintln!(
                    "  (not PWN: some edges are open or used more often one way than the \
                     other, so the inside is not defined there and no solid can be \
                     recovered without guessing; fix those parts in a modelling tool)"
                );
            } else if union.is_none() {
                eprintln!(
                    "  (the mesh is PWN: its edges on more than two faces are overlapping \
                     sheets, which --union resolves)"
                );
            }
        }
        eprintln!("wrote {}", args.output.display());
    }
    Ok(())
}
