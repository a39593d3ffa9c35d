//! `tessera run RECIPE`: run a recipe file end to end.

use crate::commands::design::DesignFlags;
use crate::progress::TermProgress;
use anyhow::{Context, Result};
use clap::Args;
use std::io::Write;
use std::path::PathBuf;
use std::sync::Arc;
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
    /// Refuse instead of repairing: fail, naming the defects, unless the input is already a
    /// closed, oriented solid (the recipe's `repair.strict = true`).
    #[arg(long)]
    pub strict: bool,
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
    if args.strict {
        recipe.repair.get_or_insert_with(Default::default).strict = true;
    }
    crate::commands::design::warn_ineffective(&args.design, &recipe, quiet);
    let summary = run_recipe(&recipe, true, "output.slicer =", quiet)
        .map_err(|e| crate::terms::rephrase(e, &recipe, crate::terms::Origin::Recipe))
        .with_context(|| format!("recipe {}", args.recipe.display()))?;
    if args.json {
        writeln!(std::io::stdout().lock(), "{}", summary.to_json_string()?)?;
    }
    Ok(())
}

/// Runs a recipe through the pipeline with terminal progress and prints the closing line.
/// `color_names_in_files`: per-piece STL names carry the colour; `slicer_option`: how the
/// user picks a slicer where the job came from (`--slicer`, `output.slicer =`).
pub fn run_recipe(
    recipe: &Recipe,
    color_names_in_files: bool,
    slicer_option: &str,
    quiet: bool,
) -> Result<tessera_pipeline::Summary> {
    let progress = Arc::new(TermProgress::new(quiet));
    let ctx = tessera_pipeline::Context::new(progress.clone());
    let opts = tessera_pipeline::RunOptions {
        write: tessera_pipeline::WriteOptions {
            color_names_in_files,
        },
    };
    let out = tessera_pipeline::run(recipe, &opts, &ctx);
    progress.finish();
    let out = out?;
    progress.say(&format!(
        "{} piece(s), {} colour(s) → {} ({:.2} s)",
        out.product.cut.pieces.len(),
        out.written.summary.colors.len(),
        recipe.output_path().display(),
        progress.elapsed()
    ));
    if let Some(hint) = out.written.slicer_hint(slicer_option) {
        progress.say(&hint);
    }
    Ok(out.written.summary)
}
