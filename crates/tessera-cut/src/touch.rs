//! Cross-section loops that touch: where the model touches itself exactly on a cutting
//! surface, a vertex of one cross-section loop lies on an edge of another (or of its own
//! loop). The region inside the loops is still a well-defined polygon, with a boundary that
//! touches itself at that vertex; the CDT can triangulate it once the vertex is also a vertex
//! of the edge it lies on. [`split_touching`] inserts every such vertex into the edges it
//! lies on (in the cap's chart, by exact orientation), and [`split_faces`] splits the mesh
//! faces along those edges on BOTH sides of the surface the same way, so the two cells stay
//! closed and conforming (the pieces then touch at the vertex: the component search and the
//! written check decide whether they are one piece or two).
//!
//! Invariant: every inserted vertex lies exactly (exact `orient2d`, strictly between the
//! endpoints) on the chart image of the edge it splits; a face is replaced by triangles that
//! cover the same polygon (the face with its edge points), with the same orientation, and
//! every directed edge of the old face is the union of directed edges of the new ones.
//! [`crossings`] lists every pair of loop edges that cross in a chart, [`close_pairs`] every
//! pair that comes closer in 3D than the chords' sagitta (for the curved cut's local
//! refinement where two loops come closer than their chords can tell apart).
//!
//! Complexity: O(n + k) expected for n loop vertices (a uniform grid of the loops' edges;
//! an edge spanning many cells is tested against every vertex) and k incidences; splitting
//! faces is one hash lookup per face edge of a cell, done only when some edge was split.

use crate::predicates::{orient2d, Sign};
use rustc_hash::FxHashMap;

/// A loop edge `(a, b)` (in loop order) split at the points `p` (in order from `a`): the ids
/// are the caller's.
pub type EdgeSplit = (u32, u32, Vec<u32>);

/// Edges longer than this many grid cells (in either direction) are tested against every
/// vertex instead of being entered in the grid.
const LONG: i64 = 64;

