//! Hole filling: every boundary loop of the mesh is closed by new triangles running opposite
//! to it, of any size.
//!
//! Each loop (a cycle of boundary edges, walked by vertex index; a vertex with several
//! outgoing boundary edges stops the walk, which [`crate::sheets`] prevents) is filled by
//! the first method that works:
//! 1. **CDT on a projection**: the loop is projected on the plane of its Newell normal; when
//!    the projection is a simple polygon (no repeated point, no two edges crossing or
//!    touching, counter-clockwise: all decided by exact `orient2d`), it is triangulated by
//!    `tessera_triangulate`'s constrained Delaunay triangulation. With refinement on, interior
//!    points are added (`triangulate_loops_refined`) until fill edges are no longer than the
//!    loop's mean edge, so fill triangles match their neighbours' size; the new points are
//!    lifted to a harmonic height field over the projection (boundary heights fixed), so a
//!    saddle-shaped hole gets a saddle-shaped fill and the fill can never fold over itself
//!    in the projection.
//! 2. **Minimal area** (loops of at most [`MAX_DP_LOOP`] edges): the triangulation of the
//!    loop's vertices with the least total area (O(n³) dynamic programme).
//! 3. **Advancing front** (longer loops, or when the minimal-area fill crosses itself):
//!    repeatedly cut the ear with the smallest angle about the loop's normal (O(n²)).
//!
//! The fallbacks (2, 3) are **checked**: a fill that crosses itself ([`crate::fold`], exact)
//! gives way to the next fallback; when both cross, the first is kept and counted
//! ([`HoleFill::crossing_fills`]): the mesh is closed and the self-union resolves the
//! crossing. With refinement on they are **refined** too, without moving their surface:
//! interior edges longer than the loop's mean edge are split at their midpoints (longest
//! first), so fill triangles match their neighbours' size as the CDT fills do; at most twice
//! as many points as triangles of that size would cover the fill (a slit, a fill of no area,
//! gets none). A crossing fill is not refined.
//!
//! A fill is only accepted when none of its new edges between loop vertices already exists
//! in the mesh (that would make an edge non-manifold; methods 2 and 3 avoid such chords) and
//! none of its triangles repeats a mesh triangle (a sheet closed onto itself would be a
//! zero-thickness shell). A loose triangle (all three edges on the boundary) is removed
//! instead and counted: triangle soup comes out empty and is refused, not closed into
//! zero-volume shells.
//! Guarantee: accepted fills make every loop edge used twice in opposite directions and add
//! no other boundary edge; methods 2 and 3 add vertices only inside the fill's own triangles
//! (refinement), and a fill reported as not crossing itself does not. A loop no method can
//! fill is left open and counted. Fills may intersect other parts of the mesh: detecting and resolving
//! self-intersections is the self-union's job, not this module's.
//! Complexity: per loop of n edges, O(n²) for the simplicity test plus the triangulation
//! (O(n log n) CDT and O(m log m) refinement with m new points, or O(n³) / O(n²)).

use rustc_hash::{FxHashMap, FxHashSet};
use tessera_mesh::topology::EdgeTable;
use tessera_mesh::vec3::{cross, dot, sub};
use tessera_mesh::Mesh;

/// Loops up to this many edges may be filled by the minimal-area programme.
pub const MAX_DP_LOOP: usize = 200;

/// What [`fill_holes`] did.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize)]
pub struct HoleFill {
    /// Loops closed.
    pub filled: usize,
    /// Of those, by the CDT of a simple projection.
    pub by_cdt: usize,
    /// By the minimal-area triangulation.
    pub by_min_area: usize,
    /// By the advancing front.
    pub by_front: usize,
    /// Triangles added.
    pub triangles: usize,
    /// Vertices added by refinement.
    pub vertices: usize,
    /// Loops left open (too long for the limit, or no method could fill them).
    pub left_open: usize,
    /// Edges of the longest loop filled.
    pub longest_loop: usize,
    /// Loose triangles (every edge a boundary edge) removed: closing one would only glue a
    /// copy onto it, a zero-thickness shell.
    pub loose_removed: usize,
    /// Fallback fills (minimal area or advancing front) that cross themselves whichever
    /// fallback is used ([`crate::fold`]): the mesh is closed, and the self-union
    /// (tessera-union) resolves the crossing.
    pub crossing_fills: usize,
}

