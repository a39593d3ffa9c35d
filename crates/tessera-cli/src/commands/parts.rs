//! The parts of a multi-part 3MF for `tessera info` (a report per part) and `tessera render`
//! (each part in its own colour).
//!
//! Merging a 3MF's parts into one mesh and welding it joins the coincident cap vertices of
//! neighbouring parts, so a valid file of closed parts reads as non-manifold. Per part, each
//! part is welded on its own; the file's totals add the parts up.

use anyhow::{Context, Result};
use serde_json::{json, Value};
use std::io::Write;
use tessera_io::threemf::{read_3mf_parts, ThreeMfPart};
use tessera_mesh::topology::TopologyReport;

/// The parts of `file` when it is a 3MF with more than one part; `None` otherwise (other
/// formats, demo models, single-part files).
pub fn read_parts(file: &str) -> Result<Option<Vec<ThreeMfPart>>> {
    let is_3mf = std::path::Path::new(file)
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("3mf"));
    if !is_3mf || !std::path::Path::new(file).is_file() {
        return Ok(None);
    }
    let bytes = std::fs::read(file).with_context(|| format!("cannot read {file}"))?;
    let parts = read_3mf_parts(&bytes).with_context(|| format!("cannot read {file}"))?;
    Ok((parts.len() > 1).then_some(parts))
}

/// For a multi-part 3MF: the file's report `v` with a `parts` array (one topology report per
/// part, each welded on its own: name, extruder, colour, closed, counts, volume, area, bbox)
/// and the file-level fields replaced by the parts' totals (`closed`, `oriented`, `solid`:
/// every part is).
/// Other files: `v` unchanged.
pub fn with_parts(file: &str, tol: Option<f64>, mut v: Value) -> Result<Value> {
    let Some(parts) = read_parts(file)? else {
        return Ok(v);
    };
    let mut list = Vec::with_capacity(parts.len());
    let mut reports = Vec::with_capacity(parts.len());
    for (i, p) in parts.into_iter().enumerate() {
        let triangles = p.mesh.triangles.len();
        let mut mesh = p.mesh;
        tessera_mesh::weld::weld(&mut mesh, tol);
        let r = TopologyReport::of(&mesh);
        let mut pj = super::report::report_json(&p.name, "3mf part", triangles, &r, &[]);
        pj["part"] = json!(i + 1);
        pj["name"] = json!(p.name);
        pj["extruder"] = json!(p.extruder);
        pj["color"] = json!(p
            .color
            .map(|c| format!("#{:02x}{:02x}{:02x}", c[0], c[1], c[2])));
        if let Some(o) = pj.as_object_mut() {
            o.remove("file");
            o.remove("notes");
        }
        list.push(pj);
        reports.push(r);
    }
    let sum = |f: fn(&TopologyReport) -> usize| reports.iter().map(f).sum::<usize>();
    let set = |v: &mut Value, k: &str, x: Value| v[k] = x;
    set(&mut v, "closed", json!(reports.iter().all(|r| r.paired)));
    set(
        &mut v,
        "oriented",
        json!(reports.iter().all(|r| r.oriented)),
    );
    set(&mut v, "solid", json!(reports.iter().all(|r| r.solid)));
    set(&mut v, "shells", json!(sum(|r| r.shells)));
    set(&mut v, "boundary_edges", json!(sum(|r| r.boundary_edges)));
    set(&mut v, "boundary_loops", json!(sum(|r| r.boundary_loops)));
    set(
        &mut v,
        "nonmanifold_edges",
        json!(sum(|r| r.nonmanifold_edges)),
    );
    set(
        &mut v,
        "nonmanifold_vertices",
        json!(sum(|r| r.nonmanifold_vertices)),
    );
    set(&mut v, "extra_fans", json!(sum(|r| r.extra_fans)));
    set(
        &mut v,
        "inconsistent_edges",
        json!(sum(|r| r.inconsistent_edges)),
    );
    set(
        &mut v,
        "inside_out_shells",
        json!(sum(|r| r.inside_out_shells)),
    );
    set(
        &mut v,
        "vertices",
        json!(sum(|r| r.vertices - r.unreferenced_vertices)),
    );
    set(
        &mut v,
        "volume",
        json!(reports.iter().map(|r| r.volume).sum::<f64>()),
    );
    set(
        &mut v,
        "area",
        json!(reports.iter().map(|r| r.area).sum::<f64>()),
    );
    set(&mut v, "parts", Value::Array(list));
    Ok(v)
}

/// Prints one line per part (after the file's table) when the report has parts.
pub fn print_parts(w: &mut impl Write, v: &Value) -> std::io::Result<()> {
    let Some(parts) = v["parts"].as_array() else {
        return Ok(());
    };
    writeln!(w, "  parts ({}):", parts.len())?;
    for p in parts {
        let closed = if p["closed"] == true {
            "closed"
        } else {
            "NOT closed"
        };
        let extruder = p["extruder"]
            .as_u64()
            .map(|e| format!(", extruder {e}"))
            .unwrap_or_default();
        writeln!(
            w,
            "    {:>3} {:<24} {closed}, {} triangles, volume {:.3} mm³{extruder}{}",
            p["part"],
            p["name"].as_str().unwrap_or(""),
            p["triangles"],
            p["volume"].as_f64().unwrap_or(0.0),
            if p["nonmanifold_edges"].as_u64().unwrap_or(0) > 0 {
                format!(", {} non-manifold edges", p["nonmanifold_edges"])
            } else {
                String::new()
            }
        )?;
    }
    Ok(())
}
