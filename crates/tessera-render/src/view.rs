//! Views and the orthographic camera.
//!
//! Model space is Z up (Z is the 3D-printing build direction). A view is a direction *from
//! which* the scene is seen, given by an azimuth and an elevation of the eye:
//!
//! - the eye direction is `(cos el · cos az, cos el · sin az, sin el)` — azimuth counter-clockwise
//!   seen from above, from +X; elevation up from the XY plane;
//! - `front` (azimuth −90°) looks along +Y, `right` (0°) along −X, `back` (90°) along −Y,
//!   `left` (180°) along +X, `top` (elevation 90°) down −Z, `bottom` (−90°) up +Z;
//! - `iso` is the true isometric view from the front-right-top (azimuth −45°, elevation
//!   35.264° = atan(1/√2)): front, right and top faces of a box are seen equally foreshortened.
//!
//! The screen's right vector is the horizontal `(−sin az, cos az, 0)`, so top and bottom views
//! are well defined (top: +X right, +Y up; bottom: +X right, −Y up) and no view is degenerate.
//!
//! [`Camera::fit`] places the scene: the projected extent of every vertex (with its object's
//! offset) is centred and scaled to fill the image minus [`FIT_MARGIN`] on every side. O(V).

use rayon::prelude::*;

use crate::scene::SceneObject;
use crate::RenderError;

/// Fraction of the smaller image side left free on each side of the fitted scene.
pub const FIT_MARGIN: f64 = 0.06;

/// True isometric elevation, atan(1/√2), in degrees.
pub const ISO_ELEVATION_DEG: f64 = 35.264_389_682_754_654;

/// The direction from which the scene is seen.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub enum View {
    /// Isometric from the front-right-top (azimuth −45°, elevation 35.264°).
    #[default]
    Iso,
    /// From −Y, looking along +Y.
    Front,
    /// From +Y, looking along −Y.
    Back,
    /// From +Z, looking down −Z (+Y up on screen).
    Top,
    /// From −Z, looking up +Z (−Y up on screen).
    Bottom,
    /// From −X, looking along +X.
    Left,
    /// From +X, looking along −X.
    Right,
    /// Any direction, in degrees (see the module doc for the convention).
    Custom {
        /// Azimuth of the eye, counter-clockwise seen from above, from +X.
        azimuth_deg: f64,
        /// Elevation of the eye above the XY plane (beyond ±90° the view goes over the pole and
        /// the image turns upside down).
        elevation_deg: f64,
    },
}

impl View {
    /// The view's (azimuth, elevation) in degrees.
    pub fn angles(&self) -> (f64, f64) {
        match *self {
            View::Iso => (-45.0, ISO_ELEVATION_DEG),
            View::Front => (-90.0, 0.0),
            View::Back => (90.0, 0.0),
            View::Top => (-90.0, 90.0),
            View::Bottom => (-90.0, -90.0),
            View::Left => (180.0, 0.0),
            View::Right => (0.0, 0.0),
            View::Custom {
                azimuth_deg,
                elevation_deg,
            } => (azimuth_deg, elevation_deg),
        }
    }
}

/// Parses a view name: `iso`, `front`, `back`, `top`, `bottom`, `left`, `right`, `side` (= right),
/// case-insensitive, or `AZIMUTH,ELEVATION` in degrees (e.g. `-45,35`).
///
/// ```
/// use tessera_render::{parse_view, View};
/// assert_eq!(parse_view("Top")?, View::Top);
/// assert_eq!(parse_view("side")?, View::Right);
/// assert_eq!(parse_view("30, 20")?, View::Custom { azimuth_deg: 30.0, elevation_deg: 20.0 });
/// assert!(parse_view("diagonal").is_err());
/// # Ok::<(), tessera_render::RenderError>(())
/// ```
pub fn parse_view(s: &str) -> Result<View, RenderError> {
    let t = s.trim().to_ascii_lowercase();
    let v = match t.as_str() {
        "iso" | "isometric" => View::Iso,
        "front" => View::Front,
        "back" | "rear" => View::Back,
        "top" => View::Top,
        "bottom" => View::Bottom,
        "left" => View::Left,
        "right" | "side" => View::Right,
        _ => {
            let bad = || RenderError::UnknownView(s.to_string());
            let (a, e) = t.split_once(',').ok_or_else(bad)?;
            let az: f64 = a.trim().parse().map_err(|_| bad())?;
            let el: f64 = e.trim().parse().map_err(|_| bad())?;
            if !az.is_finite() || !el.is_finite() {
                return Err(bad());
            }
            View::Custom {
                azimuth_deg: az,
                elevation_deg: el,
            }
        }
    };
    Ok(v)
}

