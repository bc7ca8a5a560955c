//! Time to the first frame of a scene whose exact variants are not
//! compiled (a new renderer on a warm device), with and without the
//! dynamic fallback: from a cold cache, and with the scene's dynamic
//! variants already cached (prewarmed from an offline build, as after an
//! earlier light count) — the case the fallback is for. The worker's
//! compiles are waited for outside the timed part, so they never overlap
//! the next sample.
//!
//! `cargo bench -p glaze-runtime --bench first_frame`

use std::path::Path;
use std::time::{Duration, Instant};

use criterion::{Criterion, criterion_group, criterion_main};
use glaze_compile::{BuildOptions, LightSpec, LoadOptions, Project, Specialization};
use glaze_diag::ToDiagnostic;
use glaze_render::Renderer;
use glaze_runtime::{Backend, Gpu, MaterialsOptions};
use glaze_scene::{SceneContext, parse_scene};

fn bench(c: &mut Criterion) {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let mut p = Project::load(&LoadOptions::new(
        root.join("materials"),
        root.join("templates"),
    ))
    .unwrap_or_else(|e| panic!("{}", e.render()));
    let text = std::fs::read_to_string(root.join("tests/scenes/gpu/lambert-several-objects.toml"))
        .unwrap();
    let file = p.sources.add("scene", text);
    let cx = SceneContext {
        materials: &p.materials,
        library: &p.library,
    };
    let scene = parse_scene(file, p.sources.text(file), &cx).unwrap_or_else(|e| {
        let d: Vec<_> = e.iter().map(ToDiagnostic::to_diagnostic).collect();
        panic!("{}", p.sources.render(&d))
    });
    // Shared by every renderer below: no copy per iteration.
    let p = std::sync::Arc::new(p);
    // The dynamic variants of the scene's materials, built offline.
    let dir = std::env::temp_dir().join(format!("glaze-first-frame-{}", std::process::id()));
    let out = glaze_compile::build(
        &p,
        &BuildOptions {
            only: Some(vec!["gooch".into(), "lambert".into()]),
            specialize: Specialization::up_to(0),
            ..BuildOptions::new(LightSpec::parse("directional=1,point=1", &p.library).unwrap())
        },
    )
    .unwrap_or_else(|d| panic!("{}", p.sources.render(&d)));
    out.write(&dir).unwrap();

    let mut gpu = Some(Gpu::new(Some(Backend::Vulkan)).unwrap());
    let mut g = c.benchmark_group("first frame, cold cache (2 materials)");
    g.sample_size(10).measurement_time(Duration::from_secs(20));
    // (name, fallback, dynamic variants prewarmed, objects drawn by a
    // fallback)
    for (name, fallback, prewarm, fallbacks) in [
        (
            "cold, no fallback: exact variants compiled first",
            false,
            false,
            0,
        ),
        (
            "cold, fallback: exact compiled now, dynamic on the worker",
            true,
            false,
            0,
        ),
        (
            "dynamic cached, no fallback: exact compiled first",
            false,
            true,
            0,
        ),
        (
            "dynamic cached, fallback: drawn by it, exact on the worker",
            true,
            true,
            2,
        ),
    ] {
        g.bench_function(name, |b| {
            b.iter_custom(|iters| {
                let mut total = Duration::ZERO;
                for _ in 0..iters {
                    let options = MaterialsOptions {
                        fallback,
                        ..Default::default()
                    };
                    let mut r = Renderer::with_options(gpu.take().unwrap(), p.clone(), options);
                    if prewarm {
                        r.materials_mut().prewarm(&dir).unwrap();
                    }
                    let start = Instant::now();
                    let (_, report) = r.render(&scene).unwrap();
                    total += start.elapsed();
                    assert_eq!(report.fallbacks.len(), fallbacks, "{name}: {report:?}");
                    r.materials_mut().wait_compiled().unwrap();
                    gpu = Some(r.into_gpu());
                }
                total
            })
        });
    }
    g.finish();
    let _ = std::fs::remove_dir_all(&dir);
}

criterion_group!(benches, bench);
criterion_main!(benches);
