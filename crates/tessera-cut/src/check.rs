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
    defects_by_blocks(mesh, block)
}

/// [`input_defects`] with lists built for `block` vertices at a time.
fn defects_by_blocks(mesh: &Mesh, block: usize) -> InputDefects {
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
        list.resize((offset[hi] - base) as usize, 0);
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
            let l = &mut list[(w[0] - base) as usize..(w[1] - base) as usize];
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

    #[test]
    fn blocks_agree_with_the_definition_on_damaged_meshes() {
        // deterministic pseudo-random damage: drop, duplicate, flip, add, collapse triangles
        let mut seed = 0x9e37_79b9_7f4a_7c15u64;
        let mut next = move |n: usize| {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            (seed % n as u64) as usize
        };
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
            for block in [1, 3, 17, 1 << 20] {
                let d = defects_by_blocks(&m, block);
                let got = (
                    d.boundary_edges,
                    d.nonmanifold_edges,
                    d.degenerate_triangles,
                );
                assert_eq!(got, want, "case {case}, block {block}");
                assert_eq!(d.is_clean(), want == (0, 0, 0));
                assert_eq!(d.examples.is_empty(), want.0 + want.1 == 0);
                assert_eq!(d.examples, defects_by_blocks(&m, 1 << 20).examples);
            }
            seen_bad += usize::from(want != (0, 0, 0));
        }
        assert!(
            seen_bad > 100,
            "the damage must reach the check: {seen_bad}"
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
