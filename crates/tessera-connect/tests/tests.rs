//! Connectors on real and demo meshes: every piece closed as written, volumes exact up to the
//! connectors' own, pegs and holes exactly the clearance apart, the wall kept around every
//! hole, caps without room listed.

use proptest::prelude::*;
use tessera_connect::{connect, ConnectReport, ConnectorSpec, Kind};
use tessera_cut::{cut, CutOptions, CutResult, CutSet, FaceOrigin};
use tessera_mesh::{topology::WrittenCheck, Mesh};

const CORPUS: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../../shared/corpus");

fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}
fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}
fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}
fn unit(a: [f64; 3]) -> [f64; 3] {
    let l = dot(a, a).sqrt();
    [a[0] / l, a[1] / l, a[2] / l]
}

/// Cuts, adds connectors and checks everything; returns the report.
fn run(mesh: &Mesh, sets: &[CutSet], specs: &[ConnectorSpec]) -> (CutResult, ConnectReport) {
    let opts = CutOptions {
        allow_miss: true,
        ..Default::default()
    };
    let mut r = cut(mesh, sets, &opts).expect("cut");
    let before: Vec<f64> = r.pieces.iter().map(|p| p.mesh.volume()).collect();
    let report = connect(&mut r, specs).expect("connect");
    check(&r, &report, &before, specs);
    (r, report)
}

fn check(r: &CutResult, report: &ConnectReport, before: &[f64], specs: &[ConnectorSpec]) {
    check_from(r, report, before, specs, 0.0);
}

/// [`check`], sampling the wall from `start` mm below the cap's tangent plane (a curved cap
/// falls away from it by up to its sagitta over the wall's radius).
fn check_from(
    r: &CutResult,
    report: &ConnectReport,
    before: &[f64],
    specs: &[ConnectorSpec],
    start: f64,
) {
    assert_eq!(report.cut_pieces, before.len());
    let pins = report.connectors.iter().filter(|c| c.pin.is_some()).count();
    assert_eq!(r.pieces.len(), before.len() + pins);
    // closed as written, and volumes exact up to the connectors'
    let change = report.volume_change(r.pieces.len());
    let scale: f64 = before.iter().sum::<f64>().abs().max(1.0);
    for (i, p) in r.pieces.iter().enumerate() {
        let w = WrittenCheck::of(&p.mesh);
        assert!(w.closed, "piece {i}: {}", w.defects());
        assert_eq!(p.origins.len(), p.mesh.triangles.len());
        let want = before.get(i).copied().unwrap_or(0.0) + change[i];
        let got = p.mesh.volume();
        assert!(
            (got - want).abs() <= 1e-9 * scale,
            "piece {i}: volume {got}, expected {want}"
        );
    }
    for c in &report.connectors {
        let spec = specs
            .iter()
            .find(|s| s.kind == c.kind)
            .expect("a spec of the connector's kind");
        // the connector's own shape (a round one may have become a key)
        let spec = ConnectorSpec::parse(&format!("{},shape={}", spec.spelling(), c.shape))
            .expect("the connector's spec");
        check_clearance(r, c);
        check_wall(r, c, &spec, start);
    }
}

/// A wall face: its unit normal and offset along it.
type Wall = ([f64; 3], f64);

