//! Paint, layout, export and previews through `cut` and `run`: colours and groups survive every
//! format, plates stay on the bed, recipes round-trip, the summary agrees with the files.

use super::common::*;
use serde_json::Value;

fn run_cut(name: &str, out_name: &str, extra: &[&str]) -> (std::path::PathBuf, Value) {
    run_cut_on("demo:vase?segments=32", name, out_name, extra)
}

fn run_cut_on(
    model: &str,
    name: &str,
    out_name: &str,
    extra: &[&str],
) -> (std::path::PathBuf, Value) {
    let dir = tempdir(name);
    let out = dir.join(out_name);
    let o_s = out.display().to_string();
    let mut args = vec![
        "cut", model, "--slabs", "z:4", "-o", &o_s, "--json", "--quiet",
    ];
    args.extend_from_slice(extra);
    let o = tessera(&args);
    assert!(o.status.success(), "{extra:?}: {}", stderr(&o));
    let s: Value = serde_json::from_str(&stdout(&o)).unwrap();
    (out, s)
}

#[test]
fn every_format_keeps_pieces_and_colours() {
    for (out_name, flavor) in [
        ("m.3mf", "standard"),
        ("p.3mf", "prusa"),
        ("m.obj", "standard"),
        ("m.ply", "standard"),
        ("m.glb", "standard"),
        ("m.stl", "standard"),
        ("folder", "standard"),
    ] {
        let (out, s) = run_cut(
            &format!("fmt-{out_name}"),
            out_name,
            &[
                "--palette",
                "red,#1b3a6b,#f2c14e",
                "--flavor",
                flavor,
                "--no-preview",
            ],
        );
        let pieces = s["pieces"].as_array().unwrap();
        assert_eq!(pieces.len(), 4);
        let total: u64 = pieces
            .iter()
            .map(|p| p["triangles"].as_u64().unwrap())
            .sum();
        // Cycle through three colours in cut order; slots by first use.
        let colors: Vec<&str> = pieces
            .iter()
            .map(|p| p["color_hex"].as_str().unwrap())
            .collect();
        assert_eq!(colors[0], colors[3]);
        assert_ne!(colors[0], colors[1]);
        let slots: Vec<u64> = pieces.iter().map(|p| p["slot"].as_u64().unwrap()).collect();
        assert_eq!(slots, vec![1, 2, 3, 1]);
        let dir = out.parent().unwrap();
        // A file output's side files are named after it; a folder holds summary.json.
        let stem = out.file_stem().unwrap().to_string_lossy().to_string();
        assert!(
            dir.join(format!("{stem}.summary.json")).exists() || out.join("summary.json").exists()
        );
        match out.extension().and_then(|e| e.to_str()) {
            Some("3mf") => {
                let bytes = std::fs::read(&out).unwrap();
                let parts = tessera_io::threemf::read_3mf_parts(&bytes).unwrap();
                assert_eq!(parts.len(), 4, "{out_name}");
                for (part, p) in parts.iter().zip(pieces) {
                    // Groups survive in the part names.
                    let group = p["group"]
                        .as_str()
                        .unwrap()
                        .to_lowercase()
                        .replace(' ', "-");
                    assert!(part.name.ends_with(&group), "{} vs {group}", part.name);
                    assert_eq!(
                        part.mesh.triangles.len() as u64,
                        p["triangles"].as_u64().unwrap()
                    );
                    assert_eq!(
                        part.extruder.map(|e| e as u64),
                        p["slot"].as_u64(),
                        "{out_name}"
                    );
                    if flavor == "standard" {
                        let hex = format!(
                            "#{:02x}{:02x}{:02x}",
                            part.color.unwrap()[0],
                            part.color.unwrap()[1],
                            part.color.unwrap()[2]
                        );
                        assert_eq!(hex, p["color_hex"].as_str().unwrap());
                    }
                }
            }
            Some("glb") => {
                let b = std::fs::read(&out).unwrap();
                assert_eq!(&b[0..4], b"glTF");
                // The JSON chunk: one mesh per piece, one material per colour.
                let len = u32::from_le_bytes([b[12], b[13], b[14], b[15]]) as usize;
                let j: Value = serde_json::from_slice(&b[20..20 + len]).unwrap();
                assert_eq!(j["meshes"].as_array().unwrap().len(), 4);
                assert_eq!(j["materials"].as_array().unwrap().len(), 3);
                let triangles: u64 = j["meshes"]
                    .as_array()
                    .unwrap()
                    .iter()
                    .map(|m| {
                        let acc = m["primitives"][0]["indices"].as_u64().unwrap() as usize;
                        j["accessors"][acc]["count"].as_u64().unwrap() / 3
                    })
                    .sum();
                assert_eq!(triangles, total);
            }
            Some(ext) => {
                let m = tessera_io::read_path(&out).unwrap();
                assert_eq!(m.input_triangles as u64, total, "{out_name}");
                if ext == "obj" {
                    // One material per colour in the .mtl beside it.
                    let mtl = std::fs::read_to_string(out.with_extension("mtl")).unwrap();
                    assert_eq!(mtl.matches("newmtl").count(), 3, "{mtl}");
                }
                if ext == "ply" {
                    // Face colours are declared in the header.
                    let b = std::fs::read(&out).unwrap();
                    let head = String::from_utf8_lossy(&b[..b.len().min(1024)]).to_string();
                    assert!(head.contains("property uchar red"), "{head}");
                }
            }
            None => {
                for p in pieces {
                    let f = p["file"].as_str().unwrap();
                    assert!(f.contains(p["color"].as_str().unwrap()), "{f}");
                    assert!(out.join(f).exists());
                }
            }
        }
    }
}

