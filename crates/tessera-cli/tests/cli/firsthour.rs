//! What a new user meets first (issue 14): the slicer choice, `tessera info` on our own
//! multi-part 3MF, `tessera render` of a 3MF and its image format.

use super::common::*;
use serde_json::Value;
use tessera_io::threemf::read_3mf_parts;

fn cut_vase(dir: &std::path::Path, name: &str, extra: &[&str]) -> std::path::PathBuf {
    let out = dir.join(name);
    let o_s = out.display().to_string();
    let mut args = vec![
        "cut",
        "demo:vase?segments=32",
        "--slabs",
        "z:4",
        "--palette",
        "red,#1b3a6b,#f2c14e",
        "-o",
        &o_s,
        "--quiet",
        "--no-preview",
    ];
    args.extend_from_slice(extra);
    let o = tessera(&args);
    assert!(o.status.success(), "{extra:?}: {}", stderr(&o));
    out
}

#[test]
fn the_default_3mf_is_one_object_of_parts_with_extruders_and_slicer_picks_the_layout() {
    // The bug: the default 3MF was the standard flavour, which PrusaSlicer loads as loose
    // objects without extruders (one colour).
    let dir = tempdir("slicer-default");
    let def = cut_vase(&dir, "d.3mf", &[]);
    let parts = read_3mf_parts(&std::fs::read(&def).unwrap()).unwrap();
    assert_eq!(parts.len(), 4);
    // PrusaSlicer's layout: one mesh object whose volumes carry the extruders.
    assert!(parts.iter().all(|p| p.object_id == parts[0].object_id));
    let ex: Vec<Option<u32>> = parts.iter().map(|p| p.extruder).collect();
    assert_eq!(ex, [Some(1), Some(2), Some(3), Some(1)]);

    let cura = cut_vase(&dir, "c.3mf", &["--slicer", "cura"]);
    let parts = read_3mf_parts(&std::fs::read(&cura).unwrap()).unwrap();
    assert_eq!(parts.len(), 4);
    // Components layout: one mesh object per part.
    assert!(parts.iter().any(|p| p.object_id != parts[0].object_id));
    let ex: Vec<Option<u32>> = parts.iter().map(|p| p.extruder).collect();
    assert_eq!(ex, [Some(1), Some(2), Some(3), Some(1)]);

    let o = tessera(&[
        "cut",
        "demo:cube",
        "--slabs",
        "z:2",
        "--slicer",
        "simplify3d",
        "-o",
        &dir.join("x.3mf").display().to_string(),
    ]);
    assert!(!o.status.success());
    assert!(
        stderr(&o).contains("prusa, bambu, orca, cura, generic"),
        "{}",
        stderr(&o)
    );
}

#[test]
fn info_on_our_multi_part_3mf_reports_each_part_closed() {
    // The bug: `tessera info examples/out/vase.3mf` merged the parts and reported
    // "closed no, non-manifold edges 8192".
    let dir = tempdir("info-parts");
    for flavor in ["universal", "standard"] {
        let f = cut_vase(&dir, &format!("{flavor}.3mf"), &["--flavor", flavor]);
        let fs = f.display().to_string();
        let o = tessera(&["info", &fs, "--json"]);
        assert!(o.status.success(), "{}", stderr(&o));
        let v: Value = serde_json::from_str(&stdout(&o)).unwrap();
        let r = &v[0];
        assert_eq!(r["closed"], true, "{flavor}: {r}");
        assert_eq!(r["oriented"], true, "{flavor}: {r}");
        assert_eq!(r["solid"], true, "{flavor}: {r}");
        assert_eq!(r["nonmanifold_edges"], 0, "{flavor}");
        let parts = r["parts"].as_array().unwrap();
        assert_eq!(parts.len(), 4);
        for p in parts {
            assert_eq!(p["closed"], true, "{p}");
            assert!(p["volume"].as_f64().unwrap() > 0.0);
        }
        let total: f64 = parts.iter().map(|p| p["volume"].as_f64().unwrap()).sum();
        assert!((total - r["volume"].as_f64().unwrap()).abs() < 1e-6);
        let o = tessera(&["info", &fs]);
        let text = stdout(&o);
        assert!(text.contains("parts (4):"), "{text}");
        assert!(!text.contains("NOT closed"), "{text}");
    }
}

