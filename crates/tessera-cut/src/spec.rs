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
//! | `cylinder` | `z:r=10,20`, `0,1,1:r=5`, `10,0,0:z:r=5`, `z:count=3`, `z:step=5@2.5` | concentric cylinders around an axis through the bbox centre (or a point) |
//! | `sphere` | `r=15,30`, `0,0,20:r=15`, `count=4`, `step=10` | concentric spheres around the bbox centre (or a point) |
//! | `shells` | `cylinder:z:4`, `cylinder:10,0,0:z:4`, `sphere:4`, `sphere:0,0,20:4` | N concentric surfaces evenly over the model's radial extent |
//! | `voronoi` | `count=40,seed=7`, `count=60,place=surface,lloyd=3`, `density=0,0,10:15`, `seeds=points.txt` | the solid ∩ each 3D Voronoi cell of seeds inside the solid (or on its surface, denser near a point or axis, from a file), optionally relaxed by Lloyd steps ([`crate::voronoi`]) |
//! | `wave` | `z:amplitude=2,wavelength=15`, `z:amplitude=1.5,wavelength=20,wavelength2=20,at=30,phase=90,direction=y` | a sine-wave surface over the plane across AXIS |
//!
//! Radii of `count=N` (and `shells`) are `r_min + (r_max − r_min)·i/(N + 1)`, `i = 1..N`:
//! N + 1 equally thick shells of material. `r_max` is the largest distance of a vertex from
//! the axis (centre); `r_min` is 0 when the axis (centre) runs through the solid, else the
//! smallest vertex distance (a torus is cut through its tube, not its hole).
//! A wave is `AXIS·p = at + A·sin(2π·u/λ + phase)` (times `sin(2π·v/λ₂)` with `wavelength2`,
//! an egg-crate of knobs), `u` along `direction` (default: x for a z axis, y for x, z for y),
//! `at` defaulting to the bbox centre.
//!
//! Resolution is O(n) in the mesh size (one pass for the extent along a direction).

use crate::curved::{perpendicular, CurvedFamily, Wave};
use crate::surface::{unit, Plane, PlaneFamily};
use crate::CutError;
use serde::{Deserialize, Serialize};
use tessera_mesh::mesh::cross;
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

/// Radii of a concentric family (cylinders or spheres).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Radii {
    /// These radii (mm, > 0).
    Explicit(Vec<f64>),
    /// `n` surfaces evenly over `(r_min, r_max)`: radii `r_min + (r_max − r_min)·i/(n + 1)`,
    /// `r_min` being 0 when the axis / centre runs through the solid, else the nearest vertex.
    Count(u32),
    /// Radii `offset + k·step` inside `(0, r_max)`.
    Spacing {
        /// Distance between surfaces (mm, > 0).
        step: f64,
        /// One surface has this radius (or would, extended).
        offset: f64,
    },
}

/// A wave cutting surface as specified (see the module docs).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct WaveSpec {
    /// The axis across whose base plane the wave runs (its "up").
    pub axis: [f64; 3],
    /// Offset of the base plane along the axis; default the bbox centre.
    pub at: Option<f64>,
    /// Amplitude (mm, > 0).
    pub amplitude: f64,
    /// Wavelength (mm, > 0).
    pub wavelength: f64,
    /// Second wavelength (across `direction`) for an egg-crate.
    pub wavelength2: Option<f64>,
    /// Direction the wave runs along (perpendicular to the axis).
    pub direction: Option<[f64; 3]>,
    /// Phase in degrees.
    pub phase_deg: f64,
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
    /// Concentric cylinders around an axis.
    Cylinder {
        /// A point on the axis; default the bounding-box centre.
        point: Option<[f64; 3]>,
        /// Axis direction.
        axis: [f64; 3],
        /// Radii.
        radii: Radii,
    },
    /// Concentric spheres.
    Sphere {
        /// Centre; default the bounding-box centre.
        center: Option<[f64; 3]>,
        /// Radii.
        radii: Radii,
    },
    /// A sine-wave surface.
    Wave(WaveSpec),
    /// A 3D Voronoi diagram (see [`crate::voronoi`]).
    Voronoi(crate::voronoi::VoronoiSpec),
}

