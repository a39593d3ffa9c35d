//! Our 3MF files opened by the real clients: lib3mf (check3mf.py), PrusaSlicer's CLI and
//! Cura's libSavitar. See `tools/interop/install.sh` for installing them.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use serde_json::Value;
use tessera_io::colored::ColoredPart;
use tessera_io::threemf::{read_3mf_parts, write_3mf, Flavor};

use crate::models::*;

/// The Python with lib3mf, as the build probe found it (`$TESSERA_PYTHON`, else the
/// project-local `.venv-interop`; see tools/probe/build_probe.rs).
fn python() -> String {
    env!("TESSERA_INTEROP_PYTHON").to_string()
}

fn text(o: &Output) -> String {
    format!(
        "{}{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    )
}

fn write(parts: &[ColoredPart], flavor: Flavor, name: &str) -> PathBuf {
    let path = out_dir("clients").join(format!("{name}_{}.3mf", flavor.name()));
    write_3mf(&path, parts, flavor, name).unwrap();
    path
}

/// Runs check3mf.py --json on the files; one JSON report per file.
fn check3mf(files: &[&Path]) -> Vec<Value> {
    let out = Command::new(python())
        .arg(tool("check3mf.py"))
        .arg("--json")
        .args(files)
        .output()
        .expect("run check3mf.py");
    let s = String::from_utf8_lossy(&out.stdout);
    let docs: Vec<Value> = serde_json::Deserializer::from_str(&s)
        .into_iter::<Value>()
        .collect::<Result<_, _>>()
        .unwrap_or_else(|e| panic!("check3mf.py output is not JSON ({e}):\n{}", text(&out)));
    assert_eq!(docs.len(), files.len(), "{}", text(&out));
    docs
}

fn assert_clean(rep: &Value) {
    let f = rep["file"].as_str().unwrap_or("?");
    assert_eq!(rep["read_error"], Value::Null, "{f}: lib3mf read error");
    assert_eq!(
        rep["lib3mf_warnings"],
        serde_json::json!([]),
        "{f}: lib3mf warnings"
    );
    assert_eq!(rep["errors"], serde_json::json!([]), "{f}: check3mf errors");
    assert_eq!(
        rep["warnings"],
        serde_json::json!([]),
        "{f}: check3mf warnings"
    );
    assert_eq!(rep["status"], 0, "{f}");
}

fn color_hex(c: [u8; 3]) -> String {
    format!("#{:02X}{:02X}{:02X}FF", c[0], c[1], c[2])
}

fn closed(o: &Value) -> bool {
    let t = &o["topology"];
    o["lib3mf_manifold_and_oriented"] == true
        && t["boundary_edges"] == 0
        && t["nonmanifold_edges"] == 0
        && t["inconsistent_edges"] == 0
        && t["volume"].as_f64().unwrap_or(0.0) > 0.0
}

#[test]
#[cfg_attr(
    tessera_missing_corpus,
    ignore = "needs ../shared beside the repo (its checker scripts; see tools/probe)"
)]
#[cfg_attr(
    tessera_missing_lib3mf,
    ignore = "needs lib3mf in .venv-interop: sh tools/interop/install.sh"
)]
fn lib3mf_reads_both_flavours_with_right_objects_counts_and_colours() {
    for (k, parts) in [three_parts(), four_slabs(), demo_parts()]
        .into_iter()
        .enumerate()
    {
        let name = format!("lib3mf{k}_{}", parts.len());
        let std_path = write(&parts, Flavor::Standard, &name);
        let prusa_path = write(&parts, Flavor::Prusa, &name);
        let reps = check3mf(&[&std_path, &prusa_path]);
        // lib3mf's strict mode (its warnings are read errors) accepts both too.
        let strict = Command::new(python())
            .arg(tool("check3mf.py"))
            .args(["--strict", "-q"])
            .arg(&std_path)
            .arg(&prusa_path)
            .output()
            .expect("run check3mf.py --strict");
        eprint!("{}", text(&strict));
        assert!(strict.status.success(), "{}", text(&strict));
        let shift = expected_placement(&parts);
        // Standard: one mesh object per part, coloured by basematerials, plus one assembly.
        let r = &reps[0];
        assert_clean(r);
        eprintln!(
            "lib3mf {}: status {} warnings {} objects {}",
            std_path.display(),
            r["status"],
            r["lib3mf_warnings"],
            r["objects"].as_array().map_or(0, |a| a.len())
        );
        let objs = r["objects"].as_array().unwrap();
        assert_eq!(objs.len(), parts.len() + 1);
        for (p, o) in parts.iter().zip(objs) {
            assert_eq!(o["kind"], "mesh");
            assert_eq!(o["type"], "model");
            assert_eq!(o["name"], p.name.as_str());
            assert_eq!(
                o["triangles"].as_u64().unwrap() as usize,
                p.mesh.triangles.len()
            );
            assert_eq!(o["object_property"]["kind"], "basematerials");
            assert_eq!(o["object_property"]["color"], color_hex(p.color).as_str());
            assert_eq!(o["object_property"]["name"], p.color_name.as_str());
            assert_eq!(o["triangles_without_property"], 0);
            assert_eq!(
                o["metadata"]["http://software.ultimaker.com/xml/cura/3mf/2015/10:extruder_nr"],
                (p.slot - 1).to_string().as_str()
            );
            assert!(closed(o), "{}: {}", p.name, o["topology"]);
        }
        let asm = &objs[parts.len()];
        assert_eq!(asm["kind"], "components");
        assert_eq!(asm["components"].as_array().unwrap().len(), parts.len());
        let build = r["build"].as_array().unwrap();
        assert_eq!(build.len(), 1);
        assert_eq!(build[0]["objectid"], asm["id"]);
        let wb = &build[0]["world_bbox_mm"];
        eprintln!("  build item world bbox {wb} (translation {shift:?})");
        assert!(wb[0][2].as_f64().unwrap().abs() < 1e-4);
        for k in 0..3 {
            assert!(wb[0][k].as_f64().unwrap() > -1e-4);
        }
        // Prusa: one mesh with all triangles, per-triangle colours per part.
        let r = &reps[1];
        assert_clean(r);
        let objs = r["objects"].as_array().unwrap();
        assert_eq!(objs.len(), 1);
        let total: usize = parts.iter().map(|p| p.mesh.triangles.len()).sum();
        assert_eq!(objs[0]["triangles"].as_u64().unwrap() as usize, total);
        assert!(closed(&objs[0]));
        for p in &parts {
            let want: usize = parts
                .iter()
                .filter(|q| q.color == p.color)
                .map(|q| q.mesh.triangles.len())
                .sum();
            let got = objs[0]["triangle_properties"]
                .as_array()
                .unwrap()
                .iter()
                .find(|t| t["color"] == color_hex(p.color).as_str())
                .and_then(|t| t["triangles"].as_u64());
            assert_eq!(got, Some(want as u64), "colour {}", p.color_name);
        }
        eprintln!(
            "lib3mf {}: status {} warnings {} one object of {} triangles",
            prusa_path.display(),
            r["status"],
            r["lib3mf_warnings"],
            total
        );
    }
}