/// Inserts every loop vertex that lies strictly inside a loop edge (exact orientation in the
/// chart `pts`) into that edge; returns the edges split, in local ids (indices into `pts`).
/// A vertex next to the edge in its own loop (a loop turning back on itself) is not inserted:
/// that is a fold or a spike, not a contact.
pub fn split_touching(pts: &[[f64; 2]], loops: &mut [Vec<u32>]) -> Vec<EdgeSplit> {
    let verts: Vec<u32> = {
        let mut v: Vec<u32> = loops.iter().flatten().copied().collect();
        v.sort_unstable();
        v.dedup();
        v
    };
    if verts.is_empty() {
        return Vec::new();
    }
    let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
    for &v in &verts {
        let p = pts[v as usize];
        for k in 0..2 {
            lo[k] = lo[k].min(p[k]);
            hi[k] = hi[k].max(p[k]);
        }
    }
    let side = ((hi[0] - lo[0]).max(hi[1] - lo[1]) / (verts.len() as f64).sqrt()).max(1e-300);
    let cell = |p: [f64; 2]| -> (i64, i64) {
        (
            ((p[0] - lo[0]) / side).floor() as i64,
            ((p[1] - lo[1]) / side).floor() as i64,
        )
    };
    // edges as (loop, index of its first vertex)
    let mut grid: FxHashMap<(i64, i64), Vec<(u32, u32)>> = FxHashMap::default();
    let mut long: Vec<(u32, u32)> = Vec::new();
    for (li, l) in loops.iter().enumerate() {
        for i in 0..l.len() {
            let (a, b) = (pts[l[i] as usize], pts[l[(i + 1) % l.len()] as usize]);
            let (ca, cb) = (cell(a), cell(b));
            let (x0, x1) = (ca.0.min(cb.0), ca.0.max(cb.0));
            let (y0, y1) = (ca.1.min(cb.1), ca.1.max(cb.1));
            if x1 - x0 > LONG || y1 - y0 > LONG {
                long.push((li as u32, i as u32));
                continue;
            }
            for x in x0..=x1 {
                for y in y0..=y1 {
                    grid.entry((x, y)).or_default().push((li as u32, i as u32));
                }
            }
        }
    }
    // (loop, edge index) -> points inside it
    let mut on: FxHashMap<(u32, u32), Vec<u32>> = FxHashMap::default();
    for &v in &verts {
        let p = pts[v as usize];
        let c = cell(p);
        let mut test = |&(li, i): &(u32, u32)| {
            let l = &loops[li as usize];
            let n = l.len();
            let (a, b) = (l[i as usize], l[(i as usize + 1) % n]);
            if v == a || v == b {
                return;
            }
            // a loop turning back at the edge's ends: not a contact
            if l[(i as usize + n - 1) % n] == v || l[(i as usize + 2) % n] == v {
                return;
            }
            let (pa, pb) = (pts[a as usize], pts[b as usize]);
            if p == pa || p == pb || orient2d(pa, pb, p) != Sign::Zero {
                return;
            }
            // collinear: strictly between along a coordinate in which a and b differ
            let k = if pa[0] != pb[0] { 0 } else { 1 };
            let (s, t) = (pa[k].min(pb[k]), pa[k].max(pb[k]));
            if p[k] > s && p[k] < t {
                let e = on.entry((li, i)).or_default();
                if !e.contains(&v) {
                    e.push(v);
                }
            }
        };
        if let Some(es) = grid.get(&c) {
            es.iter().for_each(&mut test);
        }
        long.iter().for_each(&mut test);
    }
    if on.is_empty() {
        return Vec::new();
    }
    let mut splits = Vec::with_capacity(on.len());
    let mut by_loop: FxHashMap<u32, Vec<(u32, Vec<u32>)>> = FxHashMap::default();
    for ((li, i), mut ps) in on {
        let l = &loops[li as usize];
        let (a, b) = (l[i as usize], l[(i as usize + 1) % l.len()]);
        let pa = pts[a as usize];
        let pb = pts[b as usize];
        let k = if pa[0] != pb[0] { 0 } else { 1 };
        let up = pb[k] > pa[k];
        ps.sort_by(|&x, &y| {
            let (x, y) = (pts[x as usize][k], pts[y as usize][k]);
            if up {
                x.total_cmp(&y)
            } else {
                y.total_cmp(&x)
            }
        });
        splits.push((a, b, ps.clone()));
        by_loop.entry(li).or_default().push((i, ps));
    }
    for (li, mut edges) in by_loop {
        edges.sort_unstable_by_key(|e| e.0);
        let l = &mut loops[li as usize];
        let mut out = Vec::with_capacity(l.len() + edges.len());
        let mut next = edges.iter().peekable();
        for (i, &v) in l.iter().enumerate() {
            out.push(v);
            if let Some((_, ps)) = next.next_if(|e| e.0 as usize == i) {
                out.extend_from_slice(ps);
            }
        }
        *l = out;
    }
    splits.sort_unstable();
    splits
}

