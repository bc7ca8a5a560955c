//! How long a variant takes to build, beside naga_oil (Bevy's shader
//! composer) building the same gooch shader from #ifdef'd sources.
//!
//! Run: `cargo bench -p glaze-compile --bench compile`. Figures are in
//! docs/performance.md.

use std::collections::HashMap;
use std::path::Path;

use criterion::{Criterion, criterion_group, criterion_main};
use glaze_compile::{BuildOptions, LightSpec, LoadOptions, Project, build, validate};
use naga_oil::compose::{
    ComposableModuleDescriptor, Composer, NagaModuleDescriptor, ShaderDefValue, ShaderLanguage,
    ShaderType,
};

fn project() -> Project {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    Project::load(&LoadOptions::new(
        root.join("materials"),
        root.join("templates"),
    ))
    .unwrap_or_else(|r| panic!("{}", r.render()))
}

const LIB: &str = include_str!("naga_oil/gooch_lib.wgsl");
const MAIN: &str = include_str!("naga_oil/gooch_main.wgsl");

fn naga_oil_variant(composer: &mut Composer, directional: u32, point: u32) -> naga::Module {
    let defs = HashMap::from([
        (
            "DIRECTIONAL_COUNT".to_string(),
            ShaderDefValue::UInt(directional),
        ),
        ("POINT_COUNT".to_string(), ShaderDefValue::UInt(point)),
    ]);
    composer
        .make_naga_module(NagaModuleDescriptor {
            source: MAIN,
            file_path: "gooch_main.wgsl",
            shader_type: ShaderType::Wgsl,
            shader_defs: defs,
            additional_imports: &[],
        })
        .unwrap_or_else(|e| panic!("{}", e.emit_to_string(composer)))
}

fn benches(c: &mut Criterion) {
    let p = project();
    let gooch = p.materials.get("gooch").unwrap();
    let graph = p.graph(gooch).unwrap();
    let (features, lights) = (vec![], vec![2u32, 4]);

    let mut g = c.benchmark_group("gooch_variant_d2_p4");
    g.bench_function("glaze_generate", |b| {
        b.iter(|| graph.generate(&features, &lights))
    });
    g.bench_function("glaze_generate_and_validate", |b| {
        b.iter(|| {
            let code = graph.generate(&features, &lights);
            validate(&code, "gooch", |_| None).unwrap()
        })
    });
    let mut composer = Composer::default();
    composer
        .add_composable_module(ComposableModuleDescriptor {
            source: LIB,
            file_path: "gooch_lib.wgsl",
            language: ShaderLanguage::Wgsl,
            as_name: None,
            additional_imports: &[],
            shader_defs: HashMap::new(),
        })
        .expect("library module");
    g.bench_function("naga_oil_compose_and_validate", |b| {
        b.iter(|| naga_oil_variant(&mut composer, 2, 4))
    });
    g.finish();

    let mut g = c.benchmark_group("project");
    g.sample_size(20);
    let opts = BuildOptions {
        lights: LightSpec::parse(glaze_compile::DEFAULT_LIGHTS, &p.library).unwrap(),
        only: None,
    };
    g.bench_function("glaze_build_all_62_variants", |b| {
        b.iter(|| build(&p, &opts).unwrap())
    });
    g.bench_function("glaze_load_project", |b| b.iter(project));
    g.bench_function("naga_oil_gooch_15_variants", |b| {
        b.iter(|| {
            for d in 0..=2 {
                for pt in 0..=4 {
                    naga_oil_variant(&mut composer, d, pt);
                }
            }
        })
    });
    g.finish();
}

criterion_group!(compile, benches);
criterion_main!(compile);
