//! Curved cutting surfaces — cylinders, spheres and sine-wave height fields — and their
//! concentric / parallel families, plugged into the engine through [`Surface`] and [`Family`].
//!
//! Each surface gives:
//! - an exact side: [`crate::predicates::quadric`] for cylinders and spheres (the sign of the
//!   stored values' quadratic form, so lattice points on a sphere of integer radius are *on*
//!   it); a wave's side is `n·p − d − h(u, v)` evaluated once per vertex in f64 (`sin` has no
//!   exact evaluation; every topological decision reads the one stored level, so the cut is
//!   still consistent);
//! - the one crossing point of a crossed edge: the root in `[0, 1]` of the side function along
//!   the segment (closed form for quadrics, bisection for waves), computed from the endpoints
//!   in lexicographic order so both triangles of an edge get the bit-identical point;
//! - a 2D *chart* for its caps, with an inverse that lifts Steiner points onto the surface:
//!   cylinder — the conformal log-polar map `(θ, h) ↦ r·e^{h/r}(cos θ, sin θ)`, which turns
//!   loops around the axis into loops around the origin (ring-shaped caps are annuli);
//!   sphere — stereographic projection (conformal) from a pole chosen outside the cap;
//!   wave — its base plane;
//! - a curvature bound and a distance lower bound, for the chord-tolerance refinement
//!   ([`crate::subdivide`] on the model side, [`crate::cap`] on the cap side).
//!
//! Conventions: the negative side is the inside (cylinders, spheres) or below the wave (along
//! its axis). Concentric families order their surfaces by increasing radius, wave families by
//! increasing offset; [`Family::level`] is a binary search over exact side tests.
//!
//! Complexity: O(log k) side tests per vertex for k surfaces; charts and crossings O(1).

use crate::geometry::chord_length;
use crate::predicates::quadric::{cylinder_side, sphere_side};
use crate::predicates::Sign;
use crate::surface::{sorted_distinct, unit, Side, Surface};
use tessera_mesh::vec3::{add, cross, dot, lerp, norm, scale, sub};

/// A unit vector perpendicular to the unit vector `a` (deterministic).
pub(crate) fn perpendicular(a: [f64; 3]) -> [f64; 3] {
    // the axis least aligned with `a`
    let k = (0..3)
        .min_by(|&i, &j| a[i].abs().total_cmp(&a[j].abs()))
        .unwrap_or(0);
    let mut e = [0.0; 3];
    e[k] = 1.0;
    let c = cross(a, e);
    unit(c).unwrap_or([1.0, 0.0, 0.0])
}

/// A triangle mesh as positions and triangles.
pub type TriMesh = (Vec<[f64; 3]>, Vec<[u32; 3]>);

/// The extra interface of curved surfaces (see the module docs).
pub trait Curved: Surface {
    /// The surface as a plain [`Surface`] (what `&dyn Curved → &dyn Surface` upcasting gives
    /// on newer compilers; spelled out for the crate's minimum Rust version).
    fn as_surface(&self) -> &dyn Surface;
    /// Upper bound of the surface's normal curvature (1/mm).
    fn curvature(&self) -> f64;
    /// A signed lower bound of the distance from `p` to the surface (negative inside).
    fn distance(&self, p: [f64; 3]) -> f64;
    /// The signed distance from a point next to the surface, accurate to first order (what
    /// the chord tolerance bounds). Exact for cylinders and spheres.
    fn deviation(&self, p: [f64; 3]) -> f64 {
        self.distance(p)
    }
    /// A chart for a cap whose boundary passes through `pts`. `pole` (spheres only) asks for
    /// the projection pole at that point, known to lie outside the cap.
    fn cap_chart(&self, pts: &[[f64; 3]], pole: Option<[f64; 3]>) -> Chart;
    /// A near-uniform lattice of points on the surface, `spacing` apart, covering at least
    /// the part of the surface the loop points `pts` can bound (the cap's Steiner seeds);
    /// `None` when the surface has no cheap lattice (waves refine from scratch).
    fn lattice(&self, _pts: &[[f64; 3]], _spacing: f64) -> Option<Vec<[f64; 3]>> {
        None
    }
    /// True for closed surfaces (spheres): a cap may then be the whole surface, without loops.
    fn is_closed(&self) -> bool {
        false
    }
    /// The whole closed surface tessellated within `tol`, triangles facing the positive side.
    fn whole(&self, _tol: f64) -> Option<TriMesh> {
        None
    }
}

