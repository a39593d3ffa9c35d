//! # tessera-connect
//!
//! Connectors for pieces printed separately: dowels (a hole in each piece and a pin printed
//! on its own), plugs (a peg on one piece, a hole in the other), keys (a square or hexagonal
//! plug that also locks rotation) and magnet pockets — placed automatically on every planar
//! cap of a cut and built into the pieces so that every piece stays closed. A step between
//! *segment* and *paint* in Tessera's pipeline (**load → repair → segment → connect → paint →
//! arrange → export**): it reads and rewrites a [`tessera_cut::CutResult`], and
//! `tessera-design` (recipes) and `tessera-pipeline` call it.
//!
//! ## Catalogue
//! - [`spec`]: [`ConnectorSpec`] (kind, shape, size, depth, clearance, wall, chamfer,
//!   spacing, count, which set / plane), its `KIND:key=value,...` spelling, and the
//!   [`spec::Profile`]s of the solids it adds and removes (exact volumes).
//! - [`region`]: where a connector fits — intersections of 2D regions, their pole of
//!   inaccessibility, farthest-point spreading.
//! - [`build`]: a cap re-triangulated around connector outlines (our CDT) with the connectors'
//!   walls and ends sharing its vertices; pins as solids of their own.
//! - [`coupon`]: the calibration coupon (one connector at several clearances).
//! - [`geom`]: frames on planes, segment–triangle distance.
//! - [`connect`]: the whole step; [`ConnectReport`] lists every connector and every cap that
//!   got none, with the reason.
//!
//! ## Placement
//! For a cap between a piece A (negative side of the plane) and a piece B (positive side),
//! the connector's centre must lie in the cap of A and the cap of B and, for each side that
//! gets a hole of depth `D`, in that piece's cross-sections at depths `D/2`, `D` and
//! `D + wall` — each region eroded by the connector's outer radius plus the wall. So a hole
//! never breaks through a thin part of its piece. The first connector goes to the pole of
//! inaccessibility of that intersection; further ones are spread by farthest-point sampling,
//! at least `spacing` apart, up to `count`. A cap that takes one round connector only gets a
//! second one as close as the two fit, so the pieces cannot turn; where no second fits, a
//! square one of the same size (which locks rotation) replaces it if that fits; otherwise the
//! cap is listed ([`ConnectReport::can_turn`]). Every hole is then checked in 3D ([`hole_clear`]): no
//! face of its piece other than the cap it opens on comes closer than the wall to the hole's
//! walls and floor. Caps where none fits are listed in [`ConnectReport::skipped`].
//!
//! ## Guarantees
//! Every piece stays closed (checked after each cap is rebuilt; a cap whose rebuild would not
//! be closed is left as it was and listed). The pieces' volume changes by exactly the
//! connectors' profile volumes (holes removed, pegs added) up to rounding; pins are pieces of
//! their own, appended after the cut's pieces.
//!
//! ## Complexity
//! Per cap: O(f) to slice the two pieces' f faces at the depths, O(q·√s) for q clearance
//! queries over s section segments, O(k·f) for the 3D check of k connectors, and the cap's
//! re-triangulation.
//!
//! ```
//! use tessera_connect::{connect, ConnectorSpec};
//! let cube = tessera_mesh::demo::cube(40.0);
//! let sets = [tessera_cut::CutSet::parse("slabs", "z:2").unwrap()];
//! let mut cut = tessera_cut::cut(&cube, &sets, &Default::default()).unwrap();
//! let spec = ConnectorSpec::parse("dowel:d=5,depth=6").unwrap();
//! let report = connect(&mut cut, &[spec]).unwrap();
//! assert_eq!(report.connectors.len(), 2); // two dowels, so the halves cannot turn
//! assert_eq!(cut.pieces.len(), 4); // two halves, two pins
//! assert!(cut.pieces.iter().all(|p| tessera_mesh::topology::check_closed(&p.mesh).is_ok()));
//! ```

pub mod build;
pub mod coupon;
mod error;
pub mod geom;
pub mod region;
pub mod spec;

pub use error::ConnectError;
pub use spec::{ConnectorSpec, Kind, Shape};

use build::{boundary_edges, build_on_cap, cap_faces, pin_mesh, Feature};
use geom::{dot, Frame};
use rayon::prelude::*;
use region::{candidates, pole, spread, Region, Shape2};
use serde::Serialize;
use tessera_cut::{CutResult, FaceOrigin, OriginCode, Piece, Side};
use tessera_mesh::Mesh;

