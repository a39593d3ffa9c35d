//! Layout invariants: plates never overlap and stay inside the bed; place-on-cut puts a cap on
//! z = 0; exploded moves neighbours apart; pieces too big are named.

use proptest::prelude::*;
use tessera_cut::{cut, CutOptions, CutSet, OriginCode};
use tessera_design::layout::{self, apply, flat_caps, LayoutPiece};
use tessera_design::{DesignError, LayoutMode, LayoutSpec};
use tessera_mesh::Mesh;

fn boxmesh(size: [f64; 3], at: [f64; 3]) -> Mesh {
    let mut m = tessera_mesh::demo::cube(1.0);
    let b = m.bbox();
    m.translate([-b.min[0], -b.min[1], -b.min[2]]);
    m.transform(
        [
            [size[0] / (b.max[0] - b.min[0]), 0.0, 0.0],
            [0.0, size[1] / (b.max[1] - b.min[1]), 0.0],
            [0.0, 0.0, size[2] / (b.max[2] - b.min[2])],
        ],
        at,
    );
    m
}

fn plates_spec(bed: [f64; 3], margin: f64, spacing: f64) -> LayoutSpec {
    LayoutSpec {
        mode: LayoutMode::Plates,
        bed,
        margin,
        spacing: Some(spacing),
        ..LayoutSpec::default()
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(48))]
    #[test]
    fn plates_never_overlap_and_stay_inside(
        boxes in proptest::collection::vec((1.0f64..90.0, 1.0f64..90.0, 1.0f64..60.0, 0usize..3), 1..25),
        margin in 0.0f64..10.0,
        spacing in 0.0f64..6.0,
    ) {
        let bed = [200.0, 150.0, 80.0];
        let meshes: Vec<Mesh> = boxes.iter().enumerate()
            .map(|(i, b)| boxmesh([b.0, b.1, b.2], [i as f64 * 7.0, -3.0, 11.0]))
            .collect();
        let groups = ["a", "b", "c"];
        let origins: Vec<Vec<OriginCode>> = meshes.iter()
            .map(|m| (0..m.triangles.len() as u32).map(OriginCode).collect())
            .collect();
        let items: Vec<LayoutPiece> = meshes.iter().enumerate().map(|(i, m)| LayoutPiece {
            id: i + 1, mesh: m, origins: &origins[i], group: groups[boxes[i].3],
        }).collect();
        let l = layout::layout(&items, &plates_spec(bed, margin, spacing)).unwrap();
        let placed: Vec<tessera_mesh::Aabb> = meshes.iter().zip(&l.placements)
            .map(|(m, p)| apply(m, p).bbox()).collect();
        for (i, b) in placed.iter().enumerate() {
            prop_assert!(b.min[0] >= margin - 1e-6 && b.max[0] <= bed[0] - margin + 1e-6, "{:?}", b);
            prop_assert!(b.min[1] >= margin - 1e-6 && b.max[1] <= bed[1] - margin + 1e-6, "{:?}", b);
            prop_assert!(b.min[2].abs() < 1e-9 && b.max[2] <= bed[2] + 1e-6);
            prop_assert_eq!(&l.plates[l.placements[i].plate].group, groups[boxes[i].3]);
            for (j, c) in placed.iter().enumerate().take(i) {
                if l.placements[i].plate != l.placements[j].plate { continue; }
                let apart = b.min[0] >= c.max[0] + spacing - 1e-6 || c.min[0] >= b.max[0] + spacing - 1e-6
                    || b.min[1] >= c.max[1] + spacing - 1e-6 || c.min[1] >= b.max[1] + spacing - 1e-6;
                prop_assert!(apart, "pieces {} and {} overlap: {:?} {:?}", i + 1, j + 1, b, c);
            }
        }
        // plates are numbered per group from 1
        for g in groups {
            let nums: Vec<usize> = l.plates.iter().filter(|p| p.group == g).map(|p| p.number).collect();
            prop_assert_eq!(nums.clone(), (1..=nums.len()).collect::<Vec<_>>());
        }
    }
}

