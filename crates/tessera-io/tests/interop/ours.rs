//! Our writers read back by our readers, and the 3MF reference corpus read by our reader.

use std::path::Path;

use tessera_io::colored::{write_obj_mtl, write_ply_colored, ColoredPart};
use tessera_io::glb::{glb_bytes, write_glb};
use tessera_io::threemf::{read_3mf, read_3mf_parts, write_3mf, write_3mf_to_vec, Flavor};
use tessera_mesh::Mesh;

use crate::models::*;

fn assert_same_triangles(got: &Mesh, want: &Mesh, shift: [f64; 3], what: &str) {
    assert_eq!(got.triangles.len(), want.triangles.len(), "{what}");
    for t in 0..want.triangles.len() {
        let g = got.corners(t);
        let w = want.corners(t);
        for k in 0..3 {
            for c in 0..3 {
                let e = f64::from(w[k][c] as f32) + f64::from(shift[c] as f32);
                assert!(
                    (g[k][c] - e).abs() <= 1e-5 * (1.0 + e.abs()),
                    "{what}: triangle {t} corner {k}: {:?} vs {:?} + {shift:?}",
                    g[k],
                    w[k]
                );
            }
        }
    }
}

#[test]
fn threemf_round_trip_both_flavours() {
    for parts in [three_parts(), four_slabs(), demo_parts()] {
        let shift = expected_placement(&parts);
        for flavor in [Flavor::Standard, Flavor::Prusa] {
            let dir = out_dir("ours");
            let path = dir.join(format!("rt_{}_{}.3mf", parts.len(), flavor.name()));
            write_3mf(&path, &parts, flavor, "round trip").unwrap();
            let bytes = std::fs::read(&path).unwrap();
            // The single mesh: face tags group the triangles by part.
            let mesh = read_3mf(&bytes).unwrap();
            let tags = mesh.face_tags.clone().unwrap();
            let mut first = 0;
            for (i, p) in parts.iter().enumerate() {
                let n = p.mesh.triangles.len();
                assert!(tags[first..first + n].iter().all(|&t| t == i as u32));
                first += n;
            }
            assert_eq!(first, mesh.triangles.len());
            // The parts with their metadata.
            let back = read_3mf_parts(&bytes).unwrap();
            assert_eq!(back.len(), parts.len(), "{flavor:?}");
            for (a, b) in parts.iter().zip(&back) {
                let what = format!("{flavor:?} {}", a.name);
                assert_same_triangles(&b.mesh, &a.mesh, shift, &what);
                assert_eq!(b.name, a.name, "{what}");
                assert_eq!(b.color, Some(a.color), "{what}");
                assert_eq!(
                    b.color_name.as_deref(),
                    Some(a.color_name.as_str()),
                    "{what}"
                );
                assert_eq!(b.extruder, Some(a.slot), "{what}");
                assert!((b.mesh.volume() - a.mesh.volume()).abs() < 1e-3 * a.mesh.volume());
            }
            // Placement: positive octant, resting on z = 0.
            let bb = mesh.bbox();
            assert!(bb.min.iter().all(|&c| c > -1e-6), "{:?}", bb.min);
            assert!(bb.min[2].abs() < 1e-6);
        }
    }
}

#[test]
fn threemf_writer_is_deterministic_and_rejects_bad_input() {
    let parts = three_parts();
    let a = write_3mf_to_vec(&parts, Flavor::Standard, "t").unwrap();
    let b = write_3mf_to_vec(&parts, Flavor::Standard, "t").unwrap();
    assert_eq!(a, b);
    let mut bad = parts.clone();
    bad[1].slot = 0;
    assert!(write_3mf_to_vec(&bad, Flavor::Prusa, "t").is_err());
    let mut bad = parts.clone();
    bad[2].mesh.triangles.clear();
    assert!(write_3mf_to_vec(&bad, Flavor::Standard, "t").is_err());
    assert!(write_3mf_to_vec(&[], Flavor::Standard, "t").is_err());
    // A failed write leaves an existing file alone.
    let path = out_dir("ours").join("keep.3mf");
    std::fs::write(&path, b"old").unwrap();
    assert!(write_3mf(&path, &bad, Flavor::Standard, "t").is_err());
    assert_eq!(std::fs::read(&path).unwrap(), b"old");
}

