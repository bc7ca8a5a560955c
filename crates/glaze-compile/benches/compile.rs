//! What a variant costs to build, split into glaze's own work (graph →
//! WGSL) and naga's parse + validation of the output, beside naga_oil
//! (Bevy's shader composer) building the same shader from #if'd sources.
//!
//! Run: `cargo bench -p glaze-compile --bench compile`. Figures are in
//! docs/performance.md.

use std::collections::HashMap;
use std::path::Path;

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
mod common;
use common::{compile_after, config_slot, project};
use glaze_compile::{
    BuildOptions, CompileContext, Count, LightKey, LightSpec, LoadOptions, Project, Shapes,
    VariantKey, VariantSpec, build, compile_prepared, prepare, validate,
};
use naga_oil::compose::{
    ComposableModuleDescriptor, Composer, NagaModuleDescriptor, ShaderDefValue, ShaderLanguage,
    ShaderType,
};

const LIB: &str = include_str!("naga_oil/lib.wgsl");

/// naga_oil's source for each compared material.
fn naga_oil_main(material: &str) -> &'static str {
    match material {
        "gooch" => include_str!("naga_oil/gooch_main.wgsl"),
        "lambert" => include_str!("naga_oil/lambert_main.wgsl"),
        "gooch-classic" => include_str!("naga_oil/classic_main.wgsl"),
        other => panic!("no naga_oil source for {other}"),
    }
}

fn composer() -> Composer {
    let mut composer = Composer::default();
    composer
        .add_composable_module(ComposableModuleDescriptor {
            source: LIB,
            file_path: "lib.wgsl",
            language: ShaderLanguage::Wgsl,
            as_name: None,
            additional_imports: &[],
            shader_defs: HashMap::new(),
        })
        .unwrap_or_else(|e| panic!("{}", e.emit_to_string(&Composer::default())));
    composer
}

fn naga_oil_variant(composer: &mut Composer, source: &str, lights: &[u32]) -> naga::Module {
    let defs = HashMap::from([
        (
            "DIRECTIONAL_COUNT".to_string(),
            ShaderDefValue::UInt(lights[0]),
        ),
        ("POINT_COUNT".to_string(), ShaderDefValue::UInt(lights[1])),
    ]);
    composer
        .make_naga_module(NagaModuleDescriptor {
            source,
            file_path: "main.wgsl",
            shader_type: ShaderType::Wgsl,
            shader_defs: defs,
            additional_imports: &[],
        })
        .unwrap_or_else(|e| panic!("{}", e.emit_to_string(composer)))
}

/// (material, [directional, point]) over the shipped materials and a
/// range of light counts: the `directional` and `point` (inverse square)
/// configurations, as in the naga_oil sources.
const CASES: &[(&str, [u32; 2])] = &[
    ("gooch", [0, 0]),
    ("gooch", [1, 0]),
    ("gooch", [1, 1]),
    ("gooch", [2, 4]),
    ("lambert", [1, 1]),
    ("lambert", [2, 4]),
    ("gooch-classic", [1, 0]),
];

fn per_variant(c: &mut Criterion) {
    let p = project();
    let mut composer = composer();
    for &(material, lights) in CASES {
        let m = p.materials.get(material).unwrap();
        let graph = p.graph(m).unwrap();
        let features: Vec<usize> = m.features.iter().map(|f| f.default).collect();
        let id = format!("{material}_d{}_p{}", lights[0], lights[1]);
        let slot = |label: &str| config_slot(&p, label);
        let light_key = LightKey::new([
            (slot("directional"), Count::Exact(lights[0])),
            (slot("point"), Count::Exact(lights[1])),
        ])
        .unwrap();
        let light_list: Vec<(usize, Count)> = light_key.iter().collect();
        let mut g = c.benchmark_group("variant");
        g.bench_function(BenchmarkId::new("glaze_generate", &id), |b| {
            b.iter(|| graph.generate_with(&features, &light_list, false))
        });
        // naga's share: the render variant (the hoist shader is validated
        // once per material and feature values, not per variant).
        let code = graph.generate_with(&features, &light_list, false);
        g.bench_function(BenchmarkId::new("naga_parse_validate", &id), |b| {
            b.iter(|| validate(&code, &id, |_| None).unwrap())
        });
        // Exactly what `glaze build` does per variant (`compile_one`),
        // without hoisting, as naga_oil's sources have it: like for like.
        // `glaze_total` is a variant whose shape (the same material,
        // features and light configurations at other counts) the build has
        // already parsed — the setup compiles it with one more light of
        // each configuration; a fresh context each time, so the variant's
        // own text was never validated before (an equal text is reused).
        let spec = VariantSpec {
            key: VariantKey::new(0, 0, light_key),
            features: features.clone(),
            lights: light_list.clone(),
            output: glaze_compile::FragmentOutput::Opaque,
        };
        let more: Vec<(usize, Count)> = light_list
            .iter()
            .map(|&(s, c)| {
                let n = c.exact().unwrap();
                (s, Count::Exact(if n > 0 { n + 1 } else { 0 }))
            })
            .collect();
        let sibling = VariantSpec {
            key: VariantKey::new(0, 0, LightKey::new(more.iter().copied()).unwrap()),
            lights: more,
            ..spec.clone()
        };
        // Without lights a variant's shape is its text: every variant is
        // the first of its shape (the next benchmark).
        if lights != [0, 0] {
            g.bench_function(BenchmarkId::new("glaze_total", &id), |b| {
                compile_after(b, &p, &graph, Some(&sibling), &spec)
            });
        }
        // `glaze_total_new_shape`: the first variant of its shape in the
        // build, its text parsed (with sentinel counts).
        g.bench_function(BenchmarkId::new("glaze_total_new_shape", &id), |b| {
            compile_after(b, &p, &graph, None, &spec)
        });
        let source = naga_oil_main(material);
        g.bench_function(BenchmarkId::new("naga_oil_make_naga_module", &id), |b| {
            b.iter(|| naga_oil_variant(&mut composer, source, &lights))
        });
        g.finish();
    }
}

