//! Hoisted vs per-pixel (`--no-hoist`) gooch: frame time on the adapter at
//! hand (lavapipe here: CPU), 512×384, warm cache, at 1, 4 and 16 point
//! lights. Wall time per frame, uniform setup and readback included.
//!
//! Run: `cargo bench -p glaze-runtime --bench hoist`. Figures in
//! docs/performance.md, beside the fragment expression counts of the test
//! `hoisting_shrinks_the_fragment_stage_of_gooch`.

mod common;

use common::{pass_median_ms, project, scene_from};
use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use glaze_render::Renderer;
use glaze_runtime::Gpu;

fn scene_text(lights: usize) -> String {
    let mut s = String::from(
        "[output]\nwidth = 512\nheight = 384\n\n[camera]\nposition = [0.0, 0.0, 2.2]\ntarget = [0.0, 0.0, 0.0]\nfov_y_degrees = 60.0\n\n\
         [[object]]\nmesh = \"plane\"\nmaterial = \"gooch\"\nscale = [1.5, 1.0, 1.0]\n",
    );
    for i in 0..lights {
        let a = i as f64 / lights as f64 * std::f64::consts::TAU;
        s += &format!(
            "\n[[light]]\ntype = \"point\"\nposition = [{:.3}, {:.3}, 0.8]\ncolor = [0.3, 0.3, 0.3]\n",
            a.cos(),
            a.sin()
        );
    }
    s
}

fn hoist(c: &mut Criterion) {
    let mut project = project();
    let scenes: Vec<_> = [1usize, 4, 16]
        .into_iter()
        .map(|n| {
            (
                n,
                scene_from(&mut project, &format!("gooch-{n}.toml"), scene_text(n)),
            )
        })
        .collect();
    // GPU timestamps in one run: hoisted against per pixel.
    {
        let mut a = Renderer::with_hoist(Gpu::new(None).unwrap(), project.clone(), true);
        let mut b = Renderer::with_hoist(Gpu::new(None).unwrap(), project.clone(), false);
        for (n, s) in &scenes {
            if let (Some(h), Some(p)) = (pass_median_ms(&mut a, s), pass_median_ms(&mut b, s)) {
                eprintln!(
                    "timestamps: {n} light(s): hoisted {h:.3} ms, per pixel {p:.3} ms, ratio {:.3}",
                    h / p
                );
            }
        }
    }
    let mut g = c.benchmark_group("gooch_frame_512x384");
    g.sample_size(20);
    for hoisted in [true, false] {
        let mut r = Renderer::with_hoist(Gpu::new(None).unwrap(), project.clone(), hoisted);
        for (n, s) in &scenes {
            r.render(s).unwrap(); // compile and JIT: not measured
            let name = if hoisted { "hoisted" } else { "per_pixel" };
            g.bench_with_input(BenchmarkId::new(name, n), s, |b, s| {
                b.iter(|| r.render(s).unwrap())
            });
        }
    }
    g.finish();
}

criterion_group!(benches, hoist);
criterion_main!(benches);
