//! `tessera demo list`.

use anyhow::Result;
use clap::Subcommand;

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
            for (name, what) in tessera_mesh::demo::NAMES {
                println!("demo:{name:<8} {what}");
            }
            println!();
            println!(
                "Parameters: ?segments=N (resolution), ?triangles=N (approximate count), ?scale=F"
            );
            println!("Example:    tessera info 'demo:vase?segments=512'");
            Ok(())
        }
    }
}