/// Fills the boundary loops of at most `max_edges` edges (`None`: every loop); `refine`
/// adds interior points to CDT fills so their triangles match the loop's edge lengths.
///
/// ```
/// use tessera_mesh::{demo, topology::TopologyReport};
/// let mut m = demo::cube(10.0);
/// m.triangles.truncate(10); // two triangles (one face) gone: a hole of 4 edges
/// let f = tessera_repair::holes::fill_holes(&mut m, None, true);
/// assert_eq!(f.filled, 1);
/// assert!(TopologyReport::of(&m).closed);
/// assert!((m.volume() - 1000.0).abs() < 1e-9);
/// ```
pub fn fill_holes(mesh: &mut Mesh, max_edges: Option<usize>, refine: bool) -> HoleFill {
    let mut out = HoleFill::default();
    let edges = EdgeTable::new(mesh);
    let mut next: FxHashMap<u32, Vec<(u32, u32)>> = FxHashMap::default();
    let mut existing: FxHashSet<(u32, u32)> = Default::default();
    edges.for_each_edge(|lo, hi, uses| {
        existing.insert((lo, hi));
        if uses.len() == 1 {
            let e = uses[0].1;
            let (a, b) = if e & 1 == 1 { (hi, lo) } else { (lo, hi) };
            next.entry(a).or_default().push((b, e >> 3));
        }
    });
    // Triangles as sorted triples: a fill may not repeat one (closing a loose sheet onto
    // itself would make a zero-thickness shell, not a solid).
    let faces: FxHashSet<[u32; 3]> = mesh
        .triangles
        .iter()
        .map(|t| {
            let mut k = *t;
            k.sort_unstable();
            k
        })
        .collect();
    let mut starts: Vec<u32> = next.keys().copied().collect();
    starts.sort_unstable();
    let mut visited: FxHashSet<u32> = Default::default();
    let mut loose = Vec::new();
    for s in starts {
        if visited.contains(&s) {
            continue;
        }
        let mut lp = vec![s];
        let mut ok = true;
        let mut cur = s;
        let mut tag_tri = None;
        loop {
            let outs = match next.get(&cur) {
                Some(o) if o.len() == 1 => o,
                _ => {
                    ok = false;
                    break;
                }
            };
            tag_tri.get_or_insert(outs[0].1);
            cur = outs[0].0;
            if cur == s {
                break;
            }
            if visited.contains(&cur) || lp.contains(&cur) {
                ok = false;
                break;
            }
            lp.push(cur);
        }
        visited.extend(lp.iter().copied());
        if !ok || lp.len() < 3 || max_edges.is_some_and(|m| lp.len() > m) {
            out.left_open += 1;
            continue;
        }
        // The fill runs opposite to the boundary.
        lp.reverse();
        let repeats = |tris: &[[u32; 3]]| {
            tris.iter().any(|t| {
                let mut k = *t;
                k.sort_unstable();
                faces.contains(&k)
            })
        };
        let filled = fill_loop(&mesh.positions, &lp, &existing, refine);
        let Some(((tris, new_points), method, crossing)) = filled else {
            out.left_open += 1;
            continue;
        };
        if repeats(&tris) {
            match tag_tri {
                // a loose triangle: its own boundary is the loop
                Some(t) if lp.len() == 3 => loose.push(t as usize),
                _ => out.left_open += 1,
            }
            continue;
        }
        let base = mesh.positions.len() as u32;
        mesh.positions.extend_from_slice(&new_points);
        let tris: Vec<[u32; 3]> = tris
            .into_iter()
            .map(|t| t.map(|i| if i < FRESH { i } else { base + (i - FRESH) }))
            .collect();
        for t in &tris {
            for k in 0..3 {
                let (a, b) = (t[k], t[(k + 1) % 3]);
                existing.insert((a.min(b), a.max(b)));
            }
        }
        match method {
            Method::Cdt => out.by_cdt += 1,
            Method::MinArea => out.by_min_area += 1,
            Method::Front => out.by_front += 1,
        }
        out.filled += 1;
        out.crossing_fills += usize::from(crossing);
        out.longest_loop = out.longest_loop.max(lp.len());
        out.triangles += tris.len();
        out.vertices += new_points.len();
        if let Some(tags) = &mut mesh.face_tags {
            let tag = tag_tri
                .and_then(|t| tags.get(t as usize).copied())
                .unwrap_or(0);
            tags.extend(std::iter::repeat(tag).take(tris.len()));
        }
        mesh.triangles.extend(tris);
    }
    if !loose.is_empty() {
        loose.sort_unstable();
        loose.dedup();
        out.loose_removed = loose.len();
        let mut drop = vec![false; mesh.triangles.len()];
        for &t in &loose {
            drop[t] = true;
        }
        let mut i = 0;
        mesh.triangles.retain(|_| {
            i += 1;
            !drop[i - 1]
        });
        if let Some(tags) = &mut mesh.face_tags {
            let mut i = 0;
            tags.retain(|_| {
                i += 1;
                !drop[i - 1]
            });
        }
    }
    out
}

