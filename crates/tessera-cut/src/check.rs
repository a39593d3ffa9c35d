//! Input check: is the mesh closed and edge-manifold, so that every cross-section closes?
//!
//! Every directed edge `u → v` must occur exactly once and its twin `v → u` exactly once, and
//! no triangle may repeat a vertex. Implemented with compressed per-vertex edge lists instead
//! of a hash map, built for one block of vertices at a time so that the check stays small
//! beside the cut it runs with: O(n) time, about 4 bytes per triangle.

use tessera_mesh::Mesh;

/// What is wrong with an input mesh, counted.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct InputDefects {
    /// Directed edges without an opposite twin.
    pub boundary_edges: usize,
    /// Directed edges occurring more than once (non-manifold or inconsistently oriented).
    pub nonmanifold_edges: usize,
    /// Triangles with a repeated vertex index.
    pub degenerate_triangles: usize,
    /// Up to five defective edges (endpoint positions).
    pub examples: Vec<[[f64; 3]; 2]>,
}

impl InputDefects {
    /// True when nothing is wrong.
    pub fn is_clean(&self) -> bool {
        self.boundary_edges == 0 && self.nonmanifold_edges == 0 && self.degenerate_triangles == 0
    }
}

/// Smallest block of the check (vertices), and the most blocks it uses: the edges keyed by
/// one block's vertices are gathered, checked and dropped before the next block, so the check
/// holds about a quarter of the 16 bytes per triangle that all edge lists at once take.
const MIN_BLOCK: usize = 1 << 17;
const MAX_BLOCKS: usize = 4;

/// Checks closedness and edge-manifoldness (see module docs). Assumes valid indices and
/// fewer than 2³¹ vertices ([`crate::cut`] refuses bigger meshes).
///
/// Every undirected edge is listed once per use under its smaller endpoint, as the other
/// endpoint and the direction; an edge is sound when it is used exactly once in each direction.
/// The lists are built for one block of vertices at a time (at most [`MAX_BLOCKS`]; each
/// block's pass reads in full only the triangles with an edge keyed in it): O(n) time,
/// O(n / blocks) memory beyond one offset per vertex and one byte per triangle.
pub fn input_defects(mesh: &Mesh) -> InputDefects {
    let block = MIN_BLOCK.max(mesh.positions.len().div_ceil(MAX_BLOCKS));
    defects_by_blocks(mesh, block, pairing_test())
}

/// Branch-free test that a vertex's list is all sound pairs (see [`all_paired`]).
type Pairing = fn(&[u32], usize) -> bool;

