//! Layouts: where each piece goes for printing or viewing.
//!
//! - **assembled**: every piece where it was (identity), on one plate — for printing all
//!   colours at once on a multi-material printer.
//! - **exploded**: pieces moved apart along their cut normals. Every planar cut plane (found
//!   from the pieces' cap faces, duplicates such as the two halves of a radial plane merged)
//!   pushes each piece by `gap / 2` along the plane's normal, away from the plane on the side
//!   the piece lies. Two pieces that share a cap are thus `gap` further apart across that cap;
//!   slabs spread symmetrically about the middle, radial wedges move outwards along their
//!   bisectors, grid cells spread diagonally. Every curved cap (cylinder, sphere, wave) pushes
//!   its piece by `gap / 2` against the cap's mean outward normal (a wave joint opens across
//!   the wave, a sphere cap or a cylinder cap that is only part of a ring moves outward); a
//!   cap whose normals cancel (a whole ring or ball) pushes the piece away from the model's
//!   centre instead, when the piece is off-centre.
//! - **plates**: for single-colour printers. Each piece is turned to rest on its largest flat
//!   cap (*place on cut*: the cap's outward normal rotated to −z, the piece lifted to z = 0);
//!   if it does not fit the bed that way, the next largest cap is tried (pieces without a cap
//!   keep their orientation). About z the piece is turned to its minimum-area bounding
//!   rectangle. Pieces are then packed, per group, on as few beds as the MaxRects heuristic
//!   (best short side fit, 0° or 90°) finds, inside the margin and `spacing` apart.
//!
//! Guarantees (plates): every piece's bounding box lies inside `[margin, bed − margin]` in x
//! and y and in `[0, bed z]` in z; boxes on the same plate are at least `spacing` apart (they
//! never overlap); a plate holds one group only; a piece that fits in no flat orientation is an
//! error naming it and its size. Deterministic. Complexity: O(n) per piece for orientations,
//! O(k² · f) for packing k pieces with f free rectangles.

use crate::paint::{centroid, Assignment};
use crate::recipe::{LayoutMode, LayoutSpec};
use crate::DesignError;
use serde::Serialize;
use tessera_cut::{FaceOrigin, OriginCode, Piece, Side};
use tessera_mesh::Mesh;

/// Where one piece goes: a plate and an affine map (rotation and translation) applied to it.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Placement {
    /// Plate index into [`Layout::plates`] (0-based).
    pub plate: usize,
    /// Rows of `[R | t]`: a point `p` goes to `R·p + t`.
    pub transform: [[f64; 4]; 3],
}

impl Placement {
    /// The identity on plate `plate`.
    pub fn identity(plate: usize) -> Placement {
        Placement::from_parts(
            [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]],
            [0.0; 3],
            plate,
        )
    }

    /// From a rotation (rows) and a translation.
    pub fn from_parts(r: [[f64; 3]; 3], t: [f64; 3], plate: usize) -> Placement {
        let mut m = [[0.0; 4]; 3];
        for i in 0..3 {
            m[i][..3].copy_from_slice(&r[i]);
            m[i][3] = t[i];
        }
        Placement {
            plate,
            transform: m,
        }
    }

    /// The rotation part (rows).
    pub fn rotation(&self) -> [[f64; 3]; 3] {
        let m = &self.transform;
        [
            [m[0][0], m[0][1], m[0][2]],
            [m[1][0], m[1][1], m[1][2]],
            [m[2][0], m[2][1], m[2][2]],
        ]
    }

    /// The translation part.
    pub fn translation(&self) -> [f64; 3] {
        [
            self.transform[0][3],
            self.transform[1][3],
            self.transform[2][3],
        ]
    }

    /// Maps a point.
    pub fn apply_point(&self, p: [f64; 3]) -> [f64; 3] {
        let m = &self.transform;
        let mut out = [0.0; 3];
        for (i, o) in out.iter_mut().enumerate() {
            *o = m[i][0] * p[0] + m[i][1] * p[1] + m[i][2] * p[2] + m[i][3];
        }
        out
    }
}

/// A copy of `mesh` moved by `placement`.
pub fn apply(mesh: &Mesh, placement: &Placement) -> Mesh {
    let mut m = mesh.clone();
    m.transform(placement.rotation(), placement.translation());
    m
}

