//! The server's one door to the pipeline (`tessera-pipeline`): load + repair an input once,
//! cut it again on every edit, paint and lay out, export — so the Studio, the CLI and
//! recipes give the same product and the same files.
//!
//! - [`load`] is [`tessera_pipeline::load_input`]; [`build`] is
//!   [`tessera_pipeline::build_from`] (cut → paint → layout).
//! - A change of colours or layout only does not cut again: [`repaint`] paints and lays out
//!   the session's cached cut with the same calls `build_from` makes after its cut (the one
//!   place the chain is repeated here; a `build_on_cut` in the pipeline would remove it).
//! - With no cutting set the model is one piece ([`whole`]), so the page shows it before the
//!   first cut (the pipeline refuses a recipe without sets, as `tessera run` should).
//! - Exports go through [`tessera_pipeline::write`] into a folder of the session's, and are
//!   read back: the bytes `tessera run` would write for the same recipe.
//!
//! The cut is cached as a [`Cut`]: the pieces with the recipe's `[[connectors]]` built in
//! (pins appended as pieces), the connector report and the pipeline's warnings, so a
//! repaint keeps the pins and the notes of the cut that made them.
//!
//! Cancellation is the pipeline's [`CancelToken`], checked between stages and, inside the
//! cut, before each surface cut (the pipeline hands the token to the cutter as its
//! [`tessera_cut::CutObserver`]): a superseded cut stops within one surface cut.

use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex};
use tessera_connect::ConnectReport;
use tessera_cut::CutResult;
use tessera_design::recipe::Flavor;
use tessera_design::{Assignment, Layout, Recipe};
use tessera_mesh::Mesh;
pub use tessera_pipeline::CancelToken;
use tessera_pipeline::{Context, LoadedInput, PipelineError};
use tessera_repair::RepairOptions;

/// Why a stage did not produce its result.
#[derive(Debug, Clone, PartialEq)]
pub enum EngineError {
    /// A newer request superseded this one.
    Cancelled,
    /// The user's input or recipe cannot be used; the message says why, in words.
    Failed(String),
}

impl std::fmt::Display for EngineError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            EngineError::Cancelled => write!(f, "cancelled by a newer request"),
            EngineError::Failed(m) => write!(f, "{m}"),
        }
    }
}

