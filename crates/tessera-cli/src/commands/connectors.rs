//! `tessera connectors coupon`: the calibration coupon of a connector.

use crate::commands::design::DesignFlags;
use crate::progress::TermProgress;
use anyhow::Result;
use clap::{Args, Subcommand};
use std::io::Write;
use std::path::PathBuf;
use std::sync::Arc;
use tessera_design::{LayoutMode, Recipe};

/// Connector commands.
#[derive(Subcommand, Debug)]
pub enum ConnectorsCommand {
    /// Write a test pair: one connector at several clearances in a small bar cut in two, each
    /// labelled by 1, 2, 3, ... pits beside it, so one print tells which fit your printer
    /// gives (then set `clearance=` in --connectors or the recipe).
    Coupon(CouponArgs),
}

/// `tessera connectors coupon`.
#[derive(Args, Debug)]
pub struct CouponArgs {
    /// The connector to test (`KIND:key=value,...`, as for `tessera cut --connectors`).
    #[arg(long, default_value = "dowel", value_name = "KIND:key=value,...")]
    pub connector: String,
    /// Clearances per side to try (mm), left to right.
    #[arg(
        long,
        value_delimiter = ',',
        default_value = "0.05,0.1,0.15,0.2,0.3,0.4",
        value_name = "MM,MM,..."
    )]
    pub clearances: Vec<f64>,
    /// Output: NAME.3mf (or a folder, .stl, ...) with summary.json beside it.
    #[arg(short, long, value_name = "OUT")]
    pub output: PathBuf,
    #[command(flatten)]
    pub design: DesignFlags,
}

/// Runs a connectors subcommand.
pub fn run(cmd: &ConnectorsCommand, quiet: bool) -> Result<()> {
    let ConnectorsCommand::Coupon(args) = cmd;
    let spec = tessera_connect::ConnectorSpec::parse(&args.connector)
        .map_err(|e| crate::usage::usage!("--connector: {e}"))?;
    let mut recipe = Recipe::new("demo:coupon");
    recipe.layout.mode = LayoutMode::Plates;
    recipe.output.path = args.output.display().to_string();
    args.design.apply(&mut recipe)?;
    recipe.connectors = vec![spec.clone()];
    recipe.output.preview = false;
    let progress = Arc::new(TermProgress::new(quiet));
    let ctx = tessera_pipeline::Context::new(progress.clone());
    let prod =
        tessera_pipeline::coupon_product(&recipe, &spec, &args.clearances, &ctx).map_err(|e| {
            match e.kind() {
                tessera_pipeline::ErrorKind::Usage => crate::usage::usage!("{e}"),
                _ => anyhow::Error::new(e),
            }
        })?;
    let written = tessera_pipeline::write(&recipe, &prod, &Default::default(), &ctx)?;
    progress.finish();
    let w = &mut std::io::stdout().lock();
    if !quiet {
        writeln!(
            w,
            "coupon: {} {} d={} mm → {}",
            spec.kind.key(),
            spec.shape().key(),
            spec.size(),
            recipe.output_path().display()
        )?;
        for (i, c) in prod.connectors.connectors.iter().enumerate() {
            writeln!(
                w,
                "  {} pit(s): clearance {:.3} mm per side",
                i + 1,
                c.clearance
            )?;
        }
        writeln!(
            w,
            "print both halves{}, try each connector, and use the clearance of the best fit",
            if spec.kind == tessera_connect::Kind::Dowel {
                " and the pins"
            } else {
                ""
            }
        )?;
    }
    let _ = written;
    Ok(())
}
