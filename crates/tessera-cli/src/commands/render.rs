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
        .ok_or_else(|| crate::usage::usage!("--size {s}: expected WIDTHxHEIGHT, e.g. 1024x768"))?;
    let w: u32 = w
        .trim()
        .parse()
        .map_err(|_| crate::usage::usage!("--size {s}: bad width"))?;
    let h: u32 = h
        .trim()
        .parse()
        .map_err(|_| crate::usage::usage!("--size {s}: bad height"))?;
    Ok((w, h))
}

/// Runs `tessera render`.
pub fn run(args: &RenderArgs, quiet: bool) -> Result<()> {
    let ext = args
        .output
        .extension()
        .map(|e| e.to_string_lossy().to_lowercase());
    crate::usage::ensure_usage!(
        ext.as_deref() == Some("png"),
        "-o {}: tessera render writes PNG images only; use a name ending in .png",
        args.output.display()
    );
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
                connectors: args.exploded,
                closed: !recipe.cut_options.allow_open,
            },
        )?
    } else if let Some(parts) = super::parts::read_parts(&args.input)? {
        // A multi-part 3MF (ours or a slicer's): each part in its own colour.
        let objects: Vec<tessera_render::SceneObject> = parts
            .iter()
            .enumerate()
            .map(|(i, p)| {
                let o =
                    tessera_render::SceneObject::new(&p.mesh, p.color.unwrap_or([200, 170, 120]));
                o.with_label((i + 1).to_string())
            })
            .collect();
        if args.exploded && !quiet {
            eprintln!("warning: --exploded applies to recipes only; the 3MF is drawn as it is");
        }
        tessera_render::render(
            &objects,
            &tessera_render::RenderOptions {
                width: size.0,
                height: size.1,
                view,
                labels: args.labels,
                supersample: 2,
                ..Default::default()
            },
        )?
    } else {
        if (args.exploded || args.labels) && !quiet {
            eprintln!(
                "warning: --exploded and --labels apply to recipes and multi-part 3MF files only"
            );
        }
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
