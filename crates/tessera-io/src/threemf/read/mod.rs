//! The 3MF reader: OPC package → root model part → objects, components and build items →
//! world-space parts.
//!
//! What it reads: the StartPart relationship of `_rels/.rels` (falling back to
//! `3D/3dmodel.model`), the model's `unit`, `<basematerials>` and `<m:colorgroup>` colours,
//! mesh objects (vertices, triangles, object and triangle `pid`/`pindex`/`p1`), components at
//! any depth with their transforms (also into other model parts via the Production
//! extension's `p:path`), build items with transforms, and the slicers' side files
//! `Metadata/Slic3r_PE_model.config` (PrusaSlicer volumes: a mesh object is split into one
//! part per triangle range) and `Metadata/model_settings.config` (Bambu/Orca names and
//! extruders), plus `cura:extruder_nr` object metadata.
//!
//! Parts come out in document order: build items in order, each item's mesh leaves depth-first
//! in component order, and within a mesh its PrusaSlicer volumes in order (triangles outside
//! every volume form one more part). A mirroring transform (negative determinant) reverses
//! the triangles so parts stay outward-facing. Everything is scaled to millimetres.
//!
//! Guarantees on bad input: never panics; a broken ZIP, malformed XML, a number that is not a
//! 3MF number (`nan`, `1,5`), an index out of range, a missing or duplicated id, a component
//! cycle, nesting deeper than 64 levels or an instancing explosion beyond
//! 100 million triangles are errors. Complexity: O(input + output).
//!
//! The reader's modules, bottom up: `values` (numbers, colours, transforms), `package`
//! (ZIP entries and relationships), `model` (one model part's XML), `slicer` (the
//! slicers' side files) and `build` (items and components resolved into world-space parts).

mod build;
mod model;
mod package;
mod slicer;
mod values;

use tessera_mesh::Mesh;

pub use build::ThreeMfPart;

use crate::error::IoError;

/// Reads a 3MF package into one mesh: every part of [`read_3mf_parts`] appended in order,
/// with `face_tags` = the part index (0-based, document order).
///
/// ```
/// use tessera_io::colored::ColoredPart;
/// use tessera_io::threemf::{read_3mf, write_3mf, Flavor};
/// let part = |k: u32| ColoredPart {
///     name: format!("cube_{k}"),
///     mesh: tessera_mesh::demo::build("cube").unwrap(),
///     color: [200, 40 * k as u8, 0],
///     color_name: format!("c{k}"),
///     slot: k + 1,
/// };
/// let path = std::env::temp_dir().join(format!("read_3mf_doc_{}.3mf", std::process::id()));
/// write_3mf(&path, &[part(0), part(1)], Flavor::Standard, "doc").unwrap();
/// let mesh = read_3mf(&std::fs::read(&path).unwrap()).unwrap();
/// let per_cube = tessera_mesh::demo::build("cube").unwrap().triangles.len();
/// assert_eq!(mesh.triangles.len(), 2 * per_cube);
/// assert_eq!(mesh.face_tags.as_ref().unwrap()[2 * per_cube - 1], 1);
/// std::fs::remove_file(&path).unwrap();
/// ```
pub fn read_3mf(bytes: &[u8]) -> Result<Mesh, IoError> {
    let parts = read_3mf_parts(bytes)?;
    let mut mesh = Mesh::default();
    let nt: usize = parts.iter().map(|p| p.mesh.triangles.len()).sum();
    let nv: usize = parts.iter().map(|p| p.mesh.positions.len()).sum();
    mesh.positions.reserve(nv);
    mesh.triangles.reserve(nt);
    let mut tags = Vec::with_capacity(nt);
    for (i, p) in parts.iter().enumerate() {
        let off = mesh.positions.len() as u32;
        mesh.positions.extend_from_slice(&p.mesh.positions);
        mesh.triangles.extend(
            p.mesh
                .triangles
                .iter()
                .map(|t| [t[0] + off, t[1] + off, t[2] + off]),
        );
        tags.resize(tags.len() + p.mesh.triangles.len(), i as u32);
    }
    mesh.face_tags = Some(tags);
    Ok(mesh)
}

/// Reads a 3MF package into its parts (see the module documentation for the order and the
/// metadata used).
pub fn read_3mf_parts(bytes: &[u8]) -> Result<Vec<ThreeMfPart>, IoError> {
    let mut pkg = package::Package::open(bytes)?;
    let root = pkg.root_model_path()?;
    build::resolve(pkg, root)
}