/// Every side wall of a peg or pin has a hole wall facing it, parallel and exactly the
/// clearance away.
fn check_clearance(r: &CutResult, c: &tessera_connect::Connector) {
    let axis = c.axis;
    // `side`: only faces on that side of the cap (−1 below, +1 above; 0: all)
    let walls = |piece: usize, side: f64| -> Vec<Wall> {
        let p = &r.pieces[piece];
        (0..p.mesh.triangles.len())
            .filter(|&f| p.origin(f) == FaceOrigin::Connector { connector: c.index })
            .filter_map(|f| {
                let [a, b, q] = p.mesh.corners(f);
                let n = unit(cross(sub(b, a), sub(q, a)));
                let mid = [0, 1, 2].map(|k| (a[k] + b[k] + q[k]) / 3.0);
                let h = dot(sub(mid, c.position), axis);
                // side walls: at the taper's angle to the axis (chamfers and ends are not)
                let wall = (dot(n, axis).abs() - c.taper.to_radians().sin()).abs() < 1e-9
                    && dot(n, axis).abs() < 0.9;
                (wall && h * side >= 0.0).then(|| (n, dot(n, a)))
            })
            .collect()
    };
    // (male walls, female walls)
    let mut pairs: Vec<(Vec<Wall>, Vec<Wall>)> = Vec::new();
    if let Some((pin, _)) = c.pin {
        pairs.push((walls(pin as usize, -1.0), walls(c.pieces[0] as usize, 0.0)));
        pairs.push((walls(pin as usize, 1.0), walls(c.pieces[1] as usize, 0.0)));
    } else if c.hole_depth[0] == 0.0 {
        pairs.push((
            walls(c.pieces[0] as usize, 0.0),
            walls(c.pieces[1] as usize, 0.0),
        ));
    } else {
        return; // magnet pockets: no male part
    }
    for (male, female) in pairs {
        assert!(
            !male.is_empty() && !female.is_empty(),
            "connector {}",
            c.index
        );
        for (m, off) in &male {
            let facing: Vec<f64> = female
                .iter()
                .filter(|(n, _)| dot(*n, *m) < -1.0 + 1e-9)
                .map(|(_, o)| -o - off)
                .collect();
            assert!(
                !facing.is_empty(),
                "connector {}: no hole wall faces {m:?}",
                c.index
            );
            for gap in facing {
                assert!(
                    (gap - c.clearance).abs() < 1e-9,
                    "connector {}: gap {gap}, clearance {}",
                    c.index,
                    c.clearance
                );
            }
        }
    }
}

/// Samples points around and below each hole: material at the wall's distance, none inside.
fn check_wall(r: &CutResult, c: &tessera_connect::Connector, spec: &ConnectorSpec, start: f64) {
    let n = c.axis;
    let _ = r;
    let e1 = {
        let t = if n[0].abs() < 0.9 {
            [1.0, 0.0, 0.0]
        } else {
            [0.0, 1.0, 0.0]
        };
        unit(cross(t, n))
    };
    let e2 = cross(n, e1);
    let parts = spec.parts();
    for (s, into) in [(0usize, -1.0), (1usize, 1.0)] {
        let depth = c.hole_depth[s];
        if depth == 0.0 {
            continue;
        }
        let prof = if s == 0 {
            &parts.negative
        } else {
            &parts.positive
        };
        let outer = prof.profile().outer_radius();
        let mesh = &r.pieces[c.pieces[s] as usize].mesh;
        let at = |t: f64, rad: f64, th: f64| -> [f64; 3] {
            let mut p = c.position;
            for k in 0..3 {
                p[k] += into * t * n[k] + rad * (th.cos() * e1[k] + th.sin() * e2[k]);
            }
            p
        };
        let inner = spec.size() / 2.0 * 0.8;
        for t in [start + 0.05, depth / 2.0, depth - 0.05] {
            for k in 0..24 {
                let th = 0.1 + std::f64::consts::TAU * k as f64 / 24.0;
                let q = at(t, outer + 0.97 * c.wall, th);
                assert_eq!(
                    tessera_mesh::inside::contains(mesh, q),
                    Some(true),
                    "connector {}: no wall at {q:?} (depth {t})",
                    c.index
                );
            }
            let q = at(t, inner, 0.3);
            assert_eq!(
                tessera_mesh::inside::contains(mesh, q),
                Some(false),
                "connector {}: material inside the hole at {q:?}",
                c.index
            );
        }
        for rad in [0.0, outer] {
            let q = at(depth + 0.97 * c.wall, rad, 0.7);
            assert_eq!(
                tessera_mesh::inside::contains(mesh, q),
                Some(true),
                "connector {}: no floor under the hole at {q:?}",
                c.index
            );
        }
    }
}

fn slabs(s: &str) -> CutSet {
    CutSet::parse("slabs", s).expect("slabs")
}

fn spec(s: &str) -> ConnectorSpec {
    ConnectorSpec::parse(s).expect("spec")
}