/// A 2D parameterisation of (part of) a curved surface.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Chart {
    /// Log-polar map of a cylinder: `w = r·e^{(h − h0)/r}·(cos θ, sin θ)`.
    LogPolar {
        /// A point on the axis.
        a: [f64; 3],
        /// Unit axis and the frame `e1`, `e2` (`e1 × e2 = axis`).
        axis: [f64; 3],
        /// Angle-0 direction.
        e1: [f64; 3],
        /// Angle-90° direction.
        e2: [f64; 3],
        /// Radius.
        r: f64,
        /// Reference height (keeps the exponent small).
        h0: f64,
    },
    /// Stereographic projection of a sphere from the pole `c + r·q`.
    Stereo {
        /// Centre.
        c: [f64; 3],
        /// Radius.
        r: f64,
        /// Unit pole direction and the frame `e1`, `e2`.
        q: [f64; 3],
        /// First chart axis.
        e1: [f64; 3],
        /// Second chart axis.
        e2: [f64; 3],
    },
    /// A height field over a plane: chart `(p·e1, p·e2)`.
    Graph {
        /// The wave surface.
        wave: Wave,
    },
}

impl Chart {
    /// Chart coordinates of a point on (or next to) the surface.
    pub fn fwd(&self, p: [f64; 3]) -> [f64; 2] {
        match *self {
            Chart::LogPolar {
                a,
                axis,
                e1,
                e2,
                r,
                h0,
            } => {
                let d = sub(p, a);
                let h = dot(d, axis) - h0;
                let (x, y) = (dot(d, e1), dot(d, e2));
                let l = x.hypot(y);
                let rho = r * (h / r).exp();
                if l > 0.0 {
                    [rho * x / l, rho * y / l]
                } else {
                    [rho, 0.0]
                }
            }
            Chart::Stereo { c, r, q, e1, e2 } => {
                let x = scale(sub(p, c), 1.0 / r);
                let s = dot(x, q);
                let den = (1.0 - s).max(1e-300);
                [2.0 * r * dot(x, e1) / den, 2.0 * r * dot(x, e2) / den]
            }
            Chart::Graph { wave } => [dot(p, wave.e1), dot(p, wave.e2)],
        }
    }

    /// The surface point with chart coordinates `w`.
    pub fn inv(&self, w: [f64; 2]) -> [f64; 3] {
        match *self {
            Chart::LogPolar {
                a,
                axis,
                e1,
                e2,
                r,
                h0,
            } => {
                let l = w[0].hypot(w[1]);
                let h = h0 + r * (l / r).ln();
                let (c, s) = if l > 0.0 {
                    (w[0] / l, w[1] / l)
                } else {
                    (1.0, 0.0)
                };
                add(
                    add(a, scale(axis, h)),
                    add(scale(e1, r * c), scale(e2, r * s)),
                )
            }
            Chart::Stereo { c, r, q, e1, e2 } => {
                let u = [w[0] / (2.0 * r), w[1] / (2.0 * r)];
                let rr = u[0] * u[0] + u[1] * u[1];
                let x = scale(
                    add(
                        add(scale(e1, 2.0 * u[0]), scale(e2, 2.0 * u[1])),
                        scale(q, rr - 1.0),
                    ),
                    1.0 / (rr + 1.0),
                );
                add(c, scale(x, r))
            }
            Chart::Graph { wave } => wave.point(w[0], w[1], wave.offset),
        }
    }

    /// True when a counter-clockwise chart triangle faces the surface's positive side.
    /// (Measured, not assumed: the chart's Jacobian at a sample point against the normal.)
    pub fn ccw_is_positive(&self, surface: &dyn Surface, at: [f64; 3]) -> bool {
        let w = self.fwd(at);
        let h = 1e-3 * (w[0].abs() + w[1].abs()).max(1e-3);
        let p0 = self.inv(w);
        let pu = self.inv([w[0] + h, w[1]]);
        let pv = self.inv([w[0], w[1] + h]);
        let n = cross(sub(pu, p0), sub(pv, p0));
        dot(n, surface.normal_at(p0)) > 0.0
    }
}