/// One print plate (or, for assembled and exploded layouts, the one scene).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Plate {
    /// The group printed on it (`all` for assembled and exploded layouts).
    pub group: String,
    /// Its number within the group (1-based).
    pub number: usize,
    /// Bed size (x, y, max height) in mm.
    pub bed: [f64; 3],
}

/// A whole layout.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Layout {
    /// One per piece, in piece order.
    pub placements: Vec<Placement>,
    /// The plates, groups in order of first use.
    pub plates: Vec<Plate>,
}

impl Layout {
    /// The 0-based plate of every piece, in piece order (for
    /// `tessera_io::threemf::write_3mf_plates`).
    pub fn plate_of(&self) -> Vec<usize> {
        self.placements.iter().map(|p| p.plate).collect()
    }

    /// The pieces (0-based indices) on each plate, plates in order (one preview per plate).
    pub fn plate_members(&self) -> Vec<Vec<usize>> {
        let mut out = vec![Vec::new(); self.plates.len()];
        for (i, p) in self.placements.iter().enumerate() {
            if let Some(m) = out.get_mut(p.plate) {
                m.push(i);
            }
        }
        out
    }
}

/// What layout needs to know about a piece.
#[derive(Clone, Copy, Debug)]
pub struct LayoutPiece<'a> {
    /// Piece number (1-based), for errors.
    pub id: usize,
    /// The piece.
    pub mesh: &'a Mesh,
    /// Per-face provenance (caps are where pieces can rest and what explodes them).
    pub origins: &'a [OriginCode],
    /// The piece's group (plates hold one group each).
    pub group: &'a str,
}

/// The layout view of cut pieces and their colours (piece numbers from 1, groups from the
/// assignments); `assignments` is in piece order.
pub fn layout_pieces<'a>(
    pieces: &'a [Piece],
    assignments: &'a [Assignment],
) -> Vec<LayoutPiece<'a>> {
    pieces
        .iter()
        .zip(assignments)
        .enumerate()
        .map(|(i, (p, a))| LayoutPiece {
            id: i + 1,
            mesh: &p.mesh,
            origins: &p.origins,
            group: &a.group,
        })
        .collect()
}

/// Lays out the pieces of a cut, grouped by their paint assignments (same order).
///
/// ```
/// use tessera_cut::{cut, CutOptions, CutSet};
/// use tessera_design::{layout, LayoutMode, LayoutSpec, PaintSpec, Palette, PieceInfo};
/// let r = cut(&tessera_mesh::demo::cube(20.0), &[CutSet::parse("slabs", "z:2").unwrap()],
///             &CutOptions::default()).unwrap();
/// let a = tessera_design::paint::paint(&PieceInfo::from_cut(&r), &PaintSpec::default(),
///                                      &Palette::builtin("mono").unwrap()).unwrap();
/// let spec = LayoutSpec { mode: LayoutMode::Plates, ..LayoutSpec::default() };
/// let l = layout::layout_cut(&r.pieces, &a, &spec).unwrap();
/// assert_eq!(l.plates.len(), 2); // two colours, one plate each
/// let top = layout::apply(&r.pieces[1].mesh, &l.placements[1]);
/// assert!(top.bbox().min[2].abs() < 1e-9); // rests on its cut face
/// ```
pub fn layout_cut(
    pieces: &[Piece],
    assignments: &[Assignment],
    spec: &LayoutSpec,
) -> Result<Layout, DesignError> {
    if pieces.len() != assignments.len() {
        return Err(DesignError::Mismatch(format!(
            "{} pieces but {} colour assignments",
            pieces.len(),
            assignments.len()
        )));
    }
    let items = layout_pieces(pieces, assignments);
    layout(&items, spec)
}

