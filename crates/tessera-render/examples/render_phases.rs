//! Times each phase of `render` (camera fit, rasterize, shade, downsample) on a 1M-triangle
//! sphere: `cargo run --release -p tessera-render --example render_phases [SS] [closed]`
//! (`closed`: the sphere is declared a closed solid, so back faces are skipped).
use std::time::Instant;

use tessera_render::view::Camera;
use tessera_render::{raster, shade, RenderOptions, SceneObject};

#[path = "../tests/common/mod.rs"]
mod common;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let ss: u32 = std::env::args()
        .nth(1)
        .and_then(|s| s.parse().ok())
        .unwrap_or(2);
    let sphere = common::uv_sphere([0.0; 3], 50.0, 1000, 501);
    let closed = std::env::args().nth(2).as_deref() == Some("closed");
    let objects = [SceneObject::new(&sphere, [52, 152, 219]).with_closed(closed)];
    let outlines = std::env::args().nth(3).as_deref() != Some("no-outlines");
    let opts = RenderOptions {
        supersample: ss,
        outlines,
        ..Default::default()
    };
    let mut best = [f64::INFINITY; 4];
    for _ in 0..5 {
        let t = Instant::now();
        let camera = Camera::new(opts.view)?;
        let fit = camera.fit(&objects, opts.width * ss, opts.height * ss)?;
        let t1 = t.elapsed().as_secs_f64();
        let buffers = raster::rasterize(&objects, &fit);
        let t2 = t.elapsed().as_secs_f64();
        let samples = shade::resolve(&objects, &buffers, &opts);
        let t3 = t.elapsed().as_secs_f64();
        let img = shade::downsample(&samples, buffers.width, buffers.height, ss);
        let t4 = t.elapsed().as_secs_f64();
        std::hint::black_box(img);
        for (b, v) in best.iter_mut().zip([t1, t2 - t1, t3 - t2, t4 - t3]) {
            *b = b.min(v);
        }
    }
    println!(
        "ss{ss}{}: fit {:.1} ms, rasterize {:.1} ms, shade {:.1} ms, downsample {:.1} ms",
        if closed { " closed" } else { "" },
        best[0] * 1e3,
        best[1] * 1e3,
        best[2] * 1e3,
        best[3] * 1e3
    );
    Ok(())
}
