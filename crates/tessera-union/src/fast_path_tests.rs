//! Tests of the fast intersection test against references: the grid broad phase with the
//! plane filter must find exactly the pairs that the exact pair test finds on *all* pairs
//! (brute force, no boxes), with the same outcome kind, on adversarial random meshes
//! (touching triangles, shared edges folded flat, coplanar neighbours, near-degenerate
//! slivers, points rounded onto planes) and on the corpus meshes.

use crate::broad::filter_pairs;
use crate::intersect::{intersect_pair, PairOut};
use proptest::prelude::*;

/// `(a, b, kind)`: 1 segment, 2 coplanar overlap, 3 coplanar touch, 4 an edge lying in the
/// other's plane.
type Found = Vec<(u32, u32, u8)>;

fn kind(o: &PairOut) -> Option<u8> {
    match o {
        PairOut::None => None,
        PairOut::Segment { .. } => Some(1),
        PairOut::Coplanar(_) => Some(2),
        PairOut::Touch(_) => Some(3),
        PairOut::EdgeInPlane { .. } => Some(4),
    }
}

fn fast(pos: &[[f64; 3]], tris: &[[u32; 3]]) -> Found {
    filter_pairs(pos, tris, true, |a, b| {
        kind(&intersect_pair(pos, tris, a, b))
    })
}

fn unfiltered(pos: &[[f64; 3]], tris: &[[u32; 3]]) -> Found {
    filter_pairs(pos, tris, false, |a, b| {
        kind(&intersect_pair(pos, tris, a, b))
    })
}

fn brute(pos: &[[f64; 3]], tris: &[[u32; 3]]) -> Found {
    let mut out = Vec::new();
    for a in 0..tris.len() as u32 {
        for b in a + 1..tris.len() as u32 {
            if let Some(k) = kind(&intersect_pair(pos, tris, a, b)) {
                out.push((a, b, k));
            }
        }
    }
    out
}

/// Coordinates that make coincidences likely: a small grid, halves, and values one ulp off.
fn coord() -> impl Strategy<Value = f64> {
    prop_oneof![
        (0i32..4).prop_map(|i| i as f64),
        (0i32..8).prop_map(|i| i as f64 * 0.5),
        (0i32..4).prop_map(|i| i as f64 + f64::EPSILON * 2.0),
        (0i32..4).prop_map(|i| i as f64 * (1.0 - f64::EPSILON)),
        (-1000i32..1000).prop_map(|i| i as f64 / 997.0),
    ]
}

/// A vertex pool and triangles over it (shared vertices and edges are the rule), plus
/// derived points: on a triangle's plane in floating point (rounded onto or just off it),
/// on an edge's line (slivers), a neighbour folded flat onto a triangle, and a coplanar
/// triangle beside one with a vertex on its edge.
fn mesh() -> impl Strategy<Value = (Vec<[f64; 3]>, Vec<[u32; 3]>)> {
    (
        prop::collection::vec([coord(), coord(), coord()], 4..10),
        prop::collection::vec((0usize..64, 0usize..64, 0usize..64), 2..14),
        prop::collection::vec((0usize..64, -1.5f64..2.5, -1.5f64..2.5, 0u8..4), 0..6),
    )
        .prop_map(|(mut pos, picks, derived)| {
            let mut tris: Vec<[u32; 3]> = Vec::new();
            let pick = |n: usize, (a, b, c): (usize, usize, usize)| {
                let (a, b, c) = (a % n, b % n, c % n);
                (a != b && b != c && a != c).then_some([a as u32, b as u32, c as u32])
            };
            for p in &picks {
                if let Some(t) = pick(pos.len(), *p) {
                    tris.push(t);
                }
            }
            for (i, u, v, how) in derived {
                if tris.is_empty() {
                    break;
                }
                let t = tris[i % tris.len()];
                let c = t.map(|k| pos[k as usize]);
                let at = |u: f64, v: f64| -> [f64; 3] {
                    std::array::from_fn(|k| {
                        c[0][k] + u * (c[1][k] - c[0][k]) + v * (c[2][k] - c[0][k])
                    })
                };
                if how == 3 {
                    // side by side in the plane, a vertex on the middle of edge 0-1: a touch
                    let k = pos.len() as u32;
                    pos.extend([at(0.5, 0.0), at(0.25, -0.5), at(0.75, -0.5)]);
                    tris.push([k, k + 1, k + 2]);
                    continue;
                }
                let q = match how {
                    0 => at(u, v),        // on the plane (as rounded)
                    1 => at(u, 0.0),      // on the line of an edge: a sliver with it
                    _ => at(u, -v.abs()), // beyond edge 0-1: folds flat over it
                };
                pos.push(q);
                let n = (pos.len() - 1) as u32;
                // a neighbour on the edge 0-1 (opposite direction, as in a closed mesh) and
                // one over the pool
                tris.push([t[1], t[0], n]);
                tris.push([t[2], n, (i % (pos.len() - 1)) as u32]);
            }
            tris.retain(|t| t[0] != t[1] && t[1] != t[2] && t[0] != t[2]);
            (pos, tris)
        })
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 512, .. ProptestConfig::default() })]

    /// The fast path (grid, filter, exact test) equals the exact test on all pairs.
    #[test]
    fn fast_path_equals_all_pairs((pos, tris) in mesh()) {
        prop_assert_eq!(fast(&pos, &tris), brute(&pos, &tris));
    }

    /// The same, the mesh rotated by a random-ish angle (the planes are no longer axis-aligned,
    /// so the filter's bounds are what decides).
    #[test]
    fn fast_path_equals_all_pairs_rotated((pos, tris) in mesh(), a in 0.0f64..6.3, s in 1e-3f64..1e3) {
        let (c, n) = (a.cos(), a.sin());
        let pos: Vec<[f64; 3]> = pos
            .iter()
            .map(|p| [s * (c * p[0] - n * p[1]), s * (n * p[0] + c * p[1]), s * (p[2] + 0.25 * p[0])])
            .collect();
        prop_assert_eq!(fast(&pos, &tris), brute(&pos, &tris));
    }
}

