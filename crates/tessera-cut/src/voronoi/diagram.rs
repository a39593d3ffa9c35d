//! The 3D Voronoi diagram of a set of seeds inside a box: its faces (one convex polygon per
//! pair of neighbouring seeds), edges (one segment per triple) and vertices (one point per
//! quadruple), with global, canonical names and positions.
//!
//! Construction: each seed's cell is the box clipped by the bisector half-spaces of the other
//! seeds in order of distance, stopping once the next seed is more than twice as far as the
//! cell's farthest vertex (no farther seed can clip it). Every vertex of a cell is the meeting
//! point of three of its faces; it is named by the sorted labels of the four sites around it
//! (seed indices, or `n + f` for box face `f`), its edges by three, its faces by two. A name's
//! position is computed from the name alone (the bisector planes of its smallest seed with
//! the others), so every cell and every piece use the bit-identical point.
//!
//! Seeds are snapped to a dyadic grid fine enough to be invisible (2⁻²⁴ of the largest
//! coordinate) so that every bisector `(b − a)·p = (|b|² − |a|²)/2` has exactly representable
//! coefficients: the side tests of [`crate::predicates::plane_side`] on it are exact
//! nearest-seed comparisons.
//!
//! Guarantee: for seeds in general position, each face is listed once with the same vertex
//! ring from both of its cells (checked; a mismatch is reported as [`Degenerate`]). Seeds in
//! special position (five on a sphere, four on a circle) are *detected*, not resolved: a
//! vertex within a rounding margin of a clipping plane makes the build fail with
//! [`Degenerate`], and the caller moves the seeds by a few grid steps and retries.
//! Complexity: O(n² log n) for n seeds in the worst case (the distance sort), O(n·k) for the
//! clipping with k neighbours per cell; independent of the mesh.

use crate::predicates::{plane_side, Sign};
use rayon::prelude::*;
use rustc_hash::FxHashMap;

/// The configuration is too close to degenerate to build or cut consistently.
#[derive(Clone, Debug, PartialEq)]
pub struct Degenerate(pub String);

/// A Voronoi diagram inside a box.
#[derive(Clone, Debug, PartialEq)]
pub struct Diagram {
    /// Seeds (snapped).
    pub seeds: Vec<[f64; 3]>,
    /// The box: min and max corner.
    pub lo: [f64; 3],
    /// See `lo`.
    pub hi: [f64; 3],
    /// The grid step the seeds are snapped to ([`snap_step`]).
    pub step: f64,
    /// Grout width between the cells (mm; 0 for none), see [`crate::voronoi`].
    pub gap: f64,
    /// Vertex names (sorted labels; labels ≥ `seeds.len()` are box faces).
    pub vkeys: Vec<[u32; 4]>,
    /// Vertex positions.
    pub vpos: Vec<[f64; 3]>,
    /// Faces between seeds `i < j`: `(i, j)`, and the ring of vertex indices, counter-clockwise
    /// seen from `j` (the outward orientation of cell `i`).
    pub faces: Vec<((u32, u32), Vec<u32>)>,
    /// Edges: name (sorted labels) and end vertices (ascending vertex index).
    pub edges: Vec<([u32; 3], [u32; 2])>,
    /// Edge index by name.
    pub edge_of: FxHashMap<[u32; 3], u32>,
}

/// The bisector of seeds `a` and `b` as `n·p = d` with `n = b − a` (negative side: nearer to
/// `a`). Exact for snapped seeds.
#[inline]
pub fn bisector(a: [f64; 3], b: [f64; 3]) -> ([f64; 3], f64) {
    let n = [b[0] - a[0], b[1] - a[1], b[2] - a[2]];
    let d = ((b[0] * b[0] + b[1] * b[1] + b[2] * b[2]) - (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]))
        * 0.5;
    (n, d)
}

/// Exact: is `p` strictly nearer to seed `a` than to `b` (`Negative`), equidistant (`Zero`),
/// or nearer to `b` (`Positive`)?
#[inline]
pub fn nearer(a: [f64; 3], b: [f64; 3], p: [f64; 3]) -> Sign {
    let (n, d) = bisector(a, b);
    plane_side(n, p, d)
}

