//! A cap seen by the placement: its outline in its plane's chart ([`cap_shape`]), how flat
//! it is ([`plane_fit`]), and the exact 3D wall check of a hole against a piece's faces
//! ([`hole_clear`]).

use crate::build::{self, boundary_edges, Feature};
use crate::geom::{self, dot, Frame};
use crate::region::Shape2;
use tessera_cut::{OriginCode, Piece};

/// The cap's boundary as chart segments.
pub(crate) fn cap_shape(piece: &Piece, faces: &[usize], frame: &Frame) -> Shape2 {
    let pos = &piece.mesh.positions;
    Shape2::new(
        boundary_edges(&piece.mesh, faces)
            .into_iter()
            .map(|(u, v)| [frame.chart(pos[u as usize]), frame.chart(pos[v as usize])])
            .collect(),
    )
}

/// A triangle with its bounding box.
type BoxedTriangle = ([[f64; 3]; 3], [f64; 3], [f64; 3]);

/// True when no face of `piece` other than those of the cap `skip` comes closer than `wall`
/// to the hole (its profile's rings with `t ≤ 0`, at its centre of `frame`): the wall around and
/// under the hole is at least `wall` thick. Exact up to f64 rounding: the triangle–triangle
/// distance between the piece's faces and the hole's walls and floor, after a quick reject
/// of faces farther than the hole's outer radius plus the wall from its axis. `faces`: only
/// these faces are looked at (`None`: all; the caller passes a superset of those that can
/// come that close).
pub fn hole_clear(
    piece: &Piece,
    faces: Option<&[u32]>,
    skip: OriginCode,
    frame: &Frame,
    hole: &Feature,
    wall: f64,
) -> bool {
    let (center, angle, profile) = (hole.center, hole.angle, &hole.profile);
    let depth = profile.rings.iter().map(|r| -r.0).fold(0.0, f64::max);
    let reach = profile.outer_radius() + wall;
    let a = frame.point(center, 0.0);
    let b = frame.point(center, -depth);
    let hole: Vec<BoxedTriangle> = build::hole_triangles(frame, center, angle, profile)
        .into_iter()
        .map(|t| {
            let lo = [0, 1, 2].map(|k| t[0][k].min(t[1][k]).min(t[2][k]));
            let hi = [0, 1, 2].map(|k| t[0][k].max(t[1][k]).max(t[2][k]));
            (t, lo, hi)
        })
        .collect();
    let m = &piece.mesh;
    let lo = [0, 1, 2].map(|k| a[k].min(b[k]) - reach);
    let hi = [0, 1, 2].map(|k| a[k].max(b[k]) + reach);
    let axis = geom::sub(b, a);
    let len2 = dot(axis, axis);
    // distance from a point to the axis segment
    let to_axis = |q: [f64; 3]| -> f64 {
        let t = if len2 > 0.0 {
            (dot(geom::sub(q, a), axis) / len2).clamp(0.0, 1.0)
        } else {
            0.0
        };
        geom::norm(geom::sub(q, geom::add(a, geom::scale(axis, t))))
    };
    let all: Vec<u32>;
    let faces = match faces {
        Some(f) => f,
        None => {
            all = (0..m.triangles.len() as u32).collect();
            &all
        }
    };
    for &f in faces {
        let f = f as usize;
        if piece.origins[f] == skip {
            continue;
        }
        let p = m.triangles[f].map(|v| m.positions[v as usize]);
        if (0..3).any(|k| p.iter().all(|q| q[k] < lo[k]) || p.iter().all(|q| q[k] > hi[k])) {
            continue;
        }
        // a ball around the face farther than `reach` from the axis: clear
        let c = geom::scale(geom::add(geom::add(p[0], p[1]), p[2]), 1.0 / 3.0);
        let rho = p
            .iter()
            .map(|q| geom::norm(geom::sub(*q, c)))
            .fold(0.0, f64::max);
        if to_axis(c) - rho >= reach {
            continue;
        }
        if geom::seg_tri_distance(a, b, p) >= reach {
            continue;
        }
        let flo = [0, 1, 2].map(|k| p[0][k].min(p[1][k]).min(p[2][k]) - wall);
        let fhi = [0, 1, 2].map(|k| p[0][k].max(p[1][k]).max(p[2][k]) + wall);
        let near = |h: &&BoxedTriangle| (0..3).all(|k| h.1[k] <= fhi[k] && h.2[k] >= flo[k]);
        if hole
            .iter()
            .filter(near)
            .any(|h| geom::tri_tri_distance(h.0, p) < wall)
        {
            return false;
        }
    }
    true
}

/// Flatness of a cap: the largest `|n·p − d|` of its vertices, and `d` (their mean).
pub(crate) fn plane_fit(piece: &Piece, faces: &[usize], n: [f64; 3]) -> (f64, f64) {
    let m = &piece.mesh;
    let mut sum = 0.0;
    let mut cnt = 0usize;
    for &f in faces {
        for &v in &m.triangles[f] {
            sum += dot(m.positions[v as usize], n);
            cnt += 1;
        }
    }
    let d = sum / cnt.max(1) as f64;
    let mut dev: f64 = 0.0;
    for &f in faces {
        for &v in &m.triangles[f] {
            dev = dev.max((dot(m.positions[v as usize], n) - d).abs());
        }
    }
    (dev, d)
}