/// Lays out pieces as `spec.mode` says (see the module docs).
pub fn layout(pieces: &[LayoutPiece], spec: &LayoutSpec) -> Result<Layout, DesignError> {
    spec.validate()?;
    for p in pieces {
        p.mesh.validate().map_err(|e| DesignError::InvalidMesh {
            piece: p.id,
            message: e.to_string(),
        })?;
    }
    let scene = || {
        vec![Plate {
            group: "all".into(),
            number: 1,
            bed: spec.bed,
        }]
    };
    match spec.mode {
        LayoutMode::Assembled => Ok(Layout {
            placements: pieces.iter().map(|_| Placement::identity(0)).collect(),
            plates: scene(),
        }),
        LayoutMode::Exploded => Ok(Layout {
            placements: exploded(pieces, spec.gap),
            plates: scene(),
        }),
        LayoutMode::Plates => plates(pieces, spec),
    }
}

use tessera_mesh::vec3::{cross, dot, norm, scale};

/// A planar cap of a piece: its cap faces of one (set, plane, side).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct FlatCap {
    /// Cutting set.
    pub set: u16,
    /// Plane within the set.
    pub plane: u32,
    /// Which side of the plane the piece is on.
    pub side: Side,
    /// Outward unit normal (out of the piece).
    pub normal: [f64; 3],
    /// `normal · p` for points of the cap.
    pub offset: f64,
    /// Cap area (mm²).
    pub area: f64,
}

/// The piece's caps that are flat (every cap vertex on one plane, all normals agreeing) and
/// supporting (the whole piece on the inner side), largest area first (ties: set, plane).
pub fn flat_caps(mesh: &Mesh, origins: &[OriginCode]) -> Vec<FlatCap> {
    struct Acc {
        key: (u16, u32, Side),
        nsum: [f64; 3],
        area: f64,
        faces: Vec<usize>,
    }
    let mut accs: Vec<Acc> = Vec::new();
    for (f, o) in origins.iter().enumerate().take(mesh.triangles.len()) {
        if let FaceOrigin::Cap { set, plane, side } = o.unpack() {
            let n = mesh.triangle_normal(f);
            let key = (set, plane, side);
            let i = match accs.iter().position(|a| a.key == key) {
                Some(i) => i,
                None => {
                    accs.push(Acc {
                        key,
                        nsum: [0.0; 3],
                        area: 0.0,
                        faces: Vec::new(),
                    });
                    accs.len() - 1
                }
            };
            let a = &mut accs[i];
            a.nsum = [a.nsum[0] + n[0], a.nsum[1] + n[1], a.nsum[2] + n[2]];
            a.area += 0.5 * norm(n);
            a.faces.push(f);
        }
    }
    let diag = mesh.bbox().diagonal();
    let tol = 1e-9 * diag.max(1.0);
    let mut out = Vec::new();
    for a in accs {
        let len = norm(a.nsum);
        if !(a.area > 0.0 && len > 0.0 && 0.5 * len >= (1.0 - 1e-9) * a.area) {
            continue; // not flat (normals disagree)
        }
        let n = scale(a.nsum, 1.0 / len);
        let p0 = mesh.positions[mesh.triangles[a.faces[0]][0] as usize];
        let d = dot(n, p0);
        let flat = a.faces.iter().all(|&f| {
            mesh.triangles[f]
                .iter()
                .all(|&v| (dot(n, mesh.positions[v as usize]) - d).abs() <= tol)
        });
        let supporting = mesh.positions.iter().all(|p| dot(n, *p) <= d + tol);
        if flat && supporting {
            out.push(FlatCap {
                set: a.key.0,
                plane: a.key.1,
                side: a.key.2,
                normal: n,
                offset: d,
                area: a.area,
            });
        }
    }
    out.sort_by(|a, b| {
        b.area
            .total_cmp(&a.area)
            .then(a.set.cmp(&b.set))
            .then(a.plane.cmp(&b.plane))
    });
    out
}

