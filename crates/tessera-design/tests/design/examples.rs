//! Every recipe in `examples/` parses, validates and round-trips.

use std::path::Path;
use tessera_design::{OutputFormat, Recipe};

fn examples_dir() -> std::path::PathBuf {
    Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/../../examples")).to_path_buf()
}

#[test]
fn all_examples_parse_validate_and_round_trip() {
    let mut n = 0;
    let mut names = Vec::new();
    for e in std::fs::read_dir(examples_dir()).unwrap() {
        let path = e.unwrap().path();
        if path.extension().and_then(|x| x.to_str()) != Some("toml") {
            continue;
        }
        let r = Recipe::from_file(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        r.validate().unwrap();
        // Every example's cutting sets parse (planar and curved).
        r.cut_sets()
            .unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        assert!(r.output_path().starts_with(examples_dir()));
        let text = r.to_toml_string().unwrap();
        let back = Recipe::from_toml_str(&text, &r.base_dir).unwrap();
        assert_eq!(back, r, "{}", path.display());
        names.push(path.file_name().unwrap().to_string_lossy().to_string());
        n += 1;
    }
    names.sort();
    assert_eq!(
        names,
        [
            "grid-small-printer.toml",
            "sphere-bands.toml",
            "totem-wave.toml",
            "totem.toml",
            "vase-rings.toml",
            "vase.toml",
            "voronoi-lamp.toml",
            "voronoi-totem.toml",
            "voronoi-vase-hollow.toml"
        ]
    );
    assert_eq!(n, 9);
}

#[test]
fn the_hollow_vase_example_has_its_hollow_out() {
    let r = Recipe::from_file(examples_dir().join("voronoi-vase-hollow.toml")).unwrap();
    let h = r.hollow_spec().unwrap().expect("a [hollow] table");
    assert_eq!((h.voronoi.count, h.rib, h.keep.len()), (60, 2.0, 2));
    assert!(r.cut_sets().unwrap().is_empty());
    // a bad value names the key
    let bad = Recipe::from_toml_str(
        "[input]\nmesh = \"demo:vase\"\n[hollow]\nvoronoi = \"keep=z\"\n",
        ".",
    )
    .unwrap_err()
    .to_string();
    assert!(
        bad.contains("hollow.voronoi") && bad.contains("keep"),
        "{bad}"
    );
}

#[test]
fn example_formats() {
    let r = Recipe::from_file(examples_dir().join("grid-small-printer.toml")).unwrap();
    assert_eq!(r.output_format(), OutputFormat::Folder);
    let r = Recipe::from_file(examples_dir().join("vase.toml")).unwrap();
    assert_eq!(r.output_format(), OutputFormat::ThreeMf);
}

#[test]
fn missing_file_is_named() {
    let e = Recipe::from_file("/nonexistent/x.toml")
        .unwrap_err()
        .to_string();
    assert!(e.contains("/nonexistent/x.toml"), "{e}");
}
