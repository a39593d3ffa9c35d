//! Connector settings: kinds, shapes, sizes, and their spellings.
//!
//! One [`ConnectorSpec`] describes the connectors of every cap of a cutting set (or of all
//! sets): the kind (dowel, plug, key, magnet pocket), the cross-section shape, the size, the
//! depth per side, the clearance per side, how many per cap and how far apart, and the minimum
//! wall left around them. The command line spells it `KIND:key=value,...`
//! ([`ConnectorSpec::parse`]); a recipe writes the same keys in a `[[connectors]]` table.
//!
//! From a spec come the *profiles* ([`Profile`]): the rings of the solid a connector adds
//! (peg, pin) or removes (hole, pocket), each ring a regular polygon of `sides` sides given by
//! its apothem (centre to edge midpoint) at a signed distance `t` along the cap's outward
//! normal. A hole's apothem is its peg's (or pin's) apothem plus the clearance, so the walls
//! of a peg and its hole are parallel and exactly `clearance` apart. The volume of a profile is
//! exact for its polygons ([`Profile::volume`]: a sum of frustums of similar polygons).

use crate::ConnectError;
use serde::{Deserialize, Serialize};

/// What a connector is.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Kind {
    /// A hole in each piece and a separate pin, printed as a piece of its own.
    Dowel,
    /// A peg on the piece below the plane (negative side) and a hole in the other.
    Plug,
    /// A plug with a non-round peg (square by default) that also locks rotation.
    Key,
    /// A pocket on both sides for a round magnet of diameter `d` and height `h`.
    Magnet,
}

impl Kind {
    /// The spelling.
    pub fn key(self) -> &'static str {
        match self {
            Kind::Dowel => "dowel",
            Kind::Plug => "plug",
            Kind::Key => "key",
            Kind::Magnet => "magnet",
        }
    }

    fn parse(s: &str) -> Option<Kind> {
        Some(match s {
            "dowel" | "pin" => Kind::Dowel,
            "plug" | "peg" => Kind::Plug,
            "key" => Kind::Key,
            "magnet" => Kind::Magnet,
            _ => return None,
        })
    }
}

/// The cross-section of a connector.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase", tag = "shape")]
pub enum Shape {
    /// Round: a regular polygon fine enough that its corners are within 0.02 mm of the circle
    /// of diameter `d` (at least 16 sides).
    Cylinder,
    /// A regular prism with `sides` sides (3–8; 4 is a square key, 6 a hexagon), `d` across
    /// flats.
    Prism {
        /// Number of sides.
        sides: u32,
    },
}

/// Largest distance (mm) of a round connector's polygon corners from its true circle.
pub const ROUND_TOLERANCE: f64 = 0.02;

impl Shape {
    /// Sides of the polygon for a nominal apothem `a` (mm).
    pub fn sides(self, a: f64) -> u32 {
        match self {
            Shape::Prism { sides } => sides,
            Shape::Cylinder => {
                // corner distance a (1/cos(π/n) − 1) ≤ tolerance
                let c = (a / (a + ROUND_TOLERANCE)).clamp(-1.0, 1.0);
                let n = (std::f64::consts::PI / c.acos()).ceil();
                let n = if n.is_finite() { n as u32 } else { 64 };
                let n = n.clamp(16, 96);
                n + n % 2
            }
        }
    }

    /// The spelling (`cylinder`, `square`, `hex`, `prism5`).
    pub fn key(self) -> String {
        match self {
            Shape::Cylinder => "cylinder".into(),
            Shape::Prism { sides: 4 } => "square".into(),
            Shape::Prism { sides: 6 } => "hex".into(),
            Shape::Prism { sides } => format!("prism{sides}"),
        }
    }

    fn parse(s: &str) -> Option<Shape> {
        Some(match s {
            "cylinder" | "round" => Shape::Cylinder,
            "square" => Shape::Prism { sides: 4 },
            "hex" | "hexagon" => Shape::Prism { sides: 6 },
            "triangle" => Shape::Prism { sides: 3 },
            _ => {
                let n: u32 = s.strip_prefix("prism")?.parse().ok()?;
                Shape::Prism { sides: n }
            }
        })
    }
}