/// Per variant as a build pays it: every light combination of
/// `directional=0..4,point=0..8` (45 variants, exact counts — the default
/// `specialize_up_to` is 8) of one material at its default features,
/// compiled on one thread the way `build` compiles a run of them — one
/// `prepare`, then `compile_prepared` for each, parsing 4 texts as they
/// come (3 shapes — directional lights only, point only, both — and the
/// light-free variant's own text) — beside naga_oil
/// making the same 45 modules. Both without hoisting, as above; the
/// per-variant figure is the total over 45.
fn per_variant_in_a_run(c: &mut Criterion) {
    let p = project();
    let mut composer = composer();
    let slot = |label: &str| config_slot(&p, label);
    let (d, pt) = (slot("directional"), slot("point"));
    let combos: Vec<[u32; 2]> = (0..=4).flat_map(|a| (0..=8).map(move |b| [a, b])).collect();
    let mut g = c.benchmark_group("run");
    g.sample_size(20);
    for material in ["gooch", "lambert"] {
        let m = p.materials.get(material).unwrap();
        let graph = p.graph(m).unwrap();
        let features: Vec<usize> = m.features.iter().map(|f| f.default).collect();
        let specs: Vec<VariantSpec> = combos
            .iter()
            .map(|l| {
                let key =
                    LightKey::new([(d, Count::Exact(l[0])), (pt, Count::Exact(l[1]))]).unwrap();
                VariantSpec {
                    key: VariantKey::new(0, 0, key),
                    features: features.clone(),
                    lights: key.iter().collect(),
                    output: glaze_compile::FragmentOutput::Opaque,
                }
            })
            .collect();
        g.bench_function(BenchmarkId::new("glaze_45_variants", material), |b| {
            b.iter(|| {
                let ctx = CompileContext::default();
                let prepared = prepare(&graph, &specs[0], false);
                let shapes = Shapes::default();
                for s in &specs {
                    compile_prepared(&p, &prepared, s, &shapes, &ctx).unwrap();
                }
                assert_eq!(shapes.parsed(), 4);
            })
        });
        let source = naga_oil_main(material);
        g.bench_function(BenchmarkId::new("naga_oil_45_variants", material), |b| {
            b.iter(|| {
                for l in &combos {
                    naga_oil_variant(&mut composer, source, l);
                }
            })
        });
    }
    g.finish();
}

fn whole_project(c: &mut Criterion) {
    let p = project();
    let mut g = c.benchmark_group("project");
    g.sample_size(20);
    let opts = BuildOptions {
        only: None,
        hoist: true,
        ..BuildOptions::new(LightSpec::parse(glaze_compile::DEFAULT_LIGHTS, &p.library).unwrap())
    };
    g.bench_function("glaze_build_all_shipped_variants", |b| {
        b.iter(|| build(&p, &opts).unwrap())
    });
    g.bench_function("glaze_load_project", |b| b.iter(project));
    g.finish();
}

