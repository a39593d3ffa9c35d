//! The write stage: the recipe's output (a folder of STL pieces, or one 3MF / OBJ / PLY /
//! GLB / STL file) and `summary.json` beside it. Every file goes through a temporary name
//! and a rename, so nothing is ever half-written.

use crate::summary::{
    BoxSummary, CapSummary, ColorSummary, InputSummary, LayoutSummary, OutputSummary, PieceSummary,
    SetSummary, Summary,
};
use crate::{Context, PipelineError, Product, Stage};
use rayon::prelude::*;
use std::path::{Path, PathBuf};
use tessera_design::recipe::{Flavor, InputSource, LayoutMode, OutputFormat};
use tessera_design::summary::color_totals;
use tessera_design::Recipe;
use tessera_io::colored::ColoredPart;
use tessera_mesh::topology::{Measures, TopologyReport};
use tessera_mesh::Mesh;

/// How [`write`] names files.
#[derive(Clone, Copy, Debug, Default)]
pub struct WriteOptions {
    /// Per-piece STL names carry the colour (`piece-001-red.stl`).
    pub color_names_in_files: bool,
}

/// What [`write`] wrote.
#[derive(Clone, Debug)]
pub struct Written {
    /// The folder holding the output and its side files.
    pub dir: PathBuf,
    /// Where the summary and the previews go.
    pub side: SideFiles,
    /// For a 3MF output, the slicers it opens in as one object with a filament per part, and
    /// how to get the others (`how` is the option's spelling: `--slicer` or `output.slicer =`):
    /// see [`Written::slicer_hint`].
    pub flavor: Option<tessera_io::threemf::Flavor>,
    /// The summary.
    pub summary: Summary,
}

impl Written {
    /// "this 3MF opens as one object with a filament per part in …; for Cura use
    /// `how` cura", for a 3MF output.
    pub fn slicer_hint(&self, how: &str) -> Option<String> {
        self.flavor
            .map(|f| tessera_io::threemf::slicer_hint(f, how))
    }
}

/// The files a job writes beside its output. A folder output holds `summary.json`,
/// `preview.png` and `assembly.png`; a file output `NAME.EXT` gets `NAME.summary.json`,
/// `NAME.preview.png` and `NAME.assembly.png` beside it, so two jobs writing into one folder
/// never overwrite each other's.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct SideFiles {
    /// The summary.
    pub summary: PathBuf,
    /// The layout preview.
    pub preview: PathBuf,
    /// The assembly sheet.
    pub assembly: PathBuf,
}

/// The folder and side files of a recipe's output.
pub fn side_files(recipe: &Recipe) -> (PathBuf, SideFiles) {
    let out = recipe.output_path();
    match recipe.output_format() {
        OutputFormat::Folder => (
            out.clone(),
            SideFiles {
                summary: out.join("summary.json"),
                preview: out.join("preview.png"),
                assembly: out.join("assembly.png"),
            },
        ),
        _ => {
            let dir = out
                .parent()
                .map(Path::to_path_buf)
                .filter(|p| !p.as_os_str().is_empty())
                .unwrap_or_else(|| PathBuf::from("."));
            let stem = out
                .file_stem()
                .map(|s| s.to_string_lossy().to_string())
                .unwrap_or_else(|| "tessera".into());
            let side = SideFiles {
                summary: dir.join(format!("{stem}.summary.json")),
                preview: dir.join(format!("{stem}.preview.png")),
                assembly: dir.join(format!("{stem}.assembly.png")),
            };
            (dir, side)
        }
    }
}

/// The file names (in the output folder) a previous Tessera job listed in its summary at
/// `summary`: what a re-run may remove. Nothing if there is no such summary or it is not
/// ours; only plain names (no folders, no `..`).
fn previous_files(summary: &Path) -> Vec<String> {
    let Ok(text) = std::fs::read_to_string(summary) else {
        return Vec::new();
    };
    let Ok(v) = serde_json::from_str::<serde_json::Value>(&text) else {
        return Vec::new();
    };
    let names = |x: &serde_json::Value| -> Vec<String> {
        x.as_array()
            .map(|a| {
                a.iter()
                    .filter_map(|f| f.as_str().map(str::to_string))
                    .collect()
            })
            .unwrap_or_default()
    };
    let mut files = names(&v["output"]["files"]);
    if files.is_empty() {
        // A summary from before `output.files`: its piece files and plates.
        if let Some(pieces) = v["pieces"].as_array() {
            files.extend(
                pieces
                    .iter()
                    .filter_map(|p| p["file"].as_str().map(str::to_string)),
            );
        }
        files.extend(names(&v["output"]["extra_files"]));
    }
    files.retain(|f| {
        !f.is_empty()
            && Path::new(f).components().count() == 1
            && !f.contains(['/', '\\'])
            && f != ".."
            && f != "."
    });
    files
}

/// The 3MF dialect written for a recipe's flavour.
pub fn io_flavor(f: Flavor) -> tessera_io::threemf::Flavor {
    match f {
        Flavor::Standard => tessera_io::threemf::Flavor::Standard,
        Flavor::Prusa => tessera_io::threemf::Flavor::Universal,
    }
}

