//! Repair: the switchable clean-up steps run before any processing, each one reported.
//!
//! In order: weld (exact, or within a tolerance); drop degenerate triangles (a repeated
//! vertex); drop duplicate triangles (same three vertices: one copy of the majority orientation
//! is kept, and pairs of opposite copies — zero-thickness double walls — cancel); make the
//! orientation consistent per shell (breadth-first over two-triangle edges); flip inside-out
//! closed shells (a shell nested inside an even number of other closed shells must have
//! positive volume, inside an odd number negative); fill small holes (optional); drop
//! unreferenced vertices.
//!
//! Guarantee: repair never moves a vertex except by welding, never adds a vertex, and only
//! adds triangles when hole filling is on. What it cannot close is named by
//! [`RepairReport::remaining`]. Complexity: O(n) expected, plus O(k·n_s) ray casts for k ≤ 256
//! closed shells when more than one closed shell exists.

use crate::mesh::{cross, dot, sub};
use crate::topology::{is_degenerate, shell_labels, EdgeTable, TopologyReport};
use crate::Mesh;
use rustc_hash::FxHashMap;

/// Which repair steps run.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct RepairOptions {
    /// Weld vertices with bit-identical coordinates (default on).
    pub weld: bool,
    /// Weld within this distance (mm) instead of exactly; closes cracked CAD exports.
    pub weld_tolerance: Option<f64>,
    /// Drop triangles with a repeated vertex (default on).
    pub drop_degenerate: bool,
    /// Drop duplicate triangles (default on).
    pub drop_duplicates: bool,
    /// Make orientation consistent within each shell (default on).
    pub orient: bool,
    /// Remove zero-area triangles (exactly collinear corners) by flipping their longest edge
    /// (default on). Flat slivers break cross-sections: a cut through one makes a cap vertex
    /// lie on another cap edge.
    pub flip_zero_area: bool,
    /// Flip closed shells whose volume has the wrong sign for their nesting (default on).
    pub flip_inside_out: bool,
    /// Fill holes whose boundary has at most this many edges (default 0: off).
    pub fill_holes: usize,
    /// When the exact self-union (tessera-union) runs before cutting (default `auto`).
    /// Not a repair step: the pipeline runs it after repair.
    pub union: UnionMode,
}

/// When the pipeline resolves self-intersections and overlapping shells (recipe key
/// `repair.union`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum UnionMode {
    /// When the repaired mesh is closed and some of its triangles cross or a shell lies
    /// inside another; if the union cannot be done the cut goes on without it, with a
    /// warning.
    #[default]
    Auto,
    /// Always (even on open input: flaps are trimmed); a failure stops the job.
    Always,
    /// Never: overlapping shells are cut as they are.
    Never,
}

impl Default for RepairOptions {
    fn default() -> Self {
        RepairOptions {
            weld: true,
            weld_tolerance: None,
            drop_degenerate: true,
            drop_duplicates: true,
            orient: true,
            flip_zero_area: true,
            flip_inside_out: true,
            fill_holes: 0,
            union: UnionMode::Auto,
        }
    }
}

impl RepairOptions {
    /// No step at all.
    pub fn none() -> Self {
        RepairOptions {
            weld: false,
            weld_tolerance: None,
            drop_degenerate: false,
            drop_duplicates: false,
            orient: false,
            flip_zero_area: false,
            flip_inside_out: false,
            fill_holes: 0,
            union: UnionMode::Never,
        }
    }
}

/// What repair changed, step by step, and what is left.
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize)]
pub struct RepairReport {
    /// Vertices merged by welding.
    pub welded_vertices: usize,
    /// Degenerate triangles removed.
    pub degenerate_removed: usize,
    /// Duplicate triangles removed.
    pub duplicates_removed: usize,
    /// Triangles flipped to agree with their shell.
    pub triangles_reoriented: usize,
    /// Zero-area triangles removed by an edge flip.
    pub zero_area_flipped: usize,
    /// Edges where no consistent orientation exists (non-orientable shell).
    pub orientation_conflicts: usize,
    /// Closed shells flipped because they were inside-out.
    pub shells_flipped: usize,
    /// Holes filled, and the triangles added for them.
    pub holes_filled: usize,
    /// Triangles added by hole filling.
    pub fill_triangles: usize,
    /// Unreferenced vertices dropped.
    pub unreferenced_removed: usize,
    /// Defects left after repair ("" when the mesh is closed).
    pub remaining: String,
}

