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
//!
//! An entry is trusted only as far as it checks: its first line names
//! its key and an xxh3-128 checksum of the key and the body, so a damaged
//! entry, or one copied or swapped to another key's name, is a miss that
//! the build notes (`Cache::damaged`) and rebuilds. The checksum finds
//! damage, not malice: share a cache only between machines that trust
//! each other. File names are never taken from an entry (a target's
//! suffixes are glaze's own).

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex};

use serde::{Deserialize, Serialize};

/// What an entry's key includes besides the shader: glaze's version, the
/// version of naga that validated it, and the entry format.
pub const CACHE_VERSION: &str = concat!(
    "glaze ",
    env!("CARGO_PKG_VERSION"),
    "; naga ",
    "30.0.2",
    "; entries 2"
);

/// The largest cache entry read: a variant's facts are a few KiB, its
/// cross-compiled files at most a few MiB.
pub const MAX_ENTRY_BYTES: u64 = 64 << 20;

/// The first word of an entry's header line.
const MAGIC: &str = "glaze-cache-entry";

/// A cache directory (`glaze build --cache DIR`).
#[derive(Clone, Debug)]
pub struct Cache {
    dir: PathBuf,
    /// Entries found damaged by this handle's reads (shared by clones),
    /// each once however often it is read.
    damaged: Arc<Mutex<BTreeSet<PathBuf>>>,
}

impl Cache {
    pub fn new(dir: impl Into<PathBuf>) -> Self {
        Self {
            dir: dir.into(),
            damaged: Arc::default(),
        }
    }

    /// The entries that were there but did not check (their checksum, key
    /// or body), sorted (builds read in parallel): each was a miss and
    /// was rebuilt.
    pub fn damaged(&self) -> Vec<PathBuf> {
        self.damaged
            .lock()
            .map(|d| d.iter().cloned().collect())
            .unwrap_or_default()
    }

    pub fn dir(&self) -> &Path {
        &self.dir
    }

    /// The key of a shader's entry (by its WGSL) for a kind of fact.
    fn key(kind: &str, wgsl: &str) -> String {
        let mut h = xxhash_rust::xxh3::Xxh3::new();
        h.update(CACHE_VERSION.as_bytes());
        h.update(&[0]);
        h.update(kind.as_bytes());
        h.update(&[0]);
        h.update(wgsl.as_bytes());
        format!("{:032x}", h.digest128())
    }

    fn path_of(&self, key: &str) -> PathBuf {
        self.dir.join(&key[..2]).join(format!("{key}.json"))
    }

    #[cfg(test)]
    fn path(&self, kind: &str, wgsl: &str) -> PathBuf {
        self.path_of(&Self::key(kind, wgsl))
    }

    fn checksum(key: &str, body: &[u8]) -> String {
        let mut h = xxhash_rust::xxh3::Xxh3::new();
        h.update(key.as_bytes());
        h.update(&[0]);
        h.update(body);
        format!("{:032x}", h.digest128())
    }

    /// The fact of `kind` for this shader, if an entry holds one that
    /// checks; `None` (a miss) otherwise.
    pub fn get<T: for<'de> Deserialize<'de>>(&self, kind: &str, wgsl: &str) -> Option<T> {
        let key = Self::key(kind, wgsl);
        let path = self.path_of(&key);
        // Bounded, regular files only: a FIFO or a link to /dev/zero in a
        // shared cache is a miss, never a hang.
        match std::fs::symlink_metadata(&path) {
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => return None,
            _ => {}
        }
        let checked = crate::project::read_bounded(&path, MAX_ENTRY_BYTES, "cache entries")
            .ok()
            .and_then(|bytes| {
                let at = bytes.iter().position(|&b| b == b'\n')?;
                let header = std::str::from_utf8(&bytes[..at]).ok()?;
                let body = &bytes[at + 1..];
                let mut words = header.split(' ');
                let ok = words.next() == Some(MAGIC)
                    && words.next() == Some(key.as_str())
                    && words.next() == Some(Self::checksum(&key, body).as_str())
                    && words.next().is_none();
                ok.then(|| serde_json::from_slice::<T>(body).ok()).flatten()
            });
        if checked.is_none()
            && let Ok(mut d) = self.damaged.lock()
        {
            d.insert(path);
        }
        checked
    }

