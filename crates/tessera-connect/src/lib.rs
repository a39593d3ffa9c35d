//! # tessera-connect
//!
//! Connectors for pieces printed separately: dowels (a hole in each piece and a pin printed
//! on its own), plugs (a peg on one piece, a hole in the other), keys (a square or hexagonal
//! plug that also locks rotation) and magnet pockets — placed automatically on every cap of
//! a cut, planar or curved, and built into the pieces so that every piece stays closed. A step between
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
//! - `drape`: on a curved cap, a connector's outline draped onto the cap's own triangles
//!   (the surface outside it unchanged), with the connector's wall and end.
//! - `curved`: placement on curved caps (cylinders, spheres, waves): sampled centres, each
//!   connector's axis along the surface normal, the same 3D wall check.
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
//! On a curved cap the region is sampled instead (`curved`): candidate centres on the cap,
//! ranked by distance to its edge, each with its axis along the surface normal, each hole
//! under the same 3D wall check, and built by draping the outline onto the cap's triangles
//! (`drape`), which leaves the surface outside the outline exactly as it was.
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
pub mod caps;
pub mod coupon;
mod curved;
mod drape;
mod error;
pub mod geom;
mod near3;
mod place;
pub mod region;
mod report;
pub mod slice;
pub mod spec;

pub use caps::hole_clear;
pub use error::ConnectError;
pub use report::{CapRef, ConnectReport, Connector, SkipReason, Skipped};
pub use spec::{ConnectorSpec, Kind, Shape};

use build::{patch_cap, pin_mesh};
use place::{Pair, Plan, Planned};
use rayon::prelude::*;
use rustc_hash::FxHashMap;
use tessera_cut::{CutResult, FaceOrigin, OriginCode, Piece, Side};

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