/// Finds `t ∈ [0, 1]` with `f(t) = 0` for `f(0)`, `f(1)` of opposite signs (bisection, 60
/// steps: deterministic, to the last bit of t).
fn bisect(f: impl Fn(f64) -> f64) -> f64 {
    let (mut lo, mut hi) = (0.0f64, 1.0f64);
    let flo = f(0.0);
    for _ in 0..60 {
        let mid = 0.5 * (lo + hi);
        let fm = f(mid);
        if fm == 0.0 {
            return mid;
        }
        if (fm < 0.0) == (flo < 0.0) {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

/// The root in [0, 1] of `A t² + B t + C` (C and A + B + C of opposite signs), else bisection.
fn quadratic_root(qa: f64, qb: f64, qc: f64) -> f64 {
    let f = |t: f64| (qa * t + qb) * t + qc;
    let disc = qb * qb - 4.0 * qa * qc;
    if qa != 0.0 && disc >= 0.0 {
        let q = -0.5 * (qb + qb.signum() * disc.sqrt());
        let mut best: Option<f64> = None;
        for t in [q / qa, if q != 0.0 { qc / q } else { f64::NAN }] {
            if t.is_finite() && (-1e-9..=1.0 + 1e-9).contains(&t) {
                let t = t.clamp(0.0, 1.0);
                if best.map_or(true, |b| f(t).abs() < f(b).abs()) {
                    best = Some(t);
                }
            }
        }
        if let Some(t) = best {
            return t;
        }
    } else if qa == 0.0 && qb != 0.0 {
        return (-qc / qb).clamp(0.0, 1.0);
    }
    bisect(f)
}

/// The point of `a → b` at distance `r` from the centre / axis, where `d0` is `a`'s offset
/// from it and `e` the segment's direction (both with the axis component removed for a
/// cylinder): the root of `|d0 + t·e|² = r²` in `[0, 1]`.
fn radius_crossing(a: [f64; 3], b: [f64; 3], d0: [f64; 3], e: [f64; 3], r: f64) -> [f64; 3] {
    let t = quadratic_root(dot(e, e), 2.0 * dot(d0, e), dot(d0, d0) - r * r);
    lerp(a, b, t)
}

/// A circular cylinder around the line through `point` along `axis`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Cylinder {
    /// A point on the axis.
    pub point: [f64; 3],
    /// Axis direction as given (the exact side test uses it unnormalised).
    pub dir: [f64; 3],
    /// Unit axis.
    pub axis: [f64; 3],
    /// Angle-0 direction of the chart.
    pub e1: [f64; 3],
    /// `axis × e1`.
    pub e2: [f64; 3],
    /// Radius (mm, > 0).
    pub radius: f64,
}

impl Cylinder {
    /// A cylinder; `None` for a zero or non-finite direction, or a radius that is not finite
    /// and positive.
    pub fn new(point: [f64; 3], dir: [f64; 3], radius: f64) -> Option<Cylinder> {
        let axis = unit(dir)?;
        if !(radius.is_finite() && radius > 0.0) || point.iter().any(|c| !c.is_finite()) {
            return None;
        }
        // Axis directions are stored exactly as unit axes (fast, exact side tests).
        let dir = if axis.iter().filter(|c| **c != 0.0).count() == 1 {
            axis
        } else {
            dir
        };
        let e1 = perpendicular(axis);
        let e2 = cross(axis, e1);
        Some(Cylinder {
            point,
            dir,
            axis,
            e1,
            e2,
            radius,
        })
    }

    /// Distance from the axis (f64).
    pub fn axis_distance(&self, p: [f64; 3]) -> f64 {
        let d = sub(p, self.point);
        let h = dot(d, self.axis);
        norm(sub(d, scale(self.axis, h)))
    }
}

impl Surface for Cylinder {
    fn side(&self, p: [f64; 3]) -> Sign {
        cylinder_side(p, self.point, self.dir, self.radius)
    }

    fn intersect(&self, a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
        let perp = |v: [f64; 3]| sub(v, scale(self.axis, dot(v, self.axis)));
        radius_crossing(a, b, perp(sub(a, self.point)), perp(sub(b, a)), self.radius)
    }

    fn chart(&self, p: [f64; 3]) -> [f64; 2] {
        self.cap_chart(&[], None).fwd(p)
    }

    fn chart_ccw_is_positive(&self) -> bool {
        let c = self.cap_chart(&[], None);
        let at = add(self.point, scale(self.e1, self.radius));
        c.ccw_is_positive(self, at)
    }

    fn normal_at(&self, p: [f64; 3]) -> [f64; 3] {
        let d = sub(p, self.point);
        let r = sub(d, scale(self.axis, dot(d, self.axis)));
        unit(r).unwrap_or(self.e1)
    }

    fn coplanar_side(&self, _tri: [[f64; 3]; 3]) -> Side {
        // Three corners on the cylinder: the triangle lies inside the (convex) solid cylinder.
        Side::Negative
    }
}

impl Curved for Cylinder {
    fn as_surface(&self) -> &dyn Surface {
        self
    }

    fn curvature(&self) -> f64 {
        1.0 / self.radius
    }
    fn lattice(&self, pts: &[[f64; 3]], spacing: f64) -> Option<Vec<[f64; 3]>> {
        // a hexagonal lattice in (arc length, height) between the loops' lowest and highest
        // points, all the way round (the cap may wrap the axis)
        let r = self.radius;
        let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
        for p in pts {
            let h = dot(sub(*p, self.point), self.axis);
            lo = lo.min(h);
            hi = hi.max(h);
        }
        if !(spacing > 0.0 && hi > lo) {
            return None;
        }
        let n_theta = ((std::f64::consts::TAU * r / spacing).ceil() as usize).max(6);
        let dh = spacing * 3f64.sqrt() / 2.0;
        let rows = ((hi - lo) / dh).floor() as usize;
        if n_theta.saturating_mul(rows) > 20_000_000 {
            return None;
        }
        let dt = std::f64::consts::TAU / n_theta as f64;
        let mut out = Vec::with_capacity(n_theta * rows);
        // A small deterministic jitter (±4 % of the spacing) keeps the lattice out of the
        // exactly co-circular configurations that send every in-circle test to its slow exact
        // path.
        let jitter = |i: usize, j: usize, k: u64| -> f64 {
            let mut z = (i as u64) ^ ((j as u64) << 32) ^ k.wrapping_mul(0x9E37_79B9_7F4A_7C15);
            z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
            z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
            ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        };
        let hstep = (hi - lo) / rows as f64;
        for j in 0..rows {
            let off = if j % 2 == 1 { 0.5 * dt } else { 0.0 };
            for i in 0..n_theta {
                let t = off + i as f64 * dt + 0.08 * dt * jitter(i, j, 1);
                let h = lo + (j as f64 + 0.5 + 0.08 * jitter(i, j, 2)) * hstep;
                let (sn, cs) = t.sin_cos();
                out.push(add(
                    add(self.point, scale(self.axis, h)),
                    add(scale(self.e1, r * cs), scale(self.e2, r * sn)),
                ));
            }
        }
        Some(out)
    }
    fn distance(&self, p: [f64; 3]) -> f64 {
        self.axis_distance(p) - self.radius
    }
    fn cap_chart(&self, pts: &[[f64; 3]], _pole: Option<[f64; 3]>) -> Chart {
        let h0 = if pts.is_empty() {
            0.0
        } else {
            let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
            for p in pts {
                let h = dot(sub(*p, self.point), self.axis);
                lo = lo.min(h);
                hi = hi.max(h);
            }
            0.5 * (lo + hi)
        };
        Chart::LogPolar {
            a: self.point,
            axis: self.axis,
            e1: self.e1,
            e2: self.e2,
            r: self.radius,
            h0,
        }
    }
}

/// A sphere.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sphere {
    /// Centre.
    pub center: [f64; 3],
    /// Radius (mm, > 0).
    pub radius: f64,
}

/// A fixed generic pole direction (used for the vertex-identity chart).
const GENERIC: [f64; 3] = [0.577_215_664_901_532_9, 0.618_033_988_749_895, 0.534_819_4];

impl Sphere {
    /// A sphere; `None` unless the radius is finite and positive and the centre finite.
    pub fn new(center: [f64; 3], radius: f64) -> Option<Sphere> {
        (radius.is_finite() && radius > 0.0 && center.iter().all(|c| c.is_finite()))
            .then_some(Sphere { center, radius })
    }

    fn chart_with_pole(&self, q: [f64; 3]) -> Chart {
        let q = unit(q).unwrap_or([0.0, 0.0, 1.0]);
        let e1 = perpendicular(q);
        let e2 = cross(q, e1);
        Chart::Stereo {
            c: self.center,
            r: self.radius,
            q,
            e1,
            e2,
        }
    }
}

impl Surface for Sphere {
    fn side(&self, p: [f64; 3]) -> Sign {
        sphere_side(p, self.center, self.radius)
    }

    fn intersect(&self, a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
        radius_crossing(a, b, sub(a, self.center), sub(b, a), self.radius)
    }

    fn chart(&self, p: [f64; 3]) -> [f64; 2] {
        self.chart_with_pole(GENERIC).fwd(p)
    }

    fn chart_ccw_is_positive(&self) -> bool {
        let c = self.chart_with_pole(GENERIC);
        let at = sub(
            self.center,
            scale(unit(GENERIC).unwrap_or(GENERIC), self.radius),
        );
        c.ccw_is_positive(self, at)
    }

    fn normal_at(&self, p: [f64; 3]) -> [f64; 3] {
        unit(sub(p, self.center)).unwrap_or([0.0, 0.0, 1.0])
    }

    fn coplanar_side(&self, _tri: [[f64; 3]; 3]) -> Side {
        // Three corners on the sphere: the triangle lies inside the ball.
        Side::Negative
    }
}

impl Curved for Sphere {
    fn as_surface(&self) -> &dyn Surface {
        self
    }

    fn curvature(&self) -> f64 {
        1.0 / self.radius
    }
    fn distance(&self, p: [f64; 3]) -> f64 {
        norm(sub(p, self.center)) - self.radius
    }
    fn cap_chart(&self, pts: &[[f64; 3]], pole: Option<[f64; 3]>) -> Chart {
        if let Some(p) = pole {
            return self.chart_with_pole(sub(p, self.center));
        }
        // The candidate direction farthest (in angle) from every loop point: the antipode of
        // the loops' mean direction, or one of 14 fixed directions when that is ambiguous.
        let dirs: Vec<[f64; 3]> = pts
            .iter()
            .filter_map(|p| unit(sub(*p, self.center)))
            .collect();
        let mut cands: Vec<[f64; 3]> = Vec::with_capacity(15);
        let mean = dirs.iter().fold([0.0; 3], |m, d| add(m, *d));
        if let Some(m) = unit(mean) {
            cands.push(scale(m, -1.0));
        }
        for k in 0..3 {
            for s in [1.0, -1.0] {
                let mut e = [0.0; 3];
                e[k] = s;
                cands.push(e);
            }
        }
        for s in 0..8 {
            let v = [
                if s & 1 == 0 { 1.0 } else { -1.0 },
                if s & 2 == 0 { 1.0 } else { -1.0 },
                if s & 4 == 0 { 1.0 } else { -1.0 },
            ];
            cands.push(scale(v, 1.0 / 3f64.sqrt()));
        }
        let mut best = (f64::NEG_INFINITY, GENERIC);
        for c in cands {
            // smallest angular distance to a loop point (1 − cos)
            let m = dirs
                .iter()
                .map(|d| 1.0 - dot(*d, c))
                .fold(f64::INFINITY, f64::min);
            if m > best.0 + 1e-9 {
                best = (m, c);
            }
        }
        self.chart_with_pole(best.1)
    }
    fn is_closed(&self) -> bool {
        true
    }
    fn lattice(&self, _pts: &[[f64; 3]], spacing: f64) -> Option<Vec<[f64; 3]>> {
        // a Fibonacci (golden-angle spiral) lattice over the whole sphere
        let r = self.radius;
        let n = (4.0 * std::f64::consts::PI * r * r / (0.866 * spacing * spacing)).ceil();
        if !(n.is_finite() && n <= 20_000_000.0) {
            return None;
        }
        let n = (n as usize).max(12);
        let golden = std::f64::consts::PI * (3.0 - 5f64.sqrt());
        Some(
            (0..n)
                .map(|i| {
                    let z = 1.0 - (2 * i + 1) as f64 / n as f64;
                    let rho = (1.0 - z * z).max(0.0).sqrt();
                    let (sn, cs) = (i as f64 * golden).sin_cos();
                    add(self.center, scale([rho * cs, rho * sn, z], r))
                })
                .collect(),
        )
    }
    fn whole(&self, tol: f64) -> Option<TriMesh> {
        Some(icosphere(self.center, self.radius, tol))
    }
}

/// A sphere tessellated by subdividing an icosahedron until every triangle's deviation from
/// the sphere (`r − √(r² − ρ²)` for circumradius ρ) is at most `tol` (at most 7 levels,
/// 327 680 triangles); outward-facing.
pub fn icosphere(c: [f64; 3], r: f64, tol: f64) -> TriMesh {
    let t = (1.0 + 5f64.sqrt()) / 2.0;
    let mut v: Vec<[f64; 3]> = vec![
        [-1.0, t, 0.0],
        [1.0, t, 0.0],
        [-1.0, -t, 0.0],
        [1.0, -t, 0.0],
        [0.0, -1.0, t],
        [0.0, 1.0, t],
        [0.0, -1.0, -t],
        [0.0, 1.0, -t],
        [t, 0.0, -1.0],
        [t, 0.0, 1.0],
        [-t, 0.0, -1.0],
        [-t, 0.0, 1.0],
    ];
    for p in &mut v {
        *p = unit(*p).unwrap_or(*p);
    }
    let mut f: Vec<[u32; 3]> = vec![
        [0, 11, 5],
        [0, 5, 1],
        [0, 1, 7],
        [0, 7, 10],
        [0, 10, 11],
        [1, 5, 9],
        [5, 11, 4],
        [11, 10, 2],
        [10, 7, 6],
        [7, 1, 8],
        [3, 9, 4],
        [3, 4, 2],
        [3, 2, 6],
        [3, 6, 8],
        [3, 8, 9],
        [4, 9, 5],
        [2, 4, 11],
        [6, 2, 10],
        [8, 6, 7],
        [9, 8, 1],
    ];
    let deviation = |v: &[[f64; 3]], f: &[[u32; 3]]| -> f64 {
        // largest circumradius of a face (unit sphere), scaled
        f.iter()
            .map(|t| {
                let (a, b, d) = (v[t[0] as usize], v[t[1] as usize], v[t[2] as usize]);
                let m = scale(add(add(a, b), d), 1.0 / 3.0);
                r * (1.0 - norm(m))
            })
            .fold(0.0, f64::max)
    };
    let mut level = 0;
    while deviation(&v, &f) > tol && level < 7 {
        level += 1;
        let mut mid: rustc_hash::FxHashMap<(u32, u32), u32> = rustc_hash::FxHashMap::default();
        let mut nf = Vec::with_capacity(f.len() * 4);
        for t in &f {
            let mut m = [0u32; 3];
            for k in 0..3 {
                let (a, b) = (t[k], t[(k + 1) % 3]);
                let key = (a.min(b), a.max(b));
                m[k] = *mid.entry(key).or_insert_with(|| {
                    let p = scale(add(v[a as usize], v[b as usize]), 0.5);
                    v.push(unit(p).unwrap_or(p));
                    (v.len() - 1) as u32
                });
            }
            nf.push([t[0], m[0], m[2]]);
            nf.push([t[1], m[1], m[0]]);
            nf.push([t[2], m[2], m[1]]);
            nf.push([m[0], m[1], m[2]]);
        }
        f = nf;
    }
    let pos = v.into_iter().map(|p| add(c, scale(p, r))).collect();
    (pos, f)
}

/// A sine-wave height field over a plane: `n·p = offset + h(u, v)` with `u = p·e1`,
/// `v = p·e2` and `h = A·sin(2πu/λ + φ)`, times `sin(2πv/λ₂)` when a second wavelength is
/// given (an egg-crate of bumps, like puzzle knobs).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Wave {
    /// Unit normal of the base plane (the wave's "up").
    pub n: [f64; 3],
    /// Unit direction the wave runs along.
    pub e1: [f64; 3],
    /// `n × e1`.
    pub e2: [f64; 3],
    /// Base offset along `n`.
    pub offset: f64,
    /// Amplitude (mm).
    pub amplitude: f64,
    /// Wavelength along `e1` (mm).
    pub wavelength: f64,
    /// Wavelength along `e2` (mm) for a two-direction egg-crate.
    pub wavelength2: Option<f64>,
    /// Phase (radians).
    pub phase: f64,
}

