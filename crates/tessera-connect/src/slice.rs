//! One piece near one of its caps: the faces within reach of the cap's plane, the piece's
//! cross-sections at given depths below the plane, and those faces bucketed by where they lie
//! on the plane, so that checking a hole looks at the faces around it only.
//!
//! [`slice_piece`] reads every vertex's height once and every face once: a face is *near*
//! when its heights span some of `[0, reach]` below the plane, and crosses a section level
//! when its corners lie on both sides of it (a corner exactly on the level counts as below,
//! as the cut does). The section segments are where the face meets the level plane, in the
//! cap's chart. [`FaceGrid`] buckets the near faces by their chart bounding boxes in a
//! uniform grid (a face covering many cells is kept aside and listed by every query);
//! [`FaceGrid::around`] lists every near face whose box meets a disc's bounding square, a
//! superset of the faces within that distance of the disc's axis.
//!
//! These are f64 placement aids: the sections bound where a connector is tried, the grid
//! which faces the exact wall check ([`crate::hole_clear`]) measures.
//!
//! Complexity: O(V + F) for the piece's V vertices and F faces (one dot product per vertex,
//! three loads and compares per face); the n near faces' vertices alone are charted and
//! bucketed, O(n); a query is O(cells met + faces listed).

use crate::geom::{dot, Frame};
use crate::region::Shape2;
use std::sync::Arc;
use tessera_cut::{OriginCode, Piece};
use tessera_mesh::Mesh;

/// What [`slice_piece`] finds.
#[derive(Clone, Debug)]
pub struct Slice {
    /// The faces with a corner within `[0, reach]` below the plane, or spanning it.
    pub near: Vec<u32>,
    /// The cross-sections at each level, in the order given.
    pub sections: Vec<Shape2>,
    /// The near faces by chart position.
    pub grid: FaceGrid,
}

/// Slices `mesh` near the plane of `frame` (chart coordinates from it): depths are measured
/// along `into` (a unit vector, `±frame.n`, pointing into the piece) from the plane.
/// `levels` are depths (at most `reach`) where cross-sections are wanted. Faces for which
/// `skip` is true (the cap itself) are neither near nor sliced. `cell`: the grid's least cell
/// size (about the radius its queries ask for).
pub fn slice_piece(
    mesh: &Mesh,
    frame: &Frame,
    into: [f64; 3],
    reach: f64,
    levels: &[f64],
    cell: f64,
    skip: impl Fn(usize) -> bool,
) -> Slice {
    let off = dot(frame.o, into);
    let depth: Vec<f64> = mesh.positions.iter().map(|p| dot(*p, into) - off).collect();
    // chart points only for the near faces' vertices (most of a piece is far from the cap)
    let mut local: Vec<u32> = vec![u32::MAX; mesh.positions.len()];
    let mut chart: Vec<[f64; 2]> = Vec::new();
    let mut near = Vec::new();
    let mut segs: Vec<Vec<[[f64; 2]; 2]>> = vec![Vec::new(); levels.len()];
    for (f, t) in mesh.triangles.iter().enumerate() {
        let h = t.map(|v| depth[v as usize]);
        let lo = h[0].min(h[1]).min(h[2]);
        let hi = h[0].max(h[1]).max(h[2]);
        if lo > reach || hi < 0.0 || skip(f) {
            continue;
        }
        near.push(f as u32);
        let t = t.map(|v| {
            let l = &mut local[v as usize];
            if *l == u32::MAX {
                *l = chart.len() as u32;
                chart.push(frame.chart(mesh.positions[v as usize]));
            }
            *l
        });
        for (k, &level) in levels.iter().enumerate() {
            if !(lo <= level && hi > level) {
                continue;
            }
            let c = t.map(|v| chart[v as usize]);
            let s = h.map(|x| x - level);
            let up = s.map(|x| x > 0.0);
            let mut pts = [[0.0; 2]; 2];
            let mut n = 0;
            for a in 0..3 {
                let b = (a + 1) % 3;
                if up[a] != up[b] && n < 2 {
                    // the chart is affine: interpolating charts is charting the 3D point
                    let u = s[a] / (s[a] - s[b]);
                    pts[n] = [
                        c[a][0] + u * (c[b][0] - c[a][0]),
                        c[a][1] + u * (c[b][1] - c[a][1]),
                    ];
                    n += 1;
                }
            }
            if n == 2 {
                segs[k].push(pts);
            }
        }
    }
    let grid = FaceGrid::from_charts(&mesh.triangles, |v| local[v as usize], &chart, &near, cell);
    Slice {
        near,
        sections: segs.into_iter().map(Shape2::new).collect(),
        grid,
    }
}

