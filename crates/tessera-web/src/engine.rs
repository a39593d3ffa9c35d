//! The adapter between the server and the pipeline: load + repair an input once, cut it
//! again on every edit, paint and lay out, export.
//!
//! This is the one module that knows how the library crates chain; everything above it works
//! with [`Input`], [`Product`] and [`CancelToken`]. It splits the pipeline in two so a change
//! of colours or layout does not cut again: [`cut_stage`] (the expensive part, cached by the
//! session under [`cut_key`]) and [`finish`] (paint + layout, milliseconds).
//!
//! Cancellation is checked between stages (the cutter itself cannot be interrupted yet).

use std::path::Path;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use tessera_cut::{cut, CutResult};
use tessera_design::layout::{apply, exploded, layout_cut, layout_pieces};
use tessera_design::paint::{paint, PieceInfo};
use tessera_design::recipe::Flavor;
use tessera_design::summary::color_totals;
use tessera_design::{Assignment, Layout, Recipe};
use tessera_io::colored::ColoredPart;
use tessera_mesh::{Mesh, RepairOptions, RepairReport};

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

fn failed(e: impl std::fmt::Display) -> EngineError {
    EngineError::Failed(e.to_string())
}

/// A cheap, clonable cancellation flag.
#[derive(Clone, Debug, Default)]
pub struct CancelToken(Arc<AtomicBool>);

impl CancelToken {
    /// A fresh, not cancelled token.
    pub fn new() -> Self {
        Self::default()
    }
    /// Cancels every clone.
    pub fn cancel(&self) {
        self.0.store(true, Ordering::SeqCst);
    }
    /// Whether [`CancelToken::cancel`] was called on any clone.
    pub fn is_cancelled(&self) -> bool {
        self.0.load(Ordering::SeqCst)
    }
    fn check(&self) -> Result<(), EngineError> {
        if self.is_cancelled() {
            Err(EngineError::Cancelled)
        } else {
            Ok(())
        }
    }
}

/// A loaded and repaired input.
pub struct Input {
    /// The repaired mesh.
    pub mesh: Mesh,
    /// Format name ("STL-binary", …, "demo").
    pub format: String,
    /// Triangles as read (before repair).
    pub input_triangles: usize,
    /// What repair did and what is left.
    pub repair: RepairReport,
    /// The repair options used (the input is repaired again when the recipe's differ).
    pub repair_options: RepairOptions,
}

/// Loads `spec` (`demo:NAME?…` or a path the server chose) and repairs it.
pub fn load(spec: &str, repair: &RepairOptions) -> Result<Input, EngineError> {
    let (mut mesh, format, input_triangles) = if let Some(demo) = spec.strip_prefix("demo:") {
        let m = tessera_mesh::demo::build(demo).map_err(failed)?;
        let n = m.triangles.len();
        (m, "demo".to_string(), n)
    } else {
        let loaded = tessera_io::read_path(Path::new(spec)).map_err(failed)?;
        (loaded.mesh, loaded.format, loaded.input_triangles)
    };
    if mesh.triangles.is_empty() {
        return Err(EngineError::Failed(
            "the file holds no triangles (is it a mesh?)".into(),
        ));
    }
    let report = tessera_mesh::repair(&mut mesh, repair);
    Ok(Input {
        mesh,
        format,
        input_triangles,
        repair: report,
        repair_options: repair.clone(),
    })
}

/// What decides the cut: the cutting sets and cut options (JSON text; equal keys, equal cut).
pub fn cut_key(recipe: &Recipe) -> String {
    serde_json::json!({ "cuts": recipe.cuts, "options": recipe.cut_options }).to_string()
}

/// Cuts the input with the recipe's sets.
pub fn cut_stage(
    recipe: &Recipe,
    input: &Input,
    cancel: &CancelToken,
) -> Result<CutResult, EngineError> {
    cancel.check()?;
    let sets = recipe.cut_sets().map_err(failed)?;
    if sets.is_empty() {
        // No set: the whole model is one piece (the page starts this way).
        return Ok(whole(&input.mesh));
    }
    let mut opts = recipe.cut_options();
    if input.repair.remaining.is_empty() {
        opts.check_input = false;
    }
    let r = cut(&input.mesh, &sets, &opts).map_err(failed)?;
    cancel.check()?;
    Ok(r)
}

