//! The connectors on the assembly sheet: a ring in a marking colour around each connector on
//! both caps it joins (the connector's outline, the hole's or peg's polygon, widened into a
//! band lying just outside the cap), and each pin moved out of its holes to lie beside the
//! piece it goes into.
//!
//! The rings are flat open meshes 0.05 mm outside their caps, facing out of their piece, so
//! a cap in view shows them and a cap facing away hides them like the rest of its piece. A
//! pin is moved within its cap's plane, away from the model's centre, until it clears the
//! bounding box of its first piece (and the pins already moved there).
//!
//! Complexity: O(k) rings of O(sides) faces for k connectors, O(k²) for the pins' spacing.

use tessera_connect::geom::{dot, norm, scale, sub, Frame};
use tessera_connect::ConnectReport;
use tessera_cut::Piece;
use tessera_mesh::Mesh;

/// The rings' colour (sRGB): a magenta no palette colour is meant to be.
pub const MARK_RGB: [u8; 3] = [225, 0, 150];

/// How far outside its cap a ring lies (mm).
const LIFT: f64 = 0.05;

/// What the sheet adds for the connectors.
#[derive(Clone, Debug, Default)]
pub struct Marks {
    /// Rings, each with the piece whose cap it lies on.
    pub rings: Vec<(Mesh, usize)>,
    /// Pins (piece indices) with how far to move them from their first piece's place on the
    /// sheet.
    pub pins: Vec<(usize, [f64; 3])>,
}

/// Sides of a connector's outline from its shape's spelling.
fn sides_of(shape: &str, size: f64) -> u32 {
    match shape {
        "square" => 4,
        "hex" => 6,
        "triangle" => 3,
        s => s
            .strip_prefix("prism")
            .and_then(|n| n.parse().ok())
            .unwrap_or_else(|| tessera_connect::Shape::Cylinder.sides(size / 2.0)),
    }
}

/// A flat band between two similar regular polygons (apothems `a0 < a1`, first corner on
/// `frame.e1`) around `center` of `frame`, `lift` along `out`, facing `out`.
fn band(frame: &Frame, center: [f64; 2], sides: u32, a: [f64; 2], out: [f64; 3]) -> Mesh {
    let n = sides as f64;
    let mut positions = Vec::new();
    for &ap in &a {
        let r = ap / (std::f64::consts::PI / n).cos();
        for i in 0..sides {
            let th = std::f64::consts::TAU * i as f64 / n;
            let p = frame.point([center[0] + r * th.cos(), center[1] + r * th.sin()], 0.0);
            positions.push([
                p[0] + LIFT * out[0],
                p[1] + LIFT * out[1],
                p[2] + LIFT * out[2],
            ]);
        }
    }
    let s = sides;
    let mut triangles = Vec::new();
    for i in 0..s {
        let j = (i + 1) % s;
        // counter-clockwise seen along the frame's normal
        triangles.push([i, s + i, s + j]);
        triangles.push([i, s + j, j]);
    }
    if dot(out, frame.n) < 0.0 {
        for t in &mut triangles {
            t.swap(1, 2);
        }
    }
    Mesh {
        positions,
        triangles,
        face_tags: None,
    }
}

/// The rings and pin moves for the connectors of `report` on `pieces` (the product's, pins
/// included), with `gap` the sheet's gap between pieces.
pub fn marks(report: &ConnectReport, pieces: &[Piece], gap: f64) -> Marks {
    let mut out = Marks::default();
    let mut all = tessera_mesh::Aabb::EMPTY;
    for p in pieces.iter().take(report.cut_pieces) {
        all = all.union(&p.mesh.bbox());
    }
    let centre = all.center();
    let mut moved: Vec<[f64; 3]> = Vec::new();
    for c in &report.connectors {
        let n = c.axis;
        let frame = Frame::new(n, dot(c.position, n));
        let center = frame.chart(c.position);
        let sides = sides_of(&c.shape, c.size);
        let a0 = c.size / 2.0 + c.clearance;
        let a = [a0, a0 + (0.25 * c.size).max(1.0)];
        for (s, out_dir) in [(0usize, n), (1usize, scale(n, -1.0))] {
            if let Some(&piece) = c.pieces.get(s) {
                out.rings
                    .push((band(&frame, center, sides, a, out_dir), piece as usize));
            }
        }
        let Some((pin, _)) = c.pin else { continue };
        let Some(first) = pieces.get(c.pieces[0] as usize) else {
            continue;
        };
        // away from the model's centre, within the cap's plane
        let mut v = sub(c.position, centre);
        v = sub(v, scale(n, dot(v, n)));
        let dir = if norm(v) > 1e-6 {
            scale(v, 1.0 / norm(v))
        } else {
            frame.e1
        };
        let b = first.mesh.bbox();
        let mut reach: f64 = 0.0;
        for k in 0..8 {
            let corner = [
                if k & 1 == 0 { b.min[0] } else { b.max[0] },
                if k & 2 == 0 { b.min[1] } else { b.max[1] },
                if k & 4 == 0 { b.min[2] } else { b.max[2] },
            ];
            reach = reach.max(dot(sub(corner, c.position), dir));
        }
        let step = c.size + gap.max(1.0);
        let mut dist = reach + c.size / 2.0 + gap.max(1.0);
        let at = |d: f64| {
            let s = scale(dir, d);
            [
                c.position[0] + s[0],
                c.position[1] + s[1],
                c.position[2] + s[2],
            ]
        };
        while moved.iter().any(|q| norm(sub(*q, at(dist))) < step) {
            dist += step;
        }
        moved.push(at(dist));
        out.pins.push((pin as usize, scale(dir, dist)));
    }
    out
}
