//! Voronoi diagram as the dual of the Delaunay triangulation, cells clipped to a convex region,
//! and Lloyd relaxation.
//!
//! Vertices are the circumcentres of the Delaunay triangles (vertex `t` belongs to triangle
//! `t`); each Delaunay edge gives one Voronoi edge on the perpendicular bisector of its two
//! sites: a segment between the circumcentres of the two triangles, or a ray (from the
//! circumcentre, pointing away from the hull) for a hull edge. Each site's cell is computed as
//! the clip polygon cut by the bisector half-planes of its Delaunay neighbours
//! (Sutherland–Hodgman), so unbounded cells need no special case. All sites collinear: cells
//! are still computed (strips between consecutive sites), there are no vertices or edges.
//!
//! Guarantees: cells are convex, counter-clockwise, pairwise interior-disjoint up to rounding,
//! and tile the clip region (their areas sum to its area up to floating-point rounding); a site
//! inside the clip region lies in its own cell. Merged (duplicate) sites get an empty cell.
//! Geometry here is floating point (circumcentres are not representable exactly); topology comes
//! from the exact Delaunay triangulation.
//!
//! Complexity: O(n log n) for the Delaunay triangulation plus O(Σ deg²) = O(n) expected for the
//! cells; Lloyd costs that per iteration.

use crate::delaunay::{delaunay_with, DelaunayOptions, Triangulation};
use crate::error::{Result, TriangulateError};

/// The region the cells are clipped to.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub enum Clip {
    /// Axis-aligned box `[x0, y0, x1, y1]` with `x0 < x1`, `y0 < y1`.
    Rect([f64; 4]),
    /// A convex polygon, counter-clockwise.
    Convex(Vec<[f64; 2]>),
}

impl Clip {
    /// The clip region as a CCW convex polygon, validated.
    pub fn polygon(&self) -> Result<Vec<[f64; 2]>> {
        match self {
            Clip::Rect([x0, y0, x1, y1]) => {
                if !(x0 < x1 && y0 < y1 && [x0, y0, x1, y1].iter().all(|v| v.is_finite())) {
                    return Err(TriangulateError::InvalidOption(format!(
                        "clip box [{x0}, {y0}, {x1}, {y1}] is empty or not finite"
                    )));
                }
                Ok(vec![[*x0, *y0], [*x1, *y0], [*x1, *y1], [*x0, *y1]])
            }
            Clip::Convex(p) => {
                let n = p.len();
                let convex = n >= 3
                    && p.iter().all(|q| q[0].is_finite() && q[1].is_finite())
                    && (0..n).all(|i| {
                        crate::predicates::orient2d(p[i], p[(i + 1) % n], p[(i + 2) % n])
                            == crate::predicates::Sign::Positive
                    });
                if !convex {
                    return Err(TriangulateError::InvalidOption(
                        "clip polygon must be strictly convex and counter-clockwise".into(),
                    ));
                }
                Ok(p.clone())
            }
        }
    }

    /// Bounding box of the points enlarged by `margin` times its largest side (at least 1 unit
    /// if all points coincide).
    pub fn around(points: &[[f64; 2]], margin: f64) -> Clip {
        let (mut x0, mut y0, mut x1, mut y1) = (f64::MAX, f64::MAX, f64::MIN, f64::MIN);
        for p in points {
            x0 = x0.min(p[0]);
            y0 = y0.min(p[1]);
            x1 = x1.max(p[0]);
            y1 = y1.max(p[1]);
        }
        if points.is_empty() {
            return Clip::Rect([0.0, 0.0, 1.0, 1.0]);
        }
        let s = (x1 - x0).max(y1 - y0);
        let m = if s > 0.0 { s * margin } else { 1.0 };
        Clip::Rect([x0 - m, y0 - m, x1 + m, y1 + m])
    }
}

/// One Voronoi edge: the dual of the Delaunay edge between `sites`.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct VoronoiEdge {
    /// The two sites it separates (the Delaunay edge).
    pub sites: [u32; 2],
    /// Start vertex (a circumcentre index).
    pub from: u32,
    /// End vertex, or `None` for a ray.
    pub to: Option<u32>,
    /// Direction of the ray (unit vector, pointing away from the Delaunay hull) when `to` is
    /// `None`.
    pub direction: Option<[f64; 2]>,
}

