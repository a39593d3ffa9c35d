//! The preview stage: the product drawn by tessera-render, in its layout or exploded with
//! piece numbers (the assembly sheet).

use crate::{PipelineError, Product};
use tessera_design::layout::{apply, exploded, layout_pieces};
use tessera_mesh::Mesh;

/// Preview options.
#[derive(Clone, Copy, Debug)]
pub struct PreviewOptions {
    /// View.
    pub view: tessera_render::View,
    /// Image size.
    pub size: (u32, u32),
    /// Draw the exploded view (with piece numbers) instead of the layout.
    pub exploded: bool,
    /// Draw piece numbers.
    pub labels: bool,
    /// Gap between exploded pieces (mm).
    pub gap: f64,
}

impl PreviewOptions {
    /// The layout preview (`preview.png`): iso view, 1024 × 768.
    pub fn layout() -> Self {
        PreviewOptions {
            view: tessera_render::View::Iso,
            size: (1024, 768),
            exploded: false,
            labels: false,
            gap: 1.0,
        }
    }
    /// The assembly sheet (`assembly.png`): exploded by `gap` (at least 1 mm), numbered.
    pub fn assembly(gap: f64) -> Self {
        PreviewOptions {
            exploded: true,
            labels: true,
            gap: gap.max(1.0),
            ..Self::layout()
        }
    }
}

/// Draws the product: its layout, or the exploded assembly sheet.
pub fn preview(prod: &Product, o: &PreviewOptions) -> Result<tessera_render::Image, PipelineError> {
    let meshes: Vec<Mesh> = if o.exploded {
        let items = layout_pieces(&prod.cut.pieces, &prod.assignments);
        let placements = exploded(&items, o.gap);
        prod.cut
            .pieces
            .iter()
            .zip(&placements)
            .map(|(p, pl)| apply(&p.mesh, pl))
            .collect()
    } else if prod.layout.plates.len() > 1 {
        // Plates side by side, as the 3MF places them, instead of stacked on one another.
        prod.placed
            .iter()
            .zip(&prod.layout.placements)
            .map(|(m, pl)| {
                let bed = prod.layout.plates[pl.plate].bed;
                let mut m = m.clone();
                m.translate(tessera_io::threemf::plate_origin(
                    pl.plate,
                    [bed[0], bed[1]],
                ));
                m
            })
            .collect()
    } else {
        prod.placed.clone()
    };
    let objects: Vec<tessera_render::SceneObject> = meshes
        .iter()
        .zip(&prod.assignments)
        .enumerate()
        .map(|(i, (m, a))| {
            tessera_render::SceneObject::new(m, a.rgb).with_label(format!("{}", i + 1))
        })
        .collect();
    let opts = tessera_render::RenderOptions {
        width: o.size.0,
        height: o.size.1,
        view: o.view,
        labels: o.labels,
        supersample: 2,
        ..Default::default()
    };
    Ok(tessera_render::render(&objects, &opts)?)
}

/// Writes a PNG atomically.
pub fn write_png(path: &std::path::Path, img: &tessera_render::Image) -> Result<(), PipelineError> {
    let bytes = img.encode_png()?;
    crate::write::write_bytes(path, &bytes)
}
