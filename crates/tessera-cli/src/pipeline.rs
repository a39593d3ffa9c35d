//! The product pipeline shared by `cut`, `run` and `render`:
//! load → repair → cut → paint → layout → export + `summary.json` + previews.
//!
//! [`build`] computes the product in memory; [`write`] writes its files (every file through a
//! temporary name and a rename, so nothing is half-written); [`preview`] draws it.

use anyhow::{Context, Result};
use serde_json::{json, Value};
use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::time::Instant;
use tessera_cut::{cut, CutResult};
use tessera_design::layout::{apply, exploded, layout_cut, layout_pieces};
use tessera_design::paint::{paint, PieceInfo};
use tessera_design::recipe::{Flavor, InputSource, LayoutMode, OutputFormat};
use tessera_design::summary::color_totals;
use tessera_design::{Assignment, Layout, Recipe};
use tessera_io::colored::ColoredPart;
use tessera_mesh::topology::TopologyReport;
use tessera_mesh::{Mesh, RepairReport};

/// Progress on a terminal (a spinner with the current step), silent when quiet or piped.
pub struct Progress {
    bar: Option<indicatif::ProgressBar>,
    quiet: bool,
    start: Instant,
}

impl Progress {
    /// A progress reporter.
    pub fn new(quiet: bool) -> Self {
        let bar = if !quiet && std::io::stderr().is_terminal() {
            let b = indicatif::ProgressBar::new_spinner();
            b.enable_steady_tick(std::time::Duration::from_millis(120));
            Some(b)
        } else {
            None
        };
        Progress {
            bar,
            quiet,
            start: Instant::now(),
        }
    }
    /// Shows the current step.
    pub fn step(&self, what: &str) {
        if let Some(b) = &self.bar {
            b.set_message(what.to_string());
        }
    }
    /// Prints a line (unless quiet).
    pub fn say(&self, line: &str) {
        if self.quiet {
            return;
        }
        match &self.bar {
            Some(b) => b.println(line),
            None => eprintln!("{line}"),
        }
    }
    /// Ends the spinner.
    pub fn finish(&self) {
        if let Some(b) = &self.bar {
            b.finish_and_clear();
        }
    }
    /// Seconds since start.
    pub fn elapsed(&self) -> f64 {
        self.start.elapsed().as_secs_f64()
    }
}

/// A product computed in memory.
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

/// Loads and repairs the mesh named in a recipe (see [`crate::input::load_repaired`]).
pub fn load_repaired_input(
    recipe: &Recipe,
) -> Result<(crate::input::Input, tessera_mesh::RepairReport)> {
    let spec = match recipe.input_source() {
        InputSource::Demo(d) => format!("demo:{d}"),
        InputSource::File(p) => p.display().to_string(),
    };
    crate::input::load_repaired(&spec, &recipe.repair.clone().unwrap_or_default())
        .with_context(|| format!("cannot read {}", recipe.input.mesh))
}

