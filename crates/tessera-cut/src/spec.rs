//! Cutting sets: what the user asks for ([`CutSet`]), how it is spelled on the command line
//! and in recipes ([`CutSet::parse`]), and how it is resolved against a mesh into concrete
//! plane families ([`CutSet::resolve`]).
//!
//! Spellings (`DIR` is an axis letter `x`/`y`/`z` or a vector `dx,dy,dz`):
//!
//! | kind | text | meaning |
//! |---|---|---|
//! | `plane` | `z=12.5`, `0,0,10:0,0.3,1` | axis plane, or point:normal |
//! | `slabs` | `z:7`, `0,1,1:5` | N equal slabs over the model's extent along DIR |
//! | `spacing` | `z:5`, `z:5@2.5` | planes every STEP (through OFFSET, default 0) |
//! | `offsets` | `z:10,20,35`, `0,1,1:5,9` | planes at the given offsets along DIR |
//! | `radial` | `z:8`, `z:8@15`, `10,0,0:z:6` | N wedges around an axis through the bbox centre (or a point), first cut at the start angle in degrees |
//! | `grid` | `x:3,y:2`, `x:2,y:2,z:3` | equal slabs along two or three axes at once |
//! | `fit-bed` | `180,180,180` | fewest equal grid slabs so every piece fits the build volume (mm) |
//!
//! Resolution is O(n) in the mesh size (one pass for the extent along a direction).

use crate::surface::{unit, Plane, PlaneFamily};
use crate::CutError;
use serde::{Deserialize, Serialize};
use tessera_mesh::Mesh;

/// Most planes one set may resolve to (a guard against `--spacing z:1e-9`).
pub const MAX_PLANES: usize = 100_000;

/// Where the planes of a parallel family go.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Offsets {
    /// Planes at these offsets (`n·p = offset`).
    Explicit(Vec<f64>),
    /// `n` equal slabs over the mesh's extent along the direction (`n − 1` planes).
    Count(u32),
    /// Planes at `offset + k·step` for every integer `k` strictly inside the extent.
    Spacing {
        /// Distance between planes (mm, > 0).
        step: f64,
        /// One plane goes through this offset.
        offset: f64,
    },
}

/// One cutting set, as the user specifies it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum CutSet {
    /// One plane.
    Plane(Plane),
    /// Parallel planes along a direction.
    Parallel {
        /// Common normal (normalised on resolution).
        direction: [f64; 3],
        /// Where the planes go.
        offsets: Offsets,
    },
    /// `count` wedges around an axis (planes through the axis).
    Radial {
        /// A point on the axis; default the bounding-box centre.
        point: Option<[f64; 3]>,
        /// Axis direction.
        axis: [f64; 3],
        /// Number of wedges (≥ 2).
        count: u32,
        /// Angle of the first cut in degrees, measured from the axis' reference direction
        /// (`x` for a `z` axis, `y` for `x`, `z` for `y`; otherwise a fixed perpendicular).
        start_deg: f64,
    },
    /// Equal slabs along several directions at once (cells are combined indices).
    Grid(Vec<([f64; 3], u32)>),
    /// The fewest equal x/y/z slabs so every piece fits in a build volume of `size` mm.
    FitBed {
        /// Build volume (mm).
        size: [f64; 3],
    },
}

/// A cutting set resolved against a mesh.
#[derive(Clone, Debug, PartialEq)]
pub enum ResolvedFamily {
    /// Parallel planes cut in one pass.
    Parallel(PlaneFamily),
    /// Wedges around an axis.
    Radial(RadialFan),
}

/// `count` half-planes around an axis at angles `start + 360°·i/count`.
#[derive(Clone, Debug, PartialEq)]
pub struct RadialFan {
    /// A point on the axis.
    pub center: [f64; 3],
    /// Unit axis.
    pub axis: [f64; 3],
    /// Unit reference direction perpendicular to the axis (angle 0).
    pub u: [f64; 3],
    /// `axis × u`.
    pub v: [f64; 3],
    /// Number of wedges.
    pub count: u32,
    /// Start angle (degrees).
    pub start_deg: f64,
}

