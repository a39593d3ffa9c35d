//! `tessera info FILE... [--json]`: the topology report of each mesh.

use anyhow::Result;
use clap::Args;
use serde_json::{json, Value};
use std::io::Write;
use tessera_mesh::topology::TopologyReport;

use super::report::report_json;

/// Arguments of `tessera info`.
#[derive(Args, Debug)]
pub struct InfoArgs {
    /// Mesh files (STL, OBJ, PLY, OFF, 3MF) or demo:NAME.
    #[arg(required = true, value_name = "FILE")]
    pub files: Vec<String>,
    /// Print a JSON array, one object per file.
    #[arg(long)]
    pub json: bool,
    /// Weld vertices within this distance (mm) instead of exactly.
    #[arg(long, value_name = "MM")]
    pub weld_tolerance: Option<f64>,
}

/// Runs `tessera info`.
pub fn run(args: &InfoArgs, _quiet: bool) -> Result<()> {
    if let Some(t) = args.weld_tolerance {
        crate::usage::ensure_usage!(
            t.is_finite() && t >= 0.0,
            "--weld-tolerance {t}: expected a distance in mm, 0 or more"
        );
    }
    let mut out = Vec::new();
    let mut failed = 0;
    for f in &args.files {
        match one(f, args.weld_tolerance) {
            Ok(v) => {
                if !args.json {
                    print_table(&mut std::io::stdout().lock(), &v)?;
                }
                out.push(v);
            }
            Err(e) => {
                failed += 1;
                eprintln!("tessera: error: {e:#}");
            }
        }
    }
    if args.json {
        writeln!(
            std::io::stdout().lock(),
            "{}",
            serde_json::to_string_pretty(&out)?
        )?;
    }
    if failed > 0 {
        anyhow::bail!("{failed} of {} file(s) could not be read", args.files.len());
    }
    Ok(())
}

fn one(file: &str, tol: Option<f64>) -> Result<Value> {
    // an exact weld is done while an STL is parsed (faster); other formats weld here
    let mut inp = tessera_pipeline::input::load_with(file, tol.is_none())?;
    if !inp.welded {
        tessera_mesh::weld::weld(&mut inp.mesh, tol);
    }
    let r = TopologyReport::of(&inp.mesh);
    let mut v = report_json(file, &inp.format, inp.input_triangles, &r, &inp.notes);
    v["repair"] = repair_preview(&inp.mesh, &r);
    // the self-union's intersection test: what `repair --union` / the cut's auto union resolve
    let i = tessera_union::inspect(&inp.mesh);
    v["self_intersecting_pairs"] = json!(i.intersecting_pairs);
    v["coplanar_overlaps"] = json!(i.coplanar_overlaps);
    v["overlapping_shells"] = json!(i.overlapping_shells);
    v["pwn"] = json!(i.pwn);
    super::parts::with_parts(file, tol, v)
}

/// What `tessera repair` (default options) would do to this mesh: the same steps it prints,
/// and what would be left. A clean solid costs nothing (no repair is run). Hole fills are not
/// refined in this preview (refining a large hole to its neighbours' size is most of the cost
/// of repairing it), so the fill triangle counts are those before refinement.
fn repair_preview(mesh: &tessera_mesh::Mesh, r: &TopologyReport) -> Value {
    let clean = r.solid
        && r.nonmanifold_vertices == 0
        && r.duplicate_triangles == 0
        && r.zero_area_triangles == 0
        && r.unreferenced_vertices == 0;
    if clean {
        return json!({ "steps": [], "remaining": "", "solid_after": true });
    }
    let mut m = mesh.clone();
    let opts = tessera_repair::RepairOptions {
        weld: false,
        refine_fills: false,
        ..Default::default()
    };
    let rep = tessera_repair::repair(&mut m, &opts);
    let after = TopologyReport::of(&m);
    json!({
        "steps": rep.lines(),
        "remaining": rep.remaining,
        "solid_after": after.solid,
    })
}

fn print_table(w: &mut impl Write, v: &Value) -> std::io::Result<()> {
    let g = |k: &str| v[k].to_string();
    writeln!(
        w,
        "{}  ({})",
        v["file"].as_str().unwrap_or(""),
        v["format"].as_str().unwrap_or("")
    )?;
    let yes = |k: &str| if v[k] == true { "yes" } else { "no" }.to_string();
    let rows: [(&str, String); 21] = [
        ("closed", yes("closed")),
        ("oriented", yes("oriented")),
        ("solid", yes("solid")),
        ("PWN", yes("pwn")),
        ("self-intersecting pairs", g("self_intersecting_pairs")),
        ("coplanar overlaps", g("coplanar_overlaps")),
        ("overlapping shells", g("overlapping_shells")),
        ("triangles", g("triangles")),
        ("vertices (welded)", g("vertices")),
        ("shells", g("shells")),
        (
            "boundary edges",
            format!("{} in {} loop(s)", g("boundary_edges"), g("boundary_loops")),
        ),
        ("non-manifold edges", g("nonmanifold_edges")),
        (
            "pinched vertices",
            format!(
                "{} ({} extra fans)",
                g("nonmanifold_vertices"),
                g("extra_fans")
            ),
        ),
        ("inconsistent edges", g("inconsistent_edges")),
        ("degenerate triangles", g("degenerate_triangles")),
        ("zero-area triangles", g("zero_area_triangles")),
        ("duplicate triangles", g("duplicate_triangles")),
        ("unreferenced vertices", g("unreferenced_vertices")),
        ("inside-out shells", g("inside_out_shells")),
        (
            "volume",
            format!("{:.3} mm³", v["volume"].as_f64().unwrap_or(0.0)),
        ),
        (
            "area",
            format!("{:.3} mm²", v["area"].as_f64().unwrap_or(0.0)),
        ),
    ];
    for (k, val) in rows {
        writeln!(w, "  {k:<23} {val}")?;
    }
    let b = &v["bbox"];
    let fmt = |p: &Value| {
        p.as_array()
            .map(|a| {
                a.iter()
                    .map(|x| format!("{:.3}", x.as_f64().unwrap_or(0.0)))
                    .collect::<Vec<_>>()
                    .join(", ")
            })
            .unwrap_or_default()
    };
    writeln!(
        w,
        "  {:<23} [{}] .. [{}]",
        "bounding box",
        fmt(&b["min"]),
        fmt(&b["max"])
    )?;
    if let Some(notes) = v["notes"].as_array() {
        for n in notes {
            writeln!(w, "  note: {}", n.as_str().unwrap_or(""))?;
        }
    }
    let rep = &v["repair"];
    match rep["steps"].as_array() {
        Some(steps) if !steps.is_empty() => {
            writeln!(w, "  repair (as `tessera repair` would):")?;
            for s in steps {
                writeln!(w, "    {}", s.as_str().unwrap_or(""))?;
            }
            if rep["steps"].as_array().is_some_and(|s| {
                s.iter()
                    .any(|l| l.as_str().is_some_and(|l| l.contains("holes filled")))
            }) {
                writeln!(w, "    (fill sizes before refinement)")?;
            }
            match rep["remaining"].as_str() {
                Some("") if rep["solid_after"] == true => writeln!(w, "    then: a solid")?,
                Some("") => writeln!(w, "    then: closed")?,
                Some(left) => writeln!(w, "    still not closed: {left}")?,
                None => {}
            }
        }
        _ => writeln!(w, "  repair: nothing to do")?,
    }
    super::parts::print_parts(w, v)
}
