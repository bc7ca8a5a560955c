//! The variant cache: variants by key, with statistics and a miss log.
//!
//! The map is generic over what it stores so the lookup path can be
//! measured without a GPU (benches/lookup.rs). Keys hash with FxHash: a
//! `VariantKey` is 64 bytes of small integers chosen by the program, not
//! by an attacker, so SipHash's DoS resistance buys nothing here.

use std::time::Duration;

use glaze_compile::{MissLog, MissRecord, VariantKey};
use rustc_hash::FxHashMap;

/// Counters of a cache's use.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Stats {
    pub hits: u64,
    pub misses: u64,
    /// Variants compiled in-process (misses that were filled).
    pub compiled: u64,
    /// Variants loaded from an offline build.
    pub prewarmed: u64,
    /// Total time spent compiling (generation, validation, pipeline).
    pub compile_time: Duration,
    /// Runs of a hoist compute shader: once per variant and distinct
    /// material parameter values, not per frame.
    pub hoist_evaluations: u64,
}

/// Variants by key. A hit allocates nothing.
pub struct VariantCache<V> {
    map: FxHashMap<VariantKey, V>,
    stats: Stats,
    misses: Vec<MissRecord>,
}

impl<V> Default for VariantCache<V> {
    fn default() -> Self {
        Self {
            map: FxHashMap::default(),
            stats: Stats::default(),
            misses: Vec::new(),
        }
    }
}

impl<V> VariantCache<V> {
    /// Looks a variant up, counting a hit or a miss.
    #[inline]
    pub fn lookup(&mut self, key: &VariantKey) -> Option<&V> {
        match self.map.get(key) {
            Some(v) => {
                self.stats.hits += 1;
                Some(v)
            }
            None => {
                self.stats.misses += 1;
                None
            }
        }
    }

    /// Looks up without counting.
    #[inline]
    pub fn peek(&self, key: &VariantKey) -> Option<&V> {
        self.map.get(key)
    }

    pub fn insert(&mut self, key: VariantKey, value: V) -> &V {
        self.map.entry(key).or_insert(value)
    }

    pub fn len(&self) -> usize {
        self.map.len()
    }

    pub fn is_empty(&self) -> bool {
        self.map.is_empty()
    }

    /// Every cached variant, in no particular order.
    pub fn iter(&self) -> impl Iterator<Item = (&VariantKey, &V)> {
        self.map.iter()
    }

    pub fn stats(&self) -> &Stats {
        &self.stats
    }

    pub fn stats_mut(&mut self) -> &mut Stats {
        &mut self.stats
    }

    /// Records a miss for the log (once per variant).
    pub fn record_miss(&mut self, miss: MissRecord) {
        if !self.misses.contains(&miss) {
            self.misses.push(miss);
        }
    }

    /// Every variant that missed, sorted, for the next offline build.
    pub fn miss_log(&self) -> MissLog {
        let mut variants = self.misses.clone();
        // Sorted by their JSON text: the log is the same for the same needs.
        variants.sort_by_cached_key(|m| serde_json::to_string(m).unwrap_or_default());
        MissLog { variants }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use glaze_compile::Count;

    fn key(m: u32) -> VariantKey {
        let lights = glaze_compile::LightKey::new([(0, Count::Exact(1))]).unwrap();
        VariantKey::new(m, 0, lights)
    }

    #[test]
    fn hits_and_misses_are_counted() {
        let mut c = VariantCache::default();
        assert!(c.lookup(&key(0)).is_none());
        c.insert(key(0), 7u32);
        assert_eq!(c.lookup(&key(0)), Some(&7));
        assert_eq!(c.lookup(&key(0)), Some(&7));
        assert_eq!((c.stats().hits, c.stats().misses), (2, 1));
        assert!(c.peek(&key(1)).is_none());
        assert_eq!(c.stats().misses, 1, "peek does not count");
    }

    #[test]
    fn miss_log_round_trips_and_is_deduplicated() {
        let mut c: VariantCache<()> = VariantCache::default();
        let m = MissRecord {
            material: "gooch".into(),
            workflow: "linear".into(),
            output: "premultiplied".into(),
            features: Default::default(),
            lights: [("directional".to_string(), Count::Exact(1))].into(),
        };
        c.record_miss(m.clone());
        c.record_miss(m.clone());
        let log = c.miss_log();
        assert_eq!(log.variants, [m]);
        assert_eq!(MissLog::from_json(&log.to_json()).unwrap(), log);
    }
}
