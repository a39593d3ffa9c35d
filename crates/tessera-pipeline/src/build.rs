//! The in-memory stages: load → repair → cut → paint → layout, giving a [`Product`].
//!
//! [`load_input`] reads and repairs once; [`build_from`] runs the rest on an already loaded
//! input, so an interactive front end re-cuts an upload on every change without reading it
//! again; [`build`] is both.

use crate::input::{self, Input};
use crate::{Context, PipelineError, Stage};
use tessera_cut::CutResult;
use tessera_design::layout::{apply, layout_cut};
use tessera_design::paint::{over_budget, paint_detailed, PieceInfo};
use tessera_design::recipe::InputSource;
use tessera_design::PaintWarning;
use tessera_design::{Assignment, Layout, Recipe};
use tessera_mesh::Mesh;
use tessera_repair::{RepairOptions, RepairReport};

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
    /// What the Voronoi hollow-out (`[hollow]`) did; the cut then cut its lattice.
    pub hollow: Option<tessera_cut::voronoi::hollow::HollowReport>,
    /// The cut, with connectors built into its pieces and their pins appended as pieces.
    pub cut: CutResult,
    /// The connectors placed and the caps that got none.
    pub connectors: tessera_connect::ConnectReport,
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

/// The largest mesh (triangles) the self-union's `auto` mode checks for self-intersections.
/// The intersection test is linear in the triangles and costs a few times the load
/// (docs/benchmarks.md, "Self-union and repair": at 1M about what one plane cut costs), so a
/// clean mesh of any common size pays only that; the limit guards against the memory and time
/// of huge inputs (the test's grid and pair buffers come on top of the mesh): above it `auto`
/// skips the test, says so, and leaves overlapping shells as they are; `always` runs it at any
/// size.
pub const AUTO_UNION_MAX_TRIANGLES: usize = 4_000_000;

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
    let big = inp.mesh.triangles.len() > AUTO_UNION_MAX_TRIANGLES;
    let mode = if repair.union == tessera_repair::UnionMode::Auto && big {
        ctx.info(&format!(
            "self-union: not checked ({} triangles is more than the {} that `auto` checks; \
             --union=always or repair.union = \"always\" runs it)",
            inp.mesh.triangles.len(),
            AUTO_UNION_MAX_TRIANGLES
        ));
        tessera_repair::UnionMode::Never
    } else {
        repair.union
    };
    let (union, union_skipped) = match input::self_union(&mut inp.mesh, &mut report, mode) {
        Ok(u) => (u, None),
        Err(source) if repair.union == tessera_repair::UnionMode::Auto => {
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
    // a hollow-out alone is a product too: its lattice is one piece
    if sets.is_empty() && recipe.hollow.is_none() {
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

/// The cut's progress (surface cuts done of the current family) as [`Stage::Cut`] counts,
/// and the job's cancellation as the cut's.
struct CutWatch<'a>(&'a Context);

impl tessera_cut::CutObserver for CutWatch<'_> {
    fn progress(&self, _set: usize, done: u64, total: u64) {
        self.0.progress.count(Stage::Cut, done, total);
    }
    fn cancelled(&self) -> bool {
        self.0.cancel.is_cancelled()
    }
}

/// [`build_from`] on a recipe already [`validate`]d (by [`build`], before reading).
fn cut_paint_place(
    recipe: &Recipe,
    input: &LoadedInput,
    ctx: &Context,
) -> Result<Product, PipelineError> {
    let sets = recipe.cut_sets().map_err(PipelineError::Recipe)?;
    ctx.enter(Stage::Cut)?;
    let lattice = hollow_out(recipe, input, ctx)?;
    let (mesh, hollow) = match &lattice {
        Some(h) => (&h.mesh, Some(h.report.clone())),
        None => (&input.mesh, None),
    };
    check_slab_thickness(recipe, &sets, mesh, ctx)?;
    let mut cut_options = recipe.cut_options();
    // Repair has just found the mesh closed and manifold (its report's `closed` is the cut's
    // input condition): the cut need not check it again. Otherwise the cut's own check names
    // the defects (or, with allow_open, cuts anyway). A lattice was checked closed by the
    // hollow-out.
    if input.repair.remaining.is_empty() || lattice.is_some() {
        cut_options.check_input = false;
    }
    let watch = CutWatch(ctx);
    let mut result = tessera_cut::cut_observed(mesh, &sets, &cut_options, &watch).map_err(
        |source| match source {
            tessera_cut::CutError::Cancelled => PipelineError::Cancelled,
            source => PipelineError::Cut {
                input: input.name.clone(),
                source,
            },
        },
    )?;
    for w in &result.warnings {
        ctx.warn(&w.to_string());
    }
    let connectors = add_connectors(recipe, &mut result, ctx)?;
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
        hollow,
        cut: result,
        connectors,
        assignments,
        layout,
        placed,
    })
}

/// The recipe's `[hollow]` carved out of the input (`None` without one).
fn hollow_out(
    recipe: &Recipe,
    input: &LoadedInput,
    ctx: &Context,
) -> Result<Option<tessera_cut::voronoi::hollow::Hollowed>, PipelineError> {
    let Some(spec) = recipe.hollow_spec().map_err(PipelineError::Recipe)? else {
        return Ok(None);
    };
    let h = tessera_cut::voronoi::hollow::hollow(&input.mesh, &spec).map_err(|source| {
        PipelineError::Hollow {
            input: input.name.clone(),
            source,
        }
    })?;
    let r = &h.report;
    ctx.info(&format!(
        "hollow-out: {} windows in {} Voronoi cells ({} kept solid by keep=, {} too small), \
         ribs {} mm; {:.0} of {:.0} mm³ left",
        r.windows, r.cells, r.kept, r.solid, r.rib, r.volume, r.input_volume
    ));
    if r.dropped_bits > 0 {
        ctx.warn(&format!(
            "hollow-out: {} loose bit(s) of rib cut free by the windows were dropped ({:.3} \
             mm³)",
            r.dropped_bits, r.dropped_volume
        ));
    }
    ctx.check()?;
    Ok(Some(h))
}

