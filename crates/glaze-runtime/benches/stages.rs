//! Per-pixel vs vertex (Gouraud) vs flat shading of a sphere, and the
//! fragment-side renormalisation switched off: frame time on the adapter
//! at hand (lavapipe here: CPU), 512×512, warm cache, readback included.
//!
//! Run: `cargo bench -p glaze-runtime --bench stages`. The matching errors
//! come from the test `stage_errors_against_per_pixel_truth`.

use std::path::Path;

use criterion::{Criterion, criterion_group, criterion_main};
use glaze_compile::{LoadOptions, Project};
use glaze_runtime::{Gpu, Renderer};
use glaze_scene::{Scene, SceneContext, parse_scene};

/// Median render-pass time from GPU timestamp queries over 15 frames,
/// after 3 warm-up frames (the first draws include the JIT compile).
fn pass_median_ms(r: &mut Renderer<'_>, s: &Scene) -> Option<f64> {
    for _ in 0..3 {
        r.render(s).ok()?;
    }
    let mut t: Vec<f64> = (0..15)
        .filter_map(|_| r.render(s).ok()?.1.pass_ns)
        .collect();
    if t.is_empty() {
        return None;
    }
    t.sort_by(f64::total_cmp);
    Some(t[t.len() / 2] / 1e6)
}

fn stages(c: &mut Criterion) {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let mut project = Project::load(&LoadOptions::new(
        root.join("materials"),
        root.join("templates"),
    ))
    .unwrap_or_else(|e| panic!("{}", e.render()));
    let mut scenes = Vec::new();
    for name in ["pixel-true", "pixel-false", "vertex-true", "flat-true"] {
        let path = root.join(format!("tests/scenes/gpu/stage-{name}.toml"));
        let file = project.sources.add(
            path.display().to_string(),
            std::fs::read_to_string(&path).unwrap(),
        );
        let cx = SceneContext {
            materials: &project.materials,
            library: &project.library,
        };
        let mut s = parse_scene(file, project.sources.text(file), &cx).unwrap();
        s.output.width = 512;
        s.output.height = 512;
        scenes.push((name, s));
    }
    let mut r = Renderer::new(Gpu::new(None).unwrap(), &project);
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
