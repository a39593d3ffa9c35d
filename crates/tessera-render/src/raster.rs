//! Z-buffer rasterization into a depth buffer and a triangle-id buffer.
//!
//! **What it does.** Every triangle of every object is projected with a [`Fit`] into sample
//! space, set up in fixed point (8 sub-sample bits), binned into horizontal bands of
//! [`BAND_ROWS`] rows, and filled band by band (bands in parallel) into a depth buffer (`f32`,
//! smaller = nearer) and a buffer of global triangle ids ([`NO_TRIANGLE`] where nothing is).
//! Per triangle it also records a [`TriInfo`]: camera-space face normal, screen depth gradient
//! and object index, used by shading and outline detection.
//!
//! **Invariants.** Coverage uses exact integer edge functions with a top-left fill rule, so
//! triangles sharing an edge leave no cracks and never both cover a sample on it. Bins are
//! filled in triangle order and each band is filled by one thread in that order; with the strict
//! depth test (`<`, first triangle wins a tie) the output is identical for any thread count.
//! Both windings are drawn (two-sided). Coordinates must be finite (checked by the caller).
//!
//! **Complexity.** O(V + T + S) work for V vertices, T triangles and S covered samples (plus
//! duplicates of triangles spanning several bands); O(W·H + T) memory. Triangles that cover no
//! sample centre are rejected in setup and never binned, which keeps dense meshes (many
//! sub-pixel triangles) cheap.

use rayon::prelude::*;

use crate::scene::SceneObject;
use crate::view::Fit;

/// Sample rows per band (the unit of parallel work).
pub const BAND_ROWS: u32 = 16;

/// Id-buffer value where no triangle covers the sample.
pub const NO_TRIANGLE: u32 = u32::MAX;

/// Triangles per setup chunk (the unit of parallel setup; fixed so bins are deterministic).
const CHUNK: usize = 1 << 15;

/// Sub-sample bits of the fixed-point coordinates.
const SUB_BITS: u32 = 8;
const SUB: i64 = 1 << SUB_BITS;
const HALF: i64 = SUB / 2;

/// Per-triangle data for shading and outlines. Only filled in for triangles that cover a
/// sample (the only ids that can appear in [`Buffers::id`]); the others keep the default.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct TriInfo {
    /// Unit face normal in camera space (right, up, toward the eye), from the triangle's
    /// winding; zero for degenerate triangles.
    pub normal: [f32; 3],
    /// Depth change per sample to the right (sample units).
    pub dzdx: f32,
    /// Depth change per sample downward (sample units).
    pub dzdy: f32,
    /// Index of the triangle's object in the scene.
    pub object: u32,
}

/// The rasterized scene: depth and triangle id per sample, plus per-triangle info.
#[derive(Clone, Debug)]
pub struct Buffers {
    /// Width in samples.
    pub width: u32,
    /// Height in samples.
    pub height: u32,
    /// Depth per sample, row-major, in samples from the nearest vertex; `+inf` where empty.
    pub depth: Vec<f32>,
    /// Global triangle id per sample (objects' triangles numbered consecutively in scene
    /// order), or [`NO_TRIANGLE`].
    pub id: Vec<u32>,
    /// Info per global triangle id (meaningful for the ids present in `id`).
    pub info: Vec<TriInfo>,
}

#[derive(Clone, Copy, Debug)]
struct ScreenVertex {
    x: i32,
    y: i32,
    z: f32,
}

/// A set-up triangle, positive area, with its sample bounding box (inclusive).
#[derive(Clone, Copy, Debug)]
struct Setup {
    v: [[i32; 2]; 3],
    z: [f32; 3],
    id: u32,
    x0: u16,
    x1: u16,
    y0: u16,
    y1: u16,
}