/// One connector placed.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Connector {
    /// Its index (the faces' [`FaceOrigin::Connector`] provenance).
    pub index: u32,
    /// Dowel, plug, key or magnet.
    pub kind: Kind,
    /// Shape spelling (`cylinder`, `square`, `hex`, ...).
    pub shape: String,
    /// Cutting set (0-based, as in [`tessera_cut::CapInfo`]).
    pub set: usize,
    /// Plane within the set (0-based).
    pub plane: u32,
    /// The pieces (indices into the cut's pieces): below the plane (negative side), above.
    pub pieces: [u32; 2],
    /// Centre on the cap (mm).
    pub position: [f64; 3],
    /// Unit axis, the plane's normal (from the first piece toward the second).
    pub axis: [f64; 3],
    /// Nominal diameter of the pin, peg or magnet (mm; across flats for prisms).
    pub size: f64,
    /// Depth per side (mm; the magnet's height for magnets).
    pub depth: f64,
    /// Clearance per side (mm).
    pub clearance: f64,
    /// Minimum wall kept around it (mm).
    pub wall: f64,
    /// Hole depth in each piece (0: a peg on that side).
    pub hole_depth: [f64; 2],
    /// Volume removed from each piece (holes).
    pub removed: [f64; 2],
    /// Volume added to each piece (pegs).
    pub added: [f64; 2],
    /// The pin's piece index and volume, for dowels.
    pub pin: Option<(u32, f64)>,
}

/// Why a cap got no connector.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(rename_all = "snake_case", tag = "reason")]
pub enum SkipReason {
    /// The cap (with the cross-sections at the connector's depth) is too small: its deepest
    /// point is `room` mm from an edge, the connector needs `needed` mm.
    TooSmall {
        /// Largest distance from the region's edges (mm; negative: no common region).
        room: f64,
        /// Outer radius plus wall (mm).
        needed: f64,
    },
    /// The cap is curved (connectors go on planar caps only for now).
    Curved,
    /// The cap could not be rebuilt around the connectors (it is left as cut).
    Build {
        /// What went wrong.
        message: String,
    },
}

/// A cap that got no connector.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Skipped {
    /// Cutting set (0-based).
    pub set: usize,
    /// Plane (0-based).
    pub plane: u32,
    /// The two pieces.
    pub pieces: [u32; 2],
    /// Why.
    #[serde(flatten)]
    pub reason: SkipReason,
}

/// A cap with a single round connector: the two pieces can still turn about it.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct CapRef {
    /// Cutting set (0-based).
    pub set: usize,
    /// Plane (0-based).
    pub plane: u32,
    /// The two pieces.
    pub pieces: [u32; 2],
}

/// What [`connect`] did.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct ConnectReport {
    /// Every connector, in order of their indices.
    pub connectors: Vec<Connector>,
    /// Caps that got none.
    pub skipped: Vec<Skipped>,
    /// Caps with one round connector only.
    pub can_turn: Vec<CapRef>,
    /// Pieces of the cut before the pins were appended (pins are `pieces[cut_pieces..]`).
    pub cut_pieces: usize,
}

impl ConnectReport {
    /// The volume each piece gained minus what it lost (pins: their whole volume), indexed
    /// like the pieces after [`connect`].
    pub fn volume_change(&self, pieces: usize) -> Vec<f64> {
        let mut v = vec![0.0; pieces];
        for c in &self.connectors {
            for s in 0..2 {
                if let Some(x) = v.get_mut(c.pieces[s] as usize) {
                    *x += c.added[s] - c.removed[s];
                }
            }
            if let Some((p, vol)) = c.pin {
                if let Some(x) = v.get_mut(p as usize) {
                    *x += vol;
                }
            }
        }
        v
    }
}

/// The spec for cap `(set, plane)`: the first naming both, else the first naming the set
/// without a plane, else the first naming neither.
fn spec_for(specs: &[ConnectorSpec], set: usize, plane: u32) -> Option<&ConnectorSpec> {
    let s1 = set as u32 + 1;
    let p1 = plane + 1;
    specs
        .iter()
        .find(|s| s.set == Some(s1) && s.plane == Some(p1))
        .or_else(|| {
            specs
                .iter()
                .find(|s| s.set == Some(s1) && s.plane.is_none())
        })
        .or_else(|| {
            specs
                .iter()
                .find(|s| s.set.is_none() && (s.plane.is_none() || s.plane == Some(p1)))
        })
}

