//! The build cache: what naga's validation of a shader established,
//! addressed by the shader's content, kept between builds.
//!
//! A variant's WGSL is a pure function of its inputs (templates, material,
//! key, options), so its content hash addresses everything derived from
//! it: that it validates, the layouts read off its IR, its cross-compiled
//! targets. Generating the WGSL is cheap; parsing and validating it is most
//! of a build. An entry is written atomically (a temporary file renamed),
//! so builds running at once — on one machine or several sharing the
//! directory — never read a torn one; an unreadable entry is a miss.

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

/// What an entry's key includes besides the shader: glaze's version, the
/// version of naga that validated it, and the entry format.
pub const CACHE_VERSION: &str = concat!(
    "glaze ",
    env!("CARGO_PKG_VERSION"),
    "; naga ",
    "30.0.2",
    "; entries 1"
);

/// The largest cache entry read: a variant's facts are a few KiB, its
/// cross-compiled files at most a few MiB.
pub const MAX_ENTRY_BYTES: u64 = 64 << 20;

/// A cache directory (`glaze build --cache DIR`).
#[derive(Clone, Debug)]
pub struct Cache {
    dir: PathBuf,
}

impl Cache {
    pub fn new(dir: impl Into<PathBuf>) -> Self {
        Self { dir: dir.into() }
    }

    pub fn dir(&self) -> &Path {
        &self.dir
    }

    /// The entry file of a shader (by its WGSL) and a kind of fact.
    fn path(&self, kind: &str, wgsl: &str) -> PathBuf {
        let mut h = xxhash_rust::xxh3::Xxh3::new();
        h.update(CACHE_VERSION.as_bytes());
        h.update(&[0]);
        h.update(kind.as_bytes());
        h.update(&[0]);
        h.update(wgsl.as_bytes());
        let key = format!("{:032x}", h.digest128());
        self.dir.join(&key[..2]).join(format!("{key}.json"))
    }

    pub fn get<T: for<'de> Deserialize<'de>>(&self, kind: &str, wgsl: &str) -> Option<T> {
        // Bounded, regular files only: a FIFO or a link to /dev/zero in a
        // shared cache is a miss, never a hang.
        let bytes = crate::project::read_bounded(&self.path(kind, wgsl), MAX_ENTRY_BYTES).ok()?;
        serde_json::from_slice(&bytes).ok()
    }

    /// Stores an entry; a failure to write only costs the next build time.
    pub fn put<T: Serialize>(&self, kind: &str, wgsl: &str, value: &T) {
        let path = self.path(kind, wgsl);
        let Some(dir) = path.parent() else { return };
        if std::fs::create_dir_all(dir).is_err() {
            return;
        }
        // Renamed into place but not synced: an entry lost or emptied by
        // a crash is unreadable, which is a miss (one fsync per entry
        // was half of a 12,800-variant build's time).
        if let Ok(bytes) = serde_json::to_vec(value) {
            let _ = crate::atomic::write_renamed(&path, &bytes, false);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::facts::HoistFacts;

    #[test]
    fn the_key_names_the_naga_that_validated() {
        // The cache must not outlive a naga upgrade: its version is in
        // every key, and must be the one Cargo.lock builds.
        let lock = std::fs::read_to_string(
            std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../Cargo.lock"),
        )
        .unwrap();
        let needle = "name = \"naga\"\nversion = \"";
        let at = lock.find(needle).unwrap() + needle.len();
        let version = &lock[at..at + lock[at..].find('"').unwrap()];
        assert!(
            CACHE_VERSION.contains(&format!("naga {version};")),
            "{version}"
        );
    }

    #[test]
    fn a_torn_or_foreign_entry_is_a_miss() {
        let dir = std::env::temp_dir().join(format!("glaze-cache-{}", std::process::id()));
        let c = Cache::new(&dir);
        let facts = HoistFacts { size: 16 };
        c.put("hoist", "fn x() {}", &facts);
        assert_eq!(c.get::<HoistFacts>("hoist", "fn x() {}"), Some(facts));
        assert_eq!(c.get::<HoistFacts>("variant", "fn x() {}"), None);
        std::fs::write(c.path("hoist", "fn x() {}"), b"{\"si").unwrap();
        assert_eq!(c.get::<HoistFacts>("hoist", "fn x() {}"), None);
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
