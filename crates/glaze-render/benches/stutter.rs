//! The stall-free policy: what a run's frames cost when variants are
//! missing, with the policy (draw the best cached variant — exact, else
//! dynamic-lights, else the ubershader — and make the exact one on the
//! workers) and without it (`--no-fallback`: compile before the frame).
//!
//! - **Scripted run**: 300 frames of tests/policy_support.rs's scene
//!   (8 materials, 13 objects), a feature value changed or a point light
//!   added every 10 frames, after only the ubershaders were prewarmed:
//!   the median and longest frame and the frames over 2× the median.
//! - **Worker throughput**: standard's 32 dynamic combinations on one
//!   grid, drawn by its ubershader while the workers make the 32 exact
//!   variants: variants per second, and the frame time meanwhile and
//!   after.
//! - **Time to first frame** (criterion): the same scene from a cold
//!   cache, with the ubershaders prewarmed, and warm, with and without
//!   the policy.
//!
//! `cargo bench -p glaze-render --bench stutter` (lavapipe here).

mod common;
#[path = "../../../tests/policy_support.rs"]
mod policy_support;

use std::sync::Arc;
use std::time::{Duration, Instant};

use criterion::Criterion;
use glaze_compile::Project;
use glaze_render::Renderer;
use glaze_runtime::{Backend, Gpu, MaterialsOptions};
use glaze_scene::Scene;
use policy_support::State;

const SIZE: u32 = 128;

fn renderer(gpu: Gpu, p: &Arc<Project>, fallback: bool) -> Renderer {
    Renderer::with_options(
        gpu,
        Arc::clone(p),
        MaterialsOptions {
            fallback,
            ..Default::default()
        },
    )
}

fn median(v: &mut [f64]) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

/// 300 frames, a step every 10: (median ms, longest ms, frames over 2×
/// the median, draws by a fallback).
fn scripted(
    gpu: Gpu,
    p: &Arc<Project>,
    dir: &std::path::Path,
    scenes: &[Scene],
    fallback: bool,
) -> (Gpu, [f64; 4]) {
    let mut r = renderer(gpu, p, fallback);
    r.materials_mut().prewarm(dir).unwrap();
    // The frame's own pipelines and targets, and the JIT's first draw, out
    // of the way: one frame of step 0, and its exact variants made.
    r.render(&scenes[0]).unwrap();
    r.materials_mut().wait_compiled().unwrap();
    let mut times = Vec::with_capacity(300);
    let mut stood_in = 0;
    for frame in 0..300 {
        let scene = &scenes[1 + frame / 10];
        let start = Instant::now();
        let (_, report) = r.render(scene).unwrap();
        times.push(start.elapsed().as_secs_f64() * 1e3);
        stood_in += report.drawn.dynamic + report.drawn.ubershader;
    }
    r.materials_mut().wait_compiled().unwrap();
    let longest = times.iter().copied().fold(0.0, f64::max);
    let m = median(&mut times.clone());
    let over = times.iter().filter(|t| **t > 2.0 * m).count();
    (r.into_gpu(), [m, longest, over as f64, stood_in as f64])
}