/// [`input_defects`] with lists built for `block` vertices at a time; lists are first given
/// to `pairing` (when there is one), and sorted and judged entry by entry unless it passes
/// them.
fn defects_by_blocks(mesh: &Mesh, block: usize, pairing: Option<Pairing>) -> InputDefects {
    let block = block.max(1);
    let nv = mesh.positions.len();
    let tris = &mesh.triangles;
    let mut deg = 0;
    let (mut boundary, mut nonman) = (0usize, 0usize);
    // the five smallest defective directed edges (deterministic whatever the order)
    let mut examples: Vec<(u32, u32)> = Vec::new();
    let key = |a: u32, b: u32| -> (usize, u32) {
        // (smaller endpoint, other endpoint << 1 | direction bit: 1 when a → b goes up)
        if a < b {
            (a as usize, b << 1 | 1)
        } else {
            (b as usize, a << 1)
        }
    };
    // List offsets of every vertex at once (one pass), the lists one block at a time. The
    // first pass also notes which blocks each triangle has edges in (with at most 8 blocks),
    // so a block's pass reads one byte per triangle and only its own triangles in full.
    let blocks = nv.div_ceil(block);
    let mut offset = vec![0u32; nv + 1];
    let mut touches: Vec<u8> = Vec::with_capacity(if blocks <= 8 { tris.len() } else { 0 });
    for t in tris {
        deg += usize::from(t[0] == t[1] || t[1] == t[2] || t[2] == t[0]);
        let mut mask = 0u8;
        for e in 0..3 {
            // a collapsed edge (u → u) is the degenerate triangle's, not an edge of the surface
            if t[e] != t[(e + 1) % 3] {
                let m = key(t[e], t[(e + 1) % 3]).0;
                offset[m + 1] += 1;
                mask |= 1u8.wrapping_shl((m / block) as u32);
            }
        }
        if blocks <= 8 {
            touches.push(mask);
        }
    }
    for i in 0..nv {
        offset[i + 1] += offset[i];
    }
    let mut list: Vec<u32> = Vec::new();
    let mut fill: Vec<u32> = Vec::new();
    let mut lo = 0usize;
    while lo < nv {
        let hi = (lo + block).min(nv);
        let base = offset[lo];
        let start = &offset[lo..=hi];
        list.clear();
        // LANES zeros past the end: every list can be read as a full window of lanes
        list.resize((offset[hi] - base) as usize + LANES, 0);
        fill.clear();
        fill.extend(start[..hi - lo].iter().map(|o| o - base));
        let bit = 1u8.wrapping_shl((lo / block) as u32);
        for (i, t) in tris.iter().enumerate() {
            if blocks <= 8 && touches[i] & bit == 0 {
                continue;
            }
            for e in 0..3 {
                let (m, x) = key(t[e], t[(e + 1) % 3]);
                if (lo..hi).contains(&m) && t[e] != t[(e + 1) % 3] {
                    let f = &mut fill[m - lo];
                    list[*f as usize] = x;
                    *f += 1;
                }
            }
        }
        for (i, w) in start.windows(2).enumerate() {
            let (s0, s1) = ((w[0] - base) as usize, (w[1] - base) as usize);
            if let Some(paired) = pairing {
                // (false for lists longer than LANES, which are sorted)
                if paired(&list[s0..s0 + LANES], s1 - s0) {
                    continue;
                }
            }
            let l = &mut list[s0..s1];
            // insertion sort: the lists are short (about three entries)
            for a in 1..l.len() {
                let x = l[a];
                let mut b = a;
                while b > 0 && l[b - 1] > x {
                    l[b] = l[b - 1];
                    b -= 1;
                }
                l[b] = x;
            }
            let u = (lo + i) as u32;
            let mut j = 0;
            while j < l.len() {
                let other = l[j] >> 1;
                // the sound case: this edge once down, once up
                if j + 1 < l.len()
                    && l[j] & 1 == 0
                    && l[j + 1] == l[j] | 1
                    && (j + 2 >= l.len() || l[j + 2] >> 1 != other)
                {
                    j += 2;
                    continue;
                }
                let mut k = j;
                let (mut down, mut up) = (0usize, 0usize);
                while k < l.len() && l[k] >> 1 == other {
                    if l[k] & 1 == 1 {
                        up += 1;
                    } else {
                        down += 1;
                    }
                    k += 1;
                }
                // per direction used: its first use is a boundary edge without a twin, or
                // non-manifold with several twins; each further use is non-manifold
                let mut judge = |uses: usize, twins: usize, edge: (u32, u32)| {
                    if uses == 0 {
                        return;
                    }
                    if twins == 0 {
                        boundary += 1;
                    } else if twins > 1 {
                        nonman += 1;
                    }
                    nonman += uses - 1;
                    if twins != 1 || uses > 1 {
                        examples.push(edge);
                        if examples.len() > 5 {
                            examples.sort_unstable();
                            examples.truncate(5);
                        }
                    }
                };
                judge(up, down, (u, other));
                judge(down, up, (other, u));
                j = k;
            }
        }
        lo = hi;
    }
    examples.sort_unstable();
    examples.truncate(5);
    InputDefects {
        boundary_edges: boundary,
        nonmanifold_edges: nonman,
        degenerate_triangles: deg,
        examples: examples
            .into_iter()
            .map(|(u, v)| [mesh.positions[u as usize], mesh.positions[v as usize]])
            .collect(),
    }
}

/// Longest list the branch-free pairing test takes (longer ones are sorted).
const LANES: usize = 16;