/// Adds connectors to every cap of `cut` (planar, then curved ones, see `curved`) that a spec
/// applies to (see the crate docs),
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
    // 1. every cap planned in parallel, from the cut as it is, and its positions chosen
    //    against its pieces as cut: the caps prepared, each piece read once for all its caps
    //    of one normal (a slab's two), then each cap planned and chosen
    let cut_ref: &CutResult = cut;
    let pres: Vec<Option<Result<place::Pre, SkipReason>>> = pairs
        .par_iter()
        .map(|p| {
            let spec = spec_for(specs, p.set, p.plane)?;
            Some(place::prepare(cut_ref, *p, normal(p)?, spec))
        })
        .collect();
    type Key = (usize, [u64; 3]);
    let mut groups: FxHashMap<Key, Vec<(usize, Side)>> = FxHashMap::default();
    for (i, pre) in pres.iter().enumerate() {
        if let Some(Ok(pre)) = pre {
            let bits = pre.n.map(f64::to_bits);
            groups
                .entry((pre.pair.a, bits))
                .or_default()
                .push((i, Side::Negative));
            groups
                .entry((pre.pair.b, bits))
                .or_default()
                .push((i, Side::Positive));
        }
    }
    let mut groups: Vec<(Key, Vec<(usize, Side)>)> = groups.into_iter().collect();
    groups.sort_by_key(|g| g.0);
    let read: Vec<_> = groups
        .par_iter()
        .map(|((piece, bits), reqs)| {
            let n = bits.map(f64::from_bits);
            let rs: Vec<slice::Request> = reqs
                .iter()
                .filter_map(|&(i, side)| match &pres[i] {
                    Some(Ok(pre)) => Some(place::request(pre, side)),
                    _ => None,
                })
                .collect();
            slice::slice_along(&cut_ref.pieces[*piece], n, &rs)
        })
        .collect();
    type Read = (Vec<region::Shape2>, std::sync::Arc<slice::FaceGrid>);
    let mut sides: Vec<[Option<Read>; 2]> = (0..pres.len()).map(|_| [None, None]).collect();
    for ((_, reqs), (secs, grid)) in groups.iter().zip(read) {
        for (&(i, side), sec) in reqs.iter().zip(secs) {
            let k = usize::from(side == Side::Positive);
            sides[i][k] = Some((sec, grid.clone()));
        }
    }
    let plans: Vec<Option<(Planned, Option<place::Choice>)>> = pres
        .into_par_iter()
        .zip(sides.into_par_iter())
        .map(|(pre, [a, b])| {
            let planned = match pre? {
                Ok(pre) => place::finish(pre, a?, b?),
                Err(reason) => Planned::Skip(reason),
            };
            let choice = match &planned {
                Planned::Plan(plan) => place::choose(plan, cut_ref, &[]),
                Planned::Skip(_) => None,
            };
            Some((planned, choice))
        })
        .collect();
    // 2. in cap order, a piece's holes on one cap must keep the wall from its holes on the
    //    caps before: a choice that does not is made again with them (the same choice
    //    whenever it does, as every candidate is checked in the same order)
    // the pieces of curved caps: their faces bucketed once, in parallel, for the wall checks
    // of every curved cap they bound (cells about the largest reach asked of them)
    let mut reach: Vec<Option<f64>> = vec![None; cut.pieces.len()];
    for (pair, planned) in pairs.iter().zip(&plans) {
        if let Some((Planned::Skip(SkipReason::Curved), _)) = planned {
            if let Some(spec) = spec_for(specs, pair.set, pair.plane) {
                let r = curved::reach(spec);
                for p in [pair.a, pair.b] {
                    reach[p] = Some(reach[p].map_or(r, |q| q.max(r)));
                }
            }
        }
    }
    let grids: Vec<Option<near3::FaceBoxes>> = cut_ref
        .pieces
        .par_iter()
        .zip(reach.par_iter())
        .map(|(p, r)| r.map(|r| near3::FaceBoxes::new(&p.mesh, r)))
        .collect();
    let mut holes: Vec<Vec<place::Hole>> = vec![Vec::new(); cut.pieces.len()];
    let mut chosen_plans: Vec<(Box<Plan>, Vec<[f64; 2]>)> = Vec::new();
    let mut curved_plans: Vec<curved::CurvedPlan> = Vec::new();
    for (pair, planned) in pairs.iter().zip(plans) {
        let skip = |report: &mut ConnectReport, reason: SkipReason| {
            report.skipped.push(Skipped {
                set: pair.set,
                plane: pair.plane,
                pieces: [pair.a as u32, pair.b as u32],
                reason,
            });
        };
        let (plan, first_try) = match planned {
            None => continue,
            Some((Planned::Skip(SkipReason::Curved), _)) => {
                // a curved cap: its connectors placed on the surface, along its normal
                let Some(spec) = spec_for(specs, pair.set, pair.plane) else {
                    continue;
                };
                // every piece of a curved cap with a spec has its grid (built above)
                let (Some(ga), Some(gb)) = (&grids[pair.a], &grids[pair.b]) else {
                    continue;
                };
                match curved::choose_curved(cut_ref, *pair, spec, &holes, [ga, gb]) {
                    Ok(cp) => {
                        // room for one round connector only: a square of the same size locks
                        // rotation, as on flat caps (kept as the round one where none fits)
                        let cp = if cp.can_turn {
                            let mut key = spec.clone();
                            key.shape = Some(Shape::Prism { sides: 4 });
                            match curved::choose_curved(cut_ref, *pair, &key, &holes, [ga, gb]) {
                                Ok(kp) if !kp.sites.is_empty() => kp,
                                _ => cp,
                            }
                        } else {
                            cp
                        };
                        for s in &cp.sites {
                            for (piece, hole) in curved::site_holes(*pair, &cp.parts, s) {
                                holes[piece].push(hole);
                            }
                        }
                        if cp.can_turn {
                            report.can_turn.push(CapRef {
                                set: pair.set,
                                plane: pair.plane,
                                pieces: [pair.a as u32, pair.b as u32],
                            });
                        }
                        curved_plans.push(cp);
                    }
                    Err(reason) => skip(&mut report, reason),
                }
                continue;
            }
            Some((Planned::Skip(reason), _)) => {
                skip(&mut report, reason);
                continue;
            }
            Some((Planned::Plan(p), c)) => (p, c),
        };
        let clear_of_before = |c: &place::Choice| {
            place::holes_of(&plan, &c.chosen)
                .iter()
                .all(|(piece, h)| place::apart(h, &holes[*piece], plan.spec.wall))
        };
        let choice = match first_try {
            Some(c) if clear_of_before(&c) => Some(c),
            Some(_) => place::choose(&plan, cut_ref, &holes),
            None => None,
        };
        let Some(choice) = choice else {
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
        for (piece, hole) in place::holes_of(&plan, &chosen) {
            holes[piece].push(hole);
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
                push_pin(cut, &mut pins, pair.a, mesh, index, prof.volume())
            });
            report.connectors.push(record(
                spec,
                pair,
                index,
                (plan.frame_a.point(*c, 0.0), plan.n),
                [plan.parts.negative.depth(), plan.parts.positive.depth()],
                ([ra, rb], [aa, ab]),
                pin,
            ));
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
    // 6. curved caps: each connector draped onto both sides' caps as they are now (a cap
    //    whose construction fails on either side is left as it was and listed); caps that
    //    share no piece are built in parallel, in waves that keep cap order on every piece
    //    (so each cap sees its pieces as the serial order would), then numbered in cap order
    let flat = report.connectors.len() as u32;
    let mut wave_of_piece: FxHashMap<usize, usize> = FxHashMap::default();
    let mut waves: Vec<Vec<usize>> = Vec::new();
    let mut first_index = Vec::with_capacity(curved_plans.len());
    let mut provisional = flat;
    for (k, cp) in curved_plans.iter().enumerate() {
        let (a, b) = (cp.pair.a, cp.pair.b);
        let w = [a, b]
            .iter()
            .filter_map(|p| wave_of_piece.get(p).map(|w| w + 1))
            .max()
            .unwrap_or(0);
        wave_of_piece.insert(a, w);
        wave_of_piece.insert(b, w);
        if waves.len() <= w {
            waves.resize(w + 1, Vec::new());
        }
        waves[w].push(k);
        first_index.push(provisional);
        provisional = provisional.saturating_add(cp.sites.len() as u32);
    }
    let mut built: Vec<Option<Result<Vec<[f64; 2]>, String>>> =
        (0..curved_plans.len()).map(|_| None).collect();
    for wave in &waves {
        let cut_ref: &CutResult = cut;
        let out: Vec<Result<CurvedBuilt, String>> = wave
            .par_iter()
            .map(|&k| build_curved(cut_ref, &curved_plans[k], first_index[k]))
            .collect();
        for (&k, r) in wave.iter().zip(out) {
            built[k] = Some(r.map(|b| {
                let pair = curved_plans[k].pair;
                cut.pieces[pair.a] = b.a;
                cut.pieces[pair.b] = b.b;
                b.volumes
            }));
        }
    }
    // in cap order: the final numbers (failed caps take none), records and pins
    let mut renumber: Vec<u32> = Vec::new();
    let mut touched: Vec<usize> = Vec::new();
    for (k, (cp, b)) in curved_plans.iter().zip(built).enumerate() {
        let pair = cp.pair;
        match b {
            Some(Ok(volumes)) => {
                let base = report.connectors.len() as u32;
                if base as usize + cp.sites.len() > tessera_cut::origin::MAX_CONNECTORS {
                    return Err(ConnectError::TooMany {
                        count: base as usize + cp.sites.len(),
                        limit: tessera_cut::origin::MAX_CONNECTORS,
                    });
                }
                let from = (first_index[k] - flat) as usize;
                if renumber.len() < from + cp.sites.len() {
                    renumber.resize(from + cp.sites.len(), u32::MAX);
                }
                for j in 0..cp.sites.len() {
                    renumber[from + j] = base + j as u32;
                }
                touched.extend([pair.a, pair.b]);
                record_curved(cut, cp, &volumes, &mut report, &mut pins);
            }
            Some(Err(message)) => report.skipped.push(Skipped {
                set: pair.set,
                plane: pair.plane,
                pieces: [pair.a as u32, pair.b as u32],
                reason: SkipReason::Build { message },
            }),
            None => {}
        }
    }
    touched.sort_unstable();
    touched.dedup();
    for &p in &touched {
        for o in cut.pieces[p].origins.iter_mut() {
            if let FaceOrigin::Connector { connector } = o.unpack() {
                if connector >= flat {
                    let to = renumber
                        .get((connector - flat) as usize)
                        .copied()
                        .unwrap_or(u32::MAX);
                    debug_assert!(to != u32::MAX, "a curved connector's number not assigned");
                    *o = OriginCode::pack(FaceOrigin::Connector { connector: to });
                }
            }
        }
    }
    cut.pieces.extend(pins);
    Ok(report)
}

