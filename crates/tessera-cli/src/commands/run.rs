//! `tessera run RECIPE`: run a recipe file end to end.

use crate::commands::cut::DesignFlags;
use crate::pipeline;
use anyhow::{Context, Result};
use clap::Args;
use std::io::Write;
use std::path::PathBuf;
use tessera_design::Recipe;

/// Arguments of `tessera run`.
#[derive(Args, Debug)]
pub struct RunArgs {
    /// The recipe (TOML; see docs/recipe.md and examples/).
    pub recipe: PathBuf,
    /// Override the recipe's output path.
    #[arg(short, long, value_name = "OUT")]
    pub output: Option<PathBuf>,
    /// Also print the summary JSON to stdout.
    #[arg(long)]
    pub json: bool,
    #[command(flatten)]
    pub design: DesignFlags,
}

/// Runs `tessera run`.
pub fn run(args: &RunArgs, quiet: bool) -> Result<()> {
    let mut recipe = Recipe::from_file(&args.recipe)
        .with_context(|| format!("cannot use the recipe {}", args.recipe.display()))?;
    if let Some(o) = &args.output {
        // An override on the command line is relative to the current folder.
        recipe.output.path = std::env::current_dir()?.join(o).display().to_string();
    }
    args.design.apply(&mut recipe)?;
    let summary = pipeline::run(&recipe, true, quiet)
        .with_context(|| format!("recipe {}", args.recipe.display()))?;
    if args.json {
        writeln!(
            std::io::stdout().lock(),
            "{}",
            serde_json::to_string_pretty(&summary)?
        )?;
    }
    Ok(())
}
