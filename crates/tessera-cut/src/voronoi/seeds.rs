//! Seed placement for Voronoi sets, and the volume moments Lloyd relaxation needs.
//!
//! - Inside (by volume): vertical lines at random `(x, y)` are crossed with the mesh in one
//!   pass over the triangles (lines binned on a grid); each line's inside intervals come from
//!   the crossings' parity (a line grazing an edge is dropped); a seed is a uniform point of
//!   the inside length of a line chosen with probability ∝ that length. O(n + lines).
//! - Surface (by area): a random triangle (∝ area), a uniform point of it. O(n + count).
//! - Density: candidates are kept with probability `exp(−distance / falloff)` to the point
//!   or axis.
//! - Lloyd: a cell's centroid in the solid from its closed piece (divergence theorem).
//!
//! Deterministic for a given random seed (a small xorshift generator, no global state).
//! Failure: a solid with no measurable inside (all lines graze) gives an error message.

use super::{Placement, VoronoiSpec};
use crate::engine::Work;
use tessera_mesh::Mesh;

/// A small deterministic generator (xorshift64*).
pub struct Rng(u64);

impl Rng {
    /// A generator from a seed.
    pub fn new(seed: u64) -> Rng {
        let mut x = seed ^ 0x2545_f491_4f6c_dd1d;
        // splitmix the seed once so nearby seeds give unrelated streams
        x = x.wrapping_add(0x9e37_79b9_7f4a_7c15);
        x = (x ^ (x >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        x = (x ^ (x >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        Rng((x ^ (x >> 31)) | 1)
    }
    /// The next value in `[0, 1)`.
    pub fn next_f64(&mut self) -> f64 {
        let mut x = self.0;
        x ^= x >> 12;
        x ^= x << 25;
        x ^= x >> 27;
        self.0 = x;
        (x.wrapping_mul(0x2545_f491_4f6c_dd1d) >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// The diagram's box: the mesh (and explicit seeds) grown by a tenth of the diagonal + 1 mm.
pub fn scene_box(mesh: &Mesh, seeds: Option<&[[f64; 3]]>) -> ([f64; 3], [f64; 3]) {
    let b = mesh.bbox();
    let (mut lo, mut hi) = (b.min, b.max);
    for s in seeds.unwrap_or(&[]) {
        for k in 0..3 {
            lo[k] = lo[k].min(s[k]);
            hi[k] = hi[k].max(s[k]);
        }
    }
    let d = ((hi[0] - lo[0]).powi(2) + (hi[1] - lo[1]).powi(2) + (hi[2] - lo[2]).powi(2)).sqrt();
    let m = 0.1 * d + 1.0;
    (lo.map(|c| c - m), hi.map(|c| c + m))
}

/// Snaps every point to the grid and drops repeats (first kept).
pub fn snap_distinct(pts: &[[f64; 3]], step: f64) -> Vec<[f64; 3]> {
    let mut seen = rustc_hash::FxHashSet::default();
    pts.iter()
        .map(|p| super::diagram::snap(*p, step))
        .filter(|p| seen.insert(p.map(|c| (c + 0.0).to_bits())))
        .collect()
}

/// A batch sampler of candidate seeds.
type Sampler<'a> = Box<dyn FnMut(&mut Rng, usize) -> Result<Vec<[f64; 3]>, String> + 'a>;

/// Generates `spec.count` seeds for `mesh`.
pub fn generate(mesh: &Mesh, spec: &VoronoiSpec) -> Result<Vec<[f64; 3]>, String> {
    let mut rng = Rng::new(spec.seed);
    let want = spec.count as usize;
    let b = mesh.bbox();
    let centre = b.center();
    let weight = |p: [f64; 3]| -> f64 {
        match &spec.density {
            None => 1.0,
            Some(d) => density_weight(d, centre, p),
        }
    };
    let mut out = Vec::with_capacity(want);
    let mut sampler: Sampler<'_> = match spec.place {
        Placement::Surface => {
            let cum = area_prefix(mesh);
            Box::new(move |rng: &mut Rng, n: usize| Ok(surface_points(mesh, &cum, rng, n)))
        }
        Placement::Inside => Box::new(move |rng: &mut Rng, n: usize| inside_points(mesh, rng, n)),
    };
    for _ in 0..64 {
        let need = want - out.len();
        let batch = if spec.density.is_some() {
            need * 8 + 64
        } else {
            need
        };
        for p in sampler(&mut rng, batch)? {
            if out.len() < want && (spec.density.is_none() || rng.next_f64() < weight(p)) {
                out.push(p);
            }
        }
        if out.len() >= want {
            return Ok(out);
        }
    }
    Err(format!(
        "only {} of {want} seeds could be placed (is the density's falloff far too small?)",
        out.len()
    ))
}

/// The keep probability `exp(−distance / falloff)` of a candidate at `p` (`centre`: the
/// bounding-box centre, for a density without a point).
pub(crate) fn density_weight(d: &super::Density, centre: [f64; 3], p: [f64; 3]) -> f64 {
    let c = d.center.unwrap_or(centre);
    let v = [p[0] - c[0], p[1] - c[1], p[2] - c[2]];
    let dist = match d.axis {
        None => (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt(),
        Some(a) => {
            let t = v[0] * a[0] + v[1] * a[1] + v[2] * a[2];
            let w = [v[0] - t * a[0], v[1] - t * a[1], v[2] - t * a[2]];
            (w[0] * w[0] + w[1] * w[1] + w[2] * w[2]).sqrt()
        }
    };
    (-dist / d.falloff).exp()
}

/// `n` points uniformly on the surface (by area), each with the triangle it lies on.
pub(crate) fn surface_samples(mesh: &Mesh, rng: &mut Rng, n: usize) -> Vec<(usize, [f64; 3])> {
    let cum = area_prefix(mesh);
    let total = cum.last().copied().unwrap_or(0.0);
    if cum.is_empty() || total <= 0.0 {
        return Vec::new();
    }
    (0..n)
        .map(|_| {
            let x = rng.next_f64() * total;
            let t = cum.partition_point(|&c| c <= x).min(cum.len() - 1);
            (t, point_in(mesh, t, rng))
        })
        .collect()
}

fn point_in(mesh: &Mesh, t: usize, rng: &mut Rng) -> [f64; 3] {
    let [a, b, c] = mesh.corners(t);
    let (mut u, mut v) = (rng.next_f64(), rng.next_f64());
    if u + v > 1.0 {
        u = 1.0 - u;
        v = 1.0 - v;
    }
    [
        a[0] + u * (b[0] - a[0]) + v * (c[0] - a[0]),
        a[1] + u * (b[1] - a[1]) + v * (c[1] - a[1]),
        a[2] + u * (b[2] - a[2]) + v * (c[2] - a[2]),
    ]
}

fn area_prefix(mesh: &Mesh) -> Vec<f64> {
    let mut acc = 0.0;
    (0..mesh.triangles.len())
        .map(|t| {
            let [a, b, c] = mesh.corners(t);
            acc += crate::engine::tri_area(a, b, c);
            acc
        })
        .collect()
}

fn surface_points(mesh: &Mesh, cum: &[f64], rng: &mut Rng, n: usize) -> Vec<[f64; 3]> {
    let total = cum.last().copied().unwrap_or(0.0);
    (0..n)
        .map(|_| {
            let x = rng.next_f64() * total;
            let t = cum.partition_point(|&c| c <= x).min(cum.len() - 1);
            point_in(mesh, t, rng)
        })
        .collect()
}

/// `n` points uniformly inside the closed mesh (see the module docs).
fn inside_points(mesh: &Mesh, rng: &mut Rng, n: usize) -> Result<Vec<[f64; 3]>, String> {
    let b = mesh.bbox();
    let lines = (4 * n).max(64);
    let g = ((lines as f64).sqrt().ceil() as usize).clamp(1, 256);
    let (w, h) = (
        (b.max[0] - b.min[0]).max(1e-12),
        (b.max[1] - b.min[1]).max(1e-12),
    );
    let xy: Vec<[f64; 2]> = (0..lines)
        .map(|_| [b.min[0] + rng.next_f64() * w, b.min[1] + rng.next_f64() * h])
        .collect();
    let bin = |x: f64, y: f64| -> (usize, usize) {
        let i = (((x - b.min[0]) / w) * g as f64)
            .floor()
            .clamp(0.0, g as f64 - 1.0) as usize;
        let j = (((y - b.min[1]) / h) * g as f64)
            .floor()
            .clamp(0.0, g as f64 - 1.0) as usize;
        (i, j)
    };
    let mut bins: Vec<Vec<u32>> = vec![Vec::new(); g * g];
    for (l, p) in xy.iter().enumerate() {
        let (i, j) = bin(p[0], p[1]);
        bins[j * g + i].push(l as u32);
    }
    let mut hits: Vec<Vec<f64>> = vec![Vec::new(); lines];
    let mut grazed = vec![false; lines];
    for t in 0..mesh.triangles.len() {
        let [a, bb, c] = mesh.corners(t);
        let (i0, j0) = bin(a[0].min(bb[0]).min(c[0]), a[1].min(bb[1]).min(c[1]));
        let (i1, j1) = bin(a[0].max(bb[0]).max(c[0]), a[1].max(bb[1]).max(c[1]));
        for j in j0..=j1 {
            for i in i0..=i1 {
                for &l in &bins[j * g + i] {
                    let q = xy[l as usize];
                    let o = |p: [f64; 3], r: [f64; 3]| {
                        crate::predicates::orient2d([p[0], p[1]], [r[0], r[1]], q)
                    };
                    use crate::predicates::Sign;
                    let (s0, s1, s2) = (o(a, bb), o(bb, c), o(c, a));
                    if s0 == Sign::Zero || s1 == Sign::Zero || s2 == Sign::Zero {
                        // on an edge or a vertical triangle: the line may graze
                        if !(s0 == s1 && s1 == s2) {
                            let all_nonneg = [s0, s1, s2].iter().all(|s| *s != Sign::Negative);
                            let all_nonpos = [s0, s1, s2].iter().all(|s| *s != Sign::Positive);
                            if all_nonneg || all_nonpos {
                                grazed[l as usize] = true;
                            }
                        }
                        continue;
                    }
                    if s0 == s1 && s1 == s2 {
                        // barycentric z at q
                        let area = |p: [f64; 3], r: [f64; 3]| {
                            (r[0] - p[0]) * (q[1] - p[1]) - (r[1] - p[1]) * (q[0] - p[0])
                        };
                        let (w0, w1, w2) = (area(bb, c), area(c, a), area(a, bb));
                        let s = w0 + w1 + w2;
                        if s != 0.0 {
                            hits[l as usize].push((w0 * a[2] + w1 * bb[2] + w2 * c[2]) / s);
                        }
                    }
                }
            }
        }
    }
    // inside intervals per line, each with its line
    let mut spans: Vec<(f64, f64, [f64; 2])> = Vec::new();
    let mut cum: Vec<f64> = Vec::new();
    let mut acc = 0.0;
    for (l, hs) in hits.iter_mut().enumerate() {
        if grazed[l] || hs.len() % 2 == 1 {
            continue;
        }
        hs.sort_by(|x, y| x.total_cmp(y));
        for pair in hs.chunks(2) {
            if pair[1] > pair[0] {
                spans.push((pair[0], pair[1], xy[l]));
                acc += pair[1] - pair[0];
                cum.push(acc);
            }
        }
    }
    if acc <= 0.0 {
        return Err("the solid has no measurable inside to place seeds in".into());
    }
    Ok((0..n)
        .map(|_| {
            let x = rng.next_f64() * acc;
            let k = cum.partition_point(|&c| c <= x).min(spans.len() - 1);
            let (z0, z1, q) = spans[k];
            [q[0], q[1], z0 + rng.next_f64() * (z1 - z0)]
        })
        .collect())
}

/// Volume, first moment and second moment `∫|x − o|²` of a closed mesh about `o`.
fn moments(mesh: &Mesh, o: [f64; 3]) -> (f64, [f64; 3], f64) {
    let mut v = 0.0;
    let mut m1 = [0.0; 3];
    let mut m2 = 0.0;
    for t in 0..mesh.triangles.len() {
        let [a, b, c] = mesh.corners(t);
        let a = [a[0] - o[0], a[1] - o[1], a[2] - o[2]];
        let b = [b[0] - o[0], b[1] - o[1], b[2] - o[2]];
        let c = [c[0] - o[0], c[1] - o[1], c[2] - o[2]];
        let vol = (a[0] * (b[1] * c[2] - b[2] * c[1]) - a[1] * (b[0] * c[2] - b[2] * c[0])
            + a[2] * (b[0] * c[1] - b[1] * c[0]))
            / 6.0;
        v += vol;
        let s = [a[0] + b[0] + c[0], a[1] + b[1] + c[1], a[2] + b[2] + c[2]];
        for k in 0..3 {
            m1[k] += vol * s[k] / 4.0;
        }
        let sq = |p: [f64; 3]| p[0] * p[0] + p[1] * p[1] + p[2] * p[2];
        m2 += vol / 20.0 * (sq(a) + sq(b) + sq(c) + sq(s));
    }
    (v, m1, m2)
}

/// `∫ |x − s|² dV` over the closed mesh (mm⁵).
pub fn second_moment_about(mesh: &Mesh, s: [f64; 3]) -> f64 {
    moments(mesh, s).2
}

/// Centroid of each cell's part of the solid (`None` for cells without volume).
pub(crate) fn centroids(works: &[Work], n: usize) -> Vec<Option<[f64; 3]>> {
    let mut acc: Vec<(f64, [f64; 3])> = vec![(0.0, [0.0; 3]); n];
    for w in works {
        let k = *w.cells.last().unwrap_or(&0) as usize;
        if k >= n {
            continue;
        }
        let o = w.mesh.bbox().center();
        let (v, m1, _) = moments(&w.mesh, o);
        acc[k].0 += v;
        for i in 0..3 {
            acc[k].1[i] += m1[i] + v * o[i];
        }
    }
    acc.into_iter()
        .map(|(v, m)| (v > 0.0).then(|| [m[0] / v, m[1] / v, m[2] / v]))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn moments_of_a_cube() {
        let cube = tessera_mesh::demo::cube(2.0);
        let c = cube.bbox().center();
        let (v, m1, m2) = moments(&cube, c);
        assert!((v - 8.0).abs() < 1e-12);
        assert!(m1.iter().all(|x| x.abs() < 1e-12));
        // ∫|x|² over [-1,1]³ = 3 · (2/3 · 4) = 8
        assert!((m2 - 8.0).abs() < 1e-12, "{m2}");
    }

    #[test]
    fn inside_points_are_inside() {
        let torus = tessera_mesh::demo::torus(20.0, 6.0, 48);
        let spec = VoronoiSpec::parse("count=50,seed=4").unwrap();
        let pts = generate(&torus, &spec).unwrap();
        assert_eq!(pts.len(), 50);
        for p in pts {
            assert_eq!(
                tessera_mesh::inside::contains(&torus, p),
                Some(true),
                "{p:?}"
            );
        }
    }
}
