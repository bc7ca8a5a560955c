//! `glaze accuracy --material NAME` on a material glaze does not ship
//! (`toon`, tests/custom-material/): every feature combination and every
//! evaluation of every area light it takes, priced against its own
//! interpreted f64 reference on the software adapter.

#[path = "fs_support.rs"]
mod fs_support;

use std::path::{Path, PathBuf};
use std::process::Command;

use fs_support::copy_dir;

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../..")
        .canonicalize()
        .unwrap()
}

#[test]
fn accuracy_of_a_user_material_prices_its_light_evaluations_against_its_own_reference() {
    let dir = std::env::temp_dir().join(format!("glaze-material-accuracy-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    copy_dir(&root().join("templates"), &dir.join("templates"));
    copy_dir(&root().join("materials"), &dir.join("materials"));
    for f in ["toon.toml", "toon.wgsl"] {
        std::fs::copy(
            root().join("tests/custom-material").join(f),
            dir.join("materials").join(f),
        )
        .unwrap();
    }
    let out = Command::new(env!("CARGO_BIN_EXE_glaze"))
        .args(["accuracy", "--material", "toon", "--quick", "--out", "out"])
        .current_dir(&dir)
        .output()
        .expect("glaze runs");
    let log = String::from_utf8_lossy(&out.stderr).into_owned();
    assert!(out.status.success(), "{log}");
    let report: serde_json::Value =
        serde_json::from_slice(&std::fs::read(dir.join("out/accuracy.json")).unwrap()).unwrap();
    let entries = report["entries"].as_array().unwrap();
    let of = |family: &str| -> Vec<&serde_json::Value> {
        entries.iter().filter(|e| e["family"] == family).collect()
    };
    let num = |e: &serde_json::Value, k: &str| e[k].as_f64().unwrap_or(f64::NAN);
    // toon has no features: one combination, the GPU within f32 rounding
    // of the interpreter.
    let features = of("toon-features");
    assert_eq!(features.len(), 1, "{entries:?}");
    assert!(num(features[0], "max_error") < 1e-4, "{:?}", features[0]);
    assert!(num(&features[0]["extra"], "pixels") > 100.0);
    for kind in ["sphere", "disk", "rect", "capsule"] {
        let family = of(&format!("toon-lights-{kind}"));
        assert!(family.len() >= 3, "{kind}: {family:?}");
        let choice = |c: &str| {
            *family
                .iter()
                .find(|e| e["choice"] == c)
                .unwrap_or_else(|| panic!("{kind}: no {c}"))
        };
        for e in &family {
            assert!(num(&e["extra"], "pixels") > 100.0, "{e:?}");
            // The GPU runs each evaluation within f32 rounding of the
            // interpreter's reference of that evaluation.
            assert!(num(&e["extra"], "gpu_rounding") < 1e-3, "{e:?}");
            assert!(e["time_ms"].as_f64().is_some(), "{e:?}");
        }
        // The representative point is an approximation the light's
        // extent shows; the finest sampled evaluation is its own truth.
        let finest = family
            .iter()
            .filter(|e| {
                e["choice"].as_str().unwrap().starts_with("sampled")
                    || e["choice"].as_str().unwrap().starts_with("integrated")
            })
            .map(|e| num(e, "mean_error"))
            .fold(f64::INFINITY, f64::min);
        assert!(finest < 1e-5, "{kind}: {family:?}");
        assert!(
            num(choice("representative"), "mean_error") > 100.0 * finest.max(1e-7),
            "{kind}: the light's extent changed nothing: {family:?}"
        );
    }
    // Encodings on toon's own pixels: the exact curve's codes are the
    // exact codes; `linear` (no curve) gets most of them wrong.
    let encodings = of("toon-encoding");
    let code = |c: &str| {
        let e = encodings
            .iter()
            .find(|e| e["choice"] == c)
            .unwrap_or_else(|| panic!("no encoding {c}: {encodings:?}"));
        (
            num(e, "max_error"),
            num(&e["extra"], "wrong_codes"),
            num(&e["extra"], "channels"),
        )
    };
    let (srgb_max, _, channels) = code("srgb");
    assert!(srgb_max <= 1.0 && channels > 300.0, "{encodings:?}");
    let (_, linear_wrong, _) = code("linear");
    assert!(linear_wrong > 0.5 * channels, "{encodings:?}");
    // Antialiasing against toon's own box-filtered truth: supersampling
    // takes most of the edge error away.
    let aa = of("toon-antialiasing");
    let aa_error = |c: &str| {
        let e = aa
            .iter()
            .find(|e| e["choice"] == c)
            .unwrap_or_else(|| panic!("no {c}: {aa:?}"));
        assert!(num(&e["extra"], "pixels") > 50.0, "{e:?}");
        num(e, "mean_error")
    };
    assert!(aa_error("ssaa grid 16") < 0.5 * aa_error("none"), "{aa:?}");
    let md = std::fs::read_to_string(dir.join("out/accuracy.md")).unwrap();
    assert!(md.contains("## `toon-lights-disk`"), "{md}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn accuracy_of_a_material_with_alpha_prices_transparency_against_its_interpreted_alpha() {
    let dir = std::env::temp_dir().join(format!("glaze-material-alpha-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let out = Command::new(env!("CARGO_BIN_EXE_glaze"))
        .args([
            "accuracy",
            "--material",
            "lambert-alpha",
            "--quick",
            "--out",
        ])
        .arg(&dir)
        .current_dir(root())
        .output()
        .expect("glaze runs");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let report: serde_json::Value =
        serde_json::from_slice(&std::fs::read(dir.join("accuracy.json")).unwrap()).unwrap();
    let tr: Vec<&serde_json::Value> = report["entries"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|e| e["family"] == "lambert-alpha-transparency")
        .collect();
    let error = |c: &str| {
        let e = tr
            .iter()
            .find(|e| e["choice"] == c)
            .unwrap_or_else(|| panic!("no {c}: {tr:?}"));
        assert!(e["extra"]["pixels"].as_f64().unwrap() > 100.0, "{e:?}");
        e["mean_error"].as_f64().unwrap()
    };
    // Depth peeling through all four layers is the exact composite, within
    // f32; drawing in file order (not back to front) is not.
    assert!(error("depth peeling 4") < 1e-5, "{tr:?}");
    assert!(
        error("unsorted") > 10.0 * error("depth peeling 4"),
        "{tr:?}"
    );
    assert!(tr.len() >= 6, "{tr:?}");
    let _ = std::fs::remove_dir_all(&dir);
}
