//! A warm lookup allocates nothing: counted by a global allocator.

use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicUsize, Ordering};

use glaze_runtime::{VariantCache, VariantKey};

struct Counting;

static ALLOCATIONS: AtomicUsize = AtomicUsize::new(0);

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

#[test]
fn warm_lookups_allocate_nothing() {
    let mut cache = VariantCache::default();
    let keys: Vec<VariantKey> = (0..64u8)
        .map(|i| VariantKey {
            material: (i % 4) as u16,
            features: (i / 4) as u32,
            lights: {
                let mut l = [0; glaze_compile::MAX_LIGHT_SLOTS];
                l[0] = i % 3;
                l[1] = i % 5;
                l
            },
        })
        .collect();
    for (i, k) in keys.iter().enumerate() {
        cache.insert(*k, vec![i; 4]);
    }
    let before = ALLOCATIONS.load(Ordering::Relaxed);
    let mut sum = 0;
    for _ in 0..100 {
        for k in &keys {
            sum += cache.lookup(k).map_or(0, |v| v[0]);
        }
    }
    let after = ALLOCATIONS.load(Ordering::Relaxed);
    assert_eq!(after, before, "lookups allocated");
    assert_eq!(cache.stats().hits, 6400);
    assert!(sum > 0);
}