/// The error and its causes in one line ("cannot read x.stl: file ends early: …").
fn words(e: &(dyn std::error::Error + 'static)) -> String {
    let mut s = e.to_string();
    let mut cur = e.source();
    while let Some(c) = cur {
        let t = c.to_string();
        if !s.contains(&t) {
            s.push_str(": ");
            s.push_str(&t);
        }
        cur = c.source();
    }
    s
}

impl From<PipelineError> for EngineError {
    fn from(e: PipelineError) -> Self {
        match e {
            PipelineError::Cancelled => EngineError::Cancelled,
            e => EngineError::Failed(words(&e)),
        }
    }
}

fn failed(e: impl std::error::Error + 'static) -> EngineError {
    EngineError::Failed(words(&e))
}

/// Keeps the pipeline's warnings (one line each) for the page: those of the cut stage
/// (cached with the cut) apart from those of painting and placing (made again every time).
#[derive(Default)]
struct Warnings(Mutex<WarningLines>);

#[derive(Default)]
struct WarningLines {
    stage: Option<tessera_pipeline::Stage>,
    cut: Vec<String>,
    later: Vec<String>,
}

impl tessera_pipeline::Progress for Warnings {
    fn stage(&self, stage: tessera_pipeline::Stage) {
        if let Ok(mut w) = self.0.lock() {
            w.stage = Some(stage);
        }
    }
    fn message(&self, level: tessera_pipeline::Level, text: &str) {
        if level != tessera_pipeline::Level::Warning {
            return;
        }
        if let Ok(mut w) = self.0.lock() {
            let line = text.to_string();
            match w.stage {
                Some(tessera_pipeline::Stage::Paint | tessera_pipeline::Stage::Layout) => {
                    w.later.push(line)
                }
                _ => w.cut.push(line),
            }
        }
    }
}

impl Warnings {
    /// (the cut's warnings, painting's and placing's).
    fn take(&self) -> (Vec<String>, Vec<String>) {
        match self.0.lock() {
            Ok(mut w) => (std::mem::take(&mut w.cut), std::mem::take(&mut w.later)),
            Err(_) => Default::default(),
        }
    }
}

fn context(cancel: &CancelToken, progress: Arc<dyn tessera_pipeline::Progress>) -> Context {
    Context {
        progress,
        cancel: cancel.clone(),
    }
}

/// A loaded and repaired input.
pub struct Input {
    /// The pipeline's loaded input (the repaired mesh, format, repair report).
    pub loaded: LoadedInput,
    /// The repair options used (the input is repaired again when the recipe's differ).
    pub repair_options: RepairOptions,
}

impl Input {
    /// The repaired mesh.
    pub fn mesh(&self) -> &Mesh {
        &self.loaded.mesh
    }
}

/// Loads `spec` (`demo:NAME?…` or a path the server chose) and repairs it; messages and
/// exports name it `shown` (the user's file name, never the server's path).
pub fn load(spec: &str, shown: &str, repair: &RepairOptions) -> Result<Input, EngineError> {
    let mut loaded = tessera_pipeline::load_input(spec, repair, &Context::quiet())?;
    loaded.name = shown.to_string();
    if loaded.mesh.triangles.is_empty() {
        return Err(EngineError::Failed(
            "the file holds no triangles (is it a mesh?)".into(),
        ));
    }
    Ok(Input {
        loaded,
        repair_options: repair.clone(),
    })
}

/// What decides the cut: the cutting sets, cut options and connectors (JSON text; equal
/// keys, equal cut).
pub fn cut_key(recipe: &Recipe) -> String {
    serde_json::json!({
        "cuts": recipe.cuts,
        "options": recipe.cut_options,
        "connectors": recipe.connectors,
    })
    .to_string()
}

/// A cut as the session caches it.
#[derive(Clone)]
pub struct Cut {
    /// The pieces (connectors built in, pins appended as pieces).
    pub result: Arc<CutResult>,
    /// The connectors placed and the caps that got none.
    pub connectors: Arc<ConnectReport>,
    /// The pipeline's warnings while cutting (cut, connectors), one line each.
    pub warnings: Arc<Vec<String>>,
}

/// A painted, laid-out product.
pub struct Product {
    /// The cut (shared with the session's cache).
    pub cut: Arc<CutResult>,
    /// The connector report of the cut.
    pub connectors: Arc<ConnectReport>,
    /// The cut's warnings.
    pub cut_warnings: Arc<Vec<String>>,
    /// Painting's and placing's warnings (the colour budget, …).
    pub warnings: Vec<String>,
    /// One colour per piece.
    pub assignments: Vec<Assignment>,
    /// Placements (of the print file: exploded is assembled unless `print_exploded`).
    pub layout: Layout,
    /// The pieces with the layout applied (what the print file holds).
    pub placed: Vec<Mesh>,
    /// What the view shows when it differs from `placed`: the exploded picture of a
    /// recipe whose print file is assembled ([`tessera_design::recipe::LayoutSpec::for_print`]).
    pub view: Option<Vec<Mesh>>,
    /// Exact piece volumes (mm³).
    pub volumes: Vec<f64>,
}

/// Cuts, paints and lays out: [`tessera_pipeline::build_from`] (or [`whole`] without sets).
pub fn build(recipe: &Recipe, input: &Input, cancel: &CancelToken) -> Result<Product, EngineError> {
    if recipe.cuts.is_empty() {
        let cut = Cut {
            result: Arc::new(whole(input.mesh())),
            connectors: Arc::default(),
            warnings: Arc::default(),
        };
        return repaint(recipe, cut, cancel);
    }
    let warnings = Arc::new(Warnings::default());
    let p =
        tessera_pipeline::build_from(recipe, &input.loaded, &context(cancel, warnings.clone()))?;
    let volumes = p.cut.pieces.iter().map(|q| q.mesh.volume()).collect();
    let (cut_warnings, paint_warnings) = warnings.take();
    let view = exploded_view(recipe, &p.cut, cancel)?;
    Ok(Product {
        view,
        cut: Arc::new(p.cut),
        connectors: Arc::new(p.connectors),
        cut_warnings: Arc::new(cut_warnings),
        warnings: paint_warnings,
        assignments: p.assignments,
        layout: p.layout,
        placed: p.placed,
        volumes,
    })
}

impl Product {
    /// The cut, for the session's cache.
    pub fn cached(&self) -> Cut {
        Cut {
            result: self.cut.clone(),
            connectors: self.connectors.clone(),
            warnings: self.cut_warnings.clone(),
        }
    }
}

/// The uncut model as one piece.
pub fn whole(mesh: &Mesh) -> CutResult {
    let origins = (0..mesh.triangles.len() as u32)
        .map(|f| tessera_cut::OriginCode::pack(tessera_cut::FaceOrigin::Surface { source_face: f }))
        .collect();
    CutResult {
        pieces: vec![tessera_cut::Piece {
            mesh: mesh.clone(),
            origins,
            cell: Vec::new(),
            neighbors: Vec::new(),
        }],
        caps: Vec::new(),
        warnings: Vec::new(),
    }
}

/// Paints and lays out an existing cut (what `build_from` does after cutting).
pub fn repaint(recipe: &Recipe, cut: Cut, cancel: &CancelToken) -> Result<Product, EngineError> {
    if cancel.is_cancelled() {
        return Err(EngineError::Cancelled);
    }
    recipe.validate().map_err(failed)?;
    // The pipeline's own paint and layout stages, so the Studio colours and places exactly
    // as `tessera run` does.
    let (
        tessera_pipeline::Placed {
            assignments,
            layout,
            placed,
        },
        warnings,
    ) = {
        let w = Arc::new(Warnings::default());
        let placed =
            tessera_pipeline::paint_and_place(recipe, &cut.result, &context(cancel, w.clone()))
                .map_err(EngineError::from)?;
        (placed, w.take().1)
    };
    let volumes = cut.result.pieces.iter().map(|p| p.mesh.volume()).collect();
    let view = exploded_view(recipe, &cut.result, cancel)?;
    Ok(Product {
        view,
        cut: cut.result,
        connectors: cut.connectors,
        cut_warnings: cut.warnings,
        warnings,
        assignments,
        layout,
        placed,
        volumes,
    })
}

/// The exploded picture when the recipe explodes only the picture (`mode = "exploded"`
/// without `print_exploded`: the pipeline places the print file assembled), else `None`.
fn exploded_view(
    recipe: &Recipe,
    cut: &CutResult,
    cancel: &CancelToken,
) -> Result<Option<Vec<Mesh>>, EngineError> {
    if recipe.layout.mode != tessera_design::recipe::LayoutMode::Exploded
        || recipe.layout.print_exploded
    {
        return Ok(None);
    }
    let mut r = recipe.clone();
    r.layout.print_exploded = true;
    let quiet = context(cancel, Arc::new(tessera_pipeline::Silent));
    let placed = tessera_pipeline::paint_and_place(&r, cut, &quiet).map_err(EngineError::from)?;
    Ok(Some(placed.placed))
}

impl Product {
    /// The pieces as the view shows them (the exploded picture, or the print file's).
    pub fn shown(&self) -> &[Mesh] {
        self.view.as_deref().unwrap_or(&self.placed)
    }
}

/// The pipeline's product for this one (a copy of the cut: exports are rare).
fn pipeline_product(prod: &Product, input: &Input, name: &str) -> tessera_pipeline::Product {
    tessera_pipeline::Product {
        input_name: name.to_string(),
        input_format: input.loaded.format.clone(),
        input_triangles: input.loaded.input_triangles,
        input_volume: input.mesh().volume(),
        repair: input.loaded.repair.clone(),
        union: input.loaded.union.clone(),
        union_skipped: input.loaded.union_skipped.clone(),
        // the Studio does not carve hollow-outs (yet)
        hollow: None,
        cut: (*prod.cut).clone(),
        connectors: (*prod.connectors).clone(),
        assignments: prod.assignments.clone(),
        layout: prod.layout.clone(),
        placed: prod.placed.clone(),
    }
}

/// Per-colour totals.
pub fn totals(
    prod: &Product,
    density: f64,
) -> Result<Vec<tessera_design::summary::ColorTotal>, EngineError> {
    tessera_design::summary::color_totals(&prod.volumes, &prod.assignments, density).map_err(failed)
}

/// What to export.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Export {
    /// A 3MF of this flavour.
    ThreeMf(Flavor),
    /// One STL per piece (+ plates in plates layout), zipped with `summary.json`.
    StlFolder,
    /// OBJ + MTL (+ summary), zipped.
    Obj,
    /// GLB.
    Glb,
}

