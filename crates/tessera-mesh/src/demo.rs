//! Built-in demo models: procedurally generated closed meshes in millimetres at printable
//! sizes, resting on z = 0 and centred on the z axis.
//!
//! Every model is closed, consistently oriented (outward normals), has positive volume, no
//! degenerate or zero-area triangle and no pinched vertex; a `segments` parameter sets the
//! resolution so the same shapes scale to millions of triangles. Spelled `demo:NAME?key=value&…`
//! wherever a mesh path is accepted (the `demo:` prefix is handled by the caller; [`build`]
//! takes `NAME?…`). Generation is O(n) in the number of triangles.

use crate::{Mesh, MeshError};
use std::f64::consts::PI;

/// The demo models with a one-line description each.
pub const NAMES: &[(&str, &str)] = &[
    (
        "vase",
        "hollow vase, 120 mm tall (horizontal cross-sections are rings)",
    ),
    (
        "totem",
        "decorated totem-like column, 150 mm tall, four carved sections",
    ),
    ("torus", "torus, 80 mm across, tube radius 10 mm"),
    ("sphere", "sphere, radius 25 mm"),
    ("cube", "cube, 20 mm (segments = grid cells per edge)"),
];

/// Builds a demo model from `NAME` or `NAME?key=value&key=value`.
///
/// Keys: `segments` (resolution), `triangles` (approximate target count; picks `segments`),
/// `scale` (uniform factor, default 1). Unknown names or keys are errors that list what is
/// allowed.
///
/// ```
/// let m = tessera_mesh::demo::build("sphere?segments=32").unwrap();
/// assert_eq!(m.triangles.len(), 2 * 32 * 15);
/// ```
pub fn build(spec: &str) -> Result<Mesh, MeshError> {
    let (name, query) = match spec.split_once('?') {
        Some((n, q)) => (n, q),
        None => (spec, ""),
    };
    if !NAMES.iter().any(|(n, _)| *n == name) {
        return Err(MeshError::Demo(format!(
            "unknown demo model '{name}'; available: {}",
            NAMES.iter().map(|n| n.0).collect::<Vec<_>>().join(", ")
        )));
    }
    let mut segments: Option<usize> = None;
    let mut target: Option<usize> = None;
    let mut scale = 1.0;
    for kv in query.split('&').filter(|s| !s.is_empty()) {
        let (k, v) = kv
            .split_once('=')
            .ok_or_else(|| MeshError::Demo(format!("demo parameter '{kv}' must be key=value")))?;
        let bad = |what: &str| MeshError::Demo(format!("demo parameter {k}={v}: {what}"));
        match k {
            "segments" => {
                let s: usize = v.parse().map_err(|_| bad("expected a whole number"))?;
                if !(3..=20_000).contains(&s) {
                    return Err(bad("allowed range is 3..=20000"));
                }
                segments = Some(s);
            }
            "triangles" => {
                let t: usize = v.parse().map_err(|_| bad("expected a whole number"))?;
                if !(12..=100_000_000).contains(&t) {
                    return Err(bad("allowed range is 12..=100000000"));
                }
                target = Some(t);
            }
            "scale" => {
                let s: f64 = v.parse().map_err(|_| bad("expected a number"))?;
                if !(s.is_finite() && s > 0.0 && s <= 1e4) {
                    return Err(bad("expected a positive number up to 10000"));
                }
                scale = s;
            }
            _ => {
                return Err(MeshError::Demo(format!(
                    "unknown demo parameter '{k}'; allowed: segments, triangles, scale"
                )))
            }
        }
    }
    let make = |s: usize| -> Mesh {
        match name {
            "vase" => vase(s),
            "totem" => totem(s),
            "torus" => torus(30.0, 10.0, s),
            "sphere" => sphere(25.0, s),
            _ => cube_grid(20.0, s),
        }
    };
    let default_segments = match name {
        "cube" => 1,
        "sphere" => 64,
        _ => 128,
    };
    let s = match (segments, target) {
        (Some(s), _) => s,
        (None, Some(t)) => {
            // Triangle counts grow monotonically (quadratically) with segments.
            let count = |s: usize| triangle_count(name, s);
            let (mut lo, mut hi) = (if name == "cube" { 1 } else { 3 }, 20_000usize);
            while lo < hi {
                let mid = (lo + hi) / 2;
                if count(mid) < t {
                    lo = mid + 1;
                } else {
                    hi = mid;
                }
            }
            lo
        }
        _ => default_segments,
    };
    if name == "cube" && s > 2000 {
        return Err(MeshError::Demo("cube: segments at most 2000".into()));
    }
    let mut m = make(s.max(if name == "cube" { 1 } else { 3 }));
    if scale != 1.0 {
        for p in &mut m.positions {
            for c in p.iter_mut() {
                *c *= scale;
            }
        }
    }
    Ok(m)
}

