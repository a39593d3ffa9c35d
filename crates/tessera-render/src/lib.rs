//! # tessera-render
//!
//! Tessera's preview renderer: a software z-buffer rasterizer (no GPU) that turns a scene of
//! coloured meshes — the cut, painted pieces of a product, assembled or exploded — into an RGBA
//! image and encodes it as PNG. It sits at the end of Tessera's pipeline
//! (**load → repair → segment → paint → arrange → export / preview**).
//!
//! The pipeline of one [`render`] call:
//!
//! 1. **Validate** the options and the scene (sizes, finite coordinates, indices in range).
//! 2. **Camera** ([`view`]): an orthographic camera looking from the [`View`]'s direction
//!    (Z up, the 3D-printing build direction), fitted to the projected scene with a margin.
//! 3. **Rasterize** ([`raster`]): triangles are set up in fixed point, binned into horizontal
//!    bands and filled band-parallel into a depth buffer and a triangle-id buffer (watertight
//!    top-left fill rule, deterministic).
//! 4. **Shade and outline** ([`shade`]): flat, two-sided Lambert shading (headlight + key light +
//!    ambient), then silhouette, piece-boundary and crease lines found by comparing neighbouring
//!    pixels' depth, object and normal; box-filtered down when supersampling.
//! 5. **Labels** ([`labels`], [`font`]): each labelled object that can be seen gets its text (its
//!    piece number) at the centre of its visible pixels, in a built-in 5×7 bitmap font on a
//!    white rounded box; boxes never overlap (moved ones get a leader line). Objects hidden
//!    behind others are drawn alone in a framed inset ("inside").
//! 6. **Encode** ([`image`]): [`Image::encode_png`] / [`Image::write_png`].
//!
//! Output is deterministic: the same scene and options give the same bytes, whatever the number
//! of threads.
//!
//! ```
//! use tessera_mesh::Mesh;
//! use tessera_render::{render, RenderOptions, SceneObject, View};
//!
//! let tetra = Mesh::new(
//!     vec![[0.0, 0.0, 0.0], [10.0, 0.0, 0.0], [0.0, 10.0, 0.0], [0.0, 0.0, 10.0]],
//!     vec![[0, 2, 1], [0, 1, 3], [1, 2, 3], [0, 3, 2]],
//! );
//! let objects = [SceneObject::new(&tetra, [230, 90, 40]).with_label("1")];
//! let opts = RenderOptions { width: 320, height: 240, view: View::Iso, labels: true, ..Default::default() };
//! let image = render(&objects, &opts)?;
//! assert_eq!((image.width, image.height), (320, 240));
//! let png = image.encode_png()?;
//! assert_eq!(&png[1..4], b"PNG");
//! # Ok::<(), tessera_render::RenderError>(())
//! ```

pub mod draw;
pub mod font;
pub mod image;
pub mod labels;
pub mod options;
pub mod raster;
pub mod scene;
pub mod shade;
pub mod view;

pub use draw::{render, render_with_labels};
pub use image::Image;
pub use labels::PlacedLabel;
pub use options::{RenderOptions, MAX_SAMPLES, MAX_SIDE};
pub use scene::SceneObject;
pub use view::{parse_view, View};

