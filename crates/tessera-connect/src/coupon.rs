//! The calibration coupon: one connector at several clearances in a small bar cut in two, so
//! a user finds their printer's fit in one print.
//!
//! The bar (along x) is cut at half its height; connector `i` (from the left) has clearance
//! `clearances[i]`, and next to it both halves carry `i + 1` small square pits on the cut face
//! as its label (count the pits; the summary lists the clearance per connector). The pits'
//! faces are marked as connector `k + i` for `k` connectors (past the report's list). Dowels get
//! one pin per hole. Everything is built with the same construction as automatic connectors
//! ([`crate::build::build_on_cap`]), so the coupon is exactly what a product would get.
//!
//! Guarantee: the halves and pins are closed; every connector's hole is its peg or pin
//! offset by its own clearance. O(k) connectors of O(1) size each.

use crate::build::{build_on_cap, pin_mesh, Feature};
use crate::geom::Frame;
use crate::spec::{self, ConnectorSpec, Profile};
use crate::{ConnectError, ConnectReport, Connector};
use tessera_cut::{cut, CutOptions, CutResult, CutSet, FaceOrigin, OriginCode, Piece, Side};

/// Default clearances of the coupon (mm per side).
pub const DEFAULT_CLEARANCES: [f64; 6] = [0.05, 0.1, 0.15, 0.2, 0.3, 0.4];

/// Side of a label pit (mm) and its depth.
const PIT: (f64, f64) = (1.2, 0.6);

/// A coupon: the cut bar with its connectors, as a cut and a connector report.
#[derive(Clone, Debug)]
pub struct Coupon {
    /// The two halves (0: below the cut, 1: above) and the pins after them.
    pub cut: CutResult,
    /// One connector per clearance, left to right.
    pub report: ConnectReport,
}

