//! The per-frame path of the embedding API — handles to a pipeline —
//! allocates nothing once the pipeline is made: counted by a global
//! allocator (one test in this binary, so no other thread allocates).

mod counting_alloc;

use std::path::Path;
use std::sync::atomic::Ordering;

use counting_alloc::ALLOCATIONS;
use glaze_compile::{LoadOptions, Project};
use glaze_runtime::Materials;
use glaze_viewer::engine::{Device, target};

#[test]
fn warm_pipeline_lookups_allocate_nothing() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let p = Project::load(&LoadOptions::new(
        root.join("materials"),
        root.join("templates"),
    ))
    .unwrap();
    let d = Device::open(wgpu::Backends::VULKAN).unwrap();
    let mut m = Materials::new(d.gpu().unwrap(), p.clone());
    let rim = m.material("gooch-rim").unwrap();
    let variants = [
        m.variant_handle(rim, &[("rim", "true")], &[("directional", 1), ("point", 2)])
            .unwrap(),
        m.variant_handle(rim, &[("rim", "false")], &[("directional", 1)])
            .unwrap(),
    ];
    let t = m.target(target(wgpu::TextureFormat::Bgra8UnormSrgb));
    for v in variants {
        m.pipeline(v, t).unwrap();
    }
    let before = ALLOCATIONS.load(Ordering::Relaxed);
    let mut found = 0;
    for _ in 0..1000 {
        for v in variants {
            found += usize::from(m.pipeline(v, t).is_ok());
            found += usize::from(matches!(m.cached_pipeline(v, t), Ok(Some(_))));
        }
    }
    let allocated = ALLOCATIONS.load(Ordering::Relaxed) - before;
    assert_eq!(found, 4000);
    assert_eq!(allocated, 0, "{allocated} allocations in 4000 warm lookups");
}
