//! The names and paths glaze reads back from output it did not write in
//! this run — a part's manifest (`merge`), a build directory (a runtime's
//! prewarm), a cache entry's files — checked in one place, so that every
//! reader confines them alike: a shader is named by 32 lowercase hex
//! digits, a file a manifest names is `shaders/<hash><suffix>` with a
//! suffix glaze writes, and it lies inside the directory it was read from.
//! A path a glTF model names (a buffer, an image) is confined alike, to
//! the model's directory.

use std::path::{Component, Path, PathBuf};

use crate::Target;

/// The suffix of every file glaze writes beside a manifest: the WGSL and
/// each target's.
pub fn shader_suffixes() -> impl Iterator<Item = &'static str> {
    std::iter::once(".wgsl").chain(
        Target::ALL
            .iter()
            .flat_map(|t| t.suffixes().iter().copied()),
    )
}

/// A shader's name: its xxh3-128 hash, 32 lowercase hex digits (as
/// `hash_wgsl` writes it; one spelling per shader).
pub fn is_hash(s: &str) -> bool {
    s.len() == 32 && s.bytes().all(|b| matches!(b, b'0'..=b'9' | b'a'..=b'f'))
}

/// `shaders/<hash><suffix>` split into the hash and the suffix, or why
/// `rel` is not such a path.
pub fn shader_file(rel: &str) -> Result<(&str, &str), String> {
    let bad =
        || format!("`{rel}` is not `shaders/<32 hex digits><suffix>` with a suffix glaze writes");
    let name = rel.strip_prefix("shaders/").ok_or_else(bad)?;
    let suffix = shader_suffixes()
        .filter(|s| name.ends_with(s))
        .max_by_key(|s| s.len())
        .ok_or_else(bad)?;
    let hash = &name[..name.len() - suffix.len()];
    if !is_hash(hash) {
        return Err(bad());
    }
    Ok((hash, suffix))
}

/// `relative` inside `dir`: only plain components (no `..`, no root, no
/// prefix), and no link out of `dir` on the way. The file must exist.
pub fn inside(dir: &Path, relative: &str) -> Result<PathBuf, String> {
    let rel = Path::new(relative);
    if rel.as_os_str().is_empty() || !rel.components().all(|c| matches!(c, Component::Normal(_))) {
        return Err(format!(
            "`{relative}` is not a path inside `{}`",
            dir.display()
        ));
    }
    let path = dir.join(rel);
    let (Ok(real), Ok(root)) = (path.canonicalize(), dir.canonicalize()) else {
        return Err(format!(
            "`{relative}` does not exist in `{}`",
            dir.display()
        ));
    };
    if !real.starts_with(&root) {
        return Err(format!(
            "`{relative}` leads out of `{}` through a link",
            dir.display()
        ));
    }
    Ok(real)
}

/// Checks what a manifest says of one shader (a variant's, or its
/// hoist's): its `hash` is a shader name, its `wgsl` is
/// `shaders/<hash>.wgsl`, and each file of `targets` is
/// `shaders/<hash><suffix>` with a suffix of that target. The error names
/// `uri` percent-decoded (glTF URIs are RFC 3986), refused if it leaves
/// the directory of the file that names it: by its components, and — for
/// a file that exists — through a link (`paths::inside`, the check every
/// other path glaze reads back goes through). A missing file is the
/// read's error, which names it. Returns the decoded path relative to
/// `dir`.
pub fn model_relative(dir: &Path, uri: &str) -> Result<String, String> {
    let decoded = percent_encoding::percent_decode_str(uri)
        .decode_utf8()
        .map_err(|_| format!("`{uri}` is not UTF-8"))?;
    let rel = Path::new(decoded.as_ref());
    let outside =
        || format!("`{uri}` is not a path inside the file's directory (glaze reads no other)");
    if decoded.contains("://")
        || !rel
            .components()
            .all(|c| matches!(c, Component::Normal(_) | Component::CurDir))
    {
        return Err(outside());
    }
    if dir.join(rel).exists() {
        let dir = if dir.as_os_str().is_empty() {
            Path::new(".")
        } else {
            dir
        };
        inside(dir, &decoded).map_err(|e| format!("{}: {e}", outside()))?;
    }
    Ok(decoded.into_owned())
}

