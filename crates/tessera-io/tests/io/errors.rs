//! Every class of bad input gives its own error variant, naming the file and the place.

use std::path::Path;

use tessera_io::{ensure_not_input, read_bytes, read_path, IoError, Location};

use crate::common::{binary_stl, corpus, temp_dir};

const TRI: [[[f32; 3]; 3]; 1] = [[[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]]];

#[test]
#[cfg_attr(
    tessera_missing_corpus,
    ignore = "needs ../shared/corpus beside the repo (see tools/probe)"
)]
fn truncated_binary_stl() {
    let b = std::fs::read(corpus("teapot.stl")).expect("corpus");
    let e = read_bytes(&b[..1000], "teapot.stl").unwrap_err();
    assert_eq!(
        e,
        IoError::Truncated {
            file: "teapot.stl".into(),
            what: "binary STL declaring 894 triangles".into(),
            expected: 84 + 50 * 894,
            got: 1000
        }
    );
    assert_eq!(
        e.to_string(),
        "teapot.stl: file ends early: binary STL declaring 894 triangles needs 44,784 bytes \
         but the file has 1,000"
    );
    // Shorter than a header.
    assert!(matches!(
        read_bytes(&b[..50], "t.stl"),
        Err(IoError::Truncated {
            expected: 84,
            got: 50,
            ..
        })
    ));
}

#[test]
fn binary_stl_count_disagrees_with_size() {
    let mut b = binary_stl(b"", &TRI);
    b.extend_from_slice(&[7u8; 120]);
    let e = read_bytes(&b, "x.stl").unwrap_err();
    assert_eq!(
        e,
        IoError::SizeMismatch {
            file: "x.stl".into(),
            triangles: 1,
            expected: 134,
            got: 254
        }
    );
    assert!(e.to_string().contains("declares 1 triangles (134 bytes)"));
}

#[test]
fn text_count_disagrees_with_content() {
    let e = read_bytes(b"OFF\n3 2 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n", "x.off").unwrap_err();
    assert!(
        matches!(
            e,
            IoError::CountMismatch {
                declared: 2,
                found: 1,
                ..
            }
        ),
        "{e:?}"
    );
    let ply = b"ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n\
property float z\nelement face 2\nproperty list uchar int vertex_indices\nend_header\n\
0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n";
    let e = read_bytes(ply, "x.ply").unwrap_err();
    assert!(
        matches!(
            e,
            IoError::CountMismatch {
                declared: 2,
                found: 1,
                ..
            }
        ),
        "{e:?}"
    );
}

#[test]
fn non_finite_coordinates_are_located() {
    let mut t = TRI;
    t[0][2][1] = f32::NAN;
    let e = read_bytes(&binary_stl(b"", &t), "x.stl").unwrap_err();
    assert_eq!(
        e,
        IoError::NonFinite {
            file: "x.stl".into(),
            what: "triangle 0, corner 3".into(),
            location: Location::Byte(84 + 12 + 24 + 4)
        }
    );
    let e = read_bytes(b"v 0 0 0\nv 1 inf 0\nv 0 1 0\nf 1 2 3\n", "x.obj").unwrap_err();
    assert!(matches!(
        e,
        IoError::NonFinite {
            location: Location::Line(2),
            ..
        }
    ));
    let e = read_bytes(
        b"solid\nfacet normal 0 0 0\nouter loop\nvertex 0 0 0\nvertex NaN 0 0\nvertex 0 1 0\n\
          endloop\nendfacet\nendsolid\n",
        "x.stl",
    )
    .unwrap_err();
    assert!(matches!(
        e,
        IoError::NonFinite {
            location: Location::Line(5),
            ..
        }
    ));
    let e = read_bytes(b"OFF\n3 1 0\n0 0 0\n1 0 0\n0 -inf 0\n3 0 1 2\n", "x.off").unwrap_err();
    assert!(matches!(
        e,
        IoError::NonFinite {
            location: Location::Line(5),
            ..
        }
    ));
}

#[test]
fn indices_out_of_range_are_located() {
    let e = read_bytes(b"v 0 0 0\nv 1 0 0\nv 0 1 0\n\nf 1 2 9\n", "x.obj").unwrap_err();
    assert_eq!(
        e,
        IoError::IndexOutOfRange {
            file: "x.obj".into(),
            index: 9,
            vertices: 3,
            location: Location::Line(5)
        }
    );
    assert_eq!(
        e.to_string(),
        "x.obj, line 5: a face refers to vertex 9 but there are only 3 vertices"
    );
    let e = read_bytes(b"OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 3\n", "x.off").unwrap_err();
    assert!(matches!(e, IoError::IndexOutOfRange { index: 3, .. }));
    let ply = b"ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n\
property float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n\
0 0 0\n1 0 0\n0 1 0\n3 0 -1 2\n";
    let e = read_bytes(ply, "x.ply").unwrap_err();
    assert!(matches!(
        e,
        IoError::IndexOutOfRange {
            index: -1,
            location: Location::Line(13),
            ..
        }
    ));
}

