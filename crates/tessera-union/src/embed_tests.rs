//! Tests of the certified patches ([`crate::embed`]) against references, on adversarial
//! meshes: folded sheets (flat folds too), helicoids (one turn exactly above another, or
//! stacked flat), two touching or crossing spheres, a vertex pushed so its triangles poke
//! through their neighbours, a sphere with a dent pushed through its far side, and vertices
//! moved onto edges and planes (slivers), all turned by a random rotation.
//!
//! - Soundness of the certificate itself: every pair of triangles inside one certified patch
//!   is reported as nothing by the exact pair test (all pairs, no boxes).
//! - Same answers: the patched pair search gives exactly the pairs and outcome kinds of the
//!   unpatched one (grid, filter, exact test on every box-overlapping pair), and `inspect`
//!   gives the same verdict.

use crate::embed::{certify, Adjacency, Patches, NONE};
use crate::intersect::{intersect_pair, PairOut};
use proptest::prelude::*;
use tessera_mesh::topology::EdgeTable;
use tessera_mesh::{demo, Mesh};

fn kind(o: &PairOut) -> u8 {
    match o {
        PairOut::None => 0,
        PairOut::Segment { .. } => 1,
        PairOut::Coplanar(_) => 2,
        PairOut::Touch(_) => 3,
        PairOut::EdgeInPlane { .. } => 4,
    }
}

fn kinds(outs: &[(u32, u32, PairOut)]) -> Vec<(u32, u32, u8)> {
    outs.iter().map(|(a, b, o)| (*a, *b, kind(o))).collect()
}

fn patched(m: &Mesh) -> Vec<(u32, u32, u8)> {
    kinds(&crate::pair_outs(m))
}

pub(crate) fn patches_of(m: &Mesh) -> Patches {
    let adj = Adjacency::of(m.triangles.len(), &EdgeTable::new(m));
    let boxes = crate::broad::boxes_of(&m.positions, &m.triangles);
    certify(&m.positions, &m.triangles, &adj.nb, &boxes)
}

/// Looking for repeated positions among the grid's triangles' vertices only finds one
/// exactly when there is one among all the triangles' vertices.
fn same_duplicates(m: &Mesh) -> Result<(), TestCaseError> {
    let p = patches_of(m);
    let boxes = crate::broad::boxes_of(&m.positions, &m.triangles);
    let members = crate::embed::candidates(&p, &boxes);
    let dup = |s: Option<&[u32]>| crate::embed::duplicate_positions(&m.positions, &m.triangles, s);
    prop_assert_eq!(dup(Some(&members)), dup(None));
    Ok(())
}

/// The scan's shells are the input's, as `Shells::of` reads them.
fn same_shells(m: &Mesh) -> Result<(), TestCaseError> {
    let (got, want) = (crate::scan(m).shells, crate::Shells::of(m));
    prop_assert_eq!(got.label, want.label);
    prop_assert_eq!(got.count, want.count);
    prop_assert_eq!(got.pwn, want.pwn);
    Ok(())
}

fn unpatched(m: &Mesh) -> Vec<(u32, u32, u8)> {
    kinds(&crate::pair_outs_unpatched(m))
}

/// `inspect` as before the patches (the same steps, the unpatched pair search).
fn inspect_unpatched(mesh: &Mesh) -> crate::Inspection {
    let welded = crate::welded_exactly(mesh);
    let m = welded.as_ref().unwrap_or(mesh);
    let outs = crate::pair_outs_unpatched(m);
    let shells = crate::Shells::of(mesh);
    let (mut ip, mut co, mut pairs) = (0, 0, Vec::new());
    for (a, b, o) in &outs {
        match o {
            PairOut::Segment { .. } => ip += 1,
            PairOut::Coplanar(_) => co += 1,
            _ => continue,
        }
        pairs.push((*a, *b));
    }
    let (_, over) = crate::shell_overlaps(m, &pairs, &shells);
    crate::Inspection {
        intersecting_pairs: ip,
        coplanar_overlaps: co,
        overlapping_shells: over.iter().filter(|&&o| o).count(),
        pwn: shells.pwn,
    }
}

