//! Analytic checks: sphere slabs against the spherical-segment formula, radial symmetry.

use crate::util::check_cut;
use std::f64::consts::PI;
use tessera_cut::{cut, CutOptions, CutSet};
use tessera_mesh::demo;

/// Volume of the part of a ball of radius r below height h (0 ≤ h ≤ 2r), measured from the
/// bottom: π h² (3r − h) / 3.
fn cap_volume(r: f64, h: f64) -> f64 {
    PI * h * h * (3.0 * r - h) / 3.0
}

#[test]
fn sphere_slabs_match_spherical_segments() {
    let r = 25.0;
    let m = demo::sphere(r, 192);
    let exact = 4.0 / 3.0 * PI * r.powi(3);
    // The mesh is inscribed: every slab of the mesh lies inside the ball's slab, so each
    // slab's deficit is >= 0 and all deficits add up to the whole mesh's.
    let deficit = exact - m.volume();
    assert!(deficit > 0.0);
    // 7 slabs: each cell scans the cell array; 40: cells are counting-sorted (engine paths)
    for n in [7usize, 40] {
        let res = cut(
            &m,
            &[CutSet::parse("slabs", &format!("z:{n}")).unwrap()],
            &CutOptions::default(),
        )
        .unwrap();
        check_cut(&m, &res);
        assert_eq!(res.pieces.len(), n);
        let mut total_err = 0.0;
        for (i, p) in res.pieces.iter().enumerate() {
            let h0 = 2.0 * r * i as f64 / n as f64;
            let h1 = 2.0 * r * (i + 1) as f64 / n as f64;
            let want = cap_volume(r, h1) - cap_volume(r, h0);
            let got = p.mesh.volume();
            let err = want - got;
            assert!(
                err > -1e-9 && err <= deficit * (1.0 + 1e-9),
                "slab {i}: {got} vs {want} (deficit {deficit})"
            );
            total_err += err;
            assert_eq!(p.cell, vec![i as u32]);
        }
        assert!((total_err - deficit).abs() < 1e-9 * exact);
        // each cap is a polygon inscribed in the circle of the section
        for c in &res.caps {
            let h = 2.0 * r * (c.plane + 1) as f64 / n as f64;
            let rr = r * r - (h - r) * (h - r);
            assert!(c.area <= PI * rr);
            // near a pole the section runs between latitude rings far from the sphere
            // (the chord sag relative to the section's radius grows there)
            let tol = if rr > 0.25 * r * r { 1e-3 } else { 1e-2 };
            assert!(
                c.area > PI * rr * (1.0 - tol),
                "{n} slabs, plane {}: cap area {} vs circle {}",
                c.plane,
                c.area,
                PI * rr
            );
        }
    }
}

#[test]
fn radial_wedges_of_a_torus_are_equal() {
    let m = demo::torus(30.0, 10.0, 96);
    for (spec, k) in [
        ("z:8", 8),
        ("z:4@22.5", 4),
        ("z:2@45", 2),
        ("0,0,0:z:6@15", 6),
    ] {
        let r = cut(
            &m,
            &[CutSet::parse("radial", spec).unwrap()],
            &CutOptions::default(),
        )
        .unwrap();
        check_cut(&m, &r);
        assert_eq!(r.pieces.len(), k, "{spec}");
        let v0 = m.volume() / k as f64;
        for p in &r.pieces {
            let v = p.mesh.volume();
            // wedge boundaries at multiples of 360/k: the 96-fold mesh is symmetric under
            // those rotations only when 96 / k is whole and the start is a vertex column;
            // otherwise allow the tessellation's share.
            let tol = if spec.contains('@') { 2e-3 } else { 1e-9 };
            assert!((v - v0).abs() <= tol * v0, "{spec}: {v} vs {v0}");
        }
        let mut cells: Vec<u32> = r.pieces.iter().map(|p| p.cell[0]).collect();
        cells.sort();
        assert_eq!(cells, (0..k as u32).collect::<Vec<_>>());
    }
}

#[test]
fn radial_on_vase_and_odd_count() {
    let m = demo::vase(64);
    let r = cut(
        &m,
        &[CutSet::parse("radial", "z:4@10").unwrap()],
        &CutOptions::default(),
    )
    .unwrap();
    check_cut(&m, &r);
    assert_eq!(r.pieces.len(), 4);
    let r = cut(
        &m,
        &[CutSet::parse("radial", "z:3").unwrap()],
        &CutOptions::default(),
    )
    .unwrap();
    check_cut(&m, &r);
    assert_eq!(r.pieces.len(), 3);
}

/// Odd wedge counts: the wedge opposite the start angle is cut out of both halves of the
/// start plane and joined; every wedge is one closed piece of a 1/n share.
#[test]
fn odd_radial_wedges_of_a_sphere_and_a_torus() {
    let sphere = demo::sphere(20.0, 96);
    let torus = demo::torus(30.0, 10.0, 96);
    for n in [3usize, 5, 7] {
        for (name, m) in [("sphere", &sphere), ("torus", &torus)] {
            let spec = format!("z:{n}");
            let r = cut(
                m,
                &[CutSet::parse("radial", &spec).unwrap()],
                &CutOptions::default(),
            )
            .unwrap();
            check_cut(m, &r);
            assert_eq!(r.pieces.len(), n, "{name} {spec}");
            let v0 = m.volume() / n as f64;
            // 96 / 3 is whole: the torus' wedges are rotated copies of each other
            let tol = if name == "torus" && n == 3 {
                1e-9
            } else {
                2e-3
            };
            for (k, p) in r.pieces.iter().enumerate() {
                assert_eq!(p.cell, vec![k as u32], "{name} {spec}");
                let v = p.mesh.volume();
                assert!((v - v0).abs() <= tol * v0, "{name} {spec}: {v} vs {v0}");
                // no near-duplicate vertices along the axis: an f32 file holds it closed
                let (q, _) = p.mesh.quantized_f32();
                let closed = tessera_mesh::topology::check_closed(&q);
                assert!(closed.is_ok(), "{name} {spec} wedge {k} as f32: {closed:?}");
            }
            // with slabs first: every slab is cut into n wedges
            let sets = [
                CutSet::parse("slabs", "z:3").unwrap(),
                CutSet::parse("radial", &spec).unwrap(),
            ];
            let r = cut(m, &sets, &CutOptions::default()).unwrap();
            check_cut(m, &r);
            if name == "sphere" {
                assert_eq!(r.pieces.len(), 3 * n, "{name} slabs + {spec}");
            }
        }
    }
}
