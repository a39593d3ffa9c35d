//! Touching sheets moved apart, so that a solid is a 2-manifold **as written** (`f32`
//! positions welded by position, what [`crate::WrittenCheck`] reads).
//!
//! A closed solid can touch itself: two wedges of one solid meeting along an edge (the
//! self-union's `touching_edges`, 3DBenchy's hull and deck), two parts meeting at a vertex,
//! or two distinct `f64` vertices a hair apart that round to one `f32` point. In memory the
//! sheets may already be separate (repair's sheet copies share positions but not indices),
//! but an STL / 3MF file keeps only positions and a slicer welds them: the edge is on four
//! triangles again, the vertex pinched. A topological split alone is undone by that weld, so
//! [`separate_touching`] gives every copy **its own position, a few `f32` steps into its own
//! side of the solid**:
//!
//! 1. The mesh is split into 2-manifold sheets by its own indices ([`crate::sheets`]: an
//!    edge on four triangles paired by solid wedges, a vertex with several fans given one
//!    copy per fan; nothing moves yet).
//! 2. The vertices are grouped by their `f32` point. A group whose members fall into several
//!    *clusters* (members joined by an edge of the mesh are one cluster: that edge is shorter
//!    than the file's precision and collapses as it would anyway) is a touching point; each
//!    cluster of it will move.
//! 3. Every cluster gets a direction: minus its triangles' area-weighted normal, into the
//!    solid it bounds (a wedge moves towards the inside of its wedge, away from the other
//!    sheet, which moves into its own).
//! 4. To keep the moved area small, every edge from a moving vertex to a vertex that stays
//!    is split at distance `r` from the moving end (at most a quarter of the edge): the
//!    triangles there become a small corner triangle (or a thin strip along a touching edge,
//!    whose both ends move) and the rest of the triangle, which keeps its place. Then each
//!    cluster moves by `δ = k · u` along its direction (`u` the `f32` step at the mesh's
//!    largest coordinate, `k` = 2, 4, … [`MAX_SHIFT_STEPS`]; `r = 32 δ`, so the new corner
//!    triangles tilt by at most 1/32). A vertex that stays but shares a written edge with
//!    two moving copies (copies a hair apart, both joined to it: the sheets touch along that
//!    edge as written) joins the refinement as an *anchor* with no shift, so that edge is not
//!    split (its two copies' points would coincide again) but tilts as a whole.
//! 5. The result is accepted when it is a 2-manifold as written and no triangle touched by
//!    the move crosses any other triangle (exact predicates, [`crate::crossing`]); otherwise
//!    the next `k` is tried from the input again.
//!
//! Guarantee: on success the returned mesh is closed and a 2-manifold as written, its
//! triangles are the input's (split as described, each with its source triangle), and only
//! vertices at touching points moved, each by at most `MAX_SHIFT_STEPS · u` into its own side;
//! the volume changes by about `δ · r · ℓ` per touching edge of length `ℓ` (`Separation::
//! volume_moved` says exactly how much), never by more than [`MAX_VOLUME_MOVED`] of the
//! mesh's volume (a separation that would is refused, `VolumeMoved`). A
//! mesh that already is a 2-manifold as written is returned unchanged. Otherwise a typed
//! [`MeshError::Touching`] names what stops it (not closed by its own indices, a flat
//! surface with no side to move into, a move that would cross another sheet, or sheets
//! still joined after the largest shift: edges there shorter than the file's precision).
//!
//! Complexity: O(n) expected per attempt for n triangles (a weld, the refinement, one
//! written check), plus O(n log t) for the crossing test of the t touched triangles (sorted
//! boxes); at most [`MAX_SHIFT_STEPS`].trailing_zeros() attempts.

use crate::crossing::triangles_cross;
use crate::topology::{is_degenerate, EdgeTable, UnionFind, WrittenCheck};
use crate::vec3::{add, cross, norm, normalize, scale, sub};
use crate::weld::weld_map_exact;
use crate::{Mesh, MeshError};
use rustc_hash::FxHashMap;