#[test]
#[cfg_attr(
    tessera_missing_corpus,
    ignore = "needs ../shared/corpus beside the repo (see tools/probe)"
)]
#[cfg_attr(
    tessera_missing_lib3mf,
    ignore = "needs lib3mf in .venv-interop: sh tools/interop/install.sh"
)]
fn lib3mf_and_our_reader_agree_on_the_corpus() {
    // Differential test of components and build transforms: for every corpus file lib3mf
    // reads, the total triangle count of the build and its world bounding box must agree.
    let files: Vec<PathBuf> = [
        "3mf-samples/3mf-Verify/MUSTPASS/MUSTPASS_Chapter3.2c_MultipleItemsTransform.3mf",
        "3mf-samples/3mf-Verify/MUSTPASS/MUSTPASS_Chapter4.2_Components.3mf",
        "3mf-samples/3mf-Verify/MUSTPASS/MUSTPASS_Chapter2.2_PartNaming.3mf",
        "3mf-samples/3mf-Verify/MUSTPASS/MUSTPASS_Chapter3.2b_UnitsMeasurementMM.3mf",
        "3mf-samples/examples/core/cube_gears.3mf",
        "3mf-samples/examples/core/dodeca_chain_loop.3mf",
        "3mf-samples/examples/core/multiple_cylinders.3mf",
        "3mf-samples/examples/material/sphere_logo.3mf",
        "3mf-samples/examples/production/box_prod.3mf",
        "handmade/bambu_production_layout.3mf",
        "handmade/two_cubes_components.3mf",
        "lib3mf-tests/BuildItems/WagonWithWheels.3mf",
        "lib3mf-tests/Models/PartsForBoundingBox.3mf",
        "lib3mf-tests/Production/HierarchicalComponent.3mf",
        "lib3mf-tests/Production/detachedmodel.3mf",
        "prusaslicer/test_3mf_Geraete_Buechse.3mf",
    ]
    .iter()
    .map(|f| corpus(f))
    .collect();
    let refs: Vec<&Path> = files.iter().map(|p| p.as_path()).collect();
    let reps = check3mf(&refs);
    for (f, r) in files.iter().zip(&reps) {
        assert_eq!(r["read_error"], Value::Null, "{}", f.display());
        // Triangles reachable from the build, through components.
        let objs: std::collections::HashMap<u64, &Value> = r["objects"]
            .as_array()
            .unwrap()
            .iter()
            .map(|o| (o["id"].as_u64().unwrap(), o))
            .collect();
        fn count(id: u64, objs: &std::collections::HashMap<u64, &Value>) -> u64 {
            let o = objs[&id];
            match o["kind"].as_str() {
                Some("mesh") => o["triangles"].as_u64().unwrap_or(0),
                _ => o["components"]
                    .as_array()
                    .map(|c| {
                        c.iter()
                            .map(|c| count(c["objectid"].as_u64().unwrap(), objs))
                            .sum()
                    })
                    .unwrap_or(0),
            }
        }
        let want_tris: u64 = r["build"]
            .as_array()
            .unwrap()
            .iter()
            .map(|b| count(b["objectid"].as_u64().unwrap(), &objs))
            .sum();
        let mut lo = [f64::INFINITY; 3];
        let mut hi = [f64::NEG_INFINITY; 3];
        for b in r["build"].as_array().unwrap() {
            for k in 0..3 {
                lo[k] = lo[k].min(b["world_bbox_mm"][0][k].as_f64().unwrap());
                hi[k] = hi[k].max(b["world_bbox_mm"][1][k].as_f64().unwrap());
            }
        }
        let parts = read_3mf_parts(&std::fs::read(f).unwrap()).unwrap();
        let tris: usize = parts.iter().map(|p| p.mesh.triangles.len()).sum();
        assert_eq!(tris as u64, want_tris, "{}", f.display());
        let mut bb = tessera_mesh::Aabb::EMPTY;
        for p in &parts {
            bb = bb.union(&p.mesh.bbox());
        }
        let tol = 1e-4 * (1.0 + (hi[0] - lo[0]).abs().max((hi[2] - lo[2]).abs()));
        for k in 0..3 {
            assert!(
                (bb.min[k] - lo[k]).abs() < tol && (bb.max[k] - hi[k]).abs() < tol,
                "{}: ours {:?}..{:?}, lib3mf {lo:?}..{hi:?}",
                f.display(),
                bb.min,
                bb.max
            );
        }
    }
}

