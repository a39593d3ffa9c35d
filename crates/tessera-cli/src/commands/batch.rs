//! `tessera batch RECIPE VARIANTS -o OUTDIR`: one recipe over a table of variants (see
//! docs/batch.md); `tessera batch merge OUTDIR`; `tessera batch --emit-recipe NAME …`.

use anyhow::{bail, Context, Result};
use clap::{Args, Subcommand};
use std::io::{IsTerminal, Write};
use std::path::{Path, PathBuf};
use tessera_design::variants::{expand, Shard, ShardSource, Template, Variant, VariantTable};
use tessera_design::Recipe;
use tessera_pipeline::batch::{self as runner, BatchOptions, BatchProgress, Record, Status};

/// Arguments of `tessera batch`.
#[derive(Args, Debug)]
#[command(args_conflicts_with_subcommands = true, subcommand_negates_reqs = true)]
pub struct BatchArgs {
    #[command(subcommand)]
    pub command: Option<BatchCommand>,
    /// The recipe (TOML), with `${NAME}` parameters or without.
    #[arg(required = true)]
    pub recipe: Option<PathBuf>,
    /// The variants: CSV with a header row, JSON lines, or an OpenSCAD parameter-set file.
    #[arg(required = true)]
    pub variants: Option<PathBuf>,
    /// The output folder: one folder per variant inside, and the manifests.
    #[arg(
        short,
        long,
        value_name = "OUTDIR",
        required_unless_present = "emit_recipe"
    )]
    pub output: Option<PathBuf>,
    /// Variants run at the same time (default: the number of cores).
    #[arg(short, long, value_name = "N")]
    pub jobs: Option<usize>,
    /// Run every N-th variant only: shard I of N (I from 1). Without it, a Slurm array task
    /// (SLURM_ARRAY_TASK_ID / _COUNT) or a Kubernetes Indexed Job (JOB_COMPLETION_INDEX with
    /// --shards) picks the shard.
    #[arg(long, value_name = "I/N")]
    pub shard: Option<String>,
    /// The number of shards of a Kubernetes Indexed Job (its completions).
    #[arg(long, value_name = "N")]
    pub shards: Option<usize>,
    /// Run every variant again, even those whose outputs match the manifest.
    #[arg(long)]
    pub force: bool,
    /// A variant's folder inside OUTDIR: {name}, {row}, {seed} and text, e.g. "{row}-{name}".
    #[arg(long, value_name = "TEMPLATE", default_value = "{name}")]
    pub dir_template: String,
    /// Do not write preview.png and assembly.png (overrides the recipe and the rows).
    #[arg(long)]
    pub no_preview: bool,
    /// Print the recipe of one variant (by name, or row number) as TOML, and stop.
    #[arg(long, value_name = "NAME")]
    pub emit_recipe: Option<String>,
    /// Exit 0 even when variants failed (they are in the manifest; `tessera batch merge`
    /// reports them). For cluster jobs whose retries would fail the same rows again.
    #[arg(long)]
    pub allow_failures: bool,
    /// Print the run's report as JSON to stdout.
    #[arg(long)]
    pub json: bool,
}

/// `tessera batch` subcommands.
#[derive(Subcommand, Debug)]
pub enum BatchCommand {
    /// Join the shards' manifests of OUTDIR (into OUTDIR/merged.jsonl) and report missing and
    /// failed variants (exit 1 if any).
    Merge(MergeArgs),
}

/// Arguments of `tessera batch merge`.
#[derive(Args, Debug)]
pub struct MergeArgs {
    /// The batch's output folder.
    pub out_dir: PathBuf,
    /// Print the report as JSON to stdout.
    #[arg(long)]
    pub json: bool,
}

