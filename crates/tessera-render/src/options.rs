//! How to render: [`RenderOptions`] (size, view, outlines, labels, background,
//! supersampling, the inset) and the limits every picture is checked against.

use crate::view::{Camera, View};
use crate::RenderError;

/// Largest accepted image side, in pixels.
pub const MAX_SIDE: u32 = 16384;

/// Largest accepted number of samples (width × height × supersample²); the buffers take about
/// 12 bytes per sample.
pub const MAX_SAMPLES: u64 = 1 << 28;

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
    /// Objects hidden entirely behind others (an inner ball, a core) are drawn again, alone,
    /// in an inset in the bottom-right corner, framed and titled "inside".
    pub inset_hidden: bool,
}

impl Default for RenderOptions {
    /// 1024×768, iso view, outlines on, labels off, a light warm-grey background, no
    /// supersampling, hidden objects in an inset.
    fn default() -> Self {
        RenderOptions {
            width: 1024,
            height: 768,
            view: View::Iso,
            outlines: true,
            labels: false,
            background: [246, 246, 244, 255],
            supersample: 1,
            inset_hidden: true,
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
