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
    /// Exploded view: mark each connector on its caps and draw the pins beside their pieces
    /// (see [`crate::marks`]).
    pub connectors: bool,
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
            connectors: false,
        }
    }
    /// The assembly sheet (`assembly.png`): exploded by `gap` (at least 1 mm), numbered, with
    /// the connectors marked and the pins beside their pieces.
    pub fn assembly(gap: f64) -> Self {
        PreviewOptions {
            exploded: true,
            labels: true,
            gap: gap.max(1.0),
            connectors: true,
            ..Self::layout()
        }
    }
}

/// Draws the product: its layout, or the exploded assembly sheet.
pub fn preview(prod: &Product, o: &PreviewOptions) -> Result<tessera_render::Image, PipelineError> {
    // Each piece is drawn from the mesh it already is, moved at draw time; only a placement
    // that rotates gets a moved copy.
    let moved: Vec<Option<Mesh>>;
    let mut scene: Vec<(&Mesh, [f64; 3])> = Vec::with_capacity(prod.cut.pieces.len());
    // connector rings: (mesh, offset), drawn after the pieces in the marking colour
    let mut rings: Vec<(Mesh, [f64; 3])> = Vec::new();
    if o.exploded {
        let items = layout_pieces(&prod.cut.pieces, &prod.assignments);
        let mut placements = exploded(&items, o.gap);
        if o.connectors && !prod.connectors.connectors.is_empty() {
            let m = crate::marks::marks(&prod.connectors, &prod.cut.pieces, o.gap);
            // a pin beside its first piece: that piece's place, moved out of the holes
            let first: Vec<(usize, usize)> = prod
                .connectors
                .connectors
                .iter()
                .filter_map(|c| c.pin.map(|(p, _)| (p as usize, c.pieces[0] as usize)))
                .collect();
            for (pin, shift) in &m.pins {
                let Some(&(_, host)) = first.iter().find(|(p, _)| p == pin) else {
                    continue;
                };
                if let (Some(h), true) = (placements.get(host).cloned(), *pin < placements.len()) {
                    let mut pl = h;
                    for (k, s) in shift.iter().enumerate() {
                        pl.transform[k][3] += s;
                    }
                    placements[*pin] = pl;
                }
            }
            for (mesh, piece) in m.rings {
                if let Some(pl) = placements.get(piece) {
                    if is_translation(pl) {
                        rings.push((mesh, pl.translation()));
                    } else {
                        rings.push((apply(&mesh, pl), [0.0; 3]));
                    }
                }
            }
        }
        moved = prod
            .cut
            .pieces
            .iter()
            .zip(&placements)
            .map(|(p, pl)| (!is_translation(pl)).then(|| apply(&p.mesh, pl)))
            .collect();
        for ((p, pl), m) in prod.cut.pieces.iter().zip(&placements).zip(&moved) {
            scene.push(match m {
                Some(m) => (m, [0.0; 3]),
                None => (&p.mesh, pl.translation()),
            });
        }
    } else if prod.layout.plates.len() > 1 {
        // Plates side by side, as the 3MF places them, instead of stacked on one another.
        for (m, pl) in prod.placed.iter().zip(&prod.layout.placements) {
            let bed = prod.layout.plates[pl.plate].bed;
            let origin = tessera_io::threemf::plate_origin(pl.plate, [bed[0], bed[1]]);
            scene.push((m, origin));
        }
    } else {
        scene.extend(prod.placed.iter().map(|m| (m, [0.0; 3])));
    }
    let mut objects: Vec<tessera_render::SceneObject> = scene
        .iter()
        .zip(&prod.assignments)
        .enumerate()
        .map(|(i, (&(m, offset), a))| {
            tessera_render::SceneObject::new(m, a.rgb)
                .with_label(format!("{}", i + 1))
                .with_offset(offset)
        })
        .collect();
    objects.extend(rings.iter().map(|(m, offset)| {
        tessera_render::SceneObject::new(m, crate::marks::MARK_RGB)
            .with_offset(*offset)
            .as_mark()
    }));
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

/// True when `pl` only moves (its rotation is the identity), so it can be drawn as an offset.
fn is_translation(pl: &tessera_design::layout::Placement) -> bool {
    pl.rotation() == [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]
}

/// Writes a PNG atomically.
pub fn write_png(path: &std::path::Path, img: &tessera_render::Image) -> Result<(), PipelineError> {
    let bytes = img.encode_png()?;
    crate::write::write_bytes(path, &bytes)
}