/// One cap's part of [`slice_along`]: the piece read below the cap's plane.
#[derive(Clone, Debug)]
pub struct Request {
    /// The cap's plane; its chart is the one the sections are given in.
    pub frame: Frame,
    /// `−1`: the piece lies on the plane's negative side (depths along `−n`), `+1`: positive.
    pub sign: f64,
    /// Faces within `[0, reach]` below the plane are near.
    pub reach: f64,
    /// Depths (at most `reach`) where cross-sections are wanted.
    pub levels: Vec<f64>,
    /// About the radius the wall check's queries ask for (the grid's least cell size).
    pub cell: f64,
    /// The cap's own faces (neither near nor sliced).
    pub skip: OriginCode,
}

/// [`slice_piece`] for several caps of one piece that share the normal `n` (the two caps of
/// a slab), in one pass: every vertex's height along `n` read once, every face once, and one
/// grid of the faces near any of the caps, shared by them (the wall check of a cap lists
/// faces by their position on the plane and measures each exactly, so faces near the other
/// cap in the same cells only cost a box test). Returns each request's sections (as
/// [`slice_piece`] makes them, in its frame's chart) and the grid (in the first request's
/// chart, which the caps' charts equal up to rounding: frames of one normal share their axes).
///
/// Complexity: O(V + F·r) for V vertices, F faces and r requests, plus O(n) for the n near
/// faces' charts and grid.
pub fn slice_along(
    piece: &Piece,
    n: [f64; 3],
    reqs: &[Request],
) -> (Vec<Vec<Shape2>>, Arc<FaceGrid>) {
    let mesh = &piece.mesh;
    let Some(first) = reqs.first() else {
        return (Vec::new(), Arc::new(FaceGrid::default()));
    };
    let height: Vec<f64> = mesh.positions.iter().map(|p| dot(*p, n)).collect();
    let offs: Vec<f64> = reqs.iter().map(|r| dot(r.frame.o, n)).collect();
    // chart shifts from the first request's frame to each request's
    let shift: Vec<[f64; 2]> = reqs
        .iter()
        .map(|r| {
            let q = crate::geom::sub(first.frame.o, r.frame.o);
            [dot(q, first.frame.e1), dot(q, first.frame.e2)]
        })
        .collect();
    let mut local: Vec<u32> = vec![u32::MAX; mesh.positions.len()];
    let mut chart: Vec<[f64; 2]> = Vec::new();
    let mut near = Vec::new();
    let mut segs: Vec<Vec<Vec<[[f64; 2]; 2]>>> = reqs
        .iter()
        .map(|r| vec![Vec::new(); r.levels.len()])
        .collect();
    for (f, t) in mesh.triangles.iter().enumerate() {
        let hv = t.map(|v| height[v as usize]);
        let (hlo, hhi) = (hv[0].min(hv[1]).min(hv[2]), hv[0].max(hv[1]).max(hv[2]));
        let mut lt: Option<[u32; 3]> = None;
        for (ri, r) in reqs.iter().enumerate() {
            // the face's depth span below this cap's plane, bit for bit what slice_piece
            // reads (−x − (−d) is −(x − d) exactly, so the negative side's span is the
            // heights' span negated)
            let (lo, hi) = if r.sign < 0.0 {
                (-(hhi - offs[ri]), -(hlo - offs[ri]))
            } else {
                (hlo - offs[ri], hhi - offs[ri])
            };
            if lo > r.reach || hi < 0.0 || piece.origins[f] == r.skip {
                continue;
            }
            let t = *lt.get_or_insert_with(|| {
                near.push(f as u32);
                t.map(|v| {
                    let l = &mut local[v as usize];
                    if *l == u32::MAX {
                        *l = chart.len() as u32;
                        chart.push(first.frame.chart(mesh.positions[v as usize]));
                    }
                    *l
                })
            });
            for (k, &level) in r.levels.iter().enumerate() {
                if !(lo <= level && hi > level) {
                    continue;
                }
                let c = t.map(|v| {
                    let p = chart[v as usize];
                    [p[0] + shift[ri][0], p[1] + shift[ri][1]]
                });
                let h = if r.sign < 0.0 {
                    hv.map(|x| -x - (-offs[ri]))
                } else {
                    hv.map(|x| x - offs[ri])
                };
                let s = h.map(|x| x - level);
                let up = s.map(|x| x > 0.0);
                let mut pts = [[0.0; 2]; 2];
                let mut m = 0;
                for a in 0..3 {
                    let b = (a + 1) % 3;
                    if up[a] != up[b] && m < 2 {
                        let u = s[a] / (s[a] - s[b]);
                        pts[m] = [
                            c[a][0] + u * (c[b][0] - c[a][0]),
                            c[a][1] + u * (c[b][1] - c[a][1]),
                        ];
                        m += 1;
                    }
                }
                if m == 2 {
                    segs[ri][k].push(pts);
                }
            }
        }
    }
    let cell = reqs.iter().map(|r| r.cell).fold(f64::INFINITY, f64::min);
    let grid = FaceGrid::from_charts(&mesh.triangles, |v| local[v as usize], &chart, &near, cell);
    (
        segs.into_iter()
            .map(|per| per.into_iter().map(Shape2::new).collect())
            .collect(),
        Arc::new(grid),
    )
}

