//! The corpus' closed meshes (after repair) and rotated, translated and mirrored copies, cut
//! by seeded random planes (general, through vertices, axis-aligned through vertex
//! coordinates) and families; plus a proptest over small adversarial solids.

use crate::util::{block, check_cut, voxels, Rng};
use proptest::prelude::*;
use tessera_cut::{cut, CutError, CutOptions, CutSet, Offsets, Plane};
use tessera_mesh::Mesh;

const CORPUS: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../../shared/corpus");

/// Closed corpus meshes after default repair, at most `max_tris` triangles.
pub fn closed_corpus(max_tris: usize) -> Vec<(String, Mesh)> {
    let mut out = Vec::new();
    // The tests calling this are ignored without the corpus; a corpus that is there but
    // unreadable fails them.
    let rd = std::fs::read_dir(CORPUS).unwrap_or_else(|e| panic!("{CORPUS}: {e}"));
    let mut paths: Vec<_> = rd.filter_map(|e| e.ok()).map(|e| e.path()).collect();
    paths.sort();
    for p in paths {
        if p.is_dir() || p.extension().is_some_and(|e| e == "tsv" || e == "md") {
            continue;
        }
        let Ok(l) = tessera_io::read_path(&p) else {
            continue;
        };
        if l.mesh.triangles.len() > max_tris {
            continue;
        }
        let mut m = l.mesh;
        tessera_repair::repair(&mut m, &tessera_repair::RepairOptions::default());
        m.compact();
        if tessera_mesh::topology::check_closed(&m).is_ok() && m.volume() > 0.0 {
            out.push((p.file_name().unwrap().to_string_lossy().into_owned(), m));
        }
    }
    out
}

/// Rotations, a mirror and a translation of `m`.
fn copies(m: &Mesh, rng: &mut Rng) -> Vec<Mesh> {
    let mut out = vec![m.clone()];
    let (a, b) = (
        rng.range(0.0, std::f64::consts::TAU),
        rng.range(0.0, std::f64::consts::TAU),
    );
    let (ca, sa, cb, sb) = (a.cos(), a.sin(), b.cos(), b.sin());
    let rz = [[ca, -sa, 0.0], [sa, ca, 0.0], [0.0, 0.0, 1.0]];
    let rx = [[1.0, 0.0, 0.0], [0.0, cb, -sb], [0.0, sb, cb]];
    let mut mul = [[0.0; 3]; 3];
    for i in 0..3 {
        for j in 0..3 {
            mul[i][j] = (0..3).map(|k| rz[i][k] * rx[k][j]).sum();
        }
    }
    let mut r = m.clone();
    r.transform(mul, [13.5, -7.25, 101.0]);
    out.push(r);
    let mut mirror = m.clone();
    mirror.transform(
        [[-1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]],
        [0.0; 3],
    );
    out.push(mirror);
    out
}

/// A random cutting set for `m`: general plane, plane through a vertex, axis plane through
/// a vertex coordinate, or a family.
fn random_set(m: &Mesh, rng: &mut Rng) -> CutSet {
    let b = m.bbox();
    let c = b.center();
    let v = m.positions[rng.below(m.positions.len())];
    match rng.below(5) {
        0 => {
            let p = [
                rng.range(b.min[0], b.max[0]),
                rng.range(b.min[1], b.max[1]),
                rng.range(b.min[2], b.max[2]),
            ];
            CutSet::Plane(Plane::through(p, rng.unit()).unwrap())
        }
        1 => CutSet::Plane(Plane::through(v, rng.unit()).unwrap()),
        2 => {
            let k = rng.below(3);
            let mut n = [0.0; 3];
            n[k] = 1.0;
            CutSet::Plane(Plane {
                normal: n,
                offset: v[k],
            })
        }
        3 => CutSet::Parallel {
            direction: rng.unit(),
            // up to 16 cells scan the cell array, more are counting-sorted (engine paths)
            offsets: Offsets::Count(if rng.below(4) == 0 {
                17 + rng.below(12) as u32
            } else {
                2 + rng.below(5) as u32
            }),
        },
        _ => {
            // planes through several vertices' coordinates along one axis
            let k = rng.below(3);
            let mut n = [0.0; 3];
            n[k] = 1.0;
            let offs = (0..3)
                .map(|_| m.positions[rng.below(m.positions.len())][k])
                .chain(std::iter::once(c[k]))
                .collect();
            CutSet::Parallel {
                direction: n,
                offsets: Offsets::Explicit(offs),
            }
        }
    }
}