/// Every pair inside one certified patch: the exact test reports nothing. Returns how many
/// triangles were certified.
fn check_certificate(m: &Mesh) -> Result<usize, TestCaseError> {
    let p = patches_of(m);
    let n = m.triangles.len();
    for a in 0..n {
        if p.label[a] == NONE {
            continue;
        }
        for b in a + 1..n {
            if p.label[a] == p.label[b] {
                let o = intersect_pair(&m.positions, &m.triangles, a as u32, b as u32);
                prop_assert!(
                    matches!(o, PairOut::None),
                    "pair {a} {b} of patch {} reported {}",
                    p.label[a],
                    kind(&o)
                );
            }
        }
    }
    Ok(p.certified)
}

/// A grid sheet `w × h` over [0, w] × [0, h], folded at x = `at` back over itself by
/// `fold` (0: not folded) at height `lift` above the first layer (0: a flat fold, the layers
/// coplanar), with a bump `bump` in z (negative pokes the upper layer down through the lower).
fn folded_sheet(w: usize, h: usize, at: f64, fold: f64, lift: f64, bump: f64) -> Mesh {
    let mut pos = Vec::new();
    for j in 0..=h {
        for i in 0..=w {
            let u = i as f64;
            let (x, z) = if u <= at {
                (u, 0.0)
            } else {
                let back = (u - at) * fold;
                (
                    at - back + (u - at) * (1.0 - fold),
                    lift * (u - at).min(1.0),
                )
            };
            let c = (w as f64 / 2.0, h as f64 / 2.0);
            let d2 = (u - c.0).powi(2) + (j as f64 - c.1).powi(2);
            pos.push([x, j as f64, z + bump * (-d2).exp()]);
        }
    }
    let mut tris = Vec::new();
    let r = w as u32 + 1;
    for j in 0..h as u32 {
        for i in 0..w as u32 {
            let (a, b, c, d) = (
                j * r + i,
                j * r + i + 1,
                (j + 1) * r + i,
                (j + 1) * r + i + 1,
            );
            tris.push([a, b, d]);
            tris.push([a, d, c]);
        }
    }
    Mesh::new(pos, tris)
}

/// A helicoid (an annulus sweeping `turns` turns), rising `pitch` per turn (0: the turns lie
/// flat on one another).
pub(crate) fn helicoid(turns: f64, steps: usize, rings: usize, pitch: f64) -> Mesh {
    let total = (turns * steps as f64).round().max(1.0) as usize;
    let mut pos = Vec::new();
    for i in 0..=total {
        let a = i as f64 / steps as f64 * std::f64::consts::TAU;
        for r in 0..=rings {
            let rad = 1.0 + r as f64;
            pos.push([
                rad * a.cos(),
                rad * a.sin(),
                pitch * i as f64 / steps as f64,
            ]);
        }
    }
    let w = rings as u32 + 1;
    let mut tris = Vec::new();
    for i in 0..total as u32 {
        for r in 0..rings as u32 {
            let (a, b, c, d) = (
                i * w + r,
                i * w + r + 1,
                (i + 1) * w + r,
                (i + 1) * w + r + 1,
            );
            tris.push([a, b, d]);
            tris.push([a, d, c]);
        }
    }
    Mesh::new(pos, tris)
}

/// Two spheres of radius 1, centres `gap` apart along x (2: touching at the equator).
fn two_spheres(seg: usize, gap: f64) -> Mesh {
    let mut a = demo::sphere(1.0, seg);
    let mut b = demo::sphere(1.0, seg);
    b.translate([gap, 0.0, 0.0]);
    a.append(&b);
    a
}

/// A sphere whose vertices within `cap` of its top are pushed down by `depth` (past 2 the
/// dent comes out through the bottom).
fn dented_sphere(seg: usize, cap: f64, depth: f64) -> Mesh {
    let mut m = demo::sphere(1.0, seg);
    let top = m.positions.iter().map(|p| p[2]).fold(f64::MIN, f64::max);
    for p in &mut m.positions {
        if top - p[2] < cap {
            p[2] -= depth * (1.0 - (top - p[2]) / cap);
        }
    }
    m
}

/// Edits that provoke contacts: a vertex moved by a vector (pokes through neighbours), onto
/// the middle of an edge of a triangle (a sliver or a T-contact), onto a triangle's plane as
/// rounded, or one ulp off another vertex.
fn edit(m: &mut Mesh, how: u8, v: usize, t: usize, d: [f64; 3]) {
    let nv = m.positions.len();
    let v = v % nv;
    let tri = m.triangles[t % m.triangles.len()];
    let c = tri.map(|k| m.positions[k as usize]);
    m.positions[v] = match how {
        0 => std::array::from_fn(|k| m.positions[v][k] + d[k]),
        1 => std::array::from_fn(|k| 0.5 * (c[0][k] + c[1][k])),
        2 => std::array::from_fn(|k| {
            c[0][k] + d[0].abs() * (c[1][k] - c[0][k]) + d[1].abs() * (c[2][k] - c[0][k])
        }),
        _ => c[0].map(|x| x * (1.0 + f64::EPSILON)),
    };
}

