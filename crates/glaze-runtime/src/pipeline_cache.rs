//! The disk pipeline cache: the driver's compiled pipelines kept between
//! runs (`wgpu::PipelineCache`, Vulkan's `VkPipelineCache`), where the
//! adapter offers it (`Features::PIPELINE_CACHE`).
//!
//! The file is the driver's data in glaze's envelope — a magic, the
//! adapter's cache key, and an xxh3-128 hash of the data — because wgpu
//! checks its own header but not the data behind it, and handing a driver
//! corrupted data is undefined. A file that is truncated, corrupted, for
//! another adapter or driver, or unreadable is ignored with a note; the
//! cache then starts empty. Never a crash.

use std::path::{Path, PathBuf};

use crate::Gpu;

const MAGIC: &[u8; 8] = b"GLAZEPC1";

/// The envelope: magic, key length (u32 LE), key, data length (u64 LE),
/// hash (16 bytes), data.
fn wrap(key: &str, data: &[u8]) -> Vec<u8> {
    let mut out = Vec::with_capacity(data.len() + key.len() + 36);
    out.extend_from_slice(MAGIC);
    out.extend_from_slice(&(key.len() as u32).to_le_bytes());
    out.extend_from_slice(key.as_bytes());
    out.extend_from_slice(&(data.len() as u64).to_le_bytes());
    out.extend_from_slice(&xxhash_rust::xxh3::xxh3_128(data).to_le_bytes());
    out.extend_from_slice(data);
    out
}

/// The data inside an envelope made for `key`, or why not.
fn unwrap<'a>(key: &str, bytes: &'a [u8]) -> Result<&'a [u8], &'static str> {
    let rest = bytes
        .strip_prefix(MAGIC)
        .ok_or("not a glaze pipeline cache")?;
    let (len, rest) = rest.split_at_checked(4).ok_or("truncated")?;
    let len = u32::from_le_bytes(len.try_into().expect("4 bytes")) as usize;
    let (k, rest) = rest.split_at_checked(len).ok_or("truncated")?;
    if k != key.as_bytes() {
        return Err("made for another adapter or driver");
    }
    let (size, rest) = rest.split_at_checked(8).ok_or("truncated")?;
    let size = u64::from_le_bytes(size.try_into().expect("8 bytes"));
    let (hash, data) = rest.split_at_checked(16).ok_or("truncated")?;
    if (data.len() as u64) < size {
        return Err("truncated");
    }
    if data.len() as u64 > size {
        return Err("corrupted (longer than it says)");
    }
    if u128::from_le_bytes(hash.try_into().expect("16 bytes")) != xxhash_rust::xxh3::xxh3_128(data)
    {
        return Err("corrupted (its hash does not match)");
    }
    Ok(data)
}

/// The largest pipeline cache glaze reads back (drivers' caches of a
/// project's pipelines are a few MiB).
pub const MAX_PIPELINE_CACHE_BYTES: u64 = 256 << 20;

/// A pipeline cache in use, and the file it is saved to.
#[derive(Clone)]
pub(crate) struct DiskCache {
    pub cache: wgpu::PipelineCache,
    key: String,
    path: PathBuf,
}

impl Gpu {
    /// Uses (and later saves, `save_pipeline_cache`) a pipeline cache file
    /// in `dir`, named by the adapter's cache key. Returns notes: why
    /// there is none (the adapter offers none), or why a file was ignored.
    pub fn use_pipeline_cache(&mut self, dir: &Path) -> Vec<String> {
        let mut notes = Vec::new();
        let key = wgpu::util::pipeline_cache_key(&self.adapter);
        let (Some(key), true) = (
            key,
            self.device
                .features()
                .contains(wgpu::Features::PIPELINE_CACHE),
        ) else {
            notes.push(format!(
                "{} ({}) offers no pipeline cache: pipelines are compiled every run",
                self.adapter.name, self.backend
            ));
            return notes;
        };
        let path = dir.join(format!("{key}.glaze-pipelines"));
        // Bounded and regular files only: a FIFO there would block, a link
        // to /dev/zero never end.
        let bytes =
            match glaze_compile::read_bounded(&path, MAX_PIPELINE_CACHE_BYTES, "pipeline caches") {
                Ok(b) => Some(b),
                Err(why) if path.exists() => {
                    notes.push(format!(
                        "pipeline cache `{}` ignored: {why}; starting an empty one",
                        path.display()
                    ));
                    None
                }
                Err(_) => None,
            };
        let data = match bytes.as_deref().map(|b| unwrap(&key, b)) {
            None => None,
            Some(Ok(d)) => Some(d),
            Some(Err(why)) => {
                notes.push(format!(
                    "pipeline cache `{}` ignored: {why}; starting an empty one",
                    path.display()
                ));
                None
            }
        };
        // SAFETY: `data` is what `get_data` returned for an adapter with
        // this cache key (the envelope's key and hash say so); wgpu and the
        // driver check its header again, and with `fallback` an unusable
        // cache is replaced by an empty one.
        let cache = self.scoped(|| unsafe {
            self.device
                .create_pipeline_cache(&wgpu::PipelineCacheDescriptor {
                    label: Some("glaze pipelines"),
                    data,
                    fallback: true,
                })
        });
        match cache {
            Ok(cache) => self.pipeline_cache = Some(DiskCache { cache, key, path }),
            Err(e) => notes.push(format!("no pipeline cache: {e}")),
        }
        notes
    }

    /// The cache pipelines are created through, if any (glaze's and an
    /// engine's alike).
    pub fn pipeline_cache(&self) -> Option<&wgpu::PipelineCache> {
        self.pipeline_cache.as_ref().map(|c| &c.cache)
    }

    /// Writes the pipeline cache to its file (atomically); `Ok(None)`
    /// where there is none.
    pub fn save_pipeline_cache(&self) -> std::io::Result<Option<PathBuf>> {
        let Some(c) = &self.pipeline_cache else {
            return Ok(None);
        };
        let Some(data) = c.cache.get_data() else {
            return Ok(None);
        };
        if let Some(dir) = c.path.parent() {
            std::fs::create_dir_all(dir)?;
        }
        glaze_compile::write_atomic(&c.path, &wrap(&c.key, &data))?;
        Ok(Some(c.path.clone()))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_envelope_refuses_what_it_did_not_make() {
        let w = wrap("lavapipe", b"driver data");
        assert_eq!(unwrap("lavapipe", &w), Ok(&b"driver data"[..]));
        assert!(unwrap("radv", &w).is_err());
        for n in 0..w.len() {
            assert!(unwrap("lavapipe", &w[..n]).is_err(), "truncated at {n}");
        }
        let mut flipped = w.clone();
        *flipped.last_mut().unwrap() ^= 1;
        assert_eq!(
            unwrap("lavapipe", &flipped),
            Err("corrupted (its hash does not match)")
        );
    }
}