/// Faces bucketed by their chart bounding boxes (see the module docs).
#[derive(Clone, Debug, Default)]
pub struct FaceGrid {
    lo: [f64; 2],
    cell: f64,
    dims: [usize; 2],
    /// Face indices per cell (CSR: `items[start[c]..start[c + 1]]`).
    start: Vec<u32>,
    items: Vec<u32>,
    /// Faces whose boxes cover more than [`MAX_CELLS`] cells: listed by every query.
    big: Vec<u32>,
}

/// Most cells a face is listed in; larger faces are listed by every query instead.
const MAX_CELLS: usize = 64;

/// Most cells along a side of a [`FaceGrid`] (cell indices fit in `u16`).
const MAX_DIM: usize = 512;

impl FaceGrid {
    /// Buckets `faces` of `mesh` by their boxes in the chart of `frame`, in cells of at least
    /// `cell` (mm; about the radius the queries will ask for).
    pub fn new(mesh: &Mesh, frame: &Frame, faces: &[u32], cell: f64) -> FaceGrid {
        let chart: Vec<[f64; 2]> = mesh.positions.iter().map(|p| frame.chart(*p)).collect();
        FaceGrid::from_charts(&mesh.triangles, |v| v, &chart, faces, cell)
    }

    /// [`FaceGrid::new`] with the chart points of the faces' vertices given: vertex `v`'s is
    /// `chart[index(v)]` (and `chart` holds no other points: its bounds are the grid's).
    fn from_charts(
        triangles: &[[u32; 3]],
        index: impl Fn(u32) -> u32,
        chart: &[[f64; 2]],
        faces: &[u32],
        cell: f64,
    ) -> FaceGrid {
        if faces.is_empty() {
            return FaceGrid::default();
        }
        let mut lo = [f64::INFINITY; 2];
        let mut hi = [f64::NEG_INFINITY; 2];
        for c in chart {
            for k in 0..2 {
                lo[k] = lo[k].min(c[k]);
                hi[k] = hi[k].max(c[k]);
            }
        }
        let size = (hi[0] - lo[0]).max(hi[1] - lo[1]);
        if !size.is_finite() {
            return FaceGrid::default();
        }
        let cell = cell.max(size / MAX_DIM as f64).max(1e-9);
        let dims = [0, 1].map(|k| (((hi[k] - lo[k]) / cell) as usize + 1).min(MAX_DIM));
        let mut g = FaceGrid {
            lo,
            cell,
            dims,
            start: vec![0; dims[0] * dims[1] + 1],
            items: Vec::new(),
            big: Vec::new(),
        };
        // each vertex's cell once; a face covers the cells between its corners'
        let cells: Vec<[u16; 2]> = chart
            .iter()
            .map(|c| {
                let (x, y) = g.cell_of(*c);
                [x as u16, y as u16]
            })
            .collect();
        let ranges: Vec<[u16; 4]> = faces
            .iter()
            .map(|&f| {
                let t = triangles[f as usize].map(|v| cells[index(v) as usize]);
                [
                    t[0][0].min(t[1][0]).min(t[2][0]),
                    t[0][0].max(t[1][0]).max(t[2][0]),
                    t[0][1].min(t[1][1]).min(t[2][1]),
                    t[0][1].max(t[1][1]).max(t[2][1]),
                ]
            })
            .collect();
        let is_big =
            |r: &[u16; 4]| (r[1] - r[0] + 1) as usize * (r[3] - r[2] + 1) as usize > MAX_CELLS;
        for (r, &f) in ranges.iter().zip(faces) {
            if is_big(r) {
                g.big.push(f);
                continue;
            }
            for y in r[2]..=r[3] {
                for x in r[0]..=r[1] {
                    g.start[y as usize * dims[0] + x as usize + 1] += 1;
                }
            }
        }
        for i in 1..g.start.len() {
            g.start[i] += g.start[i - 1];
        }
        let mut fill = g.start.clone();
        g.items = vec![0; g.start[g.start.len() - 1] as usize];
        for (r, &f) in ranges.iter().zip(faces) {
            if is_big(r) {
                continue;
            }
            for y in r[2]..=r[3] {
                for x in r[0]..=r[1] {
                    let c = y as usize * dims[0] + x as usize;
                    g.items[fill[c] as usize] = f;
                    fill[c] += 1;
                }
            }
        }
        g
    }