/// True when each of the first `k` entries of a vertex's list (`other << 1 | direction`)
/// occurs exactly once among them and its twin (`entry ^ 1`) exactly once: all the vertex's
/// edges are sound. `window` holds the list and whatever follows it, at least `N` entries;
/// the lanes past `k` are masked to 0, which no entry or twin equals (an entry is at least 2,
/// as its other endpoint is the larger one). Compares all pairs in `N` lanes without
/// data-dependent branches: the insertion sort it spares mispredicts on lists of varying
/// length, as a scanned mesh's are. False when `k > N`.
#[inline(always)]
fn all_paired<const N: usize>(window: &[u32], k: usize) -> bool {
    let Some(w) = window.first_chunk::<N>() else {
        return false;
    };
    if k > N {
        return false;
    }
    let mut a = [0u32; N];
    for (i, (d, &x)) in a.iter_mut().zip(w).enumerate() {
        *d = if i < k { x } else { 0 };
    }
    let mut bad = 0u32;
    for (j, &x) in a.iter().enumerate() {
        let (mut same, mut twin) = (0u32, 0u32);
        for &y in &a {
            same += u32::from(y == x);
            twin += u32::from(y == x ^ 1);
        }
        bad |= u32::from(j < k) & u32::from(same != 1 || twin != 1);
    }
    bad == 0
}

/// [`all_paired`] in 8 or 16 lanes, compiled for AVX2 (8 lanes are one 256-bit register).
/// Only worth it with AVX2: in SSE2's 4-lane registers the test is slower than sorting on
/// regular meshes.
///
/// # Safety
/// The processor must support AVX2.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn paired_avx2(window: &[u32], k: usize) -> bool {
    if k <= LANES / 2 {
        all_paired::<{ LANES / 2 }>(window, k)
    } else {
        all_paired::<LANES>(window, k)
    }
}

