//! Voronoi sets: the cells of known seeds against independently computed cells, the
//! invariants of every cut (closed pieces, volumes, planar shared caps), combinations with
//! other sets, seed placements and Lloyd relaxation.

use crate::util::check_cut;
use tessera_cut::voronoi::{self, VoronoiSpec};
use tessera_cut::{cut, CutOptions, CutResult, CutSet, FaceOrigin};
use tessera_mesh::Mesh;

fn voronoi_cut(m: &Mesh, text: &str) -> CutResult {
    let set = CutSet::parse("voronoi", text).unwrap();
    let r = cut(m, &[set], &CutOptions::default()).unwrap_or_else(|e| panic!("{text}: {e}"));
    check_cut(m, &r);
    r
}

fn seeds_text(seeds: &[[f64; 3]]) -> String {
    seeds
        .iter()
        .map(|s| format!("{} {} {}\n", s[0], s[1], s[2]))
        .collect()
}

/// Writes the seeds to a temporary file and returns the spec text naming it.
fn with_seeds(name: &str, seeds: &[[f64; 3]]) -> String {
    let dir = std::env::temp_dir().join(format!("tessera-voronoi-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let p = dir.join(name);
    std::fs::write(&p, seeds_text(seeds)).unwrap();
    format!("seeds={}", p.display())
}

/// A convex polygon clipped by the half-plane nearer to `a` than to `b` (2D, independent of
/// the crate's code).
fn clip2(poly: &[[f64; 2]], a: [f64; 2], b: [f64; 2]) -> Vec<[f64; 2]> {
    clip2_gap(poly, a, b, 0.0)
}

/// [`clip2`] keeping only what lies at least `half` from the bisector.
fn clip2_gap(poly: &[[f64; 2]], a: [f64; 2], b: [f64; 2], half: f64) -> Vec<[f64; 2]> {
    let len = ((b[0] - a[0]).powi(2) + (b[1] - a[1]).powi(2)).sqrt();
    let f = |p: [f64; 2]| {
        (p[0] - a[0]).powi(2) + (p[1] - a[1]).powi(2)
            - (p[0] - b[0]).powi(2)
            - (p[1] - b[1]).powi(2)
            + 2.0 * half * len
    };
    let mut out = Vec::new();
    for i in 0..poly.len() {
        let (p, q) = (poly[i], poly[(i + 1) % poly.len()]);
        let (fp, fq) = (f(p), f(q));
        if fp <= 0.0 {
            out.push(p);
        }
        if (fp < 0.0) != (fq < 0.0) && fp != 0.0 && fq != 0.0 {
            let t = fp / (fp - fq);
            out.push([p[0] + t * (q[0] - p[0]), p[1] + t * (q[1] - p[1])]);
        }
    }
    out
}

fn area2(p: &[[f64; 2]]) -> f64 {
    let mut a = 0.0;
    for i in 0..p.len() {
        let (u, v) = (p[i], p[(i + 1) % p.len()]);
        a += u[0] * v[1] - u[1] * v[0];
    }
    0.5 * a.abs()
}

#[test]
fn cube_cells_of_known_seeds_are_the_analytic_prisms() {
    // Seeds at one height: the cells are prisms over the 2D Voronoi cells of the square.
    let cube = tessera_mesh::demo::cube(20.0);
    let s2 = [
        [-5.0, -5.5],
        [5.5, -6.0],
        [-6.0, 4.5],
        [4.0, 5.0],
        [0.5, -0.25],
    ];
    let seeds: Vec<[f64; 3]> = s2.iter().map(|p| [p[0], p[1], 10.0]).collect();
    let r = voronoi_cut(&cube, &with_seeds("prisms.txt", &seeds));
    assert_eq!(r.pieces.len(), 5);
    for (k, s) in s2.iter().enumerate() {
        let mut poly = vec![[-10.0, -10.0], [10.0, -10.0], [10.0, 10.0], [-10.0, 10.0]];
        for (m, t) in s2.iter().enumerate() {
            if m != k {
                poly = clip2(&poly, *s, *t);
            }
        }
        let want = area2(&poly) * 20.0;
        let p = r
            .pieces
            .iter()
            .find(|p| p.cell == vec![k as u32])
            .unwrap_or_else(|| panic!("no piece for seed {k}"));
        let v = p.mesh.volume();
        assert!((v - want).abs() < 1e-9 * want, "cell {k}: {v} vs {want}");
        // every analytic vertex (top and bottom) is a vertex of the piece
        for q in &poly {
            for z in [0.0, 20.0] {
                let found =
                    p.mesh.positions.iter().any(|x| {
                        (x[0] - q[0]).abs() < 1e-9 && (x[1] - q[1]).abs() < 1e-9 && x[2] == z
                    });
                assert!(found, "cell {k}: vertex {q:?} at z {z} missing");
            }
        }
    }
}

#[test]
fn gap_removes_the_grout_between_the_analytic_prisms() {
    let cube = tessera_mesh::demo::cube(20.0);
    let s2 = [
        [-5.0, -5.5],
        [5.5, -6.0],
        [-6.0, 4.5],
        [4.0, 5.0],
        [0.5, -0.25],
    ];
    let seeds: Vec<[f64; 3]> = s2.iter().map(|p| [p[0], p[1], 10.0]).collect();
    let text = format!("{},gap=0.8", with_seeds("gap.txt", &seeds));
    let set = CutSet::parse("voronoi", &text).unwrap();
    let r = cut(&cube, &[set], &CutOptions::default()).unwrap();
    let grout = r
        .warnings
        .iter()
        .find_map(|w| match w {
            tessera_cut::CutWarning::Grout { volume, .. } => Some(*volume),
            _ => None,
        })
        .expect("the grout volume is reported");
    let mut sum = 0.0;
    for (k, s) in s2.iter().enumerate() {
        let mut poly = vec![[-10.0, -10.0], [10.0, -10.0], [10.0, 10.0], [-10.0, 10.0]];
        for (m, t) in s2.iter().enumerate() {
            if m != k {
                poly = clip2_gap(&poly, *s, *t, 0.4);
            }
        }
        let want = area2(&poly) * 20.0;
        let p = r.pieces.iter().find(|p| p.cell == vec![k as u32]).unwrap();
        assert!(tessera_mesh::topology::check_closed(&p.mesh).is_ok());
        let v = p.mesh.volume();
        assert!((v - want).abs() < 1e-9 * want, "cell {k}: {v} vs {want}");
        sum += v;
        // every vertex at least half the gap from every other cell's bisector
        for q in &p.mesh.positions {
            for (m, t) in s2.iter().enumerate() {
                if m == k {
                    continue;
                }
                let len = ((t[0] - s[0]).powi(2) + (t[1] - s[1]).powi(2)).sqrt();
                let dist = ((q[0] - t[0]).powi(2) + (q[1] - t[1]).powi(2)
                    - (q[0] - s[0]).powi(2)
                    - (q[1] - s[1]).powi(2))
                    / (2.0 * len);
                assert!(dist >= 0.4 - 1e-9, "cell {k}: {q:?} {dist} from cell {m}");
            }
        }
    }
    assert!((sum + grout - 8000.0).abs() < 1e-6, "{sum} + {grout}");
    // and on a curved model: closed pieces, volume plus grout is the input's
    let m = tessera_mesh::demo::build("sphere").unwrap();
    let set = CutSet::parse("voronoi", "count=20,seed=4,gap=1.5").unwrap();
    let r = cut(&m, &[set], &CutOptions::default()).unwrap();
    let v: f64 = r.pieces.iter().map(|p| p.mesh.volume()).sum();
    let g: f64 = r
        .warnings
        .iter()
        .filter_map(|w| match w {
            tessera_cut::CutWarning::Grout { volume, .. } => Some(*volume),
            _ => None,
        })
        .sum();
    assert!(g > 0.0);
    assert!((v + g - m.volume()).abs() < 1e-6 * m.volume());
    for p in &r.pieces {
        assert!(tessera_mesh::topology::check_closed(&p.mesh).is_ok());
        assert!(tessera_mesh::WrittenCheck::of(&p.mesh).closed);
    }
}

#[test]
fn cube_cells_of_general_seeds_match_nearest_seed_sampling() {
    // Twelve seeds in general position: each cell's volume against a 60³ sampling by
    // nearest seed, and each Voronoi vertex inside the cube equidistant from its four seeds
    // and a vertex of all four pieces.
    let cube = tessera_mesh::demo::cube(20.0);
    let mut rng = crate::util::Rng(0xbeef);
    let seeds: Vec<[f64; 3]> = (0..12)
        .map(|_| {
            [
                rng.range(-9.0, 9.0),
                rng.range(-9.0, 9.0),
                rng.range(1.0, 19.0),
            ]
        })
        .collect();
    let r = voronoi_cut(&cube, &with_seeds("general.txt", &seeds));
    let n = 60;
    let mut count = vec![0usize; seeds.len()];
    for i in 0..n {
        for j in 0..n {
            for k in 0..n {
                let p = [
                    -10.0 + 20.0 * (i as f64 + 0.5) / n as f64,
                    -10.0 + 20.0 * (j as f64 + 0.5) / n as f64,
                    20.0 * (k as f64 + 0.5) / n as f64,
                ];
                let d = |s: &[f64; 3]| (0..3).map(|c| (p[c] - s[c]).powi(2)).sum::<f64>();
                let best = (0..seeds.len())
                    .min_by(|&a, &b| d(&seeds[a]).total_cmp(&d(&seeds[b])))
                    .unwrap();
                count[best] += 1;
            }
        }
    }
    let cell = 8000.0 / (n * n * n) as f64;
    for (k, &c) in count.iter().enumerate() {
        let v: f64 = r
            .pieces
            .iter()
            .filter(|p| p.cell == vec![k as u32])
            .map(|p| p.mesh.volume())
            .sum();
        let want = c as f64 * cell;
        assert!(
            (v - want).abs() < 0.03 * want + 20.0,
            "cell {k}: {v} vs sampled {want}"
        );
    }
    // Voronoi vertices inside: equidistant from their four seeds, shared by four pieces
    let set = CutSet::parse("voronoi", &with_seeds("general2.txt", &seeds)).unwrap();
    let CutSet::Voronoi(spec) = set else {
        unreachable!()
    };
    let d = voronoi::resolve(&spec, &cube, 0).unwrap();
    let mut inner = 0;
    for (key, p) in d.vkeys.iter().zip(&d.vpos) {
        if d.is_box(key[3])
            || p[0].abs() >= 10.0
            || p[1].abs() >= 10.0
            || !(0.0..20.0).contains(&p[2])
        {
            continue;
        }
        inner += 1;
        let dist: Vec<f64> = key
            .iter()
            .map(|&s| {
                (0..3)
                    .map(|c| (p[c] - d.seeds[s as usize][c]).powi(2))
                    .sum::<f64>()
                    .sqrt()
            })
            .collect();
        for x in &dist {
            assert!((x - dist[0]).abs() < 1e-9, "{dist:?}");
        }
        for &s in key {
            let piece = r.pieces.iter().find(|q| q.cell == vec![s]).unwrap();
            assert!(
                piece.mesh.positions.contains(p),
                "vertex {p:?} missing from cell {s}"
            );
        }
    }
    assert!(inner > 0, "no Voronoi vertex inside the cube");
}

#[test]
fn caps_lie_on_their_bisector_and_join_neighbours() {
    let torus = tessera_mesh::demo::torus(20.0, 7.0, 64);
    let r = voronoi_cut(&torus, "count=30,seed=5");
    assert!(r.pieces.len() >= 30);
    for p in &r.pieces {
        assert!(!p.neighbors.is_empty());
        for (f, o) in p.origins.iter().enumerate() {
            if let FaceOrigin::Cap { plane, .. } = o.unpack() {
                let c = &r.caps.iter().find(|c| c.plane == plane).unwrap();
                let t = p.mesh.triangles[f];
                let q0 = p.mesh.positions[t[0] as usize];
                for &v in &t {
                    let q = p.mesh.positions[v as usize];
                    let d: f64 = (0..3).map(|k| (q[k] - q0[k]) * c.normal[k]).sum();
                    assert!(d.abs() < 1e-9, "cap {plane} not planar: {d}");
                }
            }
        }
    }
}

#[test]
fn voronoi_on_demo_models_and_after_slabs() {
    for (name, text) in [
        ("sphere", "count=40,seed=7"),
        ("vase", "count=40,seed=2,place=surface"),
        ("totem", "count=25,seed=9,density=0,0,60:30"),
    ] {
        let m = tessera_mesh::demo::build(name).unwrap();
        let r = voronoi_cut(&m, text);
        assert!(r.pieces.len() >= 10, "{name}: {} pieces", r.pieces.len());
    }
    let m = tessera_mesh::demo::build("sphere").unwrap();
    let sets = [
        CutSet::parse("slabs", "z:3").unwrap(),
        CutSet::parse("voronoi", "count=20,seed=3").unwrap(),
    ];
    let r = cut(&m, &sets, &CutOptions::default()).unwrap();
    check_cut(&m, &r);
    assert!(r.pieces.iter().all(|p| p.cell.len() == 2));
    assert!(r.pieces.len() > 20);
}

#[test]
fn lloyd_steps_never_increase_the_energy() {
    let m = tessera_mesh::demo::build("sphere").unwrap();
    let mut last = f64::INFINITY;
    for k in 0..4 {
        let spec = VoronoiSpec::parse(&format!("count=20,seed=11,lloyd={k}")).unwrap();
        let d = voronoi::resolve(&spec, &m, 0).unwrap();
        let e = voronoi::energy(&m, &d).unwrap();
        assert!(e <= last * (1.0 + 1e-9), "step {k}: {e} after {last}");
        if k > 0 {
            assert!(e < last, "step {k} did not lower the energy");
        }
        last = e;
    }
}

#[test]
fn density_crowds_the_seeds() {
    let m = tessera_mesh::demo::cube(40.0);
    let spec = VoronoiSpec::parse("count=200,seed=1,density=-20,-20,0:8").unwrap();
    let pts = voronoi::seeds::generate(&m, &spec).unwrap();
    let near = pts
        .iter()
        .filter(|p| p[0] < 0.0 && p[1] < 0.0 && p[2] < 20.0)
        .count();
    // an eighth of the cube by volume, far more of the seeds
    assert!(near > 120, "{near} of 200 near the corner");
}

#[test]
fn spec_errors_name_the_problem() {
    for (text, want) in [
        ("count=1", "count"),
        ("place=middle", "place"),
        ("colour=3", "unknown key"),
        ("seeds=/nonexistent/tessera-seeds.txt", "cannot read"),
        ("density=1,2:5", "density"),
    ] {
        let e = CutSet::parse("voronoi", text).unwrap_err().to_string();
        assert!(e.contains(want), "{text}: {e}");
    }
    let e = CutSet::parse("voronoi", "gap=-1").unwrap_err().to_string();
    assert!(e.contains("gap"), "{e}");
}

#[test]
#[cfg_attr(
    tessera_missing_corpus,
    ignore = "needs ../shared/corpus beside the repo (see tools/probe)"
)]
fn corpus_meshes_in_voronoi_cells() {
    let meshes = crate::corpus::closed_corpus(60_000);
    assert!(
        meshes.len() >= 5,
        "only {} closed corpus meshes",
        meshes.len()
    );
    let mut refused = 0;
    for (name, m) in &meshes {
        for text in ["count=24,seed=3", "count=16,seed=5,place=surface,lloyd=1"] {
            let set = CutSet::parse("voronoi", text).unwrap();
            match cut(m, &[set], &CutOptions::default()) {
                Ok(r) => {
                    eprintln!("{name} {text}: {} pieces", r.pieces.len());
                    check_cut(m, &r);
                }
                // a refusal must name the set and say what to change, never panic; a piece
                // that would touch itself along an edge as written is refused by the written
                // check (the repaired bunny has such an edge), never written
                Err(
                    e @ (tessera_cut::CutError::Voronoi { .. }
                    | tessera_cut::CutError::PieceNotClosed { .. }),
                ) => {
                    eprintln!("{name} {text}: refused: {e}");
                    refused += 1;
                }
                Err(e) => panic!("{name} {text}: {e}"),
            }
        }
    }
    // at most a quarter of the runs refused (two runs per mesh); since repair fills holes, the
    // corpus' closed set includes the teapot, the elephant and thingi10k-40921, whose fills
    // and pinches are refused with their place named
    assert!(refused * 4 <= 2 * meshes.len(), "{refused} refusals");
}