/// The rotation (rows) taking unit vector `n` to −z (the shortest one; a half turn about x for
/// `n = +z`).
pub fn rotation_to_down(n: [f64; 3]) -> [[f64; 3]; 3] {
    let b = [0.0, 0.0, -1.0];
    let c = dot(n, b);
    if c > 1.0 - 1e-15 {
        return [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
    }
    if c < -1.0 + 1e-15 {
        return [[1.0, 0.0, 0.0], [0.0, -1.0, 0.0], [0.0, 0.0, -1.0]];
    }
    let v = cross(n, b);
    let k = 1.0 / (1.0 + c);
    let vx = [[0.0, -v[2], v[1]], [v[2], 0.0, -v[0]], [-v[1], v[0], 0.0]];
    let mut r = [[0.0; 3]; 3];
    for i in 0..3 {
        for j in 0..3 {
            let vx2: f64 = (0..3).map(|m| vx[i][m] * vx[m][j]).sum();
            r[i][j] = if i == j { 1.0 } else { 0.0 } + vx[i][j] + k * vx2;
        }
    }
    r
}

fn matmul(a: [[f64; 3]; 3], b: [[f64; 3]; 3]) -> [[f64; 3]; 3] {
    let mut r = [[0.0; 3]; 3];
    for i in 0..3 {
        for j in 0..3 {
            r[i][j] = (0..3).map(|m| a[i][m] * b[m][j]).sum();
        }
    }
    r
}

fn rot_z(angle: f64) -> [[f64; 3]; 3] {
    let (s, c) = angle.sin_cos();
    [[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]]
}

fn rotate(r: &[[f64; 3]; 3], p: [f64; 3]) -> [f64; 3] {
    [dot(r[0], p), dot(r[1], p), dot(r[2], p)]
}

/// Bounding box (min, max) of the mesh's referenced vertices under a rotation.
fn rotated_bounds(mesh: &Mesh, r: &[[f64; 3]; 3]) -> ([f64; 3], [f64; 3]) {
    let mut lo = [f64::INFINITY; 3];
    let mut hi = [f64::NEG_INFINITY; 3];
    for p in &mesh.positions {
        let q = rotate(r, *p);
        for k in 0..3 {
            lo[k] = lo[k].min(q[k]);
            hi[k] = hi[k].max(q[k]);
        }
    }
    (lo, hi)
}

/// The angle about z that turns the xy projection of the points to its minimum-area bounding
/// rectangle (rotating calipers over the convex hull; 0 for degenerate input).
fn min_area_angle(points: &[[f64; 2]]) -> f64 {
    let hull = convex_hull(points);
    if hull.len() < 3 {
        return 0.0;
    }
    let mut best = (f64::INFINITY, 0.0);
    for i in 0..hull.len() {
        let a = hull[i];
        let b = hull[(i + 1) % hull.len()];
        let e = [b[0] - a[0], b[1] - a[1]];
        let len = (e[0] * e[0] + e[1] * e[1]).sqrt();
        if len <= 0.0 {
            continue;
        }
        let u = [e[0] / len, e[1] / len];
        let (mut u0, mut u1, mut v0, mut v1) = (
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::INFINITY,
            f64::NEG_INFINITY,
        );
        for p in &hull {
            let x = p[0] * u[0] + p[1] * u[1];
            let y = -p[0] * u[1] + p[1] * u[0];
            u0 = u0.min(x);
            u1 = u1.max(x);
            v0 = v0.min(y);
            v1 = v1.max(y);
        }
        let area = (u1 - u0) * (v1 - v0);
        if area < best.0 * (1.0 - 1e-12) {
            // rotate by −θ so the edge direction becomes +x
            best = (area, -u[1].atan2(u[0]));
        }
    }
    best.1
}

/// Andrew's monotone chain; counter-clockwise, no collinear points.
fn convex_hull(points: &[[f64; 2]]) -> Vec<[f64; 2]> {
    let mut p: Vec<[f64; 2]> = points.to_vec();
    p.sort_by(|a, b| a[0].total_cmp(&b[0]).then(a[1].total_cmp(&b[1])));
    p.dedup();
    if p.len() < 3 {
        return p;
    }
    let turn = |o: [f64; 2], a: [f64; 2], b: [f64; 2]| {
        (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])
    };
    let mut h: Vec<[f64; 2]> = Vec::with_capacity(2 * p.len());
    for &q in &p {
        while h.len() >= 2 && turn(h[h.len() - 2], h[h.len() - 1], q) <= 0.0 {
            h.pop();
        }
        h.push(q);
    }
    let lower = h.len() + 1;
    for &q in p.iter().rev().skip(1) {
        while h.len() >= lower && turn(h[h.len() - 2], h[h.len() - 1], q) <= 0.0 {
            h.pop();
        }
        h.push(q);
    }
    h.pop();
    h
}