/// A cutting set resolved against a mesh.
#[derive(Clone, Debug, PartialEq)]
pub enum ResolvedFamily {
    /// Parallel planes cut in one pass.
    Parallel(PlaneFamily),
    /// Wedges around an axis.
    Radial(RadialFan),
    /// Curved surfaces cut in one pass.
    Curved(CurvedFamily),
    /// A Voronoi diagram cut in one pass.
    Voronoi(Box<crate::voronoi::Diagram>),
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
                        spec_err(
                            kind,
                            text,
                            format!("'{a}' is not an axis; use x=, y= or z="),
                        )
                    })?;
                    let d = parse_num(kind, text, v, "the plane's position")?;
                    return Ok(CutSet::Plane(Plane {
                        normal: n,
                        offset: d,
                    }));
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
                    [p, a, r] => (
                        Some(parse_vec3(kind, text, p, "a point on the axis")?),
                        *a,
                        *r,
                    ),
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
                    return Err(spec_err(
                        kind,
                        text,
                        "every build volume size must be positive",
                    ));
                }
                Ok(CutSet::FitBed { size })
            }
            "cylinder" => {
                let parts: Vec<&str> = t.split(':').collect();
                let form =
                    "AXIS:r=R1,R2 (z:r=10,20), POINT:AXIS:r=R, AXIS:count=N or AXIS:step=S[@R0]";
                let (point, axis, rest) = match parts.as_slice() {
                    [a, r] => (None, *a, *r),
                    [p, a, r] => (
                        Some(parse_vec3(kind, text, p, "a point on the axis")?),
                        *a,
                        *r,
                    ),
                    _ => return Err(spec_err(kind, text, format!("expected {form}"))),
                };
                let axis = parse_dir(kind, text, axis)?;
                let radii = parse_radii(kind, text, rest, form)?;
                Ok(CutSet::Cylinder { point, axis, radii })
            }
            "sphere" => {
                let form = "r=R1,R2 (r=15,30), CENTER:r=R (0,0,20:r=15), count=N or step=S[@R0]";
                let (center, rest) = match t.split_once(':') {
                    Some((c, r)) => (Some(parse_vec3(kind, text, c, "the centre")?), r),
                    None => (None, t),
                };
                let radii = parse_radii(kind, text, rest, form)?;
                Ok(CutSet::Sphere { center, radii })
            }
            "shells" => {
                let form = "cylinder:AXIS:N (cylinder:z:4), cylinder:POINT:AXIS:N, sphere:N or sphere:CENTER:N";
                let parts: Vec<&str> = t.split(':').collect();
                let count = |c: &str| -> Result<Radii, CutError> {
                    let n = parse_count(kind, text, c)?;
                    if n < 1 {
                        return Err(spec_err(kind, text, "the surface count must be at least 1"));
                    }
                    Ok(Radii::Count(n))
                };
                match parts.as_slice() {
                    ["cylinder", a, n] => Ok(CutSet::Cylinder {
                        point: None,
                        axis: parse_dir(kind, text, a)?,
                        radii: count(n)?,
                    }),
                    ["cylinder", p, a, n] => Ok(CutSet::Cylinder {
                        point: Some(parse_vec3(kind, text, p, "a point on the axis")?),
                        axis: parse_dir(kind, text, a)?,
                        radii: count(n)?,
                    }),
                    ["sphere", n] => Ok(CutSet::Sphere {
                        center: None,
                        radii: count(n)?,
                    }),
                    ["sphere", c, n] => Ok(CutSet::Sphere {
                        center: Some(parse_vec3(kind, text, c, "the centre")?),
                        radii: count(n)?,
                    }),
                    _ => Err(spec_err(kind, text, format!("expected {form}"))),
                }
            }
            "wave" => {
                let form = "AXIS:amplitude=A,wavelength=L[,wavelength2=L2][,at=V][,phase=DEG][,direction=x|y|z|DX;DY;DZ]";
                let (a, rest) = t
                    .split_once(':')
                    .ok_or_else(|| spec_err(kind, text, format!("expected {form}")))?;
                let axis = parse_dir(kind, text, a)?;
                let mut w = WaveSpec {
                    axis,
                    at: None,
                    amplitude: f64::NAN,
                    wavelength: f64::NAN,
                    wavelength2: None,
                    direction: None,
                    phase_deg: 0.0,
                };
                for item in rest.split(',') {
                    let (k, v) = item.split_once('=').ok_or_else(|| {
                        spec_err(
                            kind,
                            text,
                            format!("'{item}' is not KEY=VALUE; expected {form}"),
                        )
                    })?;
                    match k.trim() {
                        "amplitude" | "a" => {
                            w.amplitude = parse_num(kind, text, v, "the amplitude")?
                        }
                        "wavelength" | "l" => {
                            w.wavelength = parse_num(kind, text, v, "the wavelength")?
                        }
                        "wavelength2" | "l2" => {
                            w.wavelength2 = Some(parse_num(kind, text, v, "the second wavelength")?)
                        }
                        "at" => w.at = Some(parse_num(kind, text, v, "the offset along the axis")?),
                        "phase" => w.phase_deg = parse_num(kind, text, v, "the phase in degrees")?,
                        "direction" => {
                            let d = match axis_letter(v) {
                                Some(d) => d,
                                None => {
                                    parse_vec3(kind, text, &v.replace(';', ","), "a direction")?
                                }
                            };
                            w.direction = Some(d);
                        }
                        other => {
                            return Err(spec_err(
                                kind,
                                text,
                                format!("unknown wave key '{other}'; expected {form}"),
                            ))
                        }
                    }
                }
                if !(w.amplitude.is_finite() && w.amplitude > 0.0) {
                    return Err(spec_err(kind, text, "a positive amplitude=A is required"));
                }
                if !(w.wavelength.is_finite() && w.wavelength > 0.0) {
                    return Err(spec_err(kind, text, "a positive wavelength=L is required"));
                }
                if w.wavelength2.is_some_and(|l| l <= 0.0) {
                    return Err(spec_err(kind, text, "wavelength2 must be positive"));
                }
                Ok(CutSet::Wave(w))
            }
            "voronoi" => crate::voronoi::VoronoiSpec::parse(t)
                .map(CutSet::Voronoi)
                .map_err(|m| spec_err(kind, text, m)),
            _ => Err(spec_err(
                kind,
                text,
                "unknown cutting option; use plane, slabs, spacing, offsets, radial, grid, \
                 fit-bed, cylinder, sphere, shells, wave or voronoi",
            )),
        }
    }

    /// Resolves the set against a mesh into plane families (in cutting order).
    /// `set` is the set's index, used in error messages.
    pub fn resolve(&self, mesh: &Mesh, set: usize) -> Result<Vec<ResolvedFamily>, CutError> {
        let bad = |message: String| CutError::BadSet { set, message };
        match self {
            CutSet::Voronoi(v) => Ok(vec![ResolvedFamily::Voronoi(Box::new(
                crate::voronoi::resolve(v, mesh, set)?,
            ))]),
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
            CutSet::Cylinder { point, axis, radii } => {
                let a = unit(*axis).ok_or_else(|| bad("the axis must be non-zero".into()))?;
                let c = match point {
                    Some(p) => *p,
                    None => snap_axis_to_vertex(mesh, mesh.bbox().center(), a),
                };
                if c.iter().any(|x| !x.is_finite()) {
                    return Err(bad("the axis point is not finite (empty mesh?)".into()));
                }
                let axis_dist = |p: &[f64; 3]| {
                    let d = [p[0] - c[0], p[1] - c[1], p[2] - c[2]];
                    let t = d[0] * a[0] + d[1] * a[1] + d[2] * a[2];
                    let r = [d[0] - t * a[0], d[1] - t * a[1], d[2] - t * a[2]];
                    (r[0] * r[0] + r[1] * r[1] + r[2] * r[2]).sqrt()
                };
                let (near, rmax) = radial_extent(mesh, axis_dist);
                // A count spreads the surfaces over the material's radial extent: from the
                // axis when it runs through the solid somewhere (9 probes along it), else from
                // the nearest vertex (a torus around its axis: through the tube, not the hole).
                let rmin = if matches!(radii, Radii::Count(_)) {
                    let (lo, hi) = extent(mesh, a);
                    let through = (0..9).any(|k| {
                        let t = lo + (hi - lo) * (k as f64 + 0.5) / 9.0;
                        let base = c[0] * a[0] + c[1] * a[1] + c[2] * a[2];
                        let q = [
                            c[0] + (t - base) * a[0],
                            c[1] + (t - base) * a[1],
                            c[2] + (t - base) * a[2],
                        ];
                        tessera_mesh::inside::contains(mesh, q) != Some(false)
                    });
                    if through {
                        0.0
                    } else {
                        near
                    }
                } else {
                    0.0
                };
                let rs = resolve_radii(radii, rmin, rmax).map_err(bad)?;
                let dir = if *axis == [0.0; 3] { a } else { *axis };
                let fam = CurvedFamily::cylinders(c, dir, rs)
                    .ok_or_else(|| bad("radii must be positive and finite".into()))?;
                Ok(vec![ResolvedFamily::Curved(fam)])
            }
            CutSet::Sphere { center, radii } => {
                let c = center.unwrap_or_else(|| mesh.bbox().center());
                if c.iter().any(|x| !x.is_finite()) {
                    return Err(bad("the centre is not finite (empty mesh?)".into()));
                }
                let dist = |p: &[f64; 3]| {
                    ((p[0] - c[0]).powi(2) + (p[1] - c[1]).powi(2) + (p[2] - c[2]).powi(2)).sqrt()
                };
                let (near, rmax) = radial_extent(mesh, dist);
                // as for cylinders: from the centre when it lies in the material
                let rmin = if matches!(radii, Radii::Count(_))
                    && tessera_mesh::inside::contains(mesh, c) == Some(false)
                {
                    near
                } else {
                    0.0
                };
                let rs = resolve_radii(radii, rmin, rmax).map_err(bad)?;
                let fam = CurvedFamily::spheres(c, rs)
                    .ok_or_else(|| bad("radii must be positive and finite".into()))?;
                Ok(vec![ResolvedFamily::Curved(fam)])
            }
            CutSet::Wave(w) => {
                let n = unit(w.axis).ok_or_else(|| bad("the wave axis must be non-zero".into()))?;
                let e1 = match w.direction {
                    Some(d) => {
                        let d = unit(d)
                            .ok_or_else(|| bad("the wave direction must be non-zero".into()))?;
                        let along = d[0] * n[0] + d[1] * n[1] + d[2] * n[2];
                        if along.abs() > 1e-9 {
                            return Err(bad(
                                "the wave direction must be perpendicular to its axis".into(),
                            ));
                        }
                        d
                    }
                    None => {
                        let k = (0..3)
                            .max_by(|&i, &j| n[i].abs().total_cmp(&n[j].abs()))
                            .unwrap_or(2);
                        let mut r = [0.0; 3];
                        r[(k + 1) % 3] = 1.0;
                        let ra = r[0] * n[0] + r[1] * n[1] + r[2] * n[2];
                        unit([r[0] - ra * n[0], r[1] - ra * n[1], r[2] - ra * n[2]])
                            .unwrap_or_else(|| perpendicular(n))
                    }
                };
                let e2 = cross(n, e1);
                let ok = |v: f64| v.is_finite() && v > 0.0;
                if !ok(w.amplitude) || !ok(w.wavelength) || w.wavelength2.is_some_and(|l| !ok(l)) {
                    return Err(bad("amplitude and wavelengths must be positive".into()));
                }
                let at = match w.at {
                    Some(v) => v,
                    None => {
                        let (lo, hi) = extent(mesh, n);
                        0.5 * (lo + hi)
                    }
                };
                if !at.is_finite() || !w.phase_deg.is_finite() {
                    return Err(bad("the wave offset and phase must be finite".into()));
                }
                let wave = Wave {
                    n,
                    e1,
                    e2,
                    offset: at,
                    amplitude: w.amplitude,
                    wavelength: w.wavelength,
                    wavelength2: w.wavelength2,
                    phase: w.phase_deg.to_radians(),
                };
                let fam = CurvedFamily::waves(wave, vec![at])
                    .ok_or_else(|| bad("the wave offset must be finite".into()))?;
                Ok(vec![ResolvedFamily::Curved(fam)])
            }
        }
    }
}

