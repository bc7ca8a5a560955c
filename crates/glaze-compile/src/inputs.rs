//! What a build system watches: a project's inputs, as a depfile or as
//! cargo's `rerun-if-changed` lines.

use crate::project::{LoadOptions, Project};

/// Every input of a project loaded with `opts`: the material and template
/// directories (a file added to them is a change) and every file read —
/// what a build system must watch.
pub fn inputs(project: &Project, opts: &LoadOptions) -> Vec<String> {
    let mut out = vec![
        opts.materials.display().to_string(),
        opts.templates.display().to_string(),
    ];
    for f in 0..project.sources.len() {
        let name = project.sources.name(f).to_string();
        if !out.contains(&name) {
            out.push(name);
        }
    }
    out
}

/// The lines a `build.rs` prints so that cargo runs it again when an
/// input changes.
pub fn rerun_if_changed(project: &Project, opts: &LoadOptions) -> String {
    inputs(project, opts)
        .iter()
        .map(|i| format!("cargo:rerun-if-changed={i}\n"))
        .collect()
}

/// A Makefile-syntax depfile (ninja reads it): `target` depends on every
/// input, spaces escaped.
pub fn depfile(target: &std::path::Path, inputs: &[String]) -> String {
    let esc = |s: &str| {
        s.replace('\\', "\\\\")
            .replace(' ', "\\ ")
            .replace('$', "$$")
    };
    let mut s = format!("{}:", esc(&target.display().to_string()));
    for i in inputs {
        s.push_str(" \\\n  ");
        s.push_str(&esc(i));
    }
    s.push('\n');
    s
}