impl RadialFan {
    /// The full plane through the axis containing the half-plane at angle index `i`; its
    /// positive side holds the angles `(θ_i, θ_i + 180°)`.
    pub fn plane(&self, i: u32) -> Plane {
        let th = (self.start_deg + 360.0 * i as f64 / self.count as f64).to_radians();
        let (s, c) = th.sin_cos();
        let m = [
            -s * self.u[0] + c * self.v[0],
            -s * self.u[1] + c * self.v[1],
            -s * self.u[2] + c * self.v[2],
        ];
        Plane::through(self.center, m).unwrap_or(Plane {
            normal: self.v,
            offset: 0.0,
        })
    }
}

fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

fn spec_err(kind: &str, text: &str, message: impl Into<String>) -> CutError {
    CutError::Spec {
        kind: kind.to_string(),
        text: text.to_string(),
        message: message.into(),
    }
}

const DIR_HELP: &str = "a direction is an axis letter x, y or z, or a vector like 0,1,1";

fn parse_num(kind: &str, text: &str, s: &str, what: &str) -> Result<f64, CutError> {
    s.trim()
        .parse::<f64>()
        .ok()
        .filter(|v| v.is_finite())
        .ok_or_else(|| spec_err(kind, text, format!("'{s}' is not a number ({what})")))
}

fn parse_count(kind: &str, text: &str, s: &str) -> Result<u32, CutError> {
    s.trim()
        .parse::<u32>()
        .ok()
        .ok_or_else(|| spec_err(kind, text, format!("'{s}' is not a whole number (a count)")))
}

fn parse_vec3(kind: &str, text: &str, s: &str, what: &str) -> Result<[f64; 3], CutError> {
    let parts: Vec<&str> = s.split(',').collect();
    if parts.len() != 3 {
        return Err(spec_err(
            kind,
            text,
            format!("'{s}' must be three comma-separated numbers ({what})"),
        ));
    }
    let mut v = [0.0; 3];
    for (k, p) in parts.iter().enumerate() {
        v[k] = parse_num(kind, text, p, what)?;
    }
    Ok(v)
}

fn axis_letter(s: &str) -> Option<[f64; 3]> {
    match s.trim() {
        "x" | "X" => Some([1.0, 0.0, 0.0]),
        "y" | "Y" => Some([0.0, 1.0, 0.0]),
        "z" | "Z" => Some([0.0, 0.0, 1.0]),
        _ => None,
    }
}

fn parse_dir(kind: &str, text: &str, s: &str) -> Result<[f64; 3], CutError> {
    let v = match axis_letter(s) {
        Some(v) => v,
        None if s.contains(',') => parse_vec3(kind, text, s, "a direction")?,
        None => {
            return Err(spec_err(
                kind,
                text,
                format!("'{s}' is not a direction; {DIR_HELP}"),
            ))
        }
    };
    unit(v).ok_or_else(|| spec_err(kind, text, "the direction must not be zero"))
}

/// Splits `DIR:REST` where DIR may itself contain commas (`0,1,1:5`).
fn split_dir<'a>(kind: &str, text: &'a str, form: &str) -> Result<(&'a str, &'a str), CutError> {
    text.split_once(':')
        .ok_or_else(|| spec_err(kind, text, format!("expected {form}; {DIR_HELP}")))
}

