//! Capsule lights: the representative point against the 16-sample
//! integration, as frame time on the adapter at hand (lavapipe here:
//! CPU time), warm cache, 512×384, readback included.
//!
//! Run: `cargo bench -p glaze-runtime --bench capsule`. The matching
//! error figures come from the test `capsule_evaluation_error_against_a_fine_integral`
//! (tests/gpu.rs); both are in docs/performance.md.

mod common;

use common::{project, scene_file};
use criterion::{Criterion, criterion_group, criterion_main};
use glaze_render::Renderer;
use glaze_runtime::Gpu;

fn capsule(c: &mut Criterion) {
    let mut project = project();
    let scenes: Vec<_> = ["representative", "integrated"]
        .into_iter()
        .map(|ev| {
            (
                ev,
                scene_file(&mut project, &format!("gpu/capsule-{ev}.toml"), 512, 384),
            )
        })
        .collect();
    let mut renderer = Renderer::new(Gpu::new(None).unwrap(), project.clone());
    let mut g = c.benchmark_group("capsule_frame_512x384");
    g.sample_size(20);
    for (ev, s) in &scenes {
        // The first frame compiles the variant and JITs the shader: drop it.
        renderer.render(s).unwrap();
        g.bench_function(*ev, |b| b.iter(|| renderer.render(s).unwrap()));
    }
    g.finish();
}

criterion_group!(benches, capsule);
criterion_main!(benches);