/// Writes `what` with the pipeline into a fresh folder under `dir`, returns every file it
/// wrote (name, bytes) and removes the folder. `title` names the files.
pub fn export(
    what: Export,
    prod: &Product,
    recipe: &Recipe,
    input: &Input,
    input_name: &str,
    title: &str,
    dir: &Path,
) -> Result<Vec<(String, Vec<u8>)>, EngineError> {
    let work = dir.join(format!("export-{}", std::process::id() ^ rand_u32()));
    let _ = std::fs::remove_dir_all(&work);
    std::fs::create_dir_all(&work)
        .map_err(|e| EngineError::Failed(format!("cannot make the export folder: {e}")))?;
    let mut r = recipe.clone();
    r.base_dir = work.clone();
    r.output.preview = false;
    let (path, flavor) = match what {
        Export::ThreeMf(f) => (format!("{title}.3mf"), f),
        Export::StlFolder => (format!("{title}-pieces"), r.output.flavor),
        Export::Obj => (format!("{title}.obj"), r.output.flavor),
        Export::Glb => (format!("{title}.glb"), r.output.flavor),
    };
    r.output.path = path;
    r.output.flavor = flavor;
    let pp = pipeline_product(prod, input, input_name);
    let opts = tessera_pipeline::WriteOptions {
        color_names_in_files: true,
    };
    let result =
        tessera_pipeline::write(&r, &pp, &opts, &Context::quiet()).map_err(EngineError::from);
    let mut files = Vec::new();
    if result.is_ok() {
        collect(&work, &work, &mut files);
    }
    let _ = std::fs::remove_dir_all(&work);
    result?;
    files.sort();
    Ok(files)
}