impl RepairReport {
    /// Lines describing each change, for people.
    pub fn lines(&self) -> Vec<String> {
        let mut l = Vec::new();
        let mut add = |n: usize, what: &str| {
            if n > 0 {
                l.push(format!("{n} {what}"));
            }
        };
        add(self.welded_vertices, "vertices welded");
        add(self.degenerate_removed, "degenerate triangles removed");
        add(self.duplicates_removed, "duplicate triangles removed");
        add(self.triangles_reoriented, "triangles re-oriented");
        add(
            self.zero_area_flipped,
            "zero-area triangles removed by edge flips",
        );
        add(
            self.orientation_conflicts,
            "edges with no consistent orientation",
        );
        add(self.shells_flipped, "inside-out shells flipped");
        add(self.holes_filled, "holes filled");
        add(self.unreferenced_removed, "unreferenced vertices removed");
        l
    }
}

/// Runs the enabled steps in place.
///
/// ```
/// use tessera_mesh::{demo, repair, Mesh, RepairOptions};
/// // A cube as triangle soup, inside-out: repair welds and flips it.
/// let c = demo::cube(10.0);
/// let mut soup = Mesh::default();
/// for t in &c.triangles {
///     let b = soup.positions.len() as u32;
///     for &v in t { soup.positions.push(c.positions[v as usize]); }
///     soup.triangles.push([b, b + 2, b + 1]);
/// }
/// let report = repair(&mut soup, &RepairOptions::default());
/// assert_eq!(report.shells_flipped, 1);
/// assert!(report.remaining.is_empty());
/// assert!((soup.volume() - 1000.0).abs() < 1e-9);
/// ```
pub fn repair(mesh: &mut Mesh, opts: &RepairOptions) -> RepairReport {
    let mut r = RepairReport::default();
    if opts.weld || opts.weld_tolerance.is_some() {
        r.welded_vertices = crate::weld::weld(mesh, opts.weld_tolerance);
    }
    if opts.drop_degenerate {
        r.degenerate_removed = retain_triangles(mesh, |t| !is_degenerate(t));
    }
    if opts.drop_duplicates {
        r.duplicates_removed = drop_duplicates(mesh);
    }
    if opts.orient {
        let (flipped, conflicts) = orient_shells(mesh);
        r.triangles_reoriented = flipped;
        r.orientation_conflicts = conflicts;
    }
    if opts.flip_zero_area {
        r.zero_area_flipped = flip_zero_area(mesh);
    }
    if opts.fill_holes > 0 {
        let (holes, tris) = crate::repair::fill_holes(mesh, opts.fill_holes);
        r.holes_filled = holes;
        r.fill_triangles = tris;
    }
    if opts.flip_inside_out {
        r.shells_flipped = flip_inside_out(mesh);
    }
    r.unreferenced_removed = mesh.compact();
    r.remaining = TopologyReport::of(mesh).defects();
    r
}

