//! Every corpus mesh (3MF folder excepted) is read with the manifest's triangle count and
//! format, its quirks are noted, and exact welding while parsing equals welding afterwards.

use crate::common::{corpus, corpus_dir};
use tessera_io::{read_path, read_path_with, ReadOptions};

struct Row {
    file: String,
    format: String,
    triangles: usize,
    defects: String,
}

fn manifest() -> Vec<Row> {
    let text = std::fs::read_to_string(corpus_dir().join("manifest.tsv")).expect("manifest");
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().expect("header").split('\t').collect();
    let col = |name: &str| header.iter().position(|h| *h == name).expect(name);
    let (f, fmt, t, d) = (
        col("file"),
        col("format"),
        col("triangles"),
        col("known_defects"),
    );
    lines
        .filter(|l| !l.trim().is_empty())
        .map(|l| {
            let c: Vec<&str> = l.split('\t').collect();
            Row {
                file: c[f].to_string(),
                format: c[fmt].to_string(),
                triangles: c[t].parse().expect("triangle count"),
                defects: c[d].to_string(),
            }
        })
        .filter(|r| !r.file.starts_with("3mf"))
        .collect()
}

#[test]
#[cfg_attr(
    tessera_missing_corpus,
    ignore = "needs ../shared/corpus beside the repo (see tools/probe)"
)]
fn every_corpus_file_reads_with_the_manifest_count() {
    let rows = manifest();
    assert!(rows.len() >= 20, "manifest has {} rows", rows.len());
    for r in &rows {
        let l = read_path(&corpus(&r.file)).unwrap_or_else(|e| panic!("{}: {e}", r.file));
        assert_eq!(l.input_triangles, r.triangles, "{}", r.file);
        assert_eq!(l.mesh.triangles.len(), r.triangles, "{}", r.file);
        // "STL-binary(header starts 'solid')" -> "STL-binary"
        let fmt = r.format.split('(').next().unwrap_or("");
        assert_eq!(l.format, fmt, "{}", r.file);
        l.mesh
            .validate()
            .unwrap_or_else(|e| panic!("{}: {e}", r.file));
        if r.format.contains("header starts 'solid'") {
            assert!(
                l.notes.iter().any(|n| n.contains("'solid'")),
                "{}: {:?}",
                r.file,
                l.notes
            );
        }
        if r.defects.contains("trailing bytes") {
            assert!(l.notes.iter().any(|n| n.contains("trailing")), "{}", r.file);
        }
        if r.defects.contains("all facet normals zero") {
            assert!(l
                .notes
                .iter()
                .any(|n| n.contains("all facet normals are zero")));
        }
        if r.defects.contains("non-zero attribute bytes") {
            assert!(l.notes.iter().any(|n| n.contains("attribute")));
        }
        if r.defects.contains("polygon faces") {
            assert!(l.notes.iter().any(|n| n.contains("fan-triangulated")));
        }
        if r.format.starts_with("STL") {
            // STL readers give three fresh vertices per triangle.
            assert_eq!(l.mesh.positions.len(), 3 * r.triangles, "{}", r.file);
        }
    }
}

#[test]
#[cfg_attr(
    tessera_missing_corpus,
    ignore = "needs ../shared/corpus beside the repo (see tools/probe)"
)]
fn welding_while_parsing_equals_welding_afterwards_on_corpus_stls() {
    for r in manifest().iter().filter(|r| r.format.starts_with("STL")) {
        let path = corpus(&r.file);
        let mut plain = read_path(&path).expect("read");
        tessera_mesh::weld::weld(&mut plain.mesh, None);
        let welded = read_path_with(&path, &ReadOptions { weld_exact: true }).expect("read");
        assert_eq!(welded.mesh, plain.mesh, "{}", r.file);
        assert_eq!(welded.format, plain.format);
        assert_eq!(welded.input_triangles, r.triangles);
        // Bit-level equality too (PartialEq on f64 treats -0.0 == 0.0).
        for (a, b) in welded.mesh.positions.iter().zip(&plain.mesh.positions) {
            for k in 0..3 {
                assert_eq!((a[k] + 0.0).to_bits(), (b[k] + 0.0).to_bits());
            }
        }
    }
}

#[test]
#[cfg_attr(
    tessera_missing_corpus,
    ignore = "needs ../shared/corpus beside the repo (see tools/probe)"
)]
fn ascii_and_binary_half_donut_are_the_same_mesh() {
    let a = read_path(&corpus("HalfDonut-ascii.stl")).expect("ascii");
    let b = read_path(&corpus("HalfDonut-binary.stl")).expect("binary");
    assert_eq!(a.format, "STL-ascii");
    assert_eq!(b.format, "STL-binary");
    assert_eq!(a.mesh, b.mesh);
}

#[test]
#[cfg_attr(
    tessera_missing_corpus,
    ignore = "needs ../shared/corpus beside the repo (see tools/probe)"
)]
fn three_mf_is_dispatched_by_content() {
    let src = corpus("3mf/3mf-samples/examples/core/box.3mf");
    let l = read_path(&src).expect("3mf");
    assert_eq!(l.format, "3MF");
    assert_eq!(l.kind, tessera_io::Format::ThreeMf);
    assert_eq!(l.input_triangles, l.mesh.triangles.len());
    assert!(l.mesh.triangles.len() >= 12);
    // The content decides, not the name.
    let bytes = std::fs::read(&src).expect("bytes");
    assert_eq!(
        tessera_io::read_bytes(&bytes, "box.stl")
            .expect("3mf")
            .format,
        "3MF"
    );
}
