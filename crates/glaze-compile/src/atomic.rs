//! Writing a file so that a reader never sees it torn: a temporary file
//! in the same directory renamed over the name (atomic on POSIX file
//! systems), and one durability barrier for many files written at once.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

static TEMP: AtomicU64 = AtomicU64::new(0);

/// Writes `bytes` to `path` through a temporary file and a rename, so
/// that `path` holds the old content or the new, never part of either.
/// The data is on disk before the rename.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    write_renamed(path, bytes, true)
}

/// Makes the files just written under `dir` (`written`: renamed in or
/// written in place, not yet synced) durable: one `syncfs` on Linux, else
/// each file's own sync. A build's shaders pass
/// this barrier before the manifest that lists them is renamed into
/// place, so after a crash the manifest never lists a file whose data
/// was lost (one fsync per shader was 0.5 ms each: 6 s of a 12,800-variant
/// build).
pub(crate) fn sync_written(dir: &Path, written: &[PathBuf]) -> std::io::Result<()> {
    #[cfg(target_os = "linux")]
    {
        use std::os::fd::AsRawFd;
        let _ = written;
        let d = std::fs::File::open(dir)?;
        // SAFETY: `d` is an open file descriptor for the call's duration.
        if unsafe { libc::syncfs(d.as_raw_fd()) } != 0 {
            return Err(std::io::Error::last_os_error());
        }
        Ok(())
    }
    #[cfg(not(target_os = "linux"))]
    {
        let _ = dir;
        for p in written {
            std::fs::File::open(p)?.sync_all()?;
        }
        Ok(())
    }
}

/// As `write_atomic`; with `sync` false the data may still be in the
/// page cache when the name appears (`sync_written` is the barrier).
pub(crate) fn write_renamed(path: &Path, bytes: &[u8], sync: bool) -> std::io::Result<()> {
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
        if sync {
            f.sync_all()?;
        }
        std::fs::rename(&temp, path)
    })();
    if result.is_err() {
        let _ = std::fs::remove_file(&temp);
    }
    result
}