/// New vertices of a fill are numbered from here until they are appended to the mesh.
const FRESH: u32 = 1 << 31;

/// A fill: triangles (loop vertices as mesh indices, new points as `FRESH + i`) and the
/// new points.
type Fill = (Vec<[u32; 3]>, Vec<[f64; 3]>);

#[derive(Clone, Copy)]
enum Method {
    Cdt,
    MinArea,
    Front,
}

/// Triangles (loop vertices as mesh indices, new points as `FRESH + i`), the new points, the
/// method used and whether the fill crosses itself; `None` when no method gives an
/// admissible fill.
fn fill_loop(
    pos: &[[f64; 3]],
    lp: &[u32],
    existing: &FxHashSet<(u32, u32)>,
    refine: bool,
) -> Option<(Fill, Method, bool)> {
    let admissible = |tris: &[[u32; 3]]| {
        let n = lp.len();
        let on_loop: FxHashSet<(u32, u32)> = (0..n)
            .map(|i| {
                let (a, b) = (lp[i], lp[(i + 1) % n]);
                (a.min(b), a.max(b))
            })
            .collect();
        let mut seen: FxHashSet<(u32, u32)> = Default::default();
        tris.iter().all(|t| {
            (0..3).all(|k| {
                let (a, b) = (t[k], t[(k + 1) % 3]);
                let e = (a.min(b), a.max(b));
                // an interior fill edge is used twice by the fill itself
                on_loop.contains(&e) || !existing.contains(&e) || seen.contains(&e) || {
                    seen.insert(e);
                    false
                }
            })
        })
    };
    if lp.len() == 3 {
        let t = vec![[lp[0], lp[1], lp[2]]];
        return Some(((t, Vec::new()), Method::MinArea, false));
    }
    if let Some((tris, pts)) = cdt_fill(pos, lp, refine) {
        if admissible(&tris) {
            // a triangulation of a simple projection lifted to a height field: never folds
            return Some(((tris, pts), Method::Cdt, false));
        }
    }
    // the fallbacks: the first that does not cross itself, else the first (closed; the
    // self-union resolves the crossing)
    let mut first: Option<(Vec<[u32; 3]>, Method, bool)> = None;
    for method in [Method::MinArea, Method::Front] {
        let tris = match method {
            Method::MinArea if lp.len() <= MAX_DP_LOOP => min_area_fill(pos, lp, existing),
            Method::Front => front_fill(pos, lp, existing),
            _ => None,
        };
        let Some(tris) = tris else {
            continue;
        };
        let crossing = crate::fold::crosses_itself(pos, &tris);
        if first.is_none() || !crossing {
            first = Some((tris, method, crossing));
        }
        if !crossing {
            break;
        }
    }
    let (tris, method, crossing) = first?;
    // a crossing fill is left as it is for the self-union (refining it would only multiply
    // the triangles the union has to split)
    let fill = if refine && !crossing {
        // as many points as triangles of the target size cover the fill (twice that), never
        // more than a CDT fill may add: a slit-shaped loop (its fill of no area) gets none
        let target = mean_edge(pos, lp);
        let area: f64 = tris
            .iter()
            .map(|t| tri_area(pos[t[0] as usize], pos[t[1] as usize], pos[t[2] as usize]))
            .sum();
        let per_point = 0.25 * 3f64.sqrt() * target * target;
        let budget = if per_point > 0.0 {
            (2.0 * area / per_point)
                .ceil()
                .min((50 * lp.len() + 1000) as f64) as usize
        } else {
            0
        };
        refine_fill(pos, tris, target, budget)
    } else {
        (tris, Vec::new())
    };
    Some((fill, method, crossing))
}

