//! The scene, the options and the [`render`] entry point.
//!
//! [`render`] validates everything it is given (it never panics on user data), fits the camera,
//! rasterizes, shades, outlines, downsamples and draws labels. Work is O(V + T + W·H·s²) for V
//! vertices, T triangles, a W×H image and supersampling s, spread over the rayon thread pool.

use crate::image::Image;
use crate::view::{Camera, View};
use crate::{font, raster, shade, RenderError};

/// Largest accepted image side, in pixels.
pub const MAX_SIDE: u32 = 16384;

/// Largest accepted number of samples (width × height × supersample²); the buffers take about
/// 12 bytes per sample.
pub const MAX_SAMPLES: u64 = 1 << 28;

/// One mesh to draw, with its colour, optional label and draw-time translation.
#[derive(Clone, Debug, PartialEq)]
pub struct SceneObject<'a> {
    /// The mesh (counter-clockwise triangles; open meshes are drawn two-sided).
    pub mesh: &'a tessera_mesh::Mesh,
    /// Base colour (sRGB).
    pub color: [u8; 3],
    /// Text drawn at the object's projected centre when [`RenderOptions::labels`] is on
    /// (typically the piece number).
    pub label: Option<String>,
    /// Translation applied at draw time (exploded views), in model units.
    pub offset: [f64; 3],
}

impl<'a> SceneObject<'a> {
    /// An object with no label and no offset.
    pub fn new(mesh: &'a tessera_mesh::Mesh, color: [u8; 3]) -> Self {
        SceneObject {
            mesh,
            color,
            label: None,
            offset: [0.0; 3],
        }
    }

    /// Sets the label.
    pub fn with_label(mut self, label: impl Into<String>) -> Self {
        self.label = Some(label.into());
        self
    }

    /// Sets the draw-time offset.
    pub fn with_offset(mut self, offset: [f64; 3]) -> Self {
        self.offset = offset;
        self
    }
}

/// How to render.
#[derive(Clone, Debug, PartialEq)]
pub struct RenderOptions {
    /// Image width in pixels (1..=[`MAX_SIDE`]).
    pub width: u32,
    /// Image height in pixels (1..=[`MAX_SIDE`]).
    pub height: u32,
    /// Direction of view.
    pub view: View,
    /// Draw silhouette, piece-boundary and crease lines.
    pub outlines: bool,
    /// Draw each object's label at its projected centre.
    pub labels: bool,
    /// Background colour, RGBA (alpha 0 gives a transparent PNG).
    pub background: [u8; 4],
    /// Samples per pixel along each axis: 1 (fast) or 2 (anti-aliased); 3 and 4 are accepted.
    pub supersample: u32,
}

impl Default for RenderOptions {
    /// 1024×768, iso view, outlines on, labels off, a light warm-grey background, no
    /// supersampling.
    fn default() -> Self {
        RenderOptions {
            width: 1024,
            height: 768,
            view: View::Iso,
            outlines: true,
            labels: false,
            background: [246, 246, 244, 255],
            supersample: 1,
        }
    }
}

impl RenderOptions {
    /// Checks sizes, supersampling and view angles.
    pub fn validate(&self) -> Result<(), RenderError> {
        let (width, height) = (self.width, self.height);
        if width == 0 || height == 0 {
            return Err(RenderError::ZeroSize { width, height });
        }
        if width > MAX_SIDE || height > MAX_SIDE {
            return Err(RenderError::TooLarge {
                width,
                height,
                max: MAX_SIDE,
            });
        }
        if !(1..=4).contains(&self.supersample) {
            return Err(RenderError::BadSupersample(self.supersample));
        }
        let s = u64::from(self.supersample);
        let samples = u64::from(width) * u64::from(height) * s * s;
        if samples > MAX_SAMPLES {
            return Err(RenderError::TooManySamples {
                width,
                height,
                supersample: self.supersample,
                samples,
                max: MAX_SAMPLES,
            });
        }
        Camera::new(self.view)?;
        Ok(())
    }
}

/// Checks that the scene has a triangle, every coordinate and offset is finite and every index
/// is in range.
pub fn validate_scene(objects: &[SceneObject<'_>]) -> Result<(), RenderError> {
    let mut any = false;
    for (object, o) in objects.iter().enumerate() {
        if !o.offset.iter().all(|c| c.is_finite()) {
            return Err(RenderError::NonFiniteOffset {
                object,
                offset: o.offset,
            });
        }
        if o.mesh.triangles.is_empty() {
            continue;
        }
        any = true;
        let m = o.mesh;
        if let Some(vertex) = first_index(&m.positions, |p| !p.iter().all(|c| c.is_finite())) {
            return Err(RenderError::NonFinite {
                object,
                vertex,
                position: m.positions[vertex],
            });
        }
        let n = m.positions.len();
        if let Some(triangle) = first_index(&m.triangles, |t| t.iter().any(|&i| i as usize >= n)) {
            let t = m.triangles[triangle];
            let index = t.iter().copied().find(|&i| i as usize >= n).unwrap_or(t[0]);
            return Err(RenderError::BadIndex {
                object,
                triangle,
                index,
                vertices: n,
            });
        }
    }
    if any {
        Ok(())
    } else {
        Err(RenderError::EmptyScene)
    }
}

/// Index of the first item matching `bad`, scanning chunks in parallel (sequential within a
/// chunk, which is much cheaper per item than rayon's `position_first`).
fn first_index<T: Sync>(items: &[T], bad: impl Fn(&T) -> bool + Sync) -> Option<usize> {
    use rayon::prelude::*;
    const STEP: usize = 1 << 16;
    items
        .par_chunks(STEP)
        .enumerate()
        .filter_map(|(c, chunk)| chunk.iter().position(&bad).map(|i| c * STEP + i))
        .min()
}

/// Renders the scene.
///
/// The camera is fitted to all objects (with their offsets); objects without triangles are
/// skipped (their labels too). Errors: see [`RenderError`]; nothing here panics on bad input.
///
/// ```
/// use tessera_mesh::Mesh;
/// use tessera_render::{render, RenderOptions, SceneObject, View};
/// let tri = Mesh::new(vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]], vec![[0, 1, 2]]);
/// let img = render(
///     &[SceneObject::new(&tri, [200, 40, 40])],
///     &RenderOptions { width: 64, height: 48, view: View::Top, ..Default::default() },
/// )?;
/// assert_eq!(img.rgba.len(), 64 * 48 * 4);
/// # Ok::<(), tessera_render::RenderError>(())
/// ```
pub fn render(objects: &[SceneObject<'_>], opts: &RenderOptions) -> Result<Image, RenderError> {
    opts.validate()?;
    validate_scene(objects)?;

    let camera = Camera::new(opts.view)?;
    let ss = opts.supersample;
    let fit = camera.fit(objects, opts.width * ss, opts.height * ss)?;
    let buffers = raster::rasterize(objects, &fit);

    let samples = shade::resolve(objects, &buffers, opts);
    let mut image = shade::downsample(&samples, buffers.width, buffers.height, ss);
    if opts.labels {
        for o in objects.iter().filter(|o| !o.mesh.triangles.is_empty()) {
            let Some(text) = o.label.as_deref() else {
                continue;
            };
            let bb = o.mesh.bbox();
            let c = bb.center();
            let s = fit.to_screen([c[0] + o.offset[0], c[1] + o.offset[1], c[2] + o.offset[2]]);
            let inv = 1.0 / f64::from(ss);
            font::draw_label(&mut image, text, s[0] * inv, s[1] * inv);
        }
    }
    Ok(image)
}
