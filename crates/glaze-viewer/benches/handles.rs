//! The embedding API's per-frame path: from a variant handle and a target
//! handle to the pipeline, warm. Its peer is the floor an engine would
//! write itself — the same `(VariantKey, target)` keys in a foldhash map
//! (Bevy's maps) holding the same pipelines.
//!
//! `cargo bench -p glaze-viewer --bench handles`

use std::collections::HashMap;
use std::hint::black_box;
use std::path::Path;

use criterion::{Criterion, criterion_group, criterion_main};
use glaze_compile::{LoadOptions, Project};
use glaze_runtime::Materials;
use glaze_viewer::engine::{Device, target};

fn bench(c: &mut Criterion) {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let p = Project::load(&LoadOptions::new(
        root.join("materials"),
        root.join("templates"),
    ))
    .unwrap();
    let d = Device::open(wgpu::Backends::VULKAN).expect("a Vulkan adapter (lavapipe)");
    let mut m = Materials::new(d.gpu().unwrap(), p.clone());
    let rim = m.material("gooch-rim").unwrap();
    let lambert = m.material("lambert").unwrap();
    // A frame's worth of distinct variants: 2 materials x light counts.
    let mut variants = Vec::new();
    for n in 0..4u32 {
        variants.push(
            m.variant_handle(rim, &[("rim", "true")], &[("directional", 1), ("point", n)])
                .unwrap(),
        );
        variants.push(
            m.variant_handle(lambert, &[], &[("directional", 1), ("point", n)])
                .unwrap(),
        );
    }
    let targets = [
        m.target(target(wgpu::TextureFormat::Bgra8UnormSrgb)),
        m.target(target(wgpu::TextureFormat::Rgba16Float)),
    ];
    let mut peer: HashMap<_, wgpu::RenderPipeline, foldhash::fast::RandomState> =
        HashMap::default();
    for v in &variants {
        for (i, t) in targets.iter().enumerate() {
            let pipe = m.pipeline(*v, *t).unwrap().clone();
            peer.insert((m.variant_key(*v).unwrap(), i as u32), pipe);
        }
    }
    // 16 (variant, target) pairs visited in turn, indexed by a mask so
    // that the loop adds no division.
    let pairs: Vec<_> = variants
        .iter()
        .flat_map(|v| targets.iter().map(move |t| (*v, *t)))
        .collect();
    let keys: Vec<_> = variants
        .iter()
        .flat_map(|v| (0..2u32).map(move |t| (*v, t)))
        .map(|(v, t)| (m.variant_key(v).unwrap(), t))
        .collect();
    assert_eq!(pairs.len(), 16);
    let mut g = c.benchmark_group("handles to pipeline (16 pipelines)");
    let mut i = 0usize;
    g.bench_function("Materials::pipeline (&mut)", |b| {
        b.iter(|| {
            i = i.wrapping_add(1);
            let (v, t) = pairs[i & 15];
            black_box(m.pipeline(black_box(v), black_box(t)).ok());
        })
    });
    g.bench_function("Materials::cached_pipeline (&self)", |b| {
        b.iter(|| {
            i = i.wrapping_add(1);
            let (v, t) = pairs[i & 15];
            black_box(m.cached_pipeline(black_box(v), black_box(t)).ok());
        })
    });
    g.bench_function("peer: foldhash map of (VariantKey, target)", |b| {
        b.iter(|| {
            i = i.wrapping_add(1);
            black_box(peer.get(black_box(&keys[i & 15])));
        })
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
