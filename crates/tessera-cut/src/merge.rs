//! Joining two cells of one wedge across a cap: the odd-count radial sets.
//!
//! A radial set with an odd wedge count has no plane through the axis made only of wedge
//! boundaries, so the first cut (the full plane at the start angle) also halves the wedge
//! opposite the start. Its two halves are joined here: every cap face of that plane in the
//! first half and in the second half is removed (away from the axis the two copies are
//! bit-identical with opposite orientation) and the vertices with bit-identical positions are
//! welded. Near the axis the halves' copies were split by different wedge planes (at crossing
//! points that differ by rounding), which leaves thin slits along the axis. Where a slit's two
//! sides match vertex for vertex (the usual case: each is the crossings of the same cap edges
//! with one plane), the second side's vertices are identified with the first's (moving them
//! by rounding) and the slit vanishes, leaving no near-duplicate vertices that `f32` files
//! would merge; other slits are closed by zipping their two sides together in order along
//! the axis (triangles of rounding area).
//!
//! Invariant: for closed halves, every edge of the result is used an even number of times
//! with balanced directions; the caller checks that it is closed (each edge exactly twice)
//! and refuses the result otherwise. The volume is the sum of the halves' volumes up to
//! rounding (the removed faces and the seam lie in the plane and cover the same region).
//! Complexity: O(n) expected (hashing) for n faces of the two halves.

use crate::engine::{compact, Work};
use crate::origin::OriginCode;
use rustc_hash::FxHashMap;
use tessera_mesh::Mesh;

/// Joins `a` and `b` (two cells of one wedge) across the cap faces `cap_a` of `a` and
/// `cap_b` of `b` (the two sides of one plane through the axis with direction `axis`): those
/// faces are removed, identical positions welded, and the slits left along the axis (where
/// the halves' copies of the cap were split by different wedge planes) are closed: by
/// identifying their two sides ([`identify_runs`]) where they match vertex for vertex, else
/// by [`zip`]. `a`'s cell indices are kept; the seam faces get the origin `seam`.
pub(crate) fn join_across_cap(
    a: Work,
    b: Work,
    cap_a: OriginCode,
    cap_b: OriginCode,
    axis: [f64; 3],
    seam: OriginCode,
) -> Work {
    let drop_a: Vec<bool> = a.origins.iter().map(|o| *o == cap_a).collect();
    let drop_b: Vec<bool> = b.origins.iter().map(|o| *o == cap_b).collect();
    let na = a.mesh.positions.len();
    // b's vertices: a's vertex at the same position, or a new one.
    let mut at_pos: FxHashMap<[u64; 3], u32> = FxHashMap::default();
    for (v, p) in a.mesh.positions.iter().enumerate() {
        at_pos.insert([p[0].to_bits(), p[1].to_bits(), p[2].to_bits()], v as u32);
    }
    let mut extra: Vec<[f64; 3]> = Vec::new();
    let remap: Vec<u32> = b
        .mesh
        .positions
        .iter()
        .map(|p| {
            *at_pos
                .entry([p[0].to_bits(), p[1].to_bits(), p[2].to_bits()])
                .or_insert_with(|| {
                    extra.push(*p);
                    (na + extra.len() - 1) as u32
                })
        })
        .collect();
    let mut shared = vec![false; na];
    for &v in &remap {
        if (v as usize) < na {
            shared[v as usize] = true;
        }
    }
    let nf = a.mesh.triangles.len() + b.mesh.triangles.len();
    let mut faces: Vec<[u32; 3]> = Vec::with_capacity(nf);
    let mut origins: Vec<OriginCode> = Vec::with_capacity(nf);
    let with_tags = a.mesh.face_tags.is_some() && b.mesh.face_tags.is_some();
    let mut tags: Vec<u32> = Vec::new();
    for (f, t) in a.mesh.triangles.iter().enumerate() {
        if !drop_a[f] {
            faces.push(*t);
            origins.push(a.origins[f]);
            if let (true, Some(src)) = (with_tags, a.mesh.face_tags.as_ref()) {
                tags.push(src[f]);
            }
        }
    }
    for (f, t) in b.mesh.triangles.iter().enumerate() {
        if !drop_b[f] {
            faces.push(t.map(|v| remap[v as usize]));
            origins.push(b.origins[f]);
            if let (true, Some(src)) = (with_tags, b.mesh.face_tags.as_ref()) {
                tags.push(src[f]);
            }
        }
    }
    let total = na + extra.len();
    let pos = |v: u32| -> [f64; 3] {
        if (v as usize) < na {
            a.mesh.positions[v as usize]
        } else {
            extra[v as usize - na]
        }
    };
    // The slits: what is left open, as loops of boundary edges. Where a slit's two sides
    // are runs of vertices of `a` only and of `b` only between the same two shared vertices,
    // with as many vertices each, they are the same crossing points computed by different
    // planes (a hair apart): `b`'s run is identified with `a`'s and the slit vanishes. What is
    // left is zipped.
    let slits = boundary_loops(&faces);
    let same = identify_runs(&slits, |v| {
        if v as usize >= na {
            1
        } else if shared[v as usize] {
            2
        } else {
            0
        }
    });
    let base_len = faces.len();
    let mut faces_id: Vec<[u32; 3]> = Vec::new();
    if !same.is_empty() {
        faces_id = faces
            .iter()
            .map(|t| t.map(|v| same.get(&v).copied().unwrap_or(v)))
            .collect();
        let rest = boundary_loops(&faces_id);
        for l in &rest {
            faces_id.extend(zip(l, pos, axis));
        }
        if !balanced(&faces_id) {
            faces_id.clear();
        }
    }
    if faces_id.is_empty() {
        for l in &slits {
            faces.extend(zip(l, pos, axis));
        }
    } else {
        faces = faces_id;
    }
    let seam_faces = faces.len() - base_len;
    origins.extend(std::iter::repeat(seam).take(seam_faces));
    if with_tags {
        tags.extend(std::iter::repeat(crate::engine::CAP_TAG).take(seam_faces));
    }
    let positions = compact(&mut faces, total, pos);
    Work {
        mesh: Mesh {
            positions,
            triangles: faces,
            face_tags: with_tags.then_some(tags),
        },
        origins,
        cells: a.cells,
    }
}