#[test]
fn threemf_names_and_titles_are_escaped() {
    let mut parts = four_slabs();
    parts[0].name = "a<b>&\"c\"\n'd'".into();
    parts[1].color_name = "Blau & Weiß <matt>".into();
    let bytes = write_3mf_to_vec(&parts, Flavor::Standard, "T & <t>").unwrap();
    let back = read_3mf_parts(&bytes).unwrap();
    assert_eq!(back[0].name, parts[0].name);
    assert_eq!(back[1].color_name.as_deref(), Some("Blau & Weiß <matt>"));
    let bytes = write_3mf_to_vec(&parts, Flavor::Prusa, "T & <t>").unwrap();
    assert_eq!(read_3mf_parts(&bytes).unwrap()[0].name, parts[0].name);
}

fn all_3mf(dir: &Path, out: &mut Vec<std::path::PathBuf>) {
    let Ok(rd) = std::fs::read_dir(dir) else {
        return;
    };
    for e in rd.flatten() {
        let p = e.path();
        if p.is_dir() {
            all_3mf(&p, out);
        } else if p.extension().is_some_and(|x| x == "3mf") {
            out.push(p);
        }
    }
}

/// Files of the corpus that are not expected to load: the must-fail sets, our negative
/// cases, and two lib3mf reader tests that break the spec (decimal comma; a duplicated
/// attribute, which is not well-formed XML).
fn expected_to_fail(p: &Path) -> bool {
    let s = p.to_string_lossy();
    s.contains("MUSTFAIL")
        || s.contains("/neg_")
        || s.contains("N_XXX_0422_01")
        || s.contains("GEN-C-ADA-COMPONENT-TRANSFORM-0")
}

#[test]
#[cfg_attr(
    tessera_missing_corpus,
    ignore = "needs ../shared/corpus beside the repo (see tools/probe)"
)]
fn corpus_files_load_or_fail_cleanly() {
    let mut files = Vec::new();
    all_3mf(&corpus(""), &mut files);
    files.sort();
    assert!(
        files.len() > 80,
        "corpus not found: {}",
        corpus("").display()
    );
    let mut loaded = 0;
    for f in &files {
        let bytes = std::fs::read(f).unwrap();
        let r = std::panic::catch_unwind(|| read_3mf_parts(&bytes));
        let Ok(r) = r else {
            panic!("read_3mf panicked on {}", f.display());
        };
        let rel = f
            .strip_prefix(corpus(""))
            .unwrap_or(f)
            .display()
            .to_string();
        match (&r, expected_to_fail(f)) {
            (Ok(parts), false) => {
                let nt: usize = parts.iter().map(|p| p.mesh.triangles.len()).sum();
                assert!(nt > 0, "{rel}");
                for p in parts {
                    p.mesh.validate().unwrap();
                }
                loaded += 1;
            }
            (Err(e), false) => panic!("{rel} should load: {e}"),
            (_, true) => eprintln!(
                "{rel}: {}",
                r.err().map_or("read".into(), |e| e.to_string())
            ),
        }
    }
    assert!(loaded >= 45, "{loaded}");
    for neg in [
        "handmade/neg_missing_object.3mf",
        "handmade/neg_prusa_bad_range.3mf",
    ] {
        assert!(
            read_3mf(&std::fs::read(corpus(neg)).unwrap()).is_err(),
            "{neg}"
        );
    }
}