/// Exploded placements (see the module docs): each piece moved by `gap / 2` along the normal
/// of every distinct planar cut plane, away from it.
pub fn exploded(pieces: &[LayoutPiece], gap: f64) -> Vec<Placement> {
    // Distinct planes (unit normal, offset), from every piece's flat caps.
    let mut diag: f64 = 0.0;
    for p in pieces {
        let d = p.mesh.bbox().diagonal();
        if d.is_finite() {
            diag = diag.max(d);
        }
    }
    let tol = 1e-6 * diag.max(1.0);
    let mut planes: Vec<([f64; 3], f64)> = Vec::new();
    for p in pieces {
        for c in flat_caps(p.mesh, p.origins) {
            // plane normal pointing out of the cap's side: the piece is on n·x < d
            let (n, d) = (c.normal, c.offset);
            let dup = planes.iter().any(|(m, e)| {
                let s = dot(*m, n);
                (s > 1.0 - 1e-9 && (e - d).abs() <= tol)
                    || (s < -1.0 + 1e-9 && (e + d).abs() <= tol)
            });
            if !dup {
                planes.push((n, d));
            }
        }
    }
    // The model's centre: the middle of all pieces' bounding boxes.
    let mut all = tessera_mesh::Aabb::EMPTY;
    for p in pieces {
        all = all.union(&p.mesh.bbox());
    }
    let centre = all.center();
    pieces
        .iter()
        .map(|p| {
            let c = centroid(p.mesh);
            let mut t = [0.0; 3];
            for (n, d) in &planes {
                let s = dot(*n, c) - d;
                if s.abs() <= tol {
                    continue;
                }
                let k = if s > 0.0 { 0.5 * gap } else { -0.5 * gap };
                for i in 0..3 {
                    t[i] += k * n[i];
                }
            }
            for (mean, ratio) in curved_caps(p.mesh, p.origins) {
                let dir = if ratio >= 0.25 {
                    scale(mean, -1.0)
                } else {
                    let away = [c[0] - centre[0], c[1] - centre[1], c[2] - centre[2]];
                    let len = norm(away);
                    if len <= 1e-3 * diag.max(1.0) {
                        continue;
                    }
                    scale(away, 1.0 / len)
                };
                for i in 0..3 {
                    t[i] += 0.5 * gap * dir[i];
                }
            }
            Placement::from_parts([[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]], t, 0)
        })
        .collect()
}

/// The piece's curved caps (cap faces of one set and surface that are not one flat,
/// supporting plane): per cap the unit mean outward normal (area-weighted) and how much the
/// normals agree (|Σ n·a| / Σ a: 1 for a flat cap, 0 for a whole ring or ball).
fn curved_caps(mesh: &Mesh, origins: &[OriginCode]) -> Vec<([f64; 3], f64)> {
    let flat: Vec<(u16, u32, Side)> = flat_caps(mesh, origins)
        .iter()
        .map(|c| (c.set, c.plane, c.side))
        .collect();
    // (cap key, Σ face normal (twice the area-weighted normal), Σ |face normal|)
    type Acc = ((u16, u32, Side), [f64; 3], f64);
    let mut accs: Vec<Acc> = Vec::new();
    for (f, o) in origins.iter().enumerate().take(mesh.triangles.len()) {
        if let FaceOrigin::Cap { set, plane, side } = o.unpack() {
            let key = (set, plane, side);
            if flat.contains(&key) {
                continue;
            }
            let n = mesh.triangle_normal(f);
            let i = match accs.iter().position(|a| a.0 == key) {
                Some(i) => i,
                None => {
                    accs.push((key, [0.0; 3], 0.0));
                    accs.len() - 1
                }
            };
            let a = &mut accs[i];
            a.1 = [a.1[0] + n[0], a.1[1] + n[1], a.1[2] + n[2]];
            a.2 += norm(n);
        }
    }
    accs.into_iter()
        .filter(|a| a.2 > 0.0)
        .map(|(_, sum, area)| {
            let len = norm(sum);
            let unit = if len > 0.0 {
                scale(sum, 1.0 / len)
            } else {
                [0.0; 3]
            };
            (unit, len / area)
        })
        .collect()
}