/// `prusaslicer_probe.sh` output → (objects, parts per object, (name, extruder) of volumes).
fn probe_prusaslicer(path: &Path) -> (usize, Vec<usize>, Vec<(String, String)>, String) {
    let out = Command::new("sh")
        .arg(tool("prusaslicer_probe.sh"))
        .arg(path)
        .output()
        .expect("run prusaslicer_probe.sh");
    let s = text(&out);
    assert!(out.status.success(), "{s}");
    let name = path.file_name().unwrap().to_string_lossy().into_owned();
    let objects = s
        .lines()
        .filter(|l| l.trim() == format!("[{name}]"))
        .count();
    let parts = s
        .lines()
        .filter_map(|l| l.trim().strip_prefix("number_of_parts ="))
        .map(|v| v.trim().parse().unwrap_or(0))
        .collect();
    let mut vols = Vec::new();
    let value = |l: &str| {
        l.split("value=\"")
            .nth(1)
            .and_then(|v| v.split('"').next())
            .unwrap_or("")
            .to_string()
    };
    let mut in_volume = false;
    let mut cur = (String::new(), String::new());
    for l in s.lines() {
        if l.contains("<volume ") {
            if in_volume {
                vols.push(std::mem::take(&mut cur));
            }
            in_volume = true;
        } else if in_volume && l.contains("key=\"name\"") {
            cur.0 = value(l);
        } else if in_volume && l.contains("key=\"extruder\"") {
            cur.1 = value(l);
        }
    }
    if in_volume {
        vols.push(cur);
    }
    (objects, parts, vols, s)
}

#[test]
#[cfg_attr(
    tessera_missing_corpus,
    ignore = "needs ../shared beside the repo (its checker scripts; see tools/probe)"
)]
#[cfg_attr(
    tessera_missing_prusaslicer,
    ignore = "needs prusa-slicer: sh tools/interop/install.sh --apt"
)]
fn prusaslicer_loads_the_prusa_flavour_as_one_object_with_parts_and_extruders() {
    for (k, parts) in [three_parts(), four_slabs(), demo_parts()]
        .into_iter()
        .enumerate()
    {
        let path = write(&parts, Flavor::Prusa, &format!("ps{k}_{}", parts.len()));
        let (objects, nparts, vols, s) = probe_prusaslicer(&path);
        eprintln!("{s}");
        assert_eq!(objects, 1, "{s}");
        assert_eq!(nparts, vec![parts.len()], "{s}");
        let want: Vec<(String, String)> = parts
            .iter()
            .map(|p| (p.name.clone(), p.slot.to_string()))
            .collect();
        assert_eq!(vols, want, "{s}");
    }
}

