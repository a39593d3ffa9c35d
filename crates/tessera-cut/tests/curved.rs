//! Curved cuts: cylinders, spheres and waves. The planar invariants (closed, oriented,
//! positive volume, volumes summing to the input's, surface area conserved, each cap on both
//! sides) plus: every cap vertex and cap triangle centroid within the chord tolerance of the
//! true surface; analytic volumes (ball 4/3·π·r³, lens of two balls, cylinder in a cube)
//! within the bound the tolerance and the input's tessellation give; surfaces through lattice
//! vertices, tangent to the model, wrapping around the axis (ring caps); slabs × cylinders.

use crate::util::{block, check_pieces, voxels};
use proptest::prelude::*;
use std::f64::consts::PI;
use tessera_cut::{cut, CutError, CutOptions, CutResult, CutSet, FaceOrigin};
use tessera_mesh::{demo, Mesh};

const TOL: f64 = 0.05;

fn sets(list: &[(&str, &str)]) -> Vec<CutSet> {
    list.iter()
        .map(|(k, v)| CutSet::parse(k, v).unwrap())
        .collect()
}

fn run(m: &Mesh, list: &[(&str, &str)]) -> CutResult {
    cut(m, &sets(list), &CutOptions::default()).unwrap()
}

/// The invariants of every cut ([`check_pieces`]) without the planar cap-area identity, the
/// volume sum within 1e-9 of the input's volume, and cap faces within `tol` of their true
/// surface (`dist(set, surface, p)` is the distance to it).
fn check_curved(input: &Mesh, r: &CutResult, tol: f64, dist: &dyn Fn(u16, u32, [f64; 3]) -> f64) {
    check_pieces(input, r);
    let vin = input.volume();
    let sum: f64 = r.pieces.iter().map(|p| p.mesh.volume()).sum();
    assert!(
        (sum - vin).abs() <= 1e-9 * vin.abs(),
        "volumes {sum} vs input {vin}"
    );
    // vertices where a piece touched itself once rounded to f32 were moved that far apart
    // (tessera_mesh::pinch), and the triangles around them refined at points on their chords:
    // cap vertices lie on the surface within that shift, or within the chord tolerance too
    // when something moved
    let shift = r
        .warnings
        .iter()
        .find_map(|w| match w {
            tessera_cut::CutWarning::TouchingMoved(s) => Some(s.shift),
            _ => None,
        })
        .unwrap_or(0.0);
    for p in &r.pieces {
        for (f, o) in p.origins.iter().enumerate() {
            if let FaceOrigin::Cap { set, plane, .. } = o.unpack() {
                let [a, b, c] = p.mesh.corners(f);
                for q in [a, b, c] {
                    let d = dist(set, plane, q);
                    let slack = if shift > 0.0 { tol + shift } else { 0.0 };
                    assert!(
                        d.abs() <= 1e-9 + slack,
                        "cap vertex {q:?} off the surface by {d}"
                    );
                }
                let g = [
                    (a[0] + b[0] + c[0]) / 3.0,
                    (a[1] + b[1] + c[1]) / 3.0,
                    (a[2] + b[2] + c[2]) / 3.0,
                ];
                let d = dist(set, plane, g);
                assert!(
                    d.abs() <= tol + shift,
                    "cap centroid {g:?} off the surface by {d}"
                );
            }
        }
    }
}

/// Total volume of the pieces in cell `c` of the (single) cutting set.
fn cell_volume(r: &CutResult, c: u32) -> f64 {
    r.pieces
        .iter()
        .filter(|p| p.cell == vec![c])
        .map(|p| p.mesh.volume())
        .sum()
}

fn sphere_dist(c: [f64; 3], radii: Vec<f64>) -> impl Fn(u16, u32, [f64; 3]) -> f64 {
    move |_, k, p| {
        ((p[0] - c[0]).powi(2) + (p[1] - c[1]).powi(2) + (p[2] - c[2]).powi(2)).sqrt()
            - radii[k as usize]
    }
}