impl CutSet {
    /// Parses one command-line / recipe spelling (see the module docs for every form).
    /// `kind` is the option name without dashes: `plane`, `slabs`, `spacing`, `offsets`,
    /// `radial`, `grid`, `fit-bed`.
    ///
    /// ```
    /// use tessera_cut::{CutSet, Offsets};
    /// let s = CutSet::parse("slabs", "z:7").unwrap();
    /// assert_eq!(s, CutSet::Parallel { direction: [0.0, 0.0, 1.0], offsets: Offsets::Count(7) });
    /// assert!(CutSet::parse("plane", "w=3").is_err());
    /// ```
    pub fn parse(kind: &str, text: &str) -> Result<CutSet, CutError> {
        let t = text.trim();
        match kind {
            "plane" => {
                if let Some((a, v)) = t.split_once('=') {
                    let n = axis_letter(a).ok_or_else(|| {
                        spec_err(kind, text, format!("'{a}' is not an axis; use x=, y= or z="))
                    })?;
                    let d = parse_num(kind, text, v, "the plane's position")?;
                    return Ok(CutSet::Plane(Plane { normal: n, offset: d }));
                }
                let (p, n) = t.split_once(':').ok_or_else(|| {
                    spec_err(
                        kind,
                        text,
                        "expected AXIS=VALUE (z=12.5) or POINT:NORMAL (0,0,10:0,0.3,1)",
                    )
                })?;
                let p = parse_vec3(kind, text, p, "a point")?;
                let n = parse_vec3(kind, text, n, "a normal")?;
                let plane = Plane::through(p, n)
                    .ok_or_else(|| spec_err(kind, text, "the normal must not be zero"))?;
                Ok(CutSet::Plane(plane))
            }
            "slabs" => {
                let (d, n) = split_dir(kind, text, "DIR:COUNT (z:7)")?;
                let direction = parse_dir(kind, text, d)?;
                let n = parse_count(kind, text, n)?;
                if n < 1 {
                    return Err(spec_err(kind, text, "the slab count must be at least 1"));
                }
                Ok(CutSet::Parallel {
                    direction,
                    offsets: Offsets::Count(n),
                })
            }
            "spacing" => {
                let (d, rest) = split_dir(kind, text, "DIR:STEP or DIR:STEP@OFFSET (z:5@2.5)")?;
                let direction = parse_dir(kind, text, d)?;
                let (step, offset) = match rest.split_once('@') {
                    Some((s, o)) => (
                        parse_num(kind, text, s, "the step")?,
                        parse_num(kind, text, o, "the offset")?,
                    ),
                    None => (parse_num(kind, text, rest, "the step")?, 0.0),
                };
                if step <= 0.0 {
                    return Err(spec_err(kind, text, "the step must be positive"));
                }
                Ok(CutSet::Parallel {
                    direction,
                    offsets: Offsets::Spacing { step, offset },
                })
            }
            "offsets" => {
                let (d, rest) = split_dir(kind, text, "DIR:V1,V2,... (z:10,20)")?;
                let direction = parse_dir(kind, text, d)?;
                let vals = rest
                    .split(',')
                    .map(|v| parse_num(kind, text, v, "an offset"))
                    .collect::<Result<Vec<_>, _>>()?;
                Ok(CutSet::Parallel {
                    direction,
                    offsets: Offsets::Explicit(vals),
                })
            }
            "radial" => {
                let parts: Vec<&str> = t.split(':').collect();
                let form = "AXIS:COUNT[@START_DEG] (z:8@15) or POINT:AXIS:COUNT[@START_DEG]";
                let (point, axis, rest) = match parts.as_slice() {
                    [a, r] => (None, *a, *r),
                    [p, a, r] => (Some(parse_vec3(kind, text, p, "a point on the axis")?), *a, *r),
                    _ => return Err(spec_err(kind, text, format!("expected {form}"))),
                };
                let axis = parse_dir(kind, text, axis)?;
                let (count, start_deg) = match rest.split_once('@') {
                    Some((c, a)) => (
                        parse_count(kind, text, c)?,
                        parse_num(kind, text, a, "the start angle in degrees")?,
                    ),
                    None => (parse_count(kind, text, rest)?, 0.0),
                };
                if count < 2 {
                    return Err(spec_err(kind, text, "the wedge count must be at least 2"));
                }
                Ok(CutSet::Radial {
                    point,
                    axis,
                    count,
                    start_deg,
                })
            }
            "grid" => {
                let mut fams = Vec::new();
                for item in t.split(',') {
                    let (a, n) = item.split_once(':').ok_or_else(|| {
                        spec_err(kind, text, "expected AXIS:COUNT items like x:3,y:2")
                    })?;
                    let d = axis_letter(a).ok_or_else(|| {
                        spec_err(kind, text, format!("'{a}' is not an axis (x, y or z)"))
                    })?;
                    let n = parse_count(kind, text, n)?;
                    if n < 1 {
                        return Err(spec_err(kind, text, "each count must be at least 1"));
                    }
                    if fams.iter().any(|(e, _): &([f64; 3], u32)| *e == d) {
                        return Err(spec_err(kind, text, format!("axis '{a}' given twice")));
                    }
                    fams.push((d, n));
                }
                Ok(CutSet::Grid(fams))
            }
            "fit-bed" | "fit_bed" => {
                let size = parse_vec3(kind, text, t, "the build volume X,Y,Z in mm")?;
                if size.iter().any(|s| *s <= 0.0) {
                    return Err(spec_err(kind, text, "every build volume size must be positive"));
                }
                Ok(CutSet::FitBed { size })
            }
            _ => Err(spec_err(
                kind,
                text,
                "unknown cutting option; use plane, slabs, spacing, offsets, radial, grid or fit-bed",
            )),
        }
    }