/// A piece turned to rest on the bed: its rotation and its footprint.
struct Oriented {
    rot: [[f64; 3]; 3],
    size: [f64; 3],
}

/// The orientations a piece may be printed in, best first: its flat caps by area (each
/// turned about z to its minimum-area rectangle), or its own orientation without caps.
fn orientations(mesh: &Mesh, origins: &[OriginCode]) -> Vec<Oriented> {
    let caps = flat_caps(mesh, origins);
    let mut rots: Vec<[[f64; 3]; 3]> = caps.iter().map(|c| rotation_to_down(c.normal)).collect();
    if rots.is_empty() {
        rots.push(rotation_to_down([0.0, 0.0, -1.0]));
    }
    let mut out = Vec::new();
    for r in rots {
        let pts: Vec<[f64; 2]> = mesh
            .positions
            .iter()
            .map(|p| {
                let q = rotate(&r, *p);
                [q[0], q[1]]
            })
            .collect();
        let a = min_area_angle(&pts);
        for angle in [a, 0.0] {
            let rot = matmul(rot_z(angle), r);
            let (lo, hi) = rotated_bounds(mesh, &rot);
            out.push(Oriented {
                rot,
                size: [hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]],
            });
            if a == 0.0 {
                break;
            }
        }
    }
    out
}

fn plates(pieces: &[LayoutPiece], spec: &LayoutSpec) -> Result<Layout, DesignError> {
    let bed = spec.bed;
    let m = spec.margin;
    let s = spec.piece_spacing();
    let inner = [bed[0] - 2.0 * m, bed[1] - 2.0 * m];
    let eps = 1e-9 * (bed[0] + bed[1]);
    let fits = |w: f64, h: f64| {
        (w <= inner[0] + eps && h <= inner[1] + eps) || (h <= inner[0] + eps && w <= inner[1] + eps)
    };

    // Orientation per piece.
    let mut chosen: Vec<Oriented> = Vec::with_capacity(pieces.len());
    for p in pieces {
        let cands = orientations(p.mesh, p.origins);
        let pick = cands
            .iter()
            .position(|o| o.size[2] <= bed[2] + eps && fits(o.size[0], o.size[1]));
        match pick {
            Some(i) => {
                let mut it = cands.into_iter();
                if let Some(o) = it.nth(i) {
                    chosen.push(o);
                }
            }
            None => {
                let best = cands
                    .iter()
                    .min_by(|a, b| (a.size[0] * a.size[1]).total_cmp(&(b.size[0] * b.size[1])))
                    .map(|o| o.size)
                    .unwrap_or([f64::NAN; 3]);
                return Err(DesignError::PieceTooBig {
                    piece: p.id,
                    size: best.map(|v| (v * 1000.0).round() / 1000.0),
                    bed,
                    margin: m,
                });
            }
        }
    }

    // Groups in order of first use.
    let mut groups: Vec<&str> = Vec::new();
    for p in pieces {
        if !groups.contains(&p.group) {
            groups.push(p.group);
        }
    }
    let mut placements: Vec<Option<Placement>> = vec![None; pieces.len()];
    let mut plates_out: Vec<Plate> = Vec::new();
    for g in groups {
        let members: Vec<usize> = (0..pieces.len())
            .filter(|&i| pieces[i].group == g)
            .collect();
        let sizes: Vec<[f64; 2]> = members
            .iter()
            .map(|&i| [chosen[i].size[0], chosen[i].size[1]])
            .collect();
        let packed = pack(&sizes, inner, s).map_err(|k| {
            let i = members[k];
            DesignError::PieceTooBig {
                piece: pieces[i].id,
                size: chosen[i].size,
                bed,
                margin: m,
            }
        })?;
        let base = plates_out.len();
        let nplates = packed.iter().map(|p| p.plate + 1).max().unwrap_or(0);
        for k in 0..nplates {
            plates_out.push(Plate {
                group: g.to_string(),
                number: k + 1,
                bed,
            });
        }
        for (k, pk) in packed.iter().enumerate() {
            let i = members[k];
            let mut rot = chosen[i].rot;
            if pk.rotated {
                // an exact quarter turn about z
                let q = [[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]];
                rot = matmul(q, chosen[i].rot);
            }
            let (lo, _) = rotated_bounds(pieces[i].mesh, &rot);
            let t = [m + pk.x - lo[0], m + pk.y - lo[1], -lo[2]];
            placements[i] = Some(Placement::from_parts(rot, t, base + pk.plate));
        }
    }
    Ok(Layout {
        placements: placements
            .into_iter()
            .map(|p| p.unwrap_or_else(|| Placement::identity(0)))
            .collect(),
        plates: plates_out,
    })
}