#[test]
fn cube_dowels_plugs_keys_magnets() {
    let cube = tessera_mesh::demo::cube(40.0);
    for s in [
        "dowel:d=5,depth=6,clearance=0.15",
        "plug:d=4,depth=5,clearance=0.2,chamfer=0",
        "key:d=6,depth=4",
        "key:shape=hex,d=6,depth=4,clearance=0.1",
        "magnet:d=6,h=3",
    ] {
        let specs = [spec(s)];
        let (_, rep) = run(&cube, &[slabs("z:3")], &specs);
        // 40 mm caps: at least two round connectors each (so the pieces cannot turn), or
        // one key
        let least = if s.starts_with("key") { 1 } else { 2 };
        for plane in 0..2 {
            let k = rep.connectors.iter().filter(|c| c.plane == plane).count();
            assert!(k >= least, "{s}: plane {plane} has {k}");
        }
        assert!(rep.skipped.is_empty() && rep.can_turn.is_empty(), "{s}");
    }
}

#[test]
fn frustum_and_dovetail_keys_are_exact() {
    let cube = tessera_mesh::demo::cube(40.0);
    for s in [
        "plug:shape=frustum,d=6,depth=5,clearance=0.15",
        "key:shape=dovetail,d=6,depth=5",
        "key:shape=hex,taper=4,d=6,depth=4,clearance=0.1",
        "dowel:shape=frustum,taper=3,d=5,depth=6",
    ] {
        let specs = [spec(s)];
        let (_, rep) = run(&cube, &[slabs("z:3")], &specs);
        assert!(rep.connectors.len() >= 2, "{s}: {:?}", rep.skipped);
        assert!(rep.connectors.iter().all(|c| c.taper > 0.0), "{s}");
    }
}

#[test]
fn tilted_and_side_planes() {
    let cube = tessera_mesh::demo::cube(40.0);
    let tilted = CutSet::parse("plane", "20,20,20:1,2,3").expect("plane");
    for set in [slabs("x:2"), slabs("y:3"), tilted] {
        let (_, rep) = run(&cube, std::slice::from_ref(&set), &[spec("dowel")]);
        assert!(!rep.connectors.is_empty(), "{set:?}");
        let (_, rep) = run(
            &cube,
            std::slice::from_ref(&set),
            &[spec("plug:d=3,depth=4")],
        );
        assert!(!rep.connectors.is_empty(), "{set:?}");
    }
}

#[test]
fn grid_caps_split_by_a_later_set() {
    let cube = tessera_mesh::demo::cube(60.0);
    let (_, rep) = run(
        &cube,
        &[slabs("z:2"), slabs("x:2")],
        &[spec("dowel:d=4,depth=5")],
    );
    // the z cap is split by the x plane into two halves, each with its own pair of pieces
    let z_caps: Vec<_> = rep.connectors.iter().filter(|c| c.set == 0).collect();
    let mut pairs: Vec<[u32; 2]> = z_caps.iter().map(|c| c.pieces).collect();
    pairs.sort_unstable();
    pairs.dedup();
    assert_eq!(pairs.len(), 2, "{pairs:?}");
    assert!(rep.connectors.iter().any(|c| c.set == 1));
}

#[test]
fn slabs_thinner_than_the_dowel_get_none_and_are_listed() {
    let cube = tessera_mesh::demo::cube(20.0);
    // 5 mm slabs: a 6 mm deep hole plus its wall does not fit
    let (r, rep) = run(&cube, &[slabs("z:4")], &[spec("dowel:d=5,depth=6")]);
    assert!(rep.connectors.is_empty());
    assert_eq!(rep.skipped.len(), 3);
    assert_eq!(r.pieces.len(), 4);
    // a 2 mm deep dowel fits
    let (_, rep) = run(
        &cube,
        &[slabs("z:4")],
        &[spec("dowel:d=3,depth=2,chamfer=0.2")],
    );
    assert!(!rep.connectors.is_empty(), "{:?}", rep.skipped);
}

#[test]
fn set_and_plane_filters() {
    let cube = tessera_mesh::demo::cube(60.0);
    let specs = [spec("plug:set=2"), spec("dowel:set=1,plane=2")];
    let (_, rep) = run(&cube, &[slabs("z:3"), slabs("x:2")], &specs);
    assert!(rep.connectors.iter().all(|c| match c.set {
        0 => c.plane == 1 && c.kind == Kind::Dowel,
        1 => c.kind == Kind::Plug,
        _ => false,
    }));
    assert!(rep.connectors.iter().any(|c| c.set == 0));
    assert!(rep.connectors.iter().any(|c| c.set == 1));
}

