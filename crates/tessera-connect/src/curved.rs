//! Placement on a curved cap (a cylinder, sphere or wave cut): where connectors go, each with
//! its axis along the surface normal at its centre.
//!
//! A curved cap has no plane to draw a 2D region in, so the region is sampled: the candidate
//! centres are points of the cap (its faces' centroids on the side with fewer cap faces —
//! the pair's interface where a later cut split the other side —, at most
//! [`MAX_CANDIDATES`], evenly taken), ranked by their distance to the cap's edge (the boundary of both sides' caps, in
//! 3D) — the best is the sampled pole of inaccessibility. At a candidate the connector's frame
//! is the tangent plane: its normal is the area-weighted normal of the cap faces within the
//! connector's outer radius (pointing from the negative-side piece into the positive-side
//! one). A candidate is taken when
//! 1. in that tangent plane, the cap's edge is at least the outer radius plus the wall away;
//! 2. every hole's bounding prism (its rings all as wide as its entry) passes the exact 3D
//!    wall check ([`crate::hole_clear`]) against its piece's faces other than the cap — so the
//!    wall is kept at the outer radius plus the wall from the axis at every depth, as the eroded
//!    cross-sections keep it on flat caps — and keeps the wall from the piece's holes on other caps and
//!    from the connectors already taken on this cap;
//! 3. the construction succeeds on both sides ([`crate::drape::drape`]: the cap under the
//!    outline projects one-to-one onto the tangent plane, and curves less than the
//!    connector's first ring is deep).
//!
//! Further connectors are spread by farthest-point sampling at least `spacing` apart (3D),
//! up to `count`; a cap with one round connector gets a second wherever two fit (two outer
//! radii plus the wall apart), else it is reported as able to turn (on a cylinder one radial
//! connector already stops turning about the cylinder's axis, but not sliding along it; on a
//! sphere it stops nothing but the turn about itself, so the rule is kept) and the caller
//! tries a square key of the same size instead (`connect`).
//!
//! Guarantee: every site returned has passed checks 1–3 on the pieces as given.
//!
//! Complexity: O(e log e) to build the tree of the e cap edges and O(k log e) to rank k
//! candidates ([`crate::near3::SegTree`]); per site tried O(c) for the normal over the c cap
//! faces, and the wall check over the faces of the pieces' grids
//! ([`crate::near3::FaceBoxes`], built once per piece) whose boxes meet the hole's reach.

use crate::build::{boundary_edges, cap_faces, Feature};
use crate::caps::hole_clear;
use crate::drape::drape;
use crate::geom::{self, Frame};
use crate::near3::{seg_distance, FaceBoxes, SegTree};
use crate::place::{apart, cap_code, features, hole_at, into_piece, Hole, Pair};
use crate::report::SkipReason;
use crate::spec::{ConnectorSpec, Parts, Shape};
use tessera_cut::{CutResult, Side};

/// Most candidate centres looked at on one cap.
pub const MAX_CANDIDATES: usize = 4096;

/// Most candidates tried (the 3D checks) on one cap.
const MAX_TRIES: usize = 96;

/// One connector on a curved cap.
#[derive(Clone, Debug)]
pub(crate) struct Site {
    /// The tangent plane at the centre, its normal from piece A into piece B.
    pub frame: Frame,
    /// The centre in `frame`'s chart.
    pub center: [f64; 2],
}

impl Site {
    /// The frame and centre seen from piece `side`.
    pub fn on(&self, side: Side) -> (Frame, [f64; 2]) {
        match side {
            Side::Negative => (self.frame, self.center),
            Side::Positive => (self.frame.flipped(), [self.center[0], -self.center[1]]),
        }
    }
}

/// The connectors chosen on one curved cap.
pub(crate) struct CurvedPlan {
    pub pair: Pair,
    pub spec: ConnectorSpec,
    pub parts: Parts,
    pub sites: Vec<Site>,
    /// One round connector only: the pieces can turn about it.
    pub can_turn: bool,
}

