//! Writes sample previews to a folder: `cargo run -p tessera-render --example gallery -- DIR`.
use std::path::PathBuf;

use tessera_render::{render, RenderOptions, SceneObject, View};

#[path = "../tests/common/mod.rs"]
mod common;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let dir = PathBuf::from(
        std::env::args()
            .nth(1)
            .unwrap_or_else(|| "render-samples".into()),
    );
    std::fs::create_dir_all(&dir)?;

    // Three coloured boxes and a sphere cut into five colour bands.
    let boxes = [
        common::cuboid([-70.0, -20.0, 0.0], [30.0, 30.0, 30.0]),
        common::cuboid([-70.0, 20.0, 0.0], [30.0, 20.0, 50.0]),
        common::cuboid([-30.0, 25.0, 0.0], [20.0, 20.0, 20.0]),
    ];
    let (segs, rings) = (96, 48);
    let cuts = [0, 10, 19, 29, 38, 48];
    let bands: Vec<_> = cuts
        .windows(2)
        .map(|c| common::sphere_band([20.0, 0.0, 30.0], 30.0, segs, rings, c[0], c[1]))
        .collect();
    let mut scene: Vec<SceneObject> = Vec::new();
    for (k, m) in boxes.iter().enumerate() {
        scene.push(
            SceneObject::new(m, common::PALETTE[(k + 3) % 6]).with_label(format!("{}", k + 1)),
        );
    }
    for (k, m) in bands.iter().enumerate() {
        scene.push(SceneObject::new(m, common::PALETTE[k % 6]).with_label(format!("{}", k + 4)));
    }
    let views = [
        ("iso", View::Iso),
        ("front", View::Front),
        ("top", View::Top),
        ("right", View::Right),
    ];
    for (name, view) in views {
        let opts = RenderOptions {
            view,
            ..Default::default()
        };
        let img = render(&scene, &opts)?;
        std::fs::write(dir.join(format!("scene-{name}.png")), img.encode_png()?)?;
    }
    let smooth = RenderOptions {
        supersample: 2,
        ..Default::default()
    };
    std::fs::write(
        dir.join("scene-iso-ss2.png"),
        render(&scene, &smooth)?.encode_png()?,
    )?;

    // Assembly sheet: the banded sphere exploded along Z with piece numbers.
    let exploded: Vec<SceneObject> = bands
        .iter()
        .enumerate()
        .map(|(k, m)| {
            SceneObject::new(m, common::PALETTE[k % 6])
                .with_offset([0.0, 0.0, -(k as f64) * 12.0])
                .with_label(format!("#{}", k + 1))
        })
        .collect();
    for ss in [1, 2] {
        let opts = RenderOptions {
            labels: true,
            supersample: ss,
            ..Default::default()
        };
        let img = render(&exploded, &opts)?;
        std::fs::write(dir.join(format!("assembly-ss{ss}.png")), img.encode_png()?)?;
    }

    // A dense (1M-triangle) sphere cut into eight bands, exploded, with numbers.
    let dense: Vec<_> = (0..8)
        .map(|k| common::sphere_band([0.0; 3], 50.0, 1000, 501, k * 501 / 8, (k + 1) * 501 / 8))
        .collect();
    let dense_scene: Vec<SceneObject> = dense
        .iter()
        .enumerate()
        .map(|(k, m)| {
            SceneObject::new(m, common::PALETTE[k % 6])
                .with_offset([0.0, 0.0, -(k as f64) * 8.0])
                .with_label(format!("{}", k + 1))
        })
        .collect();
    let opts = RenderOptions {
        labels: true,
        view: View::Custom {
            azimuth_deg: -60.0,
            elevation_deg: 20.0,
        },
        ..Default::default()
    };
    std::fs::write(
        dir.join("dense-bands.png"),
        render(&dense_scene, &opts)?.encode_png()?,
    )?;

    // A real model, if the shared corpus is beside the repository: 3DBenchy, painted in three
    // height bands (hull, cabin, chimney) as if cut, assembled and exploded.
    let benchy = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../../shared/corpus/3DBenchy.stl"
    );
    if let Ok(bytes) = std::fs::read(benchy) {
        let soup = read_binary_stl(&bytes).ok_or("3DBenchy.stl is not a binary STL")?;
        let bb = soup.bbox();
        let cuts = [
            bb.min[2] + 0.3 * (bb.max[2] - bb.min[2]),
            bb.min[2] + 0.75 * (bb.max[2] - bb.min[2]),
        ];
        let mut parts: Vec<Vec<usize>> = vec![Vec::new(); 3];
        for t in 0..soup.triangles.len() {
            let z = soup.corners(t).iter().map(|p| p[2]).sum::<f64>() / 3.0;
            parts[cuts.iter().filter(|c| z > **c).count()].push(t);
        }
        let meshes: Vec<_> = parts.iter().map(|p| soup.submesh(p)).collect();
        for (name, gap) in [("benchy-assembled", 0.0), ("benchy-exploded", 12.0)] {
            let scene: Vec<SceneObject> = meshes
                .iter()
                .enumerate()
                .map(|(k, m)| {
                    SceneObject::new(m, common::PALETTE[[3, 0, 1][k]])
                        .with_offset([0.0, 0.0, k as f64 * gap])
                        .with_label(format!("{}", k + 1))
                })
                .collect();
            let opts = RenderOptions {
                supersample: 2,
                labels: gap > 0.0,
                ..Default::default()
            };
            std::fs::write(
                dir.join(format!("{name}.png")),
                render(&scene, &opts)?.encode_png()?,
            )?;
        }
    }
    Ok(())
}

/// A binary STL as an unwelded triangle soup (enough for a preview).
fn read_binary_stl(b: &[u8]) -> Option<tessera_mesh::Mesh> {
    let n = u32::from_le_bytes(b.get(80..84)?.try_into().ok()?) as usize;
    let mut positions = Vec::with_capacity(n * 3);
    for t in 0..n {
        let rec = b.get(84 + t * 50..84 + t * 50 + 50)?;
        for v in 0..3 {
            let f = |k: usize| {
                let o = 12 + v * 12 + k * 4;
                f64::from(f32::from_le_bytes([
                    rec[o],
                    rec[o + 1],
                    rec[o + 2],
                    rec[o + 3],
                ]))
            };
            positions.push([f(0), f(1), f(2)]);
        }
    }
    let triangles = (0..n as u32)
        .map(|t| [3 * t, 3 * t + 1, 3 * t + 2])
        .collect();
    Some(tessera_mesh::Mesh::new(positions, triangles))
}
