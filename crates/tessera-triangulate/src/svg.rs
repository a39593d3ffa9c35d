//! SVG figures of the construction stages and results (no dependency).
//!
//! Figures a teacher would show: the points, the initial hull (extreme points in the four
//! diagonal directions), the full hull, the preliminary (ear-clipping) triangles, the final
//! Delaunay triangulation, and the Voronoi diagram. Each has a title, a light frame, and point
//! labels when there are at most 200 points. World y points up (the SVG is flipped). For a
//! cap of a cut ([`cap_steps_svgs`]) two more: its constrained Delaunay triangulation and the
//! Voronoi cells of its boundary vertices restricted to it.
//! Complexity: linear in the size of the drawn geometry.

use crate::delaunay::{delaunay_with, DelaunayOptions, Triangulation};
use crate::error::Result;
use crate::voronoi::{from_delaunay, Clip, Voronoi};
use std::fmt::Write as _;

const W: f64 = 800.0;
const TITLE: f64 = 48.0;
const PAD: f64 = 30.0;

/// A small SVG canvas mapping a world rectangle to an 800-pixel-wide picture.
struct Canvas {
    x0: f64,
    y1: f64,
    s: f64,
    h: f64,
    body: String,
}

impl Canvas {
    fn new(bbox: [f64; 4]) -> Self {
        let (bw, bh) = (
            (bbox[2] - bbox[0]).max(1e-300),
            (bbox[3] - bbox[1]).max(1e-300),
        );
        let s = (W - 2.0 * PAD) / bw.max(bh);
        let h = bh * s + 2.0 * PAD + TITLE;
        let h = if h.is_finite() { h } else { W };
        Canvas {
            x0: bbox[0],
            y1: bbox[3],
            s,
            h,
            body: String::new(),
        }
    }
    fn x(&self, p: [f64; 2]) -> f64 {
        PAD + (p[0] - self.x0) * self.s
    }
    fn y(&self, p: [f64; 2]) -> f64 {
        TITLE + PAD + (self.y1 - p[1]) * self.s
    }
    fn polygon(&mut self, pts: &[[f64; 2]], style: &str) {
        let mut d = String::new();
        for p in pts {
            let _ = write!(d, "{:.2},{:.2} ", self.x(*p), self.y(*p));
        }
        let _ = writeln!(self.body, r#"<polygon points="{}" {style}/>"#, d.trim_end());
    }
    fn dot(&mut self, p: [f64; 2], r: f64, fill: &str) {
        let _ = writeln!(
            self.body,
            r#"<circle cx="{:.2}" cy="{:.2}" r="{r}" fill="{fill}"/>"#,
            self.x(p),
            self.y(p)
        );
    }
    fn label(&mut self, p: [f64; 2], text: &str) {
        let _ = writeln!(
            self.body,
            r##"<text x="{:.2}" y="{:.2}" font-size="10" fill="#444">{text}</text>"##,
            self.x(p) + 4.0,
            self.y(p) - 4.0
        );
    }
    fn finish(self, title: &str, subtitle: &str) -> String {
        format!(
            concat!(
                r#"<svg xmlns="http://www.w3.org/2000/svg" width="{w}" height="{h:.0}" viewBox="0 0 {w} {h:.0}" font-family="Helvetica, Arial, sans-serif">"#,
                "\n",
                r#"<rect width="100%" height="100%" fill="white"/>"#,
                "\n",
                r#"<text x="{pad}" y="26" font-size="20" font-weight="bold">{title}</text>"#,
                "\n",
                r##"<text x="{pad}" y="42" font-size="12" fill="#555">{sub}</text>"##,
                "\n{body}</svg>\n"
            ),
            w = W,
            h = self.h,
            pad = PAD,
            title = esc(title),
            sub = esc(subtitle),
            body = self.body
        )
    }
}

fn esc(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}

fn bbox(points: &[[f64; 2]]) -> [f64; 4] {
    let mut b = [f64::MAX, f64::MAX, f64::MIN, f64::MIN];
    for p in points {
        b[0] = b[0].min(p[0]);
        b[1] = b[1].min(p[1]);
        b[2] = b[2].max(p[0]);
        b[3] = b[3].max(p[1]);
    }
    if points.is_empty() {
        return [0.0, 0.0, 1.0, 1.0];
    }
    b
}

const TRI: &str = r##"fill="none" stroke="#3b6ea8" stroke-width="1""##;
const PRELIM: &str = r##"fill="#f3e3b0" fill-opacity="0.6" stroke="#b07a00" stroke-width="1.2""##;
const HULL: &str = r##"fill="none" stroke="#c0392b" stroke-width="2.5""##;
const CELL: &str = r##"fill="#e8f1e4" stroke="#2e7d32" stroke-width="1.2""##;

fn points_layer(c: &mut Canvas, pts: &[[f64; 2]], used: &[bool], labels: bool) {
    for (i, p) in pts.iter().enumerate() {
        if used.get(i).copied().unwrap_or(true) {
            c.dot(*p, 3.0, "#222");
            if labels {
                c.label(*p, &i.to_string());
            }
        }
    }
}

/// Figure of a Delaunay triangulation.
pub fn delaunay_svg(t: &Triangulation, title: &str) -> String {
    let mut c = Canvas::new(bbox(&t.points));
    for tr in &t.triangles {
        c.polygon(&tr.map(|v| t.points[v as usize]), TRI);
    }
    let used: Vec<bool> = (0..t.points.len())
        .map(|i| t.merged[i] == i as u32)
        .collect();
    points_layer(&mut c, &t.points, &used, t.points.len() <= 200);
    let sub = format!(
        "{} points, {} triangles (counter-clockwise, exact predicates)",
        used.iter().filter(|u| **u).count(),
        t.triangles.len()
    );
    c.finish(title, &sub)
}

/// Figure of a Voronoi diagram (cells clipped, sites, faint Delaunay edges if given).
pub fn voronoi_svg(v: &Voronoi, delaunay: Option<&Triangulation>, title: &str) -> String {
    let mut c = Canvas::new(bbox(&v.clip));
    c.polygon(
        &v.clip,
        r##"fill="none" stroke="#999" stroke-dasharray="4 3""##,
    );
    for cell in &v.cells {
        if cell.len() >= 3 {
            c.polygon(cell, CELL);
        }
    }
    if let Some(t) = delaunay {
        for tr in &t.triangles {
            c.polygon(
                &tr.map(|i| t.points[i as usize]),
                r##"fill="none" stroke="#3b6ea8" stroke-opacity="0.25" stroke-width="0.8""##,
            );
        }
    }
    for p in &v.vertices {
        c.dot(*p, 1.8, "#2e7d32");
    }
    let used: Vec<bool> = (0..v.sites.len())
        .map(|i| v.merged[i] == i as u32)
        .collect();
    points_layer(&mut c, &v.sites, &used, v.sites.len() <= 200);
    let sub = format!(
        "{} cells clipped to the frame, vertices = circumcentres of the Delaunay triangles",
        v.cells.iter().filter(|c| c.len() >= 3).count()
    );
    c.finish(title, &sub)
}

/// The six construction figures `(file name, svg)`: `01-points.svg`, `02-initial-hull.svg`,
/// `03-full-hull.svg`, `04-preliminary-triangles.svg`, `05-delaunay.svg`, `06-voronoi.svg`.
/// `clip` defaults to the points' bounding box with a 10% margin.
pub fn steps_svgs(
    points: &[[f64; 2]],
    opts: &DelaunayOptions,
    clip: Option<&Clip>,
) -> Result<Vec<(String, String)>> {
    let mut o = opts.clone();
    o.record_steps = true;
    let t = delaunay_with(points, &o)?;
    let steps = t.steps.clone().unwrap_or_default();
    let labels = points.len() <= 200;
    let bb = bbox(points);
    let used: Vec<bool> = (0..points.len()).map(|i| t.merged[i] == i as u32).collect();
    let mut out = Vec::new();
    let poly = |ids: &[u32]| -> Vec<[f64; 2]> { ids.iter().map(|&i| points[i as usize]).collect() };

    let mut c = Canvas::new(bb);
    points_layer(&mut c, points, &used, labels);
    let merged = used.iter().filter(|u| !**u).count();
    out.push((
        "01-points.svg".to_string(),
        c.finish(
            "1. The points",
            &format!(
                "{} points ({} merged as duplicates / within tolerance)",
                points.len(),
                merged
            ),
        ),
    ));

    let mut c = Canvas::new(bb);
    c.polygon(&poly(&steps.initial_hull), HULL);
    points_layer(&mut c, points, &used, labels);
    for &i in &steps.initial_hull {
        c.dot(points[i as usize], 5.0, "#c0392b");
    }
    out.push((
        "02-initial-hull.svg".to_string(),
        c.finish(
            "2. Initial hull",
            "extreme points: min(x+y), max(x-y), max(x+y), min(x-y), counter-clockwise",
        ),
    ));

    let mut c = Canvas::new(bb);
    c.polygon(
        &poly(&steps.initial_hull),
        r##"fill="#fbe9e7" stroke="#e57373" stroke-dasharray="5 3""##,
    );
    c.polygon(&poly(&steps.full_hull), HULL);
    points_layer(&mut c, points, &used, labels);
    for &i in &steps.full_hull {
        c.dot(points[i as usize], 5.0, "#c0392b");
    }
    out.push((
        "03-full-hull.svg".to_string(),
        c.finish(
            "3. Full convex hull",
            &format!(
                "grown by inserting, per hull edge, the farthest point outside it: {} hull vertices",
                steps.full_hull.len()
            ),
        ),
    ));

    let mut c = Canvas::new(bb);
    for tr in &steps.preliminary_triangles {
        c.polygon(&poly(tr), PRELIM);
    }
    c.polygon(&poly(&steps.full_hull), HULL);
    points_layer(&mut c, points, &used, labels);
    out.push((
        "04-preliminary-triangles.svg".to_string(),
        c.finish(
            "4. Preliminary triangles",
            &format!(
                "{} ears cut from the hull polygon; the other points are inserted next",
                steps.preliminary_triangles.len()
            ),
        ),
    ));

    let mut c = Canvas::new(bb);
    for tr in &t.triangles {
        c.polygon(&tr.map(|v| points[v as usize]), TRI);
    }
    c.polygon(&poly(&steps.full_hull), HULL);
    points_layer(&mut c, points, &used, labels);
    out.push((
        "05-delaunay.svg".to_string(),
        c.finish(
            "5. Delaunay triangulation",
            &format!(
                "{} triangles after inserting {} points with edge flips (empty circumcircles)",
                t.triangles.len(),
                steps.insertion_order.len()
            ),
        ),
    ));

    let clip = match clip {
        Some(c) => c.clone(),
        None => Clip::around(points, 0.1),
    };
    let v = from_delaunay(&t, clip.polygon()?);
    out.push((
        "06-voronoi.svg".to_string(),
        voronoi_svg(&v, Some(&t), "6. Voronoi diagram"),
    ));
    Ok(out)
}

/// Sutherland–Hodgman: the part of the convex polygon `poly` inside the convex CCW `clip`.
fn clip_convex(poly: &[[f64; 2]], clip: &[[f64; 2]]) -> Vec<[f64; 2]> {
    let mut out = poly.to_vec();
    for i in 0..clip.len() {
        let (a, b) = (clip[i], clip[(i + 1) % clip.len()]);
        let side = |p: [f64; 2]| (b[0] - a[0]) * (p[1] - a[1]) - (b[1] - a[1]) * (p[0] - a[0]);
        let input = std::mem::take(&mut out);
        for j in 0..input.len() {
            let (p, q) = (input[j], input[(j + 1) % input.len()]);
            let (sp, sq) = (side(p), side(q));
            if sp >= 0.0 {
                out.push(p);
            }
            if (sp >= 0.0) != (sq >= 0.0) {
                let t = sp / (sp - sq);
                out.push([p[0] + t * (q[0] - p[0]), p[1] + t * (q[1] - p[1])]);
            }
        }
        if out.len() < 3 {
            return Vec::new();
        }
    }
    out
}

/// The figures of a *cap* (a planar cross-section with loops `loops` over `points`, outer
/// loops counter-clockwise, holes clockwise): the six construction figures of
/// [`steps_svgs`] on its boundary vertices, then `07-cap-triangulation.svg` (the constrained
/// Delaunay triangulation of the loops, the triangles of the cap only) and
/// `08-cap-cells.svg` (the Voronoi cells of the boundary vertices restricted to the cap: each
/// cell clipped to every cap triangle, one colour per cell).
///
/// ```
/// let pts = vec![[0.0, 0.0], [4.0, 0.0], [4.0, 4.0], [0.0, 4.0], [1.0, 1.0], [1.0, 3.0], [3.0, 3.0], [3.0, 1.0]];
/// let loops = vec![vec![0, 1, 2, 3], vec![4, 5, 6, 7]];
/// let figs = tessera_triangulate::svg::cap_steps_svgs(&pts, &loops, &Default::default()).unwrap();
/// assert_eq!(figs.len(), 8);
/// assert_eq!(figs[7].0, "08-cap-cells.svg");
/// ```
pub fn cap_steps_svgs(
    points: &[[f64; 2]],
    loops: &[Vec<u32>],
    opts: &DelaunayOptions,
) -> Result<Vec<(String, String)>> {
    let mut out = steps_svgs(points, opts, None)?;
    let tris = crate::triangulate_loops(points, loops)?;
    let bb = bbox(points);
    let outline = |c: &mut Canvas| {
        for l in loops {
            let ring: Vec<[f64; 2]> = l.iter().map(|&i| points[i as usize]).collect();
            c.polygon(&ring, HULL);
        }
    };
    let mut c = Canvas::new(bb);
    for t in &tris {
        c.polygon(&t.map(|v| points[v as usize]), TRI);
    }
    outline(&mut c);
    points_layer(&mut c, points, &[], points.len() <= 200);
    out.push((
        "07-cap-triangulation.svg".to_string(),
        c.finish(
            "7. The cap: constrained Delaunay triangulation",
            &format!(
                "{} loops as constraints, {} triangles inside them (holes by winding)",
                loops.len(),
                tris.len()
            ),
        ),
    ));
    let t = delaunay_with(points, opts)?;
    let v = from_delaunay(&t, Clip::around(points, 0.1).polygon()?);
    let palette = [
        "#e8f1e4", "#fde8c8", "#dbe8f6", "#f6dbe6", "#e6e0f4", "#f4f1c9",
    ];
    let mut c = Canvas::new(bb);
    let tri_pts: Vec<[[f64; 2]; 3]> = tris
        .iter()
        .map(|t| {
            let mut p = t.map(|v| points[v as usize]);
            // counter-clockwise for the clip
            let o = (p[1][0] - p[0][0]) * (p[2][1] - p[0][1])
                - (p[1][1] - p[0][1]) * (p[2][0] - p[0][0]);
            if o < 0.0 {
                p.swap(1, 2);
            }
            p
        })
        .collect();
    let boxes: Vec<[f64; 4]> = tri_pts.iter().map(|t| bbox(t)).collect();
    let mut cells = 0;
    for (k, cell) in v.cells.iter().enumerate() {
        if cell.len() < 3 {
            continue;
        }
        let cb = bbox(cell);
        let style = format!(r#"fill="{}" stroke="none""#, palette[k % palette.len()]);
        let mut any = false;
        for (t, b) in tri_pts.iter().zip(&boxes) {
            if b[0] > cb[2] || b[2] < cb[0] || b[1] > cb[3] || b[3] < cb[1] {
                continue;
            }
            let piece = clip_convex(cell, t);
            if piece.len() >= 3 {
                c.polygon(&piece, &style);
                any = true;
            }
        }
        cells += usize::from(any);
    }
    outline(&mut c);
    points_layer(&mut c, points, &[], points.len() <= 200);
    out.push((
        "08-cap-cells.svg".to_string(),
        c.finish(
            "8. The cap's Voronoi cells",
            &format!(
                "the cells of the {} boundary vertices restricted to the cap: {cells} cells meet it",
                points.len()
            ),
        ),
    ));
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cap_figures_cover_the_cap() {
        // a square ring: the cells restricted to the cap cover its area exactly
        let pts = vec![
            [0.0, 0.0],
            [4.0, 0.0],
            [4.0, 4.0],
            [0.0, 4.0],
            [1.0, 1.0],
            [1.0, 3.0],
            [3.0, 3.0],
            [3.0, 1.0],
        ];
        let loops = vec![vec![0, 1, 2, 3], vec![4, 5, 6, 7]];
        let figs = cap_steps_svgs(&pts, &loops, &DelaunayOptions::default()).unwrap();
        assert_eq!(figs.len(), 8);
        // 8 triangles for a square ring (V + 2H - 2 = 8 + 2 - 2)
        assert!(figs[6].1.contains("8 triangles"), "{}", figs[6].1);
        let t = delaunay_with(&pts, &DelaunayOptions::default()).unwrap();
        let v = from_delaunay(&t, Clip::around(&pts, 0.1).polygon().unwrap());
        let tris = crate::triangulate_loops(&pts, &loops).unwrap();
        let area = |p: &[[f64; 2]]| -> f64 {
            (0..p.len())
                .map(|i| {
                    let (a, b) = (p[i], p[(i + 1) % p.len()]);
                    a[0] * b[1] - a[1] * b[0]
                })
                .sum::<f64>()
                / 2.0
        };
        let mut total = 0.0;
        for cell in v.cells.iter().filter(|c| c.len() >= 3) {
            for t in &tris {
                let mut p = t.map(|i| pts[i as usize]);
                if area(&p) < 0.0 {
                    p.swap(1, 2);
                }
                total += area(&clip_convex(cell, &p));
            }
        }
        assert!((total - 12.0).abs() < 1e-9, "{total}");
        for (name, svg) in &figs {
            assert!(
                svg.starts_with("<svg") && svg.trim_end().ends_with("</svg>"),
                "{name}"
            );
            assert!(!svg.contains("NaN"), "{name}");
        }
    }

    #[test]
    fn six_figures_well_formed() {
        let pts = crate::points_io::random_points(40, 3, 10.0, 10.0);
        let figs = steps_svgs(&pts, &DelaunayOptions::default(), None).unwrap();
        assert_eq!(figs.len(), 6);
        for (name, svg) in &figs {
            assert!(name.ends_with(".svg"));
            assert!(svg.starts_with("<svg") && svg.trim_end().ends_with("</svg>"));
            assert!(!svg.contains("NaN"), "{name}");
        }
        assert!(figs[4].1.matches("<polygon").count() > 40);
    }
}