/// Reads the template and the table and expands them.
fn load(recipe: &Path, variants: &Path, no_preview: bool) -> Result<Vec<Variant>> {
    let text = std::fs::read_to_string(recipe)
        .with_context(|| format!("cannot read the recipe {}", recipe.display()))?;
    let base = match recipe.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    };
    let template = Template::new(&text, &base, &recipe.display().to_string())?;
    let table_text = std::fs::read_to_string(variants)
        .with_context(|| format!("cannot read the variants {}", variants.display()))?;
    let table = VariantTable::parse(&table_text, &variants.display().to_string())?;
    let mut vs = expand(&template, &table, &|p: &Path| p.is_file())?;
    if no_preview {
        for v in &mut vs {
            if let Ok(r) = &mut v.recipe {
                r.output.preview = false;
            }
        }
    }
    Ok(vs)
}

/// Runs `tessera batch`.
pub fn run(args: &BatchArgs, quiet: bool) -> Result<()> {
    if let Some(BatchCommand::Merge(m)) = &args.command {
        return merge(m, quiet);
    }
    let (Some(recipe), Some(variants_file)) = (&args.recipe, &args.variants) else {
        bail!("give RECIPE and VARIANTS (or `tessera batch merge OUTDIR`)");
    };
    let variants = load(recipe, variants_file, args.no_preview)?;
    let cwd = std::env::current_dir()?;
    let out_dir = cwd.join(args.output.as_deref().unwrap_or(Path::new(".")));
    if let Some(name) = &args.emit_recipe {
        return emit(
            &variants,
            name,
            &out_dir,
            &args.dir_template,
            recipe,
            variants_file,
        );
    }
    let (shard, source) = Shard::select(args.shard.as_deref(), args.shards, &|k| {
        std::env::var(k).ok()
    })?;
    let jobs = args
        .jobs
        .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()));
    if jobs == 0 {
        bail!("--jobs 0: give at least 1");
    }
    let opts = BatchOptions {
        out_dir: out_dir.clone(),
        dir_template: args.dir_template.clone(),
        jobs,
        shard,
        force: args.force,
        recipe_file: recipe.display().to_string(),
        variants_file: variants_file.display().to_string(),
        cancel: tessera_pipeline::CancelToken::new(),
    };
    let progress = Bar::new(quiet);
    let run_one = |r: &Recipe| runner::run_recipe(r, &opts.cancel);
    if !quiet && source != ShardSource::Whole {
        progress.say(&format!(
            "shard {} ({})",
            shard.label(),
            match source {
                ShardSource::Option => "--shard",
                ShardSource::Slurm => "Slurm array task",
                ShardSource::Kubernetes => "Kubernetes Indexed Job",
                ShardSource::Whole => "",
            }
        ));
    }
    let report =
        runner::run_batch(&variants, &opts, &run_one, &progress).map_err(anyhow::Error::msg)?;
    progress.finish();
    if !quiet {
        eprintln!(
            "{} ok, {} failed, {} skipped (outputs unchanged) of {} variant(s){} in {:.1} s → {}",
            report.ok,
            report.failed.len(),
            report.skipped,
            report.selected,
            if shard.count > 1 {
                format!(" (shard {} of a table of {})", shard.label(), report.total)
            } else {
                String::new()
            },
            report.seconds,
            report.manifest.display()
        );
    }
    if args.json {
        writeln!(
            std::io::stdout().lock(),
            "{}",
            serde_json::to_string_pretty(&report)?
        )?;
    }
    if !report.failed.is_empty() && !args.allow_failures {
        bail!(
            "{} variant(s) failed: {}",
            report.failed.len(),
            report
                .failed
                .iter()
                .map(|r| r.name.as_str())
                .collect::<Vec<_>>()
                .join(", ")
        );
    }
    Ok(())
}