/// The uncut model as one piece.
fn whole(mesh: &Mesh) -> CutResult {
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

/// A painted, laid-out product.
pub struct Product {
    /// The cut (shared with the session's cache).
    pub cut: Arc<CutResult>,
    /// One colour per piece.
    pub assignments: Vec<Assignment>,
    /// Placements.
    pub layout: Layout,
    /// The pieces with the layout applied.
    pub placed: Vec<Mesh>,
    /// Exact piece volumes (mm³).
    pub volumes: Vec<f64>,
}

/// Paints and lays out a cut.
pub fn finish(
    recipe: &Recipe,
    cut: Arc<CutResult>,
    cancel: &CancelToken,
) -> Result<Product, EngineError> {
    cancel.check()?;
    recipe.layout.validate().map_err(failed)?;
    let palette = recipe.paint.palette.resolve().map_err(failed)?;
    let infos = PieceInfo::from_cut(&cut);
    let assignments = paint(&infos, &recipe.paint, &palette).map_err(failed)?;
    let layout = layout_cut(&cut.pieces, &assignments, &recipe.layout).map_err(failed)?;
    let placed = cut
        .pieces
        .iter()
        .zip(&layout.placements)
        .map(|(p, pl)| apply(&p.mesh, pl))
        .collect();
    let volumes = cut.pieces.iter().map(|p| p.mesh.volume()).collect();
    Ok(Product {
        cut,
        assignments,
        layout,
        placed,
        volumes,
    })
}

fn safe_name(s: &str) -> String {
    let s: String = s
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || c == '-' {
                c.to_ascii_lowercase()
            } else {
                '-'
            }
        })
        .collect();
    let s = s.trim_matches('-').to_string();
    if s.is_empty() {
        "colour".into()
    } else {
        s
    }
}

/// The product as coloured parts for the writers (names carry the group, as the CLI's).
pub fn parts(prod: &Product) -> Vec<ColoredPart> {
    prod.placed
        .iter()
        .zip(&prod.assignments)
        .enumerate()
        .map(|(i, (m, a))| ColoredPart {
            name: format!("piece_{:03}-{}", i + 1, safe_name(&a.group)),
            mesh: m.quantized_f32().0,
            color: a.rgb,
            color_name: a.color_name.clone(),
            slot: a.slot,
        })
        .collect()
}

/// Per-colour totals: (name, hex, slot, pieces, volume mm³, mass g).
pub fn totals(
    prod: &Product,
    density: f64,
) -> Result<Vec<tessera_design::summary::ColorTotal>, EngineError> {
    color_totals(&prod.volumes, &prod.assignments, density).map_err(failed)
}

/// The 3MF package.
pub fn export_3mf(prod: &Product, flavor: Flavor, title: &str) -> Result<Vec<u8>, EngineError> {
    let f = match flavor {
        Flavor::Standard => tessera_io::threemf::Flavor::Standard,
        Flavor::Prusa => tessera_io::threemf::Flavor::Prusa,
    };
    tessera_io::threemf::write_3mf_to_vec(&parts(prod), f, title).map_err(failed)
}

/// The GLB file.
pub fn export_glb(prod: &Product) -> Result<Vec<u8>, EngineError> {
    tessera_io::glb::glb_bytes(&parts(prod)).map_err(failed)
}

/// One binary STL per piece, named `piece-001-red.stl` (as `tessera run` names them).
pub fn export_stls(prod: &Product) -> Result<Vec<(String, Vec<u8>)>, EngineError> {
    parts(prod)
        .iter()
        .enumerate()
        .map(|(i, p)| {
            let mut bytes = Vec::new();
            tessera_io::write_to(
                &mut bytes,
                &p.mesh,
                tessera_io::Format::StlBinary,
                &Default::default(),
            )
            .map_err(failed)?;
            Ok((
                format!("piece-{:03}-{}.stl", i + 1, safe_name(&p.color_name)),
                bytes,
            ))
        })
        .collect()
}

/// OBJ + MTL, written into `dir` (a folder of the session's) and read back.
pub fn export_obj(prod: &Product, dir: &Path) -> Result<Vec<(String, Vec<u8>)>, EngineError> {
    let obj = dir.join("model.obj");
    tessera_io::colored::write_obj_mtl(&obj, &parts(prod)).map_err(failed)?;
    let mut out = Vec::new();
    for name in ["model.obj", "model.mtl"] {
        let p = dir.join(name);
        if let Ok(bytes) = std::fs::read(&p) {
            out.push((name.to_string(), bytes));
            let _ = std::fs::remove_file(&p);
        }
    }
    Ok(out)
}

/// A PNG preview (the layout, or the exploded assembly with numbers).
pub fn preview_png(
    prod: &Product,
    exploded_view: bool,
    gap: f64,
    size: (u32, u32),
) -> Result<Vec<u8>, EngineError> {
    let meshes: Vec<Mesh> = if exploded_view {
        let items = layout_pieces(&prod.cut.pieces, &prod.assignments);
        let placements = exploded(&items, gap);
        prod.cut
            .pieces
            .iter()
            .zip(&placements)
            .map(|(p, pl)| apply(&p.mesh, pl))
            .collect()
    } else {
        prod.placed.clone()
    };
    let objects: Vec<tessera_render::SceneObject> = meshes
        .iter()
        .zip(&prod.assignments)
        .enumerate()
        .map(|(i, (m, a))| {
            tessera_render::SceneObject::new(m, a.rgb).with_label(format!("{}", i + 1))
        })
        .collect();
    let opts = tessera_render::RenderOptions {
        width: size.0,
        height: size.1,
        view: tessera_render::View::Iso,
        labels: exploded_view,
        supersample: 2,
        ..Default::default()
    };
    let img = tessera_render::render(&objects, &opts).map_err(failed)?;
    img.encode_png().map_err(failed)
}