/// Errors of the render crate.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum RenderError {
    /// The requested image has no pixels. How to fix: ask for a width and height of at least 1.
    #[error("image size {width}x{height} is empty: width and height must be at least 1 px")]
    ZeroSize {
        /// Requested width.
        width: u32,
        /// Requested height.
        height: u32,
    },
    /// The requested image is wider or taller than [`MAX_SIDE`]. How to fix: ask for a smaller
    /// image.
    #[error("image size {width}x{height} is too large: each side must be at most {max} px")]
    TooLarge {
        /// Requested width.
        width: u32,
        /// Requested height.
        height: u32,
        /// The limit, [`MAX_SIDE`].
        max: u32,
    },
    /// Width × height × supersample² exceeds [`MAX_SAMPLES`] (the buffers would not fit in
    /// memory). How to fix: lower the size or the supersampling.
    #[error(
        "{width}x{height} at supersample {supersample} needs {samples} samples, more than the \
         limit {max}: lower the size or the supersampling"
    )]
    TooManySamples {
        /// Requested width.
        width: u32,
        /// Requested height.
        height: u32,
        /// Requested supersampling factor.
        supersample: u32,
        /// Samples that would be needed.
        samples: u64,
        /// The limit, [`MAX_SAMPLES`].
        max: u64,
    },
    /// The supersampling factor is not 1, 2, 3 or 4. How to fix: use 1 (fast) or 2 (smooth).
    #[error("supersample must be 1, 2, 3 or 4, not {0}")]
    BadSupersample(u32),
    /// There is nothing to draw: no objects, or none with a triangle. How to fix: pass at least
    /// one non-empty mesh.
    #[error("nothing to render: the scene has no triangles")]
    EmptyScene,
    /// A vertex coordinate is NaN or infinite. How to fix: the mesh is corrupt; validate or
    /// repair it before rendering.
    #[error("object {object}: vertex {vertex} has a non-finite coordinate {position:?}")]
    NonFinite {
        /// Index of the object in the scene.
        object: usize,
        /// Index of the vertex in the object's mesh.
        vertex: usize,
        /// The offending position.
        position: [f64; 3],
    },
    /// An object's draw offset is NaN or infinite. How to fix: compute the layout again; an
    /// exploded view divided by zero somewhere.
    #[error("object {object}: offset {offset:?} is not finite")]
    NonFiniteOffset {
        /// Index of the object in the scene.
        object: usize,
        /// The offending offset.
        offset: [f64; 3],
    },
    /// A triangle refers to a vertex that does not exist. How to fix: the mesh is corrupt;
    /// `Mesh::validate` reports the same problem.
    #[error(
        "object {object}: triangle {triangle} refers to vertex {index} but the mesh has \
         {vertices} vertices"
    )]
    BadIndex {
        /// Index of the object in the scene.
        object: usize,
        /// Index of the triangle in the object's mesh.
        triangle: usize,
        /// The out-of-range vertex index.
        index: u32,
        /// Number of vertices in the mesh.
        vertices: usize,
    },
    /// The scene's projected extent overflows (coordinates near ±1e308). How to fix: the mesh
    /// is in absurd units; scale it.
    #[error("the scene's extent is not finite after projection: coordinates are too large")]
    UnboundedScene,
    /// A custom view has a non-finite angle. How to fix: give finite degrees.
    #[error("view angles must be finite, got azimuth {azimuth_deg} and elevation {elevation_deg}")]
    BadAngles {
        /// Azimuth in degrees.
        azimuth_deg: f64,
        /// Elevation in degrees.
        elevation_deg: f64,
    },
    /// [`parse_view`] did not recognise the text. How to fix: use one of the listed names or
    /// `AZIMUTH,ELEVATION` in degrees.
    #[error(
        "unknown view {0:?}: expected iso, front, back, top, bottom, left, right, side, or \
         AZIMUTH,ELEVATION in degrees (e.g. \"-45,35\")"
    )]
    UnknownView(String),
    /// An [`Image`]'s pixel buffer does not have width × height × 4 bytes. How to fix: build
    /// images with [`Image::new`] or keep `rgba` in step with the size.
    #[error("image buffer holds {len} bytes but {width}x{height} RGBA needs {expected}")]
    BadImageBuffer {
        /// Image width.
        width: u32,
        /// Image height.
        height: u32,
        /// Actual buffer length.
        len: usize,
        /// Expected buffer length.
        expected: u64,
    },
    /// The PNG encoder failed, usually because the writer failed (disk full, broken pipe).
    #[error("PNG encoding failed: {0}")]
    Png(String),
}
