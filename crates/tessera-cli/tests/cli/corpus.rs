//! Every corpus mesh is read, and our report agrees with `manifest.tsv` on the triangle count,
//! closedness and every defect class the manifest measured; repair closes what it should.

use super::common::*;
use serde_json::Value;
use tessera_mesh::topology::TopologyReport;
use tessera_repair::{repair, RepairOptions};

/// The first integer in `text` right before `suffix` (e.g. "448 duplicate triangles").
fn count_before(text: &str, suffix: &str) -> Option<u64> {
    let i = text.find(suffix)?;
    let head = text[..i].trim_end();
    let digits: String = head
        .chars()
        .rev()
        .take_while(|c| c.is_ascii_digit())
        .collect::<Vec<_>>()
        .into_iter()
        .rev()
        .collect();
    digits.parse().ok()
}

fn count_after(text: &str, prefix: &str) -> Option<u64> {
    let i = text.find(prefix)? + prefix.len();
    let digits: String = text[i..]
        .trim_start()
        .chars()
        .take_while(|c| c.is_ascii_digit())
        .collect();
    digits.parse().ok()
}

#[test]
#[cfg_attr(
    tessera_missing_corpus,
    ignore = "needs ../shared/corpus beside the repo (see tools/probe)"
)]
fn info_agrees_with_manifest() {
    let rows = manifest();
    assert!(rows.len() >= 20, "manifest has {} rows", rows.len());
    let files: Vec<String> = rows
        .iter()
        .map(|r| corpus().join(&r["file"]).display().to_string())
        .collect();
    let mut args = vec!["info", "--json"];
    args.extend(files.iter().map(|s| s.as_str()));
    let out = tessera(&args);
    assert!(out.status.success(), "{}", stderr(&out));
    let reports: Vec<Value> = serde_json::from_str(&stdout(&out)).expect("JSON array");
    assert_eq!(reports.len(), rows.len());
    let mut failures = Vec::new();
    for (row, rep) in rows.iter().zip(&reports) {
        let d = &row["known_defects"];
        let n = |k: &str| rep[k].as_u64().unwrap_or(u64::MAX);
        let mut check = |what: &str, ours: u64, theirs: u64| {
            if ours != theirs {
                failures.push(format!(
                    "{}: {what}: ours {ours}, manifest {theirs}",
                    row["file"]
                ));
            }
        };
        check(
            "triangles",
            n("triangles"),
            row["triangles"].parse().unwrap(),
        );
        check(
            "closed",
            rep["closed"].as_bool().unwrap() as u64,
            (row["closed"] == "yes") as u64,
        );
        let (be, bl) = if d.contains("open:") {
            (
                count_after(d, "open:").unwrap(),
                count_before(d, "loop(s)").unwrap(),
            )
        } else {
            (0, 0)
        };
        check("boundary edges", n("boundary_edges"), be);
        check("boundary loops", n("boundary_loops"), bl);
        let nm = count_after(d, "non-manifold:").unwrap_or(0);
        check("non-manifold edges", n("nonmanifold_edges"), nm);
        let fans = count_before(d, "extra fans").unwrap_or(0);
        check("extra fans", n("extra_fans"), fans);
        check(
            "duplicate triangles",
            n("duplicate_triangles"),
            count_before(d, "duplicate triangles").unwrap_or(0),
        );
        check(
            "degenerate triangles",
            n("degenerate_triangles"),
            count_before(d, "degenerate triangles").unwrap_or(0),
        );
        // "near-zero-area" (dragon) is not an exact zero-area count.
        let za = if d.contains("near-zero-area") {
            0
        } else {
            count_before(d, "zero-area triangles").unwrap_or(0)
        };
        check("zero-area triangles", n("zero_area_triangles"), za);
        check(
            "unreferenced vertices",
            n("unreferenced_vertices"),
            count_before(d, "unreferenced vertices").unwrap_or(0),
        );
        check(
            "inconsistent edges",
            n("inconsistent_edges"),
            count_after(d, "inconsistent orientation on").unwrap_or(0),
        );
        if let Some(s) = count_before(d, "shells") {
            check("shells", n("shells"), s);
        }
        if d.contains("negative volume") {
            check(
                "inside-out",
                (rep["volume"].as_f64().unwrap() < 0.0) as u64,
                1,
            );
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

/// Manifest rows that say "N duplicate vertex positions (welded; before welding K boundary
/// edges)" and "near-coincident vertices: N merge at 1e-6*bbox (then 0 boundary ...)".
#[test]
#[cfg_attr(
    tessera_missing_corpus,
    ignore = "needs ../shared/corpus beside the repo (see tools/probe)"
)]
fn welding_agrees_with_manifest() {
    for row in manifest() {
        let d = &row["known_defects"];
        let path = corpus().join(&row["file"]);
        if let Some(dups) = count_before(d, "duplicate vertex positions") {
            let mesh = tessera_io::read_path(&path).unwrap().mesh;
            let raw = TopologyReport::of(&mesh);
            let before = count_after(d, "before welding").unwrap();
            assert_eq!(raw.boundary_edges as u64, before, "{}", row["file"]);
            let mut m = mesh.clone();
            assert_eq!(
                tessera_mesh::weld::weld(&mut m, None) as u64,
                dups,
                "{}",
                row["file"]
            );
        }
        if let Some(merge) = count_after(d, "near-coincident vertices:") {
            let mut m = tessera_io::read_path(&path).unwrap().mesh;
            tessera_mesh::weld::weld(&mut m, None);
            let tol = 1e-6 * m.bbox().diagonal();
            // The manifest does not say how it clustered near-coincident vertices; ours merges
            // every vertex within `tol` of a kept one, so it merges at least as many. What
            // matters is the outcome: the cracks close.
            let merged = tessera_mesh::weld::weld(&mut m, Some(tol)) as u64;
            assert!(
                merged >= merge,
                "{}: merged {merged}, manifest {merge}",
                row["file"]
            );
            m.triangles
                .retain(|t| !tessera_mesh::topology::is_degenerate(t));
            let r = TopologyReport::of(&m);
            assert_eq!(
                (r.boundary_edges, r.nonmanifold_edges),
                (0, 0),
                "{}",
                row["file"]
            );
        }
    }
}

/// Every corpus mesh whose edges all pair up after welding (and dropping degenerate
/// triangles) comes out of repair closed with positive volume.
#[test]
#[cfg_attr(
    tessera_missing_corpus,
    ignore = "needs ../shared/corpus beside the repo (see tools/probe)"
)]
fn repair_closes_what_welding_closes() {
    let mut repaired = 0;
    for row in manifest() {
        let d = &row["known_defects"];
        let closable = row["closed"] == "yes" || d.contains("edges all paired");
        let path = corpus().join(&row["file"]);
        let mut mesh = tessera_io::read_path(&path).unwrap().mesh;
        let report = repair(&mut mesh, &RepairOptions::default());
        let after = TopologyReport::of(&mesh);
        if closable {
            assert!(after.closed, "{}: {}", row["file"], after.defects());
            assert!(
                after.volume > 0.0,
                "{}: volume {}",
                row["file"],
                after.volume
            );
            assert_eq!(after.inside_out_shells, 0, "{}", row["file"]);
            assert_eq!(
                after.zero_area_triangles, 0,
                "{}: flat slivers left",
                row["file"]
            );
            assert!(report.remaining.is_empty(), "{}", row["file"]);
            repaired += 1;
        } else if after.closed {
            // Repair went further than welding (e.g. dropping duplicate triangles).
            assert!(report.remaining.is_empty(), "{}", row["file"]);
            assert!(after.volume > 0.0, "{}", row["file"]);
            repaired += 1;
        } else {
            assert_eq!(report.remaining, after.defects(), "{}", row["file"]);
        }
    }
    assert!(
        repaired >= 14,
        "only {repaired} corpus meshes were closable"
    );
}