    /// Resolves the set against a mesh into plane families (in cutting order).
    /// `set` is the set's index, used in error messages.
    pub fn resolve(&self, mesh: &Mesh, set: usize) -> Result<Vec<ResolvedFamily>, CutError> {
        let bad = |message: String| CutError::BadSet { set, message };
        match self {
            CutSet::Plane(p) => {
                if unit(p.normal).is_none() || !p.offset.is_finite() {
                    return Err(bad(
                        "the plane's normal must be non-zero and finite, its offset finite".into(),
                    ));
                }
                let pl = *p;
                Ok(vec![ResolvedFamily::Parallel(PlaneFamily::single(pl))])
            }
            CutSet::Parallel { direction, offsets } => {
                let n = unit(*direction)
                    .ok_or_else(|| bad("the direction must be non-zero and finite".into()))?;
                let offs = resolve_offsets(mesh, n, offsets).map_err(bad)?;
                let fam = PlaneFamily::new(n, offs)
                    .ok_or_else(|| bad("offsets must be finite".into()))?;
                Ok(vec![ResolvedFamily::Parallel(fam)])
            }
            CutSet::Grid(items) => {
                if items.is_empty() {
                    return Err(bad("a grid needs at least one axis".into()));
                }
                let mut out = Vec::new();
                for (d, count) in items {
                    let n =
                        unit(*d).ok_or_else(|| bad("a grid direction must be non-zero".into()))?;
                    let offs = resolve_offsets(mesh, n, &Offsets::Count(*count)).map_err(bad)?;
                    let fam = PlaneFamily::new(n, offs)
                        .ok_or_else(|| bad("offsets must be finite".into()))?;
                    out.push(ResolvedFamily::Parallel(fam));
                }
                Ok(out)
            }
            CutSet::FitBed { size } => {
                if size.iter().any(|s| !(s.is_finite() && *s > 0.0)) {
                    return Err(bad("every build volume size must be positive".into()));
                }
                let b = mesh.bbox();
                let ext = b.size();
                let mut out = Vec::new();
                for k in 0..3 {
                    let count = (ext[k] / size[k]).ceil().max(1.0);
                    if count > MAX_PLANES as f64 {
                        return Err(bad(format!(
                            "{} slabs along axis {k} exceed the limit {MAX_PLANES}",
                            count
                        )));
                    }
                    let count = count as u32;
                    let mut d = [0.0; 3];
                    d[k] = 1.0;
                    let offs = resolve_offsets(mesh, d, &Offsets::Count(count)).map_err(bad)?;
                    if let Some(f) = PlaneFamily::new(d, offs) {
                        out.push(ResolvedFamily::Parallel(f));
                    }
                }
                Ok(out)
            }
            CutSet::Radial {
                point,
                axis,
                count,
                start_deg,
            } => {
                let a = unit(*axis).ok_or_else(|| bad("the axis must be non-zero".into()))?;
                if *count < 2 {
                    return Err(bad("a radial set needs at least 2 wedges".into()));
                }
                if *count as usize > MAX_PLANES || !start_deg.is_finite() {
                    return Err(bad("wedge count too large or start angle not finite".into()));
                }
                let center = match point {
                    Some(p) => *p,
                    None => snap_axis_to_vertex(mesh, mesh.bbox().center(), a),
                };
                if center.iter().any(|c| !c.is_finite()) {
                    return Err(bad("the axis point is not finite (empty mesh?)".into()));
                }
                // Reference direction: the next axis after the dominant one (x for z).
                let k = (0..3)
                    .max_by(|&i, &j| a[i].abs().total_cmp(&a[j].abs()))
                    .unwrap_or(2);
                let mut r = [0.0; 3];
                r[(k + 1) % 3] = 1.0;
                // u = r minus its component along a, normalised
                let ra = r[0] * a[0] + r[1] * a[1] + r[2] * a[2];
                let u = unit([r[0] - ra * a[0], r[1] - ra * a[1], r[2] - ra * a[2]])
                    .ok_or_else(|| bad("degenerate axis".into()))?;
                let v = cross(a, u);
                Ok(vec![ResolvedFamily::Radial(RadialFan {
                    center,
                    axis: a,
                    u,
                    v,
                    count: *count,
                    start_deg: *start_deg,
                })])
            }
        }
    }
}