/// The grid step seeds are snapped to for a scene reaching `max_abs` from the origin.
pub fn snap_step(max_abs: f64) -> f64 {
    let m = max_abs.max(1e-3);
    2f64.powi(m.log2().ceil() as i32 - 24)
}

/// Snaps a point to multiples of `step` (a power of two).
pub fn snap(p: [f64; 3], step: f64) -> [f64; 3] {
    p.map(|c| (c / step).round() * step)
}

#[derive(Clone)]
struct Poly {
    /// positions and the three face labels meeting at each vertex
    verts: Vec<([f64; 3], [u32; 3])>,
    /// face label and vertex ring (counter-clockwise seen from outside)
    faces: Vec<(u32, Vec<usize>)>,
}

fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}
fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}
fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

/// Solves the 3×3 system `rows·p = rhs` by Cramer's rule.
pub(crate) fn solve3(r: [[f64; 3]; 3], rhs: [f64; 3]) -> Option<[f64; 3]> {
    let det = dot(r[0], cross(r[1], r[2]));
    if det == 0.0 || !det.is_finite() {
        return None;
    }
    let c0 = cross(r[1], r[2]);
    let c1 = cross(r[2], r[0]);
    let c2 = cross(r[0], r[1]);
    let p = [
        (rhs[0] * c0[0] + rhs[1] * c1[0] + rhs[2] * c2[0]) / det,
        (rhs[0] * c0[1] + rhs[1] * c1[1] + rhs[2] * c2[1]) / det,
        (rhs[0] * c0[2] + rhs[1] * c1[2] + rhs[2] * c2[2]) / det,
    ];
    p.iter().all(|c| c.is_finite()).then_some(p)
}

