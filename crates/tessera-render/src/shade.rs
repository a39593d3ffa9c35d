//! Shading, outline detection and downsampling: from depth and id buffers to pixels.
//!
//! **Shading.** Flat, two-sided Lambert on the face normal in camera space: ambient +
//! headlight (`n·v`) + a key light from the upper left + a faint specular highlight. Back faces
//! (seen from inside an open mesh) are lit with the flipped normal and darkened by
//! [`BACK_FACE`]. Dark colours (brightest channel below [`DARK_LUMINANCE`]) are lifted towards grey in
//! proportion to the light ([`dark_lift`]) and drawn with light lines, so a black piece shows
//! its facets and its borders instead of a flat silhouette.
//!
//! **Outlines.** A post-process on the buffers, comparing each sample `p` with the samples `q`
//! 1..=s away along the axes (s = supersampling, so lines are about one output pixel wide):
//!
//! - *silhouette / occlusion*: `q` is nearer and `p` is background or lies off `q`'s plane (the
//!   depth of each, extrapolated along its own triangle's plane, misses the other by more than
//!   [`DEPTH_JUMP`] pixels plus [`SLOPE_TOLERANCE`] of their slopes) — a dark line on the far
//!   side;
//! - *piece boundary*: `p` and `q` belong to different objects on a continuous surface — a dark
//!   line on the left/upper side;
//! - *crease*: same object, view-facing normals more than [`CREASE_DEG`] apart — a softer line
//!   (the face colour darkened).
//!
//! The test is local (no mesh adjacency), so it costs O(W·H·s) whatever the triangle count,
//! and it draws exactly what is visible. Every output value depends only on the buffers, so the
//! result is deterministic.
//!
//! **Downsampling.** A box filter over s×s samples with premultiplied alpha (no fringes on
//! transparent backgrounds), integer arithmetic.

use rayon::prelude::*;

use crate::image::Image;
use crate::options::RenderOptions;
use crate::raster::{Buffers, TriInfo, NO_TRIANGLE};
use crate::scene::SceneObject;

/// Ambient light.
pub const AMBIENT: f32 = 0.34;
/// Headlight strength (light from the eye).
pub const HEADLIGHT: f32 = 0.40;
/// Key light strength.
pub const KEY: f32 = 0.36;
/// Key light direction in camera space (right, up, toward the eye), not normalized.
const KEY_DIR: [f32; 3] = [-0.45, 0.75, 0.6];
/// Specular highlight strength (added white).
pub const SPECULAR: f32 = 0.10;
/// Brightness factor of back faces.
pub const BACK_FACE: f32 = 0.62;
/// Crease angle in degrees: neighbouring faces bent more than this get a line.
pub const CREASE_DEG: f32 = 35.0;
/// Depth jump, in output pixels, that counts as an occlusion.
pub const DEPTH_JUMP: f32 = 2.0;
/// Fraction of the neighbours' depth slopes added to [`DEPTH_JUMP`] before a depth difference
/// counts as an occlusion.
pub const SLOPE_TOLERANCE: f32 = 0.5;
/// Colour of silhouette and piece-boundary lines.
pub const LINE_COLOR: [u8; 3] = [38, 38, 44];
/// Crease lines: the face colour times this.
pub const CREASE_DARKEN: f32 = 0.58;
/// Colours whose brightest channel is below this (0..1) are lifted towards grey by the light
/// (see [`dark_lift`]) and get light lines instead of dark ones; saturated reds and blues
/// are not dark.
pub const DARK_LUMINANCE: f32 = 0.3;
/// How much of the light a black face shows as grey (so its facets stay readable).
pub const DARK_LIFT: f32 = 0.42;
/// Lines on dark pieces (piece boundaries, creases): a light grey.
pub const DARK_LINE_COLOR: [u8; 3] = [168, 168, 176];

/// Brightness (0..1) of an sRGB colour: its brightest channel (HSV value).
pub fn luminance(c: [u8; 3]) -> f32 {
    f32::from(c[0].max(c[1]).max(c[2])) / 255.0
}

/// For a dark colour, the share of white that the light adds (0 for colours at or above
/// [`DARK_LUMINANCE`], up to [`DARK_LIFT`] for black): a black piece's faces then range from
/// near black (in shadow) to dark grey (lit), instead of one flat silhouette.
pub fn dark_lift(c: [u8; 3]) -> f32 {
    DARK_LIFT * (1.0 - luminance(c) / DARK_LUMINANCE).max(0.0)
}

#[derive(Clone, Copy, PartialEq)]
enum Line {
    None,
    Crease,
    Strong,
}