/// Every pair of loop edges that cross properly in the chart `pts` (exact orientation: each
/// edge's endpoints strictly on both sides of the other), as pairs of (first, second vertex)
/// of each edge; at most `limit` pairs. The triangulator reports one crossing; a curved cut
/// refines the model around all of them at once. O(n + k) expected (the grid of
/// [`split_touching`]).
pub fn crossings(pts: &[[f64; 2]], loops: &[Vec<u32>], limit: usize) -> Vec<[u32; 4]> {
    let segs: Vec<(u32, u32)> = loops
        .iter()
        .flat_map(|l| (0..l.len()).map(move |i| (l[i], l[(i + 1) % l.len()])))
        .collect();
    if segs.is_empty() {
        return Vec::new();
    }
    let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
    for &(a, _) in &segs {
        let p = pts[a as usize];
        for k in 0..2 {
            lo[k] = lo[k].min(p[k]);
            hi[k] = hi[k].max(p[k]);
        }
    }
    let side = ((hi[0] - lo[0]).max(hi[1] - lo[1]) / (segs.len() as f64).sqrt()).max(1e-300);
    let cell = |p: [f64; 2]| -> (i64, i64) {
        (
            ((p[0] - lo[0]) / side).floor() as i64,
            ((p[1] - lo[1]) / side).floor() as i64,
        )
    };
    let mut grid: FxHashMap<(i64, i64), Vec<u32>> = FxHashMap::default();
    let mut long: Vec<u32> = Vec::new();
    for (i, &(a, b)) in segs.iter().enumerate() {
        let (ca, cb) = (cell(pts[a as usize]), cell(pts[b as usize]));
        let (x0, x1) = (ca.0.min(cb.0), ca.0.max(cb.0));
        let (y0, y1) = (ca.1.min(cb.1), ca.1.max(cb.1));
        if x1 - x0 > LONG || y1 - y0 > LONG {
            long.push(i as u32);
            continue;
        }
        for x in x0..=x1 {
            for y in y0..=y1 {
                grid.entry((x, y)).or_default().push(i as u32);
            }
        }
    }
    let cross = |i: u32, j: u32| -> bool {
        let ((a, b), (c, d)) = (segs[i as usize], segs[j as usize]);
        if a == c || a == d || b == c || b == d {
            return false;
        }
        let p = |v: u32| pts[v as usize];
        let s = |x: u32, y: u32, z: u32| orient2d(p(x), p(y), p(z));
        let (s1, s2) = (s(a, b, c), s(a, b, d));
        let (s3, s4) = (s(c, d, a), s(c, d, b));
        s1 != Sign::Zero
            && s2 != Sign::Zero
            && s1 != s2
            && s3 != Sign::Zero
            && s4 != Sign::Zero
            && s3 != s4
    };
    let mut found: Vec<(u32, u32)> = Vec::new();
    let check = |i: u32, j: u32, found: &mut Vec<(u32, u32)>| {
        if i != j && cross(i, j) {
            found.push((i.min(j), i.max(j)));
        }
    };
    for es in grid.values() {
        for (x, &i) in es.iter().enumerate() {
            for &j in &es[x + 1..] {
                check(i, j, &mut found);
            }
        }
        if found.len() > 4 * limit {
            break;
        }
    }
    for &i in &long {
        for j in 0..segs.len() as u32 {
            check(i, j, &mut found);
        }
    }
    found.sort_unstable();
    found.dedup();
    found.truncate(limit);
    found
        .into_iter()
        .map(|(i, j)| {
            let ((a, b), (c, d)) = (segs[i as usize], segs[j as usize]);
            [a, b, c, d]
        })
        .collect()
}

/// The endpoints of every pair of loop edges (not sharing a vertex) that come closer in 3D
/// than their chords' sagitta on a surface of curvature `kappa` could tell apart (twice
/// `κ(ℓa² + ℓb²)/8`): where two loops' chords may cross in a cap's chart although the walls
/// they follow do not meet. At most `limit` pairs. O(n + k) expected (a hash grid of the
/// edges' boxes, grown by that distance; cells of the mean edge length).
pub fn close_pairs(p3: &[[f64; 3]], loops: &[Vec<u32>], kappa: f64, limit: usize) -> Vec<[f64; 3]> {
    let segs: Vec<(u32, u32)> = loops
        .iter()
        .flat_map(|l| (0..l.len()).map(move |i| (l[i], l[(i + 1) % l.len()])))
        .filter(|(a, b)| a != b)
        .collect();
    if segs.is_empty() || !(kappa.is_finite() && kappa > 0.0) {
        return Vec::new();
    }
    let p = |v: u32| p3[v as usize];
    let len2 = |&(a, b): &(u32, u32)| {
        let (x, y) = (p(a), p(b));
        (x[0] - y[0]).powi(2) + (x[1] - y[1]).powi(2) + (x[2] - y[2]).powi(2)
    };
    let sag = |i: usize| kappa * len2(&segs[i]) / 8.0;
    let mean = segs.iter().map(|s| len2(s).sqrt()).sum::<f64>() / segs.len() as f64;
    let cell = mean.max(1e-300);
    let key = |x: f64| (x / cell).floor() as i64;
    let mut grid: FxHashMap<(i64, i64, i64), Vec<u32>> = FxHashMap::default();
    for (i, &(a, b)) in segs.iter().enumerate() {
        let g = 2.0 * sag(i);
        let (x, y) = (p(a), p(b));
        let lo = [x[0].min(y[0]) - g, x[1].min(y[1]) - g, x[2].min(y[2]) - g];
        let hi = [x[0].max(y[0]) + g, x[1].max(y[1]) + g, x[2].max(y[2]) + g];
        let (k0, k1) = (lo.map(key), hi.map(key));
        if (k1[0] - k0[0] + 1) * (k1[1] - k0[1] + 1) * (k1[2] - k0[2] + 1) > 4096 {
            continue; // a very long chord: its sagitta is not what makes loops cross
        }
        for u in k0[0]..=k1[0] {
            for v in k0[1]..=k1[1] {
                for w in k0[2]..=k1[2] {
                    grid.entry((u, v, w)).or_default().push(i as u32);
                }
            }
        }
    }
    let mut pairs: Vec<(u32, u32)> = Vec::new();
    for es in grid.values() {
        for (x, &i) in es.iter().enumerate() {
            for &j in &es[x + 1..] {
                let ((a, b), (c, d)) = (segs[i as usize], segs[j as usize]);
                if a == c || a == d || b == c || b == d {
                    continue;
                }
                let g = 2.0 * (sag(i as usize) + sag(j as usize));
                if seg_dist2(p(a), p(b), p(c), p(d)) <= g * g {
                    pairs.push((i.min(j), i.max(j)));
                }
            }
        }
    }
    pairs.sort_unstable();
    pairs.dedup();
    pairs.truncate(limit);
    pairs
        .into_iter()
        .flat_map(|(i, j)| {
            let ((a, b), (c, d)) = (segs[i as usize], segs[j as usize]);
            [p(a), p(b), p(c), p(d)]
        })
        .collect()
}

