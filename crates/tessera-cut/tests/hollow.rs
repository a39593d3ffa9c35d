//! The Voronoi hollow-out: one closed lattice, ribs at least `rib` wide, keep regions
//! respected, analytic plates, refusals, and a property test over seeds and ribs on a hollow
//! box.

use proptest::prelude::*;
use tessera_cut::voronoi::hollow::{hollow, window_walls, HollowError, HollowSpec, Hollowed};
use tessera_mesh::{Mesh, WrittenCheck};

/// A box `lo..hi` (12 triangles, outward).
fn boxed(lo: [f64; 3], hi: [f64; 3]) -> Mesh {
    let mut m = tessera_mesh::demo::cube(1.0);
    for p in &mut m.positions {
        *p = [
            lo[0] + (p[0] + 0.5) * (hi[0] - lo[0]),
            lo[1] + (p[1] + 0.5) * (hi[1] - lo[1]),
            lo[2] + p[2] * (hi[2] - lo[2]),
        ];
    }
    m
}

/// A closed box of outer size `s` with walls `w` thick: the outer box and the inner one
/// turned inside out (a cavity).
fn hollow_box(s: f64, w: f64) -> Mesh {
    let mut m = boxed([0.0; 3], [s; 3]);
    let mut inner = boxed([w; 3], [s - w; 3]);
    inner.flip();
    m.append(&inner);
    m
}

/// Distance from `p` to the triangle `t` (closest point by the region test).
fn point_triangle(p: [f64; 3], t: [[f64; 3]; 3]) -> f64 {
    use tessera_mesh::vec3::{add, dot, norm, scale, sub};
    let [a, b, c] = t;
    let (ab, ac, ap) = (sub(b, a), sub(c, a), sub(p, a));
    let (d1, d2) = (dot(ab, ap), dot(ac, ap));
    if d1 <= 0.0 && d2 <= 0.0 {
        return norm(ap);
    }
    let bp = sub(p, b);
    let (d3, d4) = (dot(ab, bp), dot(ac, bp));
    if d3 >= 0.0 && d4 <= d3 {
        return norm(bp);
    }
    let vc = d1 * d4 - d3 * d2;
    if vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0 {
        let v = d1 / (d1 - d3);
        return norm(sub(p, add(a, scale(ab, v))));
    }
    let cp = sub(p, c);
    let (d5, d6) = (dot(ab, cp), dot(ac, cp));
    if d6 >= 0.0 && d5 <= d6 {
        return norm(cp);
    }
    let vb = d5 * d2 - d1 * d6;
    if vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0 {
        let w = d2 / (d2 - d6);
        return norm(sub(p, add(a, scale(ac, w))));
    }
    let va = d3 * d6 - d5 * d4;
    if va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0 {
        let w = (d4 - d3) / ((d4 - d3) + (d5 - d6));
        return norm(sub(p, add(b, scale(sub(c, b), w))));
    }
    let den = 1.0 / (va + vb + vc);
    let (v, w) = (vb * den, vc * den);
    norm(sub(p, add(a, add(scale(ab, v), scale(ac, w)))))
}

/// Samples each window wall (corners, edge midpoints, centroids) and returns the smallest
/// distance to any other window's walls.
fn narrowest_rib(h: &Hollowed) -> f64 {
    let walls = window_walls(h);
    let boxes: Vec<([f64; 3], [f64; 3])> = walls
        .iter()
        .map(|(_, ts)| {
            let mut lo = [f64::INFINITY; 3];
            let mut hi = [f64::NEG_INFINITY; 3];
            for t in ts {
                for p in t {
                    for k in 0..3 {
                        lo[k] = lo[k].min(p[k]);
                        hi[k] = hi[k].max(p[k]);
                    }
                }
            }
            (lo, hi)
        })
        .collect();
    let gap = |a: &([f64; 3], [f64; 3]), b: &([f64; 3], [f64; 3])| -> f64 {
        let mut d2 = 0.0;
        for k in 0..3 {
            let g = (b.0[k] - a.1[k]).max(a.0[k] - b.1[k]).max(0.0);
            d2 += g * g;
        }
        d2.sqrt()
    };
    let mut best = f64::INFINITY;
    for (i, (_, ti)) in walls.iter().enumerate() {
        for (j, (_, tj)) in walls.iter().enumerate() {
            if i == j || gap(&boxes[i], &boxes[j]) > best {
                continue;
            }
            for t in ti {
                let m = |a: [f64; 3], b: [f64; 3]| {
                    [
                        (a[0] + b[0]) / 2.0,
                        (a[1] + b[1]) / 2.0,
                        (a[2] + b[2]) / 2.0,
                    ]
                };
                let c = [
                    (t[0][0] + t[1][0] + t[2][0]) / 3.0,
                    (t[0][1] + t[1][1] + t[2][1]) / 3.0,
                    (t[0][2] + t[1][2] + t[2][2]) / 3.0,
                ];
                for p in [
                    t[0],
                    t[1],
                    t[2],
                    m(t[0], t[1]),
                    m(t[1], t[2]),
                    m(t[2], t[0]),
                    c,
                ] {
                    for u in tj {
                        best = best.min(point_triangle(p, *u));
                    }
                }
            }
        }
    }
    best
}