/// A Voronoi diagram.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Voronoi {
    /// The sites (the input points).
    pub sites: Vec<[f64; 2]>,
    /// Circumcentres, one per Delaunay triangle.
    pub vertices: Vec<[f64; 2]>,
    /// One edge per Delaunay edge.
    pub edges: Vec<VoronoiEdge>,
    /// Per site, its cell clipped to the clip region (CCW; empty for merged sites or sites
    /// whose cell misses the clip region).
    pub cells: Vec<Vec<[f64; 2]>>,
    /// The clip polygon used.
    pub clip: Vec<[f64; 2]>,
    /// Per site, the site it was merged into (itself if kept).
    pub merged: Vec<u32>,
}

/// Circumcentre of a triangle (floating point, relative to `a` for accuracy).
pub fn circumcenter(a: [f64; 2], b: [f64; 2], c: [f64; 2]) -> [f64; 2] {
    let (bx, by) = (b[0] - a[0], b[1] - a[1]);
    let (cx, cy) = (c[0] - a[0], c[1] - a[1]);
    let d = 2.0 * (bx * cy - by * cx);
    let (b2, c2) = (bx * bx + by * by, cx * cx + cy * cy);
    [
        a[0] + (cy * b2 - by * c2) / d,
        a[1] + (bx * c2 - cx * b2) / d,
    ]
}

/// Signed area and centroid of a polygon.
pub fn polygon_area_centroid(p: &[[f64; 2]]) -> (f64, [f64; 2]) {
    if p.is_empty() {
        return (0.0, [0.0, 0.0]);
    }
    let o = p[0];
    let (mut a, mut cx, mut cy) = (0.0, 0.0, 0.0);
    for i in 1..p.len().saturating_sub(1) {
        let (u, v) = (
            [p[i][0] - o[0], p[i][1] - o[1]],
            [p[i + 1][0] - o[0], p[i + 1][1] - o[1]],
        );
        let cr = u[0] * v[1] - u[1] * v[0];
        a += cr;
        cx += cr * (u[0] + v[0]);
        cy += cr * (u[1] + v[1]);
    }
    if a == 0.0 {
        return (0.0, o);
    }
    (a / 2.0, [o[0] + cx / (3.0 * a), o[1] + cy / (3.0 * a)])
}

/// Clips convex `poly` to the half-plane of points closer to `s` than to `t`.
fn clip_bisector(poly: &[[f64; 2]], s: [f64; 2], t: [f64; 2], out: &mut Vec<[f64; 2]>) {
    out.clear();
    let m = [(s[0] + t[0]) / 2.0, (s[1] + t[1]) / 2.0];
    let n = [t[0] - s[0], t[1] - s[1]];
    let f = |p: [f64; 2]| (p[0] - m[0]) * n[0] + (p[1] - m[1]) * n[1];
    let k = poly.len();
    for i in 0..k {
        let (p, q) = (poly[i], poly[(i + 1) % k]);
        let (fp, fq) = (f(p), f(q));
        if fp <= 0.0 {
            out.push(p);
        }
        if (fp < 0.0 && fq > 0.0) || (fp > 0.0 && fq < 0.0) {
            let u = fp / (fp - fq);
            out.push([p[0] + u * (q[0] - p[0]), p[1] + u * (q[1] - p[1])]);
        }
    }
}

/// Voronoi diagram of `points`, cells clipped to `clip`.
///
/// ```
/// use tessera_triangulate::voronoi::{voronoi, Clip};
/// let pts = [[1.0, 1.0], [3.0, 1.0], [2.0, 3.0]];
/// let v = voronoi(&pts, &Clip::Rect([0.0, 0.0, 4.0, 4.0])).unwrap();
/// assert_eq!(v.vertices.len(), 1);
/// assert_eq!(v.cells.len(), 3);
/// ```
pub fn voronoi(points: &[[f64; 2]], clip: &Clip) -> Result<Voronoi> {
    voronoi_with(points, clip, &DelaunayOptions::default())
}

/// Voronoi diagram with Delaunay options (e.g. a proximity tolerance).
pub fn voronoi_with(points: &[[f64; 2]], clip: &Clip, opts: &DelaunayOptions) -> Result<Voronoi> {
    let clip_poly = clip.polygon()?;
    match delaunay_with(points, opts) {
        Ok(t) => Ok(from_delaunay(&t, clip_poly)),
        Err(TriangulateError::Degenerate { distinct, .. }) if distinct >= 1 => {
            collinear(points, clip_poly, opts)
        }
        Err(e) => Err(e),
    }
}