/// The recipe's `[[connectors]]` built into the cut (nothing without them); caps that got
/// none, or only one round connector, are reported as warnings.
fn add_connectors(
    recipe: &Recipe,
    result: &mut CutResult,
    ctx: &Context,
) -> Result<tessera_connect::ConnectReport, PipelineError> {
    let report =
        tessera_connect::connect(result, &recipe.connectors).map_err(PipelineError::Connect)?;
    if recipe.connectors.is_empty() {
        return Ok(report);
    }
    ctx.info(&format!(
        "connectors: {} placed, {} pin(s)",
        report.connectors.len(),
        result.pieces.len() - report.cut_pieces
    ));
    for s in &report.skipped {
        let why = match &s.reason {
            tessera_connect::SkipReason::TooSmall { room, needed } => format!(
                "too small (the connector needs {needed:.2} mm from every edge, the cap has {})",
                if room.is_finite() {
                    format!("{room:.2} mm")
                } else {
                    "no room where both pieces are deep enough".into()
                }
            ),
            tessera_connect::SkipReason::NoWall { tried, wall } => format!(
                "the pieces are too thin there: none of the {tried} places tried keeps a \
                 {wall:.2} mm wall around the hole (a shorter or thinner connector may fit)"
            ),
            tessera_connect::SkipReason::Curved => "curved".into(),
            tessera_connect::SkipReason::Build { message } => message.clone(),
        };
        ctx.warn(&format!(
            "no connector on the cap of set {} plane {} between pieces {} and {}: {why}",
            s.set + 1,
            s.plane + 1,
            s.pieces[0] + 1,
            s.pieces[1] + 1
        ));
    }
    for c in &report.can_turn {
        ctx.warn(&format!(
            "one round connector only on the cap of set {} plane {} between pieces {} and {}: they can turn about it (a key locks them)",
            c.set + 1,
            c.plane + 1,
            c.pieces[0] + 1,
            c.pieces[1] + 1
        ));
    }
    Ok(report)
}

/// The calibration coupon of a connector ([`tessera_connect::coupon`]: the connector at each
/// clearance in a bar cut in two) as a product, painted and placed by `recipe` (its input,
/// cutting sets and connectors are not used), ready for [`crate::write`].
pub fn coupon_product(
    recipe: &Recipe,
    spec: &tessera_connect::ConnectorSpec,
    clearances: &[f64],
    ctx: &Context,
) -> Result<Product, PipelineError> {
    ctx.enter(Stage::Cut)?;
    let c = tessera_connect::coupon::coupon(spec, clearances).map_err(PipelineError::Connect)?;
    let Placed {
        assignments,
        layout,
        placed,
    } = paint_and_place(recipe, &c.cut, ctx)?;
    let input_volume = c.cut.pieces.iter().map(|p| p.mesh.volume()).sum();
    Ok(Product {
        input_name: "coupon".into(),
        input_format: "generated".into(),
        input_triangles: 0,
        input_volume,
        repair: RepairReport::default(),
        union: None,
        union_skipped: None,
        hollow: None,
        cut: c.cut,
        connectors: c.report,
        assignments,
        layout,
        placed,
    })
}

/// Pins (pieces made only of connector faces) take the colour and group of the piece they go
/// into (the first piece with faces of the same connector), so plates put them beside it.
fn pins_with_their_pieces(cut: &CutResult, assignments: &mut [tessera_design::Assignment]) {
    use tessera_cut::FaceOrigin;
    let connector_of = tessera_cut::Piece::pin_of;
    let pins: Vec<(usize, u32)> = cut
        .pieces
        .iter()
        .enumerate()
        .filter_map(|(i, p)| connector_of(p).map(|c| (i, c)))
        .collect();
    if pins.is_empty() {
        return;
    }
    let mut host: std::collections::HashMap<u32, usize> = std::collections::HashMap::new();
    for (i, p) in cut.pieces.iter().enumerate() {
        if connector_of(p).is_some() {
            continue;
        }
        for o in &p.origins {
            if let FaceOrigin::Connector { connector } = o.unpack() {
                host.entry(connector).or_insert(i);
            }
        }
    }
    for (pin, c) in pins {
        if let Some(&h) = host.get(&c) {
            if let (Some(a), true) = (assignments.get(h).cloned(), pin < assignments.len()) {
                let piece = assignments[pin].piece;
                assignments[pin] = tessera_design::Assignment { piece, ..a };
            }
        }
    }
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
    // the colour budget counts the colours written: pins take their pieces' colours, so it
    // is checked after they do (the colours they were painted with are never written)
    for w in &painting.warnings {
        if !matches!(w, PaintWarning::OverBudget { .. }) {
            ctx.warn(&w.to_string());
        }
    }
    let mut assignments = painting.assignments;
    pins_with_their_pieces(cut, &mut assignments);
    if let Some(w) = over_budget(&assignments, &recipe.paint) {
        ctx.warn(&w.to_string());
    }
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
