//! Format-specific syntax: ASCII STL variants, binary STL with a `solid` header, OBJ face
//! syntaxes and negative indices, PLY big endian with extra properties, OFF variants,
//! content-based sniffing.

use tessera_io::{read_bytes, read_path, IoError};

use crate::common::{binary_stl, corpus, temp_dir};

const TRI: [[[f32; 3]; 3]; 2] = [
    [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]],
    [[1.0, 0.0, 0.0], [1.0, 1.0, 0.0], [0.0, 1.0, 0.0]],
];

#[test]
fn ascii_stl_crlf_exponents_odd_whitespace_and_two_solids() {
    let s = "  solid  part one \r\n\tfacet normal 0 0 0\r\n outer   loop\r\n\r\n\
             vertex 0 0 0\r\n vertex\t1.0E+00 0e0 -0.0\r\n vertex 0 1000e-3 0\r\n\
             endloop\r\nendfacet\r\nendsolid part one\r\n\
             SOLID two\nFACET NORMAL 1 2 3\nOUTER LOOP\nVERTEX 1 0 0\nVERTEX 1 1 0\nVERTEX +0 1 0\n\
             ENDLOOP\nENDFACET\nENDSOLID\n";
    let l = read_bytes(s.as_bytes(), "x.stl").expect("ascii stl");
    assert_eq!(l.format, "STL-ascii");
    assert_eq!(l.mesh.triangles.len(), 2);
    assert_eq!(l.mesh.positions[1], [1.0, 0.0, 0.0]);
    assert_eq!(l.mesh.positions[2], [0.0, 1.0, 0.0]);
    assert!(l.notes.iter().any(|n| n.contains("2 'solid' blocks")));
    let b = read_bytes(&binary_stl(b"", &TRI), "y.stl").expect("binary");
    assert_eq!(l.mesh, b.mesh);
}

#[test]
fn ascii_stl_normals_are_ignored_orientation_from_vertices() {
    let s = "solid\nfacet normal 0 0 -1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 1 0\n\
             endloop\nendfacet\nendsolid\n";
    let l = read_bytes(s.as_bytes(), "x.stl").expect("stl");
    assert_eq!(l.mesh.triangle_normal(0)[2], 1.0);
}

#[test]
fn binary_stl_with_solid_header_is_binary() {
    let b = binary_stl(b"solid this is really binary", &TRI);
    let l = read_bytes(&b, "x.stl").expect("stl");
    assert_eq!(l.format, "STL-binary");
    assert_eq!(l.mesh.triangles.len(), 2);
    assert!(l.notes.iter().any(|n| n.contains("'solid'")));
    // ... also with trailing bytes and no extension hint.
    let mut t = b.clone();
    t.extend_from_slice(b"\n\0\0");
    let l = read_bytes(&t, "noext").expect("stl");
    assert_eq!(l.format, "STL-binary");
    assert!(l.notes.iter().any(|n| n.contains("3 trailing")));
}

#[test]
fn obj_all_face_syntaxes_negative_indices_and_polygons() {
    let s = "# test\nmtllib x.mtl\no thing\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvt 0 0\nvn 0 0 1\n\
             usemtl red\ns 1\nf 1 2 3\nf 1/1 3/1 4/1\nf 1//1 2//1 3//1\nf 1/1/1 3/1/1 4/1/1\n\
             f -4 -3 -2 -1\nv 2 0 0\nf -1 2 3\n";
    let l = read_bytes(s.as_bytes(), "x.obj").expect("obj");
    assert_eq!(
        l.mesh.triangles,
        vec![
            [0, 1, 2],
            [0, 2, 3],
            [0, 1, 2],
            [0, 2, 3],
            [0, 1, 2],
            [0, 2, 3],
            [4, 1, 2]
        ]
    );
    assert_eq!(l.input_triangles, 7);
    assert!(l.notes.iter().any(|n| n.contains("1 polygon")));
}

#[test]
fn obj_groups_become_tags_in_order_of_appearance() {
    let s = "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\ng a\nf 1 2 3\ng b\nf 1 2 3\ng a\nf 1 2 3\n";
    let l = read_bytes(s.as_bytes(), "x.obj").expect("obj");
    assert_eq!(l.mesh.face_tags, Some(vec![0, 1, 2, 1]));
}

