//! Pipeline creation, cold and warm: every variant of the shipped project
//! (the default `--lights`) loaded from a build (`Renderer::prewarm`:
//! shader module and opaque render pipeline per variant) on a fresh device,
//! without a pipeline cache, with an empty one, and with one saved by an
//! earlier run. Mesa's own on-disk shader cache is switched off
//! (`MESA_SHADER_CACHE_DISABLE`), so that only wgpu's pipeline cache can
//! make a run warm.
//!
//! Run: `cargo bench -p glaze-runtime --bench pipelines` (Vulkan; the GL
//! backend offers no pipeline cache). Figures in docs/performance.md.

mod common;

use std::path::Path;
use std::time::{Duration, Instant};

use common::project;
use criterion::{Criterion, criterion_group, criterion_main};
use glaze_compile::{BuildOptions, DEFAULT_LIGHTS, LightSpec, build};
use glaze_render::Renderer;
use glaze_runtime::{Backend, Gpu};

fn prewarm(p: &glaze_compile::Project, out: &Path, cache: Option<&Path>) -> (Duration, Gpu) {
    let mut gpu = Gpu::new(Some(Backend::Vulkan)).unwrap();
    if let Some(dir) = cache {
        let notes = gpu.use_pipeline_cache(dir);
        assert!(notes.is_empty(), "{notes:?}");
    }
    let mut r = Renderer::new(gpu, p.clone());
    let start = Instant::now();
    let n = r.materials_mut().prewarm(out).unwrap();
    let t = start.elapsed();
    assert!(n > 100, "{n} variants");
    (t, r.into_gpu())
}

fn pipelines(c: &mut Criterion) {
    // SAFETY: set before any thread (or the driver) starts.
    unsafe { std::env::set_var("MESA_SHADER_CACHE_DISABLE", "true") };
    let p = project();
    let dir = std::env::temp_dir().join(format!("glaze-pipelines-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let out = dir.join("build");
    let lights = LightSpec::parse(DEFAULT_LIGHTS, &p.library).unwrap();
    build(&p, &BuildOptions::new(lights))
        .unwrap()
        .write(&out)
        .unwrap();
    // A cache saved by one run, read by the warm ones.
    let warm = dir.join("warm");
    let (_, gpu) = prewarm(&p, &out, Some(&warm));
    let saved = gpu
        .save_pipeline_cache()
        .unwrap()
        .expect("lavapipe offers a cache");
    eprintln!(
        "saved pipeline cache: {} bytes",
        std::fs::metadata(&saved).unwrap().len()
    );
    let mut g = c.benchmark_group("pipelines");
    g.sample_size(10);
    g.bench_function("prewarm_all_variants_no_cache", |b| {
        b.iter_custom(|n| (0..n).map(|_| prewarm(&p, &out, None).0).sum())
    });
    g.bench_function("prewarm_all_variants_empty_cache", |b| {
        b.iter_custom(|n| {
            (0..n)
                .map(|i| prewarm(&p, &out, Some(&dir.join(format!("empty-{i}")))).0)
                .sum()
        })
    });
    g.bench_function("prewarm_all_variants_warm_cache", |b| {
        b.iter_custom(|n| (0..n).map(|_| prewarm(&p, &out, Some(&warm)).0).sum())
    });
    g.finish();
    let _ = std::fs::remove_dir_all(&dir);
}

criterion_group!(benches, pipelines);
criterion_main!(benches);