/// Shades and outlines every sample. Returns width × height RGBA samples.
pub fn resolve(objects: &[SceneObject<'_>], buf: &Buffers, opts: &RenderOptions) -> Vec<[u8; 4]> {
    let (w, h) = (buf.width as usize, buf.height as usize);
    let ss = opts.supersample.max(1) as i32;
    let key = normalize(KEY_DIR);
    let half = normalize([key[0], key[1], key[2] + 1.0]);
    let cos_crease = CREASE_DEG.to_radians().cos();
    let jump = DEPTH_JUMP * ss as f32;
    let mut out = vec![[0u8; 4]; w * h];
    out.par_chunks_mut(w).enumerate().for_each(|(y, row)| {
        for (x, px) in row.iter_mut().enumerate() {
            let i = y * w + x;
            let id = buf.id[i];
            let line = if opts.outlines {
                outline(buf, x as i32, y as i32, ss, jump, cos_crease)
            } else {
                Line::None
            };
            if id == NO_TRIANGLE {
                *px = match line {
                    Line::None => opts.background,
                    _ => [LINE_COLOR[0], LINE_COLOR[1], LINE_COLOR[2], 255],
                };
                continue;
            }
            let t = &buf.info[id as usize];
            let (n, back) = facing(t);
            let diffuse = dot(n, key).max(0.0);
            let mut lum = AMBIENT + HEADLIGHT * n[2] + KEY * diffuse;
            let mut spec = SPECULAR * dot(n, half).max(0.0).powi(24);
            if back {
                lum *= BACK_FACE;
                spec = 0.0;
            }
            let base = objects
                .get(t.object as usize)
                .map(|o| o.color)
                .unwrap_or([128; 3]);
            // Dark colours: the light also adds grey, stronger where it is brighter (the
            // ambient part excluded, so shadowed faces stay near the colour).
            let lift = dark_lift(base);
            let lit = (lum - AMBIENT * 0.5).max(0.0) * 1.6;
            let mut c = [0u8; 3];
            for k in 0..3 {
                let v = f32::from(base[k]) * lum + 255.0 * (spec + lift * lit);
                // Saturating cast: rounds and clamps to 0..=255 (no libm call).
                c[k] = (v + 0.5) as u8;
            }
            let dark = lift > 0.0;
            *px = match line {
                Line::None => [c[0], c[1], c[2], 255],
                Line::Crease if dark => [
                    c[0].max(DARK_LINE_COLOR[0] / 2),
                    c[1].max(DARK_LINE_COLOR[1] / 2),
                    c[2].max(DARK_LINE_COLOR[2] / 2),
                    255,
                ],
                Line::Crease => [
                    (f32::from(c[0]) * CREASE_DARKEN) as u8,
                    (f32::from(c[1]) * CREASE_DARKEN) as u8,
                    (f32::from(c[2]) * CREASE_DARKEN) as u8,
                    255,
                ],
                Line::Strong if dark => [
                    DARK_LINE_COLOR[0],
                    DARK_LINE_COLOR[1],
                    DARK_LINE_COLOR[2],
                    255,
                ],
                Line::Strong => [LINE_COLOR[0], LINE_COLOR[1], LINE_COLOR[2], 255],
            };
        }
    });
    out
}

/// The view-facing normal of a triangle and whether it is seen from the back.
#[inline]
fn facing(t: &TriInfo) -> ([f32; 3], bool) {
    let n = t.normal;
    if n == [0.0; 3] {
        ([0.0, 0.0, 1.0], false)
    } else if n[2] < 0.0 {
        ([-n[0], -n[1], -n[2]], true)
    } else {
        (n, false)
    }
}

/// The strongest line sample (x, y) belongs to.
fn outline(buf: &Buffers, x: i32, y: i32, ss: i32, jump: f32, cos_crease: f32) -> Line {
    const DIRS: [(i32, i32); 4] = [(1, 0), (-1, 0), (0, 1), (0, -1)];
    let (w, h) = (buf.width as i32, buf.height as i32);
    let i = (y * w + x) as usize;
    let id_p = buf.id[i];
    let in_grid = |qx: i32, qy: i32| qx >= 0 && qy >= 0 && qx < w && qy < h;
    if id_p == NO_TRIANGLE {
        // Background next to something covered: the silhouette line goes here.
        for (dx, dy) in DIRS {
            for k in 1..=ss {
                let (qx, qy) = (x + dx * k, y + dy * k);
                if !in_grid(qx, qy) {
                    break;
                }
                if buf.id[(qy * w + qx) as usize] != NO_TRIANGLE {
                    return Line::Strong;
                }
            }
        }
        return Line::None;
    }
    let z_p = buf.depth[i];
    let tp = &buf.info[id_p as usize];
    let np = facing(tp).0;
    let mut best = Line::None;
    for (dx, dy) in DIRS {
        let forward = dx > 0 || dy > 0;
        for k in 1..=ss {
            let (qx, qy) = (x + dx * k, y + dy * k);
            if !in_grid(qx, qy) {
                break;
            }
            let j = (qy * w + qx) as usize;
            let id_q = buf.id[j];
            // Background is farther than p (its line is on its own side); same triangle is
            // continuous.
            if id_q == NO_TRIANGLE || id_q == id_p {
                continue;
            }
            let z_q = buf.depth[j];
            // Looking backward, only an occlusion with p behind can mark p.
            if !forward && z_p <= z_q {
                continue;
            }
            let tq = &buf.info[id_q as usize];
            let (ddx, ddy) = ((dx * k) as f32, (dy * k) as f32);
            let step_p = tp.dzdx * ddx + tp.dzdy * ddy;
            let step_q = tq.dzdx * ddx + tq.dzdy * ddy;
            let miss_q = (z_q - (z_p + step_p)).abs();
            let miss_p = (z_p - (z_q - step_q)).abs();
            // Steep (grazing) surfaces bend a lot per sample; allow for part of their slopes so
            // a smooth wall seen edge-on is not mistaken for an occlusion.
            let tol = jump + SLOPE_TOLERANCE * (step_p.abs() + step_q.abs());
            if miss_q > tol && miss_p > tol {
                if z_p > z_q {
                    return Line::Strong;
                }
                continue;
            }
            if !forward {
                continue;
            }
            if tp.object != tq.object {
                return Line::Strong;
            }
            if best == Line::None && dot(np, facing(tq).0) < cos_crease {
                best = Line::Crease;
            }
        }
    }
    best
}

/// Box-filters `ss × ss` samples into each pixel (premultiplied alpha, rounded).
pub fn downsample(samples: &[[u8; 4]], sw: u32, sh: u32, ss: u32) -> Image {
    let ss = ss.max(1);
    let (w, h) = (sw / ss, sh / ss);
    let mut rgba = vec![0u8; (w as usize) * (h as usize) * 4];
    if ss == 1 {
        for (o, s) in rgba.chunks_exact_mut(4).zip(samples) {
            o.copy_from_slice(s);
        }
        return Image {
            width: w,
            height: h,
            rgba,
        };
    }
    let n = ss * ss;
    let (sw, ssz) = (sw as usize, ss as usize);
    rgba.par_chunks_mut(w as usize * 4)
        .enumerate()
        .for_each(|(y, row)| {
            for (x, o) in row.chunks_exact_mut(4).enumerate() {
                let mut acc = [0u32; 4];
                for sy in 0..ssz {
                    let base = (y * ssz + sy) * sw + x * ssz;
                    for s in &samples[base..base + ssz] {
                        let a = u32::from(s[3]);
                        acc[0] += u32::from(s[0]) * a;
                        acc[1] += u32::from(s[1]) * a;
                        acc[2] += u32::from(s[2]) * a;
                        acc[3] += a;
                    }
                }
                let a = acc[3];
                for k in 0..3 {
                    o[k] = (acc[k] + a / 2).checked_div(a).unwrap_or(0) as u8;
                }
                o[3] = ((a + n / 2) / n) as u8;
            }
        });
    Image {
        width: w,
        height: h,
        rgba,
    }
}

#[inline]
fn dot(a: [f32; 3], b: [f32; 3]) -> f32 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

fn normalize(a: [f32; 3]) -> [f32; 3] {
    let l = dot(a, a).sqrt();
    [a[0] / l, a[1] / l, a[2] / l]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn downsample_averages_with_premultiplied_alpha() {
        // One opaque red sample and three transparent green ones: the pixel is red, 1/4 alpha.
        let s = [
            [255, 0, 0, 255],
            [0, 255, 0, 0],
            [0, 255, 0, 0],
            [0, 255, 0, 0],
        ];
        let img = downsample(&s, 2, 2, 2);
        assert_eq!((img.width, img.height), (1, 1));
        assert_eq!(img.rgba, vec![255, 0, 0, 64]);
        let grey = [
            [0, 0, 0, 255],
            [255, 255, 255, 255],
            [0, 0, 0, 255],
            [255, 255, 255, 255],
        ];
        assert_eq!(downsample(&grey, 2, 2, 2).rgba, vec![128, 128, 128, 255]);
    }

    #[test]
    fn facing_flips_back_faces() {
        let t = TriInfo {
            normal: [0.0, 0.6, -0.8],
            ..Default::default()
        };
        assert_eq!(facing(&t), ([-0.0, -0.6, 0.8], true));
    }
}