/// An orthographic camera: an orthonormal basis (right, up, toward the eye).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Camera {
    /// Screen right, in model space.
    pub right: [f64; 3],
    /// Screen up, in model space.
    pub up: [f64; 3],
    /// Unit vector from the scene toward the eye.
    pub eye: [f64; 3],
}

impl Camera {
    /// The camera of a view. Errors on non-finite custom angles.
    pub fn new(view: View) -> Result<Camera, RenderError> {
        let (az, el) = view.angles();
        if !az.is_finite() || !el.is_finite() {
            return Err(RenderError::BadAngles {
                azimuth_deg: az,
                elevation_deg: el,
            });
        }
        let (sa, ca) = az.to_radians().sin_cos();
        let (se, ce) = el.to_radians().sin_cos();
        let eye = [ce * ca, ce * sa, se];
        let right = [-sa, ca, 0.0];
        // up = eye × right (both unit and orthogonal, so up is unit).
        let up = [
            eye[1] * right[2] - eye[2] * right[1],
            eye[2] * right[0] - eye[0] * right[2],
            eye[0] * right[1] - eye[1] * right[0],
        ];
        Ok(Camera { right, up, eye })
    }

    /// Camera-space coordinates of a model-space point: (right, up, depth), depth growing away
    /// from the eye.
    #[inline]
    pub fn project(&self, p: [f64; 3]) -> [f64; 3] {
        [dot(p, self.right), dot(p, self.up), -dot(p, self.eye)]
    }

    /// A model-space direction in camera coordinates (right, up, toward the eye).
    #[inline]
    pub fn direction(&self, n: [f64; 3]) -> [f64; 3] {
        [dot(n, self.right), dot(n, self.up), dot(n, self.eye)]
    }

    /// Fits the scene into a `width × height` sample grid: every vertex of every object (plus
    /// its offset) lands inside the image minus the margin.
    pub fn fit(
        &self,
        objects: &[SceneObject<'_>],
        width: u32,
        height: u32,
    ) -> Result<Fit, RenderError> {
        let mut lo = [f64::INFINITY; 3];
        let mut hi = [f64::NEG_INFINITY; 3];
        for o in objects.iter().filter(|o| !o.mesh.triangles.is_empty()) {
            let (l, h) = o
                .mesh
                .positions
                .par_iter()
                .fold(
                    || ([f64::INFINITY; 3], [f64::NEG_INFINITY; 3]),
                    |(mut l, mut h), p| {
                        let c = self.project(add(*p, o.offset));
                        for k in 0..3 {
                            l[k] = l[k].min(c[k]);
                            h[k] = h[k].max(c[k]);
                        }
                        (l, h)
                    },
                )
                .reduce(
                    || ([f64::INFINITY; 3], [f64::NEG_INFINITY; 3]),
                    |(l1, h1), (l2, h2)| {
                        (
                            [l1[0].min(l2[0]), l1[1].min(l2[1]), l1[2].min(l2[2])],
                            [h1[0].max(h2[0]), h1[1].max(h2[1]), h1[2].max(h2[2])],
                        )
                    },
                );
            for k in 0..3 {
                lo[k] = lo[k].min(l[k]);
                hi[k] = hi[k].max(h[k]);
            }
        }
        if lo[0] == f64::INFINITY {
            return Err(RenderError::EmptyScene);
        }
        let ext = [hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]];
        if ext.iter().any(|e| !e.is_finite()) {
            return Err(RenderError::UnboundedScene);
        }
        let (w, h) = (f64::from(width), f64::from(height));
        let margin = FIT_MARGIN * w.min(h);
        let avail_w = (w - 2.0 * margin).max(1.0);
        let avail_h = (h - 2.0 * margin).max(1.0);
        let sx = if ext[0] > 0.0 {
            avail_w / ext[0]
        } else {
            f64::INFINITY
        };
        let sy = if ext[1] > 0.0 {
            avail_h / ext[1]
        } else {
            f64::INFINITY
        };
        let mut scale = sx.min(sy);
        if !scale.is_finite() || scale <= 0.0 {
            // A point or a line seen end-on: any scale draws nothing; keep numbers tame.
            scale = 1.0;
        }
        Ok(Fit {
            camera: *self,
            center: [0.5 * (lo[0] + hi[0]), 0.5 * (lo[1] + hi[1])],
            depth_min: lo[2],
            scale,
            width,
            height,
        })
    }
}