fn one_component(m: &Mesh) -> bool {
    tessera_mesh::components::face_components(m).len() == 1
}

#[test]
fn a_plate_with_two_seeds_keeps_the_analytic_rib() {
    // 40 × 40 × 2 plate, seeds on the top either side of x = 20: the windows are the plate
    // up to x = 20 ∓ rib / 2, the lattice the bar 19..21 × 0..40 × 0..2
    let plate = boxed([0.0; 3], [40.0, 40.0, 2.0]);
    for rib in [1.0, 2.0, 3.5] {
        let spec = HollowSpec::parse_points(
            &format!("rib={rib}"),
            &[[10.0, 20.0, 2.0], [30.0, 20.0, 2.0]],
        )
        .unwrap();
        let h = hollow(&plate, &spec).unwrap();
        assert_eq!(h.report.windows, 2);
        assert!(
            (h.mesh.volume() - rib * 40.0 * 2.0).abs() < 1e-9,
            "{}",
            h.mesh.volume()
        );
        let b = h.mesh.bbox();
        assert!((b.min[0] - (20.0 - rib / 2.0)).abs() < 1e-12);
        assert!((b.max[0] - (20.0 + rib / 2.0)).abs() < 1e-12);
        assert!(WrittenCheck::of(&h.mesh).closed);
        assert!(one_component(&h.mesh));
        assert!((narrowest_rib(&h) - rib).abs() < 1e-9);
    }
}

#[test]
fn a_plate_with_four_seeds_keeps_a_cross() {
    // seeds near the quadrants' centres (not co-circular): two ribs crossing
    let plate = boxed([0.0; 3], [40.0, 40.0, 2.0]);
    let seeds = [
        [10.0, 10.0, 2.0],
        [30.0, 10.0, 2.0],
        [10.0, 30.0, 2.0],
        [30.5, 30.0, 2.0],
    ];
    let spec = HollowSpec::parse_points("rib=2", &seeds).unwrap();
    let h = hollow(&plate, &spec).unwrap();
    assert_eq!(h.report.windows, 4);
    assert!(WrittenCheck::of(&h.mesh).closed);
    assert!(one_component(&h.mesh));
    // about two 2 mm bars across the plate, less their crossing (one bar is slightly tilted)
    let want = 2.0 * (2.0 * 40.0 * 2.0) - 2.0 * 2.0 * 2.0;
    assert!(
        (h.mesh.volume() - want).abs() < 0.05 * want,
        "{}",
        h.mesh.volume()
    );
    assert!(narrowest_rib(&h) >= 2.0 - 1e-9);
}

#[test]
fn the_hollow_vase_is_one_closed_lattice() {
    let vase = tessera_mesh::demo::build("vase?segments=64").unwrap();
    let spec = HollowSpec::parse("voronoi:count=60,rib=2.0,seed=3,keep=z<5,keep=z>115").unwrap();
    let h = hollow(&vase, &spec).unwrap();
    let r = &h.report;
    eprintln!("{r:?}");
    assert!(WrittenCheck::of(&h.mesh).closed);
    assert!(tessera_mesh::topology::check_closed(&h.mesh).is_ok());
    assert!(one_component(&h.mesh));
    let v = h.mesh.volume();
    assert!(v > 0.0 && v < vase.volume(), "{v} of {}", vase.volume());
    assert!(r.windows >= 25, "{} windows", r.windows);
    assert_eq!(r.windows + r.kept + r.solid, r.cells);
    // keep: no window wall below z = 5 or above z = 115
    for (t, &w) in h.wall.iter().enumerate() {
        if w != tessera_cut::voronoi::hollow::NO_WINDOW {
            for p in h.mesh.corners(t) {
                assert!(p[2] >= 5.0 && p[2] <= 115.0, "window wall at {p:?}");
            }
        }
    }
    let rib = narrowest_rib(&h);
    assert!(rib >= 2.0 - 1e-9, "narrowest rib {rib}");
}