/// The totem with a cavity: its slabs are rings whose width changes with height.
fn hollow_totem() -> Mesh {
    let mut m = tessera_mesh::demo::totem(96);
    let mut inner = m.clone();
    for p in &mut inner.positions {
        *p = [p[0] * 0.55, p[1] * 0.55, p[2] * 0.9 + 7.5];
    }
    for t in &mut inner.triangles {
        t.swap(1, 2);
    }
    m.append(&inner);
    m
}

#[test]
fn hollow_totem_keeps_its_walls() {
    let m = hollow_totem();
    assert!(tessera_mesh::topology::check_closed(&m).is_ok());
    let (_, rep) = run(&m, &[slabs("z:5")], &[spec("dowel:d=3,depth=5")]);
    assert!(!rep.connectors.is_empty());
    let (_, rep) = run(&m, &[slabs("z:5")], &[spec("dowel:d=5,depth=6")]);
    // rings about 7 mm wide: a 5 mm dowel with 1.2 mm walls does not fit, and is listed
    assert!(rep.connectors.len() + rep.skipped.len() >= 4);
}

#[test]
fn vase_walls_are_too_thin_and_listed() {
    let m = tessera_mesh::demo::vase(96);
    let (r, rep) = run(&m, &[slabs("z:4")], &[spec("dowel")]);
    // every cap through the 2.4 mm wall is listed, none gets a hole
    assert!(rep.connectors.is_empty());
    assert!(rep.skipped.len() >= 3);
    assert_eq!(r.pieces.len(), rep.cut_pieces);
    // a tiny magnet pocket does not fit either, but a small one in the 3 mm bottom... no:
    // the bottom is not cut; everything stays as cut
    let (_, rep) = run(
        &m,
        &[slabs("x:2")],
        &[spec("dowel:d=2,depth=3,wall=0.8,chamfer=0.2")],
    );
    assert!(rep.connectors.iter().all(|c| c.set == 0));
}

fn corpus_mesh(name: &str) -> Mesh {
    let l = tessera_io::read_path(std::path::Path::new(&format!("{CORPUS}/{name}")))
        .unwrap_or_else(|e| panic!("{name}: {e}"));
    let mut m = l.mesh;
    tessera_repair::repair(&mut m, &tessera_repair::RepairOptions::default());
    m.compact();
    m
}

#[test]
#[cfg_attr(
    tessera_missing_corpus,
    ignore = "needs ../shared/corpus beside the repo (see tools/probe)"
)]
fn corpus_dowels_and_plugs() {
    let mut placed = 0;
    for name in [
        "bunny00.off",
        "rear_case.stl",
        "1002_tray_bottom.STL",
        "fuze.obj",
        "torus.STL",
        "3DBenchy.stl",
    ] {
        let mut m = corpus_mesh(name);
        // models in metres or inches: scaled to 100 mm
        let size = m.bbox().size();
        let k = 100.0 / size[0].max(size[1]).max(size[2]);
        if !(0.5..=2.0).contains(&k) {
            for p in &mut m.positions {
                *p = p.map(|c| c * k);
            }
        }
        let size = m.bbox().size();
        let d = (size[0].min(size[1]).min(size[2]) / 12.0).clamp(2.0, 6.0);
        for (set, s) in [
            (slabs("z:3"), format!("dowel:d={d:.2},depth={:.2}", 1.2 * d)),
            (slabs("x:2"), format!("plug:d={d:.2},depth={:.2}", d)),
        ] {
            eprintln!("{name}: {set:?} {s}");
            let (_, rep) = run(&m, &[set], &[spec(&s)]);
            eprintln!(
                "  {} placed, skipped {:?}",
                rep.connectors.len(),
                rep.skipped
            );
            placed += rep.connectors.len();
        }
    }
    assert!(placed >= 10, "only {placed} connectors on the corpus");
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 24, ..ProptestConfig::default() })]

    /// Random plane directions through a sphere and random connector sizes: closed pieces,
    /// exact volumes, exact clearances, walls kept.
    #[test]
    fn random_planes_through_a_sphere(
        nx in -1.0f64..1.0, ny in -1.0f64..1.0, nz in 0.1f64..1.0,
        d in 2.0f64..8.0, depth in 2.0f64..9.0, c in 0.0f64..0.4, kind in 0usize..4,
    ) {
        let m = tessera_mesh::demo::sphere(30.0, 48);
        let set = CutSet::parse("plane", &format!("0.3,-0.2,0.1:{nx},{ny},{nz}")).unwrap();
        let k = ["dowel", "plug", "key", "magnet"][kind];
        let s = spec(&format!("{k}:d={d},depth={depth},clearance={c},chamfer=0.3"));
        let (_, rep) = run(&m, &[set], &[s]);
        prop_assert!(!rep.connectors.is_empty() || !rep.skipped.is_empty());
    }
}

