//! The in-memory stages: load → repair → cut → paint → layout, giving a [`Product`].
//!
//! [`load_input`] reads and repairs once; [`build_from`] runs the rest on an already loaded
//! input, so an interactive front end re-cuts an upload on every change without reading it
//! again; [`build`] is both.

use crate::input::{self, Input};
use crate::{Context, PipelineError, Stage};
use tessera_cut::{cut, CutResult};
use tessera_design::layout::{apply, layout_cut};
use tessera_design::paint::{paint_detailed, PieceInfo};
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
    /// What the self-union did (`None`: it did not run).
    pub union: Option<tessera_union::UnionReport>,
    /// Why the self-union was skipped in `auto` mode (it failed; the mesh is cut as it is).
    pub union_skipped: Option<String>,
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
    /// What the self-union did (`None`: it did not run).
    pub union: Option<tessera_union::UnionReport>,
    /// Why the self-union was skipped (`auto` mode, it failed).
    pub union_skipped: Option<String>,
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
    let (mut inp, mut report): (Input, RepairReport) = input::load_repaired(spec, repair)?;
    ctx.progress.stage(Stage::Repair);
    for l in report.lines() {
        ctx.info(&format!("repair: {l}"));
    }
    ctx.check()?;
    let (union, union_skipped) = match input::self_union(&mut inp.mesh, &mut report, repair.union) {
        Ok(u) => (u, None),
        Err(source) if repair.union == tessera_mesh::UnionMode::Auto => {
            let why = format!("self-intersections left as they are: {source}");
            ctx.warn(&why);
            (None, Some(why))
        }
        Err(source) => {
            return Err(PipelineError::Union {
                input: spec.to_string(),
                source,
            })
        }
    };
    if let Some(u) = &union {
        for l in u.lines() {
            ctx.info(&l);
        }
    }
    Ok(LoadedInput {
        name: spec.to_string(),
        mesh: inp.mesh,
        format: inp.format,
        input_triangles: inp.input_triangles,
        repair: report,
        union,
        union_skipped,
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
    cut_paint_place(recipe, &loaded, ctx)
}

/// Computes the product of a recipe on an input already read and repaired (the recipe's
/// own input and repair sections are not consulted).
pub fn build_from(
    recipe: &Recipe,
    input: &LoadedInput,
    ctx: &Context,
) -> Result<Product, PipelineError> {
    validate(recipe)?;
    cut_paint_place(recipe, input, ctx)
}

/// [`build_from`] on a recipe already [`validate`]d (by [`build`], before reading).
fn cut_paint_place(
    recipe: &Recipe,
    input: &LoadedInput,
    ctx: &Context,
) -> Result<Product, PipelineError> {
    let sets = recipe.cut_sets().map_err(PipelineError::Recipe)?;
    ctx.enter(Stage::Cut)?;
    check_slab_thickness(recipe, &sets, &input.mesh, ctx)?;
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
    let Placed {
        assignments,
        layout,
        placed,
    } = paint_and_place(recipe, &result, ctx)?;
    Ok(Product {
        input_name: input.name.clone(),
        input_format: input.format.clone(),
        input_triangles: input.input_triangles,
        input_volume: input.mesh.volume(),
        repair: input.repair.clone(),
        union: input.union.clone(),
        union_skipped: input.union_skipped.clone(),
        cut: result,
        assignments,
        layout,
        placed,
    })
}

/// Parallel planes closer than this (mm) are refused before cutting: nothing prints that
/// thin, and a cut into so many slabs only exhausts time and memory (`--slabs z:100000` on an
/// 80 mm model).
pub const MIN_SLAB_MM: f64 = 0.01;

/// Parallel planes closer than this (mm, about two FDM layers) get a warning: such slabs may
/// not print.
pub const THIN_SLAB_MM: f64 = 0.2;

/// The thinnest slab of each parallel family, against [`MIN_SLAB_MM`] and [`THIN_SLAB_MM`].
fn check_slab_thickness(
    recipe: &Recipe,
    sets: &[tessera_cut::CutSet],
    mesh: &Mesh,
    ctx: &Context,
) -> Result<(), PipelineError> {
    for (i, set) in sets.iter().enumerate() {
        // A set that cannot be resolved is reported by the cut itself.
        let Ok(families) = set.resolve(mesh, i) else {
            continue;
        };
        for fam in families {
            let tessera_cut::spec::ResolvedFamily::Parallel(planes) = fam else {
                continue;
            };
            let offsets: Vec<f64> = planes.planes().iter().map(|p| p.offset).collect();
            let thinnest = offsets
                .windows(2)
                .map(|w| (w[1] - w[0]).abs())
                .fold(f64::INFINITY, f64::min);
            if !thinnest.is_finite() {
                continue;
            }
            let (kind, text) = recipe
                .cuts
                .get(i)
                .map(|c| (c.kind.key().to_string(), c.text.clone()))
                .unwrap_or_default();
            if thinnest < MIN_SLAB_MM {
                return Err(PipelineError::SlabsTooThin {
                    set: i + 1,
                    kind,
                    text,
                    thickness: thinnest,
                    limit: MIN_SLAB_MM,
                });
            }
            if thinnest < THIN_SLAB_MM {
                ctx.warn(&format!(
                    "cutting set {} ({kind} {text}): slabs {thinnest:.3} mm thick, thinner \
                     than {THIN_SLAB_MM} mm (about two layers) — they may not print",
                    i + 1,
                ));
            }
        }
    }
    Ok(())
}

/// What painting and placing a cut gives.
#[derive(Clone, Debug)]
pub struct Placed {
    /// One colour per piece.
    pub assignments: Vec<Assignment>,
    /// Where each piece goes in the print file.
    pub layout: Layout,
    /// The pieces with the layout applied.
    pub placed: Vec<Mesh>,
}

/// The paint and layout stages on an existing cut: what [`build_from`] does after cutting,
/// for a front end that changes only colours or the layout (no new cut). Paint warnings
/// (the colour budget) and the layout rule (exploded is a picture) arrive as messages.
pub fn paint_and_place(
    recipe: &Recipe,
    cut: &CutResult,
    ctx: &Context,
) -> Result<Placed, PipelineError> {
    let palette = recipe
        .paint
        .palette
        .resolve()
        .map_err(PipelineError::Recipe)?;
    ctx.enter(Stage::Paint)?;
    let infos = PieceInfo::from_cut(cut);
    let painting =
        paint_detailed(&infos, &recipe.paint, &palette).map_err(PipelineError::Design)?;
    for w in &painting.warnings {
        ctx.warn(&w.to_string());
    }
    let assignments = painting.assignments;
    ctx.enter(Stage::Layout)?;
    // Exploded is a picture: the print file is assembled unless the recipe asks for an
    // exploded print explicitly (then with a warning); previews stay exploded.
    let (print_layout, layout_warning) = recipe.layout.for_print();
    if let Some(w) = layout_warning {
        ctx.warn(&w.to_string());
    }
    let layout =
        layout_cut(&cut.pieces, &assignments, &print_layout).map_err(PipelineError::Design)?;
    let placed = cut
        .pieces
        .iter()
        .zip(&layout.placements)
        .map(|(piece, pl)| apply(&piece.mesh, pl))
        .collect();
    Ok(Placed {
        assignments,
        layout,
        placed,
    })
}