/// Triangle count of a demo model at a resolution (without building it).
pub fn triangle_count(name: &str, s: usize) -> usize {
    match name {
        "vase" => 2 * s * (vase_rings(s) - 2),
        "totem" => 2 * s * (totem_rings(s) - 1),
        "torus" => 2 * s * (s / 2).max(3),
        "sphere" => 2 * s * ((s / 2).max(2) - 1),
        _ => 12 * s * s,
    }
}

/// A surface of revolution about z. `profile` runs from a point on the axis to a point on the
/// axis (r = 0 at both ends, r > 0 between); `radius(theta, z)` scales the radius of the rings.
fn lathe(profile: &[[f64; 2]], segments: usize, radius: impl Fn(f64, f64) -> f64) -> Mesh {
    let rings = profile.len() - 2;
    let mut positions = Vec::with_capacity(rings * segments + 2);
    positions.push([0.0, 0.0, profile[0][1]]);
    for p in &profile[1..profile.len() - 1] {
        for j in 0..segments {
            let th = 2.0 * PI * j as f64 / segments as f64;
            let r = p[0] * radius(th, p[1]);
            positions.push([r * th.cos(), r * th.sin(), p[1]]);
        }
    }
    positions.push([0.0, 0.0, profile[profile.len() - 1][1]]);
    let top = (positions.len() - 1) as u32;
    let ring = |i: usize, j: usize| (1 + i * segments + j % segments) as u32;
    let mut triangles = Vec::with_capacity(2 * segments * (rings + 1));
    for j in 0..segments {
        triangles.push([0, ring(0, j + 1), ring(0, j)]);
    }
    for i in 0..rings - 1 {
        for j in 0..segments {
            let (a, b, c, d) = (
                ring(i, j),
                ring(i, j + 1),
                ring(i + 1, j + 1),
                ring(i + 1, j),
            );
            triangles.push([a, b, c]);
            triangles.push([a, c, d]);
        }
    }
    for j in 0..segments {
        triangles.push([ring(rings - 1, j), ring(rings - 1, j + 1), top]);
    }
    let mut m = Mesh::new(positions, triangles);
    if m.volume() < 0.0 {
        m.flip();
    }
    m
}

/// A UV sphere of `radius` resting on z = 0: `segments` around, `segments / 2` bands.
pub fn sphere(radius: f64, segments: usize) -> Mesh {
    let segments = segments.max(3);
    let bands = (segments / 2).max(2);
    let profile: Vec<[f64; 2]> = (0..=bands)
        .map(|k| {
            let a = PI * k as f64 / bands as f64;
            let r = if k == 0 || k == bands {
                0.0
            } else {
                radius * a.sin()
            };
            [r, radius - radius * a.cos()]
        })
        .collect();
    lathe(&profile, segments, |_, _| 1.0)
}

fn vase_rings(s: usize) -> usize {
    let nz = (s / 4).max(8);
    // profile points: the two poles, the outer wall (nz) and the inner wall (nz)
    2 * nz + 2
}

/// Outer radius of the vase at height z (mm).
fn vase_radius(z: f64) -> f64 {
    let t = z / 120.0;
    24.0 + 16.0 * (PI * t).sin() - 7.0 * t * t + 6.0 * t.powi(8)
}

/// The hollow vase: 120 mm tall, wall 2.4 mm, bottom 3 mm thick, a gentle spiral relief.
pub fn vase(segments: usize) -> Mesh {
    let segments = segments.max(3);
    let nz = (segments / 4).max(8);
    let (h, wall, bottom) = (120.0, 2.4, 3.0);
    let mut prof = vec![[0.0, 0.0]];
    for k in 0..nz {
        let z = h * k as f64 / (nz - 1) as f64;
        prof.push([vase_radius(z), z]);
    }
    for k in (0..nz).rev() {
        let z = bottom + (h - bottom) * k as f64 / (nz - 1) as f64;
        prof.push([vase_radius(z) - wall, z]);
    }
    prof.push([0.0, bottom]);
    debug_assert_eq!(prof.len(), vase_rings(segments));
    lathe(&prof, segments, |th, z| {
        1.0 + 0.02 * (6.0 * th + z / 12.0).cos() * (PI * z / h).sin()
    })
}

fn totem_rings(s: usize) -> usize {
    (s / 2).max(8) + 1
}

/// Radius profile of the totem: four stacked sections with rims and bulging faces.
fn totem_radius(z: f64) -> f64 {
    let h = 150.0;
    let sec = (z / (h / 4.0)).min(3.999);
    let f = sec.fract();
    let which = sec.floor();
    let body = 16.0 + 4.0 * (PI * f).sin() - 1.5 * which;
    let rim = if (0.08..=0.92).contains(&f) { 0.0 } else { 2.0 };
    body + rim
}