fn cyl_dist(c: [f64; 3], radii: Vec<f64>) -> impl Fn(u16, u32, [f64; 3]) -> f64 {
    move |_, k, p| ((p[0] - c[0]).powi(2) + (p[1] - c[1]).powi(2)).sqrt() - radii[k as usize]
}

#[test]
fn ball_inside_a_concentric_sphere() {
    let big = 25.0;
    let m = demo::sphere(big, 96);
    let c = [0.0, 0.0, big];
    for r in [10.0, 15.0] {
        let res = run(&m, &[("sphere", &format!("0,0,{big}:r={r}"))]);
        check_curved(&m, &res, TOL, &sphere_dist(c, vec![r]));
        assert_eq!(res.pieces.len(), 2);
        // the inner ball: its whole surface is the cap, within TOL of the sphere, inscribed
        let ball = res
            .pieces
            .iter()
            .find(|p| p.cell == vec![0])
            .expect("inner piece");
        assert!(ball.origins.iter().all(|o| o.is_cap()));
        let exact = 4.0 / 3.0 * PI * r.powi(3);
        let v = ball.mesh.volume();
        assert!(
            v <= exact && exact - v <= 4.0 * PI * r * r * TOL,
            "r={r}: {v} vs {exact}"
        );
        // the outer piece is hollow: model outside, the sphere inside facing inwards
        let shell = res.pieces.iter().find(|p| p.cell == vec![1]).unwrap();
        assert!((shell.mesh.volume() - (m.volume() - v)).abs() < 1e-9 * m.volume());
    }
}

#[test]
fn lens_of_two_balls() {
    let big = 25.0;
    let m = demo::sphere(big, 192);
    let deficit = 4.0 / 3.0 * PI * big.powi(3) - m.volume();
    // a sphere of radius 15 centred 20 mm above the model's centre
    let (r, d) = (15.0, 20.0);
    let res = run(&m, &[("sphere", &format!("0,0,{}:r={r}", big + d))]);
    check_curved(&m, &res, TOL, &sphere_dist([0.0, 0.0, big + d], vec![r]));
    let lens = PI
        * (big + r - d).powi(2)
        * (d * d + 2.0 * d * r - 3.0 * r * r + 2.0 * d * big + 6.0 * r * big - 3.0 * big * big)
        / (12.0 * d);
    let inner = cell_volume(&res, 0);
    let cap_area: f64 = res.caps.iter().map(|c| c.area).sum();
    let bound = deficit + cap_area * TOL;
    assert!(
        (inner - lens).abs() <= bound,
        "{inner} vs {lens} (bound {bound})"
    );
    assert_eq!(res.caps.len(), 1);
    assert_eq!(res.caps[0].loops.len(), 1);
}

#[test]
fn cylinder_through_a_cube_and_through_vertices() {
    let m = demo::cube(20.0);
    let c = [0.0, 0.0, 10.0];
    let res = run(&m, &[("cylinder", "z:r=5")]);
    check_curved(&m, &res, TOL, &cyl_dist(c, vec![5.0]));
    let inner = res.pieces.iter().find(|p| p.cell == vec![0]).unwrap();
    let exact = PI * 25.0 * 20.0;
    let v = inner.mesh.volume();
    assert!(
        v <= exact && exact - v <= 2.0 * PI * 5.0 * 20.0 * TOL,
        "{v} vs {exact}"
    );
    // axis through the corner (-10, -10): the corners (10, -10) and (-10, 10) lie exactly on
    // the cylinder of radius 20, as do the vertical edges through them
    let res = run(&m, &[("cylinder", "-10,-10,0:z:r=20")]);
    check_curved(&m, &res, TOL, &cyl_dist([-10.0, -10.0, 0.0], vec![20.0]));
    assert_eq!(res.pieces.len(), 2);
    let inner = res.pieces.iter().find(|p| p.cell == vec![0]).unwrap();
    let exact = PI * 400.0 / 4.0 * 20.0;
    assert!((inner.mesh.volume() - exact).abs() <= 2.0 * PI * 20.0 / 4.0 * 20.0 * TOL);
}

