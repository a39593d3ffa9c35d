//! Unit tests of the 3MF writer and reader.

use super::*;
use crate::colored::ColoredPart;
use tessera_mesh::Mesh;

/// A closed axis-aligned box from `lo` to `hi` (12 triangles, outward).
pub(crate) fn boxed(lo: [f64; 3], hi: [f64; 3]) -> Mesh {
    let p = |i: usize| {
        [
            if i & 1 == 0 { lo[0] } else { hi[0] },
            if i & 2 == 0 { lo[1] } else { hi[1] },
            if i & 4 == 0 { lo[2] } else { hi[2] },
        ]
    };
    Mesh::new(
        (0..8).map(p).collect(),
        vec![
            [0, 2, 1],
            [1, 2, 3],
            [4, 5, 6],
            [5, 7, 6],
            [0, 1, 4],
            [1, 5, 4],
            [2, 6, 3],
            [3, 6, 7],
            [0, 4, 2],
            [2, 4, 6],
            [1, 3, 5],
            [3, 7, 5],
        ],
    )
}

/// Every triangle as its three corner positions rounded to f32 (what a 3MF stores), in order.
pub(crate) fn corners(m: &Mesh) -> Vec<[[f32; 3]; 3]> {
    (0..m.triangles.len())
        .map(|t| m.corners(t).map(|p| p.map(|c| c as f32)))
        .collect()
}

fn parts() -> Vec<ColoredPart> {
    let c = [
        ([200, 16, 46], "Red PLA", 1),
        ([242, 242, 242], "White PLA", 2),
        ([0, 51, 160], "Blue PLA", 3),
    ];
    (0..4)
        .map(|i| {
            let (color, name, slot) = c[[0, 1, 0, 2][i]];
            ColoredPart {
                name: format!("slab_{i}"),
                mesh: boxed(
                    [0.0, 0.0, 7.5 * i as f64],
                    [20.0, 20.0, 7.5 * (i + 1) as f64],
                ),
                color,
                color_name: name.into(),
                slot,
            }
        })
        .collect()
}

#[test]
fn both_flavours_round_trip_parts_colours_and_extruders() {
    for flavor in [Flavor::Standard, Flavor::Prusa] {
        let ps = parts();
        let bytes = write_3mf_to_vec(&ps, flavor, "assembly").unwrap();
        let back = read_3mf_parts(&bytes).unwrap();
        assert_eq!(back.len(), ps.len(), "{flavor:?}");
        for (a, b) in ps.iter().zip(&back) {
            assert_eq!(b.name, a.name);
            assert_eq!(corners(&b.mesh), corners(&a.mesh), "{flavor:?} {}", a.name);
            assert_eq!(b.color, Some(a.color));
            assert_eq!(b.color_name.as_deref(), Some(a.color_name.as_str()));
            assert_eq!(b.extruder, Some(a.slot));
        }
    }
}

fn entry(bytes: &[u8], name: &str) -> String {
    let mut z = zip::ZipArchive::new(std::io::Cursor::new(bytes)).unwrap();
    let mut s = String::new();
    std::io::Read::read_to_string(&mut z.by_name(name).unwrap(), &mut s).unwrap();
    s
}

fn names(bytes: &[u8]) -> Vec<String> {
    let z = zip::ZipArchive::new(std::io::Cursor::new(bytes)).unwrap();
    z.file_names().map(str::to_string).collect()
}