#[test]
fn too_big_piece_is_named() {
    let meshes = [
        boxmesh([10.0, 10.0, 10.0], [0.0; 3]),
        boxmesh([300.0, 20.0, 10.0], [0.0; 3]),
    ];
    let origins: Vec<Vec<OriginCode>> = meshes
        .iter()
        .map(|m| (0..m.triangles.len() as u32).map(OriginCode).collect())
        .collect();
    let items: Vec<LayoutPiece> = meshes
        .iter()
        .enumerate()
        .map(|(i, m)| LayoutPiece {
            id: i + 1,
            mesh: m,
            origins: &origins[i],
            group: "g",
        })
        .collect();
    let e = layout::layout(&items, &plates_spec([220.0, 220.0, 250.0], 5.0, 5.0)).unwrap_err();
    match &e {
        DesignError::PieceTooBig { piece, size, .. } => {
            assert_eq!(*piece, 2);
            assert!(
                (size[0] - 300.0).abs() < 1e-6 || (size[1] - 300.0).abs() < 1e-6,
                "{size:?}"
            );
        }
        other => panic!("{other}"),
    }
    assert!(e.to_string().contains("piece 2"));
    // too tall
    let tall = [boxmesh([10.0, 10.0, 300.0], [0.0; 3])];
    let o: Vec<OriginCode> = (0..tall[0].triangles.len() as u32)
        .map(OriginCode)
        .collect();
    let items = [LayoutPiece {
        id: 1,
        mesh: &tall[0],
        origins: &o,
        group: "g",
    }];
    assert!(matches!(
        layout::layout(&items, &plates_spec([220.0, 220.0, 250.0], 5.0, 5.0)),
        Err(DesignError::PieceTooBig { piece: 1, .. })
    ));
}

fn cut_pieces(mesh: &Mesh, sets: &[(&str, &str)]) -> tessera_cut::CutResult {
    let sets: Vec<CutSet> = sets
        .iter()
        .map(|(k, t)| CutSet::parse(k, t).unwrap())
        .collect();
    cut(mesh, &sets, &CutOptions::default()).unwrap_or_else(|e| panic!("{sets:?}: {e}"))
}

fn items_of(r: &tessera_cut::CutResult) -> Vec<LayoutPiece<'_>> {
    r.pieces
        .iter()
        .enumerate()
        .map(|(i, p)| LayoutPiece {
            id: i + 1,
            mesh: &p.mesh,
            origins: &p.origins,
            group: "all",
        })
        .collect()
}

#[test]
fn place_on_cut_puts_the_largest_cap_on_z0() {
    let sphere = tessera_mesh::demo::sphere(25.0, 32);
    for sets in [
        vec![("plane", "0,0,10:0,0.3,1")],
        vec![("plane", "3,-2,1:1,2,-0.5")],
        vec![("radial", "z:8")],
        vec![("slabs", "0,1,1:4")],
    ] {
        let r = cut_pieces(&sphere, &sets);
        let items = items_of(&r);
        let l = layout::layout(&items, &plates_spec([400.0, 400.0, 400.0], 5.0, 5.0)).unwrap();
        for (i, p) in r.pieces.iter().enumerate() {
            let caps = flat_caps(&p.mesh, &p.origins);
            assert!(!caps.is_empty(), "{sets:?} piece {i}");
            let best = &caps[0];
            let moved = apply(&p.mesh, &l.placements[i]);
            let mut on_bed = 0;
            for (f, o) in p.origins.iter().enumerate() {
                if let tessera_cut::FaceOrigin::Cap { set, plane, side } = o.unpack() {
                    if (set, plane, side) == (best.set, best.plane, best.side) {
                        for &v in &moved.triangles[f] {
                            let z = moved.positions[v as usize][2];
                            assert!(z.abs() <= 1e-9, "{sets:?} piece {i}: cap vertex at z = {z}");
                        }
                        on_bed += 1;
                    }
                }
            }
            assert!(on_bed > 0);
            let b = moved.bbox();
            assert!(b.min[2] >= -1e-9, "{sets:?} piece {i}: below the bed {b:?}");
            assert!((moved.volume() - p.mesh.volume()).abs() <= 1e-9 * p.mesh.volume());
        }
    }
}