/// The cross-section of a mesh with the plane `n·p = level`, as chart segments of `frame`.
fn section(mesh: &Mesh, faces: &[u32], n: [f64; 3], level: f64, frame: &Frame) -> Shape2 {
    let mut segs = Vec::new();
    for &f in faces {
        let t = mesh.triangles[f as usize];
        let p = t.map(|v| mesh.positions[v as usize]);
        let s = p.map(|q| dot(q, n) - level);
        let up = s.map(|x| x >= 0.0);
        if up[0] == up[1] && up[1] == up[2] {
            continue;
        }
        let mut pts = Vec::with_capacity(2);
        for k in 0..3 {
            let j = (k + 1) % 3;
            if up[k] != up[j] {
                let u = s[k] / (s[k] - s[j]);
                let q = [
                    p[k][0] + u * (p[j][0] - p[k][0]),
                    p[k][1] + u * (p[j][1] - p[k][1]),
                    p[k][2] + u * (p[j][2] - p[k][2]),
                ];
                pts.push(frame.chart(q));
            }
        }
        if pts.len() == 2 {
            segs.push([pts[0], pts[1]]);
        }
    }
    Shape2::new(segs)
}

/// The faces of a mesh with a corner within `[lo, hi]` along `n` (or spanning it).
fn band(mesh: &Mesh, n: [f64; 3], lo: f64, hi: f64) -> Vec<u32> {
    (0..mesh.triangles.len() as u32)
        .filter(|&f| {
            let h = mesh.triangles[f as usize].map(|v| dot(mesh.positions[v as usize], n));
            h.iter().fold(f64::INFINITY, |a, &b| a.min(b)) <= hi
                && h.iter().fold(f64::NEG_INFINITY, |a, &b| a.max(b)) >= lo
        })
        .collect()
}

