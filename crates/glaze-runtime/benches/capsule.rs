//! Capsule lights: the representative point against the 16-sample
//! integration, as frame time on the adapter at hand (lavapipe here:
//! CPU time), warm cache, 512×384, readback included.
//!
//! Run: `cargo bench -p glaze-runtime --bench capsule`. The matching
//! error figures come from the test `capsule_evaluation_error_against_a_fine_integral`
//! (tests/gpu.rs); both are in docs/performance.md.

use std::path::Path;

use criterion::{Criterion, criterion_group, criterion_main};
use glaze_compile::{LoadOptions, Project};
use glaze_runtime::{Gpu, Renderer};
use glaze_scene::{SceneContext, parse_scene};

fn capsule(c: &mut Criterion) {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let mut project = Project::load(&LoadOptions::new(
        root.join("materials"),
        root.join("templates"),
    ))
    .unwrap_or_else(|e| panic!("{}", e.render()));
    let mut scenes = Vec::new();
    for ev in ["representative", "integrated"] {
        let path = root.join(format!("tests/scenes/gpu/capsule-{ev}.toml"));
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
        s.output.height = 384;
        scenes.push((ev, s));
    }
    let mut renderer = Renderer::new(Gpu::new(None).unwrap(), &project);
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