/// The mean length of the loop's edges.
fn mean_edge(pos: &[[f64; 3]], lp: &[u32]) -> f64 {
    (0..lp.len())
        .map(|i| {
            let d = sub(pos[lp[i] as usize], pos[lp[(i + 1) % lp.len()] as usize]);
            dot(d, d).sqrt()
        })
        .sum::<f64>()
        / lp.len() as f64
}

/// Refines a fallback fill to its neighbours' size without moving its surface: every interior
/// edge (one used by two fill triangles) longer than `target` is split at its midpoint, with
/// the two triangles on it, longest first, until none is left or `max_points` points were
/// added. The loop's edges are never split (the mesh shares them), and the fill's shape is
/// unchanged, so a fill that does not cross itself still does not. New points are numbered
/// from `FRESH`. O(m log m) per pass for m fill edges; each pass at least halves the longest.
fn refine_fill(pos: &[[f64; 3]], mut tris: Vec<[u32; 3]>, target: f64, max_points: usize) -> Fill {
    let mut points: Vec<[f64; 3]> = Vec::new();
    if !(target > 0.0 && target.is_finite()) {
        return (tris, points);
    }
    let at = |i: u32, points: &[[f64; 3]]| {
        if i >= FRESH {
            points[(i - FRESH) as usize]
        } else {
            pos[i as usize]
        }
    };
    loop {
        let mut by_edge: FxHashMap<(u32, u32), Vec<usize>> = FxHashMap::default();
        for (t, tri) in tris.iter().enumerate() {
            for k in 0..3 {
                let (a, b) = (tri[k], tri[(k + 1) % 3]);
                by_edge.entry((a.min(b), a.max(b))).or_default().push(t);
            }
        }
        let mut long: Vec<(f64, (u32, u32))> = by_edge
            .iter()
            .filter(|(_, ts)| ts.len() == 2)
            .map(|(&(a, b), _)| {
                let d = sub(at(a, &points), at(b, &points));
                (dot(d, d).sqrt(), (a, b))
            })
            .filter(|&(l, _)| l > target)
            .collect();
        if long.is_empty() || points.len() >= max_points {
            break;
        }
        long.sort_by(|x, y| y.0.total_cmp(&x.0).then(x.1.cmp(&y.1)));
        let mut touched = vec![false; tris.len()];
        for (_, (a, b)) in long {
            if points.len() >= max_points {
                break;
            }
            let ts = &by_edge[&(a, b)];
            let (t0, t1) = (ts[0], ts[1]);
            if touched[t0] || touched[t1] {
                continue;
            }
            let (pa, pb) = (at(a, &points), at(b, &points));
            let m = FRESH + points.len() as u32;
            points.push([
                0.5 * (pa[0] + pb[0]),
                0.5 * (pa[1] + pb[1]),
                0.5 * (pa[2] + pb[2]),
            ]);
            for t in [t0, t1] {
                touched[t] = true;
                let tri = tris[t];
                // rotate so the edge runs tri[0] -> tri[1]
                let k = (0..3)
                    .find(|&k| {
                        let (x, y) = (tri[k], tri[(k + 1) % 3]);
                        (x, y) == (a, b) || (x, y) == (b, a)
                    })
                    .unwrap_or(0);
                let (x, y, z) = (tri[k], tri[(k + 1) % 3], tri[(k + 2) % 3]);
                tris[t] = [x, m, z];
                tris.push([m, y, z]);
                touched.push(true);
            }
        }
    }
    (tris, points)
}

/// The Newell normal of a loop (its length is twice the projected area).
fn newell(pos: &[[f64; 3]], lp: &[u32]) -> [f64; 3] {
    let mut n = [0.0; 3];
    for i in 0..lp.len() {
        let a = pos[lp[i] as usize];
        let b = pos[lp[(i + 1) % lp.len()] as usize];
        n[0] += (a[1] - b[1]) * (a[2] + b[2]);
        n[1] += (a[2] - b[2]) * (a[0] + b[0]);
        n[2] += (a[0] - b[0]) * (a[1] + b[1]);
    }
    n
}

/// An orthonormal frame (u, v, n) with u × v = n, or `None` for a zero normal.
fn frame(n: [f64; 3]) -> Option<([f64; 3], [f64; 3], [f64; 3])> {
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
    let u = cross(t, n);
    let ul = dot(u, u).sqrt();
    let u = [u[0] / ul, u[1] / ul, u[2] / ul];
    let v = cross(n, u);
    Some((u, v, n))
}