#[test]
#[cfg_attr(
    tessera_missing_corpus,
    ignore = "needs ../shared/corpus beside the repo (see tools/probe)"
)]
fn corpus_layouts_read_as_the_slicers_do() {
    // The PrusaSlicer layout: one mesh object, 4 volumes → 4 parts with extruders 1,2,1,3.
    let bytes = std::fs::read(corpus("handmade/assembly_prusa.3mf")).unwrap();
    let prusa = read_3mf_parts(&bytes).unwrap();
    let names: Vec<_> = prusa.iter().map(|p| p.name.as_str()).collect();
    assert_eq!(names, ["slab_0", "slab_1", "slab_2", "slab_3"]);
    let ex: Vec<_> = prusa.iter().map(|p| p.extruder).collect();
    assert_eq!(ex, [Some(1), Some(2), Some(1), Some(3)]);
    assert_eq!(prusa[1].color, Some([0xF2, 0xF2, 0xF2]));
    assert_eq!(prusa[3].color_name.as_deref(), Some("Blue PLA"));
    // The standard layout reads the same, with the build item's translation applied.
    let bytes = std::fs::read(corpus("handmade/assembly_standard.3mf")).unwrap();
    let std_parts = read_3mf_parts(&bytes).unwrap();
    assert_eq!(std_parts.len(), 4);
    for (a, b) in prusa.iter().zip(&std_parts) {
        assert_eq!(a.name, b.name);
        assert_eq!(a.extruder, b.extruder);
        assert_eq!(a.color, b.color);
        assert_eq!(corners(&a.mesh), corners(&b.mesh));
    }
    let bb = std_parts[0].mesh.bbox();
    assert_eq!((bb.min, bb.max), ([90.0, 90.0, 0.0], [110.0, 110.0, 7.5]));
    // 3MF 0.9 (2013 namespace) colours through <material colorid>.
    let bytes = std::fs::read(corpus(
        "lib3mf-tests/CPP_UnitTests/3mfbase2_material093.3mf",
    ))
    .unwrap();
    let old = read_3mf_parts(&bytes).unwrap();
    assert_eq!(old[0].color, Some([0x79, 0xBC, 0x53]));
    assert_eq!(old[0].color_name.as_deref(), Some("Green"));
    // Bambu's own layout: meshes in another model part through p:path.
    let bytes = std::fs::read(corpus("handmade/bambu_production_layout.3mf")).unwrap();
    let bambu = read_3mf_parts(&bytes).unwrap();
    assert_eq!(bambu.len(), 4);
    assert!(bambu.iter().all(|p| p.mesh.triangles.len() == 12));
}

#[test]
#[cfg_attr(
    tessera_missing_corpus,
    ignore = "needs ../shared/corpus beside the repo (see tools/probe)"
)]
fn corpus_components_and_build_transforms() {
    // WagonWithWheels: item 1 = components (body scaled 0.5 in z + 4 rotated wheels), item 2 =
    // a wheel flipped upside down by a rotation. Five instances of the 56-triangle wheel
    // and one 96-triangle body.
    let bytes = std::fs::read(corpus("lib3mf-tests/BuildItems/WagonWithWheels.3mf")).unwrap();
    let parts = read_3mf_parts(&bytes).unwrap();
    let counts: Vec<_> = parts.iter().map(|p| p.mesh.triangles.len()).collect();
    assert_eq!(counts, [96, 56, 56, 56, 56, 56]);
    // The body: local bbox (0,0,0)-(250,100,100), z scaled by 0.5, then translated.
    let b = parts[0].mesh.bbox();
    let want_min = [
        36.215_301_513_671_875,
        37.143_901_824_951_17,
        15.418_000_221_252_441,
    ];
    for k in 0..3 {
        assert!((b.min[k] - want_min[k]).abs() < 1e-5, "{:?}", b.min);
    }
    assert!((b.size()[2] - 50.0).abs() < 1e-9);
    // Rigid transforms keep volume; every instance is outward-facing.
    let wheel = parts[1].mesh.volume();
    for p in &parts[1..] {
        assert!((p.mesh.volume() - wheel).abs() < 1e-6 * wheel.abs());
        assert!(p.mesh.volume() > 0.0);
    }
    assert!(parts[0].mesh.volume() > 0.0);
}

#[test]
fn mirrored_instances_stay_outward() {
    // A components object with a mirroring transform: the reader flips the winding.
    let parts = four_slabs();
    let bytes = write_3mf_to_vec(&parts[..1], Flavor::Standard, "m").unwrap();
    let mut zip = zip::ZipArchive::new(std::io::Cursor::new(&bytes[..])).unwrap();
    let mut model = String::new();
    std::io::Read::read_to_string(&mut zip.by_name("3D/3dmodel.model").unwrap(), &mut model)
        .unwrap();
    let model = model.replace(
        "<component objectid=\"2\"/>",
        "<component objectid=\"2\" transform=\"-1 0 0 0 1 0 0 0 1 0 0 0\"/>",
    );
    let mut out = zip::ZipWriter::new(std::io::Cursor::new(Vec::new()));
    let opts = zip::write::SimpleFileOptions::default();
    for name in ["[Content_Types].xml", "_rels/.rels"] {
        let mut s = Vec::new();
        std::io::Read::read_to_end(&mut zip.by_name(name).unwrap(), &mut s).unwrap();
        out.start_file(name, opts).unwrap();
        std::io::Write::write_all(&mut out, &s).unwrap();
    }
    out.start_file("3D/3dmodel.model", opts).unwrap();
    std::io::Write::write_all(&mut out, model.as_bytes()).unwrap();
    let bytes = out.finish().unwrap().into_inner();
    let m = read_3mf(&bytes).unwrap();
    assert!(m.bbox().max[0] <= -100.0 + 1e-9);
    assert!((m.volume() - parts[0].mesh.volume()).abs() < 1e-9);
}