/// The largest shift, in `f32` steps of the mesh's largest coordinate (the shifts tried are
/// 2, 4, … up to this).
pub const MAX_SHIFT_STEPS: u32 = 128;

/// The largest volume change a separation may make, relative to the mesh's volume.
pub const MAX_VOLUME_MOVED: f64 = 1e-10;

/// How far the refinement points are from a moving vertex, in shifts (tried in turn: the
/// corner triangles tilt by one over this, which must stay below the angle of a thin crack
/// between the touching sheets).
const REACH: [f64; 3] = [32.0, 1024.0, 32768.0];

pub use crate::TouchingKind;

/// What [`separate_touching`] did.
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize)]
pub struct Separation {
    /// Written points where sheets touched (vertex groups moved apart).
    pub points: usize,
    /// Vertices moved (each copy at a touching point, and the vertices of a short edge
    /// moving with it).
    pub vertices_moved: usize,
    /// Vertex copies added where a vertex's triangles formed several fans.
    pub copies_added: usize,
    /// Triangles added by the refinement around the moved vertices.
    pub triangles_added: usize,
    /// The shift used (mm).
    pub shift: f64,
    /// The volume change, |after − before| (mm³).
    pub volume_moved: f64,
    /// The surface area changed: the sum over the input's triangles of |area of what became
    /// of it − its area| (mm²), a bound on the change of any subset of faces (surface, caps).
    pub area_moved: f64,
}

impl Separation {
    /// Adds another separation's counts and changes to this one (the shift is the larger).
    pub fn absorb(&mut self, o: &Separation) {
        self.points += o.points;
        self.vertices_moved += o.vertices_moved;
        self.copies_added += o.copies_added;
        self.triangles_added += o.triangles_added;
        self.shift = self.shift.max(o.shift);
        self.volume_moved += o.volume_moved;
        self.area_moved += o.area_moved;
    }
}

/// The result of [`separate_touching`]: the mesh, the source triangle of each of its
/// triangles, and the report.
#[derive(Clone, Debug, PartialEq)]
pub struct Separated {
    /// The mesh, a 2-manifold as written.
    pub mesh: Mesh,
    /// For each triangle of `mesh`, the input triangle it comes from.
    pub source: Vec<u32>,
    /// What was done.
    pub report: Separation,
}

/// The `f32` step at magnitude `x`.
fn f32_step(x: f64) -> f64 {
    let a = (x.abs() as f32).max(f32::MIN_POSITIVE);
    (f32::from_bits(a.to_bits() + 1) - a) as f64
}