/// The exact orientation as -1, 0 or 1 (products of two are sign tests that never underflow).
fn orient2d(a: [f64; 2], b: [f64; 2], c: [f64; 2]) -> f64 {
    f64::from(tessera_predicates::orient2d(a, b, c).as_i8())
}

/// Is the closed polygon simple and counter-clockwise (exact predicates)?
fn simple_ccw(p: &[[f64; 2]]) -> bool {
    let n = p.len();
    let mut area = 0.0;
    for i in 0..n {
        let (a, b) = (p[i], p[(i + 1) % n]);
        area += a[0] * b[1] - a[1] * b[0];
    }
    if area <= 0.0 {
        return false;
    }
    let mut sorted: Vec<[u64; 2]> = p
        .iter()
        .map(|q| [(q[0] + 0.0).to_bits(), (q[1] + 0.0).to_bits()])
        .collect();
    sorted.sort_unstable();
    if sorted.windows(2).any(|w| w[0] == w[1]) {
        return false;
    }
    let bb = |i: usize| {
        let (a, b) = (p[i], p[(i + 1) % n]);
        [
            a[0].min(b[0]),
            a[1].min(b[1]),
            a[0].max(b[0]),
            a[1].max(b[1]),
        ]
    };
    let boxes: Vec<[f64; 4]> = (0..n).map(bb).collect();
    for i in 0..n {
        let (a, b) = (p[i], p[(i + 1) % n]);
        for j in i + 1..n {
            let (bi, bj) = (boxes[i], boxes[j]);
            if bi[2] < bj[0] || bj[2] < bi[0] || bi[3] < bj[1] || bj[3] < bi[1] {
                continue;
            }
            let (c, d) = (p[j], p[(j + 1) % n]);
            let adjacent = j == i + 1 || (i == 0 && j == n - 1);
            let (o1, o2) = (orient2d(a, b, c), orient2d(a, b, d));
            let (o3, o4) = (orient2d(c, d, a), orient2d(c, d, b));
            if adjacent {
                // sharing one endpoint: they must not overlap (collinear and folding back)
                let (shared, other_i, other_j) = if j == i + 1 { (b, a, d) } else { (a, b, c) };
                let o = orient2d(other_i, shared, other_j);
                if o == 0.0 {
                    let back = dot2(sub2(other_i, shared), sub2(other_j, shared)) > 0.0;
                    if back {
                        return false;
                    }
                }
                continue;
            }
            if o1 * o2 < 0.0 && o3 * o4 < 0.0 {
                return false;
            }
            let on = |o: f64, p0: [f64; 2], q0: [f64; 2], r: [f64; 2]| {
                o == 0.0
                    && r[0] >= p0[0].min(q0[0])
                    && r[0] <= p0[0].max(q0[0])
                    && r[1] >= p0[1].min(q0[1])
                    && r[1] <= p0[1].max(q0[1])
            };
            if on(o1, a, b, c) || on(o2, a, b, d) || on(o3, c, d, a) || on(o4, c, d, b) {
                return false;
            }
        }
    }
    true
}

fn sub2(a: [f64; 2], b: [f64; 2]) -> [f64; 2] {
    [a[0] - b[0], a[1] - b[1]]
}
fn dot2(a: [f64; 2], b: [f64; 2]) -> f64 {
    a[0] * b[0] + a[1] * b[1]
}