fn cut_checked(m: &Mesh, sets: &[CutSet]) {
    let opts = CutOptions {
        allow_miss: true,
        ..Default::default()
    };
    match cut(m, sets, &opts) {
        Ok(r) => check_cut(m, &r),
        // Self-intersecting corpus inputs can give crossing loops, and a plane along an edge
        // where the solid touches itself is refused: errors, never a panic or a bad piece.
        Err(CutError::Cap { message, .. })
            if message.contains("cross") || message.contains("touches itself") => {}
        // A repaired input whose sheets touch (a split non-manifold edge) gives a piece that
        // cannot be written closed: refused by name, never written.
        Err(CutError::PieceNotClosed { .. }) => {}
        Err(e) => panic!("{sets:?}: {e}"),
    }
}

#[test]
#[cfg_attr(
    tessera_missing_corpus,
    ignore = "needs ../shared/corpus beside the repo (see tools/probe)"
)]
fn corpus_random_planes_and_families() {
    let meshes = closed_corpus(80_000);
    assert!(
        meshes.len() >= 5,
        "only {} closed corpus meshes",
        meshes.len()
    );
    assert!(
        meshes.len() >= 5,
        "only {} closed corpus meshes",
        meshes.len()
    );
    let mut rng = Rng(0x7e55e7a);
    for (name, m) in &meshes {
        let per = if m.triangles.len() > 20_000 { 2 } else { 6 };
        for c in copies(m, &mut rng) {
            for _ in 0..per {
                let sets = vec![random_set(&c, &mut rng)];
                eprintln!("{name}: {:?}", sets[0]);
                cut_checked(&c, &sets);
            }
        }
        // two sets combined
        let sets = vec![random_set(m, &mut rng), random_set(m, &mut rng)];
        cut_checked(m, &sets);
    }
}

#[test]
#[cfg_attr(
    tessera_missing_corpus,
    ignore = "needs ../shared/corpus beside the repo (see tools/probe)"
)]
fn corpus_piece_volumes_do_not_depend_on_placement() {
    let meshes = closed_corpus(20_000);
    for (name, m) in meshes.iter().take(4) {
        let mut t = m.clone();
        t.translate([1000.0, -250.0, 17.0]);
        let b = m.bbox();
        let z = 0.37 * b.min[2] + 0.63 * b.max[2];
        let sets = |dz: f64| {
            vec![CutSet::Plane(Plane {
                normal: [0.0, 0.0, 1.0],
                offset: z + dz,
            })]
        };
        let opts = CutOptions::default();
        let (Ok(a), Ok(c)) = (cut(m, &sets(0.0), &opts), cut(&t, &sets(17.0), &opts)) else {
            continue;
        };
        assert_eq!(a.pieces.len(), c.pieces.len(), "{name}");
        for (p, q) in a.pieces.iter().zip(&c.pieces) {
            let (vp, vq) = (p.mesh.volume(), q.mesh.volume());
            assert!((vp - vq).abs() < 1e-6 * m.volume(), "{name}: {vp} vs {vq}");
        }
    }
}

fn small_solids() -> Vec<Mesh> {
    let mut u = block((0, 3), (0, 1), (0, 1));
    u.extend(block((0, 1), (0, 1), (1, 3)));
    u.extend(block((2, 3), (0, 1), (1, 3)));
    let mut step = block((0, 2), (0, 2), (0, 1));
    step.push([0, 0, 1]);
    vec![
        tessera_mesh::demo::cube_grid(4.0, 2),
        voxels(&u),
        voxels(&step),
        tessera_mesh::demo::torus(3.0, 1.0, 12),
    ]
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 48, ..ProptestConfig::default() })]

    /// Planes with small integer normals through lattice points: they pass through vertices,
    /// along edges and over flat faces of the voxel solids all the time.
    #[test]
    fn lattice_planes_on_small_solids(
        which in 0usize..4,
        n in prop::array::uniform3(-2i32..=2),
        p in prop::array::uniform3(0i32..=3),
        second in prop::option::of((0usize..3, 0i32..=6)),
    ) {
        prop_assume!(n != [0, 0, 0]);
        let m = small_solids().swap_remove(which);
        let mut sets = vec![CutSet::Plane(Plane::through(
            [p[0] as f64, p[1] as f64, p[2] as f64],
            [n[0] as f64, n[1] as f64, n[2] as f64],
        ).unwrap())];
        if let Some((axis, k)) = second {
            let mut d = [0.0; 3];
            d[axis] = 1.0;
            sets.push(CutSet::Parallel {
                direction: d,
                offsets: Offsets::Explicit(vec![k as f64 * 0.5, k as f64 * 0.5 + 1.0]),
            });
        }
        cut_checked(&m, &sets);
    }
}