/// Voronoi diagram of an existing Delaunay triangulation.
pub fn from_delaunay(t: &Triangulation, clip: Vec<[f64; 2]>) -> Voronoi {
    let p = &t.points;
    let vertices: Vec<[f64; 2]> = t
        .triangles
        .iter()
        .map(|v| circumcenter(p[v[0] as usize], p[v[1] as usize], p[v[2] as usize]))
        .collect();
    let mut edges = Vec::with_capacity(t.triangles.len() * 3 / 2 + 8);
    for (ti, v) in t.triangles.iter().enumerate() {
        for k in 0..3 {
            let n = t.neighbors[ti][k];
            let (a, b) = (v[(k + 1) % 3], v[(k + 2) % 3]);
            if n == u32::MAX {
                let (pa, pb) = (p[a as usize], p[b as usize]);
                let d = [pb[1] - pa[1], pa[0] - pb[0]];
                let l = (d[0] * d[0] + d[1] * d[1]).sqrt();
                edges.push(VoronoiEdge {
                    sites: [a, b],
                    from: ti as u32,
                    to: None,
                    direction: Some([d[0] / l, d[1] / l]),
                });
            } else if (n as usize) > ti {
                edges.push(VoronoiEdge {
                    sites: [a, b],
                    from: ti as u32,
                    to: Some(n),
                    direction: None,
                });
            }
        }
    }
    let mut cells = vec![Vec::new(); p.len()];
    let mut nb: Vec<u32> = Vec::new();
    let (mut cur, mut tmp) = (Vec::new(), Vec::new());
    for i in 0..p.len() {
        let around = t.triangles_around(i as u32);
        if around.is_empty() {
            continue;
        }
        nb.clear();
        for &tr in around {
            for &w in &t.triangles[tr as usize] {
                if w != i as u32 {
                    nb.push(w);
                }
            }
        }
        nb.sort_unstable();
        nb.dedup();
        cur.clear();
        cur.extend_from_slice(&clip);
        for &j in &nb {
            clip_bisector(&cur, p[i], p[j as usize], &mut tmp);
            std::mem::swap(&mut cur, &mut tmp);
            if cur.is_empty() {
                break;
            }
        }
        cells[i] = cur.clone();
    }
    Voronoi {
        sites: p.clone(),
        vertices,
        edges,
        cells,
        clip,
        merged: t.merged.clone(),
    }
}

/// Cells of collinear (or coincident) sites: strips between consecutive distinct sites.
fn collinear(points: &[[f64; 2]], clip: Vec<[f64; 2]>, opts: &DelaunayOptions) -> Result<Voronoi> {
    crate::delaunay::check_points(points)?;
    let mut idx: Vec<u32> = (0..points.len() as u32).collect();
    idx.sort_by(|&a, &b| {
        let (p, q) = (points[a as usize], points[b as usize]);
        p[0].total_cmp(&q[0])
            .then(p[1].total_cmp(&q[1]))
            .then(a.cmp(&b))
    });
    let mut merged: Vec<u32> = (0..points.len() as u32).collect();
    let mut kept: Vec<u32> = Vec::new();
    for &i in &idx {
        if let Some(&k) = kept.last() {
            let (p, q) = (points[i as usize], points[k as usize]);
            let d2 = (p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2);
            if p == q || d2 < opts.tolerance * opts.tolerance {
                merged[i as usize] = k;
                continue;
            }
        }
        kept.push(i);
    }
    let mut cells = vec![Vec::new(); points.len()];
    let mut tmp = Vec::new();
    for (r, &i) in kept.iter().enumerate() {
        let mut cur = clip.clone();
        for j in [r.wrapping_sub(1), r + 1] {
            if let Some(&k) = kept.get(j) {
                clip_bisector(&cur, points[i as usize], points[k as usize], &mut tmp);
                std::mem::swap(&mut cur, &mut tmp);
            }
        }
        cells[i as usize] = cur;
    }
    Ok(Voronoi {
        sites: points.to_vec(),
        vertices: Vec::new(),
        edges: Vec::new(),
        cells,
        clip,
        merged,
    })
}

/// Lloyd relaxation: `iterations` times, move every site to the centroid of its clipped cell.
/// Returns the relaxed sites (same indexing; merged sites stay where they are).
pub fn lloyd(points: &[[f64; 2]], clip: &Clip, iterations: usize) -> Result<Vec<[f64; 2]>> {
    let mut pts = points.to_vec();
    for _ in 0..iterations {
        let v = voronoi(&pts, clip)?;
        for (i, c) in v.cells.iter().enumerate() {
            let (a, cen) = polygon_area_centroid(c);
            if a > 0.0 && cen[0].is_finite() && cen[1].is_finite() {
                pts[i] = cen;
            }
        }
    }
    Ok(pts)
}