/// Parses `r=R1,R2,...`, `count=N` or `step=S[@R0]`.
fn parse_radii(kind: &str, text: &str, s: &str, form: &str) -> Result<Radii, CutError> {
    let (k, v) = s
        .split_once('=')
        .ok_or_else(|| spec_err(kind, text, format!("expected {form}")))?;
    match k.trim() {
        "r" | "radius" | "radii" => {
            let rs = v
                .split(',')
                .map(|x| parse_num(kind, text, x, "a radius"))
                .collect::<Result<Vec<_>, _>>()?;
            if rs.iter().any(|r| *r <= 0.0) {
                return Err(spec_err(kind, text, "every radius must be positive"));
            }
            Ok(Radii::Explicit(rs))
        }
        "count" | "n" => {
            let n = parse_count(kind, text, v)?;
            if n < 1 {
                return Err(spec_err(kind, text, "the count must be at least 1"));
            }
            Ok(Radii::Count(n))
        }
        "step" => {
            let (st, off) = match v.split_once('@') {
                Some((a, b)) => (
                    parse_num(kind, text, a, "the step")?,
                    parse_num(kind, text, b, "the radius offset")?,
                ),
                None => (parse_num(kind, text, v, "the step")?, 0.0),
            };
            if st <= 0.0 {
                return Err(spec_err(kind, text, "the step must be positive"));
            }
            Ok(Radii::Spacing {
                step: st,
                offset: off,
            })
        }
        other => Err(spec_err(
            kind,
            text,
            format!("unknown key '{other}'; expected {form}"),
        )),
    }
}