impl Wave {
    /// `h(u, v)`.
    #[inline]
    pub fn height(&self, u: f64, v: f64) -> f64 {
        let tau = std::f64::consts::TAU;
        let mut h = self.amplitude * (tau * u / self.wavelength + self.phase).sin();
        if let Some(l2) = self.wavelength2 {
            h *= (tau * v / l2).sin();
        }
        h
    }
    /// `n·p − h(u, v)`: the offset of the parallel wave through `p`.
    #[inline]
    pub fn level_value(&self, p: [f64; 3]) -> f64 {
        dot(self.n, p) - self.height(dot(p, self.e1), dot(p, self.e2))
    }
    /// The point with chart `(u, v)` on the wave of the given offset.
    pub fn point(&self, u: f64, v: f64, offset: f64) -> [f64; 3] {
        add(
            add(scale(self.e1, u), scale(self.e2, v)),
            scale(self.n, offset + self.height(u, v)),
        )
    }
    /// Largest slope `|∇h|`.
    pub fn max_slope(&self) -> f64 {
        let tau = std::f64::consts::TAU;
        let k1 = tau / self.wavelength;
        match self.wavelength2 {
            Some(l2) => self.amplitude * k1.hypot(tau / l2),
            None => self.amplitude * k1,
        }
    }
}

