//! glaze's `standard` against what Bevy users run for the same material:
//! Bevy's `StandardMaterial` shader — `pbr.wgsl` and its thirteen imports
//! — composed by naga_oil. The sources are the copy of Bevy's PBR shaders
//! that naga_oil 0.23 ships as its own example and benchmark
//! (`examples/bevy_pbr_wgsl/` of the naga_oil crate, read from cargo's
//! copy of it at run time — not committed here); they are Bevy's PBR of
//! the 0.9–0.10 era, the newest that composes without the rest of
//! bevy_render.
//!
//! Like for like, one thread: both sides produce a validated naga module
//! of a forward PBR fragment + vertex shader; neither hoists (naga_oil's
//! sources have no material-rate stage, so glaze's is off). Shader defs
//! are matched to glaze's feature axes: no uvs ↔ `textured = false`,
//! `VERTEX_UVS` (every texture sampled behind a flag) ↔ `textured`,
//! `VERTEX_TANGENTS` + `STANDARDMATERIAL_NORMAL_MAP` ↔ `normal_mapped`.
//! Bevy's lights are counted at run time (clustered forward); glaze's
//! `dynamic` variant is its like, its exact-count variant (one
//! directional, one point) what glaze builds by default.
//!
//! Run: `cargo bench -p glaze-compile --bench bevy`. Figures in
//! docs/performance.md.

use std::collections::HashMap;
use std::path::PathBuf;

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use glaze_compile::{
    CompileContext, Count, LightKey, Project, Shapes, VariantKey, VariantSpec, compile_prepared,
    prepare,
};
use naga_oil::compose::{
    ComposableModuleDescriptor, Composer, NagaModuleDescriptor, ShaderDefValue, ShaderLanguage,
    ShaderType,
};

mod common;
use common::{compile_after, config_slot, project};

/// The imports of `pbr.wgsl`, in dependency order (naga_oil's example's).
const MODULES: [&str; 13] = [
    "utils",
    "mesh_view_types",
    "mesh_view_bindings",
    "pbr_types",
    "pbr_bindings",
    "skinning",
    "mesh_types",
    "mesh_bindings",
    "mesh_vertex_output",
    "clustered_forward",
    "pbr_lighting",
    "shadows",
    "pbr_functions",
];

/// naga_oil's copy of Bevy's PBR shaders, from the package cargo resolved.
fn bevy_dir() -> PathBuf {
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let out = std::process::Command::new(cargo)
        .args(["metadata", "--format-version", "1", "--offline"])
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .expect("cargo metadata");
    let meta: serde_json::Value = serde_json::from_slice(&out.stdout).expect("its JSON");
    let manifest = meta["packages"]
        .as_array()
        .unwrap()
        .iter()
        .find(|p| p["name"] == "naga_oil")
        .and_then(|p| p["manifest_path"].as_str())
        .expect("naga_oil among the packages");
    PathBuf::from(manifest)
        .parent()
        .unwrap()
        .join("examples/bevy_pbr_wgsl")
}

/// naga_oil's copy names the normal map's bindings unqualified, without
/// importing them — its example composes only `VERTEX_UVS`, so the
/// normal-map path never compiled. The two names are qualified through
/// the import Bevy's own `pbr_functions.wgsl` has; nothing else changes.
fn with_normal_map_imported(source: &str) -> String {
    let fixed = source
        .replace(
            "#import bevy_pbr::mesh_bindings as MeshBindings",
            "#import bevy_pbr::mesh_bindings as MeshBindings\n#import bevy_pbr::pbr_bindings as MaterialBindings",
        )
        .replace(
            "textureSample(normal_map_texture, normal_map_sampler,",
            "textureSample(MaterialBindings::normal_map_texture, MaterialBindings::normal_map_sampler,",
        );
    assert_ne!(fixed, source, "naga_oil's pbr_functions.wgsl changed");
    fixed
}

/// A composer with Bevy's PBR imports added, and `pbr.wgsl`'s text.
fn bevy_composer() -> (Composer, String) {
    let dir = bevy_dir();
    let mut composer = Composer::default();
    for m in MODULES {
        let path = dir.join(format!("{m}.wgsl"));
        let mut source =
            std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        if m == "pbr_functions" {
            source = with_normal_map_imported(&source);
        }
        composer
            .add_composable_module(ComposableModuleDescriptor {
                source: &source,
                file_path: &path.to_string_lossy(),
                language: ShaderLanguage::Wgsl,
                as_name: None,
                additional_imports: &[],
                shader_defs: HashMap::new(),
            })
            .unwrap_or_else(|e| panic!("{m}: {}", e.emit_to_string(&Composer::default())));
    }
    let pbr = std::fs::read_to_string(dir.join("pbr.wgsl")).unwrap();
    (composer, pbr)
}

fn bevy_variant(composer: &mut Composer, source: &str, defs: &[&str]) -> naga::Module {
    composer
        .make_naga_module(NagaModuleDescriptor {
            source,
            file_path: "pbr.wgsl",
            shader_type: ShaderType::Wgsl,
            shader_defs: defs
                .iter()
                .map(|d| (d.to_string(), ShaderDefValue::Bool(true)))
                .collect(),
            additional_imports: &[],
        })
        .unwrap_or_else(|e| panic!("{}", e.emit_to_string(composer)))
}