/// Method 1: the CDT of the loop's projection (refined, with harmonic heights).
fn cdt_fill(pos: &[[f64; 3]], lp: &[u32], refine: bool) -> Option<Fill> {
    let (u, v, n) = frame(newell(pos, lp))?;
    let p2: Vec<[f64; 2]> = lp
        .iter()
        .map(|&i| {
            let p = pos[i as usize];
            [dot(p, u), dot(p, v)]
        })
        .collect();
    if !simple_ccw(&p2) {
        return None;
    }
    let heights: Vec<f64> = lp.iter().map(|&i| dot(pos[i as usize], n)).collect();
    let idx: Vec<u32> = (0..lp.len() as u32).collect();
    let mean_edge = (0..lp.len())
        .map(|i| {
            let d = sub(pos[lp[i] as usize], pos[lp[(i + 1) % lp.len()] as usize]);
            dot(d, d).sqrt()
        })
        .sum::<f64>()
        / lp.len() as f64;
    let (all, tris) = if refine && mean_edge > 0.0 && mean_edge.is_finite() {
        let opts = tessera_triangulate::refine::RefineOptions {
            max_edge: Some(mean_edge),
            min_angle_deg: Some(20.0),
            max_points: 50 * lp.len() + 1000,
            steiner: Vec::new(),
        };
        tessera_triangulate::refine::triangulate_loops_refined(&p2, &[idx], &opts).ok()?
    } else {
        (
            p2.clone(),
            tessera_triangulate::triangulate_loops(&p2, &[idx]).ok()?,
        )
    };
    let nb = lp.len();
    let extra = all.len() - nb;
    // Harmonic heights for the new points: Gauss–Seidel on the fill's edge graph, started
    // from an inverse-distance blend of the boundary heights.
    let mut h: Vec<f64> = heights.clone();
    h.extend(all[nb..].iter().map(|q| {
        let (mut w, mut s) = (0.0, 0.0);
        for (b, &hb) in p2.iter().zip(&heights) {
            let d = dot2(sub2(*q, *b), sub2(*q, *b)).max(1e-300);
            w += 1.0 / d;
            s += hb / d;
        }
        s / w
    }));
    if extra > 0 {
        let mut adj: Vec<Vec<u32>> = vec![Vec::new(); all.len()];
        for t in &tris {
            for k in 0..3 {
                let (a, b) = (t[k], t[(k + 1) % 3]);
                if a as usize >= nb {
                    adj[a as usize].push(b);
                }
                if b as usize >= nb {
                    adj[b as usize].push(a);
                }
            }
        }
        for _ in 0..200 {
            let mut change = 0.0f64;
            for i in nb..all.len() {
                if adj[i].is_empty() {
                    continue;
                }
                let m = adj[i].iter().map(|&j| h[j as usize]).sum::<f64>() / adj[i].len() as f64;
                change = change.max((m - h[i]).abs());
                h[i] = m;
            }
            if change <= 1e-12 * mean_edge {
                break;
            }
        }
    }
    let used: FxHashSet<u32> = tris.iter().flatten().copied().collect();
    let mut fresh = vec![u32::MAX; all.len()];
    let mut points = Vec::new();
    for i in nb..all.len() {
        if used.contains(&(i as u32)) {
            fresh[i] = FRESH + points.len() as u32;
            let (x, y) = (all[i][0], all[i][1]);
            points.push([
                x * u[0] + y * v[0] + h[i] * n[0],
                x * u[1] + y * v[1] + h[i] * n[1],
                x * u[2] + y * v[2] + h[i] * n[2],
            ]);
        }
    }
    let tris = tris
        .iter()
        .map(|t| {
            t.map(|i| {
                if (i as usize) < nb {
                    lp[i as usize]
                } else {
                    fresh[i as usize]
                }
            })
        })
        .collect();
    Some((tris, points))
}

fn tri_area(a: [f64; 3], b: [f64; 3], c: [f64; 3]) -> f64 {
    let n = cross(sub(b, a), sub(c, a));
    0.5 * dot(n, n).sqrt()
}

/// Method 2: least total area over all triangulations of the loop's vertices whose chords
/// are not mesh edges.
fn min_area_fill(
    pos: &[[f64; 3]],
    lp: &[u32],
    existing: &FxHashSet<(u32, u32)>,
) -> Option<Vec<[u32; 3]>> {
    let n = lp.len();
    let p = |i: usize| pos[lp[i] as usize];
    let chord_ok = |i: usize, j: usize| {
        j == i + 1 || (i == 0 && j == n - 1) || {
            let (a, b) = (lp[i], lp[j]);
            !existing.contains(&(a.min(b), a.max(b)))
        }
    };
    let mut w = vec![f64::INFINITY; n * n];
    let mut best = vec![u32::MAX; n * n];
    for i in 0..n - 1 {
        w[i * n + i + 1] = 0.0;
    }
    for len in 2..n {
        for i in 0..n - len {
            let j = i + len;
            if !chord_ok(i, j) {
                continue;
            }
            for k in i + 1..j {
                let c = w[i * n + k] + w[k * n + j];
                if !c.is_finite() {
                    continue;
                }
                let c = c + tri_area(p(i), p(k), p(j));
                if c < w[i * n + j] {
                    w[i * n + j] = c;
                    best[i * n + j] = k as u32;
                }
            }
        }
    }
    if !w[n - 1].is_finite() {
        return None;
    }
    let mut out = Vec::with_capacity(n - 2);
    let mut stack = vec![(0usize, n - 1)];
    while let Some((i, j)) = stack.pop() {
        if j <= i + 1 {
            continue;
        }
        let k = best[i * n + j] as usize;
        out.push([lp[i], lp[k], lp[j]]);
        stack.push((i, k));
        stack.push((k, j));
    }
    Some(out)
}

