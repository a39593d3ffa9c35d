//! Render speed on a 1M-triangle UV sphere (and a cut, exploded 8-piece version) at 1024×768.
use criterion::{criterion_group, criterion_main, Criterion};
use tessera_render::{render, RenderOptions, SceneObject};

#[path = "../tests/common/mod.rs"]
mod common;

fn bench(c: &mut Criterion) {
    // 2 · 1000 · (501 − 1) = 1,000,000 triangles.
    let sphere = common::uv_sphere([0.0; 3], 50.0, 1000, 501);
    assert_eq!(sphere.triangles.len(), 1_000_000);
    let bands: Vec<_> = (0..8)
        .map(|k| common::sphere_band([0.0; 3], 50.0, 1000, 501, k * 501 / 8, (k + 1) * 501 / 8))
        .collect();
    let mut g = c.benchmark_group("render_1m_1024x768");
    g.sample_size(10);
    let opts = RenderOptions::default();
    let one = [SceneObject::new(&sphere, [52, 152, 219])];
    g.bench_function("sphere_iso_outlines", |b| {
        b.iter(|| render(&one, &opts).map(|i| i.rgba.len()))
    });
    let ss2 = RenderOptions {
        supersample: 2,
        ..RenderOptions::default()
    };
    g.bench_function("sphere_iso_supersample2", |b| {
        b.iter(|| render(&one, &ss2).map(|i| i.rgba.len()))
    });
    let exploded: Vec<_> = bands
        .iter()
        .enumerate()
        .map(|(k, m)| {
            SceneObject::new(m, common::PALETTE[k % common::PALETTE.len()])
                .with_offset([0.0, 0.0, -(k as f64) * 8.0])
                .with_label(format!("{}", k + 1))
        })
        .collect();
    let labelled = RenderOptions {
        labels: true,
        ..RenderOptions::default()
    };
    g.bench_function("bands8_exploded_labels", |b| {
        b.iter(|| render(&exploded, &labelled).map(|i| i.rgba.len()))
    });
    let img = render(&one, &opts).ok();
    g.bench_function("encode_png", |b| {
        b.iter(|| img.as_ref().map(|i| i.encode_png().map(|v| v.len())))
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