fn multi_extruder_config(dir: &Path, n: usize) -> PathBuf {
    let list = |v: &str| vec![v; n].join(",");
    let ini = format!(
        "nozzle_diameter = {}\nretract_length = {}\nretract_lift = {}\n\
         extruder_offset = {}\nfilament_diameter = {}\ntemperature = {}\n\
         first_layer_temperature = {}\nwipe_tower = 0\nlayer_height = 0.3\n\
         first_layer_height = 0.3\nperimeters = 1\nfill_density = 0%\ntop_solid_layers = 1\n\
         bottom_solid_layers = 1\nskirts = 0\nbed_shape = 0x0,250x0,250x210,0x210\n",
        list("0.4"),
        list("1"),
        list("0"),
        list("0x0"),
        list("1.75"),
        list("210"),
        list("210"),
    );
    let p = dir.join(format!("extruders{n}.ini"));
    std::fs::write(&p, ini).unwrap();
    p
}

#[test]
#[cfg_attr(
    tessera_missing_corpus,
    ignore = "needs ../shared beside the repo (its checker scripts; see tools/probe)"
)]
#[cfg_attr(
    tessera_missing_prusaslicer,
    ignore = "needs prusa-slicer: sh tools/interop/install.sh --apt"
)]
fn prusaslicer_slices_the_prusa_flavour_with_a_tool_change_per_colour() {
    // Both models are stacked in part order, so the tools must follow the parts' slots
    // bottom-up: T0 T1 T2 for three colours, T0 T1 T0 T2 for red/white/red/blue slabs.
    for parts in [three_parts(), four_slabs()] {
        let name = format!("slice{}", parts.len());
        let path = write(&parts, Flavor::Prusa, &name);
        let dir = out_dir("clients").join("prusa-home");
        std::fs::create_dir_all(&dir).unwrap();
        let slots = parts.iter().map(|p| p.slot).max().unwrap() as usize;
        let ini = multi_extruder_config(&dir, slots);
        let gcode = dir.join(format!("{name}.gcode"));
        let _ = std::fs::remove_file(&gcode);
        let out = Command::new("prusa-slicer")
            .env("HOME", &dir)
            .arg("--datadir")
            .arg(dir.join("dd"))
            .arg("--load")
            .arg(&ini)
            .arg("--export-gcode")
            .arg("-o")
            .arg(&gcode)
            .arg(&path)
            .output()
            .expect("run prusa-slicer");
        let log = text(&out);
        assert!(out.status.success(), "{log}");
        let g = std::fs::read_to_string(&gcode).unwrap();
        let mut tools: Vec<usize> = g
            .lines()
            .filter_map(|l| {
                let l = l.split(';').next().unwrap_or("").trim();
                l.strip_prefix('T').and_then(|t| t.parse().ok())
            })
            .collect();
        tools.dedup();
        eprintln!(
            "prusa-slicer sliced {} with {slots} extruders: {} G-code lines, tool sequence {:?}",
            path.display(),
            g.lines().count(),
            tools
        );
        let want: Vec<usize> = parts.iter().map(|p| p.slot as usize - 1).collect();
        assert_eq!(tools, want, "tool changes in {}", gcode.display());
    }
}

#[test]
#[cfg_attr(
    tessera_missing_corpus,
    ignore = "needs ../shared beside the repo (its checker scripts; see tools/probe)"
)]
#[cfg_attr(
    tessera_missing_savitar,
    ignore = "needs python3-savitar: sh tools/interop/install.sh --apt"
)]
fn cura_savitar_reads_the_standard_flavour_as_one_group_with_extruders() {
    for (k, parts) in [three_parts(), four_slabs(), demo_parts()]
        .into_iter()
        .enumerate()
    {
        let path = write(
            &parts,
            Flavor::Standard,
            &format!("cura{k}_{}", parts.len()),
        );
        let out = Command::new("/usr/bin/python3")
            .arg(tool("cura_savitar_probe.py"))
            .arg(&path)
            .output()
            .expect("run cura_savitar_probe.py");
        let s = text(&out);
        eprintln!("{s}");
        assert!(out.status.success(), "{s}");
        let top: Vec<&str> = s.lines().filter(|l| l.starts_with("  node ")).collect();
        assert_eq!(top.len(), 1, "one top-level node: {s}");
        assert!(top[0].contains("vertices=0 faces=0"), "a group: {s}");
        assert!(top[0].contains(&format!("children={}", parts.len())), "{s}");
        let kids: Vec<&str> = s.lines().filter(|l| l.starts_with("    node ")).collect();
        assert_eq!(kids.len(), parts.len());
        for (p, k) in parts.iter().zip(&kids) {
            assert!(k.contains(&format!("name='{}'", p.name)), "{k}");
            assert!(
                k.contains(&format!("faces={}", p.mesh.triangles.len())),
                "{k}"
            );
            assert!(
                k.contains(&format!("'extruder_nr': '{}'", p.slot - 1)),
                "{k}"
            );
        }
    }
}