#[test]
fn coupon_pairs_fit_by_geometry() {
    for s in [
        "dowel:d=5,depth=6",
        "plug:d=4,depth=5",
        "key:shape=hex,d=6",
        "magnet",
    ] {
        let base = spec(s);
        let c = tessera_connect::coupon::coupon(&base, &[0.05, 0.1, 0.15, 0.2, 0.3, 0.4])
            .expect("coupon");
        for p in &c.cut.pieces {
            assert!(WrittenCheck::of(&p.mesh).closed, "{s}");
        }
        for (k, con) in c.report.connectors.iter().enumerate() {
            assert_eq!(con.clearance, [0.05, 0.1, 0.15, 0.2, 0.3, 0.4][k]);
            let mut sp = base.clone();
            sp.clearance = con.clearance;
            check_clearance(&c.cut, con);
            check_wall(&c.cut, con, &sp, 0.0);
        }
    }
}

#[test]
fn a_cap_with_room_for_one_round_dowel_gets_a_square_one() {
    let cube = tessera_mesh::demo::cube(11.0);
    let (_, rep) = run(&cube, &[slabs("z:2")], &[spec("dowel:d=4,depth=2")]);
    assert_eq!(rep.connectors.len(), 1, "{:?}", rep.skipped);
    assert_eq!(rep.connectors[0].shape, "square");
    assert!(rep.can_turn.is_empty());
    // a cap too small for the square keeps its round dowel and is listed
    let cube = tessera_mesh::demo::cube(9.0);
    let (_, rep) = run(&cube, &[slabs("z:2")], &[spec("dowel:d=4,depth=2")]);
    assert_eq!(rep.connectors.len(), 1, "{:?}", rep.skipped);
    assert_eq!(rep.connectors[0].shape, "cylinder");
    assert_eq!(rep.can_turn.len(), 1);
}

/// The sagitta of a sphere or cylinder of radius `big` over a disc of radius `r`.
fn sagitta(big: f64, r: f64) -> f64 {
    big - (big * big - r * r).sqrt()
}

/// Where the wall samples of a curved cap start below its tangent plane: the surface's
/// sagitta over the wall's radius, plus the chord tolerance the cut's facets may lie inside
/// the true surface (a sample nearer than that can be outside the piece without any breach:
/// proptest found one 0.02 mm inside a cylinder of radius 17.96).
fn entry(big: f64, r: f64) -> f64 {
    sagitta(big, r) + tessera_cut::DEFAULT_CHORD_TOLERANCE
}

