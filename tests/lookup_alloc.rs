//! The renderer's per-frame key path allocates nothing once the cache is
//! warm: counted by a global allocator.

mod counting_alloc;

use std::path::Path;
use std::sync::atomic::Ordering;

use counting_alloc::ALLOCATIONS;

use glaze_compile::{Count, KeySpace, LightKey, LoadOptions, Project, Specialization};
use glaze_runtime::VariantCache;

#[test]
fn warm_key_path_and_lookups_allocate_nothing() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let p = Project::load(&LoadOptions::new(
        root.join("materials"),
        root.join("templates"),
    ))
    .unwrap();
    let keys = KeySpace::new(&p, Specialization::default());
    let gooch = keys.index("gooch").unwrap();
    let lambert = keys.index("lambert").unwrap();
    // A frame's lights: 1 directional, 3 point, 40 point:windowed (past
    // the threshold: dynamic).
    let (_, windowed) = p.library.config("point:windowed").unwrap();
    let windowed_slot = p
        .library
        .configs
        .iter()
        .position(|c| c == windowed)
        .unwrap();
    let counts = [(0usize, 1u32), (1, 3), (windowed_slot, 40)];
    let mut cache = VariantCache::default();
    let mut warm = Vec::new();
    for &m in &[gooch, lambert] {
        let l = keys.lights(&p.library, m, &counts).unwrap();
        assert_eq!(l.get(windowed_slot), Count::Dynamic);
        let k = keys.key(m, &[], l);
        cache.insert(k, vec![m; 4]);
        warm.push(k);
    }
    assert_ne!(warm[0], warm[1]);
    let before = ALLOCATIONS.load(Ordering::Relaxed);
    let mut sum = 0;
    for _ in 0..100 {
        // Once per material and frame, then once per object.
        for &m in &[gooch, lambert] {
            let l: LightKey = keys.lights(&p.library, m, &counts).unwrap();
            for _object in 0..8 {
                let k = keys.key(m, &[], l);
                sum += cache.lookup(&k).map_or(0, |v| v[0]);
            }
        }
    }
    let after = ALLOCATIONS.load(Ordering::Relaxed);
    assert_eq!(after, before, "the key path allocated");
    assert_eq!(cache.stats().hits, 1600);
    assert!(sum > 0);
}
