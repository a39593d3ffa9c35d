//! Placement on one cap, in two steps: [`plan`] reads the cut only (so every cap is planned in
//! parallel) — the two pieces near the cap ([`crate::slice`]), the region where a connector's
//! centre may go, its pole and the candidate points; [`choose`] then picks the positions, in
//! cap order, checking every hole in 3D against its piece's faces ([`crate::hole_clear`]) and
//! against the holes already chosen in the same piece on its other caps (which the plan, made
//! from the cut, does not see).
//!
//! Guarantee: every position chosen has its holes at least the wall from every face of their
//! piece other than the cap they open on, and from every other hole chosen in that piece
//! (exact triangle–triangle distances, up to f64 rounding).
//!
//! Complexity: [`plan`] is O(V + F) for the two pieces (one pass each, and one to bucket the
//! faces near the plane), plus the region's queries (see [`crate::region`]); a 3D check in
//! [`choose`] looks at the faces in the grid cells around the hole only.

use crate::build::{hole_triangles, Feature};
use crate::caps::{cap_shape, hole_clear, plane_fit};
use crate::geom::{self, Frame};
use crate::region::{candidates, pole, spread, Region};
use crate::report::SkipReason;
use crate::slice::{slice_along, FaceGrid, Request};
use crate::spec::{self, ConnectorSpec, Parts, Shape};
use std::sync::Arc;
use tessera_cut::{CutResult, FaceOrigin, OriginCode, Side};

/// One cap between two pieces: `a` on its negative side, `b` on its positive side.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub(crate) struct Pair {
    pub set: usize,
    pub plane: u32,
    pub a: usize,
    pub b: usize,
}

/// Everything [`choose`] needs about one cap, from the cut alone.
pub(crate) struct Plan {
    pub pair: Pair,
    pub spec: ConnectorSpec,
    pub n: [f64; 3],
    pub frame_a: Frame,
    pub frame_b: Frame,
    pub parts: Parts,
    /// The larger outer radius of the two sides' profiles.
    pub outer: f64,
    /// Outer radius plus the wall: the clearance a centre needs in the region.
    pub need: f64,
    pub pole: [f64; 2],
    pub room: f64,
    /// Candidate centres with a lower bound of their clearance.
    pub cands: Vec<([f64; 2], f64)>,
    /// Each side's faces near the plane, by chart position (frame A's).
    pub grid_a: Arc<FaceGrid>,
    pub grid_b: Arc<FaceGrid>,
}

/// What [`plan`] found.
pub(crate) enum Planned {
    /// Room for at least one connector (still to be checked in 3D).
    Plan(Box<Plan>),
    /// None fits, or the cap is not planar.
    Skip(SkipReason),
}

/// The hole's profile with its rings going into the piece (`t ≤ 0`).
pub(crate) fn into_piece(part: &spec::Side) -> spec::Profile {
    let mut prof = part.profile().clone();
    prof.rings.iter_mut().for_each(|r| r.0 = -r.0.abs());
    prof
}

/// A cap's plan before its pieces are read near it: the frames, the parts and the caps'
/// outlines ([`prepare`]); [`request`] says what to read of each piece, [`finish`] plans.
pub(crate) struct Pre {
    pub pair: Pair,
    pub spec: ConnectorSpec,
    pub n: [f64; 3],
    pub frame_a: Frame,
    pub frame_b: Frame,
    pub parts: Parts,
    pub outer: f64,
    pub need: f64,
    shapes: Vec<crate::region::Shape2>,
}

