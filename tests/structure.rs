//! The code's shape, as docs/ARCHITECTURE.md states it: no file of a
//! crate imports a sibling module that imports it back (an import cycle),
//! and no function runs past 150 lines without a comment above it saying
//! why (`// Long:`). Read from the sources with a plain scanner: `use
//! crate::x` / `super::x` paths name a module's file; a function's body is
//! the lines to its closing brace at its own indentation.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../..")
        .canonicalize()
        .unwrap()
}

fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    for e in std::fs::read_dir(dir).unwrap() {
        let p = e.unwrap().path();
        if p.is_dir() {
            rust_files(&p, out);
        } else if p.extension().is_some_and(|x| x == "rs") {
            out.push(p);
        }
    }
}

/// A file's module path inside its crate (`lib.rs`, `main.rs` and
/// `mod.rs` name their directory's module).
fn module_of(src: &Path, file: &Path) -> Vec<String> {
    let rel = file.strip_prefix(src).unwrap().with_extension("");
    let mut parts: Vec<String> = rel
        .components()
        .map(|c| c.as_os_str().to_string_lossy().into_owned())
        .collect();
    if matches!(
        parts.last().map(String::as_str),
        Some("lib" | "main" | "mod")
    ) {
        parts.pop();
    }
    parts
}

/// The source without its `#[cfg(test)] mod tests` (tests may import
/// anything) and without comments.
fn code(text: &str) -> String {
    let text = match text.find("#[cfg(test)]\nmod tests") {
        Some(i) => &text[..i],
        None => text,
    };
    text.lines()
        .map(|l| match l.find("//") {
            Some(i) => &l[..i],
            None => l,
        })
        .collect::<Vec<_>>()
        .join("\n")
}

/// Module paths a `crate::a::b` or `super::a` reference starts with.
fn references(text: &str, module: &[String]) -> Vec<Vec<String>> {
    let mut out = Vec::new();
    // `super` is the module's parent (a `mod.rs` is its directory's module).
    let parent = module[..module.len().saturating_sub(1)].to_vec();
    for (prefix, base) in [("crate::", Vec::new()), ("super::", parent)] {
        let mut rest = text;
        while let Some(i) = rest.find(prefix) {
            let before = rest[..i].chars().last();
            rest = &rest[i + prefix.len()..];
            if before.is_some_and(|c| c.is_alphanumeric() || c == '_') {
                continue;
            }
            let mut path = base.clone();
            let mut s = rest;
            loop {
                let end = s
                    .find(|c: char| !(c.is_ascii_lowercase() || c.is_ascii_digit() || c == '_'))
                    .unwrap_or(s.len());
                if end == 0 {
                    break;
                }
                path.push(s[..end].to_string());
                s = &s[end..];
                match s.strip_prefix("::") {
                    Some(t) => s = t,
                    None => break,
                }
            }
            out.push(path);
        }
    }
    out
}

#[test]
fn no_crate_has_an_import_cycle_between_its_modules() {
    let mut cycles = Vec::new();
    let mut crates: Vec<PathBuf> = std::fs::read_dir(root().join("crates"))
        .unwrap()
        .map(|e| e.unwrap().path().join("src"))
        .filter(|p| p.is_dir())
        .collect();
    crates.sort();
    assert!(crates.len() >= 15, "{crates:?}");
    for src in &crates {
        let mut files = Vec::new();
        rust_files(src, &mut files);
        let modules: BTreeMap<Vec<String>, PathBuf> = files
            .iter()
            .map(|f| (module_of(src, f), f.clone()))
            .collect();
        let mut edges: BTreeMap<&Vec<String>, BTreeSet<&Vec<String>>> = BTreeMap::new();
        for (m, f) in &modules {
            let text = code(&std::fs::read_to_string(f).unwrap());
            let mut to = BTreeSet::new();
            for r in references(&text, m) {
                // The longest prefix that is a module of the crate.
                let target = (1..=r.len())
                    .rev()
                    .find_map(|k| modules.get_key_value(&r[..k]).map(|(k, _)| k));
                // A module using its ancestors (their re-exports) is the
                // tree, not a cycle.
                if let Some(t) = target
                    && t != m
                    && !(t.len() < m.len() && m[..t.len()] == t[..])
                {
                    to.insert(t);
                }
            }
            edges.insert(m, to);
        }
        // Depth-first search for a back edge.
        fn visit<'a>(
            m: &'a Vec<String>,
            edges: &BTreeMap<&'a Vec<String>, BTreeSet<&'a Vec<String>>>,
            state: &mut BTreeMap<&'a Vec<String>, u8>,
            stack: &mut Vec<&'a Vec<String>>,
            found: &mut Vec<String>,
        ) {
            state.insert(m, 1);
            stack.push(m);
            for &n in &edges[m] {
                match state.get(n) {
                    Some(1) => {
                        let at = stack.iter().position(|x| *x == n).unwrap();
                        let names: Vec<String> = stack[at..]
                            .iter()
                            .chain([&n])
                            .map(|p| p.join("::"))
                            .collect();
                        found.push(names.join(" -> "));
                    }
                    Some(_) => {}
                    None => visit(n, edges, state, stack, found),
                }
            }
            stack.pop();
            state.insert(m, 2);
        }
        let mut state = BTreeMap::new();
        let mut found = Vec::new();
        for m in modules.keys() {
            if !state.contains_key(m) {
                visit(m, &edges, &mut state, &mut Vec::new(), &mut found);
            }
        }
        for f in found {
            cycles.push(format!("{}: {f}", src.display()));
        }
    }
    assert!(cycles.is_empty(), "import cycles:\n{}", cycles.join("\n"));
}

