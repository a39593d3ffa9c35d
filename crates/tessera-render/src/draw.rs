//! The [`render`] entry point: validates everything it is given (it never panics on user data),
//! fits the camera, rasterizes, shades, outlines, downsamples and draws labels and the inset of
//! hidden objects. Work is O(V + T + W·H·s²) for V vertices, T triangles, a W×H image and
//! supersampling s, spread over the rayon thread pool.

use crate::image::Image;
use crate::options::RenderOptions;
use crate::scene::{validate_scene, SceneObject};
use crate::view::Camera;
use crate::{font, labels, raster, shade, RenderError};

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
    render_with_labels(objects, opts).map(|(image, _)| image)
}

/// [`render`], also returning where the labels went ([`labels::PlacedLabel`]): only objects
/// with visible pixels are labelled, boxes never overlap, moved labels have leader lines.
pub fn render_with_labels(
    objects: &[SceneObject<'_>],
    opts: &RenderOptions,
) -> Result<(Image, Vec<labels::PlacedLabel>), RenderError> {
    opts.validate()?;
    validate_scene(objects)?;

    let camera = Camera::new(opts.view)?;
    let ss = opts.supersample;
    let fit = camera.fit(objects, opts.width * ss, opts.height * ss)?;
    let buffers = raster::rasterize(objects, &fit);

    let samples = shade::resolve(objects, &buffers, opts);
    let mut image = shade::downsample(&samples, buffers.width, buffers.height, ss);

    // Visible samples per object: count and sum of positions.
    let mut seen = vec![(0u64, 0.0f64, 0.0f64); objects.len()];
    for (i, &id) in buffers.id.iter().enumerate() {
        if id == raster::NO_TRIANGLE {
            continue;
        }
        let o = buffers.info[id as usize].object as usize;
        if let Some(e) = seen.get_mut(o) {
            let w = buffers.width as usize;
            e.0 += 1;
            e.1 += (i % w) as f64 + 0.5;
            e.2 += (i / w) as f64 + 0.5;
        }
    }
    let inv = 1.0 / f64::from(ss);
    let hidden: Vec<usize> = (0..objects.len())
        .filter(|&i| !objects[i].mark && !objects[i].mesh.triangles.is_empty() && seen[i].0 == 0)
        .collect();
    let mut placed = Vec::new();
    if opts.labels {
        let requests = objects
            .iter()
            .enumerate()
            .filter_map(|(i, o)| {
                let text = o.label.as_deref()?.trim();
                let (n, sx, sy) = seen[i];
                (n > 0 && !text.is_empty()).then(|| labels::LabelRequest {
                    object: i,
                    text: text.to_string(),
                    anchor: [sx / n as f64 * inv, sy / n as f64 * inv],
                    visible: n,
                })
            })
            .collect();
        placed = labels::place(requests, image.width, image.height);
        labels::draw(&mut image, &placed);
    }
    if opts.inset_hidden && !hidden.is_empty() {
        draw_inset(&mut image, objects, &hidden, opts)?;
    }
    Ok((image, placed))
}

/// Draws the hidden objects alone in a framed inset (a third of the image) in the
/// bottom-right corner, titled "inside".
fn draw_inset(
    image: &mut Image,
    objects: &[SceneObject<'_>],
    hidden: &[usize],
    opts: &RenderOptions,
) -> Result<(), RenderError> {
    let (w, h) = ((opts.width / 3).max(1), (opts.height / 3).max(1));
    if w < 24 || h < 24 {
        return Ok(());
    }
    let inner: Vec<SceneObject<'_>> = hidden.iter().map(|&i| objects[i].clone()).collect();
    let sub = RenderOptions {
        width: w,
        height: h,
        inset_hidden: false,
        background: [255, 255, 255, 255],
        ..opts.clone()
    };
    let (img, _) = render_with_labels(&inner, &sub)?;
    let x0 = i64::from(opts.width - w) - 8;
    let y0 = i64::from(opts.height - h) - 8;
    for y in 0..h {
        for x in 0..w {
            if let Some(p) = img.pixel(x, y) {
                image.blend(
                    x0 + i64::from(x),
                    y0 + i64::from(y),
                    [p[0], p[1], p[2]],
                    f32::from(p[3]) / 255.0,
                );
            }
        }
    }
    // Frame and title.
    let c = [60, 60, 66];
    for x in -1..=i64::from(w) {
        image.blend(x0 + x, y0 - 1, c, 1.0);
        image.blend(x0 + x, y0 + i64::from(h), c, 1.0);
    }
    for y in -1..=i64::from(h) {
        image.blend(x0 - 1, y0 + y, c, 1.0);
        image.blend(x0 + i64::from(w), y0 + y, c, 1.0);
    }
    let s = font::label_scale(opts.width, opts.height).div_ceil(2);
    font::draw_text(image, "inside", x0 + 4, y0 + 4, s, [28, 28, 32]);
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use tessera_mesh::Mesh;

    fn cube(lo: f64, hi: f64) -> Mesh {
        let mut m = tessera_mesh::demo::cube(hi - lo);
        let b = m.bbox().min;
        for p in &mut m.positions {
            for k in 0..3 {
                p[k] += lo - b[k];
            }
        }
        m
    }

    #[test]
    fn hidden_pieces_get_no_label_and_an_inset() {
        // The bugs: labels of hidden back pieces were painted over front pieces, and the inner
        // ball of a sphere cut could not be seen.
        let outer = cube(0.0, 30.0);
        let inner = cube(10.0, 20.0);
        let objects = [
            SceneObject::new(&outer, [200, 200, 200]).with_label("1"),
            SceneObject::new(&inner, [20, 40, 220]).with_label("2"),
        ];
        let opts = RenderOptions {
            width: 300,
            height: 240,
            labels: true,
            ..Default::default()
        };
        let (img, placed) = render_with_labels(&objects, &opts).unwrap();
        assert_eq!(placed.len(), 1);
        assert_eq!(placed[0].text, "1");
        // The inset (bottom-right third) shows the inner cube's blue.
        let blue = (200..300u32)
            .flat_map(|x| (160..240u32).map(move |y| (x, y)))
            .filter(|&(x, y)| {
                let p = img.pixel(x, y).unwrap();
                p[2] > 120 && p[0] < 90
            })
            .count();
        assert!(blue > 50, "{blue} blue pixels in the inset");
        // Without the inset nothing blue is drawn at all.
        let plain = render(
            &objects,
            &RenderOptions {
                inset_hidden: false,
                ..opts
            },
        )
        .unwrap();
        assert!(plain.rgba.chunks(4).all(|p| !(p[2] > 120 && p[0] < 90)));
    }

    #[test]
    fn hidden_marks_get_no_inset() {
        let outer = cube(0.0, 30.0);
        let inner = cube(10.0, 20.0);
        let objects = [
            SceneObject::new(&outer, [200, 200, 200]).with_label("1"),
            SceneObject::new(&inner, [20, 40, 220]).as_mark(),
        ];
        let opts = RenderOptions {
            width: 300,
            height: 240,
            labels: true,
            ..Default::default()
        };
        let with_mark = render(&objects, &opts).unwrap();
        let alone = render(&objects[..1], &opts).unwrap();
        assert_eq!(with_mark.rgba, alone.rgba);
    }

    #[test]
    fn black_pieces_keep_visible_facets() {
        // The bug: black pieces rendered as flat silhouettes.
        let m = cube(0.0, 10.0);
        let objects = [SceneObject::new(&m, [20, 20, 20])];
        let opts = RenderOptions {
            width: 200,
            height: 200,
            outlines: false,
            ..Default::default()
        };
        let img = render(&objects, &opts).unwrap();
        let mut levels: Vec<u8> = img
            .rgba
            .chunks(4)
            .filter(|p| p[..3] != opts.background[..3])
            .map(|p| p[0])
            .collect();
        levels.sort_unstable();
        levels.dedup();
        let (lo, hi) = (levels[0], *levels.last().unwrap());
        assert!(hi - lo >= 25, "faces of a black cube span {lo}..{hi}");
    }
}