/// Method 3: advancing front, the ear with the smallest turning angle about the loop's
/// normal first; ears whose chord is a mesh edge are skipped.
fn front_fill(
    pos: &[[f64; 3]],
    lp: &[u32],
    existing: &FxHashSet<(u32, u32)>,
) -> Option<Vec<[u32; 3]>> {
    let nrm = newell(pos, lp);
    let mut ring: Vec<u32> = lp.to_vec();
    let mut out = Vec::with_capacity(lp.len() - 2);
    let mut made: FxHashSet<(u32, u32)> = Default::default();
    while ring.len() > 3 {
        let m = ring.len();
        let angle = |i: usize| {
            let (a, b, c) = (
                pos[ring[(i + m - 1) % m] as usize],
                pos[ring[i] as usize],
                pos[ring[(i + 1) % m] as usize],
            );
            let (e0, e1) = (sub(b, a), sub(c, b));
            // interior angle: pi minus the turn; the turn is positive (convex) about nrm
            let turn = dot(cross(e0, e1), nrm).atan2(dot(e0, e1) * dot(nrm, nrm).sqrt());
            std::f64::consts::PI - turn
        };
        let mut order: Vec<(f64, usize)> = (0..m).map(|i| (angle(i), i)).collect();
        order.sort_by(|x, y| x.0.total_cmp(&y.0));
        let pick = order.iter().map(|o| o.1).find(|&i| {
            let (a, c) = (ring[(i + m - 1) % m], ring[(i + 1) % m]);
            let e = (a.min(c), a.max(c));
            !existing.contains(&e) && !made.contains(&e)
        })?;
        let (a, b, c) = (ring[(pick + m - 1) % m], ring[pick], ring[(pick + 1) % m]);
        made.insert((a.min(c), a.max(c)));
        out.push([a, b, c]);
        ring.remove(pick);
    }
    // the last triangle's edges are chords made earlier or loop edges
    out.push([ring[0], ring[1], ring[2]]);
    Some(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use tessera_mesh::{demo, topology::TopologyReport};

    fn without(m: &Mesh, drop: impl Fn(usize, [[f64; 3]; 3]) -> bool) -> Mesh {
        let keep: Vec<usize> = (0..m.triangles.len())
            .filter(|&t| !drop(t, m.corners(t)))
            .collect();
        m.submesh(&keep)
    }

    #[test]
    fn a_sphere_with_a_hole_of_hundreds_of_edges_is_closed_again() {
        let s = demo::sphere(10.0, 512);
        // (the sphere spans z = 0..20) everything above z = 19 goes: a cap of 512 edges
        let mut m = without(&s, |_, c| c.iter().all(|p| p[2] > 19.0));
        let r = TopologyReport::of(&m);
        assert!(r.boundary_edges >= 500, "{}", r.boundary_edges);
        let f = fill_holes(&mut m, None, true);
        assert_eq!((f.filled, f.left_open), (1, 0));
        assert!(f.vertices > 0, "refinement adds points");
        let r = TopologyReport::of(&m);
        assert!(r.closed, "{}", r.defects());
        let (v, v0) = (m.volume(), s.volume());
        assert!(v > 0.97 * v0 && v < v0, "{v} vs {v0}, {f:?}");
    }

    #[test]
    fn a_saddle_hole_is_filled_by_a_saddle() {
        // a closed height-field box whose top is the saddle z = 5 + (x² − y²)/20 over
        // [−5, 5]², with its top removed
        let n = 10usize;
        let f = |x: f64, y: f64| 10.0 + (x * x - y * y) / 10.0;
        let mut pos = Vec::new();
        let ring: Vec<[f64; 2]> = (0..4 * n)
            .map(|i| {
                let t = (i % n) as f64 / n as f64 * 10.0 - 5.0;
                match i / n {
                    0 => [t, -5.0],
                    1 => [5.0, t],
                    2 => [-t, 5.0],
                    _ => [-5.0, -t],
                }
            })
            .collect();
        for q in &ring {
            pos.push([q[0], q[1], 0.0]);
        }
        for q in &ring {
            pos.push([q[0], q[1], f(q[0], q[1])]);
        }
        let r = ring.len() as u32;
        let mut tris = Vec::new();
        for i in 0..r {
            let j = (i + 1) % r;
            tris.push([i, j, r + j]);
            tris.push([i, r + j, r + i]);
        }
        // bottom: fan around a centre point
        pos.push([0.0, 0.0, 0.0]);
        let c = pos.len() as u32 - 1;
        for i in 0..r {
            tris.push([c, (i + 1) % r, i]);
        }
        let mut m = Mesh::new(pos, tris);
        let fl = fill_holes(&mut m, None, true);
        assert_eq!(fl.filled, 1);
        let rep = TopologyReport::of(&m);
        assert!(rep.closed && rep.volume > 0.0, "{}", rep.defects());
        // the fill follows the saddle: its new points lie close to the surface
        let worst = m.positions[(2 * r + 1) as usize..]
            .iter()
            .map(|p| (p[2] - f(p[0], p[1])).abs())
            .fold(0.0, f64::max);
        assert!(worst < 0.5, "fill strays {worst} from the saddle");
    }

    #[test]
    fn a_non_simple_projection_falls_back_to_minimal_area() {
        // a zig-zag crown loop whose Newell projection folds: vertices alternate heights on a
        // circle, and the loop winds twice
        let k = 7usize;
        let lp: Vec<u32> = (0..k as u32).collect();
        let pos: Vec<[f64; 3]> = (0..k)
            .map(|i| {
                let a = 2.0 * std::f64::consts::TAU * i as f64 / k as f64;
                [a.cos(), a.sin(), (i % 2) as f64]
            })
            .collect();
        assert!(cdt_fill(&pos, &lp, false).is_none());
        let t = min_area_fill(&pos, &lp, &Default::default()).unwrap();
        assert_eq!(t.len(), k - 2);
        let f = front_fill(&pos, &lp, &Default::default()).unwrap();
        assert_eq!(f.len(), k - 2);
    }

    /// A knotted loop (a trefoil) bounds no embedded disk: every fill crosses itself, so the
    /// fallback is kept, flagged for the self-union and not refined, and the check agrees
    /// with the flag. An
    /// unknotted loop with the same kind of fallback (no simple projection) does not cross.
    #[test]
    fn a_knotted_loop_gives_a_crossing_fill_and_says_so() {
        let k = 36usize;
        let knot: Vec<[f64; 3]> = (0..k)
            .map(|i| {
                let t = std::f64::consts::TAU * i as f64 / k as f64;
                [
                    t.sin() + 2.0 * (2.0 * t).sin(),
                    t.cos() - 2.0 * (2.0 * t).cos(),
                    -(3.0 * t).sin(),
                ]
            })
            .collect();
        let lp: Vec<u32> = (0..k as u32).collect();
        let ((tris, pts), method, crossing) =
            fill_loop(&knot, &lp, &Default::default(), false).unwrap();
        assert!(!matches!(method, Method::Cdt));
        assert!(pts.is_empty());
        assert!(crossing);
        assert!(crate::fold::crosses_itself(&knot, &tris));
        // a crossing fill is not refined (the self-union splits it): the same fill
        let ((refined, pts), _, crossing) =
            fill_loop(&knot, &lp, &Default::default(), true).unwrap();
        assert!(crossing && pts.is_empty() && refined == tris);
        // the crown of the test above: a fallback, not crossing
        let c = 7usize;
        let crown: Vec<[f64; 3]> = (0..c)
            .map(|i| {
                let a = 2.0 * std::f64::consts::TAU * i as f64 / c as f64;
                [a.cos(), a.sin(), (i % 2) as f64]
            })
            .collect();
        let lp: Vec<u32> = (0..c as u32).collect();
        let ((tris, _), _, crossing) = fill_loop(&crown, &lp, &Default::default(), false).unwrap();
        assert_eq!(crossing, crate::fold::crosses_itself(&crown, &tris));
    }

    #[test]
    fn fills_never_duplicate_a_mesh_edge() {
        // a square loop whose diagonal 0–2 is already an edge elsewhere
        let pos = vec![
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [1.0, 1.0, 0.0],
            [0.0, 1.0, 0.0],
        ];
        let existing: FxHashSet<(u32, u32)> = [(0, 2)].into_iter().collect();
        let t = min_area_fill(&pos, &[0, 1, 2, 3], &existing).unwrap();
        assert!(t.iter().all(|t| !(t.contains(&0) && t.contains(&2))));
    }
}