/// The cap of `pair` (its normal `n`) before its pieces are read: its faces' flatness (a
/// curved cap is [`SkipReason::Curved`]), frames and outlines.
pub(crate) fn prepare(
    cut: &CutResult,
    pair: Pair,
    n: [f64; 3],
    spec: &ConnectorSpec,
) -> Result<Pre, SkipReason> {
    let (set16, plane) = (pair.set as u16, pair.plane);
    let (pa, pb) = (&cut.pieces[pair.a], &cut.pieces[pair.b]);
    let fa = crate::build::cap_faces(pa, set16, plane, Side::Negative);
    let fb = crate::build::cap_faces(pb, set16, plane, Side::Positive);
    let (dev_a, d) = plane_fit(pa, &fa, n);
    let (dev_b, _) = plane_fit(pb, &fb, n);
    // rounding of n·p grows with the coordinates' size: the cap's, not the whole piece's
    let scale = fa
        .iter()
        .flat_map(|&f| pa.mesh.triangles[f])
        .map(|v| pa.mesh.positions[v as usize])
        .fold(1.0f64, |m, p| {
            m.max(p[0].abs()).max(p[1].abs()).max(p[2].abs())
        });
    if dev_a.max(dev_b) > 1e-7 * scale || !d.is_finite() {
        return Err(SkipReason::Curved);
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
    let shapes = vec![cap_shape(pa, &fa, &frame_a), cap_shape(pb, &fb, &frame_a)];
    Ok(Pre {
        pair,
        spec: spec.clone(),
        n,
        frame_a,
        frame_b,
        parts,
        outer,
        need,
        shapes,
    })
}

/// What to read of the piece on `side` of `pre`'s cap: the band of the piece within reach
/// of the plane, the cross-sections at the hole's depths, the faces for the wall check.
pub(crate) fn request(pre: &Pre, side: Side) -> Request {
    let part = match side {
        Side::Negative => &pre.parts.negative,
        Side::Positive => &pre.parts.positive,
    };
    let spec = &pre.spec;
    let depth = part.depth();
    // no point farther below the plane than the hole's floor plus the wall can come within
    // the wall of the hole: the band the wall check needs (a peg's side needs none)
    let reach = if depth > 0.0 { depth + spec.wall } else { -1.0 };
    let levels = if depth > 0.0 {
        vec![depth / 2.0, depth, depth + spec.wall]
    } else {
        Vec::new()
    };
    Request {
        frame: pre.frame_a,
        sign: match side {
            Side::Negative => -1.0,
            Side::Positive => 1.0,
        },
        reach,
        levels,
        cell: part.profile().outer_radius() + spec.wall,
        // the cap itself is the one face set the hole may open on
        skip: cap_code(pre.pair.set as u16, pre.pair.plane, side),
    }
}

/// The plan of `pre`'s cap from what was read of its two pieces ([`request`]).
pub(crate) fn finish(
    pre: Pre,
    a: (Vec<crate::region::Shape2>, Arc<FaceGrid>),
    b: (Vec<crate::region::Shape2>, Arc<FaceGrid>),
) -> Planned {
    let mut shapes = pre.shapes;
    shapes.extend(a.0);
    shapes.extend(b.0);
    let need = pre.need;
    let region = Region { shapes };
    let (p0, room) = pole(&region, 0.05).unwrap_or(([0.0; 2], f64::NEG_INFINITY));
    if room.is_nan() || room < need {
        return Planned::Skip(SkipReason::TooSmall { room, needed: need });
    }
    let cands = candidates(&region, need, need / 2.0);
    Planned::Plan(Box::new(Plan {
        pair: pre.pair,
        spec: pre.spec,
        n: pre.n,
        frame_a: pre.frame_a,
        frame_b: pre.frame_b,
        parts: pre.parts,
        outer: pre.outer,
        need,
        pole: p0,
        room,
        cands,
        grid_a: a.1,
        grid_b: b.1,
    }))
}

/// Plans the connectors of `spec` on the cap of `pair` (its normal `n`), reading its two
/// pieces for this cap alone.
pub(crate) fn plan(cut: &CutResult, pair: Pair, n: [f64; 3], spec: &ConnectorSpec) -> Planned {
    let pre = match prepare(cut, pair, n, spec) {
        Ok(p) => p,
        Err(reason) => return Planned::Skip(reason),
    };
    let read = |side: Side, piece: usize| {
        let (mut secs, grid) = slice_along(&cut.pieces[piece], pre.n, &[request(&pre, side)]);
        (secs.pop().unwrap_or_default(), grid)
    };
    let (a, b) = rayon::join(
        || read(Side::Negative, pair.a),
        || read(Side::Positive, pair.b),
    );
    finish(pre, a, b)
}

/// A hole chosen in a piece: its axis (from the cap to the floor), the radius of a cylinder
/// around that axis holding it, and its walls and floor as triangles with their boxes.
#[derive(Clone, Debug)]
pub(crate) struct Hole {
    axis: [[f64; 3]; 2],
    radius: f64,
    tris: Vec<BoxedTriangle>,
}

/// A triangle with its bounding box (low, high corners).
type BoxedTriangle = ([[f64; 3]; 3], [f64; 3], [f64; 3]);

/// The hole of `profile` (rings into the piece) at `center` of `frame`.
pub(crate) fn hole_at(
    frame: &Frame,
    center: [f64; 2],
    angle: f64,
    profile: &spec::Profile,
) -> Hole {
    let depth = profile.rings.iter().map(|r| -r.0).fold(0.0, f64::max);
    Hole {
        axis: [frame.point(center, 0.0), frame.point(center, -depth)],
        radius: profile.outer_radius(),
        tris: hole_triangles(frame, center, angle, profile)
            .into_iter()
            .map(|t| {
                let lo = [0, 1, 2].map(|k| t[0][k].min(t[1][k]).min(t[2][k]));
                let hi = [0, 1, 2].map(|k| t[0][k].max(t[1][k]).max(t[2][k]));
                (t, lo, hi)
            })
            .collect(),
    }
}

/// True when `hole` stays at least `wall` from every one of `others`: at once when their
/// cylinders are that far apart (or their axes, which lie inside them, are not), else by the
/// triangles' exact distances.
pub(crate) fn apart(hole: &Hole, others: &[Hole], wall: f64) -> bool {
    let near = |x: &BoxedTriangle, y: &BoxedTriangle| {
        (0..3).all(|k| x.1[k] <= y.2[k] + wall && y.1[k] <= x.2[k] + wall)
    };
    others.iter().all(|o| {
        let [p0, p1] = hole.axis;
        let [q0, q1] = o.axis;
        let axes = geom::seg_seg_distance(p0, p1, q0, q1);
        if axes - hole.radius - o.radius >= wall {
            return true;
        }
        // the axes lie inside their holes: closer than the wall, the holes are too
        if axes < wall {
            return false;
        }
        hole.tris.iter().all(|x| {
            o.tris
                .iter()
                .filter(|y| near(x, y))
                .all(|y| geom::tri_tri_distance(x.0, y.0) >= wall)
        })
    })
}

/// What [`choose`] picked on one cap.
pub(crate) struct Choice {
    /// Chart positions (frame A), the first the best placed.
    pub chosen: Vec<[f64; 2]>,
}

/// Picks the positions on `plan`'s cap (see the module docs). `holes`: the holes already
/// chosen in each piece (by piece index; an empty slice: none). `None` when no candidate
/// passes the 3D check.
/// Connectors of one cap are kept apart by the spacing (at least two outer radii plus the
/// wall between centres), so their holes keep the wall between them.
pub(crate) fn choose(plan: &Plan, cut: &CutResult, holes: &[Vec<Hole>]) -> Option<Choice> {
    let spec = &plan.spec;
    let pair = plan.pair;
    let (set16, plane) = (pair.set as u16, pair.plane);
    let (pa, pb) = (&cut.pieces[pair.a], &cut.pieces[pair.b]);
    // the polygons' first corner on the chart's x axis
    let angle = 0.0;
    let sides = [
        (
            &plan.parts.negative,
            pa,
            &plan.frame_a,
            Side::Negative,
            &plan.grid_a,
            pair.a,
        ),
        (
            &plan.parts.positive,
            pb,
            &plan.frame_b,
            Side::Positive,
            &plan.grid_b,
            pair.b,
        ),
    ];
    // the 3D check: every hole clear of its piece's other faces, and of the piece's other
    // holes, by the wall
    let fits = |c: [f64; 2]| -> bool {
        sides.iter().all(|&(part, piece, fr, side, grid, index)| {
            if part.depth() <= 0.0 {
                return true;
            }
            let cc = if side == Side::Negative {
                c
            } else {
                [c[0], -c[1]]
            };
            let ang = if side == Side::Negative {
                angle
            } else {
                -angle
            };
            let prof = into_piece(part);
            let reach = prof.outer_radius() + spec.wall;
            let mine = hole_at(fr, cc, ang, &prof);
            if holes
                .get(index)
                .is_some_and(|h| !apart(&mine, h, spec.wall))
            {
                return false;
            }
            let code = cap_code(set16, plane, side);
            let hole = Feature {
                center: cc,
                angle: ang,
                profile: prof,
                index: 0,
            };
            // the near faces whose chart boxes meet the hole's reach (frame A's chart: c)
            hole_clear(
                piece,
                Some(&grid.around(c, reach)),
                code,
                fr,
                &hole,
                spec.wall,
            )
        })
    };
    // the pole first; if it fails the 3D check, the candidates farthest inside
    let first = if fits(plan.pole) {
        Some(plan.pole)
    } else {
        let mut ranked = plan.cands.clone();
        ranked.sort_by(|a, b| b.1.total_cmp(&a.1));
        ranked.iter().take(63).map(|r| r.0).find(|&c| fits(c))
    }?;
    let mut chosen = vec![first];
    let apart_min = 2.0 * plan.outer + spec.wall;
    let spacing = spec.spacing.max(apart_min);
    let count = spec.count as usize;
    let mut pool: Vec<[f64; 2]> = plan.cands.iter().map(|c| c.0).collect();
    let mut tries = 0;
    while chosen.len() < count && tries < 256 {
        let got = spread(&pool, &chosen, spacing, chosen.len() + 1);
        let Some(&i) = got.first() else { break };
        tries += 1;
        if fits(pool[i]) {
            chosen.push(pool[i]);
        }
        pool.swap_remove(i);
    }
    let round = matches!(spec.shape(), Shape::Cylinder);
    if chosen.len() == 1 && round && count >= 2 {
        // a second as close as the two fit, so the pieces cannot turn
        let mut pool: Vec<[f64; 2]> = plan.cands.iter().map(|c| c.0).collect();
        let mut tries = 0;
        while tries < 256 {
            let got = spread(&pool, &chosen, apart_min, 2);
            let Some(&i) = got.first() else { break };
            tries += 1;
            if fits(pool[i]) {
                chosen.push(pool[i]);
                break;
            }
            pool.swap_remove(i);
        }
    }
    Some(Choice { chosen })
}

/// The holes a choice makes in each of its two pieces (piece index, triangles).
pub(crate) fn holes_of(plan: &Plan, chosen: &[[f64; 2]]) -> Vec<(usize, Hole)> {
    let mut v = Vec::new();
    for c in chosen {
        for (part, fr, mirror, index) in [
            (&plan.parts.negative, &plan.frame_a, false, plan.pair.a),
            (&plan.parts.positive, &plan.frame_b, true, plan.pair.b),
        ] {
            if part.depth() > 0.0 {
                let cc = if mirror { [c[0], -c[1]] } else { *c };
                v.push((index, hole_at(fr, cc, 0.0, &into_piece(part))));
            }
        }
    }
    v
}

/// The features of a choice on one side (`mirror`: the positive side, whose chart is frame
/// A's mirrored), numbered from 0 in the order chosen.
pub(crate) fn features(part: &spec::Side, chosen: &[[f64; 2]], mirror: bool) -> Vec<Feature> {
    let sign = match part {
        spec::Side::Hole(_) => -1.0,
        spec::Side::Peg(_) => 1.0,
    };
    chosen
        .iter()
        .enumerate()
        .map(|(k, c)| Feature {
            center: if mirror { [c[0], -c[1]] } else { *c },
            angle: 0.0,
            profile: {
                let mut p = part.profile().clone();
                p.rings.iter_mut().for_each(|r| r.0 = r.0.abs() * sign);
                p
            },
            index: k as u32,
        })
        .collect()
}

/// The provenance code of one side of a cap.
pub(crate) fn cap_code(set: u16, plane: u32, side: Side) -> OriginCode {
    OriginCode::pack(FaceOrigin::Cap { set, plane, side })
}