/// Where [`pack`] put a rectangle.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Packed {
    /// Bin (plate) index, from 0.
    pub plate: usize,
    /// Lower-left corner x inside the bin.
    pub x: f64,
    /// Lower-left corner y inside the bin.
    pub y: f64,
    /// True when placed turned by 90° (width along y).
    pub rotated: bool,
}

#[derive(Clone, Copy, Debug)]
struct Rect {
    x: f64,
    y: f64,
    w: f64,
    h: f64,
}

impl Rect {
    fn contains(&self, o: &Rect) -> bool {
        o.x >= self.x
            && o.y >= self.y
            && o.x + o.w <= self.x + self.w
            && o.y + o.h <= self.y + self.h
    }
}

/// MaxRects packing of `sizes` (w, h) into bins of size `bin`, at least `spacing` apart, as
/// few bins as the heuristic finds: largest first, each into the first bin where it fits
/// (best short side fit, 0° or 90°). `Err(i)` if rectangle `i` fits no empty bin.
pub fn pack(sizes: &[[f64; 2]], bin: [f64; 2], spacing: f64) -> Result<Vec<Packed>, usize> {
    let eps = 1e-9 * (bin[0] + bin[1]).max(1.0);
    // Inflate by the spacing: each rectangle takes w + s, the bin gets one extra s.
    let area = [bin[0] + spacing, bin[1] + spacing];
    let mut order: Vec<usize> = (0..sizes.len()).collect();
    order.sort_by(|&a, &b| {
        let ka = sizes[a][0].max(sizes[a][1]);
        let kb = sizes[b][0].max(sizes[b][1]);
        kb.total_cmp(&ka)
            .then((sizes[b][0] * sizes[b][1]).total_cmp(&(sizes[a][0] * sizes[a][1])))
            .then(a.cmp(&b))
    });
    let mut bins: Vec<Vec<Rect>> = Vec::new();
    let mut out = vec![
        Packed {
            plate: 0,
            x: 0.0,
            y: 0.0,
            rotated: false
        };
        sizes.len()
    ];
    for i in order {
        let [w, h] = sizes[i];
        if !(w.is_finite() && h.is_finite() && w >= 0.0 && h >= 0.0) {
            return Err(i);
        }
        let (iw, ih) = (w + spacing, h + spacing);
        let mut placed = None;
        for (b, free) in bins.iter().enumerate() {
            if let Some(p) = best_fit(free, iw, ih, eps) {
                placed = Some((b, p));
                break;
            }
        }
        let (b, (x, y, rotated)) = match placed {
            Some(p) => p,
            None => {
                let free = vec![Rect {
                    x: 0.0,
                    y: 0.0,
                    w: area[0],
                    h: area[1],
                }];
                let p = best_fit(&free, iw, ih, eps).ok_or(i)?;
                bins.push(free);
                (bins.len() - 1, p)
            }
        };
        let (pw, ph) = if rotated { (ih, iw) } else { (iw, ih) };
        split(&mut bins[b], Rect { x, y, w: pw, h: ph });
        out[i] = Packed {
            plate: b,
            x,
            y,
            rotated,
        };
    }
    Ok(out)
}

/// Position and turn of a placed rectangle: (x, y, rotated).
type Spot = (f64, f64, bool);

fn best_fit(free: &[Rect], w: f64, h: f64, eps: f64) -> Option<Spot> {
    let mut best: Option<([f64; 4], Spot)> = None;
    for r in free {
        for (rw, rh, rot) in [(w, h, false), (h, w, true)] {
            if rw <= r.w + eps && rh <= r.h + eps {
                let short = (r.w - rw).min(r.h - rh);
                let long = (r.w - rw).max(r.h - rh);
                let key = [short, long, r.y, r.x];
                let better = match &best {
                    None => true,
                    Some((k, _)) => key < *k,
                };
                if better {
                    best = Some((key, (r.x, r.y, rot)));
                }
            }
        }
    }
    best.map(|b| b.1)
}