#[test]
fn middle_slab_rests_on_its_larger_cap() {
    // the sphere (centre z = 25) slab between z = 20 and z = 35: the cap at 20 is larger
    let sphere = tessera_mesh::demo::sphere(25.0, 48);
    let r = cut_pieces(&sphere, &[("offsets", "z:20,35")]);
    assert_eq!(r.pieces.len(), 3);
    let caps = flat_caps(&r.pieces[1].mesh, &r.pieces[1].origins);
    assert_eq!(caps.len(), 2);
    assert!(caps[0].normal[2] < -0.999, "{:?}", caps[0]);
    let l = layout::layout(&items_of(&r), &plates_spec([220.0, 220.0, 250.0], 5.0, 5.0)).unwrap();
    let rot = l.placements[1].rotation();
    assert!((rot[2][2] - 1.0).abs() < 1e-12, "kept upright: {rot:?}");
}

#[test]
fn exploded_moves_neighbours_apart_by_the_gap() {
    let cube = tessera_mesh::demo::cube(20.0);
    for sets in [
        vec![("slabs", "z:4")],
        vec![("grid", "x:2,y:3")],
        vec![("radial", "z:8")],
        vec![("slabs", "z:3"), ("radial", "z:4@45")],
    ] {
        let r = cut_pieces(&cube, &sets);
        let spec = LayoutSpec {
            mode: LayoutMode::Exploded,
            gap: 6.0,
            ..LayoutSpec::default()
        };
        let l = layout::layout(&items_of(&r), &spec).unwrap();
        for (i, p) in r.pieces.iter().enumerate() {
            for &j in &p.neighbors {
                let j = j as usize;
                // the shared cap's plane normal, from i's cap faces facing j
                let ti = l.placements[i].translation();
                let tj = l.placements[j].translation();
                let d = [tj[0] - ti[0], tj[1] - ti[1], tj[2] - ti[2]];
                let caps = flat_caps(&p.mesh, &p.origins);
                // across the shared plane the separation along its normal is exactly the gap
                let shared = caps.iter().find(|c| {
                    let q = flat_caps(&r.pieces[j].mesh, &r.pieces[j].origins);
                    q.iter().any(|o| {
                        (o.normal[0] + c.normal[0]).abs() < 1e-9
                            && (o.normal[1] + c.normal[1]).abs() < 1e-9
                            && (o.normal[2] + c.normal[2]).abs() < 1e-9
                            && (o.offset + c.offset).abs() < 1e-9
                    })
                });
                let c = shared.unwrap_or_else(|| panic!("{sets:?}: no shared plane {i} {j}"));
                let along = d[0] * c.normal[0] + d[1] * c.normal[1] + d[2] * c.normal[2];
                assert!((along - 6.0).abs() < 1e-9, "{sets:?} {i}->{j}: {along}");
            }
        }
        // the explosion is centred: translations sum to ~0 for these symmetric cuts
        let mut s = [0.0; 3];
        for p in &l.placements {
            let t = p.translation();
            for k in 0..3 {
                s[k] += t[k];
            }
        }
        assert!(s.iter().all(|v| v.abs() < 1e-9), "{sets:?}: {s:?}");
    }
}

#[test]
fn assembled_is_identity() {
    let cube = tessera_mesh::demo::cube(20.0);
    let r = cut_pieces(&cube, &[("slabs", "z:2")]);
    let l = layout::layout(&items_of(&r), &LayoutSpec::default()).unwrap();
    assert_eq!(l.plates.len(), 1);
    for (p, pl) in r.pieces.iter().zip(&l.placements) {
        assert_eq!(apply(&p.mesh, pl), p.mesh);
    }
}