/// Rasterizes `objects` (already validated: finite, indices in range) on the grid of `fit`.
pub fn rasterize(objects: &[SceneObject<'_>], fit: &Fit) -> Buffers {
    let (w, h) = (fit.width, fit.height);
    let n_bands = h.div_ceil(BAND_ROWS) as usize;

    // 1. Vertices to fixed-point sample space.
    let limit = f64::from(1u32 << 28);
    let screen: Vec<Vec<ScreenVertex>> = objects
        .iter()
        .map(|o| {
            o.mesh
                .positions
                .par_iter()
                .map(|p| {
                    let s =
                        fit.to_screen([p[0] + o.offset[0], p[1] + o.offset[1], p[2] + o.offset[2]]);
                    ScreenVertex {
                        x: round_i32((s[0] * SUB as f64).clamp(-limit, limit)),
                        y: round_i32((s[1] * SUB as f64).clamp(-limit, limit)),
                        z: s[2] as f32,
                    }
                })
                .collect()
        })
        .collect();

    // 2. Setup and binning, in fixed chunks of consecutive global triangle ids. Info is only
    //    computed for triangles that cover a sample (no other id can reach the buffers).
    let mut starts = Vec::with_capacity(objects.len() + 1);
    starts.push(0usize);
    for o in objects {
        starts.push(starts[starts.len() - 1] + o.mesh.triangles.len());
    }
    let total = starts[objects.len()];
    let mut info = vec![TriInfo::default(); total];
    let results: Vec<Vec<Vec<Setup>>> = info
        .par_chunks_mut(CHUNK)
        .enumerate()
        .map(|(chunk, out)| {
            let g0 = chunk * CHUNK;
            let g1 = g0 + out.len();
            let mut bins: Vec<Vec<Setup>> = vec![Vec::new(); n_bands];
            let mut oi = starts.partition_point(|&s| s <= g0).saturating_sub(1);
            let mut g = g0;
            while g < g1 {
                while starts[oi + 1] <= g {
                    oi += 1;
                }
                let o = &objects[oi];
                let sv = &screen[oi];
                let cull = o.closed;
                let end = starts[oi + 1].min(g1);
                let local = g - starts[oi]..end - starts[oi];
                for (k, t) in o.mesh.triangles[local].iter().enumerate() {
                    let gid = g + k;
                    let [a, b, c] = [sv[t[0] as usize], sv[t[1] as usize], sv[t[2] as usize]];
                    let Some(setup) = setup(a, b, c, gid as u32, w, h, cull) else {
                        continue;
                    };
                    let p = &o.mesh.positions;
                    let n = face_normal(p[t[0] as usize], p[t[1] as usize], p[t[2] as usize]);
                    out[gid - g0] = tri_info(fit.camera.direction(n), a, b, c, oi);
                    let b0 = u32::from(setup.y0) / BAND_ROWS;
                    let b1 = u32::from(setup.y1) / BAND_ROWS;
                    for band in b0..=b1 {
                        bins[band as usize].push(setup);
                    }
                }
                g = end;
            }
            bins
        })
        .collect();

    // 3. Fill bands in parallel; each band walks the chunks in order.
    let band_len = (BAND_ROWS * w) as usize;
    let mut depth = vec![f32::INFINITY; (w as usize) * (h as usize)];
    let mut id = vec![NO_TRIANGLE; (w as usize) * (h as usize)];
    depth
        .par_chunks_mut(band_len)
        .zip(id.par_chunks_mut(band_len))
        .enumerate()
        .for_each(|(band, (d, ids))| {
            let y_lo = band as i32 * BAND_ROWS as i32;
            let y_hi = y_lo + (d.len() / w as usize) as i32 - 1;
            for bins in &results {
                for s in &bins[band] {
                    fill(s, y_lo, y_hi, w as usize, d, ids);
                }
            }
        });

    Buffers {
        width: w,
        height: h,
        depth,
        id,
        info,
    }
}

/// Rounds half away from zero (no libm call on baseline x86-64).
#[inline]
fn round_i32(v: f64) -> i32 {
    (v + if v >= 0.0 { 0.5 } else { -0.5 }) as i32
}

fn face_normal(a: [f64; 3], b: [f64; 3], c: [f64; 3]) -> [f64; 3] {
    let u = [b[0] - a[0], b[1] - a[1], b[2] - a[2]];
    let v = [c[0] - a[0], c[1] - a[1], c[2] - a[2]];
    let n = [
        u[1] * v[2] - u[2] * v[1],
        u[2] * v[0] - u[0] * v[2],
        u[0] * v[1] - u[1] * v[0],
    ];
    let l = (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt();
    if l > 0.0 && l.is_finite() {
        [n[0] / l, n[1] / l, n[2] / l]
    } else {
        [0.0; 3]
    }
}

fn tri_info(
    n: [f64; 3],
    a: ScreenVertex,
    b: ScreenVertex,
    c: ScreenVertex,
    object: usize,
) -> TriInfo {
    let f = |v: i32| f64::from(v) / SUB as f64;
    let (e1x, e1y, e1z) = (f(b.x - a.x), f(b.y - a.y), f64::from(b.z - a.z));
    let (e2x, e2y, e2z) = (f(c.x - a.x), f(c.y - a.y), f64::from(c.z - a.z));
    let den = e1x * e2y - e2x * e1y;
    let (dzdx, dzdy) = if den != 0.0 {
        let gx = (e1z * e2y - e2z * e1y) / den;
        let gy = (e2z * e1x - e1z * e2x) / den;
        // Slivers seen edge-on have huge gradients; cap them (they only feed outline tests).
        (gx.clamp(-1e4, 1e4) as f32, gy.clamp(-1e4, 1e4) as f32)
    } else {
        (0.0, 0.0)
    };
    TriInfo {
        normal: [n[0] as f32, n[1] as f32, n[2] as f32],
        dzdx,
        dzdy,
        object: object as u32,
    }
}

#[inline]
fn edge(a: [i64; 2], b: [i64; 2], p: [i64; 2]) -> i64 {
    (b[0] - a[0]) * (p[1] - a[1]) - (b[1] - a[1]) * (p[0] - a[0])
}

/// Sets up a triangle: positive orientation and the samples its bounding box touches, or
/// `None` if it covers no sample centre of the grid for certain (zero area, off-grid, or a
/// bounding box between sample centres) or, with `cull_back`, if it faces away from the eye.
fn setup(
    a: ScreenVertex,
    b: ScreenVertex,
    c: ScreenVertex,
    id: u32,
    w: u32,
    h: u32,
    cull_back: bool,
) -> Option<Setup> {
    let (mut pb, mut pc) = (b, c);
    let p = |v: ScreenVertex| [i64::from(v.x), i64::from(v.y)];
    let area = edge(p(a), p(b), p(c));
    // Screen y grows downward, so a counter-clockwise (front-facing) triangle has a
    // negative edge function here.
    if area == 0 || (cull_back && area > 0) {
        return None;
    }
    if area < 0 {
        std::mem::swap(&mut pb, &mut pc);
    }
    let xs = [a.x, pb.x, pc.x].map(i64::from);
    let ys = [a.y, pb.y, pc.y].map(i64::from);
    let lo_x = xs.iter().copied().min().unwrap_or(0);
    let hi_x = xs.iter().copied().max().unwrap_or(0);
    let lo_y = ys.iter().copied().min().unwrap_or(0);
    let hi_y = ys.iter().copied().max().unwrap_or(0);
    // Sample centres at (i + 1/2): first centre >= lo, last centre <= hi.
    let x0 = (lo_x - HALF + SUB - 1).div_euclid(SUB).max(0);
    let x1 = (hi_x - HALF).div_euclid(SUB).min(i64::from(w) - 1);
    let y0 = (lo_y - HALF + SUB - 1).div_euclid(SUB).max(0);
    let y1 = (hi_y - HALF).div_euclid(SUB).min(i64::from(h) - 1);
    if x0 > x1 || y0 > y1 {
        return None;
    }
    Some(Setup {
        v: [[a.x, a.y], [pb.x, pb.y], [pc.x, pc.y]],
        z: [a.z, pb.z, pc.z],
        id,
        // In 0..=65535: sides are at most MAX_SIDE × 4 = 65536 samples.
        x0: x0 as u16,
        x1: x1 as u16,
        y0: y0 as u16,
        y1: y1 as u16,
    })
}

/// True when the directed edge a→b owns samples exactly on it (top-left rule). For any
/// non-zero edge exactly one of a→b and b→a owns, so shared edges are covered exactly once.
#[inline]
fn owns(a: [i64; 2], b: [i64; 2]) -> bool {
    let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
    dy > 0 || (dy == 0 && dx < 0)
}

/// Fills the rows `y_lo..=y_hi` of a set-up triangle into a band's buffers.
fn fill(s: &Setup, y_lo: i32, y_hi: i32, w: usize, depth: &mut [f32], ids: &mut [u32]) {
    let (x0, x1) = (i32::from(s.x0), i32::from(s.x1));
    let ys = i32::from(s.y0).max(y_lo);
    let ye = i32::from(s.y1).min(y_hi);
    if ys > ye {
        return;
    }
    let v = s.v.map(|q| [i64::from(q[0]), i64::from(q[1])]);
    let area = edge(v[0], v[1], v[2]);
    // Edge k is opposite vertex k; its function is vertex k's barycentric weight × area.
    let ends = [(v[1], v[2]), (v[2], v[0]), (v[0], v[1])];
    let start = [i64::from(x0) * SUB + HALF, i64::from(ys) * SUB + HALF];
    let mut row = [0i64; 3];
    let mut step_x = [0i64; 3];
    let mut step_y = [0i64; 3];
    for k in 0..3 {
        let (a, b) = ends[k];
        let bias = if owns(a, b) { 0 } else { -1 };
        row[k] = edge(a, b, start) + bias;
        step_x[k] = -(b[1] - a[1]) * SUB;
        step_y[k] = (b[0] - a[0]) * SUB;
    }
    let inv = 1.0 / area as f64;
    let kb = ((f64::from(s.z[1]) - f64::from(s.z[0])) * inv) as f32;
    let kc = ((f64::from(s.z[2]) - f64::from(s.z[0])) * inv) as f32;
    let za = s.z[0];
    let zmin = s.z[0].min(s.z[1]).min(s.z[2]);
    let zmax = s.z[0].max(s.z[1]).max(s.z[2]);
    let last = i64::from(x1 - x0);
    let mut plot = |j: usize, e1: i64, e2: i64| {
        let z = (za + e1 as f32 * kb + e2 as f32 * kc).clamp(zmin, zmax);
        if z < depth[j] {
            depth[j] = z;
            ids[j] = s.id;
        }
    };
    for y in ys..=ye {
        let base = (y - y_lo) as usize * w + x0 as usize;
        if last < 4 {
            // Narrow boxes (most triangles of dense meshes): test each sample.
            let mut e = row;
            for i in 0..=last as usize {
                if (e[0] | e[1] | e[2]) >= 0 {
                    plot(base + i, e[1], e[2]);
                }
                e[0] += step_x[0];
                e[1] += step_x[1];
                e[2] += step_x[2];
            }
        } else {
            // The exact span of samples i (from x0) with all three edge functions >= 0:
            // e + i·step >= 0 is i >= ceil(-e/step) for step > 0 and i <= floor(e/-step) for
            // step < 0. Long thin triangles (cap fans) cost their covered samples, not their box.
            let (mut lo, mut hi) = (0i64, last);
            for k in 0..3 {
                let (e, st) = (row[k], step_x[k]);
                if st > 0 {
                    lo = lo.max((-e).div_euclid(st) + i64::from((-e).rem_euclid(st) != 0));
                } else if st < 0 {
                    hi = hi.min(e.div_euclid(-st));
                } else if e < 0 {
                    hi = -1;
                }
            }
            if lo <= hi {
                let mut e1 = row[1] + lo * step_x[1];
                let mut e2 = row[2] + lo * step_x[2];
                for i in lo..=hi {
                    plot(base + i as usize, e1, e2);
                    e1 += step_x[1];
                    e2 += step_x[2];
                }
            }
        }
        row[0] += step_y[0];
        row[1] += step_y[1];
        row[2] += step_y[2];
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sv(x: f64, y: f64) -> ScreenVertex {
        ScreenVertex {
            x: (x * SUB as f64) as i32,
            y: (y * SUB as f64) as i32,
            z: 1.0,
        }
    }

    fn coverage(tris: &[[ScreenVertex; 3]], w: u32, h: u32) -> Vec<u32> {
        let mut d = vec![f32::INFINITY; (w * h) as usize];
        let mut ids = vec![NO_TRIANGLE; (w * h) as usize];
        let mut count = vec![0u32; (w * h) as usize];
        for (i, t) in tris.iter().enumerate() {
            if let Some(s) = setup(t[0], t[1], t[2], i as u32, w, h, false) {
                d.iter_mut().for_each(|z| *z = f32::INFINITY);
                ids.iter_mut().for_each(|z| *z = NO_TRIANGLE);
                fill(&s, 0, h as i32 - 1, w as usize, &mut d, &mut ids);
                for (c, id) in count.iter_mut().zip(&ids) {
                    if *id != NO_TRIANGLE {
                        *c += 1;
                    }
                }
            }
        }
        count
    }

    #[test]
    fn shared_edges_cover_each_sample_exactly_once() {
        // A fan of triangles around a centre with vertices exactly on sample centres, on
        // sample boundaries and in between: every sample inside the square is covered once.
        let c = sv(8.5, 8.5);
        let ring = [
            sv(0.0, 0.0),
            sv(8.5, 0.0),
            sv(16.0, 0.0),
            sv(16.0, 7.25),
            sv(16.0, 16.0),
            sv(3.5, 16.0),
            sv(0.0, 16.0),
            sv(0.0, 9.0),
        ];
        let mut tris = Vec::new();
        for i in 0..ring.len() {
            let (a, b) = (ring[i], ring[(i + 1) % ring.len()]);
            // Alternate windings: two-sided drawing must not depend on them.
            if i % 2 == 0 {
                tris.push([c, a, b]);
            } else {
                tris.push([c, b, a]);
            }
        }
        let count = coverage(&tris, 16, 16);
        assert!(count.iter().all(|&n| n == 1), "{count:?}");
    }

    #[test]
    fn spans_match_brute_force_point_in_triangle() {
        // Thin fan triangles of all orientations, as in cap discs: span filling must cover
        // exactly the samples whose centre is strictly inside (or on an owned edge).
        let (w, h) = (64u32, 64u32);
        let c = sv(32.3, 31.7);
        for k in 0..48 {
            let t0 = k as f64 * std::f64::consts::TAU / 48.0;
            let t1 = t0 + 0.07;
            let a = sv(32.3 + 30.0 * t0.cos(), 31.7 + 30.0 * t0.sin());
            let b = sv(32.3 + 30.0 * t1.cos(), 31.7 + 30.0 * t1.sin());
            let Some(s) = setup(c, a, b, 0, w, h, false) else {
                continue;
            };
            let mut d = vec![f32::INFINITY; (w * h) as usize];
            let mut ids = vec![NO_TRIANGLE; (w * h) as usize];
            fill(&s, 0, h as i32 - 1, w as usize, &mut d, &mut ids);
            let v = s.v.map(|q| [i64::from(q[0]), i64::from(q[1])]);
            for y in 0..h as i64 {
                for x in 0..w as i64 {
                    let p = [x * SUB + HALF, y * SUB + HALF];
                    let inside =
                        [(v[1], v[2]), (v[2], v[0]), (v[0], v[1])]
                            .iter()
                            .all(|&(a, b)| {
                                let e = edge(a, b, p);
                                e > 0 || (e == 0 && owns(a, b))
                            });
                    let drawn = ids[(y * w as i64 + x) as usize] != NO_TRIANGLE;
                    assert_eq!(inside, drawn, "fan {k} sample ({x}, {y})");
                }
            }
        }
    }

    #[test]
    fn sliver_between_sample_centres_is_rejected() {
        let t = [sv(0.6, 0.6), sv(9.7, 0.9), sv(0.7, 0.95)];
        assert!(setup(t[0], t[1], t[2], 0, 16, 16, false).is_none());
        let degenerate = [sv(1.0, 1.0), sv(5.0, 5.0), sv(9.0, 9.0)];
        assert!(setup(
            degenerate[0],
            degenerate[1],
            degenerate[2],
            0,
            16,
            16,
            false
        )
        .is_none());
    }

    #[test]
    fn depth_is_interpolated_and_nearest_wins() {
        let mut a = sv(0.0, 0.0);
        let mut b = sv(8.0, 0.0);
        let mut c = sv(0.0, 8.0);
        a.z = 0.0;
        b.z = 8.0;
        c.z = 0.0;
        let s = setup(a, b, c, 7, 8, 8, false).unwrap();
        let mut d = vec![f32::INFINITY; 64];
        let mut ids = vec![NO_TRIANGLE; 64];
        fill(&s, 0, 7, 8, &mut d, &mut ids);
        // Sample (2, 1) has centre x = 2.5, so z = 2.5.
        assert!((d[8 + 2] - 2.5).abs() < 1e-4);
        assert_eq!(ids[8 + 2], 7);
        // A nearer constant-depth triangle over it takes the samples; a farther one does not.
        let (mut a2, mut b2, mut c2) = (a, b, c);
        a2.z = 1.0;
        b2.z = 1.0;
        c2.z = 1.0;
        let near = setup(a2, b2, c2, 9, 8, 8, false).unwrap();
        fill(&near, 0, 7, 8, &mut d, &mut ids);
        assert_eq!(ids[8 + 2], 9);
        assert_eq!(ids[0], 7, "depth 0.5 < 1 stays");
    }
}