/// Cuts a 50 mm cube (on z = 0) by a cylinder or sphere of radius 15 around its centre, adds
/// the connectors and checks them (closed, volumes, clearance, wall), then that every one
/// lies on the surface with its axis along the surface's normal, and that its built volume is
/// its profile's up to the surface's sagitta under it.
fn curved_run(set: CutSet, spec_text: &str, cylinder: bool) -> (CutResult, ConnectReport) {
    let big = 15.0;
    let cube = tessera_mesh::demo::cube(50.0);
    let center = [0.0, 0.0, 25.0];
    let specs = [spec(spec_text)];
    let opts = CutOptions {
        allow_miss: true,
        ..Default::default()
    };
    let mut r = cut(&cube, &[set], &opts).expect("cut");
    let before: Vec<f64> = r.pieces.iter().map(|p| p.mesh.volume()).collect();
    let rep = connect(&mut r, &specs).expect("connect");
    // the widest outline placed (a round connector may have become a square key)
    let parts_of = |c: &tessera_connect::Connector| {
        ConnectorSpec::parse(&format!("{},shape={}", specs[0].spelling(), c.shape))
            .expect("the connector's own shape")
            .parts()
    };
    let outer = rep
        .connectors
        .iter()
        .map(|c| {
            let p = parts_of(c);
            p.negative
                .profile()
                .outer_radius()
                .max(p.positive.profile().outer_radius())
        })
        .fold(0.0, f64::max);
    check_from(&r, &rep, &before, &specs, entry(big, outer + specs[0].wall));
    assert!(!rep.connectors.is_empty(), "{spec_text}: {:?}", rep.skipped);
    for c in &rep.connectors {
        let mut radial = sub(c.position, center);
        if cylinder {
            radial[2] = 0.0;
        }
        let dist = dot(radial, radial).sqrt();
        // on the cap (the cut's chord tolerance), the axis along the normal (within 1°)
        assert!(
            (dist - big).abs() < 0.05,
            "connector {} at {dist} from the axis",
            c.index
        );
        let cosine = dot(unit(radial), c.axis);
        assert!(
            cosine > 1f64.to_radians().cos(),
            "connector {}: axis {cosine}",
            c.index
        );
        // the built volume is the profile's, give or take the sagitta under the outline
        let parts = parts_of(c);
        for (s, part) in [&parts.negative, &parts.positive].into_iter().enumerate() {
            let prof = part.profile();
            let built = c.removed[s] + c.added[s];
            let r0 = prof.outer_radius();
            let slack = std::f64::consts::PI * r0 * r0 * sagitta(big, r0);
            assert!(
                (built - prof.volume()).abs() <= slack,
                "connector {} side {s}: built {built}, profile {}, slack {slack}",
                c.index,
                prof.volume()
            );
            assert!(built > 0.0);
        }
    }
    (r, rep)
}

#[test]
fn cylinder_caps_get_dowels_and_plugs_along_the_normal() {
    for s in [
        "dowel:d=5,depth=6",
        "plug:d=5,depth=5,clearance=0.2",
        "magnet:d=6,h=3,chamfer=0",
    ] {
        let set = CutSet::parse("cylinder", "z:r=15").expect("cylinder");
        let (_, rep) = curved_run(set, s, true);
        // a 15 mm cylinder 50 mm tall has room for several, at least the spacing apart
        assert!(rep.connectors.len() >= 2, "{s}: {}", rep.connectors.len());
        assert!(rep.can_turn.is_empty(), "{s}");
        for (i, a) in rep.connectors.iter().enumerate() {
            for b in &rep.connectors[i + 1..] {
                let d = sub(a.position, b.position);
                assert!(dot(d, d).sqrt() >= 30.0 - 1e-9, "{s}: spacing");
            }
        }
    }
}

/// One round connector on a curved cap becomes a square key, as on a flat cap, so the pieces
/// cannot turn about it; the key is checked like every connector (closed, clearance, wall).
#[test]
fn a_curved_cap_with_one_round_dowel_gets_a_square_one() {
    for (set, cylinder) in [
        (CutSet::parse("cylinder", "z:r=15").expect("cylinder"), true),
        (CutSet::parse("sphere", "r=15").expect("sphere"), false),
    ] {
        let (_, rep) = curved_run(set, "dowel:d=3,depth=4,count=1", cylinder);
        assert_eq!(rep.connectors.len(), 1, "{:?}", rep.skipped);
        assert_eq!(rep.connectors[0].shape, "square");
        assert!(rep.can_turn.is_empty(), "{:?}", rep.can_turn);
    }
}

/// Flat and curved caps in one cut: a slab plane splits a cylinder cut in two, so two curved
/// caps (built side by side, sharing no piece) follow the flat caps. Every connector is
/// checked through its own number on its faces (clearance, wall), and the numbers run
/// 0..n in cap order.
#[test]
fn flat_and_curved_caps_numbered_in_cap_order() {
    let cube = tessera_mesh::demo::cube(50.0);
    let sets = [
        CutSet::parse("cylinder", "z:r=15").expect("cylinder"),
        slabs("z:2"),
    ];
    let specs = [spec("dowel:d=4,depth=4")];
    let opts = CutOptions {
        allow_miss: true,
        ..Default::default()
    };
    let mut r = cut(&cube, &sets, &opts).expect("cut");
    let before: Vec<f64> = r.pieces.iter().map(|p| p.mesh.volume()).collect();
    let rep = connect(&mut r, &specs).expect("connect");
    check_from(
        &r,
        &rep,
        &before,
        &specs,
        entry(15.0, 2.5 * 2f64.sqrt() + 2.0),
    );
    let curved = rep
        .connectors
        .iter()
        .filter(|c| c.axis[2].abs() < 0.5)
        .count();
    assert!(curved >= 2, "{curved} curved of {}", rep.connectors.len());
    assert!(rep.connectors.len() > curved, "no flat ones");
    for (k, c) in rep.connectors.iter().enumerate() {
        assert_eq!(c.index as usize, k);
    }
}

