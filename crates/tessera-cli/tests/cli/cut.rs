//! `tessera cut`: every documented spelling, summary.json contents, and the invariants of the
//! written pieces.

use super::common::*;
use serde_json::Value;
use tessera_mesh::topology::TopologyReport;

fn cut_ok(name: &str, args: &[&str]) -> (std::path::PathBuf, Value) {
    let dir = tempdir(name).join("out");
    let out = dir.display().to_string();
    let mut all = vec!["cut"];
    all.extend_from_slice(args);
    all.extend_from_slice(&["-o", &out, "--json", "--quiet"]);
    let o = tessera(&all);
    assert!(o.status.success(), "{args:?}: {}", stderr(&o));
    let printed: Value = serde_json::from_str(&stdout(&o)).expect("--json prints the summary");
    let written: Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap();
    assert_eq!(printed, written);
    (dir, written)
}

fn check_summary(dir: &std::path::Path, s: &Value, expect_pieces: Option<usize>) {
    let pieces = s["pieces"].as_array().unwrap();
    if let Some(n) = expect_pieces {
        assert_eq!(pieces.len(), n, "{s:#}");
    }
    let input_volume = s["input"]["volume"].as_f64().unwrap();
    assert!(s["input"]["triangles"].as_u64().unwrap() > 0);
    let mut sum = 0.0;
    for (i, p) in pieces.iter().enumerate() {
        assert_eq!(p["id"].as_u64().unwrap() as usize, i + 1);
        assert_eq!(p["closed"], true, "piece {}", i + 1);
        let v = p["volume"].as_f64().unwrap();
        assert!(v > 0.0, "piece {} volume {v}", i + 1);
        sum += v;
        for k in ["cell", "triangles", "area", "bbox"] {
            assert!(!p[k].is_null(), "piece {} lacks {k}", i + 1);
        }
        // The file exists, reads back closed with the same triangle count.
        let f = dir.join(p["file"].as_str().unwrap());
        let mut m = tessera_io::read_path(&f).unwrap().mesh;
        assert_eq!(m.triangles.len() as u64, p["triangles"].as_u64().unwrap());
        tessera_mesh::weld::weld(&mut m, None);
        let r = TopologyReport::of(&m);
        assert!(r.closed, "{}: {}", f.display(), r.defects());
        assert_eq!(r.inside_out_shells, 0, "{}", f.display());
    }
    let total = s["total_volume"].as_f64().unwrap();
    assert!((total - sum).abs() <= 1e-9 * sum);
    assert!(
        (total - input_volume).abs() <= 1e-9 * input_volume,
        "pieces {total} vs input {input_volume}"
    );
}

#[test]
fn slabs_of_the_vase() {
    let (dir, s) = cut_ok("slabs", &["demo:vase?segments=48", "--slabs", "z:7"]);
    check_summary(&dir, &s, Some(7));
    assert!(dir.join("piece-001.stl").exists());
}

#[test]
fn every_documented_spelling() {
    let cases: &[(&str, &[&str], Option<usize>)] = &[
        (
            "plane-axis",
            &["demo:sphere?segments=24", "--plane", "z=12.5"],
            Some(2),
        ),
        (
            "plane-point-normal",
            &["demo:cube", "--plane", "0,0,10:0,0.3,1"],
            Some(2),
        ),
        (
            "spacing",
            &["demo:totem?segments=24", "--spacing", "z:5"],
            Some(30),
        ),
        (
            "radial",
            &["demo:torus?segments=32", "--radial", "z:8"],
            Some(8),
        ),
        ("grid", &["demo:cube", "--grid", "x:3,y:2"], Some(6)),
        (
            "fit-bed",
            &["demo:vase?segments=32", "--fit-bed", "60,60,50"],
            None,
        ),
        // Lathe models have vertices on the radial axis; slabs then radial wedges.
        (
            "totem-slabs-radial",
            &[
                "demo:totem?segments=48",
                "--slabs",
                "z:4",
                "--radial",
                "z:6@15",
            ],
            Some(24),
        ),
        (
            "sphere-radial-slabs",
            &[
                "demo:sphere?segments=33",
                "--radial",
                "z:4@10",
                "--slabs",
                "z:3",
            ],
            Some(12),
        ),
        // An odd wedge count: the wedge opposite the start is joined across the start plane.
        (
            "sphere-slabs-radial-odd",
            &[
                "demo:sphere?segments=33",
                "--slabs",
                "z:3",
                "--radial",
                "z:5",
            ],
            Some(15),
        ),
        (
            "combined",
            &[
                "demo:torus?segments=32",
                "--slabs",
                "z:2",
                "--radial",
                "z:4",
                "--plane",
                "x=5",
            ],
            None,
        ),
    ];
    for (name, args, n) in cases {
        let (dir, s) = cut_ok(name, args);
        check_summary(&dir, &s, *n);
    }
}

#[test]
fn fit_bed_pieces_fit() {
    let (_, s) = cut_ok("fit", &["demo:vase?segments=32", "--fit-bed", "60,60,50"]);
    for p in s["pieces"].as_array().unwrap() {
        let (a, b) = (&p["bbox"]["min"], &p["bbox"]["max"]);
        for (k, lim) in [60.0, 60.0, 50.0].iter().enumerate() {
            let size = b[k].as_f64().unwrap() - a[k].as_f64().unwrap();
            assert!(
                size <= lim + 1e-9,
                "piece {} is {size} mm along axis {k}",
                p["id"]
            );
        }
    }
}

