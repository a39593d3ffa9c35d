//! Tessera's product pipeline as a library: **load → repair → cut → paint → layout → write →
//! preview**, the one place these stages are chained. The CLI (`tessera cut`, `tessera run`,
//! `tessera render`), the batch runner and the web server all drive it, so they give the same
//! product and the same bytes for the same recipe.
//!
//! - [`load_input`] reads and repairs a mesh once; [`build_from`] cuts, paints and places it
//!   (again and again, for an interactive front end); [`build`] is both.
//! - [`write()`] writes the recipe's output and `summary.json`; [`preview()`] draws it.
//! - [`run`] is the whole job, as `tessera run` does it.
//! - [`batch`] runs one recipe over a table of variants: parallel, resumable, sharded.
//!
//! Front ends see progress through the [`Progress`] trait and stop a job with a
//! [`CancelToken`]; failures are typed ([`PipelineError`], with [`ErrorKind`] for exit and
//! status codes). The pipeline prints nothing and changes no process-wide state.
//!
//! ```
//! use tessera_pipeline::{build, Context};
//! let mut recipe = tessera_design::Recipe::new("demo:vase");
//! recipe.cuts.push(tessera_design::recipe::CutEntry::new(
//!     tessera_design::recipe::CutKind::Slabs,
//!     "z:3",
//! ));
//! let product = build(&recipe, &Context::quiet()).unwrap();
//! assert_eq!(product.cut.pieces.len(), 3);
//! ```

pub mod batch;
mod build;
mod context;
mod error;
pub mod input;
pub mod marks;
mod preview;
pub mod summary;
mod write;

pub use build::{
    build, build_from, coupon_product, input_spec, load_input, paint_and_place, validate,
    LoadedInput, Placed, Product, MIN_SLAB_MM, THIN_SLAB_MM,
};
pub use context::{CancelToken, Context, Level, Progress, Silent, Stage};
pub use error::{ErrorKind, PipelineError};
pub use preview::{preview, write_png, PreviewOptions};
pub use summary::Summary;
pub use write::{
    recipe_inputs, safe_name, side_files, write, write_bytes, write_text, SideFiles, WriteOptions,
    Written,
};

/// Options of a whole [`run`].
#[derive(Clone, Copy, Debug, Default)]
pub struct RunOptions {
    /// How files are named.
    pub write: WriteOptions,
}

/// What a whole [`run`] produced.
#[derive(Clone, Debug)]
pub struct RunOutput {
    /// The product in memory.
    pub product: Product,
    /// The files written and the summary.
    pub written: Written,
}

/// Runs a recipe end to end: build, write, and (if the recipe asks) the previews beside the
/// summary (see [`SideFiles`]).
pub fn run(recipe: &Recipe, opts: &RunOptions, ctx: &Context) -> Result<RunOutput, PipelineError> {
    let product = build(recipe, ctx)?;
    let written = write(recipe, &product, &opts.write, ctx)?;
    if recipe.output.preview {
        ctx.enter(Stage::Preview)?;
        // The two pictures are independent: drawn and encoded side by side, so the serial
        // parts of one (labels, PNG encoding) overlap the other.
        let draw = |o: PreviewOptions, path: &std::path::Path| {
            preview(&product, &o).and_then(|img| write_png(path, &img))
        };
        let (layout, sheet) = rayon::join(
            || draw(PreviewOptions::layout(), &written.side.preview),
            || {
                draw(
                    PreviewOptions::assembly(recipe.layout.gap),
                    &written.side.assembly,
                )
            },
        );
        layout?;
        ctx.progress.count(Stage::Preview, 1, 2);
        sheet?;
        ctx.progress.count(Stage::Preview, 2, 2);
    }
    Ok(RunOutput { product, written })
}

use tessera_design::Recipe;
