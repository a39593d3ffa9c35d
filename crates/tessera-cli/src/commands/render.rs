//! `tessera render INPUT-or-RECIPE -o preview.png`: a PNG preview from our software rasterizer.

use crate::progress::TermProgress;
use anyhow::{Context, Result};
use clap::Args;
use std::path::PathBuf;
use std::sync::Arc;
use tessera_design::Recipe;
use tessera_pipeline::PreviewOptions;

/// Arguments of `tessera render`.
#[derive(Args, Debug)]
pub struct RenderArgs {
    /// A mesh (file or demo:NAME), or a recipe (.toml): then its pieces are drawn in their
    /// colours.
    pub input: String,
    /// The PNG to write.
    #[arg(short, long)]
    pub output: PathBuf,
    /// View: iso, front, back, top, bottom, left, right (side = right), or AZIMUTH,ELEVATION in
    /// degrees.
    #[arg(long, default_value = "iso", allow_hyphen_values = true)]
    pub view: String,
    /// Image size WIDTHxHEIGHT.
    #[arg(long, default_value = "1024x768")]
    pub size: String,
    /// Recipes: draw the pieces moved apart (the assembly sheet).
    #[arg(long)]
    pub exploded: bool,
    /// Recipes: draw each piece's number.
    #[arg(long)]
    pub labels: bool,
}

fn parse_size(s: &str) -> Result<(u32, u32)> {
    let (w, h) = s
        .split_once(['x', 'X'])
        .ok_or_else(|| crate::usage!("--size {s}: expected WIDTHxHEIGHT, e.g. 1024x768"))?;
    let w: u32 = w
        .trim()
        .parse()
        .map_err(|_| crate::usage!("--size {s}: bad width"))?;
    let h: u32 = h
        .trim()
        .parse()
        .map_err(|_| crate::usage!("--size {s}: bad height"))?;
    Ok((w, h))
}

/// Runs `tessera render`.
pub fn run(args: &RenderArgs, quiet: bool) -> Result<()> {
    let view = tessera_render::parse_view(&args.view)?;
    let size = parse_size(&args.size)?;
    let inputs = tessera_pipeline::input::file_inputs([args.input.as_str()]);
    tessera_io::ensure_not_input(&args.output, &inputs)?;
    let img = if args.input.ends_with(".toml") {
        let recipe = Recipe::from_file(&args.input)
            .with_context(|| format!("cannot use the recipe {}", args.input))?;
        let progress = Arc::new(TermProgress::new(quiet));
        let prod =
            tessera_pipeline::build(&recipe, &tessera_pipeline::Context::new(progress.clone()));
        progress.finish();
        tessera_pipeline::preview(
            &prod?,
            &PreviewOptions {
                view,
                size,
                exploded: args.exploded,
                labels: args.labels,
                gap: recipe.layout.gap.max(1.0),
            },
        )?
    } else {
        let mut inp = tessera_pipeline::input::load(&args.input)?;
        tessera_mesh::weld::weld(&mut inp.mesh, None);
        let obj = tessera_render::SceneObject::new(&inp.mesh, [200, 170, 120]);
        tessera_render::render(
            &[obj],
            &tessera_render::RenderOptions {
                width: size.0,
                height: size.1,
                view,
                supersample: 2,
                ..Default::default()
            },
        )?
    };
    tessera_pipeline::write_png(&args.output, &img)?;
    if !quiet {
        eprintln!("wrote {}", args.output.display());
    }
    Ok(())
}