/// The boundary loops of `faces` (directed edges without their reverse, chained).
fn boundary_loops(faces: &[[u32; 3]]) -> Vec<Vec<u32>> {
    let edges: Vec<(u32, u32)> = faces
        .iter()
        .flat_map(|t| [(t[0], t[1]), (t[1], t[2]), (t[2], t[0])])
        .collect();
    crate::cap::chain_loops(&edges).closed
}

/// True when every undirected edge of `faces` is used exactly twice, once each way.
fn balanced(faces: &[[u32; 3]]) -> bool {
    let mut count: FxHashMap<(u32, u32), (u32, u32)> = FxHashMap::default();
    for t in faces {
        if t[0] == t[1] || t[1] == t[2] || t[2] == t[0] {
            return false;
        }
        for (u, v) in [(t[0], t[1]), (t[1], t[2]), (t[2], t[0])] {
            let c = count.entry((u.min(v), u.max(v))).or_insert((0, 0));
            if u < v {
                c.0 += 1;
            } else {
                c.1 += 1;
            }
        }
    }
    count.values().all(|&c| c == (1, 1))
}

/// For slit loops: the runs between consecutive shared vertices (`kind` 2) made only of
/// vertices of one side (`kind` 0 for `a`, 1 for `b`); each `b` run from `s` to `t` whose
/// `a` counterpart runs from `t` to `s` with as many vertices (uniquely) is mapped onto it,
/// vertex by vertex (returns `b` vertex → `a` vertex).
fn identify_runs(loops: &[Vec<u32>], kind: impl Fn(u32) -> u8) -> FxHashMap<u32, u32> {
    // (start, end) → runs of a (interior vertices in loop order)
    let mut runs_a: FxHashMap<(u32, u32), Vec<Vec<u32>>> = FxHashMap::default();
    let mut runs_b: Vec<((u32, u32), Vec<u32>)> = Vec::new();
    for l in loops {
        let n = l.len();
        let Some(first) = (0..n).find(|&i| kind(l[i]) == 2) else {
            continue;
        };
        let mut i = first;
        loop {
            let mut run = Vec::new();
            let mut j = (i + 1) % n;
            while kind(l[j]) != 2 {
                run.push(l[j]);
                j = (j + 1) % n;
            }
            if !run.is_empty() {
                let k = kind(run[0]);
                if run.iter().all(|&v| kind(v) == k) {
                    if k == 0 {
                        runs_a.entry((l[i], l[j])).or_default().push(run);
                    } else {
                        runs_b.push(((l[i], l[j]), run));
                    }
                }
            }
            i = j;
            if i == first {
                break;
            }
        }
    }
    let mut out = FxHashMap::default();
    for ((s, t), rb) in runs_b {
        if let Some([ra]) = runs_a.get(&(t, s)).map(|v| v.as_slice()) {
            if ra.len() == rb.len() {
                for (x, y) in rb.iter().zip(ra.iter().rev()) {
                    out.insert(*x, *y);
                }
            }
        }
    }
    out
}

