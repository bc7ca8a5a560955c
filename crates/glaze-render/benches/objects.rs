//! Frame time of a warm scene of 1, 100 and 10,000 objects (gooch planes,
//! one variant, one light, 64×64): the per-object cost of a frame whose
//! draws are kept from the last one (each object its own buffers and bind
//! groups, one draw each — no instancing).
//!
//! `cargo bench -p glaze-runtime --bench objects`

use std::path::Path;
use std::time::Duration;

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use glaze_compile::{LoadOptions, Project};
use glaze_diag::ToDiagnostic;
use glaze_render::Renderer;
use glaze_runtime::{Backend, Gpu};
use glaze_scene::{SceneContext, parse_scene};

fn scene_text(n: usize) -> String {
    let mut s = String::from(
        "[output]\nwidth = 64\nheight = 64\n\n[camera]\nposition = [0.0, 0.0, 6.0]\ntarget = [0.0, 0.0, 0.0]\nfov_y_degrees = 50.0\n",
    );
    let side = (n as f64).sqrt().ceil() as usize;
    let step = 4.0 / side as f64;
    for i in 0..n {
        let (x, y) = (
            (i % side) as f64 * step - 2.0,
            (i / side) as f64 * step - 2.0,
        );
        let k = step * 0.4;
        s += &format!(
            "\n[[object]]\nmesh = \"plane\"\nmaterial = \"gooch\"\ntranslate = [{x}, {y}, 0.0]\nscale = [{k}, {k}, 1.0]\n"
        );
    }
    s + "\n[[light]]\ntype = \"directional\"\ndirection = [0.0, 0.0, -1.0]\ncolor = [1.0, 1.0, 1.0]\n"
}

fn bench(c: &mut Criterion) {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let mut p = Project::load(&LoadOptions::new(
        root.join("materials"),
        root.join("templates"),
    ))
    .unwrap_or_else(|e| panic!("{}", e.render()));
    let scenes: Vec<_> = [1usize, 100, 10_000]
        .into_iter()
        .map(|n| {
            let file = p.sources.add(format!("{n} objects"), scene_text(n));
            let cx = SceneContext {
                materials: &p.materials,
                library: &p.library,
            };
            let s = parse_scene(file, p.sources.text(file), &cx).unwrap_or_else(|e| {
                let d: Vec<_> = e.iter().map(ToDiagnostic::to_diagnostic).collect();
                panic!("{}", p.sources.render(&d))
            });
            (n, s)
        })
        .collect();
    let mut r = Renderer::new(Gpu::new(Some(Backend::Vulkan)).unwrap(), p.clone());
    let mut g = c.benchmark_group("warm frame by objects");
    g.sample_size(10).measurement_time(Duration::from_secs(10));
    for (n, s) in &scenes {
        // Warm: variants, draws and JIT before the samples.
        for _ in 0..3 {
            r.render(s).unwrap();
        }
        g.bench_with_input(BenchmarkId::from_parameter(n), s, |b, s| {
            b.iter(|| r.render(s).unwrap())
        });
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
