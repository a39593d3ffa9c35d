//! The scene: the objects to draw ([`SceneObject`]: a mesh, its colour, label, draw-time
//! offset and whether it is a closed solid) and [`validate_scene`], which checks them before
//! anything is drawn. Validation is O(V + T), in parallel chunks.

use crate::RenderError;

/// One mesh to draw, with its colour, optional label and draw-time translation.
#[derive(Clone, Debug, PartialEq)]
pub struct SceneObject<'a> {
    /// The mesh (counter-clockwise triangles; open meshes are drawn two-sided).
    pub mesh: &'a tessera_mesh::Mesh,
    /// Base colour (sRGB).
    pub color: [u8; 3],
    /// Text drawn at the object's projected centre when the render options' `labels` is on
    /// (typically the piece number).
    pub label: Option<String>,
    /// Translation applied at draw time (exploded views), in model units.
    pub offset: [f64; 3],
    /// A mark on other objects (an assembly sheet's connector rings): drawn where it shows,
    /// never put in the inset of hidden objects.
    pub mark: bool,
    /// The mesh is a closed solid facing outward (every edge on two triangles, in opposite
    /// directions, positive volume): its back faces can never be seen, so they are skipped
    /// (about half the rasterizing work). The picture is the same, but for ties at the
    /// silhouette, which go to the front face. Leave it off for open or unchecked meshes:
    /// their insides show through holes.
    pub closed: bool,
}

impl<'a> SceneObject<'a> {
    /// An object with no label and no offset.
    pub fn new(mesh: &'a tessera_mesh::Mesh, color: [u8; 3]) -> Self {
        SceneObject {
            mesh,
            color,
            label: None,
            offset: [0.0; 3],
            mark: false,
            closed: false,
        }
    }

    /// Declares the mesh a closed, outward-facing solid (see [`SceneObject::closed`]).
    pub fn with_closed(mut self, closed: bool) -> Self {
        self.closed = closed;
        self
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

    /// The same object as a mark (see [`SceneObject::mark`]).
    pub fn as_mark(mut self) -> Self {
        self.mark = true;
        self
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