#[test]
fn neighbours_differ_and_a_small_palette_is_an_error() {
    let (_, s) = run_cut_on(
        "demo:torus?segments=32",
        "nd",
        "m.3mf",
        &[
            "--radial",
            "z:6",
            "--palette",
            "bauhaus",
            "--rule",
            "neighbors-differ",
            "--no-preview",
        ],
    );
    let pieces = s["pieces"].as_array().unwrap();
    for p in pieces {
        for n in p["neighbors"].as_array().unwrap() {
            let q = &pieces[n.as_u64().unwrap() as usize - 1];
            assert_ne!(
                p["color_hex"], q["color_hex"],
                "pieces {} and {}",
                p["id"], q["id"]
            );
        }
    }
    let dir = tempdir("nd-small");
    let out = dir.join("m.3mf").display().to_string();
    let o = tessera(&[
        "cut",
        "demo:vase?segments=32",
        "--slabs",
        "z:4",
        "--palette",
        "#ff0000",
        "--rule",
        "neighbors-differ",
        "-o",
        &out,
        "--quiet",
    ]);
    assert_eq!(o.status.code(), Some(2));
    // Four stacked slabs need two colours; the palette has one.
    assert!(stderr(&o).contains('2'), "{}", stderr(&o));
}

#[test]
fn plates_stay_on_the_bed() {
    let (_, s) = run_cut(
        "plates",
        "folder",
        &[
            "--layout",
            "plates",
            "--bed",
            "120,120,100",
            "--palette",
            "pastel",
        ],
    );
    for p in s["pieces"].as_array().unwrap() {
        let (a, b) = (&p["placed_bbox"]["min"], &p["placed_bbox"]["max"]);
        assert!(
            a[2].as_f64().unwrap().abs() < 1e-6,
            "piece {} does not rest on z=0",
            p["id"]
        );
        for k in 0..2 {
            assert!(a[k].as_f64().unwrap() >= -1e-9);
            assert!(b[k].as_f64().unwrap() <= 120.0 + 1e-9);
        }
    }
    assert!(!s["layout"]["plates"].as_array().unwrap().is_empty());
}

#[test]
fn recipes_run_and_round_trip() {
    let dir = tempdir("recipe");
    let recipe = dir.join("r.toml");
    let out = dir.join("a.3mf");
    let o = tessera(&[
        "cut",
        "demo:torus?segments=24",
        "--radial",
        "z:4",
        "--palette",
        "ocean",
        "-o",
        &out.display().to_string(),
        "--save-recipe",
        &recipe.display().to_string(),
        "--json",
        "--quiet",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let first: Value = serde_json::from_str(&stdout(&o)).unwrap();
    assert!(dir.join("a.preview.png").exists() && dir.join("a.assembly.png").exists());
    let out2 = dir.join("b.3mf");
    let o = tessera(&[
        "run",
        &recipe.display().to_string(),
        "-o",
        &out2.display().to_string(),
        "--json",
        "--quiet",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let second: Value = serde_json::from_str(&stdout(&o)).unwrap();
    assert_eq!(first["pieces"], second["pieces"]);
    // Unknown keys are errors naming the key.
    let bad = dir.join("bad.toml");
    std::fs::write(
        &bad,
        "[input]\nmesh = \"demo:cube\"\n[[cut]]\nslabs = \"z:2\"\n[paint]\ncolour = \"red\"\n",
    )
    .unwrap();
    let o = tessera(&["run", &bad.display().to_string()]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("colour"), "{}", stderr(&o));
}

#[test]
fn examples_parse() {
    let ex = std::path::Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/../../examples"));
    let mut n = 0;
    for e in std::fs::read_dir(ex).unwrap() {
        let p = e.unwrap().path();
        if p.extension().is_some_and(|x| x == "toml") {
            let r = tessera_design::Recipe::from_file(&p).unwrap();
            r.validate().unwrap();
            // every example makes something: a cut, or a hollow-out (one solid, no cut)
            assert!(
                !r.cut_sets().unwrap().is_empty() || r.hollow.is_some(),
                "{} neither cuts nor hollows",
                p.display()
            );
            n += 1;
        }
    }
    assert!(n >= 3);
}

#[test]
fn render_writes_a_png_of_the_asked_size() {
    let dir = tempdir("render");
    let out = dir.join("p.png");
    let o = tessera(&[
        "render",
        "demo:sphere?segments=24",
        "-o",
        &out.display().to_string(),
        "--size",
        "320x200",
        "--view",
        "top",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let bytes = std::fs::read(&out).unwrap();
    assert_eq!(&bytes[1..4], b"PNG");
    let w = u32::from_be_bytes([bytes[16], bytes[17], bytes[18], bytes[19]]);
    let h = u32::from_be_bytes([bytes[20], bytes[21], bytes[22], bytes[23]]);
    assert_eq!((w, h), (320, 200));
    let o = tessera(&[
        "render",
        "demo:sphere",
        "-o",
        &out.display().to_string(),
        "--view",
        "sideways",
    ]);
    assert_eq!(o.status.code(), Some(2));
}
