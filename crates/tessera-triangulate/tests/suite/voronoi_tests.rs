use crate::common::*;
use tessera_triangulate::voronoi::{polygon_area_centroid, voronoi, Clip};
use tessera_triangulate::{lloyd, TriangulateError};

fn inside_convex(poly: &[[f64; 2]], p: [f64; 2], tol: f64) -> bool {
    (0..poly.len()).all(|i| {
        let (a, b) = (poly[i], poly[(i + 1) % poly.len()]);
        let cr = (b[0] - a[0]) * (p[1] - a[1]) - (b[1] - a[1]) * (p[0] - a[0]);
        cr >= -tol
    })
}

fn check_tiling(pts: &[[f64; 2]], clip: &Clip, box_area: f64) {
    let v = voronoi(pts, clip).unwrap();
    let mut total = 0.0;
    for (i, c) in v.cells.iter().enumerate() {
        if v.merged[i] != i as u32 {
            assert!(c.is_empty());
            continue;
        }
        let (a, _) = polygon_area_centroid(c);
        assert!(a > 0.0, "cell {i} empty");
        assert!(inside_convex(c, pts[i], 1e-9), "site {i} outside its cell");
        total += a;
    }
    assert!(
        (total - box_area).abs() <= 1e-9 * box_area,
        "{total} vs {box_area}"
    );
    // brute force nearest site on sample points
    let mut r = Rng(99);
    let poly = clip.polygon().unwrap();
    for _ in 0..2000 {
        let q = [r.f64() * 1.2 - 0.1, r.f64() * 1.2 - 0.1];
        if !inside_convex(&poly, q, 0.0) {
            continue;
        }
        let d = |p: [f64; 2]| (p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2);
        let best = (0..pts.len())
            .min_by(|&a, &b| d(pts[a]).total_cmp(&d(pts[b])))
            .unwrap();
        let owner: Vec<usize> = (0..pts.len())
            .filter(|&i| v.cells[i].len() >= 3 && inside_convex(&v.cells[i], q, 1e-12))
            .collect();
        assert!(
            owner
                .iter()
                .any(|&i| (d(pts[i]) - d(pts[best])).abs() <= 1e-12),
            "sample {q:?}: owners {owner:?}, nearest {best}"
        );
    }
}

#[test]
fn random_sites_tile_the_box() {
    let pts = random_points(300, 21);
    check_tiling(&pts, &Clip::Rect([-0.1, -0.1, 1.1, 1.1]), 1.44);
    // a convex polygon clip (diamond around the unit square)
    let diamond = Clip::Convex(vec![[0.5, -0.6], [1.6, 0.5], [0.5, 1.6], [-0.6, 0.5]]);
    let (a, _) = polygon_area_centroid(&diamond.polygon().unwrap());
    check_tiling(&pts, &diamond, a);
}

#[test]
fn grid_and_collinear_sites() {
    let mut pts = Vec::new();
    for i in 0..10 {
        for j in 0..10 {
            pts.push([0.05 + i as f64 / 10.0, 0.05 + j as f64 / 10.0]);
        }
    }
    check_tiling(&pts, &Clip::Rect([0.0, 0.0, 1.0, 1.0]), 1.0);
    let line: Vec<[f64; 2]> = (0..10).map(|i| [0.05 + i as f64 / 10.0, 0.5]).collect();
    let v = voronoi(&line, &Clip::Rect([0.0, 0.0, 1.0, 1.0])).unwrap();
    let total: f64 = v.cells.iter().map(|c| polygon_area_centroid(c).0).sum();
    assert!((total - 1.0).abs() < 1e-12);
    assert!(v.edges.is_empty());
}

#[test]
fn edges_and_rays() {
    let pts = random_points(50, 5);
    let v = voronoi(&pts, &Clip::Rect([0.0, 0.0, 1.0, 1.0])).unwrap();
    let t = tessera_triangulate::delaunay(&pts).unwrap();
    let rays = v.edges.iter().filter(|e| e.to.is_none()).count();
    assert_eq!(rays, t.hull_edges().len());
    // every edge lies on the bisector of its sites
    for e in &v.edges {
        let (a, b) = (pts[e.sites[0] as usize], pts[e.sites[1] as usize]);
        let p = v.vertices[e.from as usize];
        let da = ((p[0] - a[0]).powi(2) + (p[1] - a[1]).powi(2)).sqrt();
        let db = ((p[0] - b[0]).powi(2) + (p[1] - b[1]).powi(2)).sqrt();
        assert!((da - db).abs() <= 1e-9 * da.max(1.0));
    }
}

#[test]
fn lloyd_moves_towards_centroids() {
    let pts = random_points(100, 8);
    let clip = Clip::Rect([0.0, 0.0, 1.0, 1.0]);
    let energy = |p: &[[f64; 2]]| -> f64 {
        let v = voronoi(p, &clip).unwrap();
        v.cells
            .iter()
            .enumerate()
            .map(|(i, c)| {
                let (a, g) = polygon_area_centroid(c);
                a * ((g[0] - p[i][0]).powi(2) + (g[1] - p[i][1]).powi(2))
            })
            .sum()
    };
    let relaxed = lloyd(&pts, &clip, 10).unwrap();
    assert!(energy(&relaxed) < 0.2 * energy(&pts));
    assert!(matches!(
        voronoi(&pts, &Clip::Rect([1.0, 0.0, 0.0, 1.0])),
        Err(TriangulateError::InvalidOption(_))
    ));
}
