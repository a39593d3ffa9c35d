//! Resolving cutting sets against a mesh: [`CutSet::resolve`] turns a set into concrete
//! families ([`ResolvedFamily`]) using the model's extent (planes inside it, radii over the
//! radial extent, centres and axes defaulting to the bounding-box centre).
//!
//! Guarantees: a set resolving to more than [`MAX_PLANES`] surfaces, a non-positive step or
//! radius, or surfaces all outside the model are errors naming the set (`CutError::BadSet`).
//! Complexity: O(n) in the mesh size (one pass for the extent along a direction).

use super::{CutSet, Offsets, RadialFan, Radii, ResolvedFamily, MAX_PLANES};
use crate::curved::{perpendicular, CurvedFamily, Wave};
use crate::surface::{unit, PlaneFamily};
use crate::CutError;
use tessera_mesh::mesh::cross;
use tessera_mesh::Mesh;

impl CutSet {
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
