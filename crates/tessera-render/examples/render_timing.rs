//! Times `render` on a 1M-triangle sphere: `cargo run --release -p tessera-render --example render_timing`.
use std::time::Instant;

use tessera_render::{render, RenderOptions, SceneObject};

#[path = "../tests/common/mod.rs"]
mod common;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let sphere = common::uv_sphere([0.0; 3], 50.0, 1000, 501);
    let bands: Vec<_> = (0..8)
        .map(|k| common::sphere_band([0.0; 3], 50.0, 1000, 501, k * 501 / 8, (k + 1) * 501 / 8))
        .collect();
    let one = [SceneObject::new(&sphere, [52, 152, 219])];
    let exploded: Vec<_> = bands
        .iter()
        .enumerate()
        .map(|(k, m)| {
            SceneObject::new(m, common::PALETTE[k % 6]).with_offset([0.0, 0.0, -(k as f64) * 8.0])
        })
        .collect();
    let only: Option<String> = std::env::args().nth(1);
    for (name, objs) in [("sphere", &one[..]), ("bands8", &exploded[..])] {
        for ss in [1, 2] {
            if only.as_deref().is_some_and(|o| o != format!("{name}{ss}")) {
                continue;
            }
            let opts = RenderOptions {
                supersample: ss,
                ..Default::default()
            };
            let mut best = f64::INFINITY;
            for _ in 0..5 {
                let t = Instant::now();
                let img = render(objs, &opts)?;
                std::hint::black_box(img);
                best = best.min(t.elapsed().as_secs_f64());
            }
            println!("{name} ss{ss}: best of 5 {:.1} ms", best * 1e3);
        }
    }
    Ok(())
}