/// Default diameter (mm) of dowels, plugs and keys: a 5 mm pin.
pub const DEFAULT_SIZE: f64 = 5.0;
/// Default depth (mm) per side: a dowel 12 mm long, a peg 6 mm high.
pub const DEFAULT_DEPTH: f64 = 6.0;
/// Default clearance (mm) per side: a sliding fit on FDM printers.
pub const DEFAULT_CLEARANCE: f64 = 0.15;
/// Default minimum wall (mm) around a connector: three 0.4 mm perimeters.
pub const DEFAULT_WALL: f64 = 1.2;
/// Default entry chamfer (mm) of holes and end chamfer of pegs and pins.
pub const DEFAULT_CHAMFER: f64 = 0.4;
/// Default spacing (mm) between connectors of one cap.
pub const DEFAULT_SPACING: f64 = 30.0;
/// Default largest number of connectors on one cap.
pub const DEFAULT_COUNT: u32 = 4;
/// Default taper (degrees) of `shape=frustum` and `shape=dovetail`.
pub const DEFAULT_TAPER: f64 = 5.0;
/// Largest taper (degrees).
pub const MAX_TAPER: f64 = 30.0;
/// Default magnet: 6 mm across, 3 mm high.
pub const DEFAULT_MAGNET: [f64; 2] = [6.0, 3.0];

/// The connectors of a cutting set (or of every set).
///
/// ```
/// use tessera_connect::{ConnectorSpec, Kind};
/// let s = ConnectorSpec::parse("dowel:d=5,depth=6,clearance=0.15").unwrap();
/// assert_eq!(s.kind, Kind::Dowel);
/// assert_eq!(s.wall, 1.2);
/// assert!(ConnectorSpec::parse("dowel:d=-1").is_err());
/// ```
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ConnectorSpec {
    /// Dowel, plug, key or magnet pocket.
    pub kind: Kind,
    /// Cross-section (default: round; square for keys).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub shape: Option<Shape>,
    /// Diameter (mm) of the pin, peg or magnet (across flats for prisms).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub d: Option<f64>,
    /// Depth (mm) per side: how far a pin or peg goes into each piece; for magnets, the
    /// magnet's height `h`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub depth: Option<f64>,
    /// Clearance (mm) per side, radial and at the end of holes.
    #[serde(default = "default_clearance")]
    pub clearance: f64,
    /// Minimum wall (mm) between a connector and any other surface of its piece.
    #[serde(default = "default_wall")]
    pub wall: f64,
    /// Entry chamfer (mm) of holes, end chamfer of pegs and pins (0: none).
    #[serde(default = "default_chamfer")]
    pub chamfer: f64,
    /// Taper (degrees) of the walls from the axis: pegs, pins and holes narrow by
    /// `tan(taper)` per mm of depth (a frustum; 0: straight walls).
    #[serde(default, skip_serializing_if = "is_zero")]
    pub taper: f64,
    /// Spacing (mm) between connectors of one cap.
    #[serde(default = "default_spacing")]
    pub spacing: f64,
    /// Largest number of connectors on one cap.
    #[serde(default = "default_count")]
    pub count: u32,
    /// Only the caps of this cutting set (1-based, in recipe order); `None`: every set not
    /// named by another spec.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub set: Option<u32>,
    /// Only the caps of this plane of the set (1-based); `None`: every plane.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub plane: Option<u32>,
}

fn is_zero(x: &f64) -> bool {
    *x == 0.0
}
fn default_clearance() -> f64 {
    DEFAULT_CLEARANCE
}
fn default_wall() -> f64 {
    DEFAULT_WALL
}
fn default_chamfer() -> f64 {
    DEFAULT_CHAMFER
}
fn default_spacing() -> f64 {
    DEFAULT_SPACING
}
fn default_count() -> u32 {
    DEFAULT_COUNT
}

/// The rings of one connector solid (see the module docs).
#[derive(Clone, Debug, PartialEq)]
pub struct Profile {
    /// Sides of every ring.
    pub sides: u32,
    /// `(t, apothem)` from the ring on the cap (`t = 0`) to the end ring; `t` along the
    /// piece's outward normal (negative: into the piece).
    pub rings: Vec<(f64, f64)>,
}

impl Profile {
    /// Area of a ring of apothem `a`.
    pub fn ring_area(&self, a: f64) -> f64 {
        let n = self.sides as f64;
        n * a * a * (std::f64::consts::PI / n).tan()
    }

