//! `tessera repair INPUT -o OUTPUT`: run the repair steps and write the result.

use anyhow::Result;
use clap::Args;
use std::path::PathBuf;
use tessera_mesh::RepairOptions;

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
    /// Fill holes whose boundary has at most N edges; a bare `--fill-holes` means 64.
    #[arg(long, value_name = "N", num_args = 0..=1, default_missing_value = "64")]
    pub fill_holes: Option<usize>,
}

impl RepairFlags {
    /// The library options these flags describe.
    pub fn options(&self) -> Result<RepairOptions> {
        if let Some(t) = self.weld_tolerance {
            crate::ensure_usage!(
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
            fill_holes: self.fill_holes.unwrap_or(0),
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
    let opts = args.repair.options()?;
    tessera_io::ensure_not_input(
        &args.output,
        &tessera_pipeline::input::file_inputs([args.input.as_str()]),
    )?;
    let (inp, report) = tessera_pipeline::input::load_repaired(&args.input, &opts)?;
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
        if report.remaining.is_empty() {
            eprintln!("  closed: yes");
        } else {
            eprintln!("  still not closed: {}", report.remaining);
        }
        eprintln!("wrote {}", args.output.display());
    }
    Ok(())
}
