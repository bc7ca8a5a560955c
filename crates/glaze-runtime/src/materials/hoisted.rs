//! The hoisted values evaluated so far, by variant and parameter bytes:
//! bounded, least recently used out, and looked up without allocating.

use std::collections::HashMap;

use glaze_compile::VariantKey;

/// Parameter sets kept per renderer: enough for every object of a large
/// scene to have its own, small enough (a uniform buffer of at most a few
/// hundred bytes each) that memory stays bounded as parameters animate.
pub const HOISTED_CAPACITY: usize = 4096;

struct Entry {
    params: Vec<u8>,
    buffer: wgpu::Buffer,
    used: u64,
}

/// Keyed by the variant and a 128-bit hash of the parameter bytes; the
/// bytes are kept and compared, so equal hashes of different bytes are a
/// miss, never another object's values.
pub(crate) struct HoistedValues {
    map: HashMap<(VariantKey, u128), Entry, rustc_hash::FxBuildHasher>,
    clock: u64,
    capacity: usize,
}

impl HoistedValues {
    pub fn new(capacity: usize) -> Self {
        Self {
            map: HashMap::default(),
            clock: 0,
            capacity: capacity.max(1),
        }
    }

    pub fn get(&mut self, key: VariantKey, params: &[u8]) -> Option<wgpu::Buffer> {
        self.clock += 1;
        let e = self
            .map
            .get_mut(&(key, xxhash_rust::xxh3::xxh3_128(params)))?;
        if e.params != params {
            return None;
        }
        e.used = self.clock;
        Some(e.buffer.clone())
    }

    pub fn insert(&mut self, key: VariantKey, params: &[u8], buffer: wgpu::Buffer) {
        if self.map.len() >= self.capacity {
            // The least recently used goes: O(n) on an insert past the
            // bound only, never on a lookup.
            if let Some(oldest) = self.map.iter().min_by_key(|(_, e)| e.used).map(|(k, _)| *k) {
                self.map.remove(&oldest);
            }
        }
        self.clock += 1;
        self.map.insert(
            (key, xxhash_rust::xxh3::xxh3_128(params)),
            Entry {
                params: params.to_vec(),
                buffer,
                used: self.clock,
            },
        );
    }

    pub fn len(&self) -> usize {
        self.map.len()
    }
}