/// Builds the coupon of `spec` at each of `clearances` (1 to 12 of them, each 0–2 mm).
///
/// ```
/// use tessera_connect::{coupon::coupon, ConnectorSpec};
/// let c = coupon(&ConnectorSpec::parse("plug:d=5,depth=6").unwrap(), &[0.1, 0.2]).unwrap();
/// assert_eq!(c.report.connectors.len(), 2);
/// assert_eq!(c.report.connectors[1].clearance, 0.2);
/// assert!(c.cut.pieces.iter().all(|p| tessera_mesh::topology::check_closed(&p.mesh).is_ok()));
/// ```
pub fn coupon(spec: &ConnectorSpec, clearances: &[f64]) -> Result<Coupon, ConnectError> {
    spec.validate()?;
    if clearances.is_empty() || clearances.len() > 12 {
        return Err(ConnectError::BadValue {
            what: "clearances",
            value: clearances.len() as f64,
            problem: "give 1 to 12 clearances".into(),
        });
    }
    let specs: Vec<ConnectorSpec> = clearances
        .iter()
        .map(|&c| {
            let mut s = spec.clone();
            s.clearance = c;
            s.validate().map(|_| s)
        })
        .collect::<Result<_, _>>()?;
    let widest = specs
        .iter()
        .map(|s| {
            let p = s.parts();
            p.negative
                .profile()
                .outer_radius()
                .max(p.positive.profile().outer_radius())
        })
        .fold(0.0, f64::max);
    let deepest = specs
        .iter()
        .map(|s| {
            let p = s.parts();
            p.negative.depth().max(p.positive.depth())
        })
        .fold(0.0, f64::max);
    let wall = spec.wall.max(1.2);
    let n = clearances.len() as f64;
    // room for the connector, and for the most label pits beside it
    let pitch = (2.0 * widest + wall + 3.0).max(n * (PIT.0 + 0.8) + 1.0);
    let length = n * pitch + 2.0 * wall;
    let width = 2.0 * (widest + wall) + 2.0 * (PIT.0 + 1.5);
    let height = 2.0 * (deepest + wall + 1.0);
    let mut bar = tessera_mesh::demo::cube(1.0);
    for p in &mut bar.positions {
        *p = [p[0] * length, p[1] * width, p[2] * height];
    }
    let half = height / 2.0;
    let set = CutSet::parse("plane", &format!("z={half}")).map_err(|e| ConnectError::Spelling {
        text: format!("z={half}"),
        problem: e.to_string(),
    })?;
    let mut cut_result =
        cut(&bar, &[set], &CutOptions::default()).map_err(|e| ConnectError::BadValue {
            what: "coupon size",
            value: length,
            problem: format!("the bar could not be cut: {e}"),
        })?;
    if cut_result.pieces.len() != 2 {
        return Err(ConnectError::BadValue {
            what: "coupon size",
            value: length,
            problem: "the bar did not cut into two halves".into(),
        });
    }
    let frame_a = Frame::new([0.0, 0.0, 1.0], half);
    let frame_b = frame_a.flipped();
    let centers: Vec<[f64; 2]> = (0..clearances.len())
        .map(|i| [-length / 2.0 + wall + pitch * (i as f64 + 0.5), 0.0])
        .collect();
    let pit = Profile {
        sides: 4,
        rings: vec![(0.0, PIT.0 / 2.0), (-PIT.1, PIT.0 / 2.0)],
    };
    let label_y = widest + wall + PIT.0 / 2.0 + 0.5;
    let mut report = ConnectReport {
        cut_pieces: 2,
        ..Default::default()
    };
    let mut feats_a = Vec::new();
    let mut feats_b = Vec::new();
    let mut pins = Vec::new();
    let sign = |part: &spec::Side| -> Profile {
        let mut p = part.profile().clone();
        let s = if matches!(part, spec::Side::Hole(_)) {
            -1.0
        } else {
            1.0
        };
        p.rings.iter_mut().for_each(|r| r.0 = r.0.abs() * s);
        p
    };
    // square pits are rotated 45° so their sides run along the bar
    let pit_angle = std::f64::consts::FRAC_PI_4;
    for (i, (s, c)) in specs.iter().zip(&centers).enumerate() {
        let index = i as u32;
        let parts = s.parts();
        feats_a.push(Feature {
            center: *c,
            angle: 0.0,
            profile: sign(&parts.negative),
            index,
        });
        feats_b.push(Feature {
            center: [c[0], -c[1]],
            angle: 0.0,
            profile: sign(&parts.positive),
            index,
        });
        for k in 0..=i {
            let x = c[0] + (k as f64 - i as f64 / 2.0) * (PIT.0 + 0.8);
            let label = (specs.len() + i) as u32;
            feats_a.push(Feature {
                center: [x, label_y],
                angle: pit_angle,
                profile: pit.clone(),
                index: label,
            });
            feats_b.push(Feature {
                center: [x, -label_y],
                angle: -pit_angle,
                profile: pit.clone(),
                index: label,
            });
        }
        let pin = parts.pin.as_ref().map(|prof| {
            let mesh = pin_mesh(&frame_a, *c, 0.0, prof, -s.depth());
            let id = 2 + pins.len() as u32;
            let tris = mesh.triangles.len();
            pins.push(Piece {
                mesh,
                origins: vec![OriginCode::pack(FaceOrigin::Connector { connector: index }); tris],
                cell: vec![0],
                neighbors: Vec::new(),
            });
            (id, prof.volume())
        });
        let vol = |part: &spec::Side| match part {
            spec::Side::Hole(p) => (p.volume(), 0.0),
            spec::Side::Peg(p) => (0.0, p.volume()),
        };
        let (ra, aa) = vol(&parts.negative);
        let (rb, ab) = vol(&parts.positive);
        let pits = (i + 1) as f64 * pit.volume();
        report.connectors.push(Connector {
            index,
            kind: s.kind,
            shape: s.shape().key(),
            set: 0,
            plane: 0,
            pieces: [0, 1],
            position: frame_a.point(*c, 0.0),
            axis: [0.0, 0.0, 1.0],
            size: s.size(),
            depth: s.depth(),
            clearance: s.clearance,
            taper: s.taper,
            wall: s.wall,
            hole_depth: [parts.negative.depth(), parts.positive.depth()],
            removed: [ra + pits, rb + pits],
            added: [aa, ab],
            pin,
        });
    }
    let build = |k: usize, side: Side, frame: &Frame, feats: &[Feature]| {
        build_on_cap(&cut_result.pieces[k], 0, 0, side, frame, feats).map_err(|e| {
            ConnectError::BadValue {
                what: "coupon",
                value: clearances.len() as f64,
                problem: e,
            }
        })
    };
    let a = build(0, Side::Negative, &frame_a, &feats_a)?;
    let b = build(1, Side::Positive, &frame_b, &feats_b)?;
    cut_result.pieces[0].mesh = a.0;
    cut_result.pieces[0].origins = a.1;
    cut_result.pieces[1].mesh = b.0;
    cut_result.pieces[1].origins = b.1;
    cut_result.pieces.extend(pins);
    Ok(Coupon {
        cut: cut_result,
        report,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn coupons_are_closed_with_exact_volumes() {
        for s in ["dowel:d=5,depth=6", "plug:d=4,depth=5", "key:d=6", "magnet"] {
            let spec = ConnectorSpec::parse(s).unwrap();
            let before = {
                let c = coupon(&spec, &DEFAULT_CLEARANCES).unwrap();
                c.report
                    .connectors
                    .iter()
                    .map(|c| c.clearance)
                    .collect::<Vec<_>>()
            };
            assert_eq!(before, DEFAULT_CLEARANCES.to_vec());
            let c = coupon(&spec, &DEFAULT_CLEARANCES).unwrap();
            let change = c.report.volume_change(c.cut.pieces.len());
            // the upper half's box is the uncut half bar (pegs stand on the lower half)
            let b = c.cut.pieces[1].mesh.bbox();
            let half = (b.max[0] - b.min[0]) * (b.max[1] - b.min[1]) * (b.max[2] - b.min[2]);
            for (i, p) in c.cut.pieces.iter().enumerate() {
                assert!(
                    tessera_mesh::topology::WrittenCheck::of(&p.mesh).closed,
                    "{s} {i}"
                );
                let want = if i < 2 { half + change[i] } else { change[i] };
                let got = p.mesh.volume();
                assert!((got - want).abs() < 1e-9 * half, "{s} {i}: {got} vs {want}");
            }
        }
        assert!(coupon(&ConnectorSpec::parse("dowel").unwrap(), &[]).is_err());
        assert!(coupon(&ConnectorSpec::parse("dowel").unwrap(), &[-0.1]).is_err());
    }
}
