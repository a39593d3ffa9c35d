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
mod place;
pub mod region;
pub mod slice;
pub mod spec;

pub use error::ConnectError;
pub use spec::{ConnectorSpec, Kind, Shape};

use build::{boundary_edges, patch_cap, pin_mesh, Feature};
use geom::{dot, Frame};
use place::{Pair, Plan, Planned};
use rayon::prelude::*;
use region::Shape2;
use serde::Serialize;
use tessera_cut::{CutResult, FaceOrigin, OriginCode, Piece, Side};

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
            let code = place::cap_code(set, plane, Side::Positive);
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
    pairs.sort();
    pairs.retain(|p| spec_for(specs, p.set, p.plane).is_some());
    let normal = |p: &Pair| {
        cut.caps
            .iter()
            .find(|c| c.set == p.set && c.plane == p.plane)
            .map(|c| c.normal)
    };
    // 1. every cap planned in parallel, from the cut as it is
    let cut_ref: &CutResult = cut;
    let plans: Vec<Option<Planned>> = pairs
        .par_iter()
        .map(|p| {
            let spec = spec_for(specs, p.set, p.plane)?;
            Some(place::plan(cut_ref, *p, normal(p)?, spec))
        })
        .collect();
    // 2. positions chosen in cap order: a piece's holes on one cap keep the wall from its
    //    holes on the caps before
    let mut holes: Vec<place::HoleTris> = vec![Vec::new(); cut.pieces.len()];
    let mut chosen_plans: Vec<(Box<Plan>, Vec<[f64; 2]>)> = Vec::new();
    for (pair, planned) in pairs.iter().zip(plans) {
        let skip = |report: &mut ConnectReport, reason: SkipReason| {
            report.skipped.push(Skipped {
                set: pair.set,
                plane: pair.plane,
                pieces: [pair.a as u32, pair.b as u32],
                reason,
            });
        };
        let plan = match planned {
            None => continue,
            Some(Planned::Skip(reason)) => {
                skip(&mut report, reason);
                continue;
            }
            Some(Planned::Plan(p)) => p,
        };
        let Some(choice) = place::choose(&plan, cut_ref, &holes) else {
            let (room, needed) = (plan.room, plan.need);
            skip(&mut report, SkipReason::TooSmall { room, needed });
            continue;
        };
        let round = matches!(plan.spec.shape(), Shape::Cylinder);
        let (plan, chosen) = if choice.chosen.len() == 1 && round {
            // room for one round connector only: a square of the same size locks rotation
            let mut key = plan.spec.clone();
            key.shape = Some(Shape::Prism { sides: 4 });
            let keyed = match normal(pair).map(|n| place::plan(cut_ref, *pair, n, &key)) {
                Some(Planned::Plan(kp)) => {
                    place::choose(&kp, cut_ref, &holes).map(|c| (kp, c.chosen))
                }
                _ => None,
            };
            match keyed {
                Some((kp, c)) => (kp, c),
                None => {
                    report.can_turn.push(CapRef {
                        set: pair.set,
                        plane: pair.plane,
                        pieces: [pair.a as u32, pair.b as u32],
                    });
                    (plan, choice.chosen)
                }
            }
        } else {
            (plan, choice.chosen)
        };
        for (piece, tris) in place::holes_of(&plan, &chosen) {
            holes[piece].extend(tris);
        }
        chosen_plans.push((plan, chosen));
    }
    // 3. both sides of every cap rebuilt (as patches of their pieces), in parallel
    let patches: Vec<Result<[build::CapPatch; 2], String>> = chosen_plans
        .par_iter()
        .map(|(plan, chosen)| {
            let pair = plan.pair;
            let (set16, plane) = (pair.set as u16, pair.plane);
            let fa = place::features(&plan.parts.negative, chosen, false);
            let fb = place::features(&plan.parts.positive, chosen, true);
            let (a, b) = rayon::join(
                || {
                    patch_cap(
                        &cut_ref.pieces[pair.a],
                        set16,
                        plane,
                        Side::Negative,
                        &plan.frame_a,
                        &fa,
                    )
                },
                || {
                    patch_cap(
                        &cut_ref.pieces[pair.b],
                        set16,
                        plane,
                        Side::Positive,
                        &plan.frame_b,
                        &fb,
                    )
                },
            );
            Ok([a?, b?])
        })
        .collect();
    // 4. in cap order: connectors numbered, pins made; a cap whose rebuild failed on either
    //    side is left as cut and listed
    let mut pins: Vec<Piece> = Vec::new();
    let mut by_piece: Vec<Vec<build::CapPatch>> = vec![Vec::new(); cut.pieces.len()];
    for ((plan, chosen), built) in chosen_plans.iter().zip(patches) {
        let pair = plan.pair;
        let mut sides = match built {
            Ok(s) => s,
            Err(message) => {
                report.skipped.push(Skipped {
                    set: pair.set,
                    plane: pair.plane,
                    pieces: [pair.a as u32, pair.b as u32],
                    reason: SkipReason::Build { message },
                });
                continue;
            }
        };
        let base = report.connectors.len() as u32;
        if base as usize + chosen.len() > tessera_cut::origin::MAX_CONNECTORS {
            return Err(ConnectError::TooMany {
                count: base as usize + chosen.len(),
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
        for s in sides.iter_mut() {
            renumber(&mut s.origins);
        }
        let [sa, sb] = sides;
        by_piece[pair.a].push(sa);
        by_piece[pair.b].push(sb);
        let spec = &plan.spec;
        let vol = |part: &spec::Side| -> (f64, f64) {
            match part {
                spec::Side::Hole(p) => (p.volume(), 0.0),
                spec::Side::Peg(p) => (0.0, p.volume()),
            }
        };
        let (ra, aa) = vol(&plan.parts.negative);
        let (rb, ab) = vol(&plan.parts.positive);
        for (k, c) in chosen.iter().enumerate() {
            let index = base + k as u32;
            let pin = plan.parts.pin.as_ref().map(|prof| {
                let mesh = pin_mesh(&plan.frame_a, *c, 0.0, prof, -spec.depth());
                let id = (cut.pieces.len() + pins.len()) as u32;
                let tris = mesh.triangles.len();
                pins.push(Piece {
                    mesh,
                    origins: vec![
                        OriginCode::pack(FaceOrigin::Connector { connector: index });
                        tris
                    ],
                    cell: cut.pieces[pair.a].cell.clone(),
                    neighbors: Vec::new(),
                });
                (id, prof.volume())
            });
            report.connectors.push(Connector {
                index,
                kind: spec.kind,
                shape: spec.shape().key(),
                set: pair.set,
                plane: pair.plane,
                pieces: [pair.a as u32, pair.b as u32],
                position: plan.frame_a.point(*c, 0.0),
                axis: plan.n,
                size: spec.size(),
                depth: spec.depth(),
                clearance: spec.clearance,
                wall: spec.wall,
                hole_depth: [plan.parts.negative.depth(), plan.parts.positive.depth()],
                removed: [ra, rb],
                added: [aa, ab],
                pin,
            });
        }
    }
    // 5. every piece with patches rebuilt once, in parallel
    cut.pieces
        .par_iter_mut()
        .zip(by_piece.par_iter())
        .filter(|(_, p)| !p.is_empty())
        .for_each(|(piece, patches)| {
            let refs: Vec<&build::CapPatch> = patches.iter().collect();
            let (mesh, origins) = build::apply_patches(piece, &refs);
            piece.mesh = mesh;
            piece.origins = origins;
        });
    cut.pieces.extend(pins);
    Ok(report)
}