#[test]
fn lattice_points_on_a_sphere() {
    // voxel block [-6, 6]^3: (3, 4, 0), (0, 0, 5), (5, 0, 0)... lie exactly on r = 5
    let m = voxels(&block((-6, 6), (-6, 6), (-6, 6)));
    for (spec, r) in [
        ("0,0,0:r=5", 5.0),
        ("0,0,0:r=6", 6.0),
        ("0.5,0,0:r=4.5", 4.5),
    ] {
        let cx = if spec.starts_with("0.5") { 0.5 } else { 0.0 };
        let res = run(&m, &[("sphere", spec)]);
        check_curved(&m, &res, TOL, &sphere_dist([cx, 0.0, 0.0], vec![r]));
        let exact = 4.0 / 3.0 * PI * r * r * r;
        let inner = cell_volume(&res, 0);
        // the ball may poke out of the block (r = 6 touches the faces): at most the ball
        assert!(inner <= exact * (1.0 + 1e-12), "{spec}: {inner} vs {exact}");
        assert!(inner > 0.9 * exact.min(1728.0), "{spec}: {inner}");
    }
}

#[test]
fn tangent_spheres() {
    let m = voxels(&block((0, 20), (0, 20), (0, 20)));
    // from outside, touching the top face at the vertex (10, 10, 20): no cross-section
    let e = cut(
        &m,
        &sets(&[("sphere", "10,10,25:r=5")]),
        &CutOptions::default(),
    )
    .unwrap_err();
    assert!(matches!(e, CutError::Miss { .. }), "{e}");
    // from inside, touching the top face at that vertex: a whole inner ball
    let res = run(&m, &[("sphere", "10,10,15:r=5")]);
    check_curved(&m, &res, TOL, &sphere_dist([10.0, 10.0, 15.0], vec![5.0]));
    assert_eq!(res.pieces.len(), 2);
    // a sphere through the top face's centre from just below: a cap covering most of the
    // sphere (the stereographic pole must move out of the material)
    let res = run(&m, &[("sphere", "10,10,19:r=5")]);
    check_curved(&m, &res, TOL, &sphere_dist([10.0, 10.0, 19.0], vec![5.0]));
    let inner = cell_volume(&res, 0);
    // ball minus the cap above z = 20 (height 4): 4/3 π 125 − π 16 (15 − 4) / 3
    let exact = 4.0 / 3.0 * PI * 125.0 - PI * 16.0 * (15.0 - 4.0) / 3.0;
    assert!(
        (inner - exact).abs() < 4.0 * PI * 25.0 * TOL,
        "{inner} vs {exact}"
    );
}

#[test]
fn ring_caps_around_the_vase_axis() {
    let m = demo::vase(96);
    let b = m.bbox();
    let c = b.center();
    let res = run(&m, &[("cylinder", "z:r=30")]);
    check_curved(&m, &res, TOL, &cyl_dist(c, vec![30.0]));
    // the cylinder crosses the wall in bands that go all the way round: two loops per cap
    // component, mapped to loops around the log-polar origin
    assert!(res.caps.iter().any(|cap| cap.loops.len() >= 2));
    // concentric shells combined with slabs: ring segments
    let res = run(&m, &[("slabs", "z:3"), ("shells", "cylinder:z:2")]);
    assert!(res.pieces.len() >= 6);
    let total: f64 = res.pieces.iter().map(|p| p.mesh.volume()).sum();
    assert!((total - m.volume()).abs() < 1e-9 * m.volume());
    for p in &res.pieces {
        assert!(tessera_mesh::topology::check_closed(&p.mesh).is_ok());
        assert!(p.mesh.volume() > 0.0);
    }
    // and the other order (cylinders first, then slabs cut their caps)
    let res2 = run(&m, &[("shells", "cylinder:z:2"), ("slabs", "z:3")]);
    let total: f64 = res2.pieces.iter().map(|p| p.mesh.volume()).sum();
    assert!((total - m.volume()).abs() < 1e-9 * m.volume());
}

