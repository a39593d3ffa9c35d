//! The JSON object of one mesh's topology report, shared by `tessera info` (whole files)
//! and its per-part listing of 3MF files.

use serde_json::{json, Value};
use tessera_mesh::topology::TopologyReport;

/// The JSON object for one file (the keys documented in README).
pub fn report_json(
    file: &str,
    format: &str,
    input_triangles: usize,
    r: &TopologyReport,
    notes: &[String],
) -> Value {
    json!({
        "file": file,
        "format": format,
        "triangles": input_triangles,
        "vertices": r.vertices - r.unreferenced_vertices,
        "vertex_positions": r.vertices,
        "unreferenced_vertices": r.unreferenced_vertices,
        "shells": r.shells,
        // every edge on exactly two triangles, whatever their orientation (a mis-oriented
        // upload is closed and not oriented, not "open")
        "closed": r.paired,
        "oriented": r.oriented,
        "solid": r.solid,
        "boundary_edges": r.boundary_edges,
        "boundary_loops": r.boundary_loops,
        "nonmanifold_edges": r.nonmanifold_edges,
        "nonmanifold_vertices": r.nonmanifold_vertices,
        "extra_fans": r.extra_fans,
        "inconsistent_edges": r.inconsistent_edges,
        "degenerate_triangles": r.degenerate_triangles,
        "zero_area_triangles": r.zero_area_triangles,
        "duplicate_triangles": r.duplicate_triangles,
        "inside_out_shells": r.inside_out_shells,
        "volume": r.volume,
        "area": r.area,
        "bbox": { "min": r.bbox.min, "max": r.bbox.max },
        "notes": notes,
    })
}