/// Moves touching sheets of a closed mesh apart so that it is a 2-manifold as written (see
/// the module docs).
///
/// ```
/// use tessera_mesh::{demo, pinch::separate_touching, WrittenCheck};
/// // two cubes sharing an edge, with separate vertex indices: closed in memory, but four
/// // triangles on the shared edge once written
/// let mut m = demo::cube(10.0);
/// let mut b = demo::cube(10.0);
/// b.translate([10.0, 10.0, 0.0]);
/// m.append(&b);
/// assert!(!WrittenCheck::of(&m).closed);
/// let s = separate_touching(&m).unwrap();
/// assert!(WrittenCheck::of(&s.mesh).manifold);
/// assert_eq!(s.report.points, 2); // the edge's two ends
/// assert!((s.mesh.volume() - m.volume()).abs() < 1e-9 * m.volume());
/// ```
pub fn separate_touching(mesh: &Mesh) -> Result<Separated, MeshError> {
    let nt = mesh.triangles.len();
    if WrittenCheck::of(mesh).manifold {
        return Ok(Separated {
            mesh: mesh.clone(),
            source: (0..nt as u32).collect(),
            report: Separation::default(),
        });
    }
    let fail = |kind, at| MeshError::Touching { kind, at };
    let mut m = mesh.clone();
    let copies_added = split_fans(&mut m).map_err(|at| fail(TouchingKind::NotClosed, at))?;
    let n = m.positions.len();
    // groups by f32 point, clusters by short edges inside a group
    let rounded: Vec<[f64; 3]> = m
        .positions
        .iter()
        .map(|p| p.map(|c| c as f32 as f64))
        .collect();
    let (wmap, _) = weld_map_exact(&rounded);
    drop(rounded);
    let mut count = vec![0u32; n];
    for &w in &wmap {
        count[w as usize] += 1;
    }
    let mut uf = UnionFind::new(n);
    for t in &m.triangles {
        for k in 0..3 {
            let (a, b) = (t[k], t[(k + 1) % 3]);
            if wmap[a as usize] == wmap[b as usize] {
                uf.union(a, b);
            }
        }
    }
    // clusters of each shared point: (point, cluster root) -> cluster index
    let mut roots_of: FxHashMap<u32, Vec<u32>> = FxHashMap::default();
    for v in 0..n as u32 {
        let w = wmap[v as usize];
        if count[w as usize] < 2 {
            continue;
        }
        let r = uf.find(v);
        let rs = roots_of.entry(w).or_default();
        if !rs.contains(&r) {
            rs.push(r);
        }
    }
    let mut cluster_of_root: FxHashMap<u32, u32> = FxHashMap::default();
    let mut points = 0;
    let mut ws: Vec<(&u32, &Vec<u32>)> = roots_of.iter().filter(|(_, r)| r.len() > 1).collect();
    ws.sort_unstable();
    let mut group_of: Vec<u32> = Vec::new();
    for (_, rs) in ws {
        for &r in rs {
            let c = cluster_of_root.len() as u32;
            cluster_of_root.insert(r, c);
            group_of.push(points);
        }
        points += 1;
    }
    if points == 0 {
        // nothing touches: what is wrong is not a touching point
        let at = m.positions.first().copied().unwrap_or([0.0; 3]);
        return Err(fail(TouchingKind::StillJoined, at));
    }
    let nc = cluster_of_root.len();
    let mut moved = vec![u32::MAX; n];
    let mut vertices_moved = 0;
    for v in 0..n as u32 {
        if count[wmap[v as usize] as usize] < 2 {
            continue;
        }
        if let Some(&c) = cluster_of_root.get(&uf.find(v)) {
            moved[v as usize] = c;
            vertices_moved += 1;
        }
    }
    // directions: minus the area-weighted normal of each cluster's triangles
    let mut normal = vec![[0.0f64; 3]; nc];
    let mut weight = vec![0.0f64; nc];
    let mut at = vec![[0.0f64; 3]; nc];
    let mut centre = vec![[0.0f64; 3]; nc];
    let mut faces: Vec<Vec<[f64; 3]>> = vec![Vec::new(); nc];
    for t in &m.triangles {
        let [a, b, c] = t.map(|v| m.positions[v as usize]);
        let nrm = cross(sub(b, a), sub(c, a));
        let mid = scale(add(add(a, b), c), norm(nrm) / 3.0);
        let mut seen = [u32::MAX; 3];
        for (k, &v) in t.iter().enumerate() {
            let cl = moved[v as usize];
            if cl == u32::MAX || seen.contains(&cl) {
                continue;
            }
            seen[k] = cl;
            normal[cl as usize] = add(normal[cl as usize], nrm);
            weight[cl as usize] += norm(nrm);
            centre[cl as usize] = add(centre[cl as usize], mid);
            at[cl as usize] = m.positions[v as usize];
            if let Some(u) = normalize(nrm) {
                faces[cl as usize].push(u);
            }
        }
    }
    // Two rules for the direction, tried in turn: the direction that goes deepest below all
    // of the cluster's faces (into the solid it bounds: a wedge moves into its own wedge, a
    // knife-thin wedge along its blade), and away from the other clusters at the same point
    // (the centre of the cluster's triangles from theirs).
    let mut group_centre: FxHashMap<u32, ([f64; 3], f64)> = FxHashMap::default();
    for c in 0..nc {
        let e = group_centre.entry(group_of[c]).or_insert(([0.0; 3], 0.0));
        e.0 = add(e.0, centre[c]);
        e.1 += weight[c];
    }
    let mut rules: Vec<Vec<[f64; 3]>> = vec![vec![[0.0f64; 3]; nc]; 2];
    for c in 0..nc {
        let (g, gw) = group_centre[&group_of[c]];
        let others = scale(
            sub(g, centre[c]),
            1.0 / (gw - weight[c]).max(f64::MIN_POSITIVE),
        );
        let own = scale(centre[c], 1.0 / weight[c].max(f64::MIN_POSITIVE));
        let away = sub(own, others);
        let l = norm(normal[c]);
        let by_normal =
            (l > 1e-6 * weight[c]).then(|| deepest(&faces[c], scale(normal[c], -1.0 / l)));
        let by_place = normalize(away).filter(|_| norm(away) > 0.0);
        match (by_normal, by_place) {
            (Some(a), Some(b)) => rules_set(&mut rules, c, a, b),
            (Some(a), None) | (None, Some(a)) => rules_set(&mut rules, c, a, a),
            (None, None) => return Err(fail(TouchingKind::NoSide, at[c])),
        }
    }
    // Anchors: a vertex that stays but shares a written edge with a moving one that other
    // triangles use too (two moving copies a hair apart, both joined to it: the sheets touch
    // along that edge as written). It joins the refinement with no shift, so the edge moves
    // as a whole at its moving end instead of being split where the copies' points coincide.
    let anchor = nc as u32;
    let mut written_uses: FxHashMap<(u32, u32), u32> = FxHashMap::default();
    let key = |a: u32, b: u32| {
        let (x, y) = (wmap[a as usize], wmap[b as usize]);
        (x.min(y), x.max(y))
    };
    for t in &m.triangles {
        for k in 0..3 {
            let (a, b) = (t[k], t[(k + 1) % 3]);
            if (moved[a as usize] == u32::MAX) != (moved[b as usize] == u32::MAX) {
                *written_uses.entry(key(a, b)).or_default() += 1;
            }
        }
    }
    let mut anchors = Vec::new();
    for t in &m.triangles {
        for k in 0..3 {
            let (a, b) = (t[k], t[(k + 1) % 3]);
            let (ma, mb) = (moved[a as usize], moved[b as usize]);
            if ma != u32::MAX && mb == u32::MAX && ma != anchor && written_uses[&key(a, b)] > 2 {
                anchors.push(b);
            }
        }
    }
    for b in anchors {
        moved[b as usize] = anchor;
    }
    for dir in &mut rules {
        dir.push([0.0; 3]);
    }
    let big = m
        .positions
        .iter()
        .flat_map(|p| p.iter())
        .fold(0.0f64, |a, &c| a.max(c.abs()));
    let step = f32_step(big);
    let before = m.volume();
    let mut last;
    let mut last_at = at[0];
    // Every touching point walks its own list of (option, shift, reach) — each shift and
    // reach with all clusters moving by the first rule, by the second, then only one of them
    // moving — and moves on when the result is not a 2-manifold as written there or the
    // triangles moved for it cross another triangle.
    let ng = points as usize;
    // The two ends of a touching edge (touching points joined by an edge of moving vertices)
    // share one state, and a cluster's place is that of its side (clusters joined by such
    // edges are one sheet moving together).
    let mut sides = UnionFind::new(nc);
    let mut joined = UnionFind::new(ng);
    for t in &m.triangles {
        for k in 0..3 {
            let (ca, cb) = (moved[t[k] as usize], moved[t[(k + 1) % 3] as usize]);
            if (ca as usize) < nc && (cb as usize) < nc {
                sides.union(ca, cb);
                joined.union(group_of[ca as usize], group_of[cb as usize]);
            }
        }
    }
    let mut order: FxHashMap<u32, Vec<u32>> = FxHashMap::default(); // sides per joined group
    let mut rank = vec![0usize; nc];
    for c in 0..nc as u32 {
        let side = sides.find(c);
        let list = order.entry(joined.find(group_of[c as usize])).or_default();
        rank[c as usize] = match list.iter().position(|&x| x == side) {
            Some(i) => i,
            None => {
                list.push(side);
                list.len() - 1
            }
        };
    }
    let group_of: Vec<u32> = group_of.iter().map(|&g| joined.find(g)).collect();
    let states: Vec<(usize, f64, f64)> = (0..=MAX_SHIFT_STEPS.trailing_zeros())
        .flat_map(|e| {
            REACH
                .iter()
                .flat_map(move |&r| (0..4).map(move |o| (o, (1u32 << e) as f64, r)))
        })
        .collect();
    let mut state = vec![0usize; ng];
    loop {
        let mut shift = vec![[0.0f64; 3]; nc + 1];
        let mut reach = vec![REACH[0] * step; nc + 1];
        for c in 0..nc {
            let (option, k, r) = states[state[group_of[c] as usize]];
            // options: every cluster by the first rule, every cluster by the second, only
            // the group's first cluster, only its second (the others stay: a fan folded onto
            // itself cannot move without crossing itself, its partner can)
            let d = match option {
                0 | 1 => rules[option][c],
                o if rank[c] == o - 2 => rules[0][c],
                _ => [0.0; 3],
            };
            shift[c] = scale(d, k * step);
            reach[c] = r * k * step;
        }
        let (out, source, owner) = refine_and_move(&m, &moved, &shift, &reach);
        let w = WrittenCheck::of(&out);
        let (stuck, p) = if !w.manifold {
            last = TouchingKind::StillJoined;
            let p = w
                .sample_pinched_vertex
                .or(w.sample_bad_edge.map(|e| e[0]))
                .unwrap_or(last_at);
            (written_bad_clusters(&out, &owner), Some(p))
        } else {
            last = TouchingKind::WouldCross;
            crossings(&out, &owner, &m, &source)
        };
        let Some(p) = p else {
            let volume_moved = (out.volume() - before).abs();
            if volume_moved > MAX_VOLUME_MOVED * before.abs() {
                // the first state that separates moves too much: the later ones move more
                return Err(fail(TouchingKind::VolumeMoved, last_at));
            }
            let report = Separation {
                points: ng,
                vertices_moved,
                copies_added,
                triangles_added: out.triangles.len() - nt,
                shift: (0..nc).map(|c| norm(shift[c])).fold(0.0, f64::max),
                volume_moved,
                area_moved: area_moved(&m, &out, &source),
            };
            return Ok(Separated {
                mesh: out,
                source,
                report,
            });
        };
        last_at = p;
        let mut groups: Vec<usize> = stuck
            .iter()
            .filter(|&&c| (c as usize) < nc)
            .map(|&c| group_of[c as usize] as usize)
            .collect();
        if groups.is_empty() {
            // nothing moved is at fault: no move helps
            break;
        }
        groups.sort_unstable();
        groups.dedup();
        for g in groups {
            state[g] += 1;
            if state[g] == states.len() {
                return Err(fail(last, last_at));
            }
        }
    }
    Err(fail(last, last_at))
}