/// Extent of the mesh along a unit direction (min, max of n·p over all vertices).
pub fn extent(mesh: &Mesh, n: [f64; 3]) -> (f64, f64) {
    let mut lo = f64::INFINITY;
    let mut hi = f64::NEG_INFINITY;
    for p in &mesh.positions {
        let d = n[0] * p[0] + n[1] * p[1] + n[2] * p[2];
        lo = lo.min(d);
        hi = hi.max(d);
    }
    (lo, hi)
}

/// The default radial axis runs through the bounding-box centre. Lathe-made models (vases,
/// totems, spheres) have vertices on their axis that the rounded centre misses by ~1e-15 mm,
/// which would leave slivers a hair away from every radial plane. When a vertex lies within
/// 1e-9 of the model's size of the axis, the axis goes exactly through the closest such vertex
/// instead, so those vertices lie exactly on every plane of the fan.
fn snap_axis_to_vertex(mesh: &Mesh, c: [f64; 3], a: [f64; 3]) -> [f64; 3] {
    let tol = 1e-9 * mesh.bbox().diagonal();
    let mut best: Option<([f64; 3], f64)> = None;
    for p in &mesh.positions {
        let d = [p[0] - c[0], p[1] - c[1], p[2] - c[2]];
        let t = d[0] * a[0] + d[1] * a[1] + d[2] * a[2];
        let r = [d[0] - t * a[0], d[1] - t * a[1], d[2] - t * a[2]];
        let dist = (r[0] * r[0] + r[1] * r[1] + r[2] * r[2]).sqrt();
        if dist <= tol && best.map_or(true, |(_, b)| dist < b) {
            best = Some((*p, dist));
        }
    }
    best.map(|(p, _)| p).unwrap_or(c)
}