fn rotate(m: &mut Mesh, a: f64, b: f64) {
    let (ca, sa, cb, sb) = (a.cos(), a.sin(), b.cos(), b.sin());
    for p in &mut m.positions {
        let [x, y, z] = *p;
        let (x, y) = (ca * x - sa * y, sa * x + ca * y);
        let (y, z) = (cb * y - sb * z, sb * y + cb * z);
        *p = [x, y, z];
    }
}

fn base() -> impl Strategy<Value = Mesh> {
    prop_oneof![
        (
            3usize..9,
            2usize..6,
            1.0f64..5.0,
            0.0f64..2.0,
            prop_oneof![Just(0.0), -0.5f64..0.5],
            prop_oneof![Just(0.0), -1.0f64..1.0]
        )
            .prop_map(|(w, h, at, fold, lift, bump)| folded_sheet(
                w,
                h,
                at.min(w as f64),
                fold,
                lift,
                bump
            )),
        (
            0.5f64..2.5,
            6usize..20,
            1usize..3,
            prop_oneof![Just(0.0), -0.3f64..0.3]
        )
            .prop_map(|(t, s, r, p)| helicoid(t, s, r, p)),
        (6usize..12, prop_oneof![Just(2.0), Just(1.0), 0.5f64..2.5])
            .prop_map(|(s, g)| two_spheres(s, g)),
        (6usize..14, 0.3f64..1.5, 0.5f64..3.0).prop_map(|(s, c, d)| dented_sphere(s, c, d)),
    ]
}

fn adversarial() -> impl Strategy<Value = Mesh> {
    (
        base(),
        prop::collection::vec(
            (
                0u8..4,
                0usize..1000,
                0usize..1000,
                [-1.5f64..1.5, -1.5f64..1.5, -1.5f64..1.5],
            ),
            0..4,
        ),
        prop_oneof![Just((0.0, 0.0)), (0.0f64..6.3, 0.0f64..6.3)],
    )
        .prop_map(|(mut m, edits, (a, b))| {
            for (how, v, t, d) in edits {
                edit(&mut m, how, v, t, d);
            }
            rotate(&mut m, a, b);
            m
        })
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 384, .. ProptestConfig::default() })]

    /// The certificate holds (all pairs) and the patched search and `inspect` answer as the
    /// unpatched ones do.
    #[test]
    fn patched_search_equals_unpatched(m in adversarial()) {
        check_certificate(&m)?;
        prop_assert_eq!(patched(&m), unpatched(&m));
        prop_assert_eq!(crate::inspect(&m), inspect_unpatched(&m));
        same_shells(&m)?;
        same_duplicates(&m)?;
    }
}

/// The generator is not idle: over a fixed sample, patches are certified, crossing pairs and
/// coplanar overlaps are found, and patches are refused (triangles left uncertified or
/// split) — a test that only saw clean spheres would prove nothing.
#[test]
fn the_generator_provokes_crossings_and_refusals() {
    use proptest::strategy::ValueTree;
    use proptest::test_runner::TestRunner;
    let mut runner = TestRunner::deterministic();
    let strategy = adversarial();
    let (mut certified, mut total, mut kinds_seen, mut uncertified) = (0, 0, [0usize; 5], 0);
    for _ in 0..200 {
        let Ok(tree) = strategy.new_tree(&mut runner) else {
            continue;
        };
        let m = tree.current();
        let p = patches_of(&m);
        certified += p.certified;
        total += m.triangles.len();
        uncertified += usize::from(p.certified < m.triangles.len());
        for (_, _, k) in unpatched(&m) {
            kinds_seen[k as usize] += 1;
        }
    }
    assert!(certified * 2 > total, "{certified} of {total}");
    assert!(uncertified > 10, "{uncertified}");
    assert!(kinds_seen[1] > 0 && kinds_seen[2] > 0, "{kinds_seen:?}");
}