fn split(free: &mut Vec<Rect>, used: Rect) {
    let mut next: Vec<Rect> = Vec::with_capacity(free.len() + 4);
    for r in free.iter() {
        let overlap = used.x < r.x + r.w
            && used.x + used.w > r.x
            && used.y < r.y + r.h
            && used.y + used.h > r.y;
        if !overlap {
            next.push(*r);
            continue;
        }
        if used.x > r.x {
            next.push(Rect {
                x: r.x,
                y: r.y,
                w: used.x - r.x,
                h: r.h,
            });
        }
        if used.x + used.w < r.x + r.w {
            let x = used.x + used.w;
            next.push(Rect {
                x,
                y: r.y,
                w: r.x + r.w - x,
                h: r.h,
            });
        }
        if used.y > r.y {
            next.push(Rect {
                x: r.x,
                y: r.y,
                w: r.w,
                h: used.y - r.y,
            });
        }
        if used.y + used.h < r.y + r.h {
            let y = used.y + used.h;
            next.push(Rect {
                x: r.x,
                y,
                w: r.w,
                h: r.y + r.h - y,
            });
        }
    }
    // prune rectangles contained in others (keep the first of equal ones)
    let mut keep = vec![true; next.len()];
    for i in 0..next.len() {
        if !keep[i] {
            continue;
        }
        for j in 0..next.len() {
            if i != j
                && keep[j]
                && next[j].contains(&next[i])
                && !(next[i].contains(&next[j]) && j > i)
            {
                keep[i] = false;
                break;
            }
        }
    }
    *free = next
        .into_iter()
        .zip(keep)
        .filter_map(|(r, k)| k.then_some(r))
        .collect();
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rotation_to_down_maps_normal() {
        for n in [
            [0.0, 0.0, 1.0],
            [0.0, 0.0, -1.0],
            [1.0, 0.0, 0.0],
            [0.6, 0.0, 0.8],
            [-0.48, 0.6, -0.64],
        ] {
            let r = rotation_to_down(n);
            let q = rotate(&r, n);
            assert!(
                (q[0]).abs() < 1e-12 && (q[1]).abs() < 1e-12 && (q[2] + 1.0).abs() < 1e-12,
                "{n:?} -> {q:?}"
            );
            // orthonormal with determinant 1
            assert!((dot(r[0], cross(r[1], r[2])) - 1.0).abs() < 1e-12);
        }
    }

    #[test]
    fn hull_and_min_rect() {
        // a square turned by 30°: min-area angle undoes it
        let th = 30f64.to_radians();
        let pts: Vec<[f64; 2]> = [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0], [0.5, 0.5]]
            .iter()
            .map(|p| {
                [
                    p[0] * th.cos() - p[1] * th.sin(),
                    p[0] * th.sin() + p[1] * th.cos(),
                ]
            })
            .collect();
        assert_eq!(convex_hull(&pts).len(), 4);
        let a = min_area_angle(&pts);
        let r = rot_z(a);
        let xs: Vec<f64> = pts
            .iter()
            .map(|p| r[0][0] * p[0] + r[0][1] * p[1])
            .collect();
        let w = xs.iter().cloned().fold(f64::NEG_INFINITY, f64::max)
            - xs.iter().cloned().fold(f64::INFINITY, f64::min);
        assert!((w - 1.0).abs() < 1e-9, "{w}");
    }

    #[test]
    fn pack_fills_second_bin() {
        let sizes = [[60.0, 60.0]; 5];
        let p = pack(&sizes, [130.0, 130.0], 10.0).unwrap();
        assert_eq!(p.iter().filter(|q| q.plate == 0).count(), 4);
        assert_eq!(p.iter().filter(|q| q.plate == 1).count(), 1);
        assert_eq!(pack(&[[10.0, 200.0]], [100.0, 100.0], 0.0), Err(0));
        // rotation lets a long piece fit
        let p = pack(&[[150.0, 20.0]], [30.0, 160.0], 0.0).unwrap();
        assert!(p[0].rotated);
    }
}
