//! The in-memory stages: load → repair → cut → paint → layout, giving a [`Product`].
//!
//! [`load_input`] reads and repairs once; [`build_from`] runs the rest on an already loaded
//! input, so an interactive front end re-cuts an upload on every change without reading it
//! again; [`build`] is both.

use crate::input::{self, Input};
use crate::{Context, PipelineError, Stage};
use tessera_cut::{cut, CutResult};
use tessera_design::layout::{apply, layout_cut};
use tessera_design::paint::{paint, PieceInfo};
use tessera_design::recipe::InputSource;
use tessera_design::{Assignment, Layout, Recipe};
use tessera_mesh::{Mesh, RepairOptions, RepairReport};

/// An input mesh read and repaired, ready to be cut any number of times.
#[derive(Clone, Debug)]
pub struct LoadedInput {
    /// The input as the user named it (a path or `demo:NAME`).
    pub name: String,
    /// The repaired mesh.
    pub mesh: Mesh,
    /// Its format name.
    pub format: String,
    /// Triangles in the input file (after polygon triangulation, before repair).
    pub input_triangles: usize,
    /// What repair did and what is left.
    pub repair: RepairReport,
    /// Quirks noticed while reading.
    pub notes: Vec<String>,
}

/// A product computed in memory.
#[derive(Clone, Debug)]
pub struct Product {
    /// The input as given by the user.
    pub input_name: String,
    /// Its format.
    pub input_format: String,
    /// Triangles in the input file (after polygon triangulation, before repair).
    pub input_triangles: usize,
    /// Volume of the repaired input.
    pub input_volume: f64,
    /// What repair did.
    pub repair: RepairReport,
    /// The cut.
    pub cut: CutResult,
    /// One colour per piece.
    pub assignments: Vec<Assignment>,
    /// Where each piece goes.
    pub layout: Layout,
    /// The pieces with the layout applied.
    pub placed: Vec<Mesh>,
}

/// The input spelling of a recipe's mesh: its resolved path, or `demo:NAME`.
pub fn input_spec(recipe: &Recipe) -> String {
    match recipe.input_source() {
        InputSource::Demo(d) => format!("demo:{d}"),
        InputSource::File(p) => p.display().to_string(),
    }
}

/// Reads `spec` (a path or `demo:NAME`) and repairs it with `repair`, reporting each repair
/// step as a message.
pub fn load_input(
    spec: &str,
    repair: &RepairOptions,
    ctx: &Context,
) -> Result<LoadedInput, PipelineError> {
    ctx.enter(Stage::Read)?;
    let (inp, report): (Input, RepairReport) = input::load_repaired(spec, repair)?;
    ctx.progress.stage(Stage::Repair);
    for l in report.lines() {
        ctx.info(&format!("repair: {l}"));
    }
    Ok(LoadedInput {
        name: spec.to_string(),
        mesh: inp.mesh,
        format: inp.format,
        input_triangles: inp.input_triangles,
        repair: report,
        notes: inp.notes,
    })
}

/// Checks what can be checked of `recipe` before anything is read: its values and cutting
/// sets, its palette.
pub fn validate(recipe: &Recipe) -> Result<(), PipelineError> {
    recipe.validate().map_err(PipelineError::Recipe)?;
    let sets = recipe.cut_sets().map_err(PipelineError::Recipe)?;
    if sets.is_empty() {
        return Err(PipelineError::NoCuttingSet);
    }
    recipe
        .paint
        .palette
        .resolve()
        .map_err(PipelineError::Recipe)?;
    Ok(())
}

/// Computes the product of a recipe: reads and repairs its input, then [`build_from`].
pub fn build(recipe: &Recipe, ctx: &Context) -> Result<Product, PipelineError> {
    validate(recipe)?;
    let repair = recipe.repair.clone().unwrap_or_default();
    let mut loaded = load_input(&input_spec(recipe), &repair, ctx)?;
    // Messages and the summary name the input as the recipe wrote it.
    loaded.name = recipe.input.mesh.clone();
    build_from(recipe, &loaded, ctx)
}

/// Computes the product of a recipe on an input already read and repaired (the recipe's
/// own input and repair sections are not consulted).
pub fn build_from(
    recipe: &Recipe,
    input: &LoadedInput,
    ctx: &Context,
) -> Result<Product, PipelineError> {
    validate(recipe)?;
    let sets = recipe.cut_sets().map_err(PipelineError::Recipe)?;
    let palette = recipe
        .paint
        .palette
        .resolve()
        .map_err(PipelineError::Recipe)?;
    ctx.enter(Stage::Cut)?;
    let mut cut_options = recipe.cut_options();
    // Repair has just found the mesh closed and manifold (its report's `closed` is the cut's
    // input condition): the cut need not check it again. Otherwise the cut's own check names
    // the defects (or, with allow_open, cuts anyway).
    if input.repair.remaining.is_empty() {
        cut_options.check_input = false;
    }
    let result = cut(&input.mesh, &sets, &cut_options).map_err(|source| PipelineError::Cut {
        input: input.name.clone(),
        source,
    })?;
    for w in &result.warnings {
        ctx.warn(&w.to_string());
    }
    ctx.enter(Stage::Paint)?;
    let infos = PieceInfo::from_cut(&result);
    let assignments = paint(&infos, &recipe.paint, &palette).map_err(PipelineError::Design)?;
    ctx.enter(Stage::Layout)?;
    let layout =
        layout_cut(&result.pieces, &assignments, &recipe.layout).map_err(PipelineError::Design)?;
    let placed = result
        .pieces
        .iter()
        .zip(&layout.placements)
        .map(|(piece, pl)| apply(&piece.mesh, pl))
        .collect();
    Ok(Product {
        input_name: input.name.clone(),
        input_format: input.format.clone(),
        input_triangles: input.input_triangles,
        input_volume: input.mesh.volume(),
        repair: input.repair.clone(),
        cut: result,
        assignments,
        layout,
        placed,
    })
}