/// The camera placed on a sample grid: maps model space to sample coordinates.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Fit {
    /// The camera.
    pub camera: Camera,
    /// Camera-space (right, up) point at the image centre.
    pub center: [f64; 2],
    /// Smallest camera depth in the scene (maps to depth 0).
    pub depth_min: f64,
    /// Samples per model unit (millimetre).
    pub scale: f64,
    /// Grid width in samples.
    pub width: u32,
    /// Grid height in samples.
    pub height: u32,
}

impl Fit {
    /// Sample coordinates `(x right, y down, depth)` of a model-space point, all in samples.
    #[inline]
    pub fn to_screen(&self, p: [f64; 3]) -> [f64; 3] {
        let c = self.camera.project(p);
        [
            0.5 * f64::from(self.width) + (c[0] - self.center[0]) * self.scale,
            0.5 * f64::from(self.height) - (c[1] - self.center[1]) * self.scale,
            (c[2] - self.depth_min) * self.scale,
        ]
    }
}

pub(crate) use tessera_mesh::vec3::{add, dot};

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: [f64; 3], b: [f64; 3]) -> bool {
        (0..3).all(|k| (a[k] - b[k]).abs() < 1e-12)
    }

    #[test]
    fn named_views_look_the_documented_way() {
        // (view, direction of looking = -eye)
        let cases = [
            (View::Front, [0.0, 1.0, 0.0]),
            (View::Back, [0.0, -1.0, 0.0]),
            (View::Top, [0.0, 0.0, -1.0]),
            (View::Bottom, [0.0, 0.0, 1.0]),
            (View::Left, [1.0, 0.0, 0.0]),
            (View::Right, [-1.0, 0.0, 0.0]),
        ];
        for (v, look) in cases {
            let c = Camera::new(v).unwrap();
            let l = [-c.eye[0], -c.eye[1], -c.eye[2]];
            assert!(close(l, look), "{v:?}: {l:?}");
        }
        let top = Camera::new(View::Top).unwrap();
        assert!(close(top.right, [1.0, 0.0, 0.0]) && close(top.up, [0.0, 1.0, 0.0]));
        let front = Camera::new(View::Front).unwrap();
        assert!(close(front.up, [0.0, 0.0, 1.0]) && close(front.right, [1.0, 0.0, 0.0]));
    }

    #[test]
    fn basis_is_orthonormal_and_right_handed() {
        for v in [
            View::Iso,
            View::Bottom,
            View::Custom {
                azimuth_deg: 17.0,
                elevation_deg: -63.0,
            },
        ] {
            let c = Camera::new(v).unwrap();
            for (a, b, want) in [
                (c.right, c.right, 1.0),
                (c.up, c.up, 1.0),
                (c.eye, c.eye, 1.0),
                (c.right, c.up, 0.0),
                (c.right, c.eye, 0.0),
                (c.up, c.eye, 0.0),
            ] {
                assert!((dot(a, b) - want).abs() < 1e-12);
            }
            // right × up = eye (a right-handed screen with the eye in front).
            let x = [
                c.right[1] * c.up[2] - c.right[2] * c.up[1],
                c.right[2] * c.up[0] - c.right[0] * c.up[2],
                c.right[0] * c.up[1] - c.right[1] * c.up[0],
            ];
            assert!(close(x, c.eye));
        }
    }

    #[test]
    fn iso_sees_front_right_and_top_equally() {
        let c = Camera::new(View::Iso).unwrap();
        let f = dot([0.0, -1.0, 0.0], c.eye);
        let r = dot([1.0, 0.0, 0.0], c.eye);
        let t = dot([0.0, 0.0, 1.0], c.eye);
        assert!(f > 0.5 && (f - r).abs() < 1e-12 && (f - t).abs() < 1e-12);
    }

    #[test]
    fn parse_view_names_and_angles() {
        assert_eq!(parse_view(" ISO ").unwrap(), View::Iso);
        assert_eq!(parse_view("bottom").unwrap(), View::Bottom);
        assert_eq!(parse_view("left").unwrap(), View::Left);
        assert_eq!(
            parse_view("-45,35").unwrap(),
            View::Custom {
                azimuth_deg: -45.0,
                elevation_deg: 35.0
            }
        );
        for bad in ["", "sideways", "1,", "nan,3", "1,2,3", "inf,0"] {
            assert_eq!(
                parse_view(bad),
                Err(RenderError::UnknownView(bad.to_string())),
                "{bad}"
            );
        }
    }

    #[test]
    fn custom_nan_angle_is_an_error() {
        let v = View::Custom {
            azimuth_deg: f64::NAN,
            elevation_deg: 0.0,
        };
        assert!(matches!(Camera::new(v), Err(RenderError::BadAngles { .. })));
    }
}
