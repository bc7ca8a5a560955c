//! Changes to a project's files, from `notify`: `glaze watch` blocks on
//! them, the viewer polls them between frames. Debounced: an editor's save
//! is several events.

use std::path::PathBuf;
use std::sync::mpsc;
use std::time::Duration;

use notify::{RecursiveMode, Watcher};

/// Changes to files under some paths (recursively), from `notify`:
/// `glaze watch` blocks on them, the viewer polls them between frames.
pub struct Changes {
    rx: mpsc::Receiver<Vec<PathBuf>>,
    watcher: notify::RecommendedWatcher,
    /// Watched with everything under them.
    trees: Vec<PathBuf>,
    /// Watched for their own entries (`add`).
    dirs: std::collections::BTreeSet<PathBuf>,
}

impl Changes {
    pub fn new(paths: &[PathBuf]) -> Result<Self, String> {
        let (tx, rx) = mpsc::channel();
        let mut watcher = notify::recommended_watcher(move |e: notify::Result<notify::Event>| {
            if let Ok(e) = e
                && !matches!(e.kind, notify::EventKind::Access(_))
            {
                let _ = tx.send(e.paths);
            }
        })
        .map_err(|e| format!("cannot watch: {e}"))?;
        for p in paths {
            watcher
                .watch(p, RecursiveMode::Recursive)
                .map_err(|e| format!("cannot watch `{}`: {e}", p.display()))?;
        }
        Ok(Self {
            rx,
            watcher,
            trees: paths.to_vec(),
            dirs: Default::default(),
        })
    }

    /// Watches the file `path` too (one a scene read: a model, an image),
    /// through its directory — an editor that saves by renaming a new file
    /// over the old one replaces what a watch on the file itself would
    /// follow — so a save of a file beside it is a change too.
    pub fn add(&mut self, path: &std::path::Path) -> Result<(), String> {
        let dir = match path.parent() {
            Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
            _ => PathBuf::from("."),
        };
        if self.dirs.contains(&dir) || self.trees.iter().any(|t| dir.starts_with(t)) {
            return Ok(());
        }
        self.watcher
            .watch(&dir, RecursiveMode::NonRecursive)
            .map_err(|e| format!("cannot watch `{}`: {e}", dir.display()))?;
        self.dirs.insert(dir);
        Ok(())
    }

    /// The paths of the next change, waiting for it.
    pub fn recv(&self) -> Result<Vec<PathBuf>, String> {
        self.rx
            .recv()
            .map_err(|_| "the watcher stopped".to_string())
    }

    /// Adds to `changed` what else changes until nothing has for
    /// `debounce`: an editor's save is several events.
    pub fn settle(&self, debounce: Duration, changed: &mut Vec<PathBuf>) {
        while let Ok(paths) = self.rx.recv_timeout(debounce) {
            changed.extend(paths);
        }
    }

    /// What changed since the last call, settled; `None` if nothing did.
    /// Never waits when nothing changed.
    pub fn poll(&self, debounce: Duration) -> Option<Vec<PathBuf>> {
        let mut changed = self.rx.try_recv().ok()?;
        self.settle(debounce, &mut changed);
        Some(changed)
    }
}
