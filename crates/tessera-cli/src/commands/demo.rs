//! `tessera demo list`.

use anyhow::Result;
use clap::Subcommand;
use std::io::Write;

/// Demo model commands.
#[derive(Subcommand, Debug)]
pub enum DemoCommand {
    /// List the built-in demo models (use them as `demo:NAME` wherever a mesh is expected).
    List,
}

/// Runs a demo subcommand.
pub fn run(cmd: &DemoCommand, _quiet: bool) -> Result<()> {
    match cmd {
        DemoCommand::List => {
            let w = &mut std::io::stdout().lock();
            for (name, what) in tessera_mesh::demo::NAMES {
                writeln!(w, "demo:{name:<8} {what}")?;
            }
            writeln!(w)?;
            writeln!(
                w,
                "Parameters: ?segments=N (resolution), ?triangles=N (approximate count), ?scale=F"
            )?;
            writeln!(w, "Example:    tessera info 'demo:vase?segments=512'")?;
            Ok(())
        }
    }
}
