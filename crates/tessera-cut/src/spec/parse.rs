//! Reading cutting sets: [`CutSet::parse`] turns one command-line / recipe spelling (the
//! table in [`crate::spec`]) into a [`CutSet`], naming the option, the text and what is
//! allowed when it cannot (`CutError::Spec`).
//!
//! Guarantees: never panics on any text; every number is finite, every count a whole
//! number, every direction non-zero. Complexity: linear in the text.

use super::{CutSet, Offsets, Radii, WaveSpec};
use crate::surface::{unit, Plane};
use crate::CutError;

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

/// `STEP` or `STEP@OFFSET` (`offset_what` names the offset in messages): a positive step
/// and the offset (0 when absent).
fn parse_step(kind: &str, text: &str, s: &str, offset_what: &str) -> Result<(f64, f64), CutError> {
    let (step, offset) = match s.split_once('@') {
        Some((a, b)) => (
            parse_num(kind, text, a, "the step")?,
            parse_num(kind, text, b, offset_what)?,
        ),
        None => (parse_num(kind, text, s, "the step")?, 0.0),
    };
    if step <= 0.0 {
        return Err(spec_err(kind, text, "the step must be positive"));
    }
    Ok((step, offset))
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
                let (step, offset) = parse_step(kind, text, rest, "the offset")?;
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
            let (st, off) = parse_step(kind, text, v, "the radius offset")?;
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