impl Surface for Wave {
    fn side(&self, p: [f64; 3]) -> Sign {
        Sign::of(self.level_value(p) - self.offset)
    }

    fn intersect(&self, a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
        let t = bisect(|t| self.level_value(lerp(a, b, t)) - self.offset);
        lerp(a, b, t)
    }

    fn chart(&self, p: [f64; 3]) -> [f64; 2] {
        [dot(p, self.e1), dot(p, self.e2)]
    }

    fn chart_ccw_is_positive(&self) -> bool {
        // e1 × e2 = n, and the positive side is along n.
        true
    }

    fn normal_at(&self, p: [f64; 3]) -> [f64; 3] {
        let (u, v) = (dot(p, self.e1), dot(p, self.e2));
        let e = 1e-6 * self.wavelength;
        let hu = (self.height(u + e, v) - self.height(u - e, v)) / (2.0 * e);
        let hv = (self.height(u, v + e) - self.height(u, v - e)) / (2.0 * e);
        let n = sub(self.n, add(scale(self.e1, hu), scale(self.e2, hv)));
        unit(n).unwrap_or(self.n)
    }

    fn coplanar_side(&self, tri: [[f64; 3]; 3]) -> Side {
        // Not convex: the centroid decides; exactly on the wave, the normal does.
        let c = scale(add(add(tri[0], tri[1]), tri[2]), 1.0 / 3.0);
        match self.side(c) {
            Sign::Negative => Side::Negative,
            Sign::Positive => Side::Positive,
            Sign::Zero => {
                let nrm = cross(sub(tri[1], tri[0]), sub(tri[2], tri[0]));
                if dot(nrm, self.n) >= 0.0 {
                    Side::Negative
                } else {
                    Side::Positive
                }
            }
        }
    }
}