fn seg_distance2(p: [f64; 2], a: [f64; 2], b: [f64; 2]) -> f64 {
    let d = [b[0] - a[0], b[1] - a[1]];
    let l2 = d[0] * d[0] + d[1] * d[1];
    let t = if l2 > 0.0 {
        (((p[0] - a[0]) * d[0] + (p[1] - a[1]) * d[1]) / l2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    ((p[0] - a[0] - t * d[0]).powi(2) + (p[1] - a[1] - t * d[1]).powi(2)).sqrt()
}

/// The features of the connector at `site` on each side (index 0; the caller numbers them).
pub(crate) fn site_features(parts: &Parts, site: &Site) -> [Feature; 2] {
    let a = features(&parts.negative, &[site.center], false).remove(0);
    let mut b = features(&parts.positive, &[site.center], true).remove(0);
    b.center = site.on(Side::Positive).1;
    [a, b]
}

/// The holes a site makes (piece index, hole), for the wall between holes.
pub(crate) fn site_holes(plan_pair: Pair, parts: &Parts, site: &Site) -> Vec<(usize, Hole)> {
    let mut v = Vec::new();
    for (part, side, piece) in [
        (&parts.negative, Side::Negative, plan_pair.a),
        (&parts.positive, Side::Positive, plan_pair.b),
    ] {
        if part.depth() > 0.0 {
            let (fr, c) = site.on(side);
            v.push((piece, hole_at(&fr, c, 0.0, &into_piece(part))));
        }
    }
    v
}

/// How far from a connector's axis `spec`'s wall checks reach: its outer radius plus the wall
/// (the cell size of the pieces' [`FaceBoxes`]).
pub(crate) fn reach(spec: &ConnectorSpec) -> f64 {
    let parts = spec.parts();
    parts
        .negative
        .profile()
        .outer_radius()
        .max(parts.positive.profile().outer_radius())
        + spec.wall
}

/// Chooses the connectors of `spec` on the curved cap of `pair` (see the module docs).
/// `holes`: the holes already chosen in each piece on other caps; `grids`: the faces of
/// pieces A and B by their boxes.
pub(crate) fn choose_curved(
    cut: &CutResult,
    pair: Pair,
    spec: &ConnectorSpec,
    holes: &[Vec<Hole>],
    grids: [&FaceBoxes; 2],
) -> Result<CurvedPlan, SkipReason> {
    let (set16, plane) = (pair.set as u16, pair.plane);
    let (pa, pb) = (&cut.pieces[pair.a], &cut.pieces[pair.b]);
    let fa = cap_faces(pa, set16, plane, Side::Negative);
    let fb = cap_faces(pb, set16, plane, Side::Positive);
    if fa.is_empty() || fb.is_empty() {
        return Err(SkipReason::Build {
            message: "one side of the cap has no faces".into(),
        });
    }
    let parts = spec.parts();
    let outer = parts
        .negative
        .profile()
        .outer_radius()
        .max(parts.positive.profile().outer_radius());
    let need = outer + spec.wall;
    // the cap's edge, from both sides
    let mut edge: Vec<[[f64; 3]; 2]> = Vec::new();
    for (piece, faces) in [(pa, &fa), (pb, &fb)] {
        let pos = &piece.mesh.positions;
        edge.extend(
            boundary_edges(&piece.mesh, faces)
                .into_iter()
                .map(|(u, v)| [pos[u as usize], pos[v as usize]]),
        );
    }
    let edges = SegTree::new(edge);
    let ma = &pa.mesh;
    // candidates on the smaller side's cap: where a later cut split the other side, this
    // cap is part of it (the pair's interface), not the other way round
    let (cm, cf) = if fb.len() < fa.len() {
        (&pb.mesh, &fb)
    } else {
        (ma, &fa)
    };
    let stride = cf.len().div_ceil(MAX_CANDIDATES).max(1);
    let mut cands: Vec<([f64; 3], f64)> = cf
        .iter()
        .step_by(stride)
        .map(|&f| {
            let t = cm.triangles[f].map(|v| cm.positions[v as usize]);
            let c = [0, 1, 2].map(|k| (t[0][k] + t[1][k] + t[2][k]) / 3.0);
            (c, edges.nearest(c))
        })
        .collect();
    let room = cands.iter().map(|c| c.1).fold(f64::NEG_INFINITY, f64::max);
    if room.is_nan() || room < need {
        return Err(SkipReason::TooSmall { room, needed: need });
    }
    cands.retain(|c| c.1 >= need);
    cands.sort_by(|x, y| y.1.total_cmp(&x.1));
    // why the last candidate that passed the wall checks could not be built
    let last_error: std::cell::RefCell<Option<String>> = std::cell::RefCell::new(None);
    // the site at a candidate, if it passes every check
    let site_at = |p: [f64; 3], taken: &[Site]| -> Option<Site> {
        // the tangent plane: area-weighted normal of the cap faces around p
        let mut nsum = [0.0; 3];
        for &f in &fa {
            let t = ma.triangles[f].map(|v| ma.positions[v as usize]);
            let c = [0, 1, 2].map(|k| (t[0][k] + t[1][k] + t[2][k]) / 3.0);
            if geom::norm(geom::sub(c, p)) <= outer {
                nsum = geom::add(
                    nsum,
                    geom::cross(geom::sub(t[1], t[0]), geom::sub(t[2], t[0])),
                );
            }
        }
        let len = geom::norm(nsum);
        if len.is_nan() || len <= 0.0 {
            return None;
        }
        let n = geom::scale(nsum, 1.0 / len);
        let frame = Frame::new(n, geom::dot(n, p));
        let site = Site {
            frame,
            center: frame.chart(p),
        };
        // 1. the cap's edge, in the tangent plane
        let clear = edges.within(p, 3.0 * need).iter().all(|e| {
            seg_distance(p, e) > 3.0 * need
                || seg_distance2(site.center, frame.chart(e[0]), frame.chart(e[1])) >= need
        });
        if !clear {
            return None;
        }
        // 2. walls: the piece's other faces, its other holes, this cap's other connectors
        let mine = site_holes(pair, &parts, &site);
        let others: Vec<(usize, Hole)> = taken
            .iter()
            .flat_map(|s| site_holes(pair, &parts, s))
            .collect();
        for (piece, h) in &mine {
            if holes.get(*piece).is_some_and(|hs| !apart(h, hs, spec.wall)) {
                return None;
            }
            let same: Vec<Hole> = others
                .iter()
                .filter(|(q, _)| q == piece)
                .map(|(_, h)| h.clone())
                .collect();
            if !apart(h, &same, spec.wall) {
                return None;
            }
        }
        for (part, side, piece, grid) in [
            (&parts.negative, Side::Negative, pa, grids[0]),
            (&parts.positive, Side::Positive, pb, grids[1]),
        ] {
            if part.depth() <= 0.0 {
                continue;
            }
            let (fr, c) = site.on(side);
            // the hole's bounding prism (every ring at the widest, the entry's): the wall is
            // kept at the outer radius plus the wall from the axis at every depth, as the
            // eroded cross-sections keep it on flat caps
            let mut profile = into_piece(part);
            let widest = profile.rings.iter().map(|r| r.1).fold(0.0, f64::max);
            profile.rings.iter_mut().for_each(|r| r.1 = widest);
            let hole = Feature {
                center: c,
                angle: 0.0,
                profile,
                index: 0,
            };
            let reach = hole.profile.outer_radius() + spec.wall;
            let depth = hole.profile.rings.iter().map(|r| -r.0).fold(0.0, f64::max);
            let (a, b) = (fr.point(c, 0.0), fr.point(c, -depth));
            let lo = [0, 1, 2].map(|k| a[k].min(b[k]) - reach);
            let hi = [0, 1, 2].map(|k| a[k].max(b[k]) + reach);
            let near = grid.meeting(lo, hi);
            if !hole_clear(
                piece,
                Some(&near),
                cap_code(set16, plane, side),
                &fr,
                &hole,
                spec.wall,
            ) {
                return None;
            }
        }
        // 3. the construction, on both sides
        let [f_a, f_b] = site_features(&parts, &site);
        let (fr_b, _) = site.on(Side::Positive);
        let built = drape(pa, set16, plane, Side::Negative, &site.frame, &f_a)
            .and_then(|_| drape(pb, set16, plane, Side::Positive, &fr_b, &f_b));
        if let Err(message) = built {
            last_error.replace(Some(message));
            return None;
        }
        Some(site)
    };
    let first = cands
        .iter()
        .take(MAX_TRIES)
        .find_map(|c| site_at(c.0, &[]))
        .ok_or_else(|| match last_error.take() {
            // room enough, but the construction failed (e.g. the cap curves too much)
            Some(message) => SkipReason::Build { message },
            // room enough from the edge, but no place keeps the wall
            None => SkipReason::NoWall {
                tried: cands.len().min(MAX_TRIES),
                wall: spec.wall,
            },
        })?;
    let mut sites = vec![first];
    let apart_min = 2.0 * outer + spec.wall;
    let count = spec.count as usize;
    // farthest-point sampling at the spacing, then (one round connector) at the least
    // distance two keep
    for spacing in [spec.spacing.max(apart_min), apart_min] {
        let mut tries = 0;
        let mut pool: Vec<[f64; 3]> = cands.iter().map(|c| c.0).collect();
        while sites.len() < count && tries < MAX_TRIES {
            let origin = |s: &Site| s.frame.point(s.center, 0.0);
            let far = pool
                .iter()
                .enumerate()
                .map(|(i, p)| {
                    let d = sites
                        .iter()
                        .map(|s| geom::norm(geom::sub(*p, origin(s))))
                        .fold(f64::INFINITY, f64::min);
                    (i, d)
                })
                .filter(|x| x.1 >= spacing)
                .max_by(|x, y| x.1.total_cmp(&y.1).then(y.0.cmp(&x.0)));
            let Some((i, _)) = far else { break };
            tries += 1;
            if let Some(s) = site_at(pool[i], &sites) {
                sites.push(s);
            }
            pool.swap_remove(i);
        }
        let round = matches!(spec.shape(), Shape::Cylinder);
        if !(sites.len() == 1 && round && count >= 2) {
            break;
        }
    }
    let can_turn = sites.len() == 1 && matches!(spec.shape(), Shape::Cylinder);
    Ok(CurvedPlan {
        pair,
        spec: spec.clone(),
        parts,
        sites,
        can_turn,
    })
}