/// The owners (clusters) of the vertices at the written points where `m` is not a
/// 2-manifold as written: endpoints of written edges not used once each way, and pinched
/// written vertices.
fn written_bad_clusters(m: &Mesh, owner: &[u32]) -> Vec<u32> {
    let rounded: Vec<[f64; 3]> = m
        .positions
        .iter()
        .map(|p| p.map(|c| c as f32 as f64))
        .collect();
    let (wmap, nw) = weld_map_exact(&rounded);
    let w = Mesh::new(
        vec![[0.0; 3]; nw],
        m.triangles
            .iter()
            .map(|t| t.map(|v| wmap[v as usize]))
            .filter(|t| !is_degenerate(t))
            .collect(),
    );
    let nt = w.triangles.len();
    let edges = EdgeTable::new(&w);
    let mut bad = vec![false; nw];
    let mut fans = UnionFind::new(3 * nt);
    edges.for_each_edge(|lo, hi, uses| {
        if uses.len() != 2 || (uses[0].1 & 1) == (uses[1].1 & 1) {
            bad[lo as usize] = true;
            bad[hi as usize] = true;
        }
        for u in uses.windows(2) {
            fans.union(corner(u[0].1, true), corner(u[1].1, true));
            fans.union(corner(u[0].1, false), corner(u[1].1, false));
        }
    });
    let mut first = vec![u32::MAX; nw];
    for (t, tri) in w.triangles.iter().enumerate() {
        for (k, &v) in tri.iter().enumerate() {
            let r = fans.find((3 * t + k) as u32);
            if first[v as usize] == u32::MAX {
                first[v as usize] = r;
            } else if first[v as usize] != r {
                bad[v as usize] = true;
            }
        }
    }
    let mut out: Vec<u32> = (0..m.positions.len())
        .filter(|&v| bad[wmap[v] as usize] && owner[v] != u32::MAX)
        .map(|v| owner[v])
        .collect();
    out.sort_unstable();
    out.dedup();
    out
}