#[test]
fn standard_package_follows_the_3mf_notes() {
    let bytes = write_3mf_to_vec(&parts(), Flavor::Standard, "assembly").unwrap();
    let mut n = names(&bytes);
    n.sort();
    assert_eq!(
        n,
        [
            "3D/3dmodel.model",
            "Metadata/model_settings.config",
            "[Content_Types].xml",
            "_rels/.rels"
        ]
    );
    let m = entry(&bytes, "3D/3dmodel.model");
    assert!(m.contains(r#"xmlns="http://schemas.microsoft.com/3dmanufacturing/core/2015/02""#));
    assert!(!m.contains("printable"));
    assert!(!m.contains("PrusaSlicer"));
    // Title before Application (Bambu scans text after Application for "PrusaSlicer").
    assert!(m.find("name=\"Title\"").unwrap() < m.find("name=\"Application\"").unwrap());
    // Groups before objects, referenced objects before the components object, 3 bases.
    assert!(m.find("<basematerials").unwrap() < m.find("<object").unwrap());
    assert_eq!(m.matches("<base ").count(), 3);
    assert!(m.contains(r##"<base name="White PLA" displaycolor="#F2F2F2FF"/>"##));
    assert!(m.contains(r#"<object id="5" type="model" name="slab_3" pid="1" pindex="2">"#));
    assert!(m.contains(r#"<metadata name="cura:extruder_nr">2</metadata>"#));
    assert!(m.find(r#"<object id="6""#).unwrap() > m.find(r#"<object id="5""#).unwrap());
    assert!(m.contains(r#"<item objectid="6" transform="1 0 0 0 1 0 0 0 1 0 0 0"/>"#));
    let s = entry(&bytes, "Metadata/model_settings.config");
    assert!(s.contains("<object id=\"6\">"));
    assert!(s.contains("<part id=\"5\" subtype=\"normal_part\">"));
    assert_eq!(s.matches("key=\"extruder\" value=\"1\"").count(), 3); // object + 2 parts
    let rels = entry(&bytes, "_rels/.rels");
    assert!(rels.contains(r#"Target="/3D/3dmodel.model""#));
    assert!(!entry(&bytes, "[Content_Types].xml").is_empty());
}

#[test]
fn prusa_package_has_contiguous_volumes() {
    let bytes = write_3mf_to_vec(&parts(), Flavor::Prusa, "assembly").unwrap();
    let m = entry(&bytes, "3D/3dmodel.model");
    assert_eq!(m.matches("<object ").count(), 1);
    assert!(m.contains(r#"<metadata name="slic3rpe:Version3mf">1</metadata>"#));
    // Part 1 (white) triangles carry their colour; part 0's colour is the object default.
    assert_eq!(m.matches(r#"pid="1" p1="1""#).count(), 12);
    assert_eq!(m.matches(r#"pid="1" p1="2""#).count(), 12);
    let c = entry(&bytes, "Metadata/Slic3r_PE_model.config");
    for (i, (a, b)) in [(0, 11), (12, 23), (24, 35), (36, 47)].iter().enumerate() {
        assert!(
            c.contains(&format!("<volume firstid=\"{a}\" lastid=\"{b}\">")),
            "{i}"
        );
    }
    assert!(c.contains("key=\"volume_type\" value=\"ModelPart\""));
}

#[test]
fn coordinates_round_trip_f32_and_placement_lifts_to_the_bed() {
    let mut ps = parts();
    for p in &mut ps {
        p.mesh.translate([0.1, -0.2, -3.3]); // not representable in binary
    }
    let bytes = write_3mf_to_vec(&ps, Flavor::Standard, "t").unwrap();
    let m = entry(&bytes, "3D/3dmodel.model");
    assert!(m.contains(r#"<vertex x="0.1" y="-0.2" z="-3.3"/>"#));
    assert!(m.contains(r#"transform="1 0 0 0 1 0 0 0 1 0 0.2 3.3""#));
    let back = read_3mf(&bytes).unwrap();
    let bb = back.bbox();
    assert!(bb.min[2].abs() < 1e-6 && (bb.min[1]).abs() < 1e-6);
}

#[test]
fn flavour_names_parse() {
    assert_eq!("standard".parse::<Flavor>(), Ok(Flavor::Standard));
    assert_eq!(" Prusa".parse::<Flavor>(), Ok(Flavor::Prusa));
    assert_eq!("universal".parse::<Flavor>(), Ok(Flavor::Universal));
    let e = "bambu".parse::<Flavor>().unwrap_err();
    assert!(e.contains("standard") && e.contains("universal"));
    assert_eq!(Flavor::default().name(), "universal");
    for s in Slicer::ALL {
        assert_eq!(s.name().parse::<Slicer>(), Ok(s));
    }
    assert_eq!("PrusaSlicer".parse::<Slicer>(), Ok(Slicer::Prusa));
    assert!("simplify3d".parse::<Slicer>().unwrap_err().contains("cura"));
    assert_eq!(Slicer::Prusa.flavor(), Flavor::Universal);
    assert_eq!(Slicer::Cura.flavor(), Flavor::Standard);
}

/// What Bambu Studio's and OrcaSlicer's `PrusaFileParser::check_3mf_from_prusa` decides:
/// no `3D/_rels/3dmodel.model.rels`, and after a `<metadata>` whose name contains
/// "Application", some character data containing "PrusaSlicer" (the flag is never reset).
fn routed_to_prusa_importer(bytes: &[u8]) -> bool {
    let mut z = zip::ZipArchive::new(std::io::Cursor::new(bytes)).unwrap();
    if z.by_name("3D/_rels/3dmodel.model.rels").is_ok() {
        return false;
    }
    let m = entry(bytes, "3D/3dmodel.model");
    let Some(at) = m.find("name=\"Application\"") else {
        return false;
    };
    // Character data only: the text between '>' and the next '<'.
    m[at..]
        .split('>')
        .filter_map(|t| t.split('<').next())
        .any(|t| t.contains("PrusaSlicer"))
}

#[test]
fn the_universal_file_routes_bambu_and_orca_to_their_prusaslicer_importer() {
    // The bug: the default file was the standard flavour, which PrusaSlicer loads as loose
    // objects without extruders, and the prusa flavour gave Bambu Studio / OrcaSlicer a single
    // part. The default is now PrusaSlicer's layout, routed so that Bambu Studio and
    // OrcaSlicer read it with the same (PrusaSlicer) importer.
    let u = write_3mf_to_vec(&parts(), Flavor::default(), "vase").unwrap();
    assert!(routed_to_prusa_importer(&u));
    let cfg = entry(&u, "Metadata/Slic3r_PE_model.config");
    assert_eq!(cfg.matches("<volume ").count(), 4);
    assert_eq!(
        cfg.matches("key=\"extruder\" value=").count(),
        5,
        "object + 4 volumes"
    );
    let m = entry(&u, "3D/3dmodel.model");
    // PrusaSlicer itself only parses a version from an Application starting "PrusaSlicer-".
    assert!(!m.contains(">PrusaSlicer-"));
    assert!(m.contains("slic3rpe:Version3mf\">1<"));
    // The standard flavour must not be routed (its parts come from model_settings.config).
    let s = write_3mf_to_vec(&parts(), Flavor::Standard, "vase PrusaSlicer").unwrap();
    assert!(!routed_to_prusa_importer(&s));
}

#[test]
fn slicer_hint_names_the_slicers_and_the_other_choice() {
    let u = slicer_hint(Flavor::Universal, "--slicer");
    assert!(
        u.contains("PrusaSlicer, Bambu Studio and OrcaSlicer"),
        "{u}"
    );
    assert!(u.ends_with("for Cura use --slicer cura"), "{u}");
    let s = slicer_hint(Flavor::Standard, "output.slicer =");
    assert!(s.contains("Bambu Studio, OrcaSlicer and Cura"), "{s}");
    assert!(
        s.ends_with("for PrusaSlicer use output.slicer = \"prusa\""),
        "{s}"
    );
}

/// Boxes in plate coordinates: `n` per plate, side by side, each plate starting at x = 10.
fn plate_parts(plates: usize, n: usize) -> (Vec<ColoredPart>, Vec<usize>) {
    let mut parts = Vec::new();
    let mut plate_of = Vec::new();
    for k in 0..plates {
        for j in 0..n {
            let x = 10.0 + 30.0 * j as f64;
            parts.push(ColoredPart {
                name: format!("p{k}_{j}"),
                mesh: boxed([x, 10.0, 0.0], [x + 20.0, 40.0, 15.0]),
                color: [[200, 16, 46], [0, 51, 160]][k % 2],
                color_name: ["red", "blue"][k % 2].into(),
                slot: 1 + (k % 2) as u32,
            });
            plate_of.push(k);
        }
    }
    (parts, plate_of)
}

#[test]
fn plates_are_separate_build_items_placed_apart_and_on_their_bed() {
    // The bug: `--layout plates` with a .3mf output superimposed every plate's pieces in one
    // object (all plates share plate coordinates).
    let bed = [100.0, 60.0];
    let (parts, plate_of) = plate_parts(3, 3);
    for flavor in [Flavor::Universal, Flavor::Standard] {
        let path = std::env::temp_dir().join(format!(
            "tessera-plates-{}-{}.3mf",
            flavor.name(),
            std::process::id()
        ));
        write_3mf_plates(&path, &parts, &plate_of, bed, flavor, "plates").unwrap();
        let bytes = std::fs::read(&path).unwrap();
        std::fs::remove_file(&path).unwrap();
        let back = read_3mf_parts(&bytes).unwrap();
        assert_eq!(back.len(), parts.len(), "{flavor:?}");
        let m = entry(&bytes, "3D/3dmodel.model");
        assert_eq!(m.matches("<item ").count(), parts.len(), "{flavor:?}");
        // Read back by name: which plate each part is on, and where it is.
        let boxes: Vec<(usize, tessera_mesh::Aabb)> = back
            .iter()
            .map(|p| {
                let i = parts.iter().position(|q| q.name == p.name).unwrap();
                (plate_of[i], p.mesh.bbox())
            })
            .collect();
        for (k, a) in &boxes {
            let o = plate_origin(*k, bed);
            for d in 0..2 {
                assert!(a.min[d] >= o[d] - 1e-4 && a.max[d] <= o[d] + bed[d] + 1e-4);
            }
            assert!(a.min[2].abs() < 1e-4);
            for (l, b) in &boxes {
                if k != l {
                    let apart = (0..2).any(|d| a.max[d] < b.min[d] || b.max[d] < a.min[d]);
                    assert!(apart, "{flavor:?}: plates {k} and {l} overlap");
                }
            }
        }
        if flavor == Flavor::Standard {
            let cfg = entry(&bytes, "Metadata/model_settings.config");
            assert_eq!(cfg.matches("<plate>").count(), 3);
            assert_eq!(cfg.matches("<model_instance>").count(), 9);
        } else {
            let cfg = entry(&bytes, "Metadata/Slic3r_PE_model.config");
            assert_eq!(cfg.matches("<object ").count(), 9);
        }
    }
    let mut bad = plate_of.clone();
    bad.pop();
    let path = std::env::temp_dir().join("tessera-never-written.3mf");
    assert!(write_3mf_plates(&path, &parts, &bad, bed, Flavor::Universal, "x").is_err());
}

#[test]
fn reader_errors_name_the_problem() {
    let ok = write_3mf_to_vec(&parts()[..1], Flavor::Standard, "t").unwrap();
    let m = entry(&ok, "3D/3dmodel.model");
    let with = |model: &str| {
        let mut out = zip::ZipWriter::new(std::io::Cursor::new(Vec::new()));
        let o = zip::write::SimpleFileOptions::default();
        out.start_file("_rels/.rels", o).unwrap();
        std::io::Write::write_all(&mut out, entry(&ok, "_rels/.rels").as_bytes()).unwrap();
        out.start_file("3D/3dmodel.model", o).unwrap();
        std::io::Write::write_all(&mut out, model.as_bytes()).unwrap();
        read_3mf(&out.finish().unwrap().into_inner())
            .unwrap_err()
            .to_string()
    };
    let e = with(&m.replace(r#"v3="1""#, r#"v3="99""#));
    assert!(e.contains("vertex 99"), "{e}");
    let e = with(&m.replacen(r#"<vertex x="0""#, r#"<vertex x="nan""#, 1));
    assert!(e.contains("\"nan\" is not a 3MF number"), "{e}");
    let e = with(&m.replace(
        r#"<component objectid="2"/>"#,
        r#"<component objectid="3"/>"#,
    ));
    assert!(e.contains("cycle"), "{e}");
    let e = with(&m.replace(r#"<item objectid="3""#, r#"<item objectid="9""#));
    assert!(e.contains("object 9"), "{e}");
    let e = with(&m.replace("</model>", ""));
    assert!(e.contains("unclosed"), "{e}");
    let e = with(&m.replace(
        r#"transform="1 0 0 0 1 0 0 0 1 0 0 0""#,
        r#"transform="1e308 0 0 0 1 0 0 0 1 0 0 0""#,
    ));
    assert!(e.contains("NaN or infinite"), "{e}");
}
