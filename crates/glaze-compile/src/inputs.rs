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

/// A path a depfile cannot spell for both of its readers, GNU make and
/// ninja, and why.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("`{path}` holds {why}: a depfile cannot spell it")]
pub struct DepfileError {
    pub path: String,
    pub why: &'static str,
}

/// Why a depfile cannot spell `path` (`None`: it can). Measured against
/// GNU make 4: an escape does not help a newline (the rule ends), `;`
/// (a recipe starts) or `(` (an archive member); make expands `*`, `?`,
/// `[` (escaped, ninja keeps the backslash) and a leading `~`; a
/// backslash is literal except before a space, `#`, `:` or a line's
/// end, where it would read as an escape; tabs split paths.
fn unspellable(path: &str) -> Option<&'static str> {
    let chars: Vec<char> = path.chars().collect();
    if path.starts_with('~') {
        return Some("a leading `~`, which make expands to a home directory");
    }
    for (i, &c) in chars.iter().enumerate() {
        let why = match c {
            '\n' | '\r' => "a newline, which ends make's rule whatever escapes it",
            ';' => "`;`, which make reads as the start of a recipe",
            '(' => "`(`, which make reads as an archive member",
            '*' | '?' | '[' => "a wildcard, which make expands (and ninja keeps escaped)",
            '\t' => "a tab, which make and ninja split paths at",
            '\\' if matches!(chars.get(i + 1), None | Some(' ' | '#' | ':' | '\\')) => {
                "a backslash before a space, `#`, `:`, a backslash or the end, which make reads as an escape"
            }
            _ => continue,
        };
        return Some(why);
    }
    None
}

/// A Makefile-syntax depfile (ninja and GNU make read it): `target`
/// depends on every input. Each path is escaped as both read
/// prerequisites — `\` before a space, `#` and `:`, `$$` for `$`, a
/// backslash left as it is — and a path they cannot both read back
/// (`unspellable`) is an error naming why.
pub fn depfile(target: &std::path::Path, inputs: &[String]) -> Result<String, DepfileError> {
    let esc = |s: &str| -> Result<String, DepfileError> {
        if let Some(why) = unspellable(s) {
            return Err(DepfileError {
                path: s.to_string(),
                why,
            });
        }
        let mut out = String::with_capacity(s.len());
        for c in s.chars() {
            match c {
                ' ' | '#' | ':' => {
                    out.push('\\');
                    out.push(c);
                }
                '$' => out.push_str("$$"),
                c => out.push(c),
            }
        }
        Ok(out)
    };
    let mut s = format!("{}:", esc(&target.display().to_string())?);
    for i in inputs {
        s.push_str(" \\\n  ");
        s.push_str(&esc(i)?);
    }
    s.push('\n');
    Ok(s)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// GNU make reads the depfile back as the paths it names: the files'
    /// names with a space, `#`, `:` and `$` are the prerequisites make
    /// sees (`$^`), and make does not stop at them.
    #[test]
    fn make_reads_back_every_path_of_the_depfile() {
        if std::process::Command::new("make")
            .arg("--version")
            .output()
            .is_err()
        {
            eprintln!("no make: skipped");
            return;
        }
        let dir = std::env::temp_dir().join(format!("glaze-depfile-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        let names = [
            "plain.toml",
            "with space.toml",
            "hash#tag.wgsl",
            "c:olon.wgsl",
            "do$llar.toml",
            "back\\slash.wgsl",
            "per%cent=equals.toml",
        ];
        for n in names {
            std::fs::write(dir.join(n), "").unwrap();
        }
        let inputs: Vec<String> = names.iter().map(|n| n.to_string()).collect();
        let deps = depfile(std::path::Path::new("out.json"), &inputs).unwrap();
        std::fs::write(dir.join("deps.d"), &deps).unwrap();
        std::fs::write(
            dir.join("Makefile"),
            "include deps.d\nout.json:\n\t$(info $^)\n\t@:\n",
        )
        .unwrap();
        let out = std::process::Command::new("make")
            .arg("-s")
            .arg("out.json")
            .current_dir(&dir)
            .output()
            .unwrap();
        assert!(
            out.status.success(),
            "{deps}\n{}",
            String::from_utf8_lossy(&out.stderr)
        );
        let seen = String::from_utf8_lossy(&out.stdout).replace('\n', " ");
        assert_eq!(seen.trim(), names.join(" "), "{deps}");
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn a_path_make_cannot_read_back_is_refused_naming_why() {
        for (path, why) in [
            ("a\nb", "newline"),
            ("a;b", "recipe"),
            ("lib(member)", "archive"),
            ("*.wgsl", "wildcard"),
            ("a?b", "wildcard"),
            ("[ab]", "wildcard"),
            ("~user/x", "home directory"),
            ("a\tb", "tab"),
            ("a\\ b", "backslash"),
            ("end\\", "backslash"),
        ] {
            let e = depfile(std::path::Path::new("o"), &[path.into()]).unwrap_err();
            assert_eq!(e.path, path);
            assert!(e.to_string().contains(why), "{path}: {e}");
        }
    }
}