/// The corner of an edge-table entry at the edge's lower (`at_lo`) or higher vertex.
fn corner(e: u32, at_lo: bool) -> u32 {
    let (t, k, rev) = (e >> 3, (e >> 1) & 3, e & 1);
    // edge k runs from corner k to corner k + 1; `rev` when it runs hi -> lo
    let lo_slot = if rev == 0 { k } else { (k + 1) % 3 };
    let hi_slot = if rev == 0 { (k + 1) % 3 } else { k };
    3 * t + if at_lo { lo_slot } else { hi_slot }
}

/// Of minus the mean normal `start` and minus the bisector of every pair of the faces' unit
/// normals, the direction `d` with the largest `min −d·n` (deepest below every face).
fn deepest(normals: &[[f64; 3]], start: [f64; 3]) -> [f64; 3] {
    let depth = |d: [f64; 3]| {
        normals
            .iter()
            .map(|n| -crate::vec3::dot(d, *n))
            .fold(f64::INFINITY, f64::min)
    };
    let mut best = (depth(start), start);
    for (i, a) in normals.iter().enumerate() {
        for b in &normals[i + 1..] {
            if let Some(d) = normalize(scale(add(*a, *b), -1.0)) {
                let s = depth(d);
                if s > best.0 {
                    best = (s, d);
                }
            }
        }
    }
    best.1
}

