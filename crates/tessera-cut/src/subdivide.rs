//! Model-side refinement before a curved cut: triangles near a curved surface are bisected
//! until no edge near it is longer than the chord length `L = √(8·tol/κ)` (κ the surface's
//! curvature bound), so that
//! - the cut boundary, a polyline of chords between cut vertices on the surface, deviates from
//!   the true surface by at most `κL²/8 = tol`;
//! - the surface cannot pass through a triangle without crossing one of its edges by more than
//!   the tolerance (a sphere poking through the middle of a big cube face is seen).
//!
//! A triangle is *near* when one of its corners is within its longest edge of the surface
//! (distances are lower bounds, so this never misses). Its longest edge is marked; every
//! triangle holding marked edges is split at their midpoints (longest marked edge first,
//! recursively), which keeps the mesh conforming: a marked edge is split in both of its
//! triangles at the same midpoint. Midpoints lie on the original triangles, so the surface,
//! its volume and its closedness are unchanged; faces keep their provenance and tags.
//!
//! A [`Focus`] refines finer around given points (where two cross-section loops crossed in
//! the cap's chart: walls closer to each other than the chords' sagitta).
//!
//! Complexity: O(n) per pass (parallel test), a pass per halving of the longest near edge;
//! output size bounded by `max_triangles` (an error beyond, naming the tolerance).

use crate::curved::CurvedFamily;
use crate::origin::OriginCode;
use crate::CutError;
use rayon::prelude::*;
use rustc_hash::FxHashMap;
use tessera_mesh::Mesh;

fn d2(a: [f64; 3], b: [f64; 3]) -> f64 {
    (a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)
}

pub use crate::geometry::chord_length;

/// Refines `mesh` near the surfaces of `fam` so no near edge exceeds `max_edge`.
/// Returns `None` when nothing needed splitting.
#[cfg(test)]
pub(crate) fn refine_near(
    mesh: &Mesh,
    origins: Option<&[OriginCode]>,
    fam: &CurvedFamily,
    max_edge: f64,
    max_triangles: usize,
) -> Result<Option<(Mesh, Vec<OriginCode>)>, CutError> {
    refine_near_focused(
        mesh,
        origins,
        fam,
        max_edge,
        &Focus::default(),
        max_triangles,
    )
}

/// Places where the refinement goes finer: triangles near the surface whose bounding box,
/// grown by `radius`, holds one of `points` are refined to `max_edge` (where two cross-section
/// loops came closer than their chords could tell apart).
#[derive(Clone, Debug, Default)]
pub(crate) struct Focus {
    pub points: Vec<[f64; 3]>,
    pub radius: f64,
    pub max_edge: f64,
}