    /// The cell of a chart point, clamped to the grid.
    fn cell_of(&self, p: [f64; 2]) -> (usize, usize) {
        let i = |k: usize| -> usize {
            (((p[k] - self.lo[k]) / self.cell).floor().max(0.0) as usize).min(self.dims[k] - 1)
        };
        (i(0), i(1))
    }

    /// Every face whose chart box meets the square around the disc of `radius` at `center`,
    /// sorted, each once.
    pub fn around(&self, center: [f64; 2], radius: f64) -> Vec<u32> {
        let mut out = self.big.clone();
        if self.items.is_empty() {
            return out;
        }
        let (x0, y0) = self.cell_of([center[0] - radius, center[1] - radius]);
        let (x1, y1) = self.cell_of([center[0] + radius, center[1] + radius]);
        for y in y0..=y1 {
            for x in x0..=x1 {
                let c = y * self.dims[0] + x;
                out.extend_from_slice(
                    &self.items[self.start[c] as usize..self.start[c + 1] as usize],
                );
            }
        }
        out.sort_unstable();
        out.dedup();
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sections_and_near_faces_of_a_cube() {
        let cube = tessera_mesh::demo::cube(10.0);
        let b = cube.bbox();
        // the plane z = top, looking into the cube (down)
        let frame = Frame::new([0.0, 0.0, 1.0], b.max[2]);
        let s = slice_piece(
            &cube,
            &frame,
            [0.0, 0.0, -1.0],
            3.0,
            &[1.0, 2.5],
            1.0,
            |_| false,
        );
        // the top's two faces and the eight side faces reach within 3 mm of the top
        assert_eq!(s.near.len(), 10);
        for sec in &s.sections {
            let (lo, hi) = sec.bounds();
            assert!((hi[0] - lo[0] - 10.0).abs() < 1e-9 && (hi[1] - lo[1] - 10.0).abs() < 1e-9);
            let mid = frame.chart([
                (b.min[0] + b.max[0]) / 2.0,
                (b.min[1] + b.max[1]) / 2.0,
                0.0,
            ]);
            assert!(sec.contains(mid));
            assert!((sec.boundary_distance(mid) - 5.0).abs() < 1e-9);
        }
    }

    #[test]
    fn around_lists_every_face_whose_box_meets_the_disc() {
        let m = tessera_mesh::demo::sphere(20.0, 40);
        let frame = Frame::new([0.0, 0.0, 1.0], 0.0);
        let faces: Vec<u32> = (0..m.triangles.len() as u32).collect();
        let g = FaceGrid::new(&m, &frame, &faces, 0.5);
        for (c, r) in [([0.0, 0.0], 3.0), ([12.0, -5.0], 1.0), ([30.0, 30.0], 2.0)] {
            let got = g.around(c, r);
            let want: Vec<u32> = faces
                .iter()
                .copied()
                .filter(|&f| {
                    let p = m.triangles[f as usize].map(|v| frame.chart(m.positions[v as usize]));
                    (0..2).all(|k| {
                        p.iter().map(|q| q[k]).fold(f64::INFINITY, f64::min) <= c[k] + r
                            && p.iter().map(|q| q[k]).fold(f64::NEG_INFINITY, f64::max) >= c[k] - r
                    })
                })
                .collect();
            // a superset of the faces whose boxes meet the square, each once
            assert!(want.iter().all(|f| got.binary_search(f).is_ok()), "{c:?}");
            assert!(got.windows(2).all(|w| w[0] < w[1]));
        }
    }
}