/// Squared distance between the segments `a b` and `c d` (closest points, clamped).
fn seg_dist2(a: [f64; 3], b: [f64; 3], c: [f64; 3], d: [f64; 3]) -> f64 {
    let sub = |x: [f64; 3], y: [f64; 3]| [x[0] - y[0], x[1] - y[1], x[2] - y[2]];
    let dot = |x: [f64; 3], y: [f64; 3]| x[0] * y[0] + x[1] * y[1] + x[2] * y[2];
    let (u, v, w) = (sub(b, a), sub(d, c), sub(a, c));
    let (aa, bb, cc, dd, ee) = (dot(u, u), dot(u, v), dot(v, v), dot(u, w), dot(v, w));
    let den = aa * cc - bb * bb;
    let mut s = if den > 1e-300 {
        ((bb * ee - cc * dd) / den).clamp(0.0, 1.0)
    } else {
        0.0
    };
    let mut t = if cc > 1e-300 { (bb * s + ee) / cc } else { 0.0 };
    if t < 0.0 {
        t = 0.0;
        s = if aa > 1e-300 {
            (-dd / aa).clamp(0.0, 1.0)
        } else {
            0.0
        };
    } else if t > 1.0 {
        t = 1.0;
        s = if aa > 1e-300 {
            ((bb - dd) / aa).clamp(0.0, 1.0)
        } else {
            0.0
        };
    }
    let q = [
        w[0] + s * u[0] - t * v[0],
        w[1] + s * u[1] - t * v[1],
        w[2] + s * u[2] - t * v[2],
    ];
    dot(q, q)
}

/// The points to insert per undirected edge (`min`, `max` id), ordered from `min` to `max`.
pub type SplitMap = FxHashMap<(u32, u32), Vec<u32>>;

/// Adds `splits` (edges in either direction) to `map`.
pub fn add_splits(map: &mut SplitMap, splits: &[EdgeSplit]) {
    for (a, b, ps) in splits {
        let mut ps = ps.clone();
        if a > b {
            ps.reverse();
        }
        map.insert((*a.min(b), *a.max(b)), ps);
    }
}