fn be_ply() -> Vec<u8> {
    let mut b = b"ply\nformat binary_big_endian 1.0\ncomment extra stuff\n\
element vertex 4\nproperty double x\nproperty uchar red\nproperty float y\nproperty float z\n\
property list ushort float junk\nproperty short s\n\
element material 1\nproperty int a\n\
element face 2\nproperty uchar flags\nproperty list uint short vertex_index\nproperty double q\n\
end_header\n"
        .to_vec();
    let verts: [[f64; 3]; 4] = [
        [0.0, 0.0, 0.0],
        [1.0, 0.0, 0.0],
        [1.0, 1.0, 0.0],
        [0.0, 1.0, 0.5],
    ];
    for (i, v) in verts.iter().enumerate() {
        b.extend_from_slice(&v[0].to_be_bytes());
        b.push(200);
        b.extend_from_slice(&(v[1] as f32).to_be_bytes());
        b.extend_from_slice(&(v[2] as f32).to_be_bytes());
        b.extend_from_slice(&(i as u16).to_be_bytes());
        for _ in 0..i {
            b.extend_from_slice(&1.5f32.to_be_bytes());
        }
        b.extend_from_slice(&(-7i16).to_be_bytes());
    }
    b.extend_from_slice(&42i32.to_be_bytes());
    // A triangle and a quad.
    b.push(1);
    b.extend_from_slice(&3u32.to_be_bytes());
    for i in [0i16, 1, 2] {
        b.extend_from_slice(&i.to_be_bytes());
    }
    b.extend_from_slice(&9.0f64.to_be_bytes());
    b.push(1);
    b.extend_from_slice(&4u32.to_be_bytes());
    for i in [0i16, 1, 2, 3] {
        b.extend_from_slice(&i.to_be_bytes());
    }
    b.extend_from_slice(&9.0f64.to_be_bytes());
    b
}

#[test]
fn ply_big_endian_with_extra_properties_and_elements() {
    let l = read_bytes(&be_ply(), "x.ply").expect("ply");
    assert_eq!(l.format, "PLY-binary_big_endian");
    assert_eq!(l.mesh.positions[3], [0.0, 1.0, 0.5]);
    assert_eq!(l.mesh.triangles, vec![[0, 1, 2], [0, 1, 2], [0, 2, 3]]);
    assert!(l.notes.iter().any(|n| n.contains("material")));
}

#[test]
fn ply_truncated_big_endian_is_truncated() {
    let b = be_ply();
    let e = read_bytes(&b[..b.len() - 3], "x.ply").unwrap_err();
    assert!(matches!(e, IoError::Truncated { .. }), "{e:?}");
    assert!(e.to_string().starts_with("x.ply: file ends early"), "{e}");
}

#[test]
fn off_variants() {
    let l = read_bytes(
        b"NOFF\n3 1 0\n0 0 0 0 0 1\n1 0 0 0 0 1\n0 1 0 0 0 1\n3 0 1 2\n",
        "x",
    )
    .expect("noff");
    assert_eq!(l.format, "OFF");
    assert_eq!(l.mesh.triangles, vec![[0, 1, 2]]);
    let l = read_bytes(b"OFF 3 1 3\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n", "x").expect("inline counts");
    assert_eq!(l.mesh.positions.len(), 3);
}

#[test]
#[cfg_attr(
    tessera_missing_corpus,
    ignore = "needs ../shared/corpus beside the repo (see tools/probe)"
)]
fn sniffing_ignores_wrong_extensions() {
    let d = temp_dir("sniff");
    let src = std::fs::read(corpus("bunny00.off")).expect("corpus");
    let p = d.join("looks-like.stl");
    std::fs::write(&p, &src).expect("write");
    assert_eq!(read_path(&p).expect("read").format, "OFF");
    let src = std::fs::read(corpus("teapot.stl")).expect("corpus");
    let p = d.join("teapot.obj");
    std::fs::write(&p, &src).expect("write");
    assert_eq!(read_path(&p).expect("read").format, "STL-binary");
    std::fs::remove_dir_all(&d).expect("cleanup");
}
