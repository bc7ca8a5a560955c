//! The shipped project's output, byte for byte: every file `glaze build`
//! writes (manifest, WGSL, cross-compiled targets) for the default build,
//! `--no-hoist`, every target, a wide light spec (every light kind, exact
//! and dynamic counts) and `--scene` for every test scene (shadows, area
//! lights, the encoded workflow, every fragment output form in
//! `tests/scenes/forms/`), digested per build. A refactor of the emitter,
//! the graph or the build leaves this snapshot unchanged; a change that
//! means to change output updates it knowingly.

use std::path::{Path, PathBuf};
use std::process::Command;

use xxhash_rust::xxh3::Xxh3;

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../..")
        .canonicalize()
        .unwrap()
}

/// Every file under `dir` but the build's own bookkeeping, by relative
/// path in sorted order, hashed with its path.
fn digest(dir: &Path) -> (String, usize) {
    let mut files = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                stack.push(p);
            } else if !p
                .file_name()
                .unwrap()
                .to_string_lossy()
                .starts_with(".glaze")
            {
                files.push(p);
            }
        }
    }
    let mut rel: Vec<(String, PathBuf)> = files
        .into_iter()
        .map(|p| {
            let r = p
                .strip_prefix(dir)
                .unwrap()
                .to_string_lossy()
                .replace('\\', "/");
            (r, p)
        })
        .collect();
    rel.sort();
    let mut h = Xxh3::new();
    for (r, p) in &rel {
        h.update(r.as_bytes());
        h.update(&[0]);
        let bytes = std::fs::read(p).unwrap();
        h.update(&(bytes.len() as u64).to_le_bytes());
        h.update(&bytes);
    }
    (format!("{:032x}", h.digest128()), rel.len())
}

fn build(out: &Path, args: &[&str]) {
    let o = Command::new(env!("CARGO_BIN_EXE_glaze"))
        .arg("build")
        .arg("--no-cache")
        .arg("--out")
        .arg(out)
        .args(args)
        .current_dir(root())
        .output()
        .expect("glaze runs");
    assert!(
        o.status.success(),
        "glaze build {args:?}: {}",
        String::from_utf8_lossy(&o.stderr)
    );
}

fn scenes() -> Vec<String> {
    let mut out = Vec::new();
    let base = root().join("tests/scenes");
    let mut stack = vec![base.clone()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                stack.push(p);
            } else if p.extension().is_some_and(|x| x == "toml") {
                let r = p
                    .strip_prefix(root())
                    .unwrap()
                    .to_string_lossy()
                    .replace('\\', "/");
                out.push(r);
            }
        }
    }
    out.sort();
    out
}

#[test]
fn shipped_output_is_byte_identical() {
    let tmp = std::env::temp_dir().join(format!("glaze-shipped-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&tmp);
    let mut sets: Vec<(String, Vec<String>)> = vec![
        ("default".into(), vec![]),
        ("no-hoist".into(), vec!["--no-hoist".into()]),
        (
            "targets".into(),
            vec!["--target".into(), "wgsl,spirv,glsl,msl,hlsl".into()],
        ),
        (
            "wide".into(),
            [
                "--lights",
                "directional=0..2,point=0..9,spot=0..1,capsule=0..1,sphere=0..1,disk=0..1,rect=0..1",
                "--material",
                "gooch",
                "--material",
                "lambert",
            ]
            .map(String::from)
            .to_vec(),
        ),
    ];
    for s in scenes() {
        sets.push((format!("scene {s}"), vec!["--scene".into(), s]));
    }
    let mut lines = Vec::new();
    for (i, (name, args)) in sets.iter().enumerate() {
        let out = tmp.join(i.to_string());
        let args: Vec<&str> = args.iter().map(String::as_str).collect();
        build(&out, &args);
        let (d, n) = digest(&out);
        lines.push(format!("{name}: {d} ({n} files)"));
    }
    std::fs::remove_dir_all(&tmp).unwrap();
    insta::with_settings!({ prepend_module_to_snapshot => false }, {
        insta::assert_snapshot!("shipped-output", lines.join("\n"));
    });
}