impl Diagram {
    /// Builds the diagram of `seeds` (already snapped and distinct) inside the box `lo..hi`
    /// (which must contain every seed strictly).
    pub fn build(
        seeds: Vec<[f64; 3]>,
        lo: [f64; 3],
        hi: [f64; 3],
        step: f64,
    ) -> Result<Diagram, Degenerate> {
        let n = seeds.len();
        if n < 1 {
            return Err(Degenerate("no seeds".into()));
        }
        let diag = dot(sub(hi, lo), sub(hi, lo)).sqrt();
        let cells: Vec<Result<Poly, Degenerate>> = (0..n)
            .into_par_iter()
            .map(|i| cell(&seeds, i, lo, hi, diag))
            .collect();
        let mut polys = Vec::with_capacity(n);
        for c in cells {
            polys.push(c?);
        }
        let mut d = Diagram {
            seeds,
            lo,
            hi,
            step,
            gap: 0.0,
            vkeys: Vec::new(),
            vpos: Vec::new(),
            faces: Vec::new(),
            edges: Vec::new(),
            edge_of: FxHashMap::default(),
        };
        let mut vid: FxHashMap<[u32; 4], u32> = FxHashMap::default();
        // ring of each directed face (i, j) as vertex names, for the consistency check
        let mut rings: FxHashMap<(u32, u32), Vec<[u32; 4]>> = FxHashMap::default();
        for (i, p) in polys.iter().enumerate() {
            for (label, ring) in &p.faces {
                let keys: Vec<[u32; 4]> = ring
                    .iter()
                    .map(|&v| {
                        let l = p.verts[v].1;
                        let mut k = [i as u32, l[0], l[1], l[2]];
                        k.sort_unstable();
                        k
                    })
                    .collect();
                for w in 0..keys.len() {
                    if keys[w] == keys[(w + 1) % keys.len()] {
                        return Err(Degenerate(format!(
                            "the cell of seed {} has a vertex where more than three faces meet",
                            i + 1
                        )));
                    }
                }
                rings.insert((i as u32, *label), keys);
            }
        }
        let mut face_list: Vec<(u32, u32)> = rings
            .keys()
            .filter(|(i, j)| (*j as usize) < n && i < j)
            .copied()
            .collect();
        face_list.sort_unstable();
        for &(i, j) in &face_list {
            let a = &rings[&(i, j)];
            let b = rings.get(&(j, i)).ok_or_else(|| {
                Degenerate(format!(
                    "seeds {} and {} disagree on their common face",
                    i + 1,
                    j + 1
                ))
            })?;
            // b is the same cycle reversed
            let same = a.len() == b.len() && {
                let m = a.len();
                match b.iter().position(|k| *k == a[0]) {
                    Some(s) => (0..m).all(|t| a[t] == b[(s + m - t) % m]),
                    None => false,
                }
            };
            if !same {
                return Err(Degenerate(format!(
                    "seeds {} and {} disagree on their common face",
                    i + 1,
                    j + 1
                )));
            }
            let ring: Vec<u32> = a
                .iter()
                .map(|k| {
                    *vid.entry(*k).or_insert_with(|| {
                        d.vkeys.push(*k);
                        (d.vkeys.len() - 1) as u32
                    })
                })
                .collect();
            d.faces.push(((i, j), ring));
        }
        // box-face rings too, so every edge (also those on the box) is known
        for (&(i, l), keys) in &rings {
            if (l as usize) < n {
                continue;
            }
            let _ = i;
            for k in keys {
                vid.entry(*k).or_insert_with(|| {
                    d.vkeys.push(*k);
                    (d.vkeys.len() - 1) as u32
                });
            }
        }
        d.vpos = d
            .vkeys
            .iter()
            .map(|k| vertex_position(&d.seeds, lo, hi, *k))
            .collect::<Option<Vec<_>>>()
            .ok_or_else(|| Degenerate("a Voronoi vertex cannot be computed".into()))?;
        let mut all: Vec<([u32; 3], [u32; 2])> = Vec::new();
        for keys in rings.values() {
            for w in 0..keys.len() {
                let (ka, kb) = (keys[w], keys[(w + 1) % keys.len()]);
                let common: Vec<u32> = ka.iter().copied().filter(|x| kb.contains(x)).collect();
                if common.len() != 3 {
                    return Err(Degenerate("a Voronoi edge has no unique name".into()));
                }
                let (va, vb) = (vid[&ka], vid[&kb]);
                all.push(([common[0], common[1], common[2]], [va.min(vb), va.max(vb)]));
            }
        }
        all.sort_unstable();
        all.dedup();
        for w in all.windows(2) {
            if w[0].0 == w[1].0 {
                return Err(Degenerate(format!(
                    "seeds {:?} meet along two different edges",
                    w[0].0.map(|x| x + 1)
                )));
            }
        }
        for (k, e) in all.iter().enumerate() {
            d.edge_of.insert(e.0, k as u32);
        }
        d.edges = all;
        Ok(d)
    }

    /// Number of seeds.
    pub fn len(&self) -> usize {
        self.seeds.len()
    }

    /// True when there are no seeds.
    pub fn is_empty(&self) -> bool {
        self.seeds.is_empty()
    }

    /// True when `label` names a box face, not a seed.
    pub fn is_box(&self, label: u32) -> bool {
        label as usize >= self.seeds.len()
    }
}

/// The plane of label `l` as seen from seed `a`: `n·p = d`, negative side toward `a`.
fn plane_of(seeds: &[[f64; 3]], lo: [f64; 3], hi: [f64; 3], a: usize, l: u32) -> ([f64; 3], f64) {
    let n = seeds.len() as u32;
    if l < n {
        bisector(seeds[a], seeds[l as usize])
    } else {
        let f = (l - n) as usize;
        let axis = f / 2;
        let mut nn = [0.0; 3];
        if f % 2 == 0 {
            nn[axis] = -1.0;
            (nn, -lo[axis])
        } else {
            nn[axis] = 1.0;
            (nn, hi[axis])
        }
    }
}

/// The position of the vertex named `k`, from the name alone.
fn vertex_position(
    seeds: &[[f64; 3]],
    lo: [f64; 3],
    hi: [f64; 3],
    k: [u32; 4],
) -> Option<[f64; 3]> {
    let a = k[0] as usize;
    let mut rows = [[0.0; 3]; 3];
    let mut rhs = [0.0; 3];
    for t in 0..3 {
        let (nn, d) = plane_of(seeds, lo, hi, a, k[t + 1]);
        rows[t] = nn;
        rhs[t] = d;
    }
    solve3(rows, rhs)
}