#[test]
fn render_uses_a_3mfs_colours_and_refuses_other_image_formats() {
    let dir = tempdir("render-3mf");
    let f = cut_vase(&dir, "v.3mf", &[]);
    let fs = f.display().to_string();
    // The bug: `-o pic.jpg` wrote PNG bytes into a .jpg.
    let jpg = dir.join("pic.jpg");
    let o = tessera(&["render", &fs, "-o", &jpg.display().to_string()]);
    assert!(!o.status.success());
    assert!(stderr(&o).contains(".png"), "{}", stderr(&o));
    assert!(!jpg.exists());
    // The bug: render of a Tessera 3MF drew it in one default colour.
    let png_path = dir.join("pic.png");
    let o = tessera(&[
        "render",
        &fs,
        "-o",
        &png_path.display().to_string(),
        "--size",
        "320x240",
        "--quiet",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let dec = png::Decoder::new(std::fs::File::open(&png_path).unwrap());
    let mut reader = dec.read_info().unwrap();
    let mut buf = vec![0; reader.output_buffer_size()];
    let info = reader.next_frame(&mut buf).unwrap();
    let ch = info.color_type.samples();
    let px: Vec<&[u8]> = buf[..info.buffer_size()].chunks(ch).collect();
    // red pieces (the palette's first colour) and blue ones (#1b3a6b) are both drawn
    let reddish = px
        .iter()
        .filter(|p| p[0] > 120 && p[1] < 60 && p[2] < 60)
        .count();
    let bluish = px
        .iter()
        .filter(|p| u16::from(p[2]) > u16::from(p[0]) + 30 && p[2] > 60 && p[1] < p[2])
        .count();
    assert!(
        reddish > 100 && bluish > 100,
        "red {reddish}, blue {bluish}"
    );
}

#[test]
fn without_a_palette_a_many_piece_cut_keeps_to_four_filaments() {
    // The bug: a 32-piece cut without --palette cycled 10 colours (10 filaments).
    let dir = tempdir("budget");
    let out = dir.join("t.3mf");
    let o = tessera(&[
        "cut",
        "demo:totem",
        "--radial",
        "z:4",
        "--slabs",
        "z:8",
        "-o",
        &out.display().to_string(),
        "--json",
        "--quiet",
        "--no-preview",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let s: Value = serde_json::from_str(&stdout(&o)).unwrap();
    let pieces = s["pieces"].as_array().unwrap();
    assert_eq!(pieces.len(), 32);
    let colours: std::collections::BTreeSet<&str> = pieces
        .iter()
        .map(|p| p["color"].as_str().unwrap())
        .collect();
    assert!(colours.len() <= 4, "{colours:?}");
    // and neighbours still differ
    for p in pieces {
        for n in p["neighbors"].as_array().unwrap() {
            let q = &pieces[n.as_u64().unwrap() as usize - 1];
            assert_ne!(p["color"], q["color"], "pieces {} and {}", p["id"], q["id"]);
        }
    }
    // --max-colors lowers the budget; a palette given explicitly is cycled as asked.
    let o = tessera(&[
        "cut",
        "demo:totem",
        "--slabs",
        "z:6",
        "--max-colors",
        "2",
        "-o",
        &dir.join("m.3mf").display().to_string(),
        "--json",
        "--quiet",
        "--no-preview",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let s: Value = serde_json::from_str(&stdout(&o)).unwrap();
    let colours: std::collections::BTreeSet<&str> = s["pieces"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| p["color"].as_str().unwrap())
        .collect();
    assert_eq!(colours.len(), 2, "{colours:?}");
}