/// The totem: a 150 mm column of four carved sections (flutes, faces, a twisted band).
pub fn totem(segments: usize) -> Mesh {
    let segments = segments.max(3);
    let nz = totem_rings(segments) - 1;
    let h = 150.0;
    let mut prof = vec![[0.0, 0.0]];
    for k in 0..nz {
        let z = h * k as f64 / (nz - 1) as f64;
        prof.push([totem_radius(z), z]);
    }
    prof.push([0.0, h]);
    lathe(&prof, segments, move |th, z| {
        let sec = (z / (h / 4.0)).floor() as i32;
        match sec {
            0 => 1.0 + 0.06 * (8.0 * th).cos(),
            1 => 1.0 + 0.12 * (2.0 * th).cos().max(0.0).powi(3),
            2 => 1.0 + 0.05 * (5.0 * th + z / 6.0).cos(),
            _ => 1.0 + 0.08 * (3.0 * th).cos().abs(),
        }
    })
}

/// A torus about z resting on z = 0: major radius `big`, tube radius `small`;
/// `segments` around the axis and `segments / 2` around the tube.
pub fn torus(big: f64, small: f64, segments: usize) -> Mesh {
    let n = segments.max(3);
    let m = (segments / 2).max(3);
    let mut positions = Vec::with_capacity(n * m);
    for i in 0..n {
        let th = 2.0 * PI * i as f64 / n as f64;
        for j in 0..m {
            let ph = 2.0 * PI * j as f64 / m as f64;
            let r = big + small * ph.cos();
            positions.push([r * th.cos(), r * th.sin(), small + small * ph.sin()]);
        }
    }
    let id = |i: usize, j: usize| ((i % n) * m + (j % m)) as u32;
    let mut triangles = Vec::with_capacity(2 * n * m);
    for i in 0..n {
        for j in 0..m {
            let (a, b, c, d) = (id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1));
            triangles.push([a, b, c]);
            triangles.push([a, c, d]);
        }
    }
    let mut mesh = Mesh::new(positions, triangles);
    if mesh.volume() < 0.0 {
        mesh.flip();
    }
    mesh
}

/// A cube of edge `size` on z = 0, 12 triangles.
pub fn cube(size: f64) -> Mesh {
    cube_grid(size, 1)
}

/// A cube of edge `size` on z = 0 whose faces are `n × n` grids (12 n² triangles).
pub fn cube_grid(size: f64, n: usize) -> Mesh {
    let n = n.max(1);
    let coord = |i: usize| -> f64 { size * (i as f64 / n as f64) - size / 2.0 };
    let zc = |i: usize| -> f64 { size * (i as f64 / n as f64) };
    let mut m = Mesh::default();
    // For each axis and side, a grid of quads; corners computed from the same integer
    // expressions on every face, so shared edges weld exactly.
    for axis in 0..3 {
        for side in 0..2 {
            let base = m.positions.len() as u32;
            for i in 0..=n {
                for j in 0..=n {
                    let mut g = [0usize; 3];
                    g[axis] = side * n;
                    g[(axis + 1) % 3] = i;
                    g[(axis + 2) % 3] = j;
                    m.positions.push([coord(g[0]), coord(g[1]), zc(g[2])]);
                }
            }
            let id = |i: usize, j: usize| base + (i * (n + 1) + j) as u32;
            for i in 0..n {
                for j in 0..n {
                    let (a, b, c, d) = (id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1));
                    if side == 1 {
                        m.triangles.push([a, b, c]);
                        m.triangles.push([a, c, d]);
                    } else {
                        m.triangles.push([a, c, b]);
                        m.triangles.push([a, d, c]);
                    }
                }
            }
        }
    }
    crate::weld::weld(&mut m, None);
    m
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn counts_match_formula() {
        for (name, _) in NAMES {
            for s in [3usize, 8, 17, 64] {
                let m = build(&format!("{name}?segments={s}")).unwrap();
                assert_eq!(m.triangles.len(), triangle_count(name, s), "{name} {s}");
            }
        }
    }

    #[test]
    fn target_triangles_picks_resolution() {
        let m = build("sphere?triangles=100000").unwrap();
        assert!(m.triangles.len() >= 100_000 && m.triangles.len() < 102_000);
    }

    #[test]
    fn sphere_volume_converges() {
        let m = sphere(25.0, 512);
        let exact = 4.0 / 3.0 * PI * 25.0f64.powi(3);
        assert!((m.volume() - exact).abs() / exact < 1e-3);
        assert!(m.volume() < exact);
    }

    #[test]
    fn vase_is_hollow() {
        let m = vase(64);
        // The inside radius at mid height is about 36 mm: the axis point there is not inside.
        let b = m.bbox();
        assert!((b.max[2] - 120.0).abs() < 1e-9 && b.min[2] == 0.0);
        let solid = PI * 40.0 * 40.0 * 120.0;
        assert!(m.volume() < 0.2 * solid);
    }

    #[test]
    fn bad_specs_are_errors() {
        assert!(build("teapot").is_err());
        assert!(build("vase?segments=2").is_err());
        assert!(build("vase?colour=red").is_err());
        assert!(build("vase?segments").is_err());
        assert!(build("vase?scale=-1").is_err());
    }
}