impl Curved for Wave {
    fn as_surface(&self) -> &dyn Surface {
        self
    }

    fn curvature(&self) -> f64 {
        let tau = std::f64::consts::TAU;
        let k1 = tau / self.wavelength;
        let kk = match self.wavelength2 {
            Some(l2) => k1 * k1 + (tau / l2) * (tau / l2),
            None => k1 * k1,
        };
        self.amplitude * kk
    }
    fn distance(&self, p: [f64; 3]) -> f64 {
        (self.level_value(p) - self.offset) / (1.0 + self.max_slope() * self.max_slope()).sqrt()
    }
    fn deviation(&self, p: [f64; 3]) -> f64 {
        // the vertical offset times the cosine of the local slope
        let (u, v) = (dot(p, self.e1), dot(p, self.e2));
        let e = 1e-6 * self.wavelength;
        let hu = (self.height(u + e, v) - self.height(u - e, v)) / (2.0 * e);
        let hv = (self.height(u, v + e) - self.height(u, v - e)) / (2.0 * e);
        (self.level_value(p) - self.offset) / (1.0 + hu * hu + hv * hv).sqrt()
    }
    fn cap_chart(&self, _pts: &[[f64; 3]], _pole: Option<[f64; 3]>) -> Chart {
        Chart::Graph { wave: *self }
    }
}