fn collect(root: &Path, dir: &Path, out: &mut Vec<(String, Vec<u8>)>) {
    let Ok(rd) = std::fs::read_dir(dir) else {
        return;
    };
    for e in rd.flatten() {
        let p: PathBuf = e.path();
        if p.is_dir() {
            collect(root, &p, out);
        } else if let Ok(bytes) = std::fs::read(&p) {
            let rel = p
                .strip_prefix(root)
                .unwrap_or(&p)
                .to_string_lossy()
                .replace('\\', "/");
            out.push((rel, bytes));
        }
    }
}

fn rand_u32() -> u32 {
    use std::hash::{BuildHasher, Hasher};
    let mut h = std::collections::hash_map::RandomState::new().build_hasher();
    h.write_u8(0);
    h.finish() as u32
}

/// A PNG preview through the pipeline (the layout, or the exploded assembly with numbers).
pub fn preview_png(
    prod: &Product,
    input: &Input,
    recipe: &Recipe,
    exploded_view: bool,
) -> Result<Vec<u8>, EngineError> {
    let pp = pipeline_product(prod, input, &recipe.input.mesh);
    let o = if exploded_view {
        tessera_pipeline::PreviewOptions::assembly(recipe.layout.gap.max(1.0))
    } else {
        tessera_pipeline::PreviewOptions::layout()
    };
    let img = tessera_pipeline::preview(&pp, &o)?;
    img.encode_png().map_err(failed)
}