    /// Circumradius of the widest ring.
    pub fn outer_radius(&self) -> f64 {
        let c = (std::f64::consts::PI / self.sides as f64).cos();
        self.rings.iter().map(|r| r.1).fold(0.0, f64::max) / c
    }

    /// Exact volume of the solid the rings bound (a frustum of similar polygons per step).
    pub fn volume(&self) -> f64 {
        self.rings
            .windows(2)
            .map(|w| {
                let (a1, a2) = (self.ring_area(w[0].1), self.ring_area(w[1].1));
                (w[1].0 - w[0].0).abs() / 3.0 * (a1 + a2 + (a1 * a2).sqrt())
            })
            .sum()
    }
}

/// A hole of apothem `a` at the cap, narrowing by `k` per mm of depth, `depth` deep, with an
/// entry chamfer `ch`.
fn hole(sides: u32, a: f64, k: f64, depth: f64, ch: f64) -> Profile {
    let mut rings = Vec::new();
    if ch > 0.0 {
        rings.push((0.0, a - k * ch + ch));
        rings.push((-ch, a - k * ch));
    } else {
        rings.push((0.0, a));
    }
    rings.push((-depth, a - k * depth));
    Profile { sides, rings }
}

/// A peg of apothem `a` at the cap, narrowing by `k` per mm, `h` high, end chamfer `ch`.
fn peg(sides: u32, a: f64, k: f64, h: f64, ch: f64) -> Profile {
    let mut rings = vec![(0.0, a)];
    if ch > 0.0 {
        rings.push((h - ch, a - k * (h - ch)));
        rings.push((h, a - k * (h - ch) - ch));
    } else {
        rings.push((h, a - k * h));
    }
    Profile { sides, rings }
}

/// What one connector adds to and removes from the two pieces of a cap, and its pin.
#[derive(Clone, Debug, PartialEq)]
pub struct Parts {
    /// The negative-side piece's hole (or `None`) and peg (or `None`).
    pub negative: Side,
    /// The positive-side piece's.
    pub positive: Side,
    /// A separate pin: its profile from one end (`t = 0`) to the other, centred on the cap.
    pub pin: Option<Profile>,
}

/// One piece's part of a connector.
#[derive(Clone, Debug, PartialEq)]
pub enum Side {
    /// A hole (pocket) going into the piece.
    Hole(Profile),
    /// A peg standing out of the piece.
    Peg(Profile),
}

impl Side {
    /// The profile.
    pub fn profile(&self) -> &Profile {
        match self {
            Side::Hole(p) | Side::Peg(p) => p,
        }
    }

    /// Depth into the piece (0 for a peg).
    pub fn depth(&self) -> f64 {
        match self {
            Side::Hole(p) => p.rings.iter().map(|r| -r.0).fold(0.0, f64::max),
            Side::Peg(_) => 0.0,
        }
    }
}

impl ConnectorSpec {
    /// A spec of this kind with every default.
    pub fn new(kind: Kind) -> ConnectorSpec {
        ConnectorSpec {
            kind,
            shape: None,
            d: None,
            depth: None,
            clearance: DEFAULT_CLEARANCE,
            wall: DEFAULT_WALL,
            chamfer: DEFAULT_CHAMFER,
            taper: 0.0,
            spacing: DEFAULT_SPACING,
            count: DEFAULT_COUNT,
            set: None,
            plane: None,
        }
    }

