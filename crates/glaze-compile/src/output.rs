//! Writing a build's output so that a reader never sees it torn.
//!
//! Shaders are written before the manifest that lists them, with one
//! durability barrier (`syncfs`) between the shaders and the manifest;
//! only then are the shaders that the previous manifest listed and this
//! one does not removed. The manifest, the stamp and the cross-compiled
//! files are written to a temporary file in the same directory and renamed
//! over their name (atomic on POSIX file systems). A WGSL shader's name is
//! the hash of its bytes, so it is written in place: a complete file of
//! that name never changes (it is left alone), and a torn one — a build
//! killed while writing it — is listed by no manifest and is rewritten by
//! the next build that needs it (unlinked and created anew: a link at that
//! name is never written through). A build killed at any moment leaves the
//! previous complete output or the new one, and files glaze did not write
//! are never touched. Builds into one output directory take turns through
//! an exclusive lock on `OUT/.glaze.lock`.

use std::io::Write;
use std::path::{Path, PathBuf};

use rayon::prelude::*;

use crate::atomic::{sync_written, write_atomic, write_renamed};
use crate::build::BuildOutput;
use crate::manifest::Manifest;

/// Writes `bytes` to a new file at `path`, in place. Whatever was there
/// (a shader torn by a killed build, or anything else of that name) is
/// unlinked first, never written through: a symbolic or hard link there
/// leaves the file it points to untouched, as a rename over it would.
fn write_new(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    let create = || {
        std::fs::OpenOptions::new()
            .write(true)
            .create_new(true)
            .open(path)
    };
    let mut f = match create() {
        Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => {
            std::fs::remove_file(path)?;
            create()?
        }
        r => r?,
    };
    f.write_all(bytes)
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
        files.extend(v.targets.values().flatten().map(PathBuf::from));
        if let Some(h) = &v.hoist {
            files.push(PathBuf::from(&h.wgsl));
            files.extend(h.targets.values().flatten().map(PathBuf::from));
        }
    }
    files
}

/// A file a manifest may name: `shaders/<32 hex digits><suffix>`, nothing
/// else.
fn is_shader_path(p: &Path) -> bool {
    p.to_str()
        .is_some_and(|s| crate::paths::shader_file(s).is_ok())
}

/// `OUT/.glaze-build`: the fingerprint of the inputs that made the
/// output, the hash of its manifest and the shaders it lists — what a
/// no-op build checks instead of building.
#[derive(serde::Serialize, serde::Deserialize)]
struct Stamp {
    fingerprint: String,
    manifest: String,
    shaders: Vec<String>,
    /// Cross-compiled files, relative to the output.
    files: Vec<String>,
}

fn manifest_hash(bytes: &[u8]) -> String {
    format!("{:032x}", xxhash_rust::xxh3::xxh3_128(bytes))
}

/// Whether `out` holds the complete output of inputs with this
/// fingerprint: its stamp names it, the manifest is the one it was
/// written with, and every shader is there.
pub fn up_to_date(out: &Path, fingerprint: &str) -> bool {
    let Some(stamp) = std::fs::read(out.join(".glaze-build"))
        .ok()
        .and_then(|b| serde_json::from_slice::<Stamp>(&b).ok())
    else {
        return false;
    };
    stamp.fingerprint == fingerprint
        && std::fs::read(out.join("manifest.json"))
            .is_ok_and(|m| manifest_hash(&m) == stamp.manifest)
        && stamp
            .shaders
            .iter()
            .all(|h| out.join("shaders").join(format!("{h}.wgsl")).is_file())
        && stamp.files.iter().all(|f| out.join(f).is_file())
}

impl BuildOutput {
    /// Writes `manifest.json` and `shaders/<hash>.wgsl` into `out`,
    /// atomically and under the output's lock, then removes the shaders
    /// the previous manifest listed that this build no longer has. With a
    /// fingerprint, stamps the output with it (`up_to_date`).
    pub fn write_stamped(&self, out: &Path, fingerprint: Option<&str>) -> std::io::Result<()> {
        let _ = std::fs::remove_file(out.join(".glaze-build"));
        let json = self.write_with(out)?;
        if let Some(f) = fingerprint {
            // Another build may have written between: then the manifest's
            // hash no longer matches, and the stamp only costs a rebuild.
            let stamp = Stamp {
                fingerprint: f.to_string(),
                manifest: manifest_hash(json.as_bytes()),
                shaders: self.shaders.keys().cloned().collect(),
                files: self.files.keys().cloned().collect(),
            };
            let bytes = serde_json::to_vec(&stamp).map_err(std::io::Error::other)?;
            write_atomic(&out.join(".glaze-build"), &bytes)?;
        }
        Ok(())
    }