fn resolve_offsets(mesh: &Mesh, n: [f64; 3], o: &Offsets) -> Result<Vec<f64>, String> {
    match o {
        Offsets::Explicit(v) => {
            if v.len() > MAX_PLANES {
                return Err(format!("{} planes exceed the limit {MAX_PLANES}", v.len()));
            }
            Ok(v.clone())
        }
        Offsets::Count(c) => {
            if *c == 0 {
                return Err("the slab count must be at least 1".into());
            }
            if *c as usize > MAX_PLANES {
                return Err(format!("{c} slabs exceed the limit {MAX_PLANES}"));
            }
            let (lo, hi) = extent(mesh, n);
            if !(lo.is_finite() && hi.is_finite()) || hi <= lo {
                return Err("the mesh has no extent along the direction".into());
            }
            Ok((1..*c)
                .map(|i| lo + (hi - lo) * (i as f64 / *c as f64))
                .collect())
        }
        Offsets::Spacing { step, offset } => {
            if !(step.is_finite() && *step > 0.0 && offset.is_finite()) {
                return Err("the step must be positive and the offset finite".into());
            }
            let (lo, hi) = extent(mesh, n);
            if !(lo.is_finite() && hi.is_finite()) {
                return Err("the mesh is empty".into());
            }
            let k0 = ((lo - offset) / step).floor();
            let k1 = ((hi - offset) / step).ceil();
            if k1 - k0 > MAX_PLANES as f64 {
                return Err(format!(
                    "step {step} gives more than {MAX_PLANES} planes over the extent {}",
                    hi - lo
                ));
            }
            let mut out = Vec::new();
            let mut k = k0;
            while k <= k1 {
                let d = offset + k * step;
                if d > lo && d < hi {
                    out.push(d);
                }
                k += 1.0;
            }
            Ok(out)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parse_forms() {
        assert_eq!(
            CutSet::parse("plane", "z=12.5").unwrap(),
            CutSet::Plane(Plane {
                normal: [0.0, 0.0, 1.0],
                offset: 12.5
            })
        );
        let CutSet::Plane(p) = CutSet::parse("plane", "0,0,10:0,0.3,1").unwrap() else {
            panic!()
        };
        assert_eq!(p.normal, [0.0, 0.3, 1.0]);
        assert_eq!(p.offset, 10.0);
        let CutSet::Plane(p) = CutSet::parse("plane", "0,0,10:0,0,-2").unwrap() else {
            panic!()
        };
        assert_eq!((p.normal, p.offset), ([0.0, 0.0, -1.0], -10.0));
        assert_eq!(
            CutSet::parse("spacing", "z:5@2.5").unwrap(),
            CutSet::Parallel {
                direction: [0.0, 0.0, 1.0],
                offsets: Offsets::Spacing {
                    step: 5.0,
                    offset: 2.5
                }
            }
        );
        assert!(matches!(
            CutSet::parse("slabs", "0,1,1:5").unwrap(),
            CutSet::Parallel {
                offsets: Offsets::Count(5),
                ..
            }
        ));
        assert_eq!(
            CutSet::parse("radial", "z:8@15").unwrap(),
            CutSet::Radial {
                point: None,
                axis: [0.0, 0.0, 1.0],
                count: 8,
                start_deg: 15.0
            }
        );
        assert!(matches!(
            CutSet::parse("radial", "1,2,3:x:4").unwrap(),
            CutSet::Radial {
                point: Some([1.0, 2.0, 3.0]),
                count: 4,
                ..
            }
        ));
        assert_eq!(
            CutSet::parse("grid", "x:3,y:2").unwrap(),
            CutSet::Grid(vec![([1.0, 0.0, 0.0], 3), ([0.0, 1.0, 0.0], 2)])
        );
        assert_eq!(
            CutSet::parse("fit-bed", "180,180,180").unwrap(),
            CutSet::FitBed { size: [180.0; 3] }
        );
        assert!(matches!(
            CutSet::parse("offsets", "z:1,2,3").unwrap(),
            CutSet::Parallel {
                offsets: Offsets::Explicit(_),
                ..
            }
        ));
    }

    #[test]
    fn parse_errors_name_text_and_forms() {
        for (k, t) in [
            ("plane", "q=3"),
            ("plane", "z=abc"),
            ("plane", "1,2:0,0,1"),
            ("plane", "0,0,0:0,0,0"),
            ("slabs", "z7"),
            ("slabs", "z:0"),
            ("slabs", "w:3"),
            ("spacing", "z:-1"),
            ("radial", "z:1"),
            ("grid", "x:3,x:2"),
            ("fit-bed", "180,180"),
            ("bogus", "z:1"),
        ] {
            let e = CutSet::parse(k, t).unwrap_err();
            let msg = e.to_string();
            assert!(msg.contains(t), "{msg}");
        }
        let msg = CutSet::parse("slabs", "w:3").unwrap_err().to_string();
        assert!(msg.contains("axis letter"), "{msg}");
    }

    #[test]
    fn resolve_counts_and_spacing() {
        let m = tessera_mesh::demo::cube(10.0);
        let s = CutSet::parse("slabs", "z:4").unwrap();
        let r = s.resolve(&m, 0).unwrap();
        let ResolvedFamily::Parallel(f) = &r[0] else {
            panic!()
        };
        let offs: Vec<f64> = f.planes().iter().map(|p| p.offset).collect();
        assert_eq!(offs, vec![2.5, 5.0, 7.5]);
        let s = CutSet::parse("spacing", "z:3@1").unwrap();
        let ResolvedFamily::Parallel(f) = &s.resolve(&m, 0).unwrap()[0] else {
            panic!()
        };
        let offs: Vec<f64> = f.planes().iter().map(|p| p.offset).collect();
        assert_eq!(offs, vec![1.0, 4.0, 7.0]);
        let s = CutSet::parse("fit-bed", "6,10,4").unwrap();
        let r = s.resolve(&m, 0).unwrap();
        let lens: Vec<usize> = r
            .iter()
            .map(|f| match f {
                ResolvedFamily::Parallel(f) => f.planes().len(),
                ResolvedFamily::Radial(_) => 99,
            })
            .collect();
        assert_eq!(lens, vec![1, 0, 2]);
        assert!(CutSet::parse("spacing", "z:1e-9")
            .unwrap()
            .resolve(&m, 0)
            .is_err());
    }

    #[test]
    fn radial_planes() {
        let m = tessera_mesh::demo::cube(10.0);
        let s = CutSet::parse("radial", "z:4").unwrap();
        let ResolvedFamily::Radial(f) = &s.resolve(&m, 0).unwrap()[0] else {
            panic!()
        };
        let p0 = f.plane(0);
        // plane at angle 0 contains the x axis direction, normal +y
        assert!((p0.normal[1] - 1.0).abs() < 1e-15);
        let p1 = f.plane(1);
        assert!((p1.normal[0] + 1.0).abs() < 1e-15);
    }
}
