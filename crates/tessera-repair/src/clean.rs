//! Clean-up steps: drop degenerate and duplicate triangles, remove zero-area triangles by
//! edge flips.
//!
//! - *Degenerate*: a repeated vertex index; dropped.
//! - *Duplicates*: triangles on the same three vertices form a group; opposite copies cancel
//!   pairwise (zero-thickness double walls), and of the majority orientation's surplus the
//!   first in input order stays. O(n log n) (a parallel sort of 16-byte keys).
//! - *Zero area*: three distinct, exactly collinear corners; the longest edge is flipped with
//!   the neighbour across it, keeping the quad's boundary (so closedness and orientation).
//!
//! Guarantee: no vertex moves; the boundary of the surface is unchanged by the flips.

use rustc_hash::FxHashMap;
use tessera_mesh::topology::is_degenerate;
use tessera_mesh::vec3::{dot, sub};
use tessera_mesh::Mesh;

/// Drops triangles with a repeated vertex; returns how many went.
pub fn drop_degenerate(mesh: &mut Mesh) -> usize {
    retain_triangles(mesh, |t| !is_degenerate(t))
}

/// Keeps the triangles (and their tags) for which `keep` is true; returns how many went.
pub(crate) fn retain_triangles(mesh: &mut Mesh, mut keep: impl FnMut(&[u32; 3]) -> bool) -> usize {
    let before = mesh.triangles.len();
    let flags: Vec<bool> = mesh.triangles.iter().map(&mut keep).collect();
    let mut i = 0;
    mesh.triangles.retain(|_| {
        i += 1;
        flags[i - 1]
    });
    if let Some(tags) = &mut mesh.face_tags {
        let mut i = 0;
        tags.retain(|_| {
            i += 1;
            flags[i - 1]
        });
    }
    before - mesh.triangles.len()
}

/// Drops duplicate triangles (see the module docs); returns how many went.
pub fn drop_duplicates(mesh: &mut Mesh) -> usize {
    let drop = duplicate_flags(&mesh.triangles);
    let mut i = 0;
    retain_triangles(mesh, |_| {
        i += 1;
        !drop[i - 1]
    })
}

/// Which triangles [`drop_duplicates`] removes. Triangles with the same three vertices form a
/// group; the parity of each one's permutation of the sorted triple is its orientation.
/// Opposite copies cancel pairwise; of the majority orientation's surplus the first in input
/// order stays. Groups are found by sorting `(sorted triple, index)` (16 bytes a triangle, in
/// parallel): O(n log n), no allocation per triangle.
fn duplicate_flags(tris: &[[u32; 3]]) -> Vec<bool> {
    use rayon::prelude::*;
    let mut keyed: Vec<[u32; 4]> = tris
        .par_iter()
        .enumerate()
        .map(|(t, tri)| {
            let mut k = *tri;
            k.sort_unstable();
            [k[0], k[1], k[2], t as u32]
        })
        .collect();
    keyed.par_sort_unstable();
    let mut drop = vec![false; tris.len()];
    for group in keyed.chunk_by(|a, b| a[..3] == b[..3]) {
        if group.len() < 2 {
            continue;
        }
        // Even rotations of the sorted triple keep the orientation.
        let k = [group[0][0], group[0][1], group[0][2]];
        let even = |t: &u32| {
            let tri = tris[*t as usize];
            tri == k || tri == [k[1], k[2], k[0]] || tri == [k[2], k[0], k[1]]
        };
        // in input order (the index breaks ties in the sort)
        let (pos, neg): (Vec<u32>, Vec<u32>) = group.iter().map(|e| e[3]).partition(even);
        let keep = survivor(&pos, &neg);
        for e in group {
            if Some(e[3]) != keep {
                drop[e[3] as usize] = true;
            }
        }
    }
    drop
}

/// The copy of a duplicate group that stays, given its two orientations' copies in input
/// order: opposite copies cancel pairwise, and of the majority's surplus the first stays.
fn survivor(pos: &[u32], neg: &[u32]) -> Option<u32> {
    if pos.len() > neg.len() {
        Some(pos[0])
    } else if neg.len() > pos.len() {
        Some(neg[0])
    } else {
        None
    }
}