#[test]
fn sphere_caps_get_dowels_and_plugs_along_the_normal() {
    for s in ["dowel:d=5,depth=6", "plug:d=5,depth=5,clearance=0.2"] {
        let set = CutSet::parse("sphere", "r=15").expect("sphere");
        let (_, rep) = curved_run(set, s, false);
        assert!(rep.connectors.len() >= 2, "{s}: {}", rep.connectors.len());
    }
}

#[test]
fn a_cap_curving_more_than_the_chamfer_is_listed() {
    // a 6 mm ball: a dowel's 3 mm-radius entry falls 0.8 mm, more than its 0.4 mm chamfer
    let cube = tessera_mesh::demo::cube(50.0);
    let set = CutSet::parse("sphere", "r=6").expect("sphere");
    let mut r = cut(&cube, &[set], &CutOptions::default()).expect("cut");
    let rep = connect(&mut r, &[spec("dowel:d=5,depth=3")]).expect("connect");
    assert!(rep.connectors.is_empty());
    assert_eq!(rep.skipped.len(), 1);
    let tessera_connect::SkipReason::Build { message } = &rep.skipped[0].reason else {
        panic!("{:?}", rep.skipped)
    };
    assert!(message.contains("curves"), "{message}");
    assert!(r.pieces.iter().all(|p| WrittenCheck::of(&p.mesh).closed));
}

#[test]
fn wave_caps_get_connectors() {
    // a gentle wave (2 mm high, 60 mm long) across a 50 mm cube: curved, every check held
    let cube = tessera_mesh::demo::cube(50.0);
    let set = CutSet::parse("wave", "z:amplitude=2,wavelength=60").expect("wave");
    let specs = [spec("dowel:d=5,depth=6")];
    let mut r = cut(&cube, &[set], &CutOptions::default()).expect("cut");
    let before: Vec<f64> = r.pieces.iter().map(|p| p.mesh.volume()).collect();
    let rep = connect(&mut r, &specs).expect("connect");
    // curvature 2·(2π/60)² ≈ 1/46 mm: a sagitta under 0.3 mm over the wall's radius
    check_from(&r, &rep, &before, &specs, 0.3);
    assert!(rep.connectors.len() >= 2, "{:?}", rep.skipped);
    for c in &rep.connectors {
        // mostly up the wave's axis, never along the flat plane's normal exactly
        assert!(c.axis[2] > 0.9, "{:?}", c.axis);
    }
}