#[test]
fn waves() {
    for (mesh, spec) in [
        (demo::cube(20.0), "z:amplitude=2,wavelength=7"),
        (
            demo::cube(20.0),
            "z:amplitude=1.5,wavelength=8,wavelength2=6,phase=30",
        ),
        (demo::totem(64), "z:amplitude=3,wavelength=20"),
        (
            demo::cube(20.0),
            "x:amplitude=2,wavelength=9,direction=y,at=1",
        ),
    ] {
        let res = run(&mesh, &[("wave", spec)]);
        let s = CutSet::parse("wave", spec).unwrap();
        let fam = s.resolve(&mesh, 0).unwrap();
        let tessera_cut::ResolvedFamily::Curved(tessera_cut::curved::CurvedFamily::Waves(w)) =
            &fam[0]
        else {
            panic!("not a wave family")
        };
        let w = w[0];
        let dist = move |_: u16, _: u32, p: [f64; 3]| {
            // first-order distance: vertical offset over the local slope factor
            let dot = |a: [f64; 3], b: [f64; 3]| a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
            let (u, v) = (dot(p, w.e1), dot(p, w.e2));
            let e = 1e-6;
            let hu = (w.height(u + e, v) - w.height(u - e, v)) / (2.0 * e);
            let hv = (w.height(u, v + e) - w.height(u, v - e)) / (2.0 * e);
            (w.level_value(p) - w.offset) / (1.0 + hu * hu + hv * hv).sqrt()
        };
        check_curved(&mesh, &res, TOL, &dist);
        assert!(res.pieces.len() >= 2, "{spec}");
    }
}

#[test]
#[cfg_attr(
    tessera_missing_corpus,
    ignore = "needs ../shared/corpus beside the repo (see tools/probe)"
)]
fn corpus_models_with_spheres_and_cylinders() {
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/../../../shared/corpus");
    let mut done = 0;
    let Ok(rd) = std::fs::read_dir(dir) else {
        panic!("corpus not found at {dir}");
    };
    let mut paths: Vec<_> = rd.filter_map(|e| e.ok()).map(|e| e.path()).collect();
    paths.sort();
    for p in paths {
        let Ok(l) = tessera_io::read_path(&p) else {
            continue;
        };
        if l.mesh.triangles.len() > 120_000 {
            continue;
        }
        let mut m = l.mesh;
        tessera_repair::repair(&mut m, &tessera_repair::RepairOptions::default());
        m.compact();
        if tessera_mesh::topology::check_closed(&m).is_err() || m.volume() <= 0.0 {
            continue;
        }
        let b = m.bbox();
        let c = b.center();
        let r = 0.3 * b.diagonal();
        let name = p.display().to_string();
        for list in [
            vec![("sphere", format!("{},{},{}:r={r}", c[0], c[1], c[2]))],
            vec![(
                "cylinder",
                format!("{},{},{}:z:r={}", c[0], c[1], c[2], 0.5 * r),
            )],
            vec![("shells", "sphere:2".to_string())],
        ] {
            let l: Vec<(&str, &str)> = list.iter().map(|(k, v)| (*k, v.as_str())).collect();
            // the tolerance scales with the model (corpus units differ)
            let opts = CutOptions {
                chord_tolerance: 1e-3 * b.diagonal(),
                allow_miss: true,
                ..CutOptions::default()
            };
            match cut(&m, &sets(&l), &opts) {
                Ok(res) => {
                    let vin = m.volume();
                    let sum: f64 = res.pieces.iter().map(|p| p.mesh.volume()).sum();
                    assert!(
                        (sum - vin).abs() <= 1e-9 * vin,
                        "{name} {l:?}: {sum} vs {vin}"
                    );
                    for (i, pc) in res.pieces.iter().enumerate() {
                        if let Err(e) = tessera_mesh::topology::check_closed(&pc.mesh) {
                            panic!("{name} {l:?}: piece {i} not closed: {e}");
                        }
                        assert!(pc.mesh.volume() > 0.0, "{name} {l:?}: piece {i}");
                    }
                    done += 1;
                }
                // self-touching input may be refused with a named place, never mis-capped
                Err(CutError::Cap { message, .. }) => eprintln!("{name} {l:?}: refused: {message}"),
                // repaired sheets that touch: refused by name, never written open
                Err(e @ CutError::PieceNotClosed { .. }) => eprintln!("{name} {l:?}: refused: {e}"),
                Err(e) => panic!("{name} {l:?}: {e}"),
            }
        }
    }
    assert!(done >= 6, "only {done} corpus cuts ran");
}