/// Computes the product of a recipe.
pub fn build(recipe: &Recipe, p: &Progress) -> Result<Product> {
    recipe.validate()?;
    let sets = recipe.cut_sets()?;
    anyhow::ensure!(
        !sets.is_empty(),
        "the recipe has no cutting set: add a [[cut]] table (e.g. slabs = \"z:5\")"
    );
    let palette = recipe.paint.palette.resolve()?;
    p.step("reading and repairing");
    let (inp, repair) = load_repaired_input(recipe)?;
    for l in repair.lines() {
        p.say(&format!("repair: {l}"));
    }
    let mesh = inp.mesh;
    p.step("cutting");
    let mut cut_options = recipe.cut_options();
    // Repair has just found the mesh closed and manifold (its report's `closed` is the cut's
    // input condition): the cut need not check it again. Otherwise the cut's own check names
    // the defects (or, with allow_open, cuts anyway).
    if repair.remaining.is_empty() {
        cut_options.check_input = false;
    }
    let result = cut(&mesh, &sets, &cut_options)
        .with_context(|| format!("cannot cut {}", recipe.input.mesh))?;
    for w in &result.warnings {
        p.say(&format!("warning: {w}"));
    }
    p.step("painting");
    let infos = PieceInfo::from_cut(&result);
    let assignments = paint(&infos, &recipe.paint, &palette)?;
    p.step("laying out");
    let layout = layout_cut(&result.pieces, &assignments, &recipe.layout)?;
    let placed = result
        .pieces
        .iter()
        .zip(&layout.placements)
        .map(|(piece, pl)| apply(&piece.mesh, pl))
        .collect();
    Ok(Product {
        input_name: recipe.input.mesh.clone(),
        input_format: inp.format,
        input_triangles: inp.input_triangles,
        input_volume: mesh.volume(),
        repair,
        cut: result,
        assignments,
        layout,
        placed,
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

/// What [`write`] wrote.
pub struct Written {
    /// The folder holding `summary.json` (and the previews).
    pub dir: PathBuf,
    /// The summary.
    pub summary: Value,
}

/// Writes the product as the recipe's output says, with `summary.json` beside it.
/// `color_names_in_files`: per-piece STL names carry the colour (`piece-001-red.stl`).
pub fn write(
    recipe: &Recipe,
    prod: &Product,
    color_names_in_files: bool,
    inputs: &[&Path],
) -> Result<Written> {
    let out = recipe.output_path();
    let format = recipe.output_format();
    tessera_io::ensure_not_input(&out, inputs)?;
    let dir = match format {
        OutputFormat::Folder => out.clone(),
        _ => out
            .parent()
            .map(Path::to_path_buf)
            .filter(|p| !p.as_os_str().is_empty())
            .unwrap_or_else(|| PathBuf::from(".")),
    };
    std::fs::create_dir_all(&dir)
        .with_context(|| format!("cannot create the folder {}", dir.display()))?;
    let parts: Vec<ColoredPart> = prod
        .placed
        .iter()
        .zip(&prod.assignments)
        .enumerate()
        .map(|(i, (m, a))| ColoredPart {
            // The group travels in the part name (3MF objects, OBJ objects, GLB nodes).
            name: format!("piece_{:03}-{}", i + 1, safe_name(&a.group)),
            // Files hold f32 coordinates: round first so no sliver becomes degenerate there.
            mesh: m.quantized_f32().0,
            color: a.rgb,
            color_name: a.color_name.clone(),
            slot: a.slot,
        })
        .collect();
    let mut files: Vec<String> = vec![String::new(); parts.len()];
    let mut extra_files = Vec::new();
    match format {
        OutputFormat::Folder => {
            for (i, part) in parts.iter().enumerate() {
                let name = if color_names_in_files {
                    format!("piece-{:03}-{}.stl", i + 1, safe_name(&part.color_name))
                } else {
                    format!("piece-{:03}.stl", i + 1)
                };
                tessera_io::write_path(&dir.join(&name), &part.mesh, &Default::default())?;
                files[i] = name;
            }
            if recipe.layout.mode == LayoutMode::Plates {
                for (k, plate) in prod.layout.plates.iter().enumerate() {
                    let mut m = Mesh::default();
                    for (i, pl) in prod.layout.placements.iter().enumerate() {
                        if pl.plate == k {
                            m.append(&prod.placed[i]);
                        }
                    }
                    let name = format!(
                        "plate-{:02}-{}-{}.stl",
                        k + 1,
                        safe_name(&plate.group),
                        plate.number
                    );
                    tessera_io::write_path(&dir.join(&name), &m, &Default::default())?;
                    extra_files.push(name);
                }
            }
        }
        OutputFormat::Stl => {
            let mut m = Mesh::default();
            for part in &parts {
                m.append(&part.mesh);
            }
            tessera_io::write_path(&out, &m, &Default::default())?;
        }
        OutputFormat::ThreeMf => {
            let flavor = match recipe.output.flavor {
                Flavor::Standard => tessera_io::threemf::Flavor::Standard,
                Flavor::Prusa => tessera_io::threemf::Flavor::Prusa,
            };
            let title = Path::new(&prod.input_name)
                .file_stem()
                .map(|s| s.to_string_lossy().to_string())
                .unwrap_or_else(|| "tessera".into());
            tessera_io::threemf::write_3mf(&out, &parts, flavor, &title)?;
        }
        OutputFormat::Obj => tessera_io::colored::write_obj_mtl(&out, &parts)?,
        OutputFormat::Ply => tessera_io::colored::write_ply_colored(&out, &parts)?,
        OutputFormat::Glb => tessera_io::glb::write_glb(&out, &parts)?,
    }
    let volumes: Vec<f64> = prod.cut.pieces.iter().map(|p| p.mesh.volume()).collect();
    let totals = color_totals(&volumes, &prod.assignments, recipe.output.density)?;
    let mut pieces = Vec::new();
    let mut total = 0.0;
    for (i, piece) in prod.cut.pieces.iter().enumerate() {
        let r = TopologyReport::of(&piece.mesh);
        total += r.volume;
        let a = &prod.assignments[i];
        let pb = prod.placed[i].bbox();
        pieces.push(json!({
            "id": i + 1,
            "file": files[i],
            "cell": piece.cell,
            // What the file holds (f32, slivers collapsed); volume and area are the exact
            // piece's.
            "triangles": parts[i].mesh.triangles.len(),
            "cap_triangles": piece.cap_faces(),
            "volume": r.volume,
            "area": r.area,
            "closed": r.closed,
            "bbox": { "min": r.bbox.min, "max": r.bbox.max },
            "placed_bbox": { "min": pb.min, "max": pb.max },
            "plate": prod.layout.placements[i].plate + 1,
            "neighbors": piece.neighbors.iter().map(|n| n + 1).collect::<Vec<_>>(),
            "color": a.color_name,
            "color_hex": a.hex(),
            "group": a.group,
            "slot": a.slot,
        }));
    }
    let output_file = match format {
        OutputFormat::Folder => Value::Null,
        _ => json!(out.file_name().map(|f| f.to_string_lossy().to_string())),
    };
    let summary = json!({
        "input": {
            "file": prod.input_name,
            "format": prod.input_format,
            "triangles": prod.input_triangles,
            "volume": prod.input_volume,
            "repair": prod.repair,
        },
        "output": { "file": output_file, "format": format!("{format:?}"), "flavor": format!("{:?}", recipe.output.flavor).to_lowercase(), "extra_files": extra_files },
        "sets": recipe.cuts.iter().map(|c| json!({"kind": c.kind.key(), "spec": c.text})).collect::<Vec<_>>(),
        "total_volume": total,
        "pieces": pieces,
        "colors": totals.iter().map(|t| json!({
            "name": t.color_name, "hex": t.hex, "slot": t.slot, "pieces": t.pieces,
            "volume": t.volume_mm3, "mass_g": t.mass_g,
        })).collect::<Vec<_>>(),
        "density_g_cm3": recipe.output.density,
        "layout": {
            "mode": format!("{:?}", recipe.layout.mode).to_lowercase(),
            "plates": prod.layout.plates.iter().map(|pl| json!({"group": pl.group, "number": pl.number, "bed": pl.bed})).collect::<Vec<_>>(),
        },
        "caps": prod.cut.caps.iter().map(|c| json!({
            "set": c.set, "plane": c.plane, "cell": c.cell, "normal": c.normal,
            "area": c.area, "triangles": c.triangles, "loops": c.loops.len(),
        })).collect::<Vec<_>>(),
        "warnings": prod.cut.warnings.iter().map(|w| w.to_string()).collect::<Vec<_>>(),
    });
    write_text(
        &dir.join("summary.json"),
        &serde_json::to_string_pretty(&summary)?,
    )?;
    Ok(Written { dir, summary })
}

/// Preview options.
pub struct PreviewOptions {
    /// View.
    pub view: tessera_render::View,
    /// Image size.
    pub size: (u32, u32),
    /// Draw the exploded view (with piece numbers) instead of the layout.
    pub exploded: bool,
    /// Draw piece numbers.
    pub labels: bool,
}

/// Draws the product: its layout, or the exploded assembly sheet.
pub fn preview(prod: &Product, gap: f64, o: &PreviewOptions) -> Result<tessera_render::Image> {
    let meshes: Vec<Mesh> = if o.exploded {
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
        width: o.size.0,
        height: o.size.1,
        view: o.view,
        labels: o.labels,
        supersample: 2,
        ..Default::default()
    };
    Ok(tessera_render::render(&objects, &opts)?)
}

/// Writes a PNG atomically.
pub fn write_png(path: &Path, img: &tessera_render::Image) -> Result<()> {
    let bytes = img.encode_png()?;
    let shown = path.display().to_string();
    tessera_io::atomic_write(path, |w| {
        use std::io::Write;
        w.write_all(&bytes)
            .map_err(|e| tessera_io::IoError::os(&shown, "cannot write", &e))
    })?;
    Ok(())
}

/// Writes a text file atomically (temporary name in the same folder, then rename).
pub fn write_text(path: &Path, text: &str) -> Result<()> {
    let shown = path.display().to_string();
    tessera_io::atomic_write(path, |w| {
        use std::io::Write;
        w.write_all(text.as_bytes())
            .map_err(|e| tessera_io::IoError::os(&shown, "cannot write", &e))
    })?;
    Ok(())
}

/// Runs a recipe end to end: build, write, previews. Returns the summary.
pub fn run(recipe: &Recipe, color_names_in_files: bool, quiet: bool) -> Result<Value> {
    let p = Progress::new(quiet);
    let inputs: Vec<PathBuf> = match recipe.input_source() {
        InputSource::File(f) => vec![f],
        InputSource::Demo(_) => vec![],
    };
    let prod = build(recipe, &p)?;
    p.step("writing");
    let refs: Vec<&Path> = inputs.iter().map(PathBuf::as_path).collect();
    let written = write(recipe, &prod, color_names_in_files, &refs)?;
    if recipe.output.preview {
        p.step("drawing previews");
        let size = (1024, 768);
        let img = preview(
            &prod,
            recipe.layout.gap,
            &PreviewOptions {
                view: tessera_render::View::Iso,
                size,
                exploded: false,
                labels: false,
            },
        )?;
        write_png(&written.dir.join("preview.png"), &img)?;
        let sheet = preview(
            &prod,
            recipe.layout.gap.max(1.0),
            &PreviewOptions {
                view: tessera_render::View::Iso,
                size,
                exploded: true,
                labels: true,
            },
        )?;
        write_png(&written.dir.join("assembly.png"), &sheet)?;
    }
    p.finish();
    p.say(&format!(
        "{} piece(s), {} colour(s) → {} ({:.2} s)",
        prod.cut.pieces.len(),
        written.summary["colors"]
            .as_array()
            .map(|a| a.len())
            .unwrap_or(0),
        recipe.output_path().display(),
        p.elapsed()
    ));
    Ok(written.summary)
}