    /// Stores an entry; a failure to write only costs the next build time.
    pub fn put<T: Serialize>(&self, kind: &str, wgsl: &str, value: &T) {
        let key = Self::key(kind, wgsl);
        let path = self.path_of(&key);
        let Some(dir) = path.parent() else { return };
        if std::fs::create_dir_all(dir).is_err() {
            return;
        }
        // Renamed into place but not synced: an entry lost or emptied by
        // a crash is unreadable, which is a miss (one fsync per entry
        // was half of a 12,800-variant build's time).
        if let Ok(body) = serde_json::to_vec(value) {
            let mut bytes = format!("{MAGIC} {key} {}\n", Self::checksum(&key, &body)).into_bytes();
            bytes.extend_from_slice(&body);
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
        assert_eq!(c.damaged(), vec![c.path("hoist", "fn x() {}")]);
        std::fs::remove_dir_all(&dir).unwrap();
    }

    /// What would block or never end at an entry's name is a miss, read
    /// no further: a FIFO, a link to /dev/zero, a file past the bound.
    #[cfg(unix)]
    #[test]
    fn a_fifo_or_an_endless_file_at_an_entry_is_a_miss_not_a_hang() {
        let dir = std::env::temp_dir().join(format!("glaze-cache-fifo-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        let c = Cache::new(&dir);
        c.put("hoist", "fn y() {}", &HoistFacts { size: 16 });
        let path = c.path("hoist", "fn y() {}");
        let fifo = |p: &Path| {
            let ok = std::process::Command::new("mkfifo")
                .arg(p)
                .status()
                .unwrap();
            assert!(ok.success());
        };
        let zero = |p: &Path| std::os::unix::fs::symlink("/dev/zero", p).unwrap();
        let huge = |p: &Path| {
            std::fs::File::create(p)
                .unwrap()
                .set_len(MAX_ENTRY_BYTES + 1)
                .unwrap()
        };
        for make in [&fifo as &dyn Fn(&Path), &zero, &huge] {
            std::fs::remove_file(&path).unwrap();
            make(&path);
            assert_eq!(c.get::<HoistFacts>("hoist", "fn y() {}"), None);
        }
        std::fs::remove_dir_all(&dir).unwrap();
    }

    /// An entry that still parses but was changed, or that is another
    /// key's entry under this key's name, is a miss the cache notes.
    #[test]
    fn a_damaged_entry_that_still_parses_is_a_miss() {
        let dir = std::env::temp_dir().join(format!("glaze-cache-damage-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        let c = Cache::new(&dir);
        c.put("hoist", "fn a() {}", &HoistFacts { size: 16 });
        c.put("hoist", "fn b() {}", &HoistFacts { size: 32 });
        let (a, b) = (c.path("hoist", "fn a() {}"), c.path("hoist", "fn b() {}"));
        let good_a = std::fs::read(&a).unwrap();
        // A changed byte of the body: `16` becomes `17`, still JSON.
        let text = String::from_utf8(good_a.clone()).unwrap();
        std::fs::write(&a, text.replace("16", "17")).unwrap();
        assert_eq!(c.get::<HoistFacts>("hoist", "fn a() {}"), None);
        // Two entries swapped: each checks as itself, not as the other.
        std::fs::write(&a, std::fs::read(&b).unwrap()).unwrap();
        assert_eq!(c.get::<HoistFacts>("hoist", "fn a() {}"), None);
        // A byte appended; a header with no body.
        std::fs::write(&a, [&good_a[..], b" "].concat()).unwrap();
        assert_eq!(c.get::<HoistFacts>("hoist", "fn a() {}"), None);
        std::fs::write(&a, b"glaze-cache-entry").unwrap();
        assert_eq!(c.get::<HoistFacts>("hoist", "fn a() {}"), None);
        // One entry, named once however often it was read damaged.
        assert_eq!(c.damaged(), vec![a.clone()]);
        // The untouched entry, and the restored one, are hits.
        assert_eq!(
            c.get::<HoistFacts>("hoist", "fn b() {}"),
            Some(HoistFacts { size: 32 })
        );
        std::fs::write(&a, &good_a).unwrap();
        assert_eq!(
            c.get::<HoistFacts>("hoist", "fn a() {}"),
            Some(HoistFacts { size: 16 })
        );
        // A missing entry is a miss, not damage.
        assert_eq!(c.get::<HoistFacts>("hoist", "fn c() {}"), None);
        assert_eq!(c.damaged(), vec![a]);
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