#[test]
fn a_solid_without_a_wall_is_refused() {
    let totem = tessera_mesh::demo::build("totem?segments=32").unwrap();
    let spec = HollowSpec::parse("voronoi:count=60,rib=2").unwrap();
    match hollow(&totem, &spec) {
        Err(HollowError::NoWall { thickness, cell }) => assert!(thickness > cell),
        other => panic!("{other:?}"),
    }
}

#[test]
fn bad_parameters_are_refused_by_name() {
    for (text, what) in [
        ("voronoi:rib=0", "rib"),
        ("voronoi:rib=-1", "rib"),
        ("voronoi:rib=abc", "rib"),
        ("voronoi:count=0", "count"),
        ("voronoi:keep=z", "keep"),
        ("voronoi:keep=w<5", "keep"),
        ("voronoi:keep=z<five", "keep"),
        ("voronoi:place=inside", "place"),
        ("voronoi:gap=1", "rib="),
        ("voronoi:colour=3", "unknown key"),
        ("gyroid:count=3", "unknown hollow-out"),
    ] {
        let e = HollowSpec::parse(text).unwrap_err();
        assert!(matches!(e, HollowError::Spec { .. }), "{text}: {e:?}");
        assert!(e.to_string().contains(what), "{text}: {e}");
    }
    // a rib as wide as the cells
    let b = hollow_box(40.0, 2.0);
    let e = hollow(&b, &HollowSpec::parse("voronoi:count=8,rib=40").unwrap()).unwrap_err();
    assert!(matches!(e, HollowError::RibTooWide { .. }), "{e:?}");
    // every window in the kept region
    let e = hollow(
        &b,
        &HollowSpec::parse("voronoi:count=8,rib=1,keep=z<100").unwrap(),
    )
    .unwrap_err();
    assert!(matches!(e, HollowError::AllKept { .. }), "{e:?}");
}

#[test]
fn a_hollow_box_gets_windows_through_its_walls() {
    let b = hollow_box(40.0, 2.0);
    let h = hollow(
        &b,
        &HollowSpec::parse("voronoi:count=24,rib=2,seed=5").unwrap(),
    )
    .unwrap();
    assert!(WrittenCheck::of(&h.mesh).closed);
    assert!(one_component(&h.mesh));
    assert!(h.report.windows >= 12, "{:?}", h.report);
    assert!(h.mesh.volume() < b.volume() && h.mesh.volume() > 0.0);
    // the outer and inner surfaces are joined through the windows: one shell, genus > 0
    let (v, e, f) = {
        let f = h.mesh.triangles.len() as i64;
        (h.mesh.positions.len() as i64, f * 3 / 2, f)
    };
    assert!(v - e + f < 2, "Euler characteristic {}", v - e + f);
    assert!(narrowest_rib(&h) >= 2.0 - 1e-9);
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 12, ..ProptestConfig::default() })]
    #[test]
    fn hollow_boxes_are_closed_lattices(seed in 0u64..10_000, count in 6u32..30, rib in 0.4f64..2.5) {
        let b = hollow_box(40.0, 2.0);
        let spec = HollowSpec::parse(&format!("voronoi:count={count},rib={rib},seed={seed}")).unwrap();
        match hollow(&b, &spec) {
            Ok(h) => {
                prop_assert!(WrittenCheck::of(&h.mesh).closed);
                prop_assert!(one_component(&h.mesh));
                let v = h.mesh.volume();
                prop_assert!(v > 0.0 && v < b.volume());
                prop_assert!(narrowest_rib(&h) >= rib - 1e-9);
            }
            // a degenerate Voronoi configuration may be refused, by name, never mis-cut
            Err(HollowError::Cut(e)) => prop_assert!(matches!(e, tessera_cut::CutError::Voronoi { .. }), "{e:?}"),
            Err(e) => prop_assert!(false, "{e:?}"),
        }
    }
}