/// The cracked CAD export closes with a tolerance weld.
#[test]
#[cfg_attr(
    tessera_missing_corpus,
    ignore = "needs ../shared/corpus beside the repo (see tools/probe)"
)]
fn tolerance_weld_repairs_cracked_cad_export() {
    let path = corpus().join("featuretype.STL");
    let mut mesh = tessera_io::read_path(&path).unwrap().mesh;
    let tol = 1e-6 * mesh.bbox().diagonal();
    let r = repair(
        &mut mesh,
        &RepairOptions {
            weld_tolerance: Some(tol),
            ..Default::default()
        },
    );
    assert!(r.remaining.is_empty(), "{}", r.remaining);
    assert!(mesh.volume() > 0.0);
}

#[test]
#[cfg_attr(
    tessera_missing_corpus,
    ignore = "needs ../shared/corpus beside the repo (see tools/probe)"
)]
fn hole_filling_closes_the_teapot_holes_it_can() {
    let mut mesh = tessera_io::read_path(&corpus().join("teapot.stl"))
        .unwrap()
        .mesh;
    // without hole filling, then with the default (every hole, any size)
    let before = {
        let mut m = mesh.clone();
        repair(
            &mut m,
            &RepairOptions {
                fill_holes: Some(0),
                ..Default::default()
            },
        );
        TopologyReport::of(&m).boundary_edges
    };
    let r = repair(&mut mesh, &RepairOptions::default());
    let after = TopologyReport::of(&mesh);
    assert!(r.holes_filled > 0);
    assert!(
        after.boundary_edges < before,
        "{} -> {}",
        before,
        after.boundary_edges
    );
    assert_eq!(after.nonmanifold_edges, 0);
}
