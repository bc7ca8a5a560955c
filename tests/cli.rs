//! The `glaze` binary as a user runs it: exit codes, messages, files.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../..")
        .canonicalize()
        .unwrap()
}

fn glaze(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_glaze"))
        .args(args)
        .current_dir(root())
        .output()
        .expect("glaze runs")
}

fn text(b: &[u8]) -> String {
    String::from_utf8_lossy(b).into_owned()
}

fn temp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("glaze-cli-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

#[test]
fn build_writes_manifest_and_shaders_and_is_reproducible() {
    let a = temp("a");
    let b = temp("b");
    for d in [&a, &b] {
        let out = glaze(&["build", "--out", d.to_str().unwrap()]);
        assert!(out.status.success(), "{}", text(&out.stderr));
        assert!(text(&out.stdout).contains("62 variants of 4 materials"));
    }
    let ma = std::fs::read(a.join("manifest.json")).unwrap();
    assert_eq!(ma, std::fs::read(b.join("manifest.json")).unwrap());
    let manifest: serde_json::Value = serde_json::from_slice(&ma).unwrap();
    for v in manifest["variants"].as_array().unwrap() {
        let rel = v["wgsl"].as_str().unwrap();
        assert_eq!(
            std::fs::read(a.join(rel)).unwrap(),
            std::fs::read(b.join(rel)).unwrap()
        );
    }
    for d in [a, b] {
        std::fs::remove_dir_all(d).unwrap();
    }
}

#[test]
fn build_with_light_spec_and_material_filter() {
    let d = temp("lights");
    let out = glaze(&[
        "build",
        "--out",
        d.to_str().unwrap(),
        "--lights",
        "point=1..2",
        "--material",
        "lambert",
    ]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let manifest: serde_json::Value =
        serde_json::from_slice(&std::fs::read(d.join("manifest.json")).unwrap()).unwrap();
    let counts: Vec<u64> = manifest["variants"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v["lights"]["point"].as_u64().unwrap())
        .collect();
    assert_eq!(counts, [1, 2]);
    std::fs::remove_dir_all(d).unwrap();
}

#[test]
fn bad_light_spec_is_an_error_with_a_suggestion() {
    let out = glaze(&["build", "--out", "target/never", "--lights", "piont=1"]);
    assert_eq!(out.status.code(), Some(1));
    assert!(
        text(&out.stderr).contains("did you mean `point`?"),
        "{}",
        text(&out.stderr)
    );
    let out = glaze(&["build", "--out", "target/never", "--lights", "point=3..1"]);
    assert_eq!(out.status.code(), Some(1));
    assert!(text(&out.stderr).contains("the range is empty"));
}

#[test]
fn check_passes_on_shipped_files_and_fails_located_on_a_mistake() {
    let out = glaze(&[
        "check",
        "materials/gooch.toml",
        "materials/gooch-rim.toml",
        "templates/math.wgsl",
    ]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let out = glaze(&["check", "tests/diagnostics/materials/unknown-function.toml"]);
    assert_eq!(out.status.code(), Some(1));
    let err = text(&out.stderr);
    assert!(
        err.contains("tests/diagnostics/materials/unknown-function.toml:4:6"),
        "{err}"
    );
    assert!(err.contains("did you mean `gooch_cool`?"));
    let out = glaze(&["check", "tests/diagnostics/templates/syntax-error.wgsl"]);
    assert_eq!(out.status.code(), Some(1));
    assert!(text(&out.stderr).contains("tests/diagnostics/templates/syntax-error.wgsl:2:"));
}

#[test]
fn check_of_a_missing_file_says_so() {
    let out = glaze(&["check", "materials/nope.toml"]);
    assert_eq!(out.status.code(), Some(1));
    assert!(text(&out.stderr).contains("cannot read `materials/nope.toml`"));
}

#[test]
fn variants_shows_axes_and_counts() {
    let out = glaze(&["variants", "gooch-rim"]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let s = text(&out.stdout);
    assert!(
        s.contains("feature rim: false | true [default true]"),
        "{s}"
    );
    assert!(
        s.contains("30 variants (2 feature combinations x 15 light combinations)"),
        "{s}"
    );
    let out = glaze(&["variants", "-v", "gooch-classic"]);
    let s = text(&out.stdout);
    assert!(
        s.contains("2 variants") && s.contains("gooch-classic [directional=1]"),
        "{s}"
    );
    let out = glaze(&["variants", "goooch"]);
    assert_eq!(out.status.code(), Some(1));
    assert!(text(&out.stderr).contains("did you mean `gooch`?"));
}