/// Σ over the triangles of `m` of |area of the triangles of `out` made from it − its area|.
fn area_moved(m: &Mesh, out: &Mesh, source: &[u32]) -> f64 {
    let mut got = vec![0.0f64; m.triangles.len()];
    for (t, &s) in source.iter().enumerate() {
        got[s as usize] += out.triangle_area(t);
    }
    got.iter()
        .enumerate()
        .map(|(s, a)| (a - m.triangle_area(s)).abs())
        .sum()
}

/// Sets cluster `c`'s direction under the two rules.
fn rules_set(rules: &mut [Vec<[f64; 3]>], c: usize, by_normal: [f64; 3], by_place: [f64; 3]) {
    rules[0][c] = by_normal;
    rules[1][c] = by_place;
}

/// Splits the mesh into 2-manifold sheets ([`crate::sheets::split_sheets`]: an edge on
/// more than two triangles paired by solid wedges, a vertex with several fans given one copy
/// per fan). Returns the vertex copies added, or a point of an edge still not used exactly
/// twice in opposite directions (or of a triangle with a repeated vertex).
fn split_fans(m: &mut Mesh) -> Result<usize, [f64; 3]> {
    if let Some(t) = m.triangles.iter().find(|t| is_degenerate(t)) {
        return Err(m.positions[t[0] as usize]);
    }
    let split = crate::sheets::split_sheets(m);
    let edges = EdgeTable::new(m);
    let mut bad = None;
    edges.for_each_edge(|lo, _, uses| {
        if uses.len() != 2 || (uses[0].1 & 1) == (uses[1].1 & 1) {
            bad.get_or_insert(lo);
        }
    });
    match bad {
        Some(v) => Err(m.positions[v as usize]),
        None => Ok(split.vertices_added),
    }
}