#[test]
fn a_miss_is_an_error_and_nothing_is_written() {
    let dir = tempdir("miss").join("out");
    let out = dir.display().to_string();
    let o = tessera(&["cut", "demo:cube", "--plane", "z=50", "-o", &out]);
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("misses"), "{}", stderr(&o));
    assert!(!dir.exists());
    // Exactly at the top face: the plane touches the cube but does not cut it.
    let o = tessera(&["cut", "demo:cube", "--plane", "z=20", "-o", &out]);
    assert_eq!(o.status.code(), Some(1));
    let o = tessera(&[
        "cut",
        "demo:cube",
        "--plane",
        "z=50",
        "--allow-miss",
        "-o",
        &out,
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
}

#[test]
#[cfg_attr(
    tessera_missing_corpus,
    ignore = "needs ../shared/corpus beside the repo (see tools/probe)"
)]
fn open_input_is_refused_with_the_defect_named() {
    let f = corpus().join("teapot.stl").display().to_string();
    let dir = tempdir("open").join("out");
    let out = dir.display().to_string();
    // the default repair fills the teapot's holes; without hole filling it stays open
    let no_fill = ["--fill-holes", "0"];
    let o = tessera(&[&["cut", &f, "--plane", "z=2", "-o", &out][..], &no_fill].concat());
    assert_eq!(o.status.code(), Some(1));
    let e = stderr(&o);
    assert!(e.contains("boundary edge"), "{e}");
    assert!(
        e.contains("--allow-open") || e.contains("allow_open"),
        "{e}"
    );
    let o = tessera(
        &[
            &["cut", &f, "--plane", "z=2", "--allow-open", "-o", &out][..],
            &no_fill,
        ]
        .concat(),
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let o = tessera(&["cut", &f, "--plane", "z=2", "-o", &out]);
    assert!(o.status.success(), "{}", stderr(&o));
}

#[test]
fn bad_cutting_specs_are_usage_errors_named() {
    for (flag, text) in [
        ("--slabs", "q:3"),
        ("--plane", "z=abc"),
        ("--radial", "z:0"),
        ("--grid", "x"),
    ] {
        let o = tessera(&["cut", "demo:cube", flag, text, "-o", "/tmp/never-written"]);
        assert_eq!(o.status.code(), Some(2), "{flag} {text}");
        assert!(stderr(&o).contains(text), "{flag} {text}: {}", stderr(&o));
    }
    let o = tessera(&["cut", "demo:cube", "-o", "/tmp/never-written"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("no cutting set"));
}

#[test]
fn curved_spellings() {
    for (name, args, pieces) in [
        (
            "cyl",
            vec!["demo:vase?segments=64", "--cylinder", "z:r=20,30"],
            None,
        ),
        (
            "sph",
            vec!["demo:sphere?segments=48", "--sphere", "0,0,25:r=10"],
            Some(2),
        ),
        (
            "shells",
            vec![
                "demo:vase?segments=64",
                "--shells",
                "cylinder:z:2",
                "--slabs",
                "z:3",
            ],
            None,
        ),
        (
            "sphshells",
            vec!["demo:sphere?segments=48", "--shells", "sphere:2"],
            Some(3),
        ),
        (
            "wave",
            vec![
                "demo:totem?segments=48",
                "--wave",
                "z:amplitude=2,wavelength=15",
                "--chord-tolerance",
                "0.1",
            ],
            Some(2),
        ),
    ] {
        let (dir, s) = cut_ok(name, &args);
        check_summary(&dir, &s, pieces);
        assert!(!s["caps"].as_array().unwrap().is_empty(), "{name}");
    }
}

#[test]
fn curved_errors_are_named() {
    // Bad values are usage errors (exit 2); a surface that misses the model is not (exit 1).
    for (args, needle, code) in [
        (vec!["--cylinder", "z:r=-3"], "radius", 2),
        (vec!["--sphere", "r=500"], "miss", 1),
        (vec!["--wave", "z:amplitude=2"], "wavelength", 2),
        (vec!["--shells", "cone:3"], "cylinder:AXIS:N", 2),
        (
            vec!["--sphere", "r=5", "--chord-tolerance", "0"],
            "chord",
            2,
        ),
    ] {
        let dir = tempdir("curved-err").join("out");
        let out = dir.display().to_string();
        let mut all = vec!["cut", "demo:sphere?segments=24"];
        all.extend_from_slice(&args);
        all.extend_from_slice(&["-o", &out, "--quiet"]);
        let o = tessera(&all);
        assert_eq!(o.status.code(), Some(code), "{args:?}");
        let e = stderr(&o);
        assert!(e.contains(needle), "{args:?}: {e}");
        assert!(!e.contains("panicked"), "{e}");
        assert!(!dir.join("summary.json").exists());
    }
}

#[test]
fn voronoi_cells_and_grout() {
    // a mosaic: one closed piece per cell, neighbours across the Voronoi faces
    let (dir, s) = cut_ok(
        "voronoi",
        &[
            "demo:sphere?segments=32",
            "--voronoi",
            "count=12,seed=3,place=surface",
        ],
    );
    check_summary(&dir, &s, Some(12));
    // slabs then Voronoi, with grout: the grout's volume is reported
    let (_, s) = cut_ok(
        "voronoi-gap",
        &[
            "demo:sphere?segments=32",
            "--slabs",
            "z:2",
            "--voronoi",
            "count=8,seed=1,gap=1",
        ],
    );
    let warnings = s["warnings"].to_string();
    assert!(warnings.contains("grout"), "{warnings}");
    // a bad spelling is a usage error naming the key
    let dir = tempdir("voronoi-err").join("out");
    let out = dir.display().to_string();
    let o = tessera(&[
        "cut",
        "demo:cube",
        "--voronoi",
        "count=1",
        "-o",
        &out,
        "--quiet",
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("count"), "{}", stderr(&o));
}
