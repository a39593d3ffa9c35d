//! Regressions from real models: folded input slivers crossed by a plane (3DBenchy), and
//! odd radial wedge counts on a corpus model.

use crate::util::check_cut;
use tessera_cut::{cut, CutOptions, CutSet};
use tessera_mesh::Mesh;

const CORPUS: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../../shared/corpus");

/// A corpus mesh after default repair (the corpus is part of the test setup: CI checks
/// `shared/` out beside the repository).
fn corpus_mesh(name: &str) -> Mesh {
    let path = std::path::Path::new(CORPUS).join(name);
    let l = tessera_io::read_path(&path)
        .unwrap_or_else(|e| panic!("corpus file {}: {e}", path.display()));
    let mut m = l.mesh;
    tessera_repair::repair(&mut m, &tessera_repair::RepairOptions::default());
    m.compact();
    m
}

fn sets(list: &[(&str, &str)]) -> Vec<CutSet> {
    list.iter()
        .map(|(k, t)| CutSet::parse(k, t).unwrap())
        .collect()
}

/// 3DBenchy's flat bottom (z = 0) holds a folded sliver (an inverted, nearly collinear
/// triangle from float32 rounding) exactly where its symmetry plane y = 0 (the radial axis'
/// start plane) crosses it: the cross-section doubles back along z = 0, so a loop vertex lies
/// on a loop edge. The fold is closed with zero-area cap triangles instead of refusing.
#[test]
#[cfg_attr(
    tessera_missing_corpus,
    ignore = "needs ../shared/corpus beside the repo (see tools/probe)"
)]
fn benchy_fold_on_the_symmetry_plane() {
    let m = corpus_mesh("3DBenchy.stl");
    assert!(tessera_mesh::topology::check_closed(&m).is_ok());
    let r = cut(
        &m,
        &sets(&[("slabs", "z:6"), ("radial", "z:4")]),
        &CutOptions::default(),
    )
    .unwrap();
    check_cut(&m, &r);
    assert!(r.pieces.len() >= 24, "{} pieces", r.pieces.len());
    // the plane through the fold alone
    let r = cut(&m, &sets(&[("plane", "y=0")]), &CutOptions::default()).unwrap();
    check_cut(&m, &r);
    assert_eq!(r.pieces.len(), 2);
}

/// Folds on faces that are not axis-aligned (109 folded edges on 3DBenchy's stern): the
/// cross-section's walk back rounds to points off the line and the loop crosses itself
/// (z = 9.6 of `slabs z:5`; y = −5.17 of `grid x:3,y:3`).
#[test]
#[cfg_attr(
    tessera_missing_corpus,
    ignore = "needs ../shared/corpus beside the repo (see tools/probe)"
)]
fn benchy_crossing_folds() {
    let m = corpus_mesh("3DBenchy.stl");
    for list in [
        &[("slabs", "z:5")][..],
        &[("grid", "x:3,y:3")][..],
        &[("slabs", "z:5"), ("radial", "z:7")][..],
    ] {
        let r = cut(&m, &sets(list), &CutOptions::default())
            .unwrap_or_else(|e| panic!("{list:?}: {e}"));
        check_cut(&m, &r);
    }
}

#[test]
#[cfg_attr(
    tessera_missing_corpus,
    ignore = "needs ../shared/corpus beside the repo (see tools/probe)"
)]
fn odd_radial_counts_on_a_corpus_model() {
    let m = corpus_mesh("rear_case.stl");
    for n in [3u32, 5, 7] {
        let spec = format!("z:{n}");
        let r = cut(&m, &sets(&[("radial", &spec)]), &CutOptions::default()).unwrap();
        check_cut(&m, &r);
        let mut cells: Vec<u32> = r.pieces.iter().map(|p| p.cell[0]).collect();
        cells.dedup();
        assert_eq!(cells, (0..n).collect::<Vec<_>>(), "{spec}");
        let r = cut(
            &m,
            &sets(&[("slabs", "z:3"), ("radial", &spec)]),
            &CutOptions::default(),
        )
        .unwrap();
        check_cut(&m, &r);
    }
}

/// The tray's radial cuts meet near the axis at cut points 8e-7 apart, below f32 resolution
/// there: the pieces written to STL / 3MF must still be closed after rounding (collapsed
/// edges leave opposite triangle pairs, which cancel).
#[test]
#[cfg_attr(
    tessera_missing_corpus,
    ignore = "needs ../shared/corpus beside the repo (see tools/probe)"
)]
fn tray_wedges_stay_closed_in_f32() {
    let m = corpus_mesh("1002_tray_bottom.STL");
    let r = cut(
        &m,
        &sets(&[("slabs", "z:5"), ("radial", "z:6")]),
        &CutOptions::default(),
    )
    .unwrap();
    check_cut(&m, &r);
    for (i, p) in r.pieces.iter().enumerate() {
        let (q, _) = p.mesh.quantized_f32();
        if let Err(e) = tessera_mesh::topology::check_closed(&q) {
            panic!("piece {i} after f32 rounding: {e}");
        }
    }
}