/// The refinement around the moving vertices and the move (module docs, step 4). Returns
/// the mesh and each triangle's source.
fn refine_and_move(
    m: &Mesh,
    moved: &[u32],
    shift: &[[f64; 3]],
    reach: &[f64],
) -> (Mesh, Vec<u32>, Vec<u32>) {
    let mut pos = m.positions.clone();
    let mut owner: Vec<u32> = moved.to_vec();
    let mut tris = Vec::with_capacity(m.triangles.len() + 16);
    let mut source = Vec::with_capacity(m.triangles.len() + 16);
    let mut cut: FxHashMap<(u32, u32), u32> = FxHashMap::default();
    let orig = &m.positions;
    let mut point = |v: u32, w: u32, pos: &mut Vec<[f64; 3]>| -> u32 {
        *cut.entry((v, w)).or_insert_with(|| {
            let (a, b) = (orig[v as usize], orig[w as usize]);
            let d = sub(b, a);
            let t = (reach[moved[v as usize] as usize] / norm(d)).min(0.25);
            pos.push(add(a, scale(d, t)));
            owner.push(moved[v as usize]);
            (pos.len() - 1) as u32
        })
    };
    for (s, t) in m.triangles.iter().enumerate() {
        let mv = t.map(|v| moved[v as usize] != u32::MAX);
        let s = s as u32;
        match mv.iter().filter(|&&x| x).count() {
            1 => {
                let i = mv.iter().position(|&x| x).unwrap_or(0);
                let (v, b, c) = (t[i], t[(i + 1) % 3], t[(i + 2) % 3]);
                let p = point(v, b, &mut pos);
                let q = point(v, c, &mut pos);
                tris.extend([[v, p, q], [p, b, c], [p, c, q]]);
                source.extend([s; 3]);
            }
            2 => {
                let i = mv.iter().position(|&x| !x).unwrap_or(0);
                let (x, v, w) = (t[i], t[(i + 1) % 3], t[(i + 2) % 3]);
                let p = point(v, x, &mut pos);
                let q = point(w, x, &mut pos);
                tris.extend([[v, w, q], [v, q, p], [p, q, x]]);
                source.extend([s; 3]);
            }
            _ => {
                tris.push(*t);
                source.push(s);
            }
        }
    }
    for (v, &c) in moved.iter().enumerate() {
        if c != u32::MAX {
            pos[v] = add(pos[v], shift[c as usize]);
        }
    }
    let face_tags = m
        .face_tags
        .as_ref()
        .map(|tags| source.iter().map(|&s| tags[s as usize]).collect());
    (
        Mesh {
            positions: pos,
            triangles: tris,
            face_tags,
        },
        source,
        owner,
    )
}