/// (name, glaze's boolean axes set true, Bevy's shader defs).
const CASES: [(&str, &[&str], &[&str]); 3] = [
    ("untextured", &[], &[]),
    ("textured", &["textured"], &["VERTEX_UVS"]),
    (
        "normal_mapped",
        &["textured", "normal_mapped"],
        &[
            "VERTEX_UVS",
            "VERTEX_TANGENTS",
            "STANDARDMATERIAL_NORMAL_MAP",
        ],
    ),
];

fn features(p: &Project, on: &[&str]) -> Vec<usize> {
    let m = p.materials.get("standard").unwrap();
    let mut f: Vec<usize> = m.features.iter().map(|f| f.default).collect();
    for axis in on {
        f[m.feature(axis).unwrap().0] = 1;
    }
    f
}

fn spec(features: Vec<usize>, lights: &[(usize, Count)]) -> VariantSpec {
    let key = LightKey::new(lights.iter().copied()).unwrap();
    VariantSpec {
        key: VariantKey::new(0, 0, key),
        features,
        lights: key.iter().collect(),
        output: glaze_compile::FragmentOutput::Opaque,
    }
}

fn per_variant(c: &mut Criterion) {
    let p = project();
    let graph = p.graph(p.materials.get("standard").unwrap()).unwrap();
    let (mut composer, pbr) = bevy_composer();
    let (d, pt) = (config_slot(&p, "directional"), config_slot(&p, "point"));
    let mut g = c.benchmark_group("standard");
    for (name, on, defs) in CASES {
        let f = features(&p, on);
        let exact = spec(f.clone(), &[(d, Count::Exact(1)), (pt, Count::Exact(1))]);
        let sibling = spec(f.clone(), &[(d, Count::Exact(2)), (pt, Count::Exact(2))]);
        let dynamic = spec(f.clone(), &[(d, Count::Dynamic), (pt, Count::Dynamic)]);
        // As `glaze build` pays each: after its shape was parsed, and as
        // the first of its shape (or, dynamic, its own text).
        g.bench_function(BenchmarkId::new("glaze_d1_p1", name), |b| {
            compile_after(b, &p, &graph, Some(&sibling), &exact)
        });
        g.bench_function(BenchmarkId::new("glaze_d1_p1_new_shape", name), |b| {
            compile_after(b, &p, &graph, None, &exact)
        });
        g.bench_function(BenchmarkId::new("glaze_dynamic", name), |b| {
            compile_after(b, &p, &graph, None, &dynamic)
        });
        g.bench_function(BenchmarkId::new("bevy_naga_oil", name), |b| {
            b.iter(|| bevy_variant(&mut composer, &pbr, defs))
        });
    }
    g.finish();
}

/// A build's worth: 1,000 variants of `standard` — its 4 × 2 × 2 × 2
/// BRDF axes (visibility, Fresnel, diffuse, multiscatter) × the three
/// texture cases above, each at the 45 light combinations
/// `directional=0..4,point=0..8` (32 × 45 = 1,440 combinations; the first
/// 1,000 in that order), compiled the way `build` compiles them on one
/// thread — a `prepare` per feature values, `compile_prepared` per light
/// combination — beside naga_oil composing Bevy's shader 1,000 times with
/// the matching defs (Bevy's light counts are run-time: one composition
/// per pipeline specialisation).
fn thousand_variants(c: &mut Criterion) {
    let p = project();
    let m = p.materials.get("standard").unwrap();
    let graph = p.graph(m).unwrap();
    let (mut composer, pbr) = bevy_composer();
    let (d, pt) = (config_slot(&p, "directional"), config_slot(&p, "point"));
    let axis = |n: &str| m.feature(n).unwrap().0;
    let mut runs: Vec<(Vec<usize>, &[&str])> = Vec::new();
    for (_, on, defs) in CASES {
        for v in 0..4 {
            for fr in 0..2 {
                for di in 0..2 {
                    for ms in 0..2 {
                        let mut f = features(&p, on);
                        f[axis("visibility")] = v;
                        f[axis("fresnel")] = fr;
                        f[axis("diffuse")] = di;
                        f[axis("multiscatter")] = ms;
                        runs.push((f, defs));
                    }
                }
            }
        }
    }
    let combos: Vec<[u32; 2]> = (0..=4).flat_map(|a| (0..=8).map(move |b| [a, b])).collect();
    let mut work: Vec<(usize, VariantSpec)> = Vec::new();
    'fill: for (r, (f, _)) in runs.iter().enumerate() {
        for l in &combos {
            if work.len() == 1000 {
                break 'fill;
            }
            let lights = [(d, Count::Exact(l[0])), (pt, Count::Exact(l[1]))];
            work.push((r, spec(f.clone(), &lights)));
        }
    }
    let mut g = c.benchmark_group("standard_1000");
    g.sample_size(10);
    g.bench_function("glaze", |b| {
        b.iter(|| {
            let ctx = CompileContext::default();
            let shapes = Shapes::default();
            let mut prepared = None;
            let mut last = usize::MAX;
            for (r, s) in &work {
                if *r != last {
                    prepared = Some(prepare(&graph, s, false));
                    last = *r;
                }
                compile_prepared(&p, prepared.as_ref().unwrap(), s, &shapes, &ctx).unwrap();
            }
        })
    });
    g.bench_function("bevy_naga_oil", |b| {
        b.iter(|| {
            for (r, _) in &work {
                bevy_variant(&mut composer, &pbr, runs[*r].1);
            }
        })
    });
    g.finish();
}

criterion_group!(bevy, per_variant, thousand_variants);
criterion_main!(bevy);
