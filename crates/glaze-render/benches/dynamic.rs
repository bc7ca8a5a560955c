//! What specialising light counts buys: the exact variant (counts as
//! compile-time constants, lights in a uniform array) against the dynamic
//! one (counts read at run time, lights in a storage buffer, four per
//! loop iteration) of the same material, at 1, 4, 16, 64 and 256 point
//! lights.
//!
//! Printed first, in one run: the render pass's GPU timestamps (median of
//! 15 frames after 3 warm-up frames) of exact, dynamic and exact again
//! (the repeated baseline shows the noise), and the fragment stage's naga
//! IR expression counts. Then criterion's wall time per frame.
//!
//! Run: `cargo bench -p glaze-runtime --bench dynamic`. Figures in
//! docs/performance.md.

mod common;

use common::{pass_median_ms, project, scene_from};
use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use glaze_compile::{Count, Specialization};
use glaze_render::Renderer;
use glaze_runtime::{Gpu, MaterialsOptions};

const COUNTS: [usize; 5] = [1, 4, 16, 64, 256];

fn scene_text(material: &str, lights: usize) -> String {
    let mut s = format!(
        "[output]\nwidth = 256\nheight = 192\n\n[camera]\nposition = [0.0, 0.0, 2.2]\ntarget = [0.0, 0.0, 0.0]\nfov_y_degrees = 60.0\n\n\
         [[object]]\nmesh = \"plane\"\nmaterial = \"{material}\"\nscale = [1.5, 1.0, 1.0]\n"
    );
    for i in 0..lights {
        let a = i as f64 / lights as f64 * std::f64::consts::TAU;
        s += &format!(
            "\n[[light]]\ntype = \"point\"\nposition = [{:.3}, {:.3}, 0.8]\ncolor = [{c:.5}, {c:.5}, {c:.5}]\n",
            a.cos(),
            a.sin(),
            c = 1.0 / lights as f64
        );
    }
    s
}

fn renderer(p: &glaze_compile::Project, up_to: u32) -> Renderer {
    Renderer::with_options(
        Gpu::new(None).unwrap(),
        p.clone(),
        MaterialsOptions {
            hoist: true,
            specialize: Specialization::up_to(up_to),
            ..Default::default()
        },
    )
}

/// naga IR expressions of `fs_main` and every function it calls.
fn fragment_expressions(wgsl: &str) -> usize {
    fn calls(block: &naga::Block, out: &mut Vec<naga::Handle<naga::Function>>) {
        for s in block.iter() {
            match s {
                naga::Statement::Call { function, .. } => out.push(*function),
                naga::Statement::Block(b) => calls(b, out),
                naga::Statement::If { accept, reject, .. } => {
                    calls(accept, out);
                    calls(reject, out);
                }
                naga::Statement::Loop {
                    body, continuing, ..
                } => {
                    calls(body, out);
                    calls(continuing, out);
                }
                _ => {}
            }
        }
    }
    let module = naga::front::wgsl::parse_str(wgsl).unwrap();
    let ep = module
        .entry_points
        .iter()
        .find(|e| e.name == glaze_graph::FRAGMENT_ENTRY)
        .unwrap();
    let mut total = ep.function.expressions.len();
    let mut stack = Vec::new();
    calls(&ep.function.body, &mut stack);
    let mut seen = std::collections::BTreeSet::new();
    while let Some(f) = stack.pop() {
        if seen.insert(f) {
            let func = &module.functions[f];
            total += func.expressions.len();
            calls(&func.body, &mut stack);
        }
    }
    total
}

fn dynamic(c: &mut Criterion) {
    let mut project = project();
    let point = project.library.config("point").unwrap().0;
    for material in ["lambert", "gooch"] {
        let scenes: Vec<_> = COUNTS
            .iter()
            .map(|&n| {
                let name = format!("{material}-{n}.toml");
                (n, scene_from(&mut project, &name, scene_text(material, n)))
            })
            .collect();
        let p = &project;
        let mut exact = renderer(p, glaze_compile::MAX_SPECIALIZE_UP_TO);
        let mut dynamic = renderer(p, 0);
        for (n, s) in &scenes {
            let (e, d, e2) = (
                pass_median_ms(&mut exact, s),
                pass_median_ms(&mut dynamic, s),
                pass_median_ms(&mut exact, s),
            );
            let wgsl = |up_to: Count| {
                let m = p.materials.get(material).unwrap();
                let features: Vec<usize> = m.features.iter().map(|f| f.default).collect();
                let spec =
                    glaze_compile::VariantSpec::named(p, material, features, &[(point, up_to)])
                        .unwrap();
                glaze_compile::compile_variant(p, &spec, true).unwrap().wgsl
            };
            let (xe, xd) = (
                fragment_expressions(&wgsl(Count::Exact(*n as u32))),
                fragment_expressions(&wgsl(Count::Dynamic)),
            );
            if let (Some(e), Some(d), Some(e2)) = (e, d, e2) {
                eprintln!(
                    "timestamps: {material} {n} light(s): exact {e:.3} ms, dynamic {d:.3} ms, exact again {e2:.3} ms; dynamic/exact {:.3}, exact again/exact {:.3}; fragment expressions exact {xe}, dynamic {xd}",
                    d / e,
                    e2 / e
                );
            }
        }
        let mut g = c.benchmark_group(format!("{material}_frame_256x192"));
        g.sample_size(10);
        for (name, r) in [("exact", &mut exact), ("dynamic", &mut dynamic)] {
            for (n, s) in &scenes {
                r.render(s).unwrap(); // compile and JIT: not measured
                g.bench_with_input(BenchmarkId::new(name, n), s, |b, s| {
                    b.iter(|| r.render(s).unwrap())
                });
            }
        }
        g.finish();
    }
}

criterion_group!(benches, dynamic);
criterion_main!(benches);