/// the field.
pub fn check_shader_record(
    hash: &str,
    wgsl: &str,
    targets: &std::collections::BTreeMap<String, Vec<String>>,
) -> Result<(), String> {
    if !is_hash(hash) {
        return Err(format!("`hash` is `{hash}`, not 32 lowercase hex digits"));
    }
    if wgsl != format!("shaders/{hash}.wgsl") {
        return Err(format!("`wgsl` is `{wgsl}`, not `shaders/{hash}.wgsl`"));
    }
    for (name, files) in targets {
        let Some(t) = Target::ALL.iter().find(|t| t.name() == name) else {
            return Err(format!("`targets` names `{name}`, which is no target"));
        };
        for f in files {
            let (h, suffix) = shader_file(f).map_err(|e| format!("`targets.{name}`: {e}"))?;
            if h != hash || !t.suffixes().contains(&suffix) {
                return Err(format!(
                    "`targets.{name}` names `{f}`, not a {name} file of shader `{hash}`"
                ));
            }
        }
    }
    Ok(())
}

/// Checks every shader a manifest's variant names (see
/// `check_shader_record`).
pub fn check_variant_record(v: &crate::VariantRecord) -> Result<(), String> {
    check_shader_record(&v.hash, &v.wgsl, &v.targets)?;
    if let Some(h) = &v.hoist {
        check_shader_record(&h.hash, &h.wgsl, &h.targets).map_err(|e| format!("hoist: {e}"))?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    const H: &str = "0123456789abcdef0123456789abcdef";

    #[test]
    fn a_shader_file_is_a_hash_and_a_suffix_glaze_writes() {
        assert_eq!(shader_file(&format!("shaders/{H}.wgsl")), Ok((H, ".wgsl")));
        assert_eq!(
            shader_file(&format!("shaders/{H}.frag.glsl")),
            Ok((H, ".frag.glsl"))
        );
        for bad in [
            "shaders/../../etc/passwd".to_string(),
            "/etc/passwd".into(),
            format!("/shaders/{H}.wgsl"),
            format!("shaders/{}.wgsl", H.to_uppercase()),
            format!("shaders/{H}.exe"),
            format!("shaders/x/{H}.wgsl"),
            format!("shaders/{H}.wgsl/x"),
            "manifest.json".into(),
        ] {
            assert!(shader_file(&bad).is_err(), "{bad}");
        }
    }

    #[test]
    fn a_path_inside_never_leaves_its_directory() {
        let d = std::env::temp_dir().join(format!("glaze-inside-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(d.join("part")).unwrap();
        std::fs::write(d.join("secret"), "x").unwrap();
        std::fs::write(d.join("part/ok"), "x").unwrap();
        let part = d.join("part");
        assert!(inside(&part, "ok").is_ok());
        for bad in ["../secret", "/etc/passwd", "", "./ok/.."] {
            assert!(inside(&part, bad).is_err(), "{bad}");
        }
        #[cfg(unix)]
        {
            std::os::unix::fs::symlink(d.join("secret"), part.join("link")).unwrap();
            assert!(
                inside(&part, "link")
                    .unwrap_err()
                    .contains("through a link")
            );
        }
        std::fs::remove_dir_all(&d).unwrap();
    }

    #[test]
    fn a_shader_record_names_only_its_own_files() {
        let mut t = std::collections::BTreeMap::new();
        let wgsl = format!("shaders/{H}.wgsl");
        assert!(check_shader_record(H, &wgsl, &t).is_ok());
        assert!(
            check_shader_record("../x", &wgsl, &t)
                .unwrap_err()
                .contains("`hash`")
        );
        assert!(
            check_shader_record(H, "../../etc/passwd", &t)
                .unwrap_err()
                .contains("`wgsl`")
        );
        // Another shader's file, a suffix of another target, a file that
        // would overwrite the validated WGSL, an unknown target.
        let other = "fedcba9876543210fedcba9876543210";
        for (target, file) in [
            ("spirv", format!("shaders/{other}.spv")),
            ("spirv", format!("shaders/{H}.metal")),
            ("spirv", format!("shaders/{H}.wgsl")),
            ("dxil", format!("shaders/{H}.spv")),
        ] {
            t.clear();
            t.insert(target.to_string(), vec![file.clone()]);
            assert!(
                check_shader_record(H, &wgsl, &t).is_err(),
                "{target} {file}"
            );
        }
        t.clear();
        t.insert(
            "glsl".into(),
            vec![
                format!("shaders/{H}.vert.glsl"),
                format!("shaders/{H}.frag.glsl"),
            ],
        );
        assert!(check_shader_record(H, &wgsl, &t).is_ok());
    }
}
