//! Connectors from the command line and recipes: placed on every flat cap, listed in
//! summary.json, pins beside their pieces on the plates, the calibration coupon, and
//! PrusaSlicer slicing the plates with the pins.

use super::common::*;
use serde_json::Value;

fn summary(path: &std::path::Path) -> Value {
    serde_json::from_str(&std::fs::read_to_string(path).expect("summary")).expect("json")
}

/// Checks what every connector output must hold; returns the summary.
fn check_connected(s: &Value, want_specs: &str) {
    let c = &s["connectors"];
    assert!(
        c["specs"][0].as_str().unwrap().contains(want_specs),
        "{}",
        c["specs"]
    );
    let pieces = s["pieces"].as_array().unwrap();
    assert!(pieces.iter().all(|p| p["closed"] == true));
    let placed = c["placed"].as_array().unwrap();
    assert!(!placed.is_empty());
    for k in placed {
        let host = k["pieces"][0].as_u64().unwrap() as usize;
        if let Some(pin) = k["pin"].as_u64() {
            let pin = &pieces[pin as usize - 1];
            let host = &pieces[host - 1];
            assert_eq!(pin["plate"], host["plate"], "pin beside its piece");
            assert_eq!(pin["color"], host["color"]);
        }
    }
}

#[test]
fn cut_with_dowels_on_plates() {
    let dir = tempdir("connectors-cut");
    let out = dir.join("t.3mf");
    let o = tessera(&[
        "cut",
        "demo:totem",
        "--slabs",
        "z:3",
        "--connectors",
        "dowel:d=5,depth=6,clearance=0.15",
        "--layout",
        "plates",
        "--bed",
        "200,200,200",
        "--no-preview",
        "--quiet",
        "-o",
        &out.display().to_string(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let s = summary(&dir.join("t.summary.json"));
    check_connected(&s, "clearance=0.15");
    // two caps, two dowels each (so the pieces cannot turn), four pins
    assert_eq!(s["connectors"]["placed"].as_array().unwrap().len(), 4);
    assert_eq!(s["pieces"].as_array().unwrap().len(), 7);
}

#[test]
fn recipe_connectors_and_thin_caps_listed() {
    let dir = tempdir("connectors-recipe");
    let recipe = dir.join("r.toml");
    std::fs::write(
        &recipe,
        "[input]\nmesh = \"demo:vase\"\n[[cut]]\nslabs = \"z:3\"\n[[cut]]\nplane = \"x=0\"\n\
         [[connectors]]\nkind = \"plug\"\nd = 4\ndepth = 5\nclearance = 0.2\n\
         [output]\npath = \"out/v.3mf\"\npreview = false\n",
    )
    .unwrap();
    let o = tessera(&["run", &recipe.display().to_string()]);
    assert!(o.status.success(), "{}", stderr(&o));
    let s = summary(&dir.join("out/v.summary.json"));
    let c = &s["connectors"];
    // the vase's 2.4 mm wall takes no 4 mm plug: every cap listed, with a warning
    assert!(c["placed"].as_array().unwrap().is_empty());
    assert!(c["skipped"].as_array().unwrap().len() >= 2);
    assert!(c["skipped"][0]["reason"] == "too_small");
    assert!(
        stderr(&o).contains("no connector on the cap"),
        "{}",
        stderr(&o)
    );
}

#[test]
fn connector_spelling_errors_are_usage_errors() {
    let dir = tempdir("connectors-bad");
    let out = dir.join("t.3mf").display().to_string();
    for bad in [
        "bolt:d=5",
        "dowel:d=abc",
        "dowel:clearance=-1",
        "key:shape=prism12",
    ] {
        let o = tessera(&[
            "cut",
            "demo:cube",
            "--slabs",
            "z:2",
            "--connectors",
            bad,
            "-o",
            &out,
        ]);
        assert_eq!(o.status.code(), Some(2), "{bad}: {}", stderr(&o));
        assert!(stderr(&o).contains("connector"), "{bad}: {}", stderr(&o));
    }
}

#[test]
fn coupon_lists_each_clearance() {
    let dir = tempdir("connectors-coupon");
    let out = dir.join("coupon.3mf");
    let o = tessera(&[
        "connectors",
        "coupon",
        "--connector",
        "plug:d=5,depth=6",
        "--clearances",
        "0.05,0.1,0.2,0.4",
        "-o",
        &out.display().to_string(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(
        stdout(&o).contains("4 pit(s): clearance 0.400 mm"),
        "{}",
        stdout(&o)
    );
    let s = summary(&dir.join("coupon.summary.json"));
    let got: Vec<f64> = s["connectors"]["placed"]
        .as_array()
        .unwrap()
        .iter()
        .map(|c| c["clearance"].as_f64().unwrap())
        .collect();
    assert_eq!(got, vec![0.05, 0.1, 0.2, 0.4]);
    assert!(s["pieces"]
        .as_array()
        .unwrap()
        .iter()
        .all(|p| p["closed"] == true));
}

#[test]
#[cfg_attr(
    tessera_missing_prusaslicer,
    ignore = "needs prusa-slicer: sh tools/interop/install.sh --apt"
)]
fn prusaslicer_slices_plates_with_pins() {
    let dir = tempdir("connectors-prusa");
    let out = dir.join("t.3mf");
    let o = tessera(&[
        "cut",
        "demo:totem",
        "--slabs",
        "z:3",
        "--connectors",
        "dowel",
        "--layout",
        "plates",
        "--bed",
        "200,200,200",
        "--palette",
        "#ff0000,#00ff00,#0000ff",
        "--slicer",
        "prusa",
        "--no-preview",
        "--quiet",
        "-o",
        &out.display().to_string(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let s = summary(&dir.join("t.summary.json"));
    check_connected(&s, "dowel");
    let slots = s["pieces"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| p["slot"].as_u64().unwrap())
        .max()
        .unwrap() as usize;
    let list = |v: &str| vec![v; slots].join(",");
    let ini = dir.join("extruders.ini");
    std::fs::write(
        &ini,
        format!(
            "nozzle_diameter = {}\nretract_length = {}\nretract_lift = {}\nextruder_offset = {}\n\
             filament_diameter = {}\ntemperature = {}\nfirst_layer_temperature = {}\n\
             wipe_tower = 0\nlayer_height = 0.3\nfirst_layer_height = 0.3\nperimeters = 1\n\
             fill_density = 0%\ntop_solid_layers = 1\nbottom_solid_layers = 1\nskirts = 0\n\
             bed_shape = 0x0,3000x0,3000x3000,0x3000\nmax_print_height = 400\n",
            list("0.4"),
            list("1"),
            list("0"),
            list("0x0"),
            list("1.75"),
            list("210"),
            list("210"),
        ),
    )
    .unwrap();
    let gcode = dir.join("t.gcode");
    let run = std::process::Command::new("prusa-slicer")
        .env("HOME", &dir)
        .arg("--datadir")
        .arg(dir.join("dd"))
        .arg("--load")
        .arg(&ini)
        .arg("--dont-arrange")
        .arg("--export-gcode")
        .arg("-o")
        .arg(&gcode)
        .arg(&out)
        .output()
        .expect("run prusa-slicer");
    let log = format!("{}{}", stdout(&run), stderr(&run));
    assert!(run.status.success(), "{log}");
    let g = std::fs::read_to_string(&gcode).expect("G-code written");
    // three slabs and four pins, in three colours: every extruder is used
    assert_eq!(s["pieces"].as_array().unwrap().len(), 7);
    let mut tools: Vec<usize> = g
        .lines()
        .filter_map(|l| {
            let l = l.split(';').next().unwrap_or("").trim();
            l.strip_prefix('T').and_then(|t| t.parse().ok())
        })
        .collect();
    tools.sort_unstable();
    tools.dedup();
    assert_eq!(tools.len(), slots, "tools {tools:?}: {log}");
    eprintln!(
        "prusa-slicer: {} G-code lines, tools {tools:?}",
        g.lines().count()
    );
}
