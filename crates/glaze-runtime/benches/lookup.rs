//! A warm lookup, two ways:
//!
//! - `map/*`: the variant cache (FxHash) beside `std::collections::HashMap`
//!   with SipHash (std's default) and with foldhash (what Bevy's maps use
//!   today), on the same 64-byte keys;
//! - `path/*`: the whole per-object path the renderer takes from a scene
//!   object to its variant — the key from the object's material index,
//!   feature values and the frame's light key (`KeySpace::key`), then the
//!   lookup — for each object of a scene, with the same three maps; and
//!   the same with the lights part recomputed per object
//!   (`KeySpace::lights`), which the renderer does once per material and
//!   frame.
//!
//! Run: `cargo bench -p glaze-runtime --bench lookup`. Figures are in
//! docs/performance.md.

use std::collections::HashMap;
use std::hash::BuildHasher;
use std::hint::black_box;
use std::path::Path;

use criterion::{Criterion, criterion_group, criterion_main};
use glaze_compile::{Count, KeySpace, LightKey, LoadOptions, Project, Specialization, VariantKey};
use glaze_runtime::VariantCache;
use glaze_scene::{Scene, SceneContext, parse_scene};

fn project() -> Project {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    Project::load(&LoadOptions::new(
        root.join("materials"),
        root.join("templates"),
    ))
    .unwrap_or_else(|r| panic!("{}", r.render()))
}

fn scene(p: &mut Project, name: &str) -> Scene {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let text = std::fs::read_to_string(root.join("tests/scenes").join(name)).unwrap();
    let file = p.sources.add(name, text);
    let cx = SceneContext {
        materials: &p.materials,
        library: &p.library,
    };
    parse_scene(file, p.sources.text(file), &cx).unwrap_or_else(|_| panic!("{name}"))
}

/// The shipped project's variant space at the default build: every
/// material, feature combination and 0..=2 directional × 0..=4 point.
fn all_keys(p: &Project, keys: &KeySpace) -> Vec<VariantKey> {
    let mut out = Vec::new();
    for (i, m) in p.materials.concrete().enumerate() {
        let radices: Vec<usize> = m.features.iter().map(|f| f.values.len()).collect();
        let combos: usize = radices.iter().product();
        for c in 0..combos {
            let mut rest = c;
            let values: Vec<usize> = radices
                .iter()
                .rev()
                .map(|r| {
                    let v = rest % r;
                    rest /= r;
                    v
                })
                .collect::<Vec<_>>()
                .into_iter()
                .rev()
                .collect();
            for d in 0..=2u32 {
                for pt in 0..=4u32 {
                    let lights =
                        LightKey::new([(0, Count::Exact(d)), (1, Count::Exact(pt))]).unwrap();
                    out.push(keys.key(i as u32, &values, lights));
                }
            }
        }
    }
    out
}

fn bench_maps<S: BuildHasher + Default>(keys: &[VariantKey]) -> HashMap<VariantKey, u32, S> {
    let mut m = HashMap::default();
    for (i, k) in keys.iter().enumerate() {
        m.insert(*k, i as u32);
    }
    m
}

fn lookup(c: &mut Criterion) {
    let mut p = project();
    let s = scene(&mut p, "gpu/lambert-several-objects.toml");
    let keys = KeySpace::new(&p, Specialization::default());
    let all = all_keys(&p, &keys);
    let mut cache = VariantCache::default();
    for (i, k) in all.iter().enumerate() {
        cache.insert(*k, i as u32);
    }
    let sip: HashMap<VariantKey, u32> = bench_maps(&all);
    let fold: HashMap<VariantKey, u32, foldhash::fast::RandomState> = bench_maps(&all);

    let mut g = c.benchmark_group("map");
    let probe = all[all.len() / 2 + 3];
    g.bench_function("glaze_fxhash_hit", |b| {
        b.iter(|| *cache.lookup(black_box(&probe)).unwrap())
    });
    g.bench_function("std_siphash_hit", |b| {
        b.iter(|| *sip.get(black_box(&probe)).unwrap())
    });
    g.bench_function("foldhash_hit", |b| {
        b.iter(|| *fold.get(black_box(&probe)).unwrap())
    });
    g.finish();

    // The renderer's per-object path, for every object of the scene; the
    // scene's variants are among `all`.
    let counts = s.light_counts();
    let frame_lights: Vec<LightKey> = s
        .objects
        .iter()
        .map(|o| keys.lights(&p.library, o.material_index, &counts).unwrap())
        .collect();
    for (o, l) in s.objects.iter().zip(&frame_lights) {
        let k = keys.key(o.material_index, &o.features, *l);
        assert!(
            cache.peek(&k).is_some(),
            "the scene's variants are in the map"
        );
    }
    let n = s.objects.len() as u64;
    let mut g = c.benchmark_group("path");
    g.throughput(criterion::Throughput::Elements(n));
    g.bench_function("glaze_key_and_fxhash_lookup_per_object", |b| {
        b.iter(|| {
            let mut sum = 0u32;
            for (o, l) in s.objects.iter().zip(&frame_lights) {
                let k = keys.key(black_box(o.material_index), &o.features, *l);
                sum = sum.wrapping_add(*cache.lookup(&k).unwrap());
            }
            sum
        })
    });
    g.bench_function("glaze_key_and_std_siphash_lookup_per_object", |b| {
        b.iter(|| {
            let mut sum = 0u32;
            for (o, l) in s.objects.iter().zip(&frame_lights) {
                let k = keys.key(black_box(o.material_index), &o.features, *l);
                sum = sum.wrapping_add(*sip.get(&k).unwrap());
            }
            sum
        })
    });
    g.bench_function("glaze_key_and_foldhash_lookup_per_object", |b| {
        b.iter(|| {
            let mut sum = 0u32;
            for (o, l) in s.objects.iter().zip(&frame_lights) {
                let k = keys.key(black_box(o.material_index), &o.features, *l);
                sum = sum.wrapping_add(*fold.get(&k).unwrap());
            }
            sum
        })
    });
    // The lights part again per object (the renderer does it once per
    // material and frame): what a caller pays who does not keep it.
    g.bench_function("glaze_lights_key_and_lookup_per_object", |b| {
        b.iter(|| {
            let mut sum = 0u32;
            for o in &s.objects {
                let l = keys
                    .lights(&p.library, black_box(o.material_index), &counts)
                    .unwrap();
                let k = keys.key(o.material_index, &o.features, l);
                sum = sum.wrapping_add(*cache.lookup(&k).unwrap());
            }
            sum
        })
    });
    g.finish();
}

criterion_group!(benches, lookup);
criterion_main!(benches);