#[test]
fn exploded_moves_pieces_apart_across_waves_and_spheres() {
    // The bug: exploded only reacted to planar caps, so a wave joint (examples/totem-wave.toml)
    // or a sphere cut did not move at all.
    let spec = LayoutSpec {
        mode: LayoutMode::Exploded,
        gap: 10.0,
        ..LayoutSpec::default()
    };
    let totem = tessera_mesh::demo::totem(48);
    let cube = tessera_mesh::demo::cube(20.0);
    let lo = cube.bbox().min;
    // A sphere around a corner of the cube: a corner ball and the rest (a partial cap).
    let corner = format!("{},{},{}:r=10", lo[0], lo[1], lo[2]);
    for sets in [
        vec![("wave", "z:amplitude=3,wavelength=20")],
        vec![("sphere", corner.as_str())],
    ] {
        let mesh = if sets[0].0 == "wave" {
            totem.clone()
        } else {
            cube.clone()
        };
        let r = cut_pieces(&mesh, &sets);
        assert!(r.pieces.len() >= 2, "{sets:?}");
        let l = layout::layout(&items_of(&r), &spec).unwrap();
        let moved: Vec<f64> = l
            .placements
            .iter()
            .map(|p| {
                let t = p.translation();
                (t[0] * t[0] + t[1] * t[1] + t[2] * t[2]).sqrt()
            })
            .collect();
        assert!(
            moved.iter().filter(|&&m| m > 1.0).count() >= r.pieces.len() - 1,
            "{sets:?}: moves {moved:?}"
        );
        if sets[0].0 == "wave" {
            // Across the wave (z): the lower piece down, the upper piece up, `gap` apart.
            let dz: Vec<f64> = l.placements.iter().map(|p| p.translation()[2]).collect();
            let lo = dz.iter().cloned().fold(f64::INFINITY, f64::min);
            let hi = dz.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
            assert!(hi - lo > 0.8 * spec.gap, "{dz:?}");
        }
    }
}

#[test]
fn exploded_is_a_picture_unless_printing_it_is_asked_for() {
    let spec = LayoutSpec {
        mode: LayoutMode::Exploded,
        ..LayoutSpec::default()
    };
    let (print, w) = spec.for_print();
    assert_eq!(print.mode, LayoutMode::Assembled);
    assert_eq!(w, Some(tessera_design::LayoutWarning::ExplodedIsAPicture));
    assert!(w.unwrap().to_string().contains("print_exploded"));
    let asked = LayoutSpec {
        print_exploded: true,
        ..spec.clone()
    };
    let (print, w) = asked.for_print();
    assert_eq!(print.mode, LayoutMode::Exploded);
    assert_eq!(w, Some(tessera_design::LayoutWarning::ExplodedPrintFile));
    let plates = LayoutSpec {
        mode: LayoutMode::Plates,
        ..LayoutSpec::default()
    };
    assert_eq!(plates.for_print(), (plates.clone(), None));
}

#[test]
fn plate_members_partition_the_pieces() {
    let cube = tessera_mesh::demo::cube(20.0);
    let r = cut_pieces(&cube, &[("grid", "x:2,y:3")]);
    let spec = plates_spec([50.0, 50.0, 50.0], 2.0, 2.0);
    let l = layout::layout(&items_of(&r), &spec).unwrap();
    let members = l.plate_members();
    assert_eq!(members.len(), l.plates.len());
    let mut all: Vec<usize> = members.concat();
    all.sort_unstable();
    assert_eq!(all, (0..r.pieces.len()).collect::<Vec<_>>());
    assert_eq!(l.plate_of().len(), r.pieces.len());
    for (k, m) in members.iter().enumerate() {
        assert!(m.iter().all(|&i| l.plate_of()[i] == k));
    }
}