/// The crossings the move made: the clusters (`owner` of the vertices of the triangles
/// involved; `u32::MAX` for none) and a point of one, or `None` when nothing crosses. A
/// triangle is touched by the move when one of its vertices has an owner. The touched
/// triangles' boxes are sorted by their smallest x; every triangle looks up the touched boxes
/// it may overlap. A pair whose source triangles already crossed in `input` is not the move's.
fn crossings(
    m: &Mesh,
    owner: &[u32],
    input: &Mesh,
    source: &[u32],
) -> (Vec<u32>, Option<[f64; 3]>) {
    let bx = |t: &[u32; 3]| {
        let mut lo = [f64::INFINITY; 3];
        let mut hi = [f64::NEG_INFINITY; 3];
        for &v in t {
            let p = m.positions[v as usize];
            for k in 0..3 {
                lo[k] = lo[k].min(p[k]);
                hi[k] = hi[k].max(p[k]);
            }
        }
        (lo, hi)
    };
    let mut touched: Vec<(f64, usize)> = m
        .triangles
        .iter()
        .enumerate()
        .filter(|(_, t)| t.iter().any(|&v| owner[v as usize] != u32::MAX))
        .map(|(i, t)| (bx(t).0[0], i))
        .collect();
    touched.sort_by(|a, b| a.0.total_cmp(&b.0));
    let width = touched
        .iter()
        .map(|&(_, i)| {
            let (lo, hi) = bx(&m.triangles[i]);
            hi[0] - lo[0]
        })
        .fold(0.0f64, f64::max);
    let mut hit = Vec::new();
    let mut at = None;
    for (j, s) in m.triangles.iter().enumerate() {
        let (slo, shi) = bx(s);
        let from = touched.partition_point(|&(x, _)| x < slo[0] - width);
        for &(x, i) in &touched[from..] {
            if x > shi[0] {
                break;
            }
            if i == j {
                continue;
            }
            let t = &m.triangles[i];
            let (tlo, thi) = bx(t);
            if (0..3).any(|k| thi[k] < slo[k] || shi[k] < tlo[k]) {
                continue;
            }
            let (si, sj) = (source[i], source[j]);
            let was = si != sj
                && triangles_cross(
                    &input.positions,
                    input.triangles[si as usize],
                    input.triangles[sj as usize],
                );
            if !was && triangles_cross(&m.positions, *t, *s) {
                at.get_or_insert(m.positions[t[0] as usize]);
                hit.extend(t.iter().chain(s).map(|&v| owner[v as usize]));
            }
        }
    }
    hit.sort_unstable();
    hit.dedup();
    (hit, at)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::demo;

    fn two_cubes(shift: [f64; 3]) -> Mesh {
        let mut m = demo::cube(10.0);
        let mut b = demo::cube(10.0);
        b.translate(shift);
        m.append(&b);
        m
    }

    #[test]
    fn cubes_touching_along_an_edge_and_at_a_vertex() {
        for shift in [[10.0, 10.0, 0.0], [10.0, 10.0, 10.0]] {
            let m = two_cubes(shift);
            let s = separate_touching(&m).unwrap();
            let w = WrittenCheck::of(&s.mesh);
            assert!(w.manifold, "{shift:?}: {}", w.defects());
            assert!(s.report.volume_moved < 1e-9 * m.volume(), "{:?}", s.report);
            assert_eq!(s.source.len(), s.mesh.triangles.len());
            assert!(s.report.shift < 1e-4);
            eprintln!("{shift:?}: {:?}", s.report);
        }
    }

    #[test]
    fn cubes_sharing_a_face_are_one_box_as_written() {
        // the shared face's triangles cancel once welded (opposite copies on the same three
        // written vertices): the file holds one closed box, nothing to move
        let m = two_cubes([10.0, 0.0, 0.0]);
        let s = separate_touching(&m).unwrap();
        assert_eq!(s.mesh, m);
        assert_eq!(s.report.points, 0);
    }

    #[test]
    fn a_welded_edge_on_four_triangles_is_split_first() {
        // welded: four triangles on the edge by index, split into sheets, then moved apart
        let mut m = two_cubes([10.0, 10.0, 0.0]);
        crate::weld::weld(&mut m, None);
        let s = separate_touching(&m).unwrap();
        assert!(WrittenCheck::of(&s.mesh).manifold);
        assert!(s.report.copies_added >= 2, "{:?}", s.report);
        assert!((s.mesh.volume() - 2000.0).abs() < 1e-9);
    }

    #[test]
    fn an_open_mesh_is_not_closed_by_index() {
        let mut m = two_cubes([10.0, 10.0, 0.0]);
        m.triangles.pop();
        assert!(matches!(
            separate_touching(&m),
            Err(MeshError::Touching {
                kind: TouchingKind::NotClosed,
                ..
            })
        ));
    }

    #[test]
    fn a_sound_mesh_is_returned_as_it_is() {
        let m = demo::sphere(5.0, 12);
        let s = separate_touching(&m).unwrap();
        assert_eq!(s.mesh, m);
        assert_eq!(s.report, Separation::default());
    }
}