/// Keeps the triangles (and their tags) for which `keep` is true; returns how many went.
fn retain_triangles(mesh: &mut Mesh, mut keep: impl FnMut(&[u32; 3]) -> bool) -> usize {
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

fn drop_duplicates(mesh: &mut Mesh) -> usize {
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

/// Breadth-first orientation over edges used by exactly two triangles. Returns
/// (triangles flipped, conflicting edges).
fn orient_shells(mesh: &mut Mesh) -> (usize, usize) {
    let nt = mesh.triangles.len();
    let edges = EdgeTable::new(mesh);
    // Adjacency pairs (t0, t1, same_direction).
    let mut deg = vec![0u32; nt + 1];
    let mut pairs = Vec::new();
    edges.for_each_edge(|_, _, uses| {
        if uses.len() == 2 {
            let (a, b) = (uses[0].1 >> 3, uses[1].1 >> 3);
            if a != b {
                let same = (uses[0].1 & 1) == (uses[1].1 & 1);
                pairs.push((a, b, same));
                deg[a as usize + 1] += 1;
                deg[b as usize + 1] += 1;
            }
        }
    });
    for i in 0..nt {
        deg[i + 1] += deg[i];
    }
    let mut fill = deg.clone();
    let mut adj = vec![(0u32, false); deg[nt] as usize];
    for &(a, b, s) in &pairs {
        adj[fill[a as usize] as usize] = (b, s);
        fill[a as usize] += 1;
        adj[fill[b as usize] as usize] = (a, s);
        fill[b as usize] += 1;
    }
    let mut state = vec![u8::MAX; nt]; // 0 keep, 1 flip
    let mut conflicts = 0usize;
    let mut queue = std::collections::VecDeque::new();
    for seed in 0..nt {
        if state[seed] != u8::MAX {
            continue;
        }
        state[seed] = 0;
        queue.push_back(seed as u32);
        while let Some(t) = queue.pop_front() {
            let ft = state[t as usize];
            for &(n, same) in &adj[deg[t as usize] as usize..deg[t as usize + 1] as usize] {
                let want = ft ^ same as u8;
                match state[n as usize] {
                    u8::MAX => {
                        state[n as usize] = want;
                        queue.push_back(n);
                    }
                    s if s != want => conflicts += 1,
                    _ => {}
                }
            }
        }
    }
    let mut flipped = 0;
    for (t, s) in state.iter().enumerate() {
        if *s == 1 {
            mesh.triangles[t].swap(1, 2);
            flipped += 1;
        }
    }
    (flipped, conflicts / 2)
}

/// Removes zero-area triangles by flipping their longest edge: a flat triangle `(p, q, m)` with
/// `m` on the segment `pq` and the triangle `(q, p, d)` across `pq` become `(p, d, m)` and
/// `(d, q, m)`. The quad's boundary is kept, so closedness and orientation are too. Skipped when
/// the new edge `m–d` already exists or the neighbour is flat as well; repeated a few rounds
/// because a flip can expose another flat triangle. Returns the number of flips.
fn flip_zero_area(mesh: &mut Mesh) -> usize {
    use crate::topology::is_collinear;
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

/// Flips closed shells whose volume sign disagrees with their nesting depth.
fn flip_inside_out(mesh: &mut Mesh) -> usize {
    let edges = EdgeTable::new(mesh);
    let (labels, n) = shell_labels(mesh, &edges);
    let mut open = vec![false; n];
    edges.for_each_edge(|_, _, uses| {
        let l = labels[(uses[0].1 >> 3) as usize] as usize;
        if uses.len() != 2 || (uses[0].1 & 1) == (uses[1].1 & 1) {
            open[l] = true;
        }
    });
    let mut tris: Vec<Vec<usize>> = vec![Vec::new(); n];
    for (t, &l) in labels.iter().enumerate() {
        tris[l as usize].push(t);
    }
    let c = mesh.bbox().center();
    let vol = |ts: &[usize]| -> f64 {
        ts.iter()
            .map(|&t| {
                let [a, b, d] = mesh.corners(t);
                dot(sub(a, c), cross(sub(b, c), sub(d, c)))
            })
            .sum::<f64>()
    };
    let closed: Vec<usize> = (0..n).filter(|&s| !open[s]).collect();
    let mut flips = Vec::new();
    for &s in &closed {
        let v = vol(&tris[s]);
        let depth = if closed.len() > 1 && closed.len() <= 256 {
            let p = mesh.positions[mesh.triangles[tris[s][0]][0] as usize];
            closed
                .iter()
                .filter(|&&o| o != s && contains(mesh, &tris[o], p))
                .count()
        } else {
            0
        };
        let want_positive = depth % 2 == 0;
        if (v > 0.0) != want_positive && v != 0.0 {
            flips.push(s);
        }
    }
    for &s in &flips {
        for &t in &tris[s] {
            mesh.triangles[t].swap(1, 2);
        }
    }
    flips.len()
}

/// Is `p` inside the shell made of triangles `tris` (exact ray parity, [`crate::inside`];
/// undecidable probes count as outside)?
pub(crate) fn contains(mesh: &Mesh, tris: &[usize], p: [f64; 3]) -> bool {
    let sub: Vec<[u32; 3]> = tris.iter().map(|&t| mesh.triangles[t]).collect();
    crate::inside::contains_in(&mesh.positions, &sub, p) == Some(true)
}

/// Fills holes whose boundary loop is simple and has at most `max_edges` edges, by ear
/// clipping in the plane of the loop's Newell normal. A hole is left open when its projection
/// is not a simple polygon or a new edge would duplicate an existing one. Returns
/// (holes filled, triangles added).
pub fn fill_holes(mesh: &mut Mesh, max_edges: usize) -> (usize, usize) {
    let edges = EdgeTable::new(mesh);
    // Directed boundary half-edges a -> b as they run in their triangle.
    let mut next: FxHashMap<u32, Vec<u32>> = FxHashMap::default();
    let mut existing: rustc_hash::FxHashSet<(u32, u32)> = Default::default();
    edges.for_each_edge(|lo, hi, uses| {
        existing.insert((lo, hi));
        if uses.len() == 1 {
            let (a, b) = if uses[0].1 & 1 == 1 {
                (hi, lo)
            } else {
                (lo, hi)
            };
            next.entry(a).or_default().push(b);
        }
    });
    let mut starts: Vec<u32> = next.keys().copied().collect();
    starts.sort_unstable();
    let mut visited: rustc_hash::FxHashSet<u32> = Default::default();
    let (mut holes, mut added) = (0, 0);
    for s in starts {
        if visited.contains(&s) {
            continue;
        }
        // Walk a loop; give up on branching (pinched) boundaries.
        let mut lp = vec![s];
        let mut ok = true;
        let mut cur = s;
        loop {
            let outs = match next.get(&cur) {
                Some(o) => o,
                None => {
                    ok = false;
                    break;
                }
            };
            if outs.len() != 1 {
                ok = false;
                break;
            }
            cur = outs[0];
            if cur == s {
                break;
            }
            if lp.len() > max_edges || lp.contains(&cur) {
                ok = false;
                break;
            }
            lp.push(cur);
        }
        for &v in &lp {
            visited.insert(v);
        }
        if !ok || lp.len() < 3 || lp.len() > max_edges {
            continue;
        }
        // The fill runs opposite to the boundary: reverse the loop.
        lp.reverse();
        if let Some(tris) = ear_clip(&mesh.positions, &lp) {
            let mut new_edges = Vec::new();
            for t in &tris {
                for k in 0..3 {
                    let (a, b) = (t[k], t[(k + 1) % 3]);
                    new_edges.push((a.min(b), a.max(b)));
                }
            }
            let boundary: rustc_hash::FxHashSet<(u32, u32)> = (0..lp.len())
                .map(|i| {
                    let (a, b) = (lp[i], lp[(i + 1) % lp.len()]);
                    (a.min(b), a.max(b))
                })
                .collect();
            if new_edges
                .iter()
                .any(|e| !boundary.contains(e) && existing.contains(e))
            {
                continue;
            }
            added += tris.len();
            holes += 1;
            if let Some(tags) = &mut mesh.face_tags {
                let tag = tags.first().copied().unwrap_or(0);
                tags.extend(std::iter::repeat_n(tag, tris.len()));
            }
            mesh.triangles.extend(tris);
        }
    }
    (holes, added)
}

/// Ear clipping of a 3D loop projected on the plane of its Newell normal (CCW about it).
fn ear_clip(pos: &[[f64; 3]], lp: &[u32]) -> Option<Vec<[u32; 3]>> {
    let mut n = [0.0; 3];
    for i in 0..lp.len() {
        let a = pos[lp[i] as usize];
        let b = pos[lp[(i + 1) % lp.len()] as usize];
        n[0] += (a[1] - b[1]) * (a[2] + b[2]);
        n[1] += (a[2] - b[2]) * (a[0] + b[0]);
        n[2] += (a[0] - b[0]) * (a[1] + b[1]);
    }
    let len = dot(n, n).sqrt();
    if len == 0.0 || !len.is_finite() {
        return None;
    }
    let n = [n[0] / len, n[1] / len, n[2] / len];
    let t = if n[0].abs() < 0.9 {
        [1.0, 0.0, 0.0]
    } else {
        [0.0, 1.0, 0.0]
    };
    let u = cross(n, t);
    let v = cross(n, u);
    let p2: Vec<[f64; 2]> = lp
        .iter()
        .map(|&i| {
            let p = pos[i as usize];
            [dot(p, u), dot(p, v)]
        })
        .collect();
    let orient = |a: [f64; 2], b: [f64; 2], c: [f64; 2]| {
        robust::orient2d(
            robust::Coord { x: a[0], y: a[1] },
            robust::Coord { x: b[0], y: b[1] },
            robust::Coord { x: c[0], y: c[1] },
        )
    };
    // The Newell normal makes the loop counter-clockwise in (u, v) when u × v = n.
    let mut idx: Vec<usize> = (0..lp.len()).collect();
    let mut out = Vec::with_capacity(lp.len() - 2);
    let mut guard = 0;
    while idx.len() > 3 {
        guard += 1;
        if guard > 4 * lp.len() * lp.len() {
            return None;
        }
        let m = idx.len();
        let mut cut = None;
        for i in 0..m {
            let (a, b, c) = (idx[(i + m - 1) % m], idx[i], idx[(i + 1) % m]);
            if orient(p2[a], p2[b], p2[c]) <= 0.0 {
                continue;
            }
            let inside = idx.iter().any(|&o| {
                o != a
                    && o != b
                    && o != c
                    && orient(p2[a], p2[b], p2[o]) >= 0.0
                    && orient(p2[b], p2[c], p2[o]) >= 0.0
                    && orient(p2[c], p2[a], p2[o]) >= 0.0
            });
            if !inside {
                cut = Some(i);
                break;
            }
        }
        let i = cut?;
        let m = idx.len();
        let (a, b, c) = (idx[(i + m - 1) % m], idx[i], idx[(i + 1) % m]);
        out.push([lp[a], lp[b], lp[c]]);
        idx.remove(i);
    }
    if orient(p2[idx[0]], p2[idx[1]], p2[idx[2]]) <= 0.0 {
        return None;
    }
    out.push([lp[idx[0]], lp[idx[1]], lp[idx[2]]]);
    Some(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::demo;

    #[test]
    fn reorients_flipped_faces() {
        let mut m = demo::sphere(10.0, 16);
        for t in (0..m.triangles.len()).step_by(3) {
            m.triangles[t].swap(1, 2);
        }
        let v0 = demo::sphere(10.0, 16).volume();
        let r = repair(&mut m, &RepairOptions::default());
        assert!(r.remaining.is_empty(), "{}", r.remaining);
        assert!((m.volume() - v0).abs() < 1e-9);
    }

    #[test]
    fn nested_shells_keep_cavity_negative() {
        let mut outer = demo::sphere(10.0, 24);
        let mut inner = demo::sphere(5.0, 24);
        inner.translate([0.0, 0.0, 5.0]);
        inner.flip(); // a proper cavity
        outer.append(&inner);
        let good = outer.volume();
        // Turn both inside out: repair restores outer positive, cavity negative.
        outer.flip();
        let r = repair(&mut outer, &RepairOptions::default());
        assert_eq!(r.shells_flipped, 2);
        assert!((outer.volume() - good).abs() < 1e-9);
    }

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

    #[test]
    fn duplicates_dropped_and_double_walls_cancel() {
        let mut m = demo::cube(1.0);
        let t0 = m.triangles[0];
        m.triangles.push(t0);
        m.triangles.push([0, 1, 2]);
        m.triangles.push([0, 2, 1]);
        let r = repair(&mut m, &RepairOptions::default());
        assert_eq!(r.duplicates_removed, 3);
        assert!(r.remaining.is_empty(), "{}", r.remaining);
    }

    #[test]
    fn fills_a_planar_hole() {
        let m = demo::cube_grid(10.0, 3);
        let vol = m.volume();
        // Remove the two triangles of one face cell: a square hole with 4 edges.
        let top: Vec<usize> = (0..m.triangles.len())
            .filter(|&t| m.corners(t).iter().all(|p| p[2] == 10.0))
            .take(2)
            .collect();
        let keep: Vec<usize> = (0..m.triangles.len())
            .filter(|t| !top.contains(t))
            .collect();
        let mut open = m.submesh(&keep);
        assert!(!TopologyReport::of(&open).closed);
        let r = repair(
            &mut open,
            &RepairOptions {
                fill_holes: 8,
                ..Default::default()
            },
        );
        assert_eq!(r.holes_filled, 1);
        assert!(r.remaining.is_empty(), "{}", r.remaining);
        assert!((open.volume() - vol).abs() < 1e-9);
    }
}