/// The cell of seed `i`: the box clipped by bisectors in order of distance.
fn cell(
    seeds: &[[f64; 3]],
    i: usize,
    lo: [f64; 3],
    hi: [f64; 3],
    diag: f64,
) -> Result<Poly, Degenerate> {
    let n = seeds.len() as u32;
    let s = seeds[i];
    // box: vertex bits (x, y, z) → corner; faces labelled n + f (f = 2·axis + (max side))
    let mut verts = Vec::with_capacity(8);
    for v in 0..8 {
        let p = [
            if v & 1 == 0 { lo[0] } else { hi[0] },
            if v & 2 == 0 { lo[1] } else { hi[1] },
            if v & 4 == 0 { lo[2] } else { hi[2] },
        ];
        let l = [
            n + (v & 1) as u32,
            n + 2 + ((v >> 1) & 1) as u32,
            n + 4 + ((v >> 2) & 1) as u32,
        ];
        verts.push((p, l));
    }
    // rings counter-clockwise from outside
    let faces = vec![
        (n, vec![0, 4, 6, 2]),     // x min
        (n + 1, vec![1, 3, 7, 5]), // x max
        (n + 2, vec![0, 1, 5, 4]), // y min
        (n + 3, vec![2, 6, 7, 3]), // y max
        (n + 4, vec![0, 2, 3, 1]), // z min
        (n + 5, vec![4, 5, 7, 6]), // z max
    ];
    let mut poly = Poly { verts, faces };
    let mut order: Vec<(f64, u32)> = (0..n)
        .filter(|&j| j as usize != i)
        .map(|j| {
            let d = sub(seeds[j as usize], s);
            (dot(d, d), j)
        })
        .collect();
    order.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
    let margin = 1e-9 * diag;
    for (d2, j) in order {
        let r2 = poly
            .faces
            .iter()
            .flat_map(|f| f.1.iter())
            .map(|&v| {
                let d = sub(poly.verts[v].0, s);
                dot(d, d)
            })
            .fold(0.0, f64::max);
        if d2 > 4.0 * r2 * (1.0 + 1e-9) {
            break;
        }
        clip(&mut poly, seeds, i, j, margin)?;
    }
    Ok(poly)
}