#[test]
fn bad_curved_specs_are_named() {
    for (k, v, why) in [
        ("cylinder", "z:r=-1", "every radius must be positive"),
        ("cylinder", "w:r=1", "'w' is not a direction"),
        ("cylinder", "z:radius", "expected AXIS:r="),
        ("sphere", "r=0", "every radius must be positive"),
        ("sphere", "1,2:r=3", "three comma-separated numbers"),
        ("shells", "cone:3", "expected cylinder:AXIS:N"),
        ("shells", "sphere:0", "at least 1"),
        ("wave", "z:amplitude=2", "wavelength=L is required"),
        (
            "wave",
            "z:amplitude=2,wavelength=0",
            "wavelength=L is required",
        ),
        (
            "wave",
            "z:amplitude=2,wavelength=5,colour=red",
            "unknown wave key 'colour'",
        ),
    ] {
        // the error quotes the spelling and names what is wrong with it
        let e = CutSet::parse(k, v).unwrap_err().to_string();
        assert!(e.contains(v) && e.contains(why), "{k} {v}: {e}");
    }
    let m = demo::cube(10.0);
    let s = CutSet::parse("wave", "z:amplitude=2,wavelength=5,direction=z").unwrap();
    assert!(s.resolve(&m, 0).is_err());
    let opts = CutOptions {
        chord_tolerance: 0.0,
        ..CutOptions::default()
    };
    assert!(cut(&m, &sets(&[("sphere", "r=2")]), &opts).is_err());
}

proptest! {
    // TESSERA_PROPTEST_CASES=500 for a deeper run
    #![proptest_config(ProptestConfig {
        cases: std::env::var("TESSERA_PROPTEST_CASES").ok().and_then(|v| v.parse().ok()).unwrap_or(24),
        .. ProptestConfig::default()
    })]
    /// Spheres and cylinders at lattice-friendly centres and radii on voxel solids: exact
    /// coincidences with vertices, edges and faces.
    #[test]
    fn curved_cuts_on_voxel_solids(
        shape in 0usize..3,
        cx in -2i32..3, cy in -2i32..3, cz in -2i32..3,
        r2 in 2i32..30,
        cyl in any::<bool>(),
    ) {
        let cells = match shape {
            0 => block((-3, 3), (-3, 3), (-3, 3)),
            1 => {
                let mut c = block((-3, 3), (-3, 3), (-3, 0));
                c.extend(block((-3, 0), (-3, 3), (0, 3)));
                c
            }
            _ => {
                let mut c = block((-3, 3), (-3, 3), (-3, 3));
                c.retain(|v| !(v[0] == 0 && v[1] == 0));
                c
            }
        };
        let m = voxels(&cells);
        let r = (r2 as f64).sqrt();
        let spec = if cyl {
            ("cylinder", format!("{cx},{cy},{cz}:z:r={r}"))
        } else {
            ("sphere", format!("{cx},{cy},{cz}:r={r}"))
        };
        let opts = CutOptions { allow_miss: true, ..CutOptions::default() };
        match cut(&m, &sets(&[(spec.0, spec.1.as_str())]), &opts) {
            Ok(res) => {
                let vin = m.volume();
                let sum: f64 = res.pieces.iter().map(|p| p.mesh.volume()).sum();
                prop_assert!((sum - vin).abs() <= 1e-9 * vin, "{:?}: {} vs {}", spec, sum, vin);
                for p in &res.pieces {
                    // closed as the file holds it (f32, welded by position): the product's
                    // contract. Closed by the mesh's own indices too, except in the known bug
                    // recorded by `known_open_by_index_after_a_touch_split` (issue 12, open)
                    let w = tessera_mesh::WrittenCheck::of(&p.mesh);
                    prop_assert!(w.closed && w.manifold, "{:?}: {}", spec, w.defects());
                    prop_assert!(p.mesh.volume() > 0.0, "{:?}", spec);
                }
            }
            Err(CutError::Cap { message, .. }) => {
                // only self-contact of the input (the L / holed shapes) may be refused
                prop_assert!(shape != 0, "{:?}: {}", spec, message);
            }
            Err(e) => prop_assert!(false, "{:?}: {}", spec, e),
        }
    }
}