/// [`refine_near`], finer at the `focus` points. O(n) expected extra per pass (the focus
/// points hashed by cells of the radius).
pub(crate) fn refine_near_focused(
    mesh: &Mesh,
    origins: Option<&[OriginCode]>,
    fam: &CurvedFamily,
    max_edge: f64,
    focus: &Focus,
    max_triangles: usize,
) -> Result<Option<(Mesh, Vec<OriginCode>)>, CutError> {
    if !(max_edge.is_finite() && max_edge > 0.0) {
        return Ok(None);
    }
    let me2 = max_edge * max_edge;
    let focused = !focus.points.is_empty() && focus.max_edge > 0.0 && focus.max_edge < max_edge;
    let fe2 = focus.max_edge * focus.max_edge;
    // a triangle is in focus when its bounding box, grown by the radius, holds a focus point
    // (a big face passing by a focus point is refined where it passes, corners far or not)
    // focus points hashed by cells of the radius (a triangle's grown box is looked up cell
    // by cell; a box over many cells, rare, tests every point)
    let r = focus.radius.max(1e-300);
    let key = |x: f64| (x / r).floor() as i64;
    let mut cells: FxHashMap<(i64, i64, i64), Vec<u32>> = FxHashMap::default();
    if focused {
        for (i, q) in focus.points.iter().enumerate() {
            cells
                .entry((key(q[0]), key(q[1]), key(q[2])))
                .or_default()
                .push(i as u32);
        }
    }
    let limit2 = |c: &[[f64; 3]; 3]| -> f64 {
        if !focused {
            return me2;
        }
        let lo: [f64; 3] = std::array::from_fn(|k| c[0][k].min(c[1][k]).min(c[2][k]) - r);
        let hi: [f64; 3] = std::array::from_fn(|k| c[0][k].max(c[1][k]).max(c[2][k]) + r);
        let inside = |q: &[f64; 3]| (0..3).all(|k| q[k] >= lo[k] && q[k] <= hi[k]);
        let (k0, k1) = (lo.map(key), hi.map(key));
        let n = (k1[0] - k0[0] + 1) * (k1[1] - k0[1] + 1) * (k1[2] - k0[2] + 1);
        let hit = if n > 512 {
            focus.points.iter().any(inside)
        } else {
            (k0[0]..=k1[0]).any(|x| {
                (k0[1]..=k1[1]).any(|y| {
                    (k0[2]..=k1[2]).any(|z| {
                        cells
                            .get(&(x, y, z))
                            .is_some_and(|is| is.iter().any(|&i| inside(&focus.points[i as usize])))
                    })
                })
            })
        };
        if hit {
            fe2
        } else {
            me2
        }
    };
    let mut cur: Option<(Mesh, Vec<OriginCode>)> = None;
    loop {
        let (pos, tris) = match &cur {
            Some((m, _)) => (&m.positions, &m.triangles),
            None => (&mesh.positions, &mesh.triangles),
        };
        let near: Vec<f64> = pos
            .par_iter()
            .with_min_len(4096)
            .map(|p| fam.nearest_distance(*p))
            .collect();
        let mut marked: Vec<(u32, u32)> = tris
            .par_iter()
            .with_min_len(4096)
            .filter_map(|t| {
                let c = [pos[t[0] as usize], pos[t[1] as usize], pos[t[2] as usize]];
                let l = [d2(c[0], c[1]), d2(c[1], c[2]), d2(c[2], c[0])];
                let k = (0..3).max_by(|&i, &j| l[i].total_cmp(&l[j])).unwrap_or(0);
                if l[k] <= fe2.min(me2) || l[k] <= limit2(&c) {
                    return None;
                }
                let d = near[t[0] as usize]
                    .min(near[t[1] as usize])
                    .min(near[t[2] as usize]);
                if d * d > l[k] {
                    return None;
                }
                let (a, b) = (t[k], t[(k + 1) % 3]);
                Some((a.min(b), a.max(b)))
            })
            .collect();
        if marked.is_empty() {
            return Ok(cur);
        }
        marked.sort_unstable();
        marked.dedup();
        if tris.len() + 2 * marked.len() > max_triangles {
            // named by the caller (set and surface); the count is what this pass would make
            return Err(CutError::RefinementLimit {
                set: 0,
                surface: 0,
                part: "model near the surface",
                triangles: tris.len() + 2 * marked.len(),
                limit: max_triangles,
                chord_tolerance: f64::NAN,
            });
        }
        let n_tris = tris.len();
        // From here on the working copy is edited in place: made once (the result owns it),
        // then positions grow and faces are rebuilt pass after pass, no per-pass copies.
        let (work, work_orig) = cur.get_or_insert_with(|| {
            let o = match origins {
                Some(o) => o.to_vec(),
                None => (0..n_tris as u32)
                    .map(|f| {
                        OriginCode::pack(crate::origin::FaceOrigin::Surface { source_face: f })
                    })
                    .collect(),
            };
            (mesh.clone(), o)
        });
        let new_pos = &mut work.positions;
        let mut mid: FxHashMap<(u32, u32), u32> = FxHashMap::default();
        mid.reserve(marked.len());
        for &(a, b) in &marked {
            let (pa, pb) = (new_pos[a as usize], new_pos[b as usize]);
            let m = [
                0.5 * (pa[0] + pb[0]),
                0.5 * (pa[1] + pb[1]),
                0.5 * (pa[2] + pb[2]),
            ];
            if new_pos.len() >= u32::MAX as usize - 1 {
                return Err(CutError::TooLarge("too many vertices".into()));
            }
            mid.insert((a, b), new_pos.len() as u32);
            new_pos.push(m);
        }
        let new_pos = &work.positions;
        let tris = std::mem::take(&mut work.triangles);
        let src_orig = std::mem::take(work_orig);
        let src_tags = work.face_tags.take();
        let src_tags = src_tags.as_ref();
        let mut out_t: Vec<[u32; 3]> = Vec::with_capacity(tris.len() + 2 * marked.len());
        let mut out_o: Vec<OriginCode> = Vec::with_capacity(out_t.capacity());
        let mut out_g: Option<Vec<u32>> = src_tags.map(|_| Vec::with_capacity(out_t.capacity()));
        let mut stack: Vec<[u32; 3]> = Vec::new();
        for (f, t) in tris.iter().enumerate() {
            stack.clear();
            stack.push(*t);
            let before = out_t.len();
            while let Some(t) = stack.pop() {
                // the longest marked edge (ties by midpoint position: deterministic geometry)
                let mut best: Option<(f64, [f64; 3], usize, u32)> = None;
                for k in 0..3 {
                    let (a, b) = (t[k], t[(k + 1) % 3]);
                    if let Some(&m) = mid.get(&(a.min(b), a.max(b))) {
                        let l = d2(new_pos[a as usize], new_pos[b as usize]);
                        let mp = new_pos[m as usize];
                        let better = match best {
                            None => true,
                            Some((bl, bp, _, _)) => {
                                l > bl
                                    || (l == bl
                                        && (mp[0], mp[1], mp[2])
                                            .partial_cmp(&(bp[0], bp[1], bp[2]))
                                            == Some(std::cmp::Ordering::Less))
                            }
                        };
                        if better {
                            best = Some((l, mp, k, m));
                        }
                    }
                }
                match best {
                    None => out_t.push(t),
                    Some((_, _, k, m)) => {
                        let (a, b, c) = (t[k], t[(k + 1) % 3], t[(k + 2) % 3]);
                        stack.push([a, m, c]);
                        stack.push([m, b, c]);
                    }
                }
            }
            for _ in before..out_t.len() {
                out_o.push(src_orig[f]);
                if let (Some(g), Some(s)) = (out_g.as_mut(), src_tags) {
                    g.push(s[f]);
                }
            }
        }
        work.triangles = out_t;
        work.face_tags = out_g;
        *work_orig = out_o;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cube_face_refined_near_sphere_and_stays_closed() {
        let cube = tessera_mesh::demo::cube(20.0);
        let b = cube.bbox();
        let c = [
            0.5 * (b.min[0] + b.max[0]),
            0.5 * (b.min[1] + b.max[1]),
            b.max[2],
        ];
        let fam = CurvedFamily::spheres(c, vec![4.0]).unwrap();
        let (m, o) = refine_near(&cube, None, &fam, 1.0, 1_000_000)
            .unwrap()
            .unwrap();
        assert!(m.triangles.len() > 100);
        assert_eq!(o.len(), m.triangles.len());
        assert!(tessera_mesh::topology::check_closed(&m).is_ok());
        assert!((m.volume() - cube.volume()).abs() < 1e-9 * cube.volume());
        // far from the sphere nothing is split: the bottom face keeps big triangles
        let big = m
            .triangles
            .iter()
            .filter(|t| {
                let p = m.positions[t[0] as usize];
                p[2] == b.min[2]
                    && m.positions[t[1] as usize][2] == b.min[2]
                    && m.positions[t[2] as usize][2] == b.min[2]
            })
            .count();
        assert!(big <= 8, "{big}");
        let fam_far = CurvedFamily::spheres([100.0, 100.0, 100.0], vec![1.0]).unwrap();
        assert!(refine_near(&cube, None, &fam_far, 1.0, 1_000_000)
            .unwrap()
            .is_none());
    }
}