/// Concentric cylinders (radii increasing), concentric spheres, or parallel waves (offsets
/// increasing): one family, cut in one pass.
#[derive(Clone, Debug, PartialEq)]
pub enum CurvedFamily {
    /// Cylinders sharing an axis.
    Cylinders(Vec<Cylinder>),
    /// Spheres sharing a centre.
    Spheres(Vec<Sphere>),
    /// Waves that differ only in offset.
    Waves(Vec<Wave>),
}

impl CurvedFamily {
    /// Concentric cylinders; radii are sorted and exact duplicates dropped. `None` for a bad
    /// axis or radius.
    pub fn cylinders(point: [f64; 3], dir: [f64; 3], radii: Vec<f64>) -> Option<Self> {
        let c: Option<Vec<Cylinder>> = sorted_distinct(radii)?
            .into_iter()
            .map(|r| Cylinder::new(point, dir, r))
            .collect();
        c.map(CurvedFamily::Cylinders)
    }
    /// Concentric spheres (sorted, deduplicated).
    pub fn spheres(center: [f64; 3], radii: Vec<f64>) -> Option<Self> {
        let s: Option<Vec<Sphere>> = sorted_distinct(radii)?
            .into_iter()
            .map(|r| Sphere::new(center, r))
            .collect();
        s.map(CurvedFamily::Spheres)
    }
    /// Parallel waves at the given offsets (sorted, deduplicated).
    pub fn waves(wave: Wave, offsets: Vec<f64>) -> Option<Self> {
        Some(CurvedFamily::Waves(
            sorted_distinct(offsets)?
                .into_iter()
                .map(|offset| Wave { offset, ..wave })
                .collect(),
        ))
    }

    /// Surface `j` as its curved interface.
    pub fn curved(&self, j: usize) -> &dyn Curved {
        match self {
            CurvedFamily::Cylinders(c) => &c[j],
            CurvedFamily::Spheres(s) => &s[j],
            CurvedFamily::Waves(w) => &w[j],
        }
    }

    /// Largest curvature of the family's surfaces.
    pub fn max_curvature(&self) -> f64 {
        (0..self.len())
            .map(|j| self.curved(j).curvature())
            .fold(0.0, f64::max)
    }

    /// The longest model edge allowed near the family's surfaces for a chord tolerance:
    /// `√(8·tol/κ)`, and for waves at most an eighth of the shortest wavelength (so an edge
    /// crosses a wave at most once where it matters).
    pub fn max_edge(&self, tol: f64) -> f64 {
        let l = chord_length(tol, self.max_curvature());
        match self {
            CurvedFamily::Waves(w) => w.iter().fold(l, |l, w| {
                l.min(w.wavelength / 8.0)
                    .min(w.wavelength2.map_or(f64::INFINITY, |x| x / 8.0))
            }),
            _ => l,
        }
    }

    /// Smallest |distance| lower bound from `p` to a surface of the family, in f64 only (no
    /// exact side test): the axis / centre distance or the wave value once, then a binary
    /// search over the sorted radii / offsets. O(log k).
    pub fn nearest_distance(&self, p: [f64; 3]) -> f64 {
        fn around<T>(x: f64, v: &[T], key: impl Fn(&T) -> f64) -> f64 {
            let j = v.partition_point(|r| key(r) < x);
            let mut d = f64::INFINITY;
            if j < v.len() {
                d = d.min((key(&v[j]) - x).abs());
            }
            if j > 0 {
                d = d.min((x - key(&v[j - 1])).abs());
            }
            d
        }
        match self {
            CurvedFamily::Cylinders(c) => match c.first() {
                Some(f) => around(f.axis_distance(p), c, |c| c.radius),
                None => f64::INFINITY,
            },
            CurvedFamily::Spheres(s) => match s.first() {
                Some(f) => around(norm(sub(p, f.center)), s, |s| s.radius),
                None => f64::INFINITY,
            },
            CurvedFamily::Waves(w) => match w.first() {
                Some(f) => {
                    around(f.level_value(p), w, |w| w.offset)
                        / (1.0 + f.max_slope() * f.max_slope()).sqrt()
                }
                None => f64::INFINITY,
            },
        }
    }
}

/// The [`Family`](crate::family::Family) interface of a curved family (its implementation
/// delegates here).
impl CurvedFamily {
    /// Number of surfaces; there are `len() + 1` cells.
    pub fn len(&self) -> usize {
        match self {
            CurvedFamily::Cylinders(c) => c.len(),
            CurvedFamily::Spheres(s) => s.len(),
            CurvedFamily::Waves(w) => w.len(),
        }
    }