/// Standard's 32 dynamic combinations drawn by the ubershader while the
/// workers make their exact variants: (variants per second, median frame
/// ms while they work, after).
fn throughput(gpu: Gpu, p: &mut Project, dir: &std::path::Path) -> (Gpu, [f64; 3]) {
    let mut text = format!(
        "[output]\nwidth = {SIZE}\nheight = {SIZE}\n\n[camera]\nposition = [0.0, 0.0, 20.0]\ntarget = [0.0, 0.0, 0.0]\nfov_y_degrees = 40.0\n\n"
    );
    let v = [
        "smith_height_correlated",
        "smith_separable",
        "hammon",
        "kelemen",
    ];
    for c in 0..32usize {
        let (x, y) = ((c % 6) as f64 * 2.2 - 5.5, 5.5 - (c / 6) as f64 * 2.2);
        text += &format!(
            "[[object]]\nmesh = \"sphere\"\nmaterial = \"standard\"\ntranslate = [{x}, {y}, 0.0]\n[object.features]\nfresnel = \"{}\"\nvisibility = \"{}\"\ndiffuse = \"{}\"\nmultiscatter = {}\n\n",
            ["schlick", "exact"][c & 1],
            v[(c >> 1) & 3],
            ["lambert", "burley"][(c >> 3) & 1],
            (c >> 4) & 1 == 1
        );
    }
    text += "[[light]]\ntype = \"directional\"\ndirection = [-0.4, -0.3, -1.0]\n\n[[light]]\ntype = \"point\"\nposition = [2.0, 2.0, 4.0]\n";
    let scene = common::scene_from(p, "32 combinations", text);
    let p = Arc::new(p.clone());
    let mut r = renderer(gpu, &p, true);
    r.materials_mut().prewarm(dir).unwrap();
    let start = Instant::now();
    let (mut busy, mut idle) = (Vec::new(), Vec::new());
    loop {
        let t = Instant::now();
        let (_, report) = r.render(&scene).unwrap();
        let ms = t.elapsed().as_secs_f64() * 1e3;
        if report.drawn.exact == 32 {
            break;
        }
        busy.push(ms);
    }
    let made = start.elapsed();
    for _ in 0..20 {
        let t = Instant::now();
        r.render(&scene).unwrap();
        idle.push(t.elapsed().as_secs_f64() * 1e3);
    }
    let rate = 32.0 / made.as_secs_f64();
    let row = [rate, median(&mut busy), median(&mut idle)];
    (r.into_gpu(), row)
}

fn main() {
    let mut p = common::project();
    let dir = std::env::temp_dir().join(format!("glaze-stutter-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let ubers = policy_support::ubershader_build(&p, &dir);
    let scenes: Vec<Scene> = (0..=30)
        .map(|k| {
            let text = policy_support::scene_text(&State::after(k), SIZE);
            common::scene_from(&mut p, &format!("step {k}"), text)
        })
        .collect();
    let mut gpu = Gpu::new(Some(Backend::Vulkan)).unwrap();
    println!(
        "device: {} ({}), {ubers} ubershaders prewarmed, {} workers",
        gpu.adapter.name,
        gpu.backend,
        glaze_runtime::default_workers()
    );
    let (g, row) = throughput(gpu, &mut p.clone(), &dir);
    gpu = g;
    println!(
        "worker throughput: {:.1} exact variants/s (standard, 32 combinations); frame {:.2} ms median while they are made, {:.2} ms after",
        row[0], row[1], row[2]
    );
    let shared = Arc::new(p.clone());
    println!(
        "| run of 300 frames | median ms | longest ms | frames > 2x median | draws by a fallback |"
    );
    println!("| --- | --- | --- | --- | --- |");
    for (name, fallback) in [("policy", true), ("--no-fallback", false)] {
        let (g, row) = scripted(gpu, &shared, &dir, &scenes, fallback);
        gpu = g;
        println!(
            "| {name} | {:.2} | {:.2} | {} | {} |",
            row[0], row[1], row[2], row[3]
        );
    }

    // Time to the first frame of the step-0 scene on a new renderer.
    let mut c = Criterion::default().configure_from_args();
    let mut g = c.benchmark_group("first frame, 8 materials");
    g.sample_size(10).measurement_time(Duration::from_secs(30));
    let mut gpu = Some(gpu);
    for (name, fallback, prewarm, warm) in [
        ("cold, no fallback", false, false, false),
        ("cold, policy", true, false, false),
        ("ubershaders prewarmed, no fallback", false, true, false),
        ("ubershaders prewarmed, policy", true, true, false),
        ("warm (every variant cached)", true, true, true),
    ] {
        g.bench_function(name, |b| {
            b.iter_custom(|iters| {
                let mut total = Duration::ZERO;
                for _ in 0..iters {
                    let mut r = renderer(gpu.take().unwrap(), &shared, fallback);
                    if prewarm {
                        r.materials_mut().prewarm(&dir).unwrap();
                    }
                    if warm {
                        r.render(&scenes[0]).unwrap();
                        r.materials_mut().wait_compiled().unwrap();
                    }
                    let start = Instant::now();
                    r.render(&scenes[0]).unwrap();
                    total += start.elapsed();
                    r.materials_mut().wait_compiled().unwrap();
                    gpu = Some(r.into_gpu());
                }
                total
            })
        });
    }
    g.finish();
    c.final_summary();
    let _ = std::fs::remove_dir_all(&dir);
}