#[test]
fn fixed_adversarial_cases_agree() {
    let cases = [
        folded_sheet(8, 4, 4.0, 1.0, 0.0, 0.0), // a flat fold: coplanar overlaps
        folded_sheet(8, 4, 4.0, 1.0, 0.3, -1.0), // folded, the bump poking through
        helicoid(2.0, 16, 2, 0.0),              // two turns lying flat on one another
        helicoid(2.0, 16, 2, 0.2),              // a clean helicoid
        two_spheres(10, 2.0),                   // touching at the equator
        two_spheres(10, 1.2),                   // crossing
        dented_sphere(12, 1.0, 2.5),            // the dent out through the bottom
    ];
    let mut found = 0;
    for m in &cases {
        check_certificate(m).map_err(|e| e.to_string()).unwrap();
        same_shells(m).map_err(|e| e.to_string()).unwrap();
        same_duplicates(m).map_err(|e| e.to_string()).unwrap();
        let p = patched(m);
        assert_eq!(p, unpatched(m));
        assert_eq!(crate::inspect(m), inspect_unpatched(m));
        found += p.len();
    }
    assert!(found > 0);
    // the clean helicoid and one sphere: every triangle certified
    for m in [helicoid(2.0, 16, 2, 0.2), demo::sphere(1.0, 16)] {
        assert_eq!(patches_of(&m).certified, m.triangles.len());
    }
}

/// Two spheres of 20k triangles touching at vertices of their equators: repeated positions
/// found among the grid's few triangles, and the verdict is the unpatched one.
#[test]
fn touching_spheres_repeat_positions_among_few_candidates() {
    // the second sphere mirrored through x = 1: the equator vertex at (1, 0, 1) repeats
    let mut m = demo::sphere(1.0, 100);
    let mut b = m.clone();
    for q in &mut b.positions {
        q[0] = 2.0 - q[0];
    }
    for t in &mut b.triangles {
        t.swap(1, 2);
    }
    m.append(&b);
    assert!(crate::embed::duplicate_positions(
        &m.positions,
        &m.triangles,
        None
    ));
    let p = patches_of(&m);
    let boxes = crate::broad::boxes_of(&m.positions, &m.triangles);
    let members = crate::embed::candidates(&p, &boxes);
    assert!(members.len() * 4 < m.triangles.len(), "{}", members.len());
    assert!(crate::embed::duplicate_positions(
        &m.positions,
        &m.triangles,
        Some(&members)
    ));
    assert_eq!(crate::inspect(&m), inspect_unpatched(&m));
    assert!(crate::scan(&m).welded.is_some());
}

/// A clean sphere of 20k triangles: a handful of patches, and only the triangles near their
/// boundaries enter the grid.
#[test]
fn a_clean_sphere_enters_few_triangles() {
    let m = demo::sphere(50.0, 140);
    let p = patches_of(&m);
    assert_eq!(p.certified, m.triangles.len());
    let boxes: Vec<crate::broad::Bx> = m
        .triangles
        .iter()
        .map(|t| crate::broad::Bx::of(&t.map(|v| m.positions[v as usize])))
        .collect();
    let c = crate::embed::candidates(&p, &boxes);
    assert!(
        c.len() * 10 < m.triangles.len(),
        "{} of {}",
        c.len(),
        m.triangles.len()
    );
    assert!(patched(&m).is_empty());
}

/// Every corpus mesh (as read, and after the default repair): the patched search gives the
/// unpatched pairs, `inspect` the unpatched verdict, and the scan the input's shells.
#[test]
#[cfg_attr(
    tessera_missing_corpus,
    ignore = "needs ../shared/corpus beside the repo"
)]
fn corpus_patched_equals_unpatched() {
    let (mut checked, mut certified, mut total, mut verdicts) = (0, 0, 0, 0);
    crate::test_corpus::read_and_repaired(400_000, |p, m| {
        assert_eq!(patched(m), unpatched(m), "{}", p.display());
        same_shells(m).unwrap_or_else(|e| panic!("{}: {e}", p.display()));
        // the verdict too, where the nesting test (unchanged, quadratic in the shells)
        // is affordable: not on a triangle soup as read
        if crate::Shells::of(m).count <= 1000 {
            assert_eq!(crate::inspect(m), inspect_unpatched(m), "{}", p.display());
            verdicts += 1;
        }
        certified += patches_of(m).certified;
        total += m.triangles.len();
        checked += 1;
    });
    assert!(checked >= 40, "only {checked} corpus meshes read");
    assert!(verdicts >= 40, "only {verdicts} verdicts compared");
    // the patches do cover real meshes (most of their triangles)
    assert!(certified * 2 > total, "{certified} of {total} certified");
}