/// Replaces every face of `faces` that has an edge in `map` by triangles over the face's
/// corners and the edge points (its polygon, fanned from a corner whose two edges carry no
/// point, or else from the corner opposite the one edge that carries points; when every
/// corner touches a split edge, the polygon is triangulated by ear clipping in the face's
/// plane, never making a zero-area triangle from points of one edge). `keep(i, j)` is
/// called for each new face `j` made from old face `i` (to copy provenance and tags); the
/// new faces replace the old one in place (first) and are appended (the rest). Returns
/// false when a face could not be split (it is left as it was).
pub fn split_faces(
    faces: &mut Vec<[u32; 3]>,
    map: &SplitMap,
    at: impl Fn(u32) -> [f64; 3],
    mut keep: impl FnMut(usize),
) -> bool {
    if map.is_empty() {
        return true;
    }
    let mut ok = true;
    let n = faces.len();
    for f in 0..n {
        let t = faces[f];
        let pts_on = |k: usize| -> Option<Vec<u32>> {
            let (a, b) = (t[k], t[(k + 1) % 3]);
            map.get(&(a.min(b), a.max(b))).map(|ps| {
                let mut ps = ps.clone();
                if a > b {
                    ps.reverse();
                }
                ps
            })
        };
        let on: [Option<Vec<u32>>; 3] = [pts_on(0), pts_on(1), pts_on(2)];
        if on.iter().all(|o| o.is_none()) {
            continue;
        }
        // the face's polygon, from corner 0
        let mut poly: Vec<u32> = Vec::with_capacity(8);
        let mut corner_at = [0usize; 3];
        for k in 0..3 {
            corner_at[k] = poly.len();
            poly.push(t[k]);
            if let Some(ps) = &on[k] {
                poly.extend_from_slice(ps);
            }
        }
        let m = poly.len();
        // a corner whose two edges carry no point: fan from it
        let free = (0..3).find(|&k| on[k].is_none() && on[(k + 2) % 3].is_none());
        let new: Vec<[u32; 3]> = match free {
            Some(k) => {
                let s = corner_at[k];
                (1..m - 1)
                    .map(|i| [poly[s], poly[(s + i) % m], poly[(s + i + 1) % m]])
                    .collect()
            }
            None => match ear_clip(&poly, &t, &at) {
                Some(tris) => tris,
                None => {
                    ok = false;
                    continue;
                }
            },
        };
        let mut it = new.into_iter();
        if let Some(first) = it.next() {
            faces[f] = first;
        }
        for tri in it {
            faces.push(tri);
            keep(f);
        }
    }
    ok
}