#[test]
fn no_function_runs_past_150_lines_without_saying_why() {
    let mut long = Vec::new();
    let mut files = Vec::new();
    rust_files(&root().join("crates"), &mut files);
    rust_files(&root().join("tests"), &mut files);
    files.retain(|f| !f.components().any(|c| c.as_os_str() == "target"));
    for f in &files {
        let text = std::fs::read_to_string(f).unwrap();
        let lines: Vec<&str> = text.lines().collect();
        for (i, line) in lines.iter().enumerate() {
            let t = line.trim_start();
            let indent = line.len() - t.len();
            let starts = [
                "fn ",
                "pub fn ",
                "pub(crate) fn ",
                "pub(super) fn ",
                "const fn ",
            ]
            .iter()
            .any(|p| t.starts_with(p));
            if !starts || t.trim_end().ends_with(';') {
                continue;
            }
            let end = lines[i..]
                .iter()
                .position(|l| {
                    let lt = l.trim_start();
                    l.len() - lt.len() == indent && lt.starts_with('}')
                })
                .map(|k| i + k);
            let Some(end) = end else { continue };
            let n = end - i + 1;
            let why = lines[..i]
                .iter()
                .rev()
                .take_while(|l| {
                    let lt = l.trim_start();
                    lt.starts_with("//") || lt.starts_with("#[")
                })
                .any(|l| l.contains("Long:"));
            if n > 150 && !why {
                long.push(format!("{}:{}: {} lines", f.display(), i + 1, n));
            }
        }
    }
    assert!(
        long.is_empty(),
        "functions past 150 lines:\n{}",
        long.join("\n")
    );
}

/// docs/ARCHITECTURE.md names the test of each invariant and a section
/// per crate: every named test exists, and every crate has its section.
#[test]
fn the_architecture_names_tests_and_crates_that_exist() {
    let doc = std::fs::read_to_string(root().join("docs/ARCHITECTURE.md")).unwrap();
    let mut sources = String::new();
    let mut files = Vec::new();
    rust_files(&root().join("tests"), &mut files);
    rust_files(&root().join("crates"), &mut files);
    for f in files {
        sources.push_str(&std::fs::read_to_string(f).unwrap());
    }
    let invariants = &doc[doc.find("## Invariants").expect("an invariants section")..];
    let mut named = 0;
    for (i, part) in invariants.split('`').enumerate() {
        let is_test = i % 2 == 1
            && part.matches('_').count() >= 3
            && part
                .chars()
                .all(|c| c.is_ascii_lowercase() || c == '_' || c.is_ascii_digit());
        if is_test {
            named += 1;
            assert!(
                sources.contains(&format!("fn {part}(")),
                "docs/ARCHITECTURE.md names a test `{part}` that does not exist"
            );
        }
    }
    assert!(named >= 10, "{named} tests named");
    for e in std::fs::read_dir(root().join("crates")).unwrap() {
        let name = e.unwrap().file_name().to_string_lossy().into_owned();
        assert!(
            doc.contains(&name),
            "docs/ARCHITECTURE.md has no word of crate {name}"
        );
    }
}