#[test]
fn broken_packages_are_errors_not_panics() {
    let good = write_3mf_to_vec(&three_parts(), Flavor::Standard, "t").unwrap();
    assert!(read_3mf(b"").is_err());
    assert!(read_3mf(b"PK\x03\x04garbage").is_err());
    // Every truncation of a valid package fails cleanly (or, never, panics).
    for cut in (0..good.len()).step_by(good.len() / 97 + 1) {
        let _ = read_3mf(&good[..cut]);
    }
    // Corrupted bytes inside the deflated model.
    let mut bad = good.clone();
    for i in (200..bad.len()).step_by(61) {
        bad[i] ^= 0x5A;
    }
    let _ = read_3mf(&bad);
}

fn read_glb(bytes: &[u8]) -> (serde_json::Value, Vec<u8>) {
    assert_eq!(&bytes[0..4], b"glTF");
    let u32_at = |i: usize| u32::from_le_bytes(bytes[i..i + 4].try_into().unwrap()) as usize;
    assert_eq!(u32_at(4), 2);
    assert_eq!(u32_at(8), bytes.len());
    let jl = u32_at(12);
    assert_eq!(&bytes[16..20], b"JSON");
    assert_eq!(jl % 4, 0);
    let json: serde_json::Value = serde_json::from_slice(&bytes[20..20 + jl]).unwrap();
    let b0 = 20 + jl;
    let bl = u32_at(b0);
    assert_eq!(&bytes[b0 + 4..b0 + 8], b"BIN\0");
    assert_eq!(bl % 4, 0);
    (json, bytes[b0 + 8..b0 + 8 + bl].to_vec())
}

#[test]
fn glb_accessors_materials_and_nodes() {
    let parts = three_parts();
    let path = out_dir("ours").join("three.glb");
    write_glb(&path, &parts).unwrap();
    let bytes = std::fs::read(&path).unwrap();
    assert_eq!(bytes, glb_bytes(&parts).unwrap());
    let (j, bin) = read_glb(&bytes);
    assert_eq!(j["asset"]["version"], "2.0");
    assert_eq!(
        j["buffers"][0]["byteLength"].as_u64().unwrap() as usize,
        bin.len()
    );
    let nodes = j["nodes"].as_array().unwrap();
    assert_eq!(nodes.len(), parts.len() + 1);
    // Root: Z-up millimetres to Y-up metres.
    let m: Vec<f64> = nodes[0]["matrix"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_f64().unwrap())
        .collect();
    // Column-major: image of +z is +y, image of +y is -z.
    assert_eq!(&m[8..11], &[0.0, 0.001, 0.0]);
    assert_eq!(&m[4..7], &[0.0, 0.0, -0.001]);
    let mats = j["materials"].as_array().unwrap();
    assert_eq!(mats.len(), 3);
    for (i, p) in parts.iter().enumerate() {
        assert_eq!(nodes[i + 1]["name"], p.name.as_str());
        let mesh = &j["meshes"][nodes[i + 1]["mesh"].as_u64().unwrap() as usize];
        let prim = &mesh["primitives"][0];
        let mat = &mats[prim["material"].as_u64().unwrap() as usize];
        assert_eq!(mat["name"], p.color_name.as_str());
        let f = mat["pbrMetallicRoughness"]["baseColorFactor"]
            .as_array()
            .unwrap();
        for c in 0..3 {
            let srgb = f64::from(p.color[c]) / 255.0;
            let lin = if srgb <= 0.04045 {
                srgb / 12.92
            } else {
                ((srgb + 0.055) / 1.055).powf(2.4)
            };
            assert!((f[c].as_f64().unwrap() - lin).abs() < 1e-6);
        }
        let pa = &j["accessors"][prim["attributes"]["POSITION"].as_u64().unwrap() as usize];
        let ia = &j["accessors"][prim["indices"].as_u64().unwrap() as usize];
        assert_eq!(
            ia["count"].as_u64().unwrap() as usize,
            3 * p.mesh.triangles.len()
        );
        let nv = pa["count"].as_u64().unwrap() as usize;
        assert_eq!(nv, p.mesh.positions.len()); // all vertices used by the test meshes
                                                // min/max agree with the stored floats.
        let view = &j["bufferViews"][pa["bufferView"].as_u64().unwrap() as usize];
        let off = view["byteOffset"].as_u64().unwrap() as usize;
        assert_eq!(off % 4, 0);
        let mut lo = [f32::INFINITY; 3];
        let mut hi = [f32::NEG_INFINITY; 3];
        for v in 0..nv {
            for c in 0..3 {
                let i = off + 12 * v + 4 * c;
                let x = f32::from_le_bytes(bin[i..i + 4].try_into().unwrap());
                lo[c] = lo[c].min(x);
                hi[c] = hi[c].max(x);
            }
        }
        for c in 0..3 {
            assert_eq!(pa["min"][c].as_f64().unwrap(), f64::from(lo[c]));
            assert_eq!(pa["max"][c].as_f64().unwrap(), f64::from(hi[c]));
        }
        let bb = p.mesh.bbox();
        assert!((f64::from(lo[0]) - bb.min[0]).abs() < 1e-5);
        // Indices stay inside the part's vertex block.
        let iv = &j["bufferViews"][ia["bufferView"].as_u64().unwrap() as usize];
        let ioff = iv["byteOffset"].as_u64().unwrap() as usize;
        for k in 0..3 * p.mesh.triangles.len() {
            let i = ioff + 4 * k;
            assert!((u32::from_le_bytes(bin[i..i + 4].try_into().unwrap()) as usize) < nv);
        }
    }
}