/// Ear clipping of a face polygon (corners of `t` with points on its edges, in order) in
/// the face's own plane: an ear is three consecutive points turning the face's way (exact
/// orientation in the projection that drops the face normal's largest coordinate) with no
/// other polygon point inside or on it. `None` when no ear is left (not expected for a face
/// whose edge points lie on its edges).
fn ear_clip(poly: &[u32], t: &[u32; 3], at: &impl Fn(u32) -> [f64; 3]) -> Option<Vec<[u32; 3]>> {
    let (p0, p1, p2) = (at(t[0]), at(t[1]), at(t[2]));
    let n = tessera_mesh::vec3::cross(
        tessera_mesh::vec3::sub(p1, p0),
        tessera_mesh::vec3::sub(p2, p0),
    );
    let drop = (0..3)
        .max_by(|&i, &j| n[i].abs().total_cmp(&n[j].abs()))
        .unwrap_or(2);
    let (u, v) = ((drop + 1) % 3, (drop + 2) % 3);
    let q = |x: u32| {
        let p = at(x);
        [p[u], p[v]]
    };
    let want = orient2d(q(t[0]), q(t[1]), q(t[2]));
    if want == Sign::Zero {
        return None;
    }
    let mut rest: Vec<u32> = poly.to_vec();
    let mut out = Vec::with_capacity(poly.len());
    while rest.len() > 3 {
        let m = rest.len();
        let ear = (0..m).find(|&i| {
            let (a, b, c) = (rest[(i + m - 1) % m], rest[i], rest[(i + 1) % m]);
            if orient2d(q(a), q(b), q(c)) != want {
                return false;
            }
            rest.iter().all(|&x| {
                x == a
                    || x == b
                    || x == c
                    || orient2d(q(a), q(b), q(x)) != want
                    || orient2d(q(b), q(c), q(x)) != want
                    || orient2d(q(c), q(a), q(x)) != want
            })
        })?;
        let (a, b, c) = (rest[(ear + m - 1) % m], rest[ear], rest[(ear + 1) % m]);
        out.push([a, b, c]);
        rest.remove(ear);
    }
    if orient2d(q(rest[0]), q(rest[1]), q(rest[2])) != want {
        return None;
    }
    out.push([rest[0], rest[1], rest[2]]);
    Some(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn vertex_on_another_loops_edge_is_inserted() {
        // two squares side by side, the right one's corner 5 on the left one's right edge
        let pts = [
            [0.0, 0.0],
            [2.0, 0.0],
            [2.0, 2.0],
            [0.0, 2.0],
            [3.0, 0.0],
            [2.0, 1.0],
            [3.0, 2.0],
        ];
        let mut loops = vec![vec![0, 1, 2, 3], vec![5, 4, 6]];
        assert!(tessera_triangulate::triangulate_loops(&pts, &loops).is_err());
        let s = split_touching(&pts, &mut loops);
        assert_eq!(s, vec![(1, 2, vec![5])]);
        assert_eq!(loops[0], vec![0, 1, 5, 2, 3]);
        let t = tessera_triangulate::triangulate_loops(&pts, &loops).unwrap();
        let area: f64 = t
            .iter()
            .map(|t| {
                let (a, b, c) = (pts[t[0] as usize], pts[t[1] as usize], pts[t[2] as usize]);
                0.5 * ((b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]))
            })
            .sum();
        assert_eq!(area, 4.0 + 1.0);
    }

    #[test]
    fn faces_along_a_split_edge_are_split_alike() {
        let pos = [
            [0.0, 0.0, 0.0],
            [2.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [1.0, 1.0, 0.0],
            [1.0, -1.0, 0.0],
        ];
        // two faces sharing edge 0-1, point 2 on it
        let mut faces = vec![[0, 1, 3], [1, 0, 4]];
        let mut map = SplitMap::default();
        add_splits(&mut map, &[(1, 0, vec![2])]);
        let mut copies = Vec::new();
        assert!(split_faces(
            &mut faces,
            &map,
            |v| pos[v as usize],
            |f| copies.push(f)
        ));
        assert_eq!(faces.len(), 4);
        assert_eq!(copies, vec![0, 1]);
        // every directed edge has its twin
        let mut e: Vec<(u32, u32)> = faces
            .iter()
            .flat_map(|t| (0..3).map(move |k| (t[k], t[(k + 1) % 3])))
            .collect();
        e.sort_unstable();
        for &(a, b) in &e {
            let twin = e.binary_search(&(b, a)).is_ok();
            let outer = [(0, 2), (2, 1), (1, 0), (0, 4), (4, 1), (1, 3), (3, 0)]
                .iter()
                .any(|&(x, y)| (x, y) == (a, b) || (y, x) == (a, b));
            assert!(twin || outer, "{a}-{b}");
        }
        assert!(!e.contains(&(0, 1)) && !e.contains(&(1, 0)));
    }

    #[test]
    fn a_face_with_points_on_every_edge_is_ear_clipped() {
        let pos = [
            [0.0, 0.0, 0.0],
            [4.0, 0.0, 0.0],
            [0.0, 4.0, 0.0],
            [2.0, 0.0, 0.0],
            [2.0, 2.0, 0.0],
            [0.0, 2.0, 0.0],
        ];
        let mut faces = vec![[0, 1, 2]];
        let mut map = SplitMap::default();
        add_splits(
            &mut map,
            &[(0, 1, vec![3]), (1, 2, vec![4]), (2, 0, vec![5])],
        );
        assert!(split_faces(&mut faces, &map, |v| pos[v as usize], |_| {}));
        assert_eq!(faces.len(), 4);
        let area: f64 = faces
            .iter()
            .map(|t| {
                let (a, b, c) = (pos[t[0] as usize], pos[t[1] as usize], pos[t[2] as usize]);
                0.5 * ((b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]))
            })
            .sum();
        assert_eq!(area, 8.0);
        for t in &faces {
            let (a, b, c) = (pos[t[0] as usize], pos[t[1] as usize], pos[t[2] as usize]);
            let s = (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]);
            assert!(s > 0.0, "{t:?}");
        }
    }
}