/// The cap's boundary as chart segments.
fn cap_shape(piece: &Piece, faces: &[usize], frame: &Frame) -> Shape2 {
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
fn plane_fit(piece: &Piece, faces: &[usize], n: [f64; 3]) -> (f64, f64) {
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

/// One cap between two pieces.
struct Pair {
    set: usize,
    plane: u32,
    a: usize,
    b: usize,
}

/// Adds connectors to every planar cap of `cut` that a spec applies to (see the crate docs),
/// rewriting the pieces around them and appending the pins as pieces.
///
/// Errors: an invalid spec; more than [`tessera_cut::origin::MAX_CONNECTORS`] connectors.
/// Caps where no connector fits are not errors: they are listed in the report.
pub fn connect(
    cut: &mut CutResult,
    specs: &[ConnectorSpec],
) -> Result<ConnectReport, ConnectError> {
    for s in specs {
        s.validate()?;
    }
    let mut report = ConnectReport {
        cut_pieces: cut.pieces.len(),
        ..Default::default()
    };
    if specs.is_empty() {
        return Ok(report);
    }
    // every (set, plane) cap between a negative-side piece and a positive-side neighbour
    let mut pairs = Vec::new();
    for (a, pa) in cut.pieces.iter().enumerate() {
        let mut keys: Vec<(u16, u32)> = pa
            .origins
            .iter()
            .filter_map(|o| match o.unpack() {
                FaceOrigin::Cap {
                    set,
                    plane,
                    side: Side::Negative,
                } => Some((set, plane)),
                _ => None,
            })
            .collect();
        keys.sort_unstable();
        keys.dedup();
        for (set, plane) in keys {
            let code = OriginCode::pack(FaceOrigin::Cap {
                set,
                plane,
                side: Side::Positive,
            });
            let mut bs: Vec<u32> = pa.neighbors.clone();
            bs.sort_unstable();
            bs.dedup();
            for b in bs {
                if cut.pieces[b as usize].origins.contains(&code) {
                    pairs.push(Pair {
                        set: set as usize,
                        plane,
                        a,
                        b: b as usize,
                    });
                }
            }
        }
    }
    pairs.sort_by_key(|p| (p.set, p.plane, p.a, p.b));
    // Rounds of caps that share no piece, in order: a piece's caps are rebuilt one after the
    // other (each sees the holes of the ones before), caps of different pieces in parallel.
    let mut round_of_piece = vec![0usize; cut.pieces.len()];
    let mut rounds: Vec<Vec<Pair>> = Vec::new();
    for pair in pairs {
        if spec_for(specs, pair.set, pair.plane).is_none() {
            continue;
        }
        let r = round_of_piece[pair.a].max(round_of_piece[pair.b]);
        round_of_piece[pair.a] = r + 1;
        round_of_piece[pair.b] = r + 1;
        if rounds.len() <= r {
            rounds.resize_with(r + 1, Vec::new);
        }
        rounds[r].push(pair);
    }
    let mut pins: Vec<Piece> = Vec::new();
    for round in rounds {
        let outcomes: Vec<Outcome> = round
            .par_iter()
            .map(|pair| {
                let spec = spec_for(specs, pair.set, pair.plane).unwrap_or(&specs[0]);
                let out = connect_pair(cut, pair, spec, true);
                if out.done {
                    return out;
                }
                // room for one round connector only: a square of the same size locks rotation
                let mut key = spec.clone();
                key.shape = Some(Shape::Prism { sides: 4 });
                let k = connect_pair(cut, pair, &key, false);
                if k.report.connectors.is_empty() {
                    connect_pair(cut, pair, spec, false)
                } else {
                    k
                }
            })
            .collect();
        for (pair, out) in round.iter().zip(outcomes) {
            let base = report.connectors.len() as u32;
            let pin_base = (cut.pieces.len() + pins.len()) as u32;
            if base as usize + out.report.connectors.len() > tessera_cut::origin::MAX_CONNECTORS {
                return Err(ConnectError::TooMany {
                    count: base as usize + out.report.connectors.len(),
                    limit: tessera_cut::origin::MAX_CONNECTORS,
                });
            }
            let renumber = |origins: &mut [OriginCode]| {
                for o in origins.iter_mut() {
                    if let FaceOrigin::Connector { connector } = o.unpack() {
                        *o = OriginCode::pack(FaceOrigin::Connector {
                            connector: connector + base,
                        });
                    }
                }
            };
            if let Some(((ma, mut oa), (mb, mut ob))) = out.meshes {
                // build_on_cap keeps the piece's other faces first, in order, and appends the
                // new ones: only those carry this cap's local connector numbers
                for (o, piece, side) in [
                    (&mut oa, pair.a, Side::Negative),
                    (&mut ob, pair.b, Side::Positive),
                ] {
                    let code = OriginCode::pack(FaceOrigin::Cap {
                        set: pair.set as u16,
                        plane: pair.plane,
                        side,
                    });
                    let prev = &cut.pieces[piece].origins;
                    let kept = prev.len() - prev.iter().filter(|&&c| c == code).count();
                    renumber(&mut o[kept..]);
                }
                cut.pieces[pair.a].mesh = ma;
                cut.pieces[pair.a].origins = oa;
                cut.pieces[pair.b].mesh = mb;
                cut.pieces[pair.b].origins = ob;
            }
            for mut c in out.report.connectors {
                c.index += base;
                c.pin = c.pin.map(|(id, v)| (id + pin_base, v));
                report.connectors.push(c);
            }
            report.skipped.extend(out.report.skipped);
            report.can_turn.extend(out.report.can_turn);
            for mut pin in out.pins {
                renumber(&mut pin.origins);
                pins.push(pin);
            }
        }
    }
    // pins were numbered from the cut's piece count when recorded
    cut.pieces.extend(pins);
    Ok(report)
}

/// What [`connect_pair`] made of one cap, with connector and pin numbers local to it.
struct Outcome {
    /// False when only one round connector fits and the caller asked to hear it first.
    done: bool,
    report: ConnectReport,
    /// The two pieces rebuilt, when connectors were built.
    meshes: Option<(build::Built, build::Built)>,
    pins: Vec<Piece>,
}

/// Places and builds the connectors of one cap, reading the cut only (so caps of different
/// pieces run in parallel).
fn connect_pair(cut: &CutResult, pair: &Pair, spec: &ConnectorSpec, try_key: bool) -> Outcome {
    let mut out = Outcome {
        done: true,
        report: ConnectReport::default(),
        meshes: None,
        pins: Vec::new(),
    };
    let report = &mut out.report;
    let (set16, plane) = (pair.set as u16, pair.plane);
    let skip = |report: &mut ConnectReport, reason: SkipReason| {
        report.skipped.push(Skipped {
            set: pair.set,
            plane,
            pieces: [pair.a as u32, pair.b as u32],
            reason,
        });
    };
    let Some(n) = cut
        .caps
        .iter()
        .find(|c| c.set == pair.set && c.plane == plane)
        .map(|c| c.normal)
    else {
        return out;
    };
    let (pa, pb) = (&cut.pieces[pair.a], &cut.pieces[pair.b]);
    let fa = cap_faces(pa, set16, plane, Side::Negative);
    let fb = cap_faces(pb, set16, plane, Side::Positive);
    let (dev_a, d) = plane_fit(pa, &fa, n);
    let (dev_b, _) = plane_fit(pb, &fb, n);
    let scale = pa.mesh.bbox().diagonal().max(1.0);
    if dev_a.max(dev_b) > 1e-7 * scale || !d.is_finite() {
        skip(report, SkipReason::Curved);
        return out;
    }
    let frame_a = Frame::new(n, d);
    let frame_b = frame_a.flipped();
    let parts = spec.parts();
    let outer = parts
        .negative
        .profile()
        .outer_radius()
        .max(parts.positive.profile().outer_radius());
    let need = outer + spec.wall;
    // the region: both caps, and the cross-sections at the holes' depths
    let mut shapes = vec![cap_shape(pa, &fa, &frame_a), cap_shape(pb, &fb, &frame_a)];
    // the faces each hole's checks can meet: those within its depth plus a reach of the plane
    let band_of = |part: &spec::Side, piece: &Piece, sign: f64| -> Vec<u32> {
        let reach = part.depth() + part.profile().outer_radius() + spec.wall + spec.wall;
        let (lo, hi) = if sign < 0.0 {
            (d - reach, d)
        } else {
            (d, d + reach)
        };
        band(&piece.mesh, n, lo, hi)
    };
    let band_a = band_of(&parts.negative, pa, -1.0);
    let band_b = band_of(&parts.positive, pb, 1.0);
    for (part, piece, sign, faces) in [
        (&parts.negative, pa, -1.0, &band_a),
        (&parts.positive, pb, 1.0, &band_b),
    ] {
        let depth = part.depth();
        if depth > 0.0 {
            for t in [depth / 2.0, depth, depth + spec.wall] {
                shapes.push(section(&piece.mesh, faces, n, d + sign * t, &frame_a));
            }
        }
    }
    let region = Region { shapes };
    let (p0, room) = pole(&region, 0.05).unwrap_or(([0.0; 2], f64::NEG_INFINITY));
    if room.is_nan() || room < need {
        skip(report, SkipReason::TooSmall { room, needed: need });
        return out;
    }
    // the polygons' first corner on the chart's x axis
    let angle = 0.0;
    // the 3D check: every hole clear of its piece's other faces by the wall
    let fits = |c: [f64; 2]| -> bool {
        [
            (&parts.negative, pa, &frame_a, Side::Negative, c, &band_a),
            (
                &parts.positive,
                pb,
                &frame_b,
                Side::Positive,
                [c[0], -c[1]],
                &band_b,
            ),
        ]
        .into_iter()
        .all(|(part, piece, fr, side, cc, faces)| {
            let depth = part.depth();
            if depth <= 0.0 {
                return true;
            }
            let code = OriginCode::pack(FaceOrigin::Cap {
                set: set16,
                plane,
                side,
            });
            let ang = if side == Side::Negative {
                angle
            } else {
                -angle
            };
            let mut prof = part.profile().clone();
            prof.rings.iter_mut().for_each(|r| r.0 = -r.0.abs());
            let hole = Feature {
                center: cc,
                angle: ang,
                profile: prof,
                index: 0,
            };
            hole_clear(piece, Some(faces), code, fr, &hole, spec.wall)
        })
    };
    let mut cands = candidates(&region, need, need / 2.0);
    cands.insert(0, (p0, room));
    // the best-placed candidate that passes the 3D check first
    let mut order: Vec<usize> = (0..cands.len()).collect();
    order.sort_by(|&i, &j| cands[j].1.total_cmp(&cands[i].1).then(i.cmp(&j)));
    let Some(first) = order.iter().take(64).copied().find(|&i| fits(cands[i].0)) else {
        skip(report, SkipReason::TooSmall { room, needed: need });
        return out;
    };
    let mut chosen = vec![cands[first].0];
    let apart = 2.0 * outer + spec.wall;
    let spacing = spec.spacing.max(apart);
    let mut pool: Vec<([f64; 2], f64)> = cands.clone();
    let count = spec.count as usize;
    let mut tries = 0;
    while chosen.len() < count && tries < 256 {
        let got = spread(&pool, &chosen, spacing, chosen.len() + 1);
        let Some(&i) = got.first() else { break };
        tries += 1;
        if fits(pool[i].0) {
            chosen.push(pool[i].0);
        }
        pool.swap_remove(i);
    }
    let round = matches!(spec.shape(), Shape::Cylinder);
    if chosen.len() == 1 && round && count >= 2 {
        let mut pool = cands.clone();
        let mut tries = 0;
        while tries < 256 {
            let got = spread(&pool, &chosen, apart, 2);
            let Some(&i) = got.first() else { break };
            tries += 1;
            if fits(pool[i].0) {
                chosen.push(pool[i].0);
                break;
            }
            pool.swap_remove(i);
        }
    }
    if chosen.len() == 1 && round && try_key {
        // no room for a second: the caller tries a square one first
        out.done = false;
        return out;
    }
    if chosen.len() == 1 && round {
        report.can_turn.push(CapRef {
            set: pair.set,
            plane,
            pieces: [pair.a as u32, pair.b as u32],
        });
    }
    // indices local to this cap (0, 1, ...); the caller numbers them
    let base = 0usize;
    // build both sides; commit only when both are closed
    let feats = |part: &spec::Side, mirror: bool| -> Vec<Feature> {
        chosen
            .iter()
            .enumerate()
            .map(|(k, c)| Feature {
                center: if mirror { [c[0], -c[1]] } else { *c },
                angle: if mirror { -angle } else { angle },
                profile: {
                    let mut p = part.profile().clone();
                    p.rings
                        .iter_mut()
                        .for_each(|r| r.0 = r.0.abs() * sign_of(part));
                    p
                },
                index: (base + k) as u32,
            })
            .collect()
    };
    let built_a = build_on_cap(
        pa,
        set16,
        plane,
        Side::Negative,
        &frame_a,
        &feats(&parts.negative, false),
    );
    let built_b = build_on_cap(
        pb,
        set16,
        plane,
        Side::Positive,
        &frame_b,
        &feats(&parts.positive, true),
    );
    let (ma, mb) = match (built_a, built_b) {
        (Ok(a), Ok(b)) => (a, b),
        (Err(e), _) | (_, Err(e)) => {
            skip(report, SkipReason::Build { message: e });
            return out;
        }
    };
    let a_cell = cut.pieces[pair.a].cell.clone();
    out.meshes = Some((ma, mb));
    let report = &mut out.report;
    let pins = &mut out.pins;
    let vol = |part: &spec::Side| -> (f64, f64) {
        match part {
            spec::Side::Hole(p) => (p.volume(), 0.0),
            spec::Side::Peg(p) => (0.0, p.volume()),
        }
    };
    let (ra, aa) = vol(&parts.negative);
    let (rb, ab) = vol(&parts.positive);
    for (k, c) in chosen.iter().enumerate() {
        let index = (base + k) as u32;
        let pin = parts.pin.as_ref().map(|prof| {
            let mesh = pin_mesh(&frame_a, *c, angle, prof, -spec.depth());
            // local pin number; the caller turns it into a piece index
            let id = pins.len() as u32;
            let v = prof.volume();
            let tris = mesh.triangles.len();
            pins.push(Piece {
                mesh,
                origins: vec![OriginCode::pack(FaceOrigin::Connector { connector: index }); tris],
                cell: a_cell.clone(),
                neighbors: Vec::new(),
            });
            (id, v)
        });
        report.connectors.push(Connector {
            index,
            kind: spec.kind,
            shape: spec.shape().key(),
            set: pair.set,
            plane,
            pieces: [pair.a as u32, pair.b as u32],
            position: frame_a.point(*c, 0.0),
            axis: n,
            size: spec.size(),
            depth: spec.depth(),
            clearance: spec.clearance,
            wall: spec.wall,
            hole_depth: [parts.negative.depth(), parts.positive.depth()],
            removed: [ra, rb],
            added: [aa, ab],
            pin,
        });
    }
    out
}

/// −1 for a hole's rings (into the piece), +1 for a peg's.
fn sign_of(part: &spec::Side) -> f64 {
    match part {
        spec::Side::Hole(_) => -1.0,
        spec::Side::Peg(_) => 1.0,
    }
}