#[test]
fn thin_curved_walls_get_none_and_are_listed() {
    // the vase's 2.4 mm wall cut by a sphere: its caps are thin bands, no dowel fits
    let m = tessera_mesh::demo::vase(96);
    let set = CutSet::parse("sphere", "r=40").expect("sphere");
    let mut r = cut(&m, &[set], &CutOptions::default()).expect("cut");
    let before: Vec<f64> = r.pieces.iter().map(|p| p.mesh.volume()).collect();
    let specs = [spec("dowel")];
    let rep = connect(&mut r, &specs).expect("connect");
    check(&r, &rep, &before, &specs);
    assert!(rep.connectors.is_empty());
    assert!(!rep.skipped.is_empty());
    // too narrow from the edge, or no place keeping the wall for the hole's depth
    assert!(rep.skipped.iter().all(|s| matches!(
        s.reason,
        tessera_connect::SkipReason::TooSmall { .. } | tessera_connect::SkipReason::NoWall { .. }
    )));
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 8, ..ProptestConfig::default() })]

    /// Cylinders of random radius and axis point through a cube, random dowels and plugs:
    /// closed pieces, volumes as built, exact clearances, walls kept, axes radial.
    #[test]
    fn random_cylinders_through_a_cube(
        x in -4.0f64..4.0, y in -4.0f64..4.0, big in 13.0f64..19.0,
        d in 3.0f64..6.0, depth in 3.0f64..7.0, c in 0.05f64..0.3, plug in any::<bool>(),
    ) {
        let cube = tessera_mesh::demo::cube(50.0);
        let set = CutSet::parse("cylinder", &format!("{x},{y},25:z:r={big}")).unwrap();
        let k = if plug { "plug" } else { "dowel" };
        let specs = [spec(&format!("{k}:d={d},depth={depth},clearance={c}"))];
        let mut r = cut(&cube, &[set], &CutOptions::default()).unwrap();
        let before: Vec<f64> = r.pieces.iter().map(|p| p.mesh.volume()).collect();
        let rep = connect(&mut r, &specs).unwrap();
        let outer = specs[0].parts().negative.profile().outer_radius()
            .max(specs[0].parts().positive.profile().outer_radius());
        check_from(&r, &rep, &before, &specs, entry(big, outer + specs[0].wall));
        for con in &rep.connectors {
            let radial = [con.position[0] - x, con.position[1] - y, 0.0];
            prop_assert!((dot(radial, radial).sqrt() - big).abs() < 0.05);
            prop_assert!(dot(unit(radial), con.axis) > 1f64.to_radians().cos());
        }
        // a cap that got none says why
        prop_assert!(!rep.connectors.is_empty() || !rep.skipped.is_empty());
    }
}

/// Known bug (issue 16, open): a plug on a cylinder cap whose peg and hole walls differ by
/// 1.5e-9 mm more than the clearance (gap 0.0499999985 for 0.05), over the 1e-9 the clearance
/// check allows. Found by CI's run of `random_cylinders_through_a_cube` at the end of the
/// session of 22 Dec; not yet traced (it is not the square key: it fails without it too).
#[test]
#[ignore = "known bug (issue 16, open): a curved plug's clearance off by 1.5e-9 mm"]
fn known_curved_plug_clearance_off() {
    let (x, big, d, c) = (
        3.777419092434981,
        17.795841570109864,
        3.933344232572914,
        0.05,
    );
    let cube = tessera_mesh::demo::cube(50.0);
    let set = CutSet::parse("cylinder", &format!("{x},0,25:z:r={big}")).expect("cylinder");
    let specs = [spec(&format!("plug:d={d},depth=3,clearance={c}"))];
    let mut r = cut(&cube, &[set], &CutOptions::default()).expect("cut");
    let before: Vec<f64> = r.pieces.iter().map(|p| p.mesh.volume()).collect();
    let rep = connect(&mut r, &specs).expect("connect");
    let outer = specs[0]
        .parts()
        .negative
        .profile()
        .outer_radius()
        .max(specs[0].parts().positive.profile().outer_radius());
    check_from(&r, &rep, &before, &specs, entry(big, outer + specs[0].wall));
}

#[test]
fn a_curved_cap_split_on_one_side_places_on_the_shared_part() {
    // the totem cut by a 14 mm cylinder: the outside falls into two pieces, so the inside's
    // cap meets each on a part of it only; the places tried lie on that part (before, they
    // were taken from the whole inside cap and failed with "no cap faces under the connector")
    let m = tessera_mesh::demo::build("totem").expect("totem");
    let set = CutSet::parse("cylinder", "z:r=14").expect("cylinder");
    let mut r = cut(&m, &[set], &CutOptions::default()).expect("cut");
    let before: Vec<f64> = r.pieces.iter().map(|p| p.mesh.volume()).collect();
    let specs = [spec("dowel")];
    let rep = connect(&mut r, &specs).expect("connect");
    let outer = specs[0].parts().negative.profile().outer_radius();
    check_from(
        &r,
        &rep,
        &before,
        &specs,
        entry(14.0, outer + specs[0].wall),
    );
    for s in &rep.skipped {
        assert!(
            !matches!(&s.reason, tessera_connect::SkipReason::Build { message } if message.contains("no cap faces")),
            "{s:?}"
        );
    }
    // the totem's shell outside 14 mm is thinner than a 6 mm hole and its wall: listed as such
    assert!(rep.connectors.len() + rep.skipped.len() >= 2);
}