/// Closes a boundary loop `l` (edges `l[i] → l[i + 1]`, positions `pos`) that runs out along
/// the axis `axis` and back: the loop is split at its lowest and highest points along the
/// axis into two chains, which are zipped together, each step taking the shorter of the two
/// possible new diagonals (geometry only chooses among valid options). Returns triangles
/// holding every loop edge reversed and every other edge once in each direction, so the
/// mesh closes whatever the geometry; for a slit of rounding width the triangles have
/// rounding area.
fn zip(l: &[u32], pos: impl Fn(u32) -> [f64; 3], axis: [f64; 3]) -> Vec<[u32; 3]> {
    let n = l.len();
    let mut out = Vec::new();
    if n < 3 {
        return out;
    }
    let ps: Vec<[f64; 3]> = l.iter().map(|&v| pos(v)).collect();
    let ts: Vec<f64> = ps
        .iter()
        .map(|p| p[0] * axis[0] + p[1] * axis[1] + p[2] * axis[2])
        .collect();
    let (mut s, mut e) = (0, 0);
    for i in 1..n {
        if ts[i] < ts[s] {
            s = i;
        }
        if ts[i] > ts[e] {
            e = i;
        }
    }
    if s == e {
        e = (s + n / 2) % n;
    }
    // p: forward from s to e; r: backward from s to e (both start and end at the same vertex)
    let p: Vec<usize> = (0..=(e + n - s) % n).map(|k| (s + k) % n).collect();
    let r: Vec<usize> = (0..=(s + n - e) % n).map(|k| (s + n - k) % n).collect();
    let (a, b) = (p.len() - 1, r.len() - 1);
    let d2 = |x: usize, y: usize| {
        let (u, v) = (ps[x], ps[y]);
        (u[0] - v[0]).powi(2) + (u[1] - v[1]).powi(2) + (u[2] - v[2]).powi(2)
    };
    let emit = |x: usize, y: usize, z: usize, out: &mut Vec<[u32; 3]>| {
        let (x, y, z) = (l[x], l[y], l[z]);
        // A triangle with a repeated vertex is left out: its two real edges cancel.
        if x != y && y != z && z != x {
            out.push([x, y, z]);
        }
    };
    let (mut i, mut j) = (0, 0);
    while i < a || j < b {
        let step_p = j == b || (i < a && d2(p[i + 1], r[j]) <= d2(p[i], r[j + 1]));
        if step_p {
            // holds p[i+1] → p[i] (the loop edge reversed) and closes p[i] → r[j]
            emit(p[i + 1], p[i], r[j], &mut out);
            i += 1;
        } else {
            emit(r[j], r[j + 1], p[i], &mut out);
            j += 1;
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn zip_closes_a_slit_along_the_axis() {
        // A slit along z: up one side (x = 0), down the other (x = 1e-15), with a spike out
        // to a far vertex at each end (as where the slit meets a slab cap).
        let e = 1e-15;
        let pts = [
            [-13.0, 0.0, 30.0], // 0: far, top
            [0.0, 0.0, 30.0],   // 1
            [0.0, 0.0, 25.0],   // 2
            [0.0, 0.0, 10.0],   // 3
            [-9.0, 0.0, 10.0],  // 4: far, bottom
            [e, 0.0, 10.0],     // 5
            [e, 0.0, 17.0],     // 6
            [e, 0.0, 25.0],     // 7
            [e, 0.0, 30.0],     // 8
        ];
        let l: Vec<u32> = (0..pts.len() as u32).collect();
        let t = zip(&l, |v| pts[v as usize], [0.0, 0.0, 1.0]);
        let mut count: FxHashMap<(u32, u32), i32> = FxHashMap::default();
        let loop_edges = (0..l.len()).map(|i| (l[i], l[(i + 1) % l.len()]));
        let tri_edges = t
            .iter()
            .flat_map(|t| [(t[0], t[1]), (t[1], t[2]), (t[2], t[0])]);
        for (u, v) in loop_edges.chain(tri_edges) {
            *count.entry((u, v)).or_insert(0) += 1;
        }
        for (&(u, v), &c) in &count {
            assert_eq!(c, 1, "edge {u}-{v} used {c} times in one direction");
            assert_eq!(count.get(&(v, u)), Some(&1), "edge {u}-{v} unpaired");
        }
        // Every triangle is a sliver: nothing spans from a far vertex along the slit.
        for t in &t {
            let [a, b, c] = t.map(|v| pts[v as usize]);
            let area = crate::geometry::tri_area(a, b, c);
            assert!(area < 1e-12, "{t:?}: {area}");
        }
    }
}
