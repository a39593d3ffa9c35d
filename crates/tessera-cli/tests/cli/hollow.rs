//! `--hollow voronoi:...`: the hollow vase as one closed lattice, its summary, its refusals,
//! and PrusaSlicer slicing it.

use super::common::*;
use serde_json::Value;

const VASE: &str = "demo:vase?segments=64";
const HOLLOW: &str = "voronoi:count=60,rib=2,seed=3,keep=z<5,keep=z>115";

fn summary(path: &std::path::Path) -> Value {
    serde_json::from_str(&std::fs::read_to_string(path).expect("summary written")).unwrap()
}

/// Cuts the hollow vase into `dir/lamp.3mf` (plus `extra` options) and returns its summary.
fn hollow_vase(dir: &std::path::Path, extra: &[&str]) -> Value {
    let out = dir.join("lamp.3mf").display().to_string();
    let mut args = vec!["cut", VASE, "--hollow", HOLLOW];
    args.extend_from_slice(extra);
    args.extend_from_slice(&["--no-preview", "--quiet", "-o", &out]);
    let o = tessera(&args);
    assert!(o.status.success(), "{}", stderr(&o));
    summary(&dir.join("lamp.summary.json"))
}

#[test]
fn the_hollow_vase_is_one_closed_piece_with_its_windows_reported() {
    let dir = tempdir("hollow-vase");
    let s = hollow_vase(&dir, &[]);
    let h = &s["hollow"];
    let windows = h["windows"].as_u64().unwrap();
    assert!(windows >= 25, "{h}");
    let volume = h["volume"].as_f64().unwrap();
    assert!(
        volume > 0.0 && volume < h["input_volume"].as_f64().unwrap(),
        "{h}"
    );
    let pieces = s["pieces"].as_array().unwrap();
    assert_eq!(pieces.len(), 1);
    assert_eq!(pieces[0]["closed"], true);
    // the lattice cut in colour bands: closed pieces again
    let dir = tempdir("hollow-vase-bands");
    let s = hollow_vase(&dir, &["--slabs", "z:3"]);
    let pieces = s["pieces"].as_array().unwrap();
    assert!(pieces.len() >= 3, "{}", pieces.len());
    assert!(pieces.iter().all(|p| p["closed"] == true));
}

#[test]
fn hollow_refusals_name_the_problem() {
    let dir = tempdir("hollow-err");
    let out = dir.join("x.3mf").display().to_string();
    for (input, hollow, code, needle) in [
        (VASE, "voronoi:rib=0", 2, "rib"),
        (VASE, "voronoi:keep=q<3", 2, "keep"),
        (VASE, "voronoi:count=0", 2, "count"),
        (VASE, "cubes:count=3", 2, "voronoi"),
        (
            "demo:totem?segments=32",
            "voronoi:count=60",
            1,
            "no thin wall",
        ),
    ] {
        let o = tessera(&["cut", input, "--hollow", hollow, "--quiet", "-o", &out]);
        assert_eq!(o.status.code(), Some(code), "{hollow}: {}", stderr(&o));
        let e = stderr(&o);
        assert!(e.contains(needle), "{hollow}: {e}");
        assert!(!e.contains("panicked"), "{e}");
    }
    // the recipe key, checked before anything is read
    let recipe = dir.join("r.toml");
    std::fs::write(
        &recipe,
        "[input]\nmesh = \"demo:vase\"\n\n[hollow]\nvoronoi = \"rib=-2\"\n",
    )
    .unwrap();
    let o = tessera(&["run", &recipe.display().to_string(), "--quiet"]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("hollow.voronoi"), "{}", stderr(&o));
}

#[test]
#[cfg_attr(
    tessera_missing_prusaslicer,
    ignore = "needs prusa-slicer: sh tools/interop/install.sh --apt"
)]
fn prusaslicer_slices_the_hollow_vase() {
    let dir = tempdir("hollow-prusa");
    let s = hollow_vase(&dir, &["--slicer", "prusa"]);
    assert_eq!(s["pieces"].as_array().unwrap().len(), 1);
    let gcode = dir.join("lamp.gcode");
    let run = std::process::Command::new("prusa-slicer")
        .env("HOME", &dir)
        .arg("--datadir")
        .arg(dir.join("dd"))
        .arg("--layer-height")
        .arg("0.3")
        .arg("--export-gcode")
        .arg("-o")
        .arg(&gcode)
        .arg(dir.join("lamp.3mf"))
        .output()
        .expect("run prusa-slicer");
    let log = format!("{}{}", stdout(&run), stderr(&run));
    assert!(run.status.success(), "{log}");
    let g = std::fs::read_to_string(&gcode).expect("G-code written");
    // 120 mm at 0.3 mm: about 400 layers, each with extrusion moves
    let layers = g.lines().filter(|l| l.starts_with(";LAYER_CHANGE")).count();
    assert!(layers >= 350, "{layers} layers\n{log}");
    // PrusaSlicer's own check: one part, manifold
    let info = std::process::Command::new("prusa-slicer")
        .env("HOME", &dir)
        .arg("--datadir")
        .arg(dir.join("dd"))
        .arg("--info")
        .arg(dir.join("lamp.3mf"))
        .output()
        .expect("run prusa-slicer --info");
    let text = stdout(&info);
    assert!(text.contains("manifold = yes"), "{text}");
    assert!(text.contains("number_of_parts =  1"), "{text}");
}