/// Adds connector `index`'s pin (its faces all the connector's, in piece `a`'s cell) to
/// `pins`: its piece id (after the cut's pieces and the earlier pins) and its volume.
fn push_pin(
    cut: &CutResult,
    pins: &mut Vec<Piece>,
    a: usize,
    mesh: tessera_mesh::Mesh,
    index: u32,
    volume: f64,
) -> (u32, f64) {
    let id = (cut.pieces.len() + pins.len()) as u32;
    let tris = mesh.triangles.len();
    pins.push(Piece {
        mesh,
        origins: vec![OriginCode::pack(FaceOrigin::Connector { connector: index }); tris],
        cell: cut.pieces[a].cell.clone(),
        neighbors: Vec::new(),
    });
    (id, volume)
}

/// The report's record of connector `index` on `pair`'s cap: `at` is its position and axis,
/// `volumes` the (removed, added) volume per side.
fn record(
    spec: &ConnectorSpec,
    pair: Pair,
    index: u32,
    at: ([f64; 3], [f64; 3]),
    hole_depth: [f64; 2],
    volumes: ([f64; 2], [f64; 2]),
    pin: Option<(u32, f64)>,
) -> Connector {
    Connector {
        index,
        kind: spec.kind,
        shape: spec.shape().key(),
        set: pair.set,
        plane: pair.plane,
        pieces: [pair.a as u32, pair.b as u32],
        position: at.0,
        axis: at.1,
        size: spec.size(),
        depth: spec.depth(),
        clearance: spec.clearance,
        taper: spec.taper,
        wall: spec.wall,
        hole_depth,
        removed: volumes.0,
        added: volumes.1,
        pin,
    }
}

