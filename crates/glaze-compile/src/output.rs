//! Writing a build's output so that a reader never sees it torn.
//!
//! Every file is written to a temporary file in the same directory and
//! renamed over its name (atomic on POSIX file systems), shaders before
//! the manifest that lists them; only then are the shaders that the
//! previous manifest listed and this one does not removed. A build killed
//! at any moment leaves the previous complete output or the new one, and
//! files glaze did not write are never touched. Builds into one output
//! directory take turns through an exclusive lock on `OUT/.glaze.lock`.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

use crate::build::{BuildOutput, Manifest};

static TEMP: AtomicU64 = AtomicU64::new(0);

/// Writes `bytes` to `path` through a temporary file and a rename, so
/// that `path` holds the old content or the new, never part of either.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    let dir = path.parent().filter(|d| !d.as_os_str().is_empty());
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    let temp = dir.unwrap_or(Path::new(".")).join(format!(
        ".{name}.tmp-{}-{}",
        std::process::id(),
        TEMP.fetch_add(1, Ordering::Relaxed)
    ));
    let result = (|| {
        let mut f = std::fs::File::create(&temp)?;
        f.write_all(bytes)?;
        f.sync_all()?;
        std::fs::rename(&temp, path)
    })();
    if result.is_err() {
        let _ = std::fs::remove_file(&temp);
    }
    result
}

/// The files a manifest in `out` lists (paths relative to `out`), if it
/// is a glaze manifest.
fn listed(out: &Path) -> Vec<PathBuf> {
    let Ok(text) = std::fs::read_to_string(out.join("manifest.json")) else {
        return Vec::new();
    };
    let Ok(m) = serde_json::from_str::<Manifest>(&text) else {
        return Vec::new();
    };
    let mut files: Vec<PathBuf> = Vec::new();
    for v in &m.variants {
        files.push(PathBuf::from(&v.wgsl));
        if let Some(h) = &v.hoist {
            files.push(PathBuf::from(&h.wgsl));
        }
    }
    files
}

/// A file a manifest may name: `shaders/<32 hex digits>.wgsl`, nothing else.
fn is_shader_path(p: &Path) -> bool {
    let mut c = p.components();
    let (Some(std::path::Component::Normal(d)), Some(std::path::Component::Normal(f)), None) =
        (c.next(), c.next(), c.next())
    else {
        return false;
    };
    let f = f.to_string_lossy();
    d == "shaders"
        && f.strip_suffix(".wgsl")
            .is_some_and(|h| h.len() == 32 && h.bytes().all(|b| b.is_ascii_hexdigit()))
}

impl BuildOutput {
    /// Writes `manifest.json` and `shaders/<hash>.wgsl` into `out`,
    /// atomically and under the output's lock, then removes the shaders
    /// the previous manifest listed that this build no longer has.
    pub fn write(&self, out: &Path) -> std::io::Result<()> {
        let dir = out.join("shaders");
        std::fs::create_dir_all(&dir)?;
        let lock = std::fs::OpenOptions::new()
            .create(true)
            .truncate(false)
            .write(true)
            .open(out.join(".glaze.lock"))?;
        lock.lock()?;
        let previous = listed(out);
        for (hash, wgsl) in &self.shaders {
            let path = dir.join(format!("{hash}.wgsl"));
            // Unchanged files are left alone, so their timestamps tell a
            // build system that nothing downstream needs redoing.
            if std::fs::read(&path).ok().as_deref() != Some(wgsl.as_bytes()) {
                write_atomic(&path, wgsl.as_bytes())?;
            }
        }
        write_atomic(&out.join("manifest.json"), self.manifest_json().as_bytes())?;
        for rel in previous {
            let stale = rel
                .file_stem()
                .and_then(|s| s.to_str())
                .is_some_and(|h| !self.shaders.contains_key(h));
            if stale && is_shader_path(&rel) {
                match std::fs::remove_file(out.join(&rel)) {
                    Ok(()) => {}
                    Err(e) if e.kind() == std::io::ErrorKind::NotFound => {}
                    Err(e) => return Err(e),
                }
            }
        }
        drop(lock);
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn only_content_addressed_shader_paths_are_removable() {
        assert!(is_shader_path(Path::new(
            "shaders/0123456789abcdef0123456789abcdef.wgsl"
        )));
        for bad in [
            "shaders/../../etc/passwd",
            "/etc/passwd",
            "shaders/mine.wgsl",
            "manifest.json",
            "shaders/0123456789abcdef0123456789abcdef.wgsl/x",
        ] {
            assert!(!is_shader_path(Path::new(bad)), "{bad}");
        }
    }
}
