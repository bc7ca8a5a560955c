//! `glaze check --numerics`: a material's hard cases in f32 against f64,
//! each NaN or infinity located at the line that produced it. Two
//! deliberately unstable pieces (tests/numerics/): a material whose
//! highlight divides by n·l without a guard, and a library falloff that
//! divides by the distance without the shipped floor. The shipped
//! `lambert` under the shipped library is the clean control.

#[path = "fs_support.rs"]
mod fs_support;

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use fs_support::copy_dir;

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../..")
        .canonicalize()
        .unwrap()
}

fn glaze(dir: &Path, args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_glaze"))
        .args(args)
        .current_dir(dir)
        .output()
        .expect("glaze runs")
}

fn text(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned() + &String::from_utf8_lossy(&o.stdout)
}

/// The shipped project plus `glint` and the `unguarded` falloff (which
/// point lights may take).
fn unstable_project(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("glaze-numerics-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    copy_dir(&root().join("templates"), &dir.join("templates"));
    copy_dir(&root().join("materials"), &dir.join("materials"));
    let fixtures = root().join("tests/numerics");
    for f in ["glint.toml", "glint.wgsl"] {
        std::fs::copy(fixtures.join(f), dir.join("materials").join(f)).unwrap();
    }
    std::fs::copy(
        fixtures.join("unguarded.wgsl"),
        dir.join("templates/falloffs/unguarded.wgsl"),
    )
    .unwrap();
    let lib = dir.join("templates/library.toml");
    let text = std::fs::read_to_string(&lib).unwrap();
    let point = "name = \"point\"\nstruct = \"PointLight\"\ndirection = \"point_l\"\ndistance = \"point_distance\"\nfalloffs = [";
    assert!(text.contains(point), "library.toml's point light moved");
    let text = text
        .replacen(point, &format!("{point}\"unguarded\", "), 1)
        .replace(
            "smooth = \"falloff_smooth\"",
            "smooth = \"falloff_smooth\"\nunguarded = \"falloff_unguarded\"",
        );
    std::fs::write(&lib, text).unwrap();
    dir
}

#[test]
fn numerics_finds_an_unguarded_division_by_n_dot_l_at_its_line() {
    let dir = unstable_project("glint");
    let out = glaze(&dir, &["check", "--numerics", "glint"]);
    let t = text(&out);
    assert_eq!(out.status.code(), Some(1), "{t}");
    // glint.wgsl line 5: `pow(...) / dot(n, l)`, column 16.
    assert!(t.contains("materials/glint.wgsl:5:16"), "{t}");
    assert!(
        t.contains("pow(max(dot(n, h), 0.0), 32.0) / dot(n, l)"),
        "{t}"
    );
    assert!(t.contains("grazing light"), "{t}");
    assert!(t.contains("the f32 result is not finite"), "{t}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn numerics_finds_a_falloff_without_a_floor_at_its_line_for_any_material() {
    let dir = unstable_project("falloff");
    let out = glaze(&dir, &["check", "--numerics", "lambert"]);
    let t = text(&out);
    assert_eq!(out.status.code(), Some(1), "{t}");
    // unguarded.wgsl line 4: `r0 / r`, column 13; met with the light on
    // the shaded point.
    assert!(t.contains("templates/falloffs/unguarded.wgsl:4:13"), "{t}");
    assert!(
        t.contains("point:unguarded: light on the shaded point (r = 0)"),
        "{t}"
    );
    // Only the unguarded falloff: the shipped ones are floored.
    assert_eq!(t.matches("error:").count(), 1, "{t}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn numerics_of_a_shipped_material_under_the_shipped_library_find_no_error() {
    let out = glaze(&root(), &["check", "--numerics", "lambert"]);
    let t = text(&out);
    assert!(out.status.success(), "{t}");
    assert!(!t.contains("error:"), "{t}");
    // It ran: every light configuration of the library, dozens of cases each.
    let cases: usize = t
        .split(" case(s) in f32")
        .next()
        .and_then(|s| s.rsplit(' ').next())
        .and_then(|n| n.parse().ok())
        .unwrap_or_else(|| panic!("no case count: {t}"));
    assert!(cases > 1000, "{t}");
    // Its warnings (f32 far from f64) say where f32 first strayed.
    for w in t.split("warning:").skip(1) {
        let block = w.split("\n\n").next().unwrap_or("");
        assert!(
            block.contains("┌─ templates/"),
            "unlocated warning: {block}"
        );
        assert!(block.contains("(relative) from f64"), "{block}");
    }
}

#[test]
fn numerics_of_an_unknown_material_is_an_error_naming_it() {
    let out = glaze(&root(), &["check", "--numerics", "no-such"]);
    let t = text(&out);
    assert_eq!(out.status.code(), Some(1), "{t}");
    assert!(
        t.contains("`no-such` is no concrete material of the project"),
        "{t}"
    );
}

#[test]
fn numerics_can_hold_features_and_names_what_exists_when_one_is_wrong() {
    let out = glaze(
        &root(),
        &[
            "check",
            "--numerics",
            "gooch-rim",
            "--features",
            "rim=false",
        ],
    );
    let t = text(&out);
    assert!(out.status.success(), "{t}");
    assert!(
        t.contains("numerics of `gooch-rim`: 1 feature combination(s)"),
        "{t}"
    );
    let out = glaze(
        &root(),
        &[
            "check",
            "--numerics",
            "gooch-rim",
            "--features",
            "glow=true",
        ],
    );
    let t = text(&out);
    assert_eq!(out.status.code(), Some(1), "{t}");
    assert!(
        t.contains("has no feature `glow` (its features: rim)"),
        "{t}"
    );
}

/// Regression: `standard`'s GGX distribution divided by |n × h|² + (n·h α)²,
/// which is 0 for a zero normal (a degenerate mesh's): ∞ · (n·l)⁺ = NaN.
/// glTF's χ⁺(n·h) now defines it as 0.
#[test]
fn standard_s_ggx_distribution_is_defined_for_a_zero_normal() {
    let out = glaze(
        &root(),
        &[
            "check",
            "--numerics",
            "standard",
            "--features",
            "textured=false,normal_mapped=false,fresnel=schlick,multiscatter=false,diffuse=lambert,visibility=smith_height_correlated",
        ],
    );
    let t = text(&out);
    assert!(out.status.success(), "{t}");
    assert!(!t.contains("error:"), "{t}");
    assert!(t.contains("1 feature combination(s)"), "{t}");
}

#[test]
fn numerics_reports_the_same_on_one_thread_and_on_several() {
    let run = |threads: &str| {
        let out = Command::new(env!("CARGO_BIN_EXE_glaze"))
            .args(["check", "--numerics", "gooch"])
            .env("RAYON_NUM_THREADS", threads)
            .current_dir(root())
            .output()
            .expect("glaze runs");
        text(&out)
    };
    let (one, four) = (run("1"), run("4"));
    assert!(one.contains("numerics of `gooch`"), "{one}");
    assert_eq!(one, four);
}