    /// Reads `KIND[:key=value,...]`: kinds `dowel`, `plug`, `key`, `magnet`; keys `d`,
    /// `depth` (or `h` for magnets), `clearance`, `wall`, `chamfer`, `spacing`, `count`,
    /// `shape` (`cylinder`, `square`, `hex`, `triangle`, `prism3`..`prism8`), `set`, `plane`.
    pub fn parse(text: &str) -> Result<ConnectorSpec, ConnectError> {
        let bad = |problem: String| ConnectError::Spelling {
            text: text.to_string(),
            problem,
        };
        let t = text.trim();
        let (kind, rest) = t.split_once(':').unwrap_or((t, ""));
        let kind = Kind::parse(kind.trim()).ok_or_else(|| {
            bad(format!(
                "unknown kind '{}' (choose dowel, plug, key or magnet)",
                kind.trim()
            ))
        })?;
        let mut s = ConnectorSpec::new(kind);
        // `shape=frustum` / `shape=dovetail`: tapered, by DEFAULT_TAPER unless `taper` says
        let mut tapered_shape = false;
        let mut taper_given = false;
        for kv in rest.split(',').map(str::trim).filter(|kv| !kv.is_empty()) {
            let (k, v) = kv
                .split_once('=')
                .ok_or_else(|| bad(format!("'{kv}' is not key=value")))?;
            let (k, v) = (k.trim(), v.trim());
            let num = || -> Result<f64, ConnectError> {
                v.parse::<f64>()
                    .map_err(|_| bad(format!("{k} = '{v}' is not a number of mm")))
            };
            let int = || -> Result<u32, ConnectError> {
                v.parse::<u32>()
                    .map_err(|_| bad(format!("{k} = '{v}' is not a whole number")))
            };
            match k {
                "d" | "size" | "diameter" => s.d = Some(num()?),
                "depth" | "h" | "height" => s.depth = Some(num()?),
                "clearance" => s.clearance = num()?,
                "wall" => s.wall = num()?,
                "chamfer" => s.chamfer = num()?,
                "taper" => {
                    s.taper = num()?;
                    taper_given = true;
                }
                "spacing" => s.spacing = num()?,
                "count" => s.count = int()?,
                "set" => s.set = Some(int()?),
                "plane" => s.plane = Some(int()?),
                "shape" if v == "frustum" => {
                    s.shape = Some(Shape::Cylinder);
                    tapered_shape = true;
                }
                "shape" if v == "dovetail" => {
                    s.shape = Some(Shape::Prism { sides: 4 });
                    tapered_shape = true;
                }
                "shape" => {
                    s.shape = Some(Shape::parse(v).ok_or_else(|| {
                        bad(format!(
                            "unknown shape '{v}' (choose cylinder, square, hex, triangle, \
                             prism3..prism8, frustum or dovetail)"
                        ))
                    })?)
                }
                _ => {
                    return Err(bad(format!(
                        "unknown key '{k}' (keys: d, depth, clearance, wall, chamfer, taper, \
                         spacing, count, shape, set, plane)"
                    )))
                }
            }
        }
        if tapered_shape && !taper_given {
            s.taper = DEFAULT_TAPER;
        }
        s.validate()?;
        Ok(s)
    }

    /// The shape, with the kind's default (round; square for keys).
    pub fn shape(&self) -> Shape {
        self.shape.unwrap_or(match self.kind {
            Kind::Key => Shape::Prism { sides: 4 },
            _ => Shape::Cylinder,
        })
    }

    /// The diameter (mm), with the kind's default.
    pub fn size(&self) -> f64 {
        self.d.unwrap_or(match self.kind {
            Kind::Magnet => DEFAULT_MAGNET[0],
            _ => DEFAULT_SIZE,
        })
    }

    /// The depth per side (mm; magnet height for magnets), with the kind's default.
    pub fn depth(&self) -> f64 {
        self.depth.unwrap_or(match self.kind {
            Kind::Magnet => DEFAULT_MAGNET[1],
            _ => DEFAULT_DEPTH,
        })
    }