#[test]
fn empty_file_directory_missing_file() {
    let d = temp_dir("errors");
    let empty = d.join("empty.stl");
    std::fs::write(&empty, b"").expect("write");
    assert_eq!(
        read_path(&empty).unwrap_err(),
        IoError::Empty {
            file: empty.display().to_string()
        }
    );
    std::fs::write(&empty, b" \n\t\r\n").expect("write");
    assert!(matches!(read_path(&empty), Err(IoError::Empty { .. })));
    assert_eq!(
        read_path(&d).unwrap_err(),
        IoError::IsDirectory {
            file: d.display().to_string()
        }
    );
    let e = read_path(&d.join("missing.stl")).unwrap_err();
    assert!(
        matches!(
            e,
            IoError::Os {
                kind: std::io::ErrorKind::NotFound,
                ..
            }
        ),
        "{e:?}"
    );
    assert!(e.to_string().contains("missing.stl"));
    std::fs::remove_dir_all(&d).expect("cleanup");
}

#[test]
fn not_a_mesh() {
    let e = read_bytes(b"Hello, this is a letter.\n", "letter.txt").unwrap_err();
    assert!(matches!(e, IoError::NotAMesh { .. }), "{e:?}");
    assert!(e.to_string().contains("Hello, this is a letter."), "{e}");
    let e = read_bytes(b"\x1f\x8b\x08\x00junk", "model.stl.gz").unwrap_err();
    assert!(e.to_string().contains("gzip"), "{e}");
    let e = read_bytes(&[1u8, 2, 3, 4, 5], "blob").unwrap_err();
    assert!(matches!(e, IoError::NotAMesh { .. }));
}

#[test]
fn no_triangles() {
    assert!(matches!(
        read_bytes(&binary_stl(b"", &[]), "x.stl"),
        Err(IoError::NoTriangles { .. })
    ));
    assert!(matches!(
        read_bytes(b"v 0 0 0\nv 1 0 0\n", "x.obj"),
        Err(IoError::NoTriangles { .. })
    ));
    assert!(matches!(
        read_bytes(b"solid a\nendsolid a\n", "x.stl"),
        Err(IoError::NoTriangles { .. })
    ));
    assert!(matches!(
        read_bytes(b"OFF\n1 0 0\n0 0 0\n", "x.off"),
        Err(IoError::NoTriangles { .. })
    ));
    let ply = b"ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\n\
property float z\nend_header\n0 0 0\n";
    let e = read_bytes(ply, "x.ply").unwrap_err();
    assert_eq!(
        e.to_string(),
        "x.ply: the PLY-ascii file contains no triangles"
    );
}

#[test]
fn unsupported_and_malformed() {
    assert!(matches!(
        read_bytes(b"4OFF\n1 0 0\n0 0 0 0\n", "x.off"),
        Err(IoError::Unsupported { .. })
    ));
    let e = read_bytes(b"v 0 0 zero\n", "x.obj").unwrap_err();
    assert!(
        matches!(
            e,
            IoError::Parse {
                location: Location::Line(1),
                ..
            }
        ),
        "{e:?}"
    );
    let e = read_bytes(
        b"ply\nformat ascii 1.0\nelement vertex 1\nbogus\nend_header\n",
        "x.ply",
    )
    .unwrap_err();
    assert!(matches!(
        e,
        IoError::Parse {
            location: Location::Line(4),
            ..
        }
    ));
}

#[test]
#[cfg_attr(
    tessera_missing_corpus,
    ignore = "needs ../shared/corpus beside the repo (see tools/probe)"
)]
fn outputs_never_overwrite_inputs() {
    let d = temp_dir("overwrite");
    let input = d.join("in.stl");
    std::fs::copy(corpus("soup.stl"), &input).expect("copy");
    let same = d.join("sub").join("..").join("in.stl");
    std::fs::create_dir_all(d.join("sub")).expect("mkdir");
    let e = ensure_not_input(&same, &[Path::new("other.stl"), &input]).unwrap_err();
    assert!(matches!(e, IoError::WouldOverwriteInput { .. }));
    assert!(ensure_not_input(&d.join("out.stl"), &[&input]).is_ok());
    // Writing into a directory path fails without touching anything.
    let m = read_path(&input).expect("read").mesh;
    let e = tessera_io::write_path(&d.join("sub"), &m, &Default::default()).unwrap_err();
    assert!(matches!(
        e,
        IoError::Unsupported { .. } | IoError::IsDirectory { .. }
    ));
    std::fs::remove_dir_all(&d).expect("cleanup");
}