/// One curved cap's two pieces with its connectors built in, and each connector's built
/// volume per side (negative: removed).
struct CurvedBuilt {
    a: Piece,
    b: Piece,
    volumes: Vec<[f64; 2]>,
}

/// Builds the connectors of one curved cap into copies of its two pieces (all or none; the
/// error says why one could not be built), numbering them from `first`.
fn build_curved(
    cut: &CutResult,
    cp: &curved::CurvedPlan,
    first: u32,
) -> Result<CurvedBuilt, String> {
    let pair = cp.pair;
    let (set16, plane) = (pair.set as u16, pair.plane);
    let mut a = cut.pieces[pair.a].clone();
    let mut b = cut.pieces[pair.b].clone();
    let mut volumes: Vec<[f64; 2]> = Vec::new();
    for (k, site) in cp.sites.iter().enumerate() {
        let [mut fa, mut fb] = curved::site_features(&cp.parts, site);
        fa.index = first + k as u32;
        fb.index = first + k as u32;
        let mut vol = [0.0; 2];
        for (piece, feat, side, slot) in [
            (&mut a, &fa, Side::Negative, 0),
            (&mut b, &fb, Side::Positive, 1),
        ] {
            let (frame, _) = site.on(side);
            let d = drape::drape(piece, set16, plane, side, &frame, feat)?;
            let (mesh, origins) = build::apply_patches(piece, &[&d.patch]);
            piece.mesh = mesh;
            piece.origins = origins;
            vol[slot] = d.volume;
        }
        volumes.push(vol);
    }
    Ok(CurvedBuilt { a, b, volumes })
}

/// The report's records and the pins of a built curved cap, numbered after those so far.
fn record_curved(
    cut: &CutResult,
    cp: &curved::CurvedPlan,
    volumes: &[[f64; 2]],
    report: &mut ConnectReport,
    pins: &mut Vec<Piece>,
) {
    let pair = cp.pair;
    let base = report.connectors.len() as u32;
    let spec = &cp.spec;
    for (k, (site, vol)) in cp.sites.iter().zip(volumes).enumerate() {
        let index = base + k as u32;
        let pin = cp.parts.pin.as_ref().map(|prof| {
            let mesh = pin_mesh(&site.frame, site.center, 0.0, prof, -spec.depth());
            push_pin(cut, pins, pair.a, mesh, index, prof.volume())
        });
        report.connectors.push(record(
            spec,
            pair,
            index,
            (site.frame.point(site.center, 0.0), site.frame.n),
            [cp.parts.negative.depth(), cp.parts.positive.depth()],
            (vol.map(|v| (-v).max(0.0)), vol.map(|v| v.max(0.0))),
            pin,
        ));
    }
}