/// Removes zero-area triangles by flipping their longest edge: a flat triangle `(p, q, m)` with
/// `m` on the segment `pq` and the triangle `(q, p, d)` across `pq` become `(p, d, m)` and
/// `(d, q, m)`. The quad's boundary is kept, so closedness and orientation are too. Skipped when
/// the new edge `m–d` already exists or the neighbour is flat as well; repeated a few rounds
/// because a flip can expose another flat triangle. Returns the number of flips.
pub fn flip_zero_area(mesh: &mut Mesh) -> usize {
    use tessera_mesh::topology::is_collinear;
    let mut flips = 0;
    for _round in 0..8 {
        let flat: Vec<usize> = (0..mesh.triangles.len())
            .filter(|&t| {
                let tri = mesh.triangles[t];
                !is_degenerate(&tri) && {
                    let [a, b, c] = mesh.corners(t);
                    is_collinear(a, b, c)
                }
            })
            .collect();
        if flat.is_empty() {
            break;
        }
        let mut half: FxHashMap<(u32, u32), usize> = FxHashMap::default();
        for (t, tri) in mesh.triangles.iter().enumerate() {
            for k in 0..3 {
                half.insert((tri[k], tri[(k + 1) % 3]), t);
            }
        }
        let mut touched = vec![false; mesh.triangles.len()];
        let mut done = 0;
        for &t in &flat {
            if touched[t] {
                continue;
            }
            let tri = mesh.triangles[t];
            let len2 = |i: usize, j: usize| {
                let d = sub(
                    mesh.positions[tri[i] as usize],
                    mesh.positions[tri[j] as usize],
                );
                dot(d, d)
            };
            // The longest edge k -> k+1; the middle vertex is the third one.
            let k = (0..3)
                .max_by(|&i, &j| len2(i, (i + 1) % 3).total_cmp(&len2(j, (j + 1) % 3)))
                .unwrap_or(0);
            let (p, q, m) = (tri[k], tri[(k + 1) % 3], tri[(k + 2) % 3]);
            let n = match half.get(&(q, p)) {
                Some(&n) if n != t && !touched[n] => n,
                _ => continue,
            };
            let nt = mesh.triangles[n];
            let d = nt.iter().copied().find(|&v| v != p && v != q);
            let d = match d {
                Some(d) if d != m => d,
                _ => continue,
            };
            if half.contains_key(&(m, d)) || half.contains_key(&(d, m)) {
                continue;
            }
            let pd = |v: u32| mesh.positions[v as usize];
            if is_collinear(pd(p), pd(d), pd(m)) || is_collinear(pd(d), pd(q), pd(m)) {
                continue;
            }
            mesh.triangles[t] = [p, d, m];
            mesh.triangles[n] = [d, q, m];
            for x in [t, n] {
                touched[x] = true;
            }
            half.insert((m, d), t);
            half.insert((d, m), n);
            done += 1;
        }
        flips += done;
        if done == 0 {
            break;
        }
    }
    flips
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The former definition (a hash map of groups), kept as the oracle.
    fn duplicate_flags_by_map(tris: &[[u32; 3]]) -> Vec<bool> {
        let mut groups: FxHashMap<[u32; 3], (Vec<u32>, Vec<u32>)> = FxHashMap::default();
        for (t, tri) in tris.iter().enumerate() {
            let mut k = *tri;
            k.sort_unstable();
            let even = *tri == k || *tri == [k[1], k[2], k[0]] || *tri == [k[2], k[0], k[1]];
            let e = groups.entry(k).or_default();
            if even {
                e.0.push(t as u32)
            } else {
                e.1.push(t as u32)
            }
        }
        let mut drop = vec![false; tris.len()];
        for (pos, neg) in groups.values() {
            if pos.len() + neg.len() < 2 {
                continue;
            }
            let keep = survivor(pos, neg);
            for &t in pos.iter().chain(neg.iter()) {
                if Some(t) != keep {
                    drop[t as usize] = true;
                }
            }
        }
        drop
    }

    #[test]
    fn duplicate_groups_by_sorting_match_the_map_definition() {
        let mut s = 0x853c_49e6_748f_ea9bu64;
        let mut next = move |n: u64| {
            s ^= s << 13;
            s ^= s >> 7;
            s ^= s << 17;
            s % n
        };
        let mut seen = 0;
        for case in 0..300 {
            // few vertices, so triples repeat in every rotation and orientation
            let nv = 3 + next(6) as u32;
            let tris: Vec<[u32; 3]> = (0..next(60) + case % 3)
                .map(|_| {
                    [
                        next(nv as u64) as u32,
                        next(nv as u64) as u32,
                        next(nv as u64) as u32,
                    ]
                })
                .collect();
            let want = duplicate_flags_by_map(&tris);
            assert_eq!(duplicate_flags(&tris), want, "case {case}: {tris:?}");
            seen += want.iter().filter(|&&d| d).count();
        }
        assert!(seen > 1000, "duplicates must occur: {seen}");
    }
}
