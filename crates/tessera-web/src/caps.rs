//! The cap view: one cap's cross-section loops in the cutting plane's 2D frame, their
//! constrained Delaunay triangulation and the Voronoi diagram of the loop vertices (the
//! paper's figures), drawn as one SVG by our own triangulator.

use tessera_cut::CapInfo;
use tessera_mesh::vec3::{dot, plane_frame as frame};
use tessera_triangulate::{triangulate_loops, voronoi, Clip};

/// Most loop vertices drawn (bigger caps are thinned evenly for the figure).
const MAX_POINTS: usize = 4000;

/// What the figure shows, for the page's caption.
pub struct CapFigure {
    /// The SVG text.
    pub svg: String,
    /// Loop vertices used.
    pub points: usize,
    /// Constrained triangles.
    pub triangles: usize,
    /// Voronoi edges.
    pub voronoi_edges: usize,
}

/// Draws cap `cap`. Loops are projected on the plane through their normal (exact for planar
/// caps; for curved caps a projection of the surface).
pub fn figure(cap: &CapInfo, title: &str) -> Result<CapFigure, String> {
    let (u, v) = frame(cap.normal);
    let total: usize = cap.loops.iter().map(Vec::len).sum();
    let step = total.div_ceil(MAX_POINTS).max(1);
    let mut pts: Vec<[f64; 2]> = Vec::new();
    let mut loops: Vec<Vec<u32>> = Vec::new();
    for lp in &cap.loops {
        let mut l = Vec::new();
        for p in lp.iter().step_by(step) {
            l.push(pts.len() as u32);
            pts.push([dot(*p, u), -dot(*p, v)]);
        }
        if l.len() >= 3 {
            loops.push(l);
        }
    }
    if pts.len() < 3 {
        return Err("this cap has fewer than three boundary points".into());
    }
    let tris = triangulate_loops(&pts, &loops).map_err(|e| e.to_string())?;
    let (mut x0, mut y0, mut x1, mut y1) = (f64::MAX, f64::MAX, f64::MIN, f64::MIN);
    for p in &pts {
        x0 = x0.min(p[0]);
        y0 = y0.min(p[1]);
        x1 = x1.max(p[0]);
        y1 = y1.max(p[1]);
    }
    let pad = ((x1 - x0).max(y1 - y0) * 0.05).max(1e-6);
    let clip = [x0 - pad, y0 - pad, x1 + pad, y1 + pad];
    let vor = voronoi(&pts, &Clip::Rect(clip)).map_err(|e| e.to_string())?;
    let (w, h) = (clip[2] - clip[0], clip[3] - clip[1]);
    let stroke = w.max(h) / 700.0;
    let mut s = String::new();
    use std::fmt::Write;
    let _ = write!(
        s,
        r#"<svg xmlns="http://www.w3.org/2000/svg" viewBox="{} {} {} {}" width="640" height="{}">"#,
        clip[0],
        clip[1],
        w,
        h,
        (640.0 * h / w).round().max(1.0)
    );
    let _ = write!(s, "<title>{}</title>", xml_escape(title));
    let _ = write!(
        s,
        r##"<rect x="{}" y="{}" width="{w}" height="{h}" fill="#fbfaf7"/>"##,
        clip[0], clip[1]
    );
    // Voronoi cells (clipped), faint.
    s.push_str(&format!(
        r##"<g fill="none" stroke="#d9822b" stroke-width="{}" class="voronoi">"##,
        stroke * 0.8
    ));
    for cell in &vor.cells {
        if cell.len() < 3 {
            continue;
        }
        s.push_str("<polygon points=\"");
        for p in cell {
            let _ = write!(s, "{:.4},{:.4} ", p[0], p[1]);
        }
        s.push_str("\"/>");
    }
    s.push_str("</g>");
    // Constrained Delaunay triangles of the cap.
    s.push_str(&format!(
        r##"<g fill="#4a7fb5" fill-opacity="0.18" stroke="#1b3a6b" stroke-width="{}" class="delaunay">"##,
        stroke
    ));
    for t in &tris {
        let [a, b, c] = t.map(|i| pts[i as usize]);
        let _ = write!(
            s,
            r#"<polygon points="{:.4},{:.4} {:.4},{:.4} {:.4},{:.4}"/>"#,
            a[0], a[1], b[0], b[1], c[0], c[1]
        );
    }
    s.push_str("</g>");
    // The loops, bold.
    s.push_str(&format!(
        r##"<g fill="none" stroke="#111" stroke-width="{}" class="loops">"##,
        stroke * 2.0
    ));
    for l in &loops {
        s.push_str("<polygon points=\"");
        for &i in l {
            let p = pts[i as usize];
            let _ = write!(s, "{:.4},{:.4} ", p[0], p[1]);
        }
        s.push_str("\"/>");
    }
    s.push_str("</g></svg>");
    Ok(CapFigure {
        svg: s,
        points: pts.len(),
        triangles: tris.len(),
        voronoi_edges: vor.edges.len(),
    })
}

fn xml_escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}
