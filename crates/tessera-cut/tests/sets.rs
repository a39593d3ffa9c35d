//! Cutting-set combinations: families, grids, fit-to-bed, several sets, stable numbering.

use crate::util::check_cut;
use tessera_cut::{cut, CutOptions, CutSet};
use tessera_mesh::demo;

fn parse(list: &[(&str, &str)]) -> Vec<CutSet> {
    list.iter()
        .map(|(k, t)| CutSet::parse(k, t).unwrap())
        .collect()
}

#[test]
fn grid_cells_and_neighbours() {
    let m = demo::cube_grid(20.0, 3);
    let r = cut(&m, &parse(&[("grid", "x:2,y:2")]), &CutOptions::default()).unwrap();
    check_cut(&m, &r);
    assert_eq!(r.pieces.len(), 4);
    let cells: Vec<u32> = r.pieces.iter().map(|p| p.cell[0]).collect();
    assert_eq!(cells, vec![0, 1, 2, 3]);
    // each quarter touches two others by a face (not the diagonal one)
    for p in &r.pieces {
        assert_eq!(p.neighbors.len(), 2, "{:?}", p.neighbors);
        assert!((p.mesh.volume() - 2000.0).abs() < 1e-9);
    }
    // x varies fastest
    assert!(r.pieces[0].mesh.bbox().min[0] < r.pieces[1].mesh.bbox().min[0]);
}

#[test]
fn fit_bed_makes_pieces_fit() {
    let m = demo::vase(48);
    let size = [30.0, 45.0, 50.0];
    let r = cut(
        &m,
        &parse(&[("fit-bed", "30,45,50")]),
        &CutOptions::default(),
    )
    .unwrap();
    check_cut(&m, &r);
    for p in &r.pieces {
        let s = p.mesh.bbox().size();
        for k in 0..3 {
            assert!(s[k] <= size[k] + 1e-9, "{s:?}");
        }
    }
    // a bed bigger than the model: nothing to cut
    let r = cut(
        &m,
        &parse(&[("fit-bed", "500,500,500")]),
        &CutOptions::default(),
    )
    .unwrap();
    assert_eq!(r.pieces.len(), 1);
    assert!(!r.warnings.is_empty());
}

#[test]
fn several_sets_combine() {
    let m = demo::vase(64);
    let sets = parse(&[
        ("slabs", "z:3"),
        ("radial", "z:4"),
        ("plane", "0,0,60:1,0.2,0.1"),
    ]);
    let r = cut(&m, &sets, &CutOptions::default()).unwrap();
    check_cut(&m, &r);
    assert!(r.pieces.len() >= 12, "{}", r.pieces.len());
    for p in &r.pieces {
        assert_eq!(p.cell.len(), 3);
    }
    // spacing and explicit offsets
    let sets = parse(&[("spacing", "z:25@5"), ("offsets", "x:-5,5")]);
    let r = cut(&m, &sets, &CutOptions::default()).unwrap();
    check_cut(&m, &r);
}

#[test]
fn numbering_is_stable_under_translation_and_repeats() {
    let m = demo::totem(48);
    let sets = parse(&[("slabs", "z:4"), ("plane", "x=0.5")]);
    let a = cut(&m, &sets, &CutOptions::default()).unwrap();
    let b = cut(&m, &sets, &CutOptions::default()).unwrap();
    assert_eq!(a, b);
    let mut t = m.clone();
    t.translate([100.0, -50.0, 0.0]);
    let sets_t = parse(&[("slabs", "z:4"), ("plane", "x=100.5")]);
    let c = cut(&t, &sets_t, &CutOptions::default()).unwrap();
    assert_eq!(a.pieces.len(), c.pieces.len());
    for (p, q) in a.pieces.iter().zip(&c.pieces) {
        assert_eq!(p.cell, q.cell);
        assert!((p.mesh.volume() - q.mesh.volume()).abs() < 1e-6 * p.mesh.volume());
        assert_eq!(p.neighbors, q.neighbors);
    }
}

#[test]
fn slabs_along_a_skew_direction() {
    let m = demo::totem(40);
    let r = cut(&m, &parse(&[("slabs", "0,1,1:6")]), &CutOptions::default()).unwrap();
    check_cut(&m, &r);
    assert!(r.pieces.len() >= 6);
}
