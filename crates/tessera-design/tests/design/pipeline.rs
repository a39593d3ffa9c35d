//! Recipes run through the cutter, painter, layout and summary.

use std::path::Path;
use tessera_cut::cut;
use tessera_design::paint::{paint_detailed, Painting};
use tessera_design::recipe::InputSource;
use tessera_design::{layout, summary, PieceInfo, Recipe};
use tessera_mesh::Mesh;

fn load(name: &str) -> Recipe {
    Recipe::from_file(Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/../../examples")).join(name))
        .unwrap()
}

/// The recipe's mesh, at a lower resolution to keep debug tests fast.
fn mesh_of(r: &Recipe, segments: usize) -> Mesh {
    let InputSource::Demo(spec) = r.input_source() else {
        panic!("examples use demo models")
    };
    let (name, query) = spec.split_once('?').unwrap_or((&spec, ""));
    let rest: Vec<&str> = query
        .split('&')
        .filter(|kv| !kv.is_empty() && !kv.starts_with("segments="))
        .collect();
    let mut q = format!("{name}?segments={segments}");
    for kv in rest {
        q.push('&');
        q.push_str(kv);
    }
    tessera_mesh::demo::build(&q).unwrap()
}

fn run(r: &Recipe, segments: usize) -> (tessera_cut::CutResult, Painting) {
    let mesh = mesh_of(r, segments);
    let res = cut(&mesh, &r.cut_sets().unwrap(), &r.cut_options()).unwrap();
    let infos = PieceInfo::from_cut(&res);
    let p = paint_detailed(&infos, &r.paint, &r.palette().unwrap()).unwrap();
    (res, p)
}

#[test]
fn vase_bands_cycle_the_palette() {
    let r = load("vase.toml");
    let (res, p) = run(&r, 48);
    assert_eq!(res.pieces.len(), 5);
    let pal = r.palette().unwrap();
    for (i, a) in p.assignments.iter().enumerate() {
        assert_eq!(a.color_name, pal.colors[i % pal.len()].name);
        assert_eq!(a.slot as usize, i % pal.len() + 1);
        assert_eq!(a.group, a.color_name);
    }
    let vols: Vec<f64> = res.pieces.iter().map(|p| p.mesh.volume()).collect();
    let totals = summary::color_totals(&vols, &p.assignments, r.output.density).unwrap();
    let total: f64 = totals.iter().map(|t| t.volume_mm3).sum();
    let input = mesh_of(&r, 48).volume();
    assert!((total - input).abs() <= 1e-9 * input);
    for t in &totals {
        assert!((t.mass_g - t.volume_mm3 / 1000.0 * 1.24).abs() < 1e-9);
    }
}

#[test]
fn totem_neighbors_never_share_a_colour() {
    let r = load("totem.toml");
    let (res, p) = run(&r, 48);
    assert_eq!(res.pieces.len(), 24);
    let a = &p.assignments;
    let mut pairs = 0;
    for (i, piece) in res.pieces.iter().enumerate() {
        for &j in &piece.neighbors {
            assert_ne!(
                a[i].rgb,
                a[j as usize].rgb,
                "pieces {} and {}",
                i + 1,
                j + 1
            );
            pairs += 1;
        }
    }
    assert!(pairs > 0);
    assert_eq!(a[0].color_name, "umber");
    // bands × an even ring of wedges is bipartite, but piece 1 is fixed to umber (palette
    // colour 5), which its neighbours may not use: 3 colours in all.
    assert_eq!(p.colors.len(), 3, "{:?} {:?}", p.colors, p.notes);
    assert!(
        p.notes.iter().any(|n| n.contains("minimum")),
        "{:?}",
        p.notes
    );
    // exploded: every neighbouring pair ends up further apart
    let l = layout::layout_cut(&res.pieces, a, &r.layout).unwrap();
    for (i, piece) in res.pieces.iter().enumerate() {
        for &j in &piece.neighbors {
            let j = j as usize;
            let ci = tessera_design::paint::centroid(&piece.mesh);
            let cj = tessera_design::paint::centroid(&res.pieces[j].mesh);
            let d0 = dist(ci, cj);
            let d1 = dist(
                l.placements[i].apply_point(ci),
                l.placements[j].apply_point(cj),
            );
            assert!(d1 > d0 + 0.5 * r.layout.gap * 0.5, "{i} {j}: {d0} -> {d1}");
        }
    }
}

fn dist(a: [f64; 3], b: [f64; 3]) -> f64 {
    ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt()
}

#[test]
fn grid_for_small_printer_fits_plates() {
    let r = load("grid-small-printer.toml");
    let (res, p) = run(&r, 48);
    assert!(res.pieces.len() >= 8, "{}", res.pieces.len());
    let l = layout::layout_cut(&res.pieces, &p.assignments, &r.layout).unwrap();
    let bed = r.layout.bed;
    let m = r.layout.margin;
    for (i, pl) in l.placements.iter().enumerate() {
        let moved = layout::apply(&res.pieces[i].mesh, pl);
        let b = moved.bbox();
        assert!(
            b.min[0] >= m - 1e-6 && b.max[0] <= bed[0] - m + 1e-6,
            "{i}: {b:?}"
        );
        assert!(
            b.min[1] >= m - 1e-6 && b.max[1] <= bed[1] - m + 1e-6,
            "{i}: {b:?}"
        );
        assert!(
            b.min[2].abs() < 1e-9 && b.max[2] <= bed[2] + 1e-6,
            "{i}: {b:?}"
        );
        assert_eq!(l.plates[pl.plate].group, p.assignments[i].group);
        assert!((moved.volume() - res.pieces[i].mesh.volume()).abs() < 1e-6 * moved.volume().abs());
    }
}