fn emit(
    variants: &[Variant],
    name: &str,
    out_dir: &Path,
    dir_template: &str,
    recipe: &Path,
    table: &Path,
) -> Result<()> {
    let v = variants
        .iter()
        .find(|v| v.name == name)
        .or_else(|| {
            name.parse::<usize>()
                .ok()
                .and_then(|row| variants.iter().find(|v| v.row == row))
        })
        .with_context(|| {
            let some: Vec<&str> = variants.iter().take(5).map(|v| v.name.as_str()).collect();
            format!(
                "no variant named '{name}' in {} (names: {}{}; or give a row number)",
                table.display(),
                some.join(", "),
                if variants.len() > 5 { ", …" } else { "" }
            )
        })?;
    let r = v.recipe.as_ref().map_err(|e| anyhow::anyhow!("{e}"))?;
    let dir = runner::variant_dir(dir_template, v).map_err(anyhow::Error::msg)?;
    let r = runner::variant_recipe(r, out_dir, &dir);
    let base = recipe.parent().filter(|p| !p.as_os_str().is_empty());
    let mut text = format!(
        "# variant '{}' (row {}, seed {}) of {} over {}\n",
        v.name,
        v.row,
        v.seed,
        recipe.display(),
        table.display()
    );
    if let Some(b) = base {
        text.push_str(&format!(
            "# relative paths resolve against the recipe's folder: save this file in {}\n",
            b.display()
        ));
    }
    text.push_str(&r.to_toml_string()?);
    std::io::stdout().lock().write_all(text.as_bytes())?;
    Ok(())
}

fn merge(m: &MergeArgs, quiet: bool) -> Result<()> {
    let rep = runner::merge(&m.out_dir).map_err(anyhow::Error::msg)?;
    if m.json {
        writeln!(
            std::io::stdout().lock(),
            "{}",
            serde_json::to_string_pretty(&rep)?
        )?;
    }
    if !quiet {
        eprintln!(
            "{} manifest(s): {} of {} variant(s) ok, {} failed, {} missing → {}",
            rep.manifests.len(),
            rep.ok,
            rep.total,
            rep.failed.len(),
            rep.missing.len(),
            rep.merged.display()
        );
        for r in &rep.failed {
            eprintln!(
                "failed: {} (row {}): {}",
                r.name,
                r.row,
                r.error.as_deref().unwrap_or("")
            );
        }
        for (n, row) in rep.missing.iter().take(50) {
            eprintln!("missing: {n} (row {row})");
        }
        if rep.missing.len() > 50 {
            eprintln!("missing: … and {} more", rep.missing.len() - 50);
        }
    }
    if !rep.failed.is_empty() || !rep.missing.is_empty() {
        bail!(
            "{} variant(s) failed and {} are missing",
            rep.failed.len(),
            rep.missing.len()
        );
    }
    Ok(())
}

/// One progress bar with an ETA on a terminal; failures are printed (also when quiet).
struct Bar {
    bar: Option<indicatif::ProgressBar>,
}

impl Bar {
    fn new(quiet: bool) -> Bar {
        let bar = (!quiet && std::io::stderr().is_terminal()).then(|| {
            let b = indicatif::ProgressBar::new(0);
            b.set_style(
                indicatif::ProgressStyle::with_template(
                    "{bar:30} {pos}/{len} variants  {elapsed_precise}  ETA {eta}  {msg}",
                )
                .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
            );
            b.enable_steady_tick(std::time::Duration::from_millis(250));
            b
        });
        Bar { bar }
    }
    fn say(&self, line: &str) {
        match &self.bar {
            Some(b) => b.println(line),
            None => eprintln!("{line}"),
        }
    }
    fn finish(&self) {
        if let Some(b) = &self.bar {
            b.finish_and_clear();
        }
    }
}

impl BatchProgress for Bar {
    fn begin(&self, to_run: usize, skipped: usize) {
        if let Some(b) = &self.bar {
            b.set_length(to_run as u64);
            if skipped > 0 {
                b.set_message(format!("{skipped} skipped (unchanged)"));
            }
        }
    }
    fn finished(&self, r: &Record) {
        if r.status == Status::Failed {
            self.say(&format!(
                "failed: {} (row {}): {}",
                r.name,
                r.row,
                r.error.as_deref().unwrap_or("")
            ));
        }
        if let Some(b) = &self.bar {
            b.inc(1);
        }
    }
}