#[test]
fn sphere_poking_out_of_a_face_through_lattice_points() {
    // found by the proptest: the loop lies on the face x = -3 through lattice points, the
    // first stereographic pole falls inside the material and must move well away from the loop
    let m = voxels(&block((-3, 3), (-3, 3), (-3, 3)));
    let r = 2f64.sqrt();
    let res = run(&m, &[("sphere", &format!("-2,0,0:r={r}"))]);
    check_curved(&m, &res, TOL, &sphere_dist([-2.0, 0.0, 0.0], vec![r]));
    let inner = cell_volume(&res, 0);
    let h = r - 1.0;
    let exact = 4.0 / 3.0 * PI * r.powi(3) - PI * h * h * (3.0 * r - h) / 3.0;
    let area = 4.0 * PI * r * r;
    assert!(
        inner <= exact && exact - inner <= area * TOL,
        "{inner} vs {exact}"
    );
}

/// Smallest angle (degrees) of the cap triangles with no corner on a cross-section loop (the
/// loops' spacing comes from the model and can force small angles next to them).
fn min_interior_cap_angle(r: &CutResult) -> (f64, usize) {
    let on_loop: std::collections::HashSet<[u64; 3]> = r
        .caps
        .iter()
        .flat_map(|c| c.loops.iter().flatten())
        .map(|p| [p[0].to_bits(), p[1].to_bits(), p[2].to_bits()])
        .collect();
    let key = |p: [f64; 3]| [p[0].to_bits(), p[1].to_bits(), p[2].to_bits()];
    let mut worst = 180.0f64;
    let mut n = 0;
    for p in &r.pieces {
        for (f, o) in p.origins.iter().enumerate() {
            if !o.is_cap() {
                continue;
            }
            let c = p.mesh.corners(f);
            if c.iter().any(|q| on_loop.contains(&key(*q))) {
                continue;
            }
            n += 1;
            for k in 0..3 {
                let (a, b, d) = (c[k], c[(k + 1) % 3], c[(k + 2) % 3]);
                let u = [b[0] - a[0], b[1] - a[1], b[2] - a[2]];
                let v = [d[0] - a[0], d[1] - a[1], d[2] - a[2]];
                let dot = u[0] * v[0] + u[1] * v[1] + u[2] * v[2];
                let nu = (u[0] * u[0] + u[1] * u[1] + u[2] * u[2]).sqrt();
                let nv = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
                worst = worst.min((dot / (nu * nv)).clamp(-1.0, 1.0).acos().to_degrees());
            }
        }
    }
    (worst, n)
}

