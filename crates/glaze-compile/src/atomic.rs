//! Writing a file so that a reader never sees it torn: a temporary file
//! in the same directory renamed over the name (atomic on POSIX file
//! systems), and one durability barrier for many files written at once.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

static TEMP: AtomicU64 = AtomicU64::new(0);

/// Writes `bytes` to `path` through a temporary file and a rename, so
/// that `path` holds the old content or the new, never part of either.
/// The data is on disk before the rename. Where `path` is (or links to)
/// something other than a regular file, it is never replaced: a
/// character device or a FIFO (`/dev/null`, `/dev/stdout`, a pipe a build
/// system reads) is written through, anything else is an error.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    match std::fs::metadata(path) {
        Ok(m) if !m.is_file() => write_through(path, &m, bytes),
        _ => write_renamed(path, bytes, true),
    }
}

/// Writes into what `path` names without replacing it, where that is a
/// device or a pipe.
fn write_through(path: &Path, meta: &std::fs::Metadata, bytes: &[u8]) -> std::io::Result<()> {
    #[cfg(unix)]
    {
        use std::os::unix::fs::FileTypeExt;
        let t = meta.file_type();
        if t.is_char_device() || t.is_fifo() {
            let mut f = std::fs::OpenOptions::new().write(true).open(path)?;
            return f.write_all(bytes);
        }
    }
    let _ = meta;
    Err(std::io::Error::other(
        "it exists and is not a regular file (nor a device or a pipe to write through); glaze replaces only files",
    ))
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

#[cfg(test)]
mod tests {
    use super::*;

    /// Regression: `--depfile /dev/null` as root replaced the system's
    /// /dev/null with a regular file.
    #[cfg(unix)]
    #[test]
    fn a_device_is_written_through_never_replaced() {
        use std::os::unix::fs::FileTypeExt;
        let null = Path::new("/dev/null");
        if !null.exists() {
            return;
        }
        write_atomic(null, b"depfile text").unwrap();
        let t = std::fs::metadata(null).unwrap().file_type();
        assert!(t.is_char_device(), "/dev/null is still a device");
    }

    #[test]
    fn a_directory_in_the_way_is_an_error_and_stays() {
        let dir = std::env::temp_dir().join(format!("glaze-atomic-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(dir.join("out.png")).unwrap();
        let e = write_atomic(&dir.join("out.png"), b"png").unwrap_err();
        assert!(e.to_string().contains("not a regular file"), "{e}");
        assert!(dir.join("out.png").is_dir());
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn a_file_is_replaced_whole() {
        let dir = std::env::temp_dir().join(format!("glaze-atomic-f-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        let p = dir.join("a.txt");
        write_atomic(&p, b"old").unwrap();
        write_atomic(&p, b"new").unwrap();
        assert_eq!(std::fs::read(&p).unwrap(), b"new");
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