#[test]
fn obj_mtl_read_back_by_the_obj_reader() {
    let parts = three_parts();
    let dir = out_dir("ours");
    let obj = dir.join("three.obj");
    write_obj_mtl(&obj, &parts).unwrap();
    let loaded = tessera_io::read_path(&obj).unwrap();
    let total: usize = parts.iter().map(|p| p.mesh.triangles.len()).sum();
    assert_eq!(loaded.mesh.triangles.len(), total);
    // Groups become face tags: one tag per part, in order.
    if let Some(tags) = &loaded.mesh.face_tags {
        let mut first = 0;
        for p in &parts {
            let n = p.mesh.triangles.len();
            assert!(tags[first..first + n].iter().all(|&t| t == tags[first]));
            first += n;
        }
        assert_ne!(tags[0], tags[total - 1]);
    }
    assert_same_triangles(
        &loaded.mesh.submesh(&(0..12).collect::<Vec<_>>()),
        &parts[0].mesh,
        [0.0; 3],
        "obj part 0",
    );
    let mtl = std::fs::read_to_string(dir.join("three.mtl")).unwrap();
    let text = std::fs::read_to_string(&obj).unwrap();
    for p in &parts {
        let mat = p.color_name.replace(' ', "_");
        assert!(mtl.contains(&format!("newmtl {mat}\n")));
        assert!(text.contains(&format!("usemtl {mat}\n")));
        let kd = format!(
            "Kd {} {} {}",
            f32::from(p.color[0]) / 255.0,
            f32::from(p.color[1]) / 255.0,
            f32::from(p.color[2]) / 255.0
        );
        assert!(mtl.contains(&kd), "{kd}");
    }
}

#[test]
fn colored_ply_read_back_by_the_ply_reader() {
    let parts: Vec<ColoredPart> = three_parts();
    let path = out_dir("ours").join("three.ply");
    write_ply_colored(&path, &parts).unwrap();
    let loaded = tessera_io::read_path(&path).unwrap();
    let total: usize = parts.iter().map(|p| p.mesh.triangles.len()).sum();
    assert_eq!(loaded.mesh.triangles.len(), total);
    // Face colours: parse the binary body ourselves (the mesh reader keeps geometry only).
    let bytes = std::fs::read(&path).unwrap();
    let end = bytes
        .windows(11)
        .position(|w| w == b"end_header\n")
        .unwrap()
        + 11;
    let nv: usize = parts.iter().map(|p| p.mesh.positions.len()).sum();
    let mut at = end + 12 * nv;
    for p in &parts {
        for _ in 0..p.mesh.triangles.len() {
            assert_eq!(bytes[at], 3);
            assert_eq!(&bytes[at + 13..at + 16], &p.color);
            at += 16;
        }
    }
    assert_eq!(at, bytes.len());
    assert_same_triangles(
        &loaded.mesh.submesh(&(0..12).collect::<Vec<_>>()),
        &parts[0].mesh,
        [0.0; 3],
        "ply part 0",
    );
}