/// The generator is not idle: over a fixed sample it makes crossing pairs, coplanar
/// overlaps and coplanar touches, and pairs the filter must leave to the exact test (a
/// proptest that only ever saw disjoint triangles would pass without testing anything).
#[test]
fn the_generator_provokes_every_outcome() {
    use proptest::strategy::ValueTree;
    use proptest::test_runner::TestRunner;
    let mut runner = TestRunner::deterministic();
    let mut seen = [0usize; 5];
    let strategy = mesh();
    for _ in 0..300 {
        let (pos, tris) = strategy
            .new_tree(&mut runner)
            .map(|t| t.current())
            .unwrap_or_default();
        for (_, _, k) in brute(&pos, &tris) {
            seen[k as usize] += 1;
        }
        // pairs the filter passes on that the exact test then rejects: near-plane cases
        let passed = filter_pairs(&pos, &tris, true, |_, _| Some(())).len();
        let kept = fast(&pos, &tris).len();
        seen[0] += passed - kept;
    }
    assert!(seen.iter().all(|&n| n > 0), "outcomes seen: {seen:?}");
}

#[test]
fn folded_shared_edge_and_touching_neighbours() {
    // a flat fold over the shared edge 0-1 (coplanar overlap), a flat neighbour beside it
    // (no overlap), a vertex neighbour whose edge crosses the first triangle, and a sliver
    let pos = vec![
        [0.0, 0.0, 0.0],
        [2.0, 0.0, 0.0],
        [1.0, 2.0, 0.0],
        [1.0, 1.0, 0.0],    // inside triangle 0: [1, 0, 3] folds flat onto it
        [1.0, -2.0, 0.0],   // flat neighbour across 0-1
        [0.5, 0.5, -1.0],   // below
        [0.5, 0.5, 1.0],    // above
        [1.0, 1e-300, 0.0], // a sliver on edge 0-1
    ];
    let tris = vec![
        [0, 1, 2],
        [1, 0, 3], // folded flat onto triangle 0
        [1, 0, 4], // flat beside it
        [2, 5, 6], // shares vertex 2, pierces triangle 0
        [0, 7, 1], // sliver along 0-1
    ];
    let got = fast(&pos, &tris);
    assert_eq!(got, brute(&pos, &tris));
    assert!(
        got.iter().any(|&(a, b, k)| (a, b, k) == (0, 1, 2)),
        "{got:?}"
    );
    assert!(
        got.iter().any(|&(a, b, k)| (a, b, k) == (0, 3, 1)),
        "{got:?}"
    );
    assert!(!got.iter().any(|&(a, b, _)| (a, b) == (0, 2)), "{got:?}");
}

#[test]
fn a_closed_sphere_has_no_pairs_and_two_have_some() {
    let m = tessera_mesh::demo::sphere(10.0, 40);
    assert!(fast(&m.positions, &m.triangles).is_empty());
    let mut two = m.clone();
    let mut o = m.clone();
    o.translate([7.0, 1.0, 0.5]);
    two.append(&o);
    let got = fast(&two.positions, &two.triangles);
    assert!(!got.is_empty());
    assert_eq!(got, unfiltered(&two.positions, &two.triangles));
}

/// Every corpus mesh (as read, and after the default repair): the fast path equals the exact
/// test on every broad-phase candidate; on the small ones also on all pairs.
#[test]
#[cfg_attr(
    tessera_missing_corpus,
    ignore = "needs ../shared/corpus beside the repo"
)]
fn corpus_fast_path_equals_references() {
    let mut checked = 0;
    crate::test_corpus::read_and_repaired(400_000, |p, m| {
        let (pos, tris) = (&m.positions, &m.triangles);
        let got = fast(pos, tris);
        assert_eq!(got, unfiltered(pos, tris), "{}", p.display());
        if tris.len() <= 1500 {
            assert_eq!(got, brute(pos, tris), "{}", p.display());
        }
        checked += 1;
    });
    assert!(checked >= 40, "only {checked} corpus meshes read");
}