/// A file or folder name made of lowercase letters, digits and '-' (never empty).
pub fn safe_name(s: &str) -> String {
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

/// The input files of a recipe (outputs must never overwrite them).
pub fn recipe_inputs(recipe: &Recipe) -> Vec<PathBuf> {
    match recipe.input_source() {
        InputSource::File(f) => vec![f],
        InputSource::Demo(_) => vec![],
    }
}

/// Writes the product as the recipe's output says, with `summary.json` beside it.
pub fn write(
    recipe: &Recipe,
    prod: &Product,
    opts: &WriteOptions,
    ctx: &Context,
) -> Result<Written, PipelineError> {
    ctx.enter(Stage::Write)?;
    let out = recipe.output_path();
    let format = recipe.output_format();
    let inputs = recipe_inputs(recipe);
    let refs: Vec<&Path> = inputs.iter().map(PathBuf::as_path).collect();
    tessera_io::ensure_not_input(&out, &refs)?;
    let (dir, side) = side_files(recipe);
    let stale = previous_files(&side.summary);
    std::fs::create_dir_all(&dir).map_err(|e| {
        tessera_io::IoError::os(dir.display().to_string(), "cannot create the folder", &e)
    })?;
    // Pieces are independent: round, weld and check them on every core (results are the
    // same as one at a time).
    let parts: Vec<ColoredPart> = prod
        .placed
        .par_iter()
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
    // "closed" is decided on the meshes exactly as the files will hold them (f32, welded by
    // position, as a slicer reads them back), and a piece that is not closed is never
    // written unless the job allows open pieces.
    let written: Vec<TopologyReport> = parts
        .par_iter()
        .map(|p| TopologyReport::of(&p.mesh))
        .collect();
    if !recipe.cut_options.allow_open {
        if let Some((i, r)) = written.iter().enumerate().find(|(_, r)| !r.closed) {
            return Err(PipelineError::NotClosedAsWritten {
                piece: i + 1,
                boundary_edges: r.boundary_edges,
                nonmanifold_edges: r.nonmanifold_edges,
                inconsistent_edges: r.inconsistent_edges,
            });
        }
    }
    let mut files: Vec<String> = vec![String::new(); parts.len()];
    let mut extra_files = Vec::new();
    match format {
        OutputFormat::Folder => {
            let total = parts.len() as u64;
            for (i, part) in parts.iter().enumerate() {
                ctx.check()?;
                let name = if opts.color_names_in_files {
                    format!("piece-{:03}-{}.stl", i + 1, safe_name(&part.color_name))
                } else {
                    format!("piece-{:03}.stl", i + 1)
                };
                tessera_io::write_path(&dir.join(&name), &part.mesh, &Default::default())?;
                files[i] = name;
                ctx.progress.count(Stage::Write, i as u64 + 1, total);
            }
            if recipe.layout.mode == LayoutMode::Plates {
                for (k, plate) in prod.layout.plates.iter().enumerate() {
                    ctx.check()?;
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
            let flavor = io_flavor(recipe.output.flavor);
            let title = Path::new(&prod.input_name)
                .file_stem()
                .map(|s| s.to_string_lossy().to_string())
                .unwrap_or_else(|| "tessera".into());
            if recipe.layout.mode == LayoutMode::Plates {
                // Every plate a real arrangement: its pieces as separate build items, the
                // plates side by side (and listed for Bambu Studio in the standard flavour).
                let bed = [recipe.layout.bed[0], recipe.layout.bed[1]];
                tessera_io::threemf::write_3mf_plates(
                    &out,
                    &parts,
                    &prod.layout.plate_of(),
                    bed,
                    flavor,
                    &title,
                )?;
            } else {
                tessera_io::threemf::write_3mf(&out, &parts, flavor, &title)?;
            }
        }
        OutputFormat::Obj => tessera_io::colored::write_obj_mtl(&out, &parts)?,
        OutputFormat::Ply => tessera_io::colored::write_ply_colored(&out, &parts)?,
        OutputFormat::Glb => tessera_io::glb::write_glb(&out, &parts)?,
    }
    // Every file this job leaves in the folder, for the next run's clean-up.
    let file_name = |p: &Path| {
        p.file_name()
            .map(|f| f.to_string_lossy().to_string())
            .unwrap_or_default()
    };
    let mut all_files: Vec<String> = files.iter().filter(|f| !f.is_empty()).cloned().collect();
    all_files.extend(extra_files.iter().cloned());
    if format != OutputFormat::Folder {
        all_files.push(file_name(&out));
        if format == OutputFormat::Obj {
            all_files.push(file_name(&out.with_extension("mtl")));
        }
    }
    all_files.push(file_name(&side.summary));
    if recipe.output.preview {
        all_files.push(file_name(&side.preview));
        all_files.push(file_name(&side.assembly));
    }
    let mut summary = summarize(recipe, prod, &parts, &written, &files, extra_files)?;
    summary.output.files = all_files;
    write_text(&side.summary, &summary.to_json_string()?)?;
    // A re-run into the same folder removes what the previous run listed and this one did
    // not write (piece-004.stl of a five-piece cut re-cut in three), and nothing else.
    for f in stale {
        if !summary.output.files.contains(&f) {
            let _ = std::fs::remove_file(dir.join(&f));
        }
    }
    let flavor = (format == OutputFormat::ThreeMf).then(|| io_flavor(recipe.output.flavor));
    Ok(Written {
        dir,
        side,
        flavor,
        summary,
    })
}

/// The summary of a product written as `parts` (the meshes as the files hold them).
fn summarize(
    recipe: &Recipe,
    prod: &Product,
    parts: &[ColoredPart],
    written: &[TopologyReport],
    files: &[String],
    extra_files: Vec<String>,
) -> Result<Summary, PipelineError> {
    let format = recipe.output_format();
    let out = recipe.output_path();
    // Size only: closedness was decided on the written meshes above, so no second topology
    // pass over the pieces (the same volume, area and box as their reports would give). The
    // colour totals sum the same piece volumes the summary lists.
    let reports: Vec<Measures> = prod
        .cut
        .pieces
        .par_iter()
        .map(|p| Measures::of(&p.mesh))
        .collect();
    let volumes: Vec<f64> = reports.iter().map(|r| r.volume).collect();
    let totals = color_totals(&volumes, &prod.assignments, recipe.output.density)
        .map_err(PipelineError::Design)?;
    let mut pieces = Vec::new();
    let mut total = 0.0;
    for (i, (piece, r)) in prod.cut.pieces.iter().zip(reports).enumerate() {
        total += r.volume;
        let a = &prod.assignments[i];
        pieces.push(PieceSummary {
            id: i + 1,
            file: files[i].clone(),
            cell: piece.cell.clone(),
            triangles: parts[i].mesh.triangles.len(),
            cap_triangles: piece.cap_faces(),
            volume: r.volume,
            area: r.area,
            closed: written[i].closed,
            bbox: r.bbox.into(),
            placed_bbox: BoxSummary::from(prod.placed[i].bbox()),
            plate: prod.layout.placements[i].plate + 1,
            neighbors: piece.neighbors.iter().map(|n| n + 1).collect(),
            color: a.color_name.clone(),
            color_hex: a.hex(),
            group: a.group.clone(),
            slot: a.slot,
        });
    }
    let output_file = match format {
        OutputFormat::Folder => None,
        _ => out.file_name().map(|f| f.to_string_lossy().to_string()),
    };
    Ok(Summary {
        input: InputSummary {
            file: prod.input_name.clone(),
            format: prod.input_format.clone(),
            triangles: prod.input_triangles,
            volume: prod.input_volume,
            repair: prod.repair.clone(),
            union: prod.union.clone(),
        },
        output: OutputSummary {
            file: output_file,
            format: format!("{format:?}"),
            flavor: format!("{:?}", recipe.output.flavor).to_lowercase(),
            extra_files,
            files: Vec::new(),
        },
        hollow: prod.hollow.clone(),
        sets: recipe
            .cuts
            .iter()
            .map(|c| SetSummary {
                kind: c.kind.key().to_string(),
                spec: c.text.clone(),
            })
            .collect(),
        total_volume: total,
        pieces,
        colors: totals
            .iter()
            .map(|t| ColorSummary {
                name: t.color_name.clone(),
                hex: t.hex.clone(),
                slot: t.slot,
                pieces: t.pieces.clone(),
                volume: t.volume_mm3,
                mass_g: t.mass_g,
            })
            .collect(),
        density_g_cm3: recipe.output.density,
        layout: LayoutSummary {
            mode: format!("{:?}", recipe.layout.mode).to_lowercase(),
            plates: prod.layout.plates.clone(),
        },
        caps: prod
            .cut
            .caps
            .iter()
            .map(|c| CapSummary {
                set: c.set,
                plane: c.plane,
                cell: c.cell.clone(),
                normal: c.normal,
                area: c.area,
                triangles: c.triangles,
                loops: c.loops.len(),
            })
            .collect(),
        connectors: crate::summary::ConnectorsSummary::of(&recipe.connectors, &prod.connectors),
        warnings: prod
            .union_skipped
            .iter()
            .cloned()
            .chain(prod.cut.warnings.iter().map(|w| w.to_string()))
            .collect(),
    })
}

/// Writes a text file atomically (temporary name in the same folder, then rename).
pub fn write_text(path: &Path, text: &str) -> Result<(), PipelineError> {
    write_bytes(path, text.as_bytes())
}

/// Writes bytes atomically (temporary name in the same folder, then rename).
pub fn write_bytes(path: &Path, bytes: &[u8]) -> Result<(), PipelineError> {
    let shown = path.display().to_string();
    tessera_io::atomic_write(path, |w| {
        use std::io::Write;
        w.write_all(bytes)
            .map_err(|e| tessera_io::IoError::os(&shown, "cannot write", &e))
    })?;
    Ok(())
}
