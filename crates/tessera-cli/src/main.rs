//! `tessera`: turn a product mesh into a personalized, multi-colour 3D print.
//!
//! A thin layer over the library crates: argument parsing (clap), progress, error reporting
//! and exit codes (0 success, 1 failure on valid usage, 2 usage error).

mod commands;
mod progress;
mod terms;
mod usage;

use clap::{CommandFactory, FromArgMatches, Parser, Subcommand};
use std::process::ExitCode;

/// Turn a product mesh into a personalized, multi-colour 3D print.
///
/// Meshes are read from STL (ASCII and binary), OBJ, PLY, OFF and 3MF files, or generated with
/// `demo:NAME` (see `tessera demo list`), e.g. `demo:vase?segments=512`.
#[derive(Parser, Debug)]
#[command(name = "tessera", version, about, long_about = None, propagate_version = true)]
pub struct Cli {
    /// No progress or informational output (errors are still printed).
    #[arg(long, short, global = true)]
    quiet: bool,
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Report the topology of meshes: shells, holes, non-manifold edges, volume, ...
    Info(commands::info::InfoArgs),
    /// Repair a mesh (weld, drop degenerate and duplicate triangles, orient, fill holes) and
    /// write it.
    Repair(commands::repair::RepairArgs),
    /// Cut a mesh into closed pieces with rebuilt cut faces, paint and export them.
    Cut(Box<commands::cut::CutArgs>),
    /// Run a recipe (TOML): cut, paint, lay out and export a product.
    Run(commands::run::RunArgs),
    /// Draw a PNG preview of a mesh or a recipe's product.
    Render(commands::render::RenderArgs),
    /// 2D Delaunay triangulation of points (the paper's convex-hull insertion), as JSON or SVG.
    Delaunay(commands::triangulate::DelaunayArgs),
    /// 2D Voronoi diagram of points, as JSON or SVG.
    Voronoi(commands::triangulate::VoronoiArgs),
    /// Run a recipe over a table of variants (CSV, JSON lines, OpenSCAD parameter sets).
    Batch(Box<commands::batch::BatchArgs>),
    /// Tessera Studio: a local web page to cut, colour and export interactively.
    Serve(commands::serve::ServeArgs),
    /// Built-in demo models.
    #[command(subcommand)]
    Demo(commands::demo::DemoCommand),
    /// Connectors: the calibration coupon (`tessera connectors coupon -o coupon.3mf`).
    #[command(subcommand)]
    Connectors(commands::connectors::ConnectorsCommand),
}

fn main() -> ExitCode {
    // One heap arena for all threads: freed big temporaries are reused (lower peak memory).
    tessera_mesh::memory::single_heap_arena();
    // No backtraces for users: a panic is a bug, reported in one line.
    std::panic::set_hook(Box::new(|info| {
        eprintln!("tessera: internal error (a bug, please report it): {info}");
    }));
    let parsed = Cli::command()
        .try_get_matches()
        .and_then(|m| Cli::from_arg_matches(&m).map(|c| (c, m)));
    let (cli, matches) = match parsed {
        Ok(c) => c,
        Err(e) => {
            let code = if e.use_stderr() { 2 } else { 0 };
            let _ = e.print();
            return ExitCode::from(code);
        }
    };
    let sub = |name: &str| {
        matches
            .subcommand_matches(name)
            .cloned()
            .unwrap_or_default()
    };
    let quiet = cli.quiet;
    let result = match cli.command {
        Command::Info(a) => commands::info::run(&a, quiet),
        Command::Repair(a) => commands::repair::run(&a, quiet),
        Command::Cut(a) => commands::cut::run(&a, &sub("cut"), quiet),
        Command::Run(a) => commands::run::run(&a, quiet),
        Command::Render(a) => commands::render::run(&a, quiet),
        Command::Delaunay(a) => commands::triangulate::run_delaunay(&a, quiet),
        Command::Voronoi(a) => commands::triangulate::run_voronoi(&a, quiet),
        Command::Serve(a) => commands::serve::run(&a, quiet),
        Command::Demo(c) => commands::demo::run(&c, quiet),
        Command::Connectors(c) => commands::connectors::run(&c, quiet),
        Command::Batch(a) => commands::batch::run(&a, quiet),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            if is_broken_pipe(&e) {
                return ExitCode::SUCCESS;
            }
            // Long diagnoses come on several lines: the first says what, the others
            // (indented) where and what to try.
            let indent = |t: String| t.replace('\n', "\n  ");
            eprintln!("tessera: error: {}", indent(e.to_string()));
            for cause in e.chain().skip(1) {
                eprintln!("  caused by: {}", indent(cause.to_string()));
            }
            ExitCode::from(usage::exit_code(&e))
        }
    }
}

fn is_broken_pipe(e: &anyhow::Error) -> bool {
    e.chain().any(|c| {
        c.downcast_ref::<std::io::Error>()
            .is_some_and(|io| io.kind() == std::io::ErrorKind::BrokenPipe)
    })
}