    /// True when the family has no surface.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Level of a point: `2j` inside cell `j`, `2j + 1` exactly on surface `j`.
    pub fn level(&self, p: [f64; 3]) -> u32 {
        let (j, on) = match self {
            CurvedFamily::Waves(w) => {
                let Some(first) = w.first() else { return 0 };
                let s = first.level_value(p);
                let j = w.partition_point(|x| x.offset < s);
                (j, j < w.len() && w[j].offset == s)
            }
            _ => {
                // side(p, surface_j) is non-increasing in j (exact predicates)
                let n = self.len();
                let (mut lo, mut hi) = (0usize, n);
                while lo < hi {
                    let mid = (lo + hi) / 2;
                    if self.surface(mid).side(p) == Sign::Positive {
                        lo = mid + 1;
                    } else {
                        hi = mid;
                    }
                }
                (lo, lo < n && self.surface(lo).side(p) == Sign::Zero)
            }
        };
        if on {
            2 * j as u32 + 1
        } else {
            2 * j as u32
        }
    }

    /// Surface `j`.
    pub fn surface(&self, j: usize) -> &dyn Surface {
        match self {
            CurvedFamily::Cylinders(c) => &c[j],
            CurvedFamily::Spheres(s) => &s[j],
            CurvedFamily::Waves(w) => &w[j],
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cylinder_chart_round_trip_and_orientation() {
        let c = Cylinder::new([1.0, 2.0, 3.0], [0.0, 0.0, 1.0], 5.0).unwrap();
        let ch = c.cap_chart(&[[6.0, 2.0, 0.0], [6.0, 2.0, 10.0]], None);
        for p in [[6.0, 2.0, 4.0], [1.0, 7.0, -3.0], [-4.0, 2.0, 12.0]] {
            let q = ch.inv(ch.fwd(p));
            assert!(norm(sub(p, q)) < 1e-9, "{p:?} {q:?}");
        }
        // a ring around the axis maps to a loop around the origin
        let w: Vec<[f64; 2]> = (0..8)
            .map(|i| {
                let a = i as f64 * std::f64::consts::TAU / 8.0;
                ch.fwd([1.0 + 5.0 * a.cos(), 2.0 + 5.0 * a.sin(), 5.0])
            })
            .collect();
        let area: f64 = (0..8)
            .map(|i| {
                let (p, q) = (w[i], w[(i + 1) % 8]);
                p[0] * q[1] - p[1] * q[0]
            })
            .sum();
        assert!(area.abs() > 1.0);
        assert_eq!(c.side([6.0, 2.0, 0.0]), Sign::Zero);
        let x = c.intersect([1.0, 2.0, 0.0], [11.0, 2.0, 0.0]);
        assert!((x[0] - 6.0).abs() < 1e-12);
    }

    #[test]
    fn sphere_chart_round_trip() {
        let s = Sphere::new([0.0, 0.0, 0.0], 10.0).unwrap();
        let pts = [[10.0, 0.0, 0.0], [0.0, 10.0, 0.0], [0.0, 0.0, 10.0]];
        let ch = s.cap_chart(&pts, None);
        for p in pts {
            let q = ch.inv(ch.fwd(p));
            assert!(norm(sub(p, q)) < 1e-9);
        }
        // the pole is far from the loop points
        if let Chart::Stereo { q, .. } = ch {
            assert!(dot(q, [1.0, 1.0, 1.0]) < 0.0);
        }
        assert_eq!(s.side([6.0, 8.0, 0.0]), Sign::Zero);
        let (v, f) = icosphere([0.0; 3], 10.0, 0.05);
        for t in &f {
            let c = scale(
                add(add(v[t[0] as usize], v[t[1] as usize]), v[t[2] as usize]),
                1.0 / 3.0,
            );
            assert!(10.0 - norm(c) <= 0.05);
        }
        assert!(f.len() >= 320);
        let m = tessera_mesh::Mesh::new(v, f);
        assert!(m.volume() > 0.0);
        assert!(tessera_mesh::topology::check_closed(&m).is_ok());
    }

    #[test]
    fn families_level() {
        let f = CurvedFamily::spheres([0.0; 3], vec![10.0, 5.0]).unwrap();
        assert_eq!(f.level([0.0, 0.0, 1.0]), 0);
        assert_eq!(f.level([0.0, 3.0, 4.0]), 1);
        assert_eq!(f.level([0.0, 0.0, 7.0]), 2);
        assert_eq!(f.level([0.0, 6.0, 8.0]), 3);
        assert_eq!(f.level([0.0, 0.0, 11.0]), 4);
        let w = Wave {
            n: [0.0, 0.0, 1.0],
            e1: [1.0, 0.0, 0.0],
            e2: [0.0, 1.0, 0.0],
            offset: 0.0,
            amplitude: 2.0,
            wavelength: 8.0,
            wavelength2: None,
            phase: 0.0,
        };
        let f = CurvedFamily::waves(w, vec![0.0, 10.0]).unwrap();
        assert_eq!(f.level([2.0, 0.0, 1.0]), 0); // h(2) = 2
        assert_eq!(f.level([2.0, 0.0, 3.0]), 2);
        assert_eq!(f.level([0.0, 0.0, 0.0]), 1);
        assert_eq!(f.level([0.0, 0.0, 10.5]), 4);
        assert!(w.chart_ccw_is_positive());
        let ch = w.cap_chart(&[], None);
        let p = ch.inv([2.0, 1.0]);
        assert!((p[2] - 2.0).abs() < 1e-12);
    }
}
