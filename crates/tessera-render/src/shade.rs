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
//! and it draws exactly what is visible. Each pair of samples is looked at once, from its
//! upper-left end, and marks whichever of the two the rule above gives the line to (a unit
//! test checks it against the per-sample definition). Every output value depends only on the buffers, so the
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

/// The line a sample belongs to; the order is the strength (a sample takes the strongest
/// line any of its neighbour pairs gives it).
#[derive(Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Debug)]
enum Line {
    None = 0,
    Crease = 1,
    Strong = 2,
}

impl Line {
    fn from_u8(v: u8) -> Line {
        match v {
            0 => Line::None,
            1 => Line::Crease,
            _ => Line::Strong,
        }
    }
}

/// Shades and outlines every sample. Returns width × height RGBA samples.
pub fn resolve(objects: &[SceneObject<'_>], buf: &Buffers, opts: &RenderOptions) -> Vec<[u8; 4]> {
    let (w, h) = (buf.width as usize, buf.height as usize);
    let ss = opts.supersample.max(1) as i32;
    let key = normalize(KEY_DIR);
    let half = normalize([key[0], key[1], key[2] + 1.0]);
    let cos_crease = CREASE_DEG.to_radians().cos();
    let jump = DEPTH_JUMP * ss as f32;
    let lines = if opts.outlines {
        outlines(buf, ss, jump, cos_crease)
    } else {
        Vec::new()
    };
    let mut out = vec![[0u8; 4]; w * h];
    out.par_chunks_mut(w).enumerate().for_each(|(y, row)| {
        for (x, px) in row.iter_mut().enumerate() {
            let i = y * w + x;
            let id = buf.id[i];
            let line = lines.get(i).map_or(Line::None, |&l| Line::from_u8(l));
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

/// Rows per band of the outline pass (the unit of parallel work; at least the largest
/// supersampling, so a band's pairs only reach into the next band).
const OUTLINE_BAND: usize = 16;

/// The line of every sample (as `Line as u8`), each neighbour pair looked at once.
///
/// The same result as asking [`outline`] for every sample, which looks at each pair from both
/// ends: for a pair `a`, `b = a + k·d` (`d` right or down, `k` in 1..=s), with `p`/`q` the
/// sample and its neighbour in [`outline`]'s terms,
/// - one background and one covered: the background sample gets a strong line;
/// - surfaces that miss each other's plane: the farther one (strictly) gets a strong line
///   (from `a`'s side forward, from `b`'s side as the backward occlusion test);
/// - otherwise only `a` can get a line (forward only): strong between objects, crease
///   between bent faces.
///
/// A sample's line is the strongest of its pairs' (the order of pairs does not matter).
/// Bands of rows run in parallel; pairs reaching below a band go to a spill of `s` rows that
/// is merged afterwards, so the result is the same on any number of threads.
fn outlines(buf: &Buffers, ss: i32, jump: f32, cos_crease: f32) -> Vec<u8> {
    let (w, h) = (buf.width as usize, buf.height as usize);
    let s = ss.max(1) as usize;
    let band_rows = OUTLINE_BAND.max(s);
    let mut lines = vec![0u8; w * h];
    if w == 0 || h == 0 {
        return lines;
    }
    let spills: Vec<Vec<u8>> = lines
        .par_chunks_mut(band_rows * w)
        .enumerate()
        .map(|(band, own)| {
            let y0 = band * band_rows;
            let rows = own.len() / w;
            let mut spill = vec![0u8; s * w];
            let mark = |own: &mut [u8], spill: &mut [u8], y: usize, x: usize, l: Line| {
                let slot = if y < y0 + rows {
                    &mut own[(y - y0) * w + x]
                } else {
                    &mut spill[(y - y0 - rows) * w + x]
                };
                *slot = (*slot).max(l as u8);
            };
            for y in y0..y0 + rows {
                for x in 0..w {
                    let i = y * w + x;
                    let id_a = buf.id[i];
                    for (dx, dy) in [(1usize, 0usize), (0, 1)] {
                        for k in 1..=s {
                            let (bx, by) = (x + dx * k, y + dy * k);
                            if bx >= w || by >= h {
                                break;
                            }
                            let j = by * w + bx;
                            let id_b = buf.id[j];
                            if id_a == id_b {
                                continue;
                            }
                            if id_a == NO_TRIANGLE {
                                mark(own, &mut spill, y, x, Line::Strong);
                                continue;
                            }
                            if id_b == NO_TRIANGLE {
                                mark(own, &mut spill, by, bx, Line::Strong);
                                continue;
                            }
                            let (z_a, z_b) = (buf.depth[i], buf.depth[j]);
                            let (ta, tb) = (&buf.info[id_a as usize], &buf.info[id_b as usize]);
                            let (ddx, ddy) = ((dx * k) as f32, (dy * k) as f32);
                            let step_a = ta.dzdx * ddx + ta.dzdy * ddy;
                            let step_b = tb.dzdx * ddx + tb.dzdy * ddy;
                            let miss_b = (z_b - (z_a + step_a)).abs();
                            let miss_a = (z_a - (z_b - step_b)).abs();
                            let tol = jump + SLOPE_TOLERANCE * (step_a.abs() + step_b.abs());
                            if miss_b > tol && miss_a > tol {
                                if z_a > z_b {
                                    mark(own, &mut spill, y, x, Line::Strong);
                                } else if z_b > z_a {
                                    mark(own, &mut spill, by, bx, Line::Strong);
                                }
                                continue;
                            }
                            if ta.object != tb.object {
                                mark(own, &mut spill, y, x, Line::Strong);
                            } else if dot(facing(ta).0, facing(tb).0) < cos_crease {
                                mark(own, &mut spill, y, x, Line::Crease);
                            }
                        }
                    }
                }
            }
            spill
        })
        .collect();
    // Spills into the next band's first rows (in band order; max is order-free anyway).
    for (band, spill) in spills.iter().enumerate() {
        let start = (band + 1) * band_rows * w;
        if start >= lines.len() {
            continue;
        }
        let end = (start + spill.len()).min(lines.len());
        for (l, &v) in lines[start..end].iter_mut().zip(spill) {
            *l = (*l).max(v);
        }
    }
    lines
}

/// The strongest line sample (x, y) belongs to: the reference definition of [`outlines`],
/// one sample at a time (each pair is looked at from both ends).
#[cfg(test)]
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

    /// Buffers of a random scene: overlapping triangles of three objects, some background,
    /// random depths and slopes, so every kind of pair shows up.
    fn random_buffers(w: u32, h: u32, seed: u64) -> Buffers {
        let mut state = seed
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        let mut next = move || {
            state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (state >> 33) as u32
        };
        let tris = 40u32;
        let info: Vec<TriInfo> = (0..tris)
            .map(|_| {
                let mut n = [
                    next() as f32 / u32::MAX as f32 - 0.25,
                    next() as f32 / u32::MAX as f32 - 0.25,
                    next() as f32 / u32::MAX as f32 - 0.5,
                ];
                let l = dot(n, n).sqrt().max(1e-6);
                n = [n[0] / l, n[1] / l, n[2] / l];
                TriInfo {
                    normal: n,
                    dzdx: (next() % 9) as f32 - 4.0,
                    dzdy: (next() % 9) as f32 - 4.0,
                    object: next() % 3,
                }
            })
            .collect();
        // blocks of a few samples share a triangle and a smooth depth
        let (mut id, mut depth) = (Vec::new(), Vec::new());
        let cells: Vec<(u32, f32)> = (0..64)
            .map(|_| {
                let t = next() % (tris + 6);
                let id = if t >= tris { NO_TRIANGLE } else { t };
                (id, (next() % 40) as f32)
            })
            .collect();
        for y in 0..h {
            for x in 0..w {
                let (t, z) = cells[(((x / 3) * 7 + (y / 2) * 13 + (x * y) % 5) % 64) as usize];
                id.push(t);
                depth.push(if t == NO_TRIANGLE {
                    f32::INFINITY
                } else {
                    z + (x % 3) as f32 * 0.5
                });
            }
        }
        Buffers {
            width: w,
            height: h,
            depth,
            id,
            info,
        }
    }

    #[test]
    fn pairs_once_equal_the_per_sample_reference() {
        let cos_crease = CREASE_DEG.to_radians().cos();
        for (seed, (w, h)) in [(1, (37, 41)), (2, (64, 50)), (3, (5, 70)), (4, (90, 3))] {
            let buf = random_buffers(w, h, seed);
            for ss in 1..=4 {
                let jump = DEPTH_JUMP * ss as f32;
                let fast = outlines(&buf, ss, jump, cos_crease);
                let mut kinds = [0usize; 3];
                for y in 0..h as i32 {
                    for x in 0..w as i32 {
                        let want = outline(&buf, x, y, ss, jump, cos_crease);
                        let got = Line::from_u8(fast[(y * w as i32 + x) as usize]);
                        assert_eq!(got, want, "seed {seed} ss {ss} at ({x}, {y})");
                        kinds[want as usize] += 1;
                    }
                }
                // the scene has every kind of line
                assert!(
                    kinds.iter().all(|&n| n > 0),
                    "seed {seed} ss {ss}: {kinds:?}"
                );
            }
        }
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
