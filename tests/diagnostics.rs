//! The diagnostics corpus: every file under tests/diagnostics is a mistake
//! a user could make. `glaze check` on it must fail with a located message
//! (file:line:col) and never panic; the rendered text is snapshotted.

mod common;

use std::path::{Path, PathBuf};

use glaze_compile::{DEFAULT_LIGHTS, LoadOptions};

fn corpus(dir: &str, ext: &str) -> Vec<PathBuf> {
    common::at_root();
    let mut files: Vec<PathBuf> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == ext))
        .collect();
    files.sort();
    files
}

fn check(file: &Path) -> String {
    let mut opts = LoadOptions::new("materials", "templates");
    opts.extra_files = vec![file.to_path_buf()];
    match glaze_compile::check(&opts, DEFAULT_LIGHTS, glaze_compile::DEFAULT_MAX_VARIANTS) {
        Ok(n) => panic!("{} passed the check ({n} variants)", file.display()),
        Err(report) => report.render(),
    }
}

fn run_corpus(dir: &str, ext: &str, at_least: usize) {
    let files = corpus(dir, ext);
    assert!(files.len() >= at_least, "{dir} holds {} cases", files.len());
    for file in &files {
        let text = check(file);
        let shown = file.to_string_lossy().replace('\\', "/");
        // Every case names its own file with a line and column, except
        // the one whose file cannot be read: that names the path it tried.
        assert!(
            text.contains(&format!("{shown}:")) || text.contains("cannot read"),
            "{shown}: diagnostics do not point at the file:\n{text}"
        );
        let name = file.file_stem().unwrap().to_string_lossy().into_owned();
        insta::with_settings!({ snapshot_suffix => name, prepend_module_to_snapshot => false }, {
            insta::assert_snapshot!(ext, text);
        });
    }
}

#[test]
fn material_mistakes_are_located_and_explained() {
    run_corpus("tests/diagnostics/materials", "toml", 30);
}

#[test]
fn template_mistakes_are_located_at_the_template() {
    run_corpus("tests/diagnostics/templates", "wgsl", 5);
}

#[test]
fn shipped_files_check_clean() {
    common::at_root();
    let mut opts = LoadOptions::new("materials", "templates");
    opts.extra_files = corpus("materials", "toml");
    let n = glaze_compile::check(&opts, DEFAULT_LIGHTS, glaze_compile::DEFAULT_MAX_VARIANTS)
        .unwrap_or_else(|r| panic!("{}", r.render()));
    assert!(n > 0);
}

#[test]
fn library_manifest_mistakes_are_located_in_library_toml() {
    common::at_root();
    let mut cases: Vec<PathBuf> = std::fs::read_dir("tests/diagnostics/library")
        .unwrap()
        .map(|e| e.unwrap().path().join("library.toml"))
        .collect();
    cases.sort();
    assert!(cases.len() >= 3);
    for file in &cases {
        let text = check(file);
        let shown = file.to_string_lossy().replace('\\', "/");
        assert!(text.contains(&format!("{shown}:")), "{shown}:\n{text}");
        let name = file
            .parent()
            .unwrap()
            .file_name()
            .unwrap()
            .to_string_lossy()
            .into_owned();
        insta::with_settings!({ snapshot_suffix => name, prepend_module_to_snapshot => false }, {
            insta::assert_snapshot!("library", text);
        });
    }
}