/// The 12,800-variant project of the build-step issue: gooch with eight
/// boolean features that change the shader (each adds a term), at
/// `directional=0..4,point=0..9` (50 light combinations).
fn switches_project(dir: &Path) -> (Project, BuildOptions) {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let m = dir.join("materials");
    std::fs::create_dir_all(&m).unwrap();
    for base in ["surface", "gooch"] {
        let f = format!("{base}.toml");
        std::fs::copy(root.join("materials").join(&f), m.join(&f)).unwrap();
    }
    // Each switch scales the shade by its own constant: 256 distinct
    // shaders per light combination.
    let mut t = String::from(
        "description = \"eight switches\"\nextends = \"gooch\"\nwgsl = [\"scale.wgsl\"]\noutput = \"s7\"\n",
    );
    let mut prev = "shaded".to_string();
    for i in 0..8 {
        t += &format!(
            "\n[features.f{i}]\ndefault = false\n\n[nodes.s{i}]\nfn = \"scale3\"\nin = {{ x = \"{prev}\" }}\nwhen = \"f{i}\"\nelse = \"{prev}\"\n"
        );
        prev = format!("s{i}");
    }
    std::fs::write(m.join("switches.toml"), t).unwrap();
    std::fs::write(
        m.join("scale.wgsl"),
        "fn scale3(x: vec3<f32>) -> vec3<f32> {\n    return x * 0.99;\n}\n",
    )
    .unwrap();
    let p = Project::load(&LoadOptions::new(&m, root.join("templates")))
        .unwrap_or_else(|r| panic!("{}", r.render()));
    let opts = BuildOptions {
        only: Some(vec!["switches".into()]),
        ..BuildOptions::new(LightSpec::parse("directional=0..4,point=0..9", &p.library).unwrap())
    };
    (p, opts)
}

/// Cold, cached and no-op builds of 12,800 variants, and the parallel
/// speed-up (one thread against all).
fn build_step(c: &mut Criterion) {
    let dir = std::env::temp_dir().join(format!("glaze-bench-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let (p, mut opts) = switches_project(&dir);
    let mut g = c.benchmark_group("build_step");
    g.sample_size(10);
    // The build itself: its output is freed outside the timing, as
    // `glaze build` never frees it (the process exits); the next benchmark
    // prices the freeing on its own.
    g.bench_function("cold_12800_variants", |b| {
        b.iter_with_large_drop(|| build(&p, &opts).unwrap())
    });
    g.bench_function("free_12800_variant_output", |b| {
        b.iter_batched(
            || build(&p, &opts).unwrap(),
            drop,
            criterion::BatchSize::PerIteration,
        )
    });
    let one = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap();
    g.bench_function("cold_12800_variants_one_thread", |b| {
        b.iter_with_large_drop(|| one.install(|| build(&p, &opts).unwrap()))
    });
    opts.cache = Some(dir.join("cache"));
    let out = dir.join("out");
    let first = build(&p, &opts).unwrap();
    first
        .write_stamped(&out, Some(&glaze_compile::fingerprint(&p, &opts)))
        .unwrap();
    assert_eq!(first.manifest.variants.len(), 12_800);
    // Every shader known to the cache: generation and the manifest only.
    g.bench_function("cached_12800_variants", |b| {
        b.iter(|| build(&p, &opts).unwrap())
    });
    // What `glaze build` does when nothing changed: load, fingerprint,
    // check the stamp.
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let load = LoadOptions::new(dir.join("materials"), root.join("templates"));
    g.bench_function("no_op_12800_variants", |b| {
        b.iter(|| {
            let p = Project::load(&load).unwrap();
            let f = glaze_compile::fingerprint(&p, &opts);
            assert!(glaze_compile::up_to_date(&out, &f));
        })
    });
    g.finish();
    let _ = std::fs::remove_dir_all(&dir);
}

/// The machine's own ceiling for the build's scaling: naga parsing one
/// variant's text 1,000 times on one thread, and 500 times on each of two
/// (no state shared but the allocator).
fn machine_scaling(c: &mut Criterion) {
    let p = project();
    let m = p.materials.get("gooch").unwrap();
    let graph = p.graph(m).unwrap();
    let features: Vec<usize> = m.features.iter().map(|f| f.default).collect();
    let slot = |label: &str| config_slot(&p, label);
    let lights = [
        (slot("directional"), Count::Exact(2)),
        (slot("point"), Count::Exact(4)),
    ];
    let text = graph.generate_with(&features, &lights, false).wgsl;
    let parse = |n: usize| {
        for _ in 0..n {
            std::hint::black_box(naga::front::wgsl::parse_str(&text).unwrap());
        }
    };
    let mut g = c.benchmark_group("machine");
    g.sample_size(10);
    g.bench_function("naga_parse_1000_one_thread", |b| b.iter(|| parse(1000)));
    g.bench_function("naga_parse_1000_two_threads", |b| {
        b.iter(|| {
            std::thread::scope(|s| {
                s.spawn(|| parse(500));
                parse(500);
            })
        })
    });
    g.finish();
}

criterion_group!(
    compile,
    per_variant,
    per_variant_in_a_run,
    whole_project,
    build_step,
    machine_scaling
);
criterion_main!(compile);
