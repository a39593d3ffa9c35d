//! Write-then-read round trips are exact for every format, on fixed and random meshes, and
//! writing goes through the atomic path.

use proptest::prelude::*;
use tessera_io::{read_bytes, read_path, write_path, write_to, Format, Mesh, WriteOptions};

use crate::common::{corners_f32, temp_dir, tetra};

fn bytes_of(m: &Mesh, f: Format, ascii: bool) -> Vec<u8> {
    let mut v = Vec::new();
    write_to(&mut v, m, f, &WriteOptions { ascii }).expect("write");
    v
}

/// Exact for the f64 formats: same positions (bitwise) and triangles.
fn assert_exact(m: &Mesh, f: Format, ascii: bool, name: &str) {
    let l = read_bytes(&bytes_of(m, f, ascii), name).expect("read back");
    assert_eq!(l.mesh.triangles, m.triangles, "{name}");
    assert_eq!(l.mesh.positions.len(), m.positions.len(), "{name}");
    for (a, b) in l.mesh.positions.iter().zip(&m.positions) {
        for k in 0..3 {
            assert_eq!(a[k].to_bits(), b[k].to_bits(), "{name}: {a:?} vs {b:?}");
        }
    }
    assert_eq!(l.input_triangles, m.triangles.len());
}

/// STL stores f32: the corners read back equal the f32-rounded corners written.
fn assert_stl(m: &Mesh, ascii: bool) {
    let l = read_bytes(&bytes_of(m, Format::StlBinary, ascii), "x.stl").expect("read back");
    assert_eq!(l.format, if ascii { "STL-ascii" } else { "STL-binary" });
    assert_eq!(corners_f32(&l.mesh), corners_f32(m));
    for (t, c) in corners_f32(m).iter().enumerate() {
        let got = l.mesh.corners(t);
        for k in 0..3 {
            for j in 0..3 {
                assert_eq!(got[k][j].to_bits(), (c[k][j] as f64).to_bits());
            }
        }
    }
}

fn check_all(m: &Mesh) {
    assert_exact(m, Format::Obj, false, "x.obj");
    assert_exact(m, Format::Off, false, "x.off");
    assert_exact(m, Format::Ply, false, "x.ply");
    assert_exact(m, Format::Ply, true, "x.ply");
    assert_stl(m, false);
    assert_stl(m, true);
}

#[test]
fn fixed_meshes_round_trip() {
    check_all(&tetra());
    let mut m = tetra();
    m.positions[1] = [0.1, -1e-300, 1.0 / 3.0];
    m.positions[2] = [-0.0, 1e15, 123456.789];
    assert_exact(&m, Format::Obj, false, "x.obj");
    assert_exact(&m, Format::Ply, true, "x.ply");
    assert_exact(&m, Format::Off, false, "x.off");
}

#[test]
fn ply_formats_are_named() {
    let m = tetra();
    let l = read_bytes(&bytes_of(&m, Format::Ply, false), "x.ply").expect("ply");
    assert_eq!(l.format, "PLY-binary_little_endian");
    let l = read_bytes(&bytes_of(&m, Format::Ply, true), "x.ply").expect("ply");
    assert_eq!(l.format, "PLY-ascii");
}

#[test]
fn obj_face_tags_round_trip() {
    let mut m = tetra();
    m.face_tags = Some(vec![0, 0, 1, 2]);
    let l = read_bytes(&bytes_of(&m, Format::Obj, false), "x.obj").expect("obj");
    assert_eq!(l.mesh.face_tags, m.face_tags);
}

#[test]
fn write_path_picks_format_by_extension() {
    let d = temp_dir("write-path");
    let m = tetra();
    for (name, fmt) in [
        ("a.stl", "STL-binary"),
        ("b.STL", "STL-binary"),
        ("c.obj", "OBJ"),
        ("d.ply", "PLY-binary_little_endian"),
        ("e.off", "OFF"),
    ] {
        let p = d.join(name);
        write_path(&p, &m, &WriteOptions::default()).expect("write");
        assert_eq!(read_path(&p).expect("read").format, fmt, "{name}");
    }
    let p = d.join("f.stl");
    write_path(&p, &m, &WriteOptions { ascii: true }).expect("write");
    assert_eq!(read_path(&p).expect("read").format, "STL-ascii");
    assert!(matches!(
        write_path(&d.join("g.xyz"), &m, &WriteOptions::default()),
        Err(tessera_io::IoError::Unsupported { .. })
    ));
    // Only the outputs remain: no temporary files left behind.
    let names: Vec<String> = std::fs::read_dir(&d)
        .expect("dir")
        .map(|e| e.expect("entry").file_name().to_string_lossy().into_owned())
        .collect();
    assert_eq!(names.len(), 6, "{names:?}");
    assert!(names.iter().all(|n| !n.contains(".tmp-")));
    std::fs::remove_dir_all(&d).expect("cleanup");
}

fn coord() -> impl Strategy<Value = f64> {
    prop_oneof![
        -1.0e6f64..1.0e6,
        -1.0f64..1.0,
        Just(0.0),
        Just(-0.0),
        (-1000i32..1000).prop_map(|i| i as f64 * 0.1),
        any::<f32>()
            .prop_filter("finite", |x| x.is_finite())
            .prop_map(|x| x as f64),
    ]
}

fn random_mesh() -> impl Strategy<Value = Mesh> {
    (3usize..40).prop_flat_map(|nv| {
        (
            prop::collection::vec([coord(), coord(), coord()], nv),
            prop::collection::vec([0..nv as u32, 0..nv as u32, 0..nv as u32], 1..60),
        )
            .prop_map(|(p, t)| Mesh::new(p, t))
    })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(96))]

    #[test]
    fn random_meshes_round_trip(m in random_mesh()) {
        check_all(&m);
    }

    #[test]
    fn welded_stl_read_equals_read_then_weld(m in random_mesh(), ascii in any::<bool>()) {
        let bytes = bytes_of(&m, Format::StlBinary, ascii);
        let mut plain = tessera_io::read_stl(&bytes, false).expect("read");
        tessera_mesh::weld::weld(&mut plain.mesh, None);
        let welded = tessera_io::read_stl_welded(&bytes).expect("read welded");
        prop_assert_eq!(&welded.mesh, &plain.mesh);
        prop_assert!(welded.mesh.positions.len() <= m.positions.len());
    }
}
