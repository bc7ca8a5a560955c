//! Per-pixel vs vertex (Gouraud) vs flat shading of a sphere, and the
//! fragment-side renormalisation switched off: frame time on the adapter
//! at hand (lavapipe here: CPU), 512×512, warm cache, readback included.
//!
//! Run: `cargo bench -p glaze-runtime --bench stages`. The matching errors
//! come from the test `stage_errors_against_per_pixel_truth`.

mod common;

use common::{pass_median_ms, project, scene_file};
use criterion::{Criterion, criterion_group, criterion_main};
use glaze_render::Renderer;
use glaze_runtime::Gpu;

fn stages(c: &mut Criterion) {
    let mut project = project();
    let scenes: Vec<_> = ["pixel-true", "pixel-false", "vertex-true", "flat-true"]
        .into_iter()
        .map(|name| {
            (
                name,
                scene_file(&mut project, &format!("gpu/stage-{name}.toml"), 512, 512),
            )
        })
        .collect();
    let mut r = Renderer::new(Gpu::new(None).unwrap(), project.clone());
    // GPU timestamps in one run, as ratios to per-pixel shading.
    let base = pass_median_ms(&mut r, &scenes[0].1);
    for (name, s) in &scenes {
        if let (Some(t), Some(b)) = (pass_median_ms(&mut r, s), base) {
            eprintln!(
                "timestamps: stage {name}: render pass {t:.3} ms, {:.2}x per-pixel",
                t / b
            );
        }
    }
    let mut g = c.benchmark_group("sphere_stage_512x512");
    g.sample_size(20);
    for (name, s) in &scenes {
        r.render(s).unwrap(); // compile and JIT: not measured
        g.bench_function(*name, |b| b.iter(|| r.render(s).unwrap()));
    }
    g.finish();
}

criterion_group!(benches, stages);
criterion_main!(benches);