/// The branch-free pairing test where it pays (x86-64 with AVX2, detected at run time), or
/// `None`: every list then takes the sorting path.
fn pairing_test() -> Option<Pairing> {
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx2") {
        // SAFETY: the processor supports AVX2 (checked just above).
        return Some(|w, k| unsafe { paired_avx2(w, k) });
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The definition, with a hash map: per directed edge use, "dup" (an earlier identical
    /// use), no twin, or several twins; collapsed edges belong to degenerate triangles.
    fn reference(m: &Mesh) -> (usize, usize, usize) {
        let mut count: std::collections::HashMap<(u32, u32), usize> = Default::default();
        let mut deg = 0;
        for t in &m.triangles {
            deg += usize::from(t[0] == t[1] || t[1] == t[2] || t[2] == t[0]);
            for e in 0..3 {
                if t[e] != t[(e + 1) % 3] {
                    *count.entry((t[e], t[(e + 1) % 3])).or_default() += 1;
                }
            }
        }
        let (mut b, mut n) = (0, 0);
        for (&(u, v), &c) in &count {
            let twins = count.get(&(v, u)).copied().unwrap_or(0);
            if twins == 0 {
                b += 1;
            } else if twins > 1 {
                n += 1;
            }
            n += c - 1;
        }
        (b, n, deg)
    }

    /// Deterministic pseudo-random numbers (xorshift64).
    fn xorshift(mut seed: u64) -> impl FnMut() -> u64 {
        move || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            seed
        }
    }

    #[test]
    fn blocks_agree_with_the_definition_on_damaged_meshes() {
        // deterministic pseudo-random damage: drop, duplicate, flip, add, collapse triangles
        let mut rng = xorshift(0x9e37_79b9_7f4a_7c15);
        let mut next = move |n: usize| (rng() % n as u64) as usize;
        let base = tessera_mesh::demo::sphere(1.0, 6);
        let mut seen_bad = 0;
        for case in 0..200 {
            let mut m = base.clone();
            for _ in 0..case % 7 {
                let nt = m.triangles.len();
                let f = next(nt);
                match next(5) {
                    0 => {
                        m.triangles.swap_remove(f);
                    }
                    1 => m.triangles.push(m.triangles[f]),
                    2 => m.triangles[f].swap(0, 1),
                    3 => {
                        let nv = m.positions.len();
                        m.triangles
                            .push([next(nv) as u32, next(nv) as u32, next(nv) as u32]);
                    }
                    _ => m.triangles[f][2] = m.triangles[f][0],
                }
            }
            let want = reference(&m);
            for (block, pairing) in [
                (1, None),
                (3, pairing_test()),
                (17, None),
                (17, pairing_test()),
                (1 << 20, pairing_test()),
                (1 << 20, Some(all_paired::<16> as Pairing)),
            ] {
                let d = defects_by_blocks(&m, block, pairing);
                let got = (
                    d.boundary_edges,
                    d.nonmanifold_edges,
                    d.degenerate_triangles,
                );
                assert_eq!(got, want, "case {case}, block {block}");
                assert_eq!(d.is_clean(), want == (0, 0, 0));
                assert_eq!(d.examples.is_empty(), want.0 + want.1 == 0);
                assert_eq!(d.examples, defects_by_blocks(&m, 1 << 20, None).examples);
            }
            seen_bad += usize::from(want != (0, 0, 0));
        }
        assert!(
            seen_bad > 100,
            "the damage must reach the check: {seen_bad}"
        );
    }

    /// Sound by definition: every entry once, its twin once.
    fn sound(l: &[u32]) -> bool {
        l.iter().all(|&x| {
            l.iter().filter(|&&y| y == x).count() == 1
                && l.iter().filter(|&&y| y == x ^ 1).count() == 1
        })
    }

    #[test]
    fn pairing_test_agrees_with_the_definition() {
        let mut rng = xorshift(0x2545_f491_4f6c_dd1d);
        let mut next = move |n: u32| (rng() % u64::from(n)) as u32;
        // (name, longest list it takes, test)
        let tests: Vec<(&str, usize, Pairing)> = {
            let mut t: Vec<(&str, usize, Pairing)> = vec![
                ("8 lanes", 8, all_paired::<8>),
                ("16 lanes", 16, all_paired::<16>),
            ];
            t.extend(pairing_test().map(|p| ("detected", LANES, p)));
            t
        };
        let (mut passed, mut failed) = (0, 0);
        for case in 0..20_000 {
            // sound pairs of a few neighbours, then sometimes damaged; lengths 0..=20
            let pairs = next(11) as usize;
            let mut l: Vec<u32> = Vec::new();
            // (a third of the lists from the fewest possible neighbours: near-collisions)
            let spread = if case % 3 == 0 {
                pairs as u32 + 1
            } else {
                1 << 20
            };
            while l.len() < 2 * pairs {
                let other = 1 + next(spread);
                if !l.contains(&(other << 1)) {
                    l.extend([other << 1, other << 1 | 1]);
                }
            }
            match next(6) {
                0 if !l.is_empty() => {
                    l.swap_remove(next(l.len() as u32) as usize);
                }
                1 if !l.is_empty() => l.push(l[next(l.len() as u32) as usize]),
                2 if !l.is_empty() => {
                    let i = next(l.len() as u32) as usize;
                    l[i] ^= 1;
                }
                3 => l.push(2 + next(6)),
                _ => {}
            }
            // shuffle, then the window: the list followed by unrelated entries
            for i in (1..l.len()).rev() {
                l.swap(i, next(i as u32 + 1) as usize);
            }
            let want = sound(&l);
            let k = l.len();
            let mut window = l.clone();
            window.extend((0..LANES).map(|_| next(40)));
            for &(name, n, test) in &tests {
                let got = test(&window, k);
                if k <= n {
                    assert_eq!(got, want, "{name}: {l:?}");
                } else {
                    assert!(!got, "{name} must refuse {k} entries");
                }
            }
            if k <= 16 {
                if want {
                    passed += 1;
                } else {
                    failed += 1;
                }
            }
        }
        assert!(
            passed > 5000 && failed > 5000,
            "{passed} sound, {failed} not"
        );
    }

    #[test]
    fn cube_is_clean_and_open_cube_is_not() {
        let m = tessera_mesh::demo::cube(1.0);
        assert!(input_defects(&m).is_clean());
        let mut o = m.clone();
        o.triangles.pop();
        let d = input_defects(&o);
        assert_eq!(d.boundary_edges, 3);
        assert!(!d.examples.is_empty());
        let mut f = m.clone();
        f.triangles[0].swap(1, 2);
        let d = input_defects(&f);
        assert!(d.nonmanifold_edges > 0 || d.boundary_edges > 0);
    }
}
