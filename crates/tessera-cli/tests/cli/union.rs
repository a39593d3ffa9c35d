//! The self-union from the command line: `info` reports the crossing pairs, overlapping shells
//! and PWN; `repair --union` writes one solid; `cut` unions overlapping shells by default
//! and says so in summary.json (`--union=never` leaves them, and the cut refuses them).

use super::common::*;
use tessera_mesh::{demo, TopologyReport};

/// Two unit-offset cubes of edge 2 as one STL (volume of the union: 15 mm³).
fn two_cubes(dir: &std::path::Path) -> String {
    let mut m = demo::cube(2.0);
    let mut b = m.clone();
    b.translate([1.0, 1.0, 1.0]);
    m.append(&b);
    let p = dir.join("two-cubes.stl");
    tessera_io::write_path(&p, &m, &Default::default()).unwrap();
    p.display().to_string()
}

#[test]
fn info_repair_and_cut_resolve_overlapping_shells() {
    let dir = tempdir("union");
    let input = two_cubes(&dir);
    let o = tessera(&["info", "--json", &input]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_str(&stdout(&o)).unwrap();
    assert!(v[0]["self_intersecting_pairs"].as_u64().unwrap() > 0, "{v}");
    assert_eq!(v[0]["overlapping_shells"], 2, "{v}");
    assert_eq!(v[0]["pwn"], true, "{v}");

    let out = dir.join("one.stl");
    let o = tessera(&[
        "repair",
        "--union",
        &input,
        "-o",
        &out.display().to_string(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stderr(&o).contains("self-union:"), "{}", stderr(&o));
    let mut m = tessera_io::read_path(&out).unwrap().mesh;
    tessera_mesh::weld::weld(&mut m, None);
    let t = TopologyReport::of(&m);
    assert!(t.closed && t.oriented && t.shells == 1, "{}", t.defects());
    assert!((m.volume() - 15.0).abs() < 1e-5, "{}", m.volume());

    // cut: the overlapping shells are unioned first (without it the two cubes' cross-sections
    // overlap and the cut refuses them)
    let file = dir.join("auto.3mf").display().to_string();
    let o = tessera(&["cut", &input, "--slabs", "z:2", "-o", &file, "--quiet"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let summary = dir.join("auto.summary.json");
    let s: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&summary).unwrap()).unwrap();
    assert_eq!(s["input"]["union"]["changed"], true, "{}", s["input"]);
    let total = s["total_volume"].as_f64().unwrap();
    assert!((total - 15.0).abs() < 1e-6, "{total}");
    let o = tessera(&[
        "cut",
        &input,
        "--slabs",
        "z:2",
        "-o",
        &file,
        "--quiet",
        "--union=never",
    ]);
    assert!(!o.status.success(), "cut without the union: {}", stderr(&o));
}

/// The two thingi-dev uploads repair alone leaves open: 49888 is PWN (two coplanar faces
/// overlapping at a wall's edge: four faces on the edge, topology cannot pair them) — `repair`
/// says so and `repair --union` closes it; 42722 is not PWN (edges on three faces, open loops)
/// and `repair` names that as the reason it stays open.
#[test]
#[cfg_attr(
    tessera_missing_corpus,
    ignore = "needs ../shared/corpus beside the repo (see tools/probe)"
)]
fn repair_finishes_or_names_why_not() {
    let dir = tempdir("union-open");
    let out = dir.join("out.stl").display().to_string();
    let pwn = corpus().join("thingi-dev/49888.stl").display().to_string();
    let o = tessera(&["repair", &pwn, "-o", &out]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stderr(&o).contains("still not closed"), "{}", stderr(&o));
    assert!(stderr(&o).contains("--union resolves"), "{}", stderr(&o));
    let o = tessera(&["repair", "--union", &pwn, "-o", &out]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stderr(&o).contains("closed: yes"), "{}", stderr(&o));
    let mut m = tessera_io::read_path(std::path::Path::new(&out))
        .unwrap()
        .mesh;
    tessera_mesh::weld::weld(&mut m, None);
    let t = TopologyReport::of(&m);
    assert!(t.closed && t.oriented, "{}", t.defects());

    let open = corpus().join("thingi-dev/42722.stl").display().to_string();
    let o = tessera(&["repair", &open, "-o", &out]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stderr(&o).contains("not PWN"), "{}", stderr(&o));
}
