//! File helpers shared by tests that build a project in a temporary
//! directory (std only, so any test crate can include it).

#![allow(dead_code)]

use std::path::Path;

/// Copies the tree at `from` into `to`, creating directories as needed.
pub fn copy_dir(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).unwrap();
    for e in std::fs::read_dir(from).unwrap() {
        let e = e.unwrap();
        let t = to.join(e.file_name());
        if e.file_type().unwrap().is_dir() {
            copy_dir(&e.path(), &t);
        } else {
            std::fs::copy(e.path(), &t).unwrap();
        }
    }
}
