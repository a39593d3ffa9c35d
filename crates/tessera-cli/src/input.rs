//! Resolving a mesh argument: a file path or `demo:NAME?params`.

use anyhow::{Context, Result};
use std::path::Path;
use tessera_mesh::Mesh;

/// A loaded input mesh.
pub struct Input {
    /// The mesh as read (not welded, not repaired).
    pub mesh: Mesh,
    /// Format name.
    pub format: String,
    /// Triangles in the input after polygon triangulation, before repair.
    pub input_triangles: usize,
    /// Quirks noticed while reading.
    pub notes: Vec<String>,
    /// The reader has already welded bit-identical vertices (see [`load_with`]).
    pub welded: bool,
}

/// Loads `spec`: `demo:NAME[?k=v&...]` or a path.
pub fn load(spec: &str) -> Result<Input> {
    load_with(spec, false)
}

/// [`load`]; with `weld_exact`, STL files are welded exactly while they are parsed (faster
/// than welding afterwards, and the same result), and [`Input::welded`] says so.
pub fn load_with(spec: &str, weld_exact: bool) -> Result<Input> {
    if let Some(demo) = spec.strip_prefix("demo:") {
        let mesh = tessera_mesh::demo::build(demo).with_context(|| {
            format!("{spec}: cannot build the demo model (see `tessera demo list`)")
        })?;
        return Ok(Input {
            input_triangles: mesh.triangles.len(),
            mesh,
            format: "demo".into(),
            notes: Vec::new(),
            welded: false,
        });
    }
    let path = Path::new(spec);
    let loaded = tessera_io::read_path_with(path, &tessera_io::ReadOptions { weld_exact })?;
    let welded = weld_exact
        && matches!(
            loaded.kind,
            tessera_io::Format::StlBinary | tessera_io::Format::StlAscii
        );
    Ok(Input {
        welded,
        mesh: loaded.mesh,
        format: loaded.format,
        input_triangles: loaded.input_triangles,
        notes: loaded.notes,
    })
}

/// Loads `spec` and repairs it with `opts`. The exact weld `opts` asks for is done while an
/// STL is parsed (faster: both halves of a big file at once) and counted in the report as if
/// repair had done it (an STL lists three corners per triangle, so the vertices merged are
/// `3 × triangles − welded vertices`); the other steps run as [`tessera_mesh::repair`] runs
/// them. The same mesh and report either way.
pub fn load_repaired(
    spec: &str,
    opts: &tessera_mesh::RepairOptions,
) -> Result<(Input, tessera_mesh::RepairReport)> {
    let exact = opts.weld && opts.weld_tolerance.is_none();
    let mut inp = load_with(spec, exact)?;
    if !inp.welded {
        let report = tessera_mesh::repair(&mut inp.mesh, opts);
        return Ok((inp, report));
    }
    let merged = (3 * inp.input_triangles).saturating_sub(inp.mesh.positions.len());
    let rest = tessera_mesh::RepairOptions {
        weld: false,
        ..opts.clone()
    };
    let mut report = tessera_mesh::repair(&mut inp.mesh, &rest);
    report.welded_vertices = merged;
    Ok((inp, report))
}

/// The input paths that are real files (for "never overwrite an input" checks).
pub fn file_inputs<'a>(specs: impl IntoIterator<Item = &'a str>) -> Vec<&'a Path> {
    specs
        .into_iter()
        .filter(|s| !s.starts_with("demo:"))
        .map(Path::new)
        .collect()
}
