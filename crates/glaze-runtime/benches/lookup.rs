//! A warm lookup: glaze's variant cache (FxHash) beside a
//! `std::collections::HashMap` with the default SipHash, as Bevy's
//! `SpecializedRenderPipelines` uses, on the same keys.
//!
//! Run: `cargo bench -p glaze-runtime --bench lookup`.

use std::collections::HashMap;
use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use glaze_compile::VariantKey;
use glaze_runtime::VariantCache;

/// The shipped project's variant space: 4 materials, a bool feature,
/// 0..=2 directional and 0..=4 point lights.
fn keys() -> Vec<VariantKey> {
    let mut keys = Vec::new();
    for material in 0..4u16 {
        for features in 0..2u32 {
            for d in 0..=2u8 {
                for p in 0..=4u8 {
                    keys.push(VariantKey {
                        material,
                        features,
                        lights: {
                            let mut l = [0; glaze_compile::MAX_LIGHT_SLOTS];
                            l[0] = d;
                            l[1] = p;
                            l
                        },
                    });
                }
            }
        }
    }
    keys
}

fn lookup(c: &mut Criterion) {
    let keys = keys();
    let mut cache = VariantCache::default();
    let mut std_map: HashMap<VariantKey, u32> = HashMap::new();
    for (i, k) in keys.iter().enumerate() {
        cache.insert(*k, i as u32);
        std_map.insert(*k, i as u32);
    }
    let probe = keys[keys.len() / 2 + 3];
    let mut g = c.benchmark_group("lookup");
    g.bench_function("glaze_variant_cache_hit", |b| {
        b.iter(|| *cache.lookup(black_box(&probe)).unwrap())
    });
    g.bench_function("std_hashmap_siphash_hit", |b| {
        b.iter(|| *std_map.get(black_box(&probe)).unwrap())
    });
    // All keys in turn, so the branch predictor cannot learn one key.
    g.bench_function("glaze_variant_cache_hit_all_keys", |b| {
        b.iter(|| {
            let mut sum = 0u32;
            for k in &keys {
                sum = sum.wrapping_add(*cache.lookup(black_box(k)).unwrap());
            }
            sum
        })
    });
    g.bench_function("std_hashmap_siphash_hit_all_keys", |b| {
        b.iter(|| {
            let mut sum = 0u32;
            for k in &keys {
                sum = sum.wrapping_add(*std_map.get(black_box(k)).unwrap());
            }
            sum
        })
    });
    g.finish();
}

criterion_group!(benches, lookup);
criterion_main!(benches);