    /// Checks every value's range.
    pub fn validate(&self) -> Result<(), ConnectError> {
        let check = |what: &'static str, value: f64, lo: f64, hi: f64, zero_ok: bool| {
            let ok = value.is_finite() && value <= hi && (value > lo || (zero_ok && value == lo));
            if ok {
                Ok(())
            } else {
                Err(ConnectError::BadValue {
                    what,
                    value,
                    problem: format!(
                        "must be {} {lo} and at most {hi} mm",
                        if zero_ok { "at least" } else { "more than" }
                    ),
                })
            }
        };
        check("d", self.size(), 0.5, 100.0, true)?;
        check("depth", self.depth(), 0.2, 200.0, true)?;
        check("clearance", self.clearance, 0.0, 2.0, true)?;
        check("wall", self.wall, 0.0, 50.0, true)?;
        check("spacing", self.spacing, 0.0, 10000.0, false)?;
        if !(self.taper.is_finite() && (0.0..=MAX_TAPER).contains(&self.taper)) {
            return Err(ConnectError::BadValue {
                what: "taper",
                value: self.taper,
                problem: format!("must be 0 to {MAX_TAPER} degrees"),
            });
        }
        if self.taper > 0.0 && self.kind == Kind::Magnet {
            return Err(ConnectError::BadValue {
                what: "taper",
                value: self.taper,
                problem: "magnet pockets have straight walls (taper = 0)".into(),
            });
        }
        // the narrowest ring keeps at least half the apothem
        let a = self.size() / 2.0;
        let narrowing = self.depth() * self.taper.to_radians().tan() + self.chamfer;
        if narrowing > a / 2.0 {
            return Err(ConnectError::BadValue {
                what: "taper",
                value: self.taper,
                problem: format!(
                    "narrows the {} mm connector by {narrowing:.2} mm over its depth: at most \
                     half its radius (a smaller taper, or a shallower depth)",
                    self.size()
                ),
            });
        }
        let a = self.size() / 2.0;
        check(
            "chamfer",
            self.chamfer,
            0.0,
            (a / 2.0).min(self.depth() / 2.0),
            true,
        )?;
        if let Shape::Prism { sides } = self.shape() {
            if !(3..=8).contains(&sides) {
                return Err(ConnectError::BadValue {
                    what: "shape sides",
                    value: sides as f64,
                    problem: "a prism has 3 to 8 sides (use shape=cylinder for round)".into(),
                });
            }
        }
        if self.count == 0 {
            return Err(ConnectError::BadValue {
                what: "count",
                value: 0.0,
                problem: "at least one connector per cap (leave the spec out for none)".into(),
            });
        }
        Ok(())
    }

    /// The `KIND:key=value,...` spelling of this spec ([`ConnectorSpec::parse`] reads it back).
    pub fn spelling(&self) -> String {
        let mut s = format!(
            "{}:d={},depth={},clearance={},wall={},chamfer={},spacing={},count={},shape={}",
            self.kind.key(),
            self.size(),
            self.depth(),
            self.clearance,
            self.wall,
            self.chamfer,
            self.spacing,
            self.count,
            self.shape().key()
        );
        if self.taper > 0.0 {
            s.push_str(&format!(",taper={}", self.taper));
        }
        if let Some(k) = self.set {
            s.push_str(&format!(",set={k}"));
        }
        if let Some(k) = self.plane {
            s.push_str(&format!(",plane={k}"));
        }
        s
    }

    /// The solids of one connector of this spec.
    ///
    /// With a taper θ every wall narrows by `tan θ` per mm away from the cap, and a hole's
    /// apothem is its peg's (or pin's) plus `clearance / cos θ` at the same depth, so facing
    /// walls stay parallel and exactly `clearance` apart.
    pub fn parts(&self) -> Parts {
        let a = self.size() / 2.0;
        let sides = self.shape().sides(a);
        let (c, ch, h) = (self.clearance, self.chamfer, self.depth());
        let th = self.taper.to_radians();
        let (k, ca) = (th.tan(), c / th.cos());
        match self.kind {
            Kind::Dowel => {
                // the pin is widest on the cap plane (t = h) and narrows toward both ends
                let at = |t: f64| a - k * (t - h).abs();
                let rings = if ch > 0.0 {
                    vec![
                        (0.0, at(ch) - ch),
                        (ch, at(ch)),
                        (h, a),
                        (2.0 * h - ch, at(2.0 * h - ch)),
                        (2.0 * h, at(2.0 * h - ch) - ch),
                    ]
                } else {
                    vec![(0.0, at(0.0)), (h, a), (2.0 * h, at(2.0 * h))]
                };
                // straight pins need no ring at the middle
                let rings = if k == 0.0 {
                    rings.into_iter().filter(|r| r.0 != h).collect()
                } else {
                    rings
                };
                Parts {
                    negative: Side::Hole(hole(sides, a + ca, k, h + c, ch)),
                    positive: Side::Hole(hole(sides, a + ca, k, h + c, ch)),
                    pin: Some(Profile { sides, rings }),
                }
            }
            Kind::Plug | Kind::Key => Parts {
                negative: Side::Peg(peg(sides, a, k, h, ch)),
                positive: Side::Hole(hole(sides, a + ca, k, h + c, ch)),
                pin: None,
            },
            Kind::Magnet => Parts {
                negative: Side::Hole(hole(sides, a + c, 0.0, h + c, ch)),
                positive: Side::Hole(hole(sides, a + c, 0.0, h + c, ch)),
                pin: None,
            },
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn spelling_roundtrips() {
        for t in [
            "dowel",
            "plug:d=4,depth=5,clearance=0.1",
            "key:shape=hex,d=6",
            "magnet:d=6,h=3,count=2,set=1",
            "plug:shape=frustum",
            "key:shape=dovetail,taper=8",
            "dowel:shape=hex,taper=3,chamfer=0",
        ] {
            let s = ConnectorSpec::parse(t).unwrap();
            let back = ConnectorSpec::parse(&s.spelling()).unwrap();
            assert_eq!(back.spelling(), s.spelling(), "{t}");
            assert_eq!(back.parts(), s.parts(), "{t}");
        }
    }

    #[test]
    fn bad_spellings_are_named() {
        for t in [
            "bolt",
            "dowel:d",
            "dowel:d=abc",
            "dowel:colour=red",
            "dowel:clearance=-0.1",
            "key:shape=prism9",
            "dowel:count=0",
            "dowel:chamfer=3",
            "magnet:taper=5",
            "plug:taper=-1",
            "plug:taper=31",
            "plug:d=3,depth=20,taper=20",
        ] {
            assert!(ConnectorSpec::parse(t).is_err(), "{t}");
        }
    }

    #[test]
    fn hole_is_peg_plus_clearance() {
        let s = ConnectorSpec::parse("plug:d=5,depth=6,clearance=0.15,chamfer=0").unwrap();
        let p = s.parts();
        let (Side::Peg(peg), Side::Hole(hole)) = (&p.negative, &p.positive) else {
            panic!("a plug is a peg and a hole");
        };
        assert_eq!(peg.sides, hole.sides);
        assert!((hole.rings[0].1 - peg.rings[0].1 - 0.15).abs() < 1e-12);
        // the hole's volume: a prism of the hole's polygon, depth + clearance deep
        let n = hole.sides as f64;
        let a = 2.65_f64;
        let want = n * a * a * (std::f64::consts::PI / n).tan() * 6.15;
        assert!((hole.volume() - want).abs() < 1e-9);
    }

    #[test]
    fn frustum_walls_are_parallel_and_the_clearance_apart() {
        let s = ConnectorSpec::parse("plug:shape=frustum,taper=6,d=6,depth=5,chamfer=0").unwrap();
        assert_eq!(s.taper, 6.0);
        let p = s.parts();
        let (Side::Peg(peg), Side::Hole(hole)) = (&p.negative, &p.positive) else {
            panic!("a plug is a peg and a hole");
        };
        let k = 6f64.to_radians().tan();
        // both walls narrow at tan(taper) per mm
        let slope =
            |r: &[(f64, f64)]| (r[0].1 - r[r.len() - 1].1) / (r[r.len() - 1].0 - r[0].0).abs();
        assert!((slope(&peg.rings) - k).abs() < 1e-12);
        assert!((slope(&hole.rings) - k).abs() < 1e-12);
        // at the same depth the apothems differ by clearance / cos(taper): walls 0.15 apart
        let gap = (hole.rings[0].1 - peg.rings[0].1) * 6f64.to_radians().cos();
        assert!((gap - 0.15).abs() < 1e-12);
        // the exact volume of a frustum of similar polygons
        let (a1, a2) = (peg.ring_area(3.0), peg.ring_area(3.0 - 5.0 * k));
        let want = 5.0 / 3.0 * (a1 + a2 + (a1 * a2).sqrt());
        assert!((peg.volume() - want).abs() < 1e-9);
        // a dovetail key is a tapered square
        let d = ConnectorSpec::parse("key:shape=dovetail").unwrap();
        assert_eq!(
            (d.shape(), d.taper),
            (Shape::Prism { sides: 4 }, DEFAULT_TAPER)
        );
    }

    #[test]
    fn round_polygons_are_fine_enough() {
        for d in [1.0, 3.0, 5.0, 10.0, 40.0] {
            let a = d / 2.0;
            let n = Shape::Cylinder.sides(a) as f64;
            let corner = a / (std::f64::consts::PI / n).cos() - a;
            assert!(
                corner <= ROUND_TOLERANCE + 1e-12 || n >= 96.0,
                "d {d}: {corner}"
            );
        }
    }
}
