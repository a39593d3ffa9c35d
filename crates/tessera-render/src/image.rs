//! The RGBA [`Image`] and its PNG encoding (8-bit RGBA, deterministic bytes).
//!
//! Encoding is O(W·H). Writing the file to disk (atomically) is the caller's job.

use crate::RenderError;

/// An 8-bit RGBA image, row-major from the top-left, not premultiplied.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Image {
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// `width × height × 4` bytes.
    pub rgba: Vec<u8>,
}

impl Image {
    /// An image filled with one colour.
    pub fn new(width: u32, height: u32, fill: [u8; 4]) -> Image {
        let n = (width as usize) * (height as usize);
        let mut rgba = Vec::with_capacity(n * 4);
        for _ in 0..n {
            rgba.extend_from_slice(&fill);
        }
        Image {
            width,
            height,
            rgba,
        }
    }

    /// The pixel at (x, y), or `None` outside the image (or if the buffer is too short).
    pub fn pixel(&self, x: u32, y: u32) -> Option<[u8; 4]> {
        if x >= self.width || y >= self.height {
            return None;
        }
        let i = ((y as usize) * (self.width as usize) + x as usize) * 4;
        let p = self.rgba.get(i..i + 4)?;
        Some([p[0], p[1], p[2], p[3]])
    }

    /// Blends `color` over the pixel at (x, y) with opacity `alpha` (0..=1); ignores pixels
    /// outside the image.
    pub fn blend(&mut self, x: i64, y: i64, color: [u8; 3], alpha: f32) {
        if x < 0 || y < 0 || x >= i64::from(self.width) || y >= i64::from(self.height) {
            return;
        }
        let i = ((y as usize) * (self.width as usize) + x as usize) * 4;
        let Some(p) = self.rgba.get_mut(i..i + 4) else {
            return;
        };
        let a = alpha.clamp(0.0, 1.0);
        let dst_a = f32::from(p[3]) / 255.0;
        let out_a = a + dst_a * (1.0 - a);
        if out_a <= 0.0 {
            return;
        }
        for k in 0..3 {
            let v = (f32::from(color[k]) * a + f32::from(p[k]) * dst_a * (1.0 - a)) / out_a;
            p[k] = v.round().clamp(0.0, 255.0) as u8;
        }
        p[3] = (out_a * 255.0).round().clamp(0.0, 255.0) as u8;
    }

    fn check(&self) -> Result<(), RenderError> {
        let expected = u64::from(self.width) * u64::from(self.height) * 4;
        if self.width == 0 || self.height == 0 {
            return Err(RenderError::ZeroSize {
                width: self.width,
                height: self.height,
            });
        }
        if self.rgba.len() as u64 != expected {
            return Err(RenderError::BadImageBuffer {
                width: self.width,
                height: self.height,
                len: self.rgba.len(),
                expected,
            });
        }
        Ok(())
    }

    /// Writes the image as an 8-bit RGBA PNG.
    pub fn write_png(&self, w: impl std::io::Write) -> Result<(), RenderError> {
        self.check()?;
        let png_err = |e: png::EncodingError| RenderError::Png(e.to_string());
        let mut enc = png::Encoder::new(w, self.width, self.height);
        enc.set_color(png::ColorType::Rgba);
        enc.set_depth(png::BitDepth::Eight);
        enc.set_compression(png::Compression::Fast);
        let mut writer = enc.write_header().map_err(png_err)?;
        writer.write_image_data(&self.rgba).map_err(png_err)?;
        writer.finish().map_err(png_err)
    }

    /// The image as PNG bytes.
    ///
    /// ```
    /// let img = tessera_render::Image::new(4, 3, [255, 0, 0, 255]);
    /// let bytes = img.encode_png()?;
    /// assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n");
    /// # Ok::<(), tessera_render::RenderError>(())
    /// ```
    pub fn encode_png(&self) -> Result<Vec<u8>, RenderError> {
        let mut out = Vec::new();
        self.write_png(&mut out)?;
        Ok(out)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bad_buffers_are_errors() {
        let mut img = Image::new(3, 2, [0; 4]);
        img.rgba.pop();
        assert_eq!(
            img.encode_png(),
            Err(RenderError::BadImageBuffer {
                width: 3,
                height: 2,
                len: 23,
                expected: 24
            })
        );
        let empty = Image::new(0, 5, [0; 4]);
        assert!(matches!(
            empty.encode_png(),
            Err(RenderError::ZeroSize { .. })
        ));
    }

    #[test]
    fn blend_composites_over() {
        let mut img = Image::new(2, 1, [0, 0, 0, 255]);
        img.blend(0, 0, [255, 255, 255], 0.5);
        img.blend(-1, 0, [255, 255, 255], 1.0);
        img.blend(9, 0, [255, 255, 255], 1.0);
        assert_eq!(img.pixel(0, 0), Some([128, 128, 128, 255]));
        assert_eq!(img.pixel(1, 0), Some([0, 0, 0, 255]));
        assert_eq!(img.pixel(2, 0), None);
    }

    #[test]
    fn writer_errors_are_reported() {
        struct Broken;
        impl std::io::Write for Broken {
            fn write(&mut self, _: &[u8]) -> std::io::Result<usize> {
                Err(std::io::Error::other("disk full"))
            }
            fn flush(&mut self) -> std::io::Result<()> {
                Ok(())
            }
        }
        let img = Image::new(2, 2, [1, 2, 3, 4]);
        assert!(matches!(img.write_png(Broken), Err(RenderError::Png(_))));
    }
}