/// Concrete radii for a family whose material lies between `rmin` and `rmax` from the axis /
/// centre (`rmin` only shapes `Count`). Radii within 1e-9 of `rmax` are dropped (a surface
/// through the model's outermost vertices meets no cross-section).
/// Nearest and farthest vertex distances (one pass).
fn radial_extent(mesh: &Mesh, dist: impl Fn(&[f64; 3]) -> f64) -> (f64, f64) {
    mesh.positions
        .iter()
        .map(dist)
        .fold((f64::INFINITY, 0.0), |(lo, hi), r| (lo.min(r), hi.max(r)))
}

fn resolve_radii(r: &Radii, rmin: f64, rmax: f64) -> Result<Vec<f64>, String> {
    match r {
        Radii::Explicit(v) => {
            if v.len() > MAX_PLANES {
                return Err(format!(
                    "{} surfaces exceed the limit {MAX_PLANES}",
                    v.len()
                ));
            }
            if v.iter().any(|r| !(r.is_finite() && *r > 0.0)) {
                return Err("every radius must be positive and finite".into());
            }
            Ok(v.clone())
        }
        Radii::Count(n) => {
            if *n == 0 || *n as usize > MAX_PLANES {
                return Err(format!("the count must be between 1 and {MAX_PLANES}"));
            }
            if !(rmax.is_finite() && rmax > 0.0) {
                return Err("the model has no radial extent around the axis / centre".into());
            }
            let lo = if rmin.is_finite() && rmin < rmax {
                rmin.max(0.0)
            } else {
                0.0
            };
            Ok((1..=*n)
                .map(|i| lo + (rmax - lo) * i as f64 / (*n as f64 + 1.0))
                .collect())
        }
        Radii::Spacing { step, offset } => {
            if !(step.is_finite() && *step > 0.0 && offset.is_finite()) {
                return Err("the step must be positive and the offset finite".into());
            }
            if (rmax / step) > MAX_PLANES as f64 {
                return Err(format!("step {step} gives more than {MAX_PLANES} surfaces"));
            }
            let mut out = Vec::new();
            let mut k = ((0.0 - offset) / step).floor();
            loop {
                let r = offset + k * step;
                if r >= rmax * (1.0 - 1e-9) {
                    break;
                }
                if r > 0.0 {
                    out.push(r);
                }
                k += 1.0;
            }
            Ok(out)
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
                ResolvedFamily::Radial(_)
                | ResolvedFamily::Curved(_)
                | ResolvedFamily::Voronoi(_) => 99,
            })
            .collect();
        assert_eq!(lens, vec![1, 0, 2]);
        assert!(CutSet::parse("spacing", "z:1e-9")
            .unwrap()
            .resolve(&m, 0)
            .is_err());
    }

    #[test]
    fn curved_radii() {
        let m = tessera_mesh::demo::cube(10.0);
        let s = CutSet::parse("shells", "cylinder:z:4").unwrap();
        let ResolvedFamily::Curved(CurvedFamily::Cylinders(c)) = &s.resolve(&m, 0).unwrap()[0]
        else {
            panic!()
        };
        // r_max = 5√2 (the vertical edges), radii r_max·i/5
        let rs: Vec<f64> = c.iter().map(|c| c.radius).collect();
        let rmax = 50f64.sqrt();
        assert_eq!(rs.len(), 4);
        for (i, r) in rs.iter().enumerate() {
            assert!((r - rmax * (i + 1) as f64 / 5.0).abs() < 1e-12);
        }
        let s = CutSet::parse("sphere", "step=2@1").unwrap();
        let ResolvedFamily::Curved(CurvedFamily::Spheres(sp)) = &s.resolve(&m, 0).unwrap()[0]
        else {
            panic!()
        };
        let rs: Vec<f64> = sp.iter().map(|s| s.radius).collect();
        assert_eq!(rs, vec![1.0, 3.0, 5.0, 7.0]);
        assert_eq!(sp[0].center, [0.0, 0.0, 5.0]);
        let s = CutSet::parse("cylinder", "1,2,3:0,1,1:r=4").unwrap();
        assert_eq!(
            s,
            CutSet::Cylinder {
                point: Some([1.0, 2.0, 3.0]),
                axis: unit([0.0, 1.0, 1.0]).unwrap(),
                radii: Radii::Explicit(vec![4.0])
            }
        );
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
