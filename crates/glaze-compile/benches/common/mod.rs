//! What the benchmarks share: the shipped project, a light
//! configuration's slot, and timing one variant's compilation.

use std::path::Path;

use glaze_compile::{CompileContext, LoadOptions, Project, VariantSpec, compile_one};

pub fn project() -> Project {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    Project::load(&LoadOptions::new(
        root.join("materials"),
        root.join("templates"),
    ))
    .unwrap_or_else(|r| panic!("{}", r.render()))
}

/// The slot of the light configuration labelled `label`.
pub fn config_slot(p: &Project, label: &str) -> usize {
    p.library
        .configs
        .iter()
        .position(|c| c.label == label)
        .unwrap()
}

/// Times compiling `spec` in a fresh build context, after `first` where
/// given (the setup, not timed).
pub fn compile_after(
    b: &mut criterion::Bencher<'_>,
    p: &Project,
    graph: &glaze_graph::MaterialGraph<'_>,
    first: Option<&VariantSpec>,
    spec: &VariantSpec,
) {
    b.iter_batched(
        || {
            let ctx = CompileContext::default();
            if let Some(f) = first {
                compile_one(p, graph, f, false, &ctx).unwrap();
            }
            ctx
        },
        |ctx| compile_one(p, graph, spec, false, &ctx).unwrap(),
        criterion::BatchSize::LargeInput,
    )
}