    /// Writes `manifest.json` and `shaders/<hash>.wgsl` into `out`,
    /// atomically and under the output's lock, then removes the shaders
    /// the previous manifest listed that this build no longer has.
    pub fn write(&self, out: &Path) -> std::io::Result<()> {
        self.write_with(out).map(drop)
    }

    /// As `write`, returning the manifest's text.
    fn write_with(&self, out: &Path) -> std::io::Result<String> {
        let dir = out.join("shaders");
        std::fs::create_dir_all(&dir)?;
        let lock = std::fs::OpenOptions::new()
            .create(true)
            .truncate(false)
            .write(true)
            .open(out.join(".glaze.lock"))?;
        lock.lock()?;
        // `true`: named by the hash of its bytes (written in place).
        let files = self
            .shaders
            .iter()
            .map(|(hash, wgsl)| (dir.join(format!("{hash}.wgsl")), wgsl.as_bytes(), true))
            .chain(
                self.files
                    .iter()
                    .map(|(rel, bytes)| (out.join(rel), bytes.as_slice(), false)),
            )
            .collect::<Vec<_>>();
        // Unchanged files are left alone, so their timestamps tell a build
        // system that nothing downstream needs redoing. The manifest's text
        // and the previous manifest's list are made meanwhile (a 12,800
        // variant manifest is ~36 MB).
        let (written, (manifest, previous)) = rayon::join(
            || {
                files
                    .par_iter()
                    .map(|(path, bytes, addressed)| {
                        if std::fs::read(path).ok().as_deref() == Some(*bytes) {
                            return Ok(None);
                        }
                        if *addressed {
                            write_new(path, bytes)?;
                        } else {
                            write_renamed(path, bytes, false)?;
                        }
                        Ok(Some(path.clone()))
                    })
                    .collect::<std::io::Result<Vec<_>>>()
            },
            || rayon::join(|| self.manifest_json(), || listed(out)),
        );
        let written: Vec<PathBuf> = written?.into_iter().flatten().collect();
        if !written.is_empty() {
            sync_written(out, &written)?;
        }
        write_atomic(&out.join("manifest.json"), manifest.as_bytes())?;
        for rel in previous {
            let name = rel.to_string_lossy().replace('\\', "/");
            let kept = self.files.contains_key(&name)
                || rel
                    .file_name()
                    .and_then(|s| s.to_str())
                    .and_then(|f| f.strip_suffix(".wgsl"))
                    .is_some_and(|h| self.shaders.contains_key(h));
            if !kept && is_shader_path(Path::new(&name)) {
                match std::fs::remove_file(out.join(&rel)) {
                    Ok(()) => {}
                    Err(e) if e.kind() == std::io::ErrorKind::NotFound => {}
                    Err(e) => return Err(e),
                }
            }
        }
        drop(lock);
        Ok(manifest)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Guards `write_new`: a link at a shader's name is replaced, and the
    /// file it pointed to keeps its bytes.
    #[cfg(unix)]
    #[test]
    fn a_link_at_a_shaders_name_is_replaced_not_written_through() {
        let d = std::env::temp_dir().join(format!("glaze-write-new-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(&d).unwrap();
        let target = d.join("precious");
        std::fs::write(&target, b"keep me").unwrap();
        let (soft, hard) = (d.join("soft.wgsl"), d.join("hard.wgsl"));
        std::os::unix::fs::symlink(&target, &soft).unwrap();
        std::fs::hard_link(&target, &hard).unwrap();
        for link in [&soft, &hard] {
            write_new(link, b"fn f() {}").unwrap();
            assert_eq!(std::fs::read(link).unwrap(), b"fn f() {}");
            assert!(!std::fs::symlink_metadata(link).unwrap().is_symlink());
        }
        assert_eq!(std::fs::read(&target).unwrap(), b"keep me");
        std::fs::remove_dir_all(&d).unwrap();
    }

    #[test]
    fn only_content_addressed_shader_paths_are_removable() {
        assert!(is_shader_path(Path::new(
            "shaders/0123456789abcdef0123456789abcdef.wgsl"
        )));
        assert!(is_shader_path(Path::new(
            "shaders/0123456789abcdef0123456789abcdef.frag.glsl"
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