/// Clips the cell polygon of seed `i` by the half-space nearer to `i` than to `j`.
fn clip(
    poly: &mut Poly,
    seeds: &[[f64; 3]],
    i: usize,
    j: u32,
    margin: f64,
) -> Result<(), Degenerate> {
    let (nn, d) = bisector(seeds[i], seeds[j as usize]);
    let len = dot(nn, nn).sqrt();
    let g: Vec<f64> = poly
        .verts
        .iter()
        .map(|(p, _)| (dot(nn, *p) - d) / len)
        .collect();
    let used: Vec<usize> = {
        let mut u: Vec<usize> = poly
            .faces
            .iter()
            .flat_map(|f| f.1.iter().copied())
            .collect();
        u.sort_unstable();
        u.dedup();
        u
    };
    if used.iter().all(|&v| g[v] < -margin) {
        return Ok(());
    }
    if used.iter().any(|&v| g[v].abs() <= margin) {
        return Err(Degenerate(format!(
            "a Voronoi vertex of seed {} lies on the bisector with seed {} (seeds in special \
             position)",
            i + 1,
            j + 1
        )));
    }
    if used.iter().all(|&v| g[v] > 0.0) {
        return Err(Degenerate(format!("seed {} has an empty cell", i + 1)));
    }
    let mut cut_at: FxHashMap<(usize, usize), usize> = FxHashMap::default();
    let mut new_faces = Vec::with_capacity(poly.faces.len() + 1);
    let mut new_ring: Vec<usize> = Vec::new();
    for (label, ring) in &poly.faces {
        let m = ring.len();
        let mut out = Vec::with_capacity(m + 1);
        for t in 0..m {
            let (u, v) = (ring[t], ring[(t + 1) % m]);
            let (iu, iv) = (g[u] < 0.0, g[v] < 0.0);
            if iu {
                out.push(u);
            }
            if iu != iv {
                let key = (u.min(v), u.max(v));
                let x = match cut_at.get(&key) {
                    Some(&x) => x,
                    None => {
                        let (pu, lu) = poly.verts[u];
                        let (pv, lv) = poly.verts[v];
                        let tt = g[u] / (g[u] - g[v]);
                        let p = [
                            pu[0] + tt * (pv[0] - pu[0]),
                            pu[1] + tt * (pv[1] - pu[1]),
                            pu[2] + tt * (pv[2] - pu[2]),
                        ];
                        let common: Vec<u32> =
                            lu.iter().copied().filter(|x| lv.contains(x)).collect();
                        if common.len() != 2 {
                            return Err(Degenerate(format!(
                                "the cell of seed {} has an edge without two faces",
                                i + 1
                            )));
                        }
                        poly.verts.push((p, [common[0], common[1], j]));
                        let x = poly.verts.len() - 1;
                        cut_at.insert(key, x);
                        new_ring.push(x);
                        x
                    }
                };
                out.push(x);
            }
        }
        if out.len() >= 3 {
            new_faces.push((*label, out));
        }
    }
    // order the new face's vertices counter-clockwise seen from outside (along nn)
    if new_ring.len() >= 3 {
        let c = new_ring.iter().fold([0.0; 3], |a, &v| {
            let p = poly.verts[v].0;
            [a[0] + p[0], a[1] + p[1], a[2] + p[2]]
        });
        let k = new_ring.len() as f64;
        let c = [c[0] / k, c[1] / k, c[2] / k];
        let u = {
            let a = if nn[0].abs() < 0.9 * len {
                [1.0, 0.0, 0.0]
            } else {
                [0.0, 1.0, 0.0]
            };
            cross(nn, a)
        };
        let w = cross(nn, u);
        let mut ang: Vec<(f64, usize)> = new_ring
            .iter()
            .map(|&v| {
                let dp = sub(poly.verts[v].0, c);
                (dot(dp, w).atan2(dot(dp, u)), v)
            })
            .collect();
        ang.sort_by(|a, b| a.0.total_cmp(&b.0));
        new_faces.push((j, ang.into_iter().map(|a| a.1).collect()));
    }
    poly.faces = new_faces;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn two_seeds_split_the_box_at_the_bisector() {
        let d = Diagram::build(
            vec![[2.0, 5.0, 5.0], [8.0, 5.0, 5.0]],
            [0.0; 3],
            [10.0; 3],
            snap_step(10.0),
        )
        .unwrap();
        assert_eq!(d.faces.len(), 1);
        let ((i, j), ring) = &d.faces[0];
        assert_eq!((*i, *j), (0, 1));
        assert_eq!(ring.len(), 4);
        for &v in ring {
            assert_eq!(d.vpos[v as usize][0], 5.0);
        }
        // four edges on the bisector face plus the box's
        assert!(d.edges.len() >= 4);
    }

    #[test]
    fn special_position_is_detected() {
        // four seeds on a circle: the four cells meet along one line
        let s = vec![
            [3.0, 3.0, 5.0],
            [7.0, 3.0, 5.0],
            [3.0, 7.0, 5.0],
            [7.0, 7.0, 5.0],
        ];
        assert!(Diagram::build(s, [0.0; 3], [10.0; 3], snap_step(10.0)).is_err());
    }

    #[test]
    fn exact_nearer() {
        let a = [0.0, 0.0, 0.0];
        let b = [2.0, 0.0, 0.0];
        assert_eq!(nearer(a, b, [1.0, 7.0, 3.0]), Sign::Zero);
        assert_eq!(nearer(a, b, [0.999_999_999_999, 7.0, 3.0]), Sign::Negative);
        assert_eq!(nearer(a, b, [1.000_000_000_001, 7.0, 3.0]), Sign::Positive);
    }
}