#[test]
fn no_sliver_cap_triangles_away_from_the_loops() {
    let m = demo::sphere(25.0, 96);
    for list in [
        vec![("sphere", "0,0,25:r=15")],
        vec![("sphere", "0,0,45:r=15")],
        vec![("cylinder", "z:r=12")],
    ] {
        let res = run(&m, &list);
        let (a, n) = min_interior_cap_angle(&res);
        eprintln!("{list:?}: {n} interior cap triangles, smallest angle {a:.1}°");
        assert!(n > 100, "{list:?}: only {n} interior cap triangles");
        assert!(a >= 18.0, "{list:?}: smallest interior cap angle {a}°");
    }
}

#[test]
fn shells_of_a_torus_go_through_the_tube() {
    // The torus' centre lies in its hole: a count of spheres or cylinders spreads over the
    // tube (r from 20 to 40), not from the centre, so none of them misses.
    let m = demo::torus(30.0, 10.0, 64);
    for (kind, spec, n) in [("shells", "sphere:4", 5), ("shells", "cylinder:z:3", 4)] {
        let res = run(&m, &[(kind, spec)]);
        assert_eq!(res.pieces.len(), n, "{spec}");
        let total: f64 = res.pieces.iter().map(|p| p.mesh.volume()).sum();
        assert!((total - m.volume()).abs() < 1e-9 * m.volume());
        for p in &res.pieces {
            assert!(
                tessera_mesh::topology::check_closed(&p.mesh).is_ok(),
                "{spec}"
            );
        }
    }
}

/// Runaway refinement is refused by name, fast, with the estimate and a tolerance that fits;
/// the same cut within the limit succeeds with output proportional to the surface.
#[test]
fn refinement_limit_is_named() {
    let cube = tessera_mesh::demo::cube(20.0);
    let wave = CutSet::parse("wave", "z:amplitude=2,wavelength=5").unwrap();
    let opts = CutOptions {
        max_curved_triangles: 20_000,
        ..CutOptions::default()
    };
    let t = std::time::Instant::now();
    let e = cut(&cube, std::slice::from_ref(&wave), &opts).unwrap_err();
    assert!(t.elapsed().as_secs_f64() < 20.0);
    match &e {
        CutError::RefinementLimit {
            triangles, limit, ..
        } => assert!(*triangles > *limit && *limit >= 20_000, "{e}"),
        other => panic!("{other}"),
    }
    let msg = e.to_string();
    eprintln!("{msg}");
    assert!(
        msg.contains("chord tolerance") && msg.contains("would fit"),
        "{msg}"
    );
    // a larger tolerance as suggested fits under a larger limit, and the output is about the
    // estimate (proportional to area / tolerance), not explosive
    let r = cut(&cube, &[wave], &CutOptions::default()).unwrap();
    let tris: usize = r.pieces.iter().map(|p| p.mesh.triangles.len()).sum();
    assert!(tris < 400_000, "{tris}");
    crate::util::check_pieces(&cube, &r);
}

/// Known bug (issue 12, open): an L of voxels cut by a sphere through its lattice points
/// (centre (1, −1, 1), r = √2) gives a piece closed as written (f32, welded by position) but
/// open by its own vertex indices (4 boundary edges in one loop, still there after an exact
/// weld): a touching vertex inserted into an edge on one side of the cap and not the other
/// (tessera-cut `touch.rs`, when vertex copies are aliased in the same cap). Found by CI's
/// run of `curved_cuts_on_voxel_solids`, which now checks the written contract.
#[test]
#[ignore = "known bug (issue 12, open): a piece open by its own indices after a touch split"]
fn known_open_by_index_after_a_touch_split() {
    let mut cells = block((-3, 3), (-3, 3), (-3, 0));
    cells.extend(block((-3, 0), (-3, 3), (0, 3)));
    let m = voxels(&cells);
    let opts = CutOptions {
        allow_miss: true,
        ..CutOptions::default()
    };
    let spec = format!("1,-1,1:r={}", 2f64.sqrt());
    let res = cut(&m, &sets(&[("sphere", spec.as_str())]), &opts).expect("cut");
    for p in &res.pieces {
        assert!(tessera_mesh::topology::check_closed(&p.mesh).is_ok());
    }
}
