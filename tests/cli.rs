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
        // 2135 exact variants and 15 ubershaders: one per material and
        // combination of static axes (standard's four textured ×
        // normal-mapped, gooch-stages' three stages), the dynamic-lights
        // variant for a material without a dynamic axis, and none beyond
        // their one variant for the three without lights.
        assert!(
            text(&out.stdout).contains("2150 variants of 13 materials"),
            "{}",
            text(&out.stdout)
        );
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
    let counts: Vec<serde_json::Value> = manifest["variants"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v["lights"]["point"].clone())
        .collect();
    // Lambert has no dynamic axis: its ubershader is its dynamic variant.
    assert_eq!(
        counts,
        [
            serde_json::json!(1),
            serde_json::json!(2),
            serde_json::json!("dynamic")
        ]
    );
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

#[test]
fn render_writes_pfm_and_png_and_reports_variants() {
    let d = temp("render");
    std::fs::create_dir_all(&d).unwrap();
    let pfm = d.join("a.pfm");
    let out = glaze(&[
        "render",
        "tests/scenes/issue-example.toml",
        "-o",
        pfm.to_str().unwrap(),
        "-v",
    ]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let err = text(&out.stderr);
    assert!(
        err.contains("variant: gooch [directional=1 point=1] (compiled)"),
        "{err}"
    );
    assert!(err.contains("pass: opaque: 1 draw(s) into 64x48"), "{err}");
    let bytes = std::fs::read(&pfm).unwrap();
    assert!(bytes.starts_with(b"PF\n64 48\n-1.0\n"));
    assert_eq!(bytes.len(), "PF\n64 48\n-1.0\n".len() + 64 * 48 * 12);
    let png = d.join("a.png");
    let out = glaze(&[
        "render",
        "tests/scenes/issue-example.toml",
        "-o",
        png.to_str().unwrap(),
        "--width",
        "32",
        "--height",
        "24",
    ]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let png_bytes = std::fs::read(&png).unwrap();
    assert!(png_bytes.starts_with(b"\x89PNG"));
    std::fs::remove_dir_all(d).unwrap();
}

#[test]
fn broken_scene_is_exit_1_with_a_location() {
    let out = glaze(&[
        "render",
        "tests/diagnostics/scenes/material-typo.toml",
        "-o",
        "target/never.png",
    ]);
    assert_eq!(out.status.code(), Some(1));
    let err = text(&out.stderr);
    assert!(
        err.contains("tests/diagnostics/scenes/material-typo.toml:12:12"),
        "{err}"
    );
    assert!(err.contains("did you mean `gooch`?"));
    let out = glaze(&[
        "render",
        "tests/scenes/issue-example.toml",
        "-o",
        "target/never.jpg",
    ]);
    assert_eq!(out.status.code(), Some(1));
    assert!(text(&out.stderr).contains(".png or .pfm"));
}

#[test]
fn build_for_a_scene_compiles_exactly_its_variants() {
    let d = temp("scene-build");
    let out = glaze(&[
        "build",
        "--out",
        d.to_str().unwrap(),
        "--scene",
        "tests/scenes/gpu/lambert-several-objects.toml",
    ]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let manifest: serde_json::Value =
        serde_json::from_slice(&std::fs::read(d.join("manifest.json")).unwrap()).unwrap();
    let mut got: Vec<String> = manifest["variants"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| {
            format!(
                "{} {} {}",
                v["material"], v["lights"]["directional"], v["lights"]["point"]
            )
        })
        .collect();
    got.sort();
    assert_eq!(got, ["\"gooch\" 1 1", "\"lambert\" 1 1"]);
    std::fs::remove_dir_all(d).unwrap();
}

#[test]
fn recorded_misses_prewarm_the_next_run() {
    let d = temp("record");
    std::fs::create_dir_all(&d).unwrap();
    let log = d.join("misses.json");
    let img = d.join("a.pfm");
    let scene = "tests/scenes/gpu/gooch-rim-sphere.toml";
    let out = glaze(&[
        "render",
        scene,
        "-o",
        img.to_str().unwrap(),
        "--miss-log",
        log.to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let build_dir = d.join("build");
    let out = glaze(&[
        "build",
        "--out",
        build_dir.to_str().unwrap(),
        "--variants",
        log.to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    assert!(
        text(&out.stdout).starts_with("2 variants"),
        "{}",
        text(&out.stdout)
    );
    let out = glaze(&[
        "render",
        scene,
        "-o",
        img.to_str().unwrap(),
        "--prewarm",
        build_dir.to_str().unwrap(),
        "-v",
    ]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let err = text(&out.stderr);
    assert!(err.contains("prewarmed 2 variant(s)"), "{err}");
    assert!(err.contains("0 compiled"), "{err}");
    std::fs::remove_dir_all(d).unwrap();
}

#[test]
fn point_lights_with_windowed_falloff_compile_no_other_light_code() {
    let d = temp("windowed");
    let out = glaze(&[
        "build",
        "--out",
        d.to_str().unwrap(),
        "--scene",
        "tests/scenes/windowed-only.toml",
    ]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let manifest: serde_json::Value =
        serde_json::from_slice(&std::fs::read(d.join("manifest.json")).unwrap()).unwrap();
    let variants = manifest["variants"].as_array().unwrap();
    assert_eq!(variants.len(), 1);
    assert_eq!(
        variants[0]["light_configs"],
        serde_json::json!({ "point:windowed": 2 })
    );
    let wgsl = std::fs::read_to_string(d.join(variants[0]["wgsl"].as_str().unwrap())).unwrap();
    assert!(wgsl.contains("fn falloff_windowed") && wgsl.contains("fn window_quartic"));
    assert!(wgsl.contains("const LIGHT_COUNT_POINT: u32 = 2u;"));
    for absent in [
        "Spot",
        "spot_",
        "Directional",
        "directional_",
        "capsule",
        "Capsule",
        "falloff_none",
        "falloff_inverse_square",
        "falloff_smooth",
        "R_FLOOR",
    ] {
        assert!(!wgsl.contains(absent), "`{absent}` in the variant:\n{wgsl}");
    }
    std::fs::remove_dir_all(d).unwrap();
}

/// A scene of `n` point lights over a plane, written to `dir`.
fn many_lights_scene(dir: &Path, n: usize) -> PathBuf {
    let mut s = String::from(
        "[output]\nwidth = 16\nheight = 12\n\n[camera]\nposition = [0.0, 0.0, 3.0]\ntarget = [0.0, 0.0, 0.0]\nfov_y_degrees = 50.0\n\n[[object]]\nmesh = \"plane\"\nmaterial = \"lambert\"\n",
    );
    for i in 0..n {
        s += &format!(
            "\n[[light]]\ntype = \"point\"\nposition = [{:.3}, 0.0, 0.5]\ncolor = [0.01, 0.01, 0.01]\n",
            i as f64 / n as f64 - 0.5
        );
    }
    std::fs::create_dir_all(dir).unwrap();
    let path = dir.join("many.toml");
    std::fs::write(&path, s).unwrap();
    path
}

#[test]
fn build_for_a_scene_of_300_lights_keys_the_dynamic_variant_not_255() {
    // The regression: the key clamped 300 to 255 while the shader said
    // `LIGHT_COUNT_POINT = 300u`, so a prewarmed 300-light shader was
    // served for 255 or 400 lights.
    let d = temp("three-hundred");
    let scene = many_lights_scene(&d, 300);
    let out_dir = d.join("out");
    let out = glaze(&[
        "build",
        "--out",
        out_dir.to_str().unwrap(),
        "--scene",
        scene.to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let manifest: serde_json::Value =
        serde_json::from_slice(&std::fs::read(out_dir.join("manifest.json")).unwrap()).unwrap();
    let v = &manifest["variants"][0];
    assert_eq!(
        v["light_configs"],
        serde_json::json!({ "point": "dynamic" })
    );
    assert_eq!(v["key"]["lights"][0]["count"], "dynamic");
    assert_eq!(v["light_bindings"][0]["dynamic"], true);
    let wgsl = std::fs::read_to_string(out_dir.join(v["wgsl"].as_str().unwrap())).unwrap();
    assert!(!wgsl.contains("LIGHT_COUNT_POINT"), "{wgsl}");
    // The same variant serves 255 and 400 lights: render them from the
    // prewarmed build without compiling.
    for n in [255, 400] {
        let scene = many_lights_scene(&d.join(format!("n{n}")), n);
        let img = d.join(format!("{n}.pfm"));
        let out = glaze(&[
            "render",
            scene.to_str().unwrap(),
            "-o",
            img.to_str().unwrap(),
            "--prewarm",
            out_dir.to_str().unwrap(),
            "-v",
        ]);
        assert!(out.status.success(), "{}", text(&out.stderr));
        let err = text(&out.stderr);
        assert!(
            err.contains("lambert [point=dynamic] (cached)"),
            "{n}: {err}"
        );
        assert!(err.contains("0 compiled"), "{n}: {err}");
    }
    std::fs::remove_dir_all(d).unwrap();
}

#[test]
fn build_from_a_miss_log_builds_the_configurations_it_names() {
    // The regression: the log was read per light kind and indexed per
    // configuration slot: `spot: 1` built `point:none`, and
    // `point:windowed: 2` built a variant without lights.
    let d = temp("log-configs");
    std::fs::create_dir_all(&d).unwrap();
    let log = d.join("misses.json");
    std::fs::write(
        &log,
        r#"{ "variants": [
            { "material": "lambert", "features": {}, "lights": { "spot": 1 } },
            { "material": "lambert", "features": {}, "lights": { "point:windowed": 2 } },
            { "material": "lambert", "features": {}, "lights": { "point": "dynamic" } }
        ] }"#,
    )
    .unwrap();
    let out_dir = d.join("out");
    let out = glaze(&[
        "build",
        "--out",
        out_dir.to_str().unwrap(),
        "--variants",
        log.to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let manifest: serde_json::Value =
        serde_json::from_slice(&std::fs::read(out_dir.join("manifest.json")).unwrap()).unwrap();
    let configs: Vec<&serde_json::Value> = manifest["variants"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| &v["light_configs"])
        .collect();
    assert_eq!(configs.len(), 3);
    for want in [
        serde_json::json!({ "spot": 1 }),
        serde_json::json!({ "point:windowed": 2 }),
        serde_json::json!({ "point": "dynamic" }),
    ] {
        assert!(configs.contains(&&want), "{want} not in {configs:?}");
    }
    for v in manifest["variants"].as_array().unwrap() {
        let wgsl = std::fs::read_to_string(out_dir.join(v["wgsl"].as_str().unwrap())).unwrap();
        if v["light_configs"] == serde_json::json!({ "spot": 1 }) {
            assert!(wgsl.contains("spot_l(light, p)"), "{wgsl}");
            assert!(!wgsl.contains("point_l"));
        }
        if v["light_configs"] == serde_json::json!({ "point:windowed": 2 }) {
            assert!(
                wgsl.contains("falloff_windowed(") && wgsl.contains("LIGHT_COUNT_POINT: u32 = 2u")
            );
        }
    }
    // A log naming what the project does not have is an error, not a guess.
    for (bad, says) in [
        (
            r#"{"variants":[{"material":"lambret","features":{},"lights":{}}]}"#,
            "did you mean `lambert`",
        ),
        (
            r#"{"variants":[{"material":"lambert","features":{},"lights":{"piont":1}}]}"#,
            "light configuration `piont`",
        ),
        (
            r#"{"variants":[{"material":"gooch-rim","features":{"rim":"maybe"},"lights":{}}]}"#,
            "feature `rim`",
        ),
    ] {
        std::fs::write(&log, bad).unwrap();
        let out = glaze(&[
            "build",
            "--out",
            out_dir.to_str().unwrap(),
            "--variants",
            log.to_str().unwrap(),
        ]);
        assert_eq!(out.status.code(), Some(1), "{bad}");
        assert!(
            text(&out.stderr).contains(says),
            "{bad}: {}",
            text(&out.stderr)
        );
    }
    std::fs::remove_dir_all(d).unwrap();
}

#[test]
fn a_scene_that_never_ends_is_refused_not_read() {
    // The regression: `/dev/zero` as a scene read until memory ran out.
    let d = temp("dev-zero");
    std::fs::create_dir_all(&d).unwrap();
    let out = glaze(&[
        "render",
        "/dev/zero",
        "-o",
        d.join("x.png").to_str().unwrap(),
    ]);
    assert_eq!(out.status.code(), Some(1));
    assert!(
        text(&out.stderr).contains("not a regular file"),
        "{}",
        text(&out.stderr)
    );
    std::fs::remove_dir_all(d).unwrap();
}

#[test]
fn a_manifest_naming_files_outside_its_build_is_refused_and_never_quoted() {
    let d = temp("prewarm-escape");
    let build = d.join("build");
    let out = glaze(&[
        "build",
        "--out",
        build.to_str().unwrap(),
        "--material",
        "lambert",
        "--lights",
        "directional=1",
    ]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let manifest = build.join("manifest.json");
    let m = std::fs::read_to_string(&manifest).unwrap();
    let v: serde_json::Value = serde_json::from_str(&m).unwrap();
    let wgsl = v["variants"][0]["wgsl"].as_str().unwrap().to_string();
    for evil in ["../../../../../../etc/passwd", "/etc/passwd"] {
        std::fs::write(&manifest, m.replace(&wgsl, evil)).unwrap();
        let out = glaze(&[
            "render",
            "tests/scenes/gpu/gooch-plane.toml",
            "-o",
            d.join("x.pfm").to_str().unwrap(),
            "--prewarm",
            build.to_str().unwrap(),
        ]);
        let err = text(&out.stderr);
        assert_eq!(out.status.code(), Some(1), "{err}");
        assert!(
            err.contains("`wgsl` is `") && err.contains("not `shaders/"),
            "{err}"
        );
        assert!(!err.contains("root:"), "{err}");
    }
    std::fs::remove_dir_all(d).unwrap();
}

#[test]
fn building_an_abstract_material_says_it_is_abstract() {
    let d = temp("abstract");
    let out = glaze(&[
        "build",
        "--out",
        d.to_str().unwrap(),
        "--material",
        "surface",
    ]);
    assert_eq!(out.status.code(), Some(1));
    let err = text(&out.stderr);
    assert!(err.contains("material `surface` is abstract"), "{err}");
    assert!(
        err.contains("lambert"),
        "names the materials built from it: {err}"
    );
}

#[test]
fn a_build_killed_at_any_moment_leaves_a_complete_output() {
    // kill -9 a build at 20 points in its run: the manifest always parses
    // and lists only files that exist, each shader whole (its bytes hash to
    // its name: shaders are written in place, not renamed).
    let d = temp("killed");
    let out_dir = d.join("out");
    let first = glaze(&[
        "build",
        "--out",
        out_dir.to_str().unwrap(),
        "--lights",
        "directional=0..1",
    ]);
    assert!(first.status.success());
    let full = std::time::Instant::now();
    let _ = glaze(&["build", "--out", out_dir.to_str().unwrap()]);
    let run = full.elapsed();
    for i in 0..20u32 {
        // Alternate between two outputs so that each kill interrupts a
        // build that replaces files.
        let lights = if i % 2 == 0 {
            "directional=0..2,point=0..4"
        } else {
            "directional=0..1"
        };
        let mut child = Command::new(env!("CARGO_BIN_EXE_glaze"))
            .args([
                "build",
                "--out",
                out_dir.to_str().unwrap(),
                "--lights",
                lights,
            ])
            .current_dir(root())
            .stdout(std::process::Stdio::null())
            .stderr(std::process::Stdio::null())
            .spawn()
            .unwrap();
        std::thread::sleep(run.mul_f64((i as f64 * 0.61803) % 1.0));
        let _ = child.kill();
        let _ = child.wait();
        let m: serde_json::Value =
            serde_json::from_slice(&std::fs::read(out_dir.join("manifest.json")).unwrap())
                .unwrap_or_else(|e| panic!("kill {i}: the manifest does not parse: {e}"));
        for v in m["variants"].as_array().unwrap() {
            let f = out_dir.join(v["wgsl"].as_str().unwrap());
            let bytes = std::fs::read(&f).unwrap_or_else(|e| {
                panic!("kill {i}: {} is listed and unreadable: {e}", f.display())
            });
            let wgsl = String::from_utf8(bytes)
                .unwrap_or_else(|_| panic!("kill {i}: {} is not UTF-8", f.display()));
            assert_eq!(
                glaze_compile::hash_wgsl(&wgsl),
                v["hash"].as_str().unwrap(),
                "kill {i}: {} is listed and torn",
                f.display()
            );
        }
    }
    std::fs::remove_dir_all(d).unwrap();
}

/// The accuracy report's white furnace: single scattering loses energy
/// with roughness, multiscatter returns it (within 3 %).
fn furnace_returns_what_single_scattering_loses(report: &serde_json::Value) {
    let furnace = report["curves"]
        .as_array()
        .unwrap()
        .iter()
        .find(|c| c["name"] == "furnace")
        .expect("the furnace curve");
    for line in furnace["lines"].as_array().unwrap() {
        let (label, points) = (line[0].as_str().unwrap(), line[1].as_array().unwrap());
        let last = points.last().unwrap()[1].as_f64().unwrap();
        if label.starts_with("multiscatter") {
            assert!((last - 1.0).abs() < 0.03, "{label}: {last}");
        } else if label.ends_with("n·v = 1") {
            assert!(last < 0.4, "{label}: {last}");
        }
    }
}

/// The quick accuracy run's `texture` family: mips cut the receding
/// plane's aliasing; under magnification the constant-square truth is
/// nearest's own picture; a mip chain costs a third more memory; MSAA
/// shades once a pixel (no change), supersampling shades every sample
/// (less aliasing).
fn texture_family_prices_filtering(entries: &[serde_json::Value]) {
    let of = |choice: &str| {
        entries
            .iter()
            .find(|e| e["family"] == "texture" && e["choice"] == choice)
            .unwrap_or_else(|| panic!("no texture {choice}"))
    };
    let mean = |choice: &str| of(choice)["mean_error"].as_f64().unwrap();
    let extra = |c: &str, k: &str| of(c)["extra"][k].as_f64().unwrap();
    assert!(
        extra("trilinear", "receding checker, minified: mean")
            < extra("bilinear", "receding checker, minified: mean")
    );
    assert!(extra("nearest", "magnified checker: mean") < 1e-6);
    assert!(extra("bilinear", "magnified checker: mean") > 1e-2);
    let ratio =
        extra("trilinear", "texture memory (KiB)") / extra("nearest", "texture memory (KiB)");
    assert!((ratio - 4.0 / 3.0).abs() < 1e-3, "{ratio}");
    let (msaa, one) = (mean("trilinear + msaa 4"), mean("trilinear"));
    assert!((msaa - one).abs() <= 1e-4 * one, "{msaa} {one}");
    assert!(
        extra("nearest + ssaa 4", "receding checker, minified: mean")
            < extra("nearest", "receding checker, minified: mean")
    );
}

#[test]
fn accuracy_quick_prices_every_family_and_writes_json_markdown_and_plots() {
    let d = temp("accuracy");
    let out = glaze(&["accuracy", "--quick", "--out", d.to_str().unwrap()]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let report: serde_json::Value =
        serde_json::from_slice(&std::fs::read(d.join("accuracy.json")).unwrap()).unwrap();
    let entries = report["entries"].as_array().unwrap();
    let of = |family: &str, choice: &str| {
        entries
            .iter()
            .find(|e| e["family"] == family && e["choice"] == choice)
            .unwrap_or_else(|| panic!("no {family} {choice}"))
    };
    let mean = |family: &str, choice: &str| of(family, choice)["mean_error"].as_f64().unwrap();
    // More samples, less error; the representative point is far off.
    assert!(mean("capsule", "representative") > 0.5);
    assert!(mean("capsule", "integrated4") > mean("capsule", "integrated8"));
    assert!(mean("capsule", "integrated8") > mean("capsule", "integrated"));
    assert!(mean("capsule", "integrated") > mean("capsule", "integrated32"));
    // Exact choices are exact to f32 rounding.
    for (f, c) in [
        ("hoisting", "hoisted"),
        ("hoisting", "per_pixel"),
        ("light_count", "exact"),
        ("light_count", "dynamic"),
        ("stage", "pixel-true"),
    ] {
        assert!(of(f, c)["max_error"].as_f64().unwrap() < 1e-4, "{f} {c}");
    }
    assert!(mean("stage", "vertex-true") > 1e-3);
    // brdf: the exact form is exact to f32 rounding, every approximation
    // is measurably off it, and each variant is timed.
    assert!(of("brdf", "fresnel exact")["max_error"].as_f64().unwrap() < 1e-4);
    assert!(mean("brdf", "gltf") > mean("brdf", "fresnel exact"));
    for c in [
        "visibility smith_separable",
        "visibility hammon",
        "visibility kelemen",
    ] {
        assert!(
            mean("brdf", c) > 10.0 * mean("brdf", "fresnel exact"),
            "{c}"
        );
        assert!(of("brdf", c)["time_ms"].as_f64().is_some(), "{c}");
    }
    assert!(mean("brdf-area", "sampled64") < mean("brdf-area", "representative"));
    assert!(of("brdf-area", "polygon")["time_ms"].as_f64().is_some());
    furnace_returns_what_single_scattering_loses(&report);
    // The exact curve misses only by one code, at boundaries; linear is no
    // sRGB at all.
    assert_eq!(of("encoding", "srgb")["max_error"], 1.0);
    assert!(mean("encoding", "linear") > 10.0);
    assert_eq!(of("decoding", "exact")["max_error"], 0.0);
    texture_family_prices_filtering(entries);
    // The fallback: each ubershader draws its exact variant's image (f32
    // tolerance of it) and is timed beside it.
    for m in ["gooch-rim", "gooch-stages", "standard"] {
        let u = of("fallback", &format!("{m} ubershader"));
        assert!(u["max_error"].as_f64().unwrap() < 1e-4, "{m}: {u}");
        assert!(u["time_ms"].as_f64().is_some(), "{m}");
        assert!(
            of("fallback", &format!("{m} exact"))["time_ms"]
                .as_f64()
                .is_some()
        );
    }
    // Antialiasing: more samples, less error at edges; MSAA leaves the
    // zone plate as it was, supersampling does not; every frame timed and
    // its targets counted.
    assert!(mean("antialiasing", "ssaa grid 16") < 0.5 * mean("antialiasing", "none"));
    assert!(mean("antialiasing", "msaa 4") < mean("antialiasing", "none"));
    let zone = |c: &str| {
        of("antialiasing", c)["extra"]["zone plate: mean"]
            .as_f64()
            .unwrap()
    };
    assert!((zone("msaa 4") - zone("none")).abs() < 1e-3 * zone("none"));
    assert!(zone("ssaa grid 16") < 0.2 * zone("none"));
    let mib = |c: &str| {
        of("antialiasing", c)["extra"]["targets (MiB)"]
            .as_f64()
            .unwrap()
    };
    assert!(mib("ssaa grid 16") > mib("accumulation grid 16"));
    assert!(
        of("antialiasing", "ssaa grid 64")["time_ms"]
            .as_f64()
            .is_some()
    );
    assert!(
        d.join("plots/antialiasing-crops.png")
            .metadata()
            .is_ok_and(|m| m.len() > 1000)
    );
    // Transparency: lists and enough peels are exact, object order is
    // not once layers cross or the order is the scene's, weighted OIT is
    // an approximation; straight alpha fringes once filtered.
    for (f, c) in [
        ("transparency-4", "per-pixel list 16"),
        ("transparency-4", "depth peeling 4"),
        ("transparency-16", "depth peeling 16"),
        ("transparency-1", "sorted"),
    ] {
        assert!(of(f, c)["max_error"].as_f64().unwrap() < 1e-4, "{f} {c}");
    }
    assert!(mean("transparency-4", "unsorted") > 10.0 * mean("transparency-4", "sorted"));
    assert!(mean("transparency-16", "weighted mcguire_bavoil f32") > 1e-3);
    assert_eq!(
        of("transparency-16", "per-pixel list 16")["extra"]["overflowed pixels"],
        0.0
    );
    assert!(mean("alpha_mode", "straight") > 0.01);
    assert!(
        of("alpha_mode", "premultiplied")["max_error"]
            .as_f64()
            .unwrap()
            < 1e-12
    );
    for f in ["transparency-4-crops", "alpha_mode-crops", "brdf-furnace"] {
        let p = d.join(format!("plots/{f}.png"));
        assert!(
            p.metadata().is_ok_and(|m| m.len() > 1000),
            "{}",
            p.display()
        );
    }
    for f in [
        "capsule",
        "brdf",
        "stage",
        "hoisting",
        "light_count",
        "encoding",
        "antialiasing",
        "transparency-1",
        "transparency-4",
        "transparency-16",
    ] {
        for ext in ["svg", "png"] {
            let p = d.join(format!("plots/{f}.{ext}"));
            assert!(p.metadata().is_ok_and(|m| m.len() > 500), "{}", p.display());
        }
    }
    let md = std::fs::read_to_string(d.join("accuracy.md")).unwrap();
    assert!(md.contains("## `capsule`") && md.contains("★") && md.contains("Quick run"));
    assert!(md.contains("## `brdf`"));
    std::fs::remove_dir_all(d).unwrap();
}

#[test]
fn render_antialias_overrides_the_scene_and_reports_its_passes() {
    let d = temp("antialias");
    std::fs::create_dir_all(&d).unwrap();
    let out = d.join("edge.png");
    for (spec, pass) in [
        ("msaa:4", "MSAA"),
        ("ssaa:grid:16", "resolve: grid 16"),
        ("accumulation:halton:8", "accumulate x8"),
        ("morphological", "morphological: FXAA"),
        ("none", "opaque: 1 draw(s)"),
    ] {
        let o = glaze(&[
            "render",
            "tests/scenes/aa/edge-2deg.toml",
            "--backend",
            "vulkan",
            "--antialias",
            spec,
            "-v",
            "-o",
            out.to_str().unwrap(),
        ]);
        let err = text(&o.stderr);
        assert!(o.status.success(), "{spec}: {err}");
        assert!(err.contains(pass), "{spec}: {err}");
        assert!(err.contains("target: "), "{spec}: {err}");
    }
    // A bad override is located in what the flag stands for.
    let o = glaze(&[
        "render",
        "tests/scenes/aa/edge-2deg.toml",
        "--antialias",
        "ssaa:grid:7",
        "-o",
        out.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(1));
    let err = text(&o.stderr);
    assert!(err.contains("pattern `grid` takes a square"), "{err}");
    assert!(err.contains("--antialias ssaa:grid:7"), "{err}");
    let o = glaze(&[
        "render",
        "tests/scenes/aa/edge-2deg.toml",
        "--antialias",
        "msaa:rgss",
        "-o",
        out.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(1));
    assert!(text(&o.stderr).contains("not a sample count"));
}

/// A material of `n` boolean features (unused by its nodes: they still
/// multiply its variants), in a project of its own beside the shipped
/// templates.
fn wide_material(dir: &std::path::Path, n: usize, max_variants: Option<u64>) -> PathBuf {
    let m = dir.join("materials");
    std::fs::create_dir_all(&m).unwrap();
    for base in ["surface", "lambert"] {
        let file = format!("{base}.toml");
        std::fs::copy(root().join("materials").join(&file), m.join(&file)).unwrap();
    }
    let mut t = String::from("description = \"many switches\"\nextends = \"lambert\"\n");
    if let Some(b) = max_variants {
        t += &format!("max_variants = {b}\n");
    }
    for i in 0..n {
        t += &format!("\n[features.f{i:02}]\ndefault = false\n");
    }
    std::fs::write(m.join("wide.toml"), t).unwrap();
    m
}

#[test]
fn variant_explosion_is_refused_before_anything_is_made() {
    let d = temp("budget");
    let m = wide_material(&d, 30, None);
    let templates = root().join("templates");
    let dirs = [
        "--materials",
        m.to_str().unwrap(),
        "--templates",
        templates.to_str().unwrap(),
    ];
    // 2^30 feature combinations x 15 light combinations of the default
    // --lights: counted, not enumerated.
    for cmd in [
        vec!["variants", "wide"],
        vec!["build", "--out", d.join("out").to_str().unwrap()],
        vec!["check", m.join("wide.toml").to_str().unwrap()],
    ] {
        let mut args: Vec<&str> = cmd.clone();
        args.extend(dirs);
        let o = glaze(&args);
        let err = text(&o.stderr);
        assert_eq!(o.status.code(), Some(1), "{cmd:?}: {err}");
        assert!(
            err.contains("material `wide` spans 2^30 (30 boolean features) × 15 light combinations = 16,106,127,360 variants, over the budget of 65,536 (glaze's default)"),
            "{cmd:?}: {err}"
        );
        assert!(err.contains("max_variants"), "{err}");
    }
    assert!(!d.join("out/manifest.json").exists());
    // The build's budget and the material's own.
    let o = glaze(
        &[
            &["variants", "wide", "--max-variants", "1000000"][..],
            &dirs[..],
        ]
        .concat(),
    );
    assert_eq!(o.status.code(), Some(1));
    assert!(
        text(&o.stderr).contains("over the budget of 1,000,000 (`--max-variants`)"),
        "{}",
        text(&o.stderr)
    );
    let small = wide_material(&d, 3, Some(120));
    let o = glaze(
        &[&[
            "variants",
            "wide",
            "--materials",
            small.to_str().unwrap(),
            "--templates",
            templates.to_str().unwrap(),
        ][..]]
        .concat(),
    );
    assert!(o.status.success(), "{}", text(&o.stderr));
    assert!(
        text(&o.stdout).contains("120 variants"),
        "{}",
        text(&o.stdout)
    );
    let tight = wide_material(&d, 3, Some(119));
    let o = glaze(&[
        "variants",
        "wide",
        "--materials",
        tight.to_str().unwrap(),
        "--templates",
        templates.to_str().unwrap(),
    ]);
    let err = text(&o.stderr);
    assert_eq!(o.status.code(), Some(1));
    assert!(
        err.contains("= 120 variants, over the budget of 119 (the material's `max_variants`)"),
        "{err}"
    );
    assert!(
        err.contains("wide.toml:3:"),
        "located at max_variants: {err}"
    );
    std::fs::remove_dir_all(&d).unwrap();
}

/// `N shaders validated` of a build's summary line.
fn validated(stdout: &str) -> usize {
    let at = stdout.find(" shaders validated").expect("a build summary");
    stdout[..at].rsplit('(').next().unwrap().parse().unwrap()
}

#[test]
fn builds_are_incremental_and_content_addressed() {
    let d = temp("incremental");
    fn copy(from: &std::path::Path, to: &std::path::Path) {
        std::fs::create_dir_all(to).unwrap();
        for e in std::fs::read_dir(from).unwrap() {
            let e = e.unwrap();
            if e.file_type().unwrap().is_dir() {
                copy(&e.path(), &to.join(e.file_name()));
            } else {
                std::fs::copy(e.path(), to.join(e.file_name())).unwrap();
            }
        }
    }
    for dir in ["materials", "templates"] {
        copy(&root().join(dir), &d.join(dir));
    }
    let out = d.join("out");
    let build = || {
        let o = Command::new(env!("CARGO_BIN_EXE_glaze"))
            .args(["build", "--out", out.to_str().unwrap()])
            .current_dir(&d)
            // One thread: no two threads validate the same shader at once,
            // so the counts are exact.
            .env("RAYON_NUM_THREADS", "1")
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", text(&o.stderr));
        text(&o.stdout)
    };
    // The distinct variant shaders of a manifest (hoist shaders apart),
    // of one material or all.
    let shaders = |of: Option<&str>| -> usize {
        let m: serde_json::Value =
            serde_json::from_slice(&std::fs::read(out.join("manifest.json")).unwrap()).unwrap();
        let mut h: Vec<String> = m["variants"]
            .as_array()
            .unwrap()
            .iter()
            .filter(|v| of.is_none_or(|o| v["material"] == o))
            // Of one material: those whose closure holds rim_light (the
            // variants with the rim switched off do not read rim.wgsl).
            .filter(|v| {
                of.is_none()
                    || std::fs::read_to_string(out.join(v["wgsl"].as_str().unwrap()))
                        .unwrap()
                        .contains("fn rim_light")
            })
            .map(|v| v["hash"].as_str().unwrap().to_string())
            .collect();
        h.sort();
        h.dedup();
        h.len()
    };
    let cold = build();
    let distinct = shaders(None);
    assert_eq!(validated(&cold), distinct, "{cold}");
    let manifest = std::fs::read(out.join("manifest.json")).unwrap();
    // Nothing changed: nothing is built, and nothing is written.
    assert!(build().contains("is up to date"));
    // A description changes no shader: the build runs, validates nothing.
    let gr = d.join("materials/gooch-rim.toml");
    let text0 = std::fs::read_to_string(&gr).unwrap();
    std::fs::write(
        &gr,
        text0.replace("description = \"", "description = \"(edited) "),
    )
    .unwrap();
    let after = build();
    assert_eq!(validated(&after), 0, "{after}");
    // A template only gooch-rim reads: only the shaders whose closure
    // holds it are validated again.
    let rim = d.join("materials/rim.wgsl");
    let w = std::fs::read_to_string(&rim).unwrap();
    std::fs::write(
        &rim,
        w.replace(
            "return rim_color * pow(k, rim_power);",
            "return rim_color * pow(k, rim_power) * 1.0;",
        ),
    )
    .unwrap();
    let after = build();
    let rim_shaders = shaders(Some("gooch-rim"));
    assert!(rim_shaders > 0);
    assert_eq!(validated(&after), rim_shaders, "{after}");
    assert!(rim_shaders < distinct / 2);
    // Undone: the first manifest again, byte for byte, validating nothing.
    std::fs::write(&gr, &text0).unwrap();
    std::fs::write(&rim, &w).unwrap();
    let again = build();
    assert_eq!(validated(&again), 0, "{again}");
    assert_eq!(std::fs::read(out.join("manifest.json")).unwrap(), manifest);
    // Without the cache, everything is validated again.
    let o = Command::new(env!("CARGO_BIN_EXE_glaze"))
        .args([
            "build",
            "--no-cache",
            "--out",
            d.join("out2").to_str().unwrap(),
        ])
        .current_dir(&d)
        .env("RAYON_NUM_THREADS", "1")
        .output()
        .unwrap();
    assert_eq!(validated(&text(&o.stdout)), distinct);
    std::fs::remove_dir_all(&d).unwrap();
}

/// Runs `tool` on `file`: a failure names the file and the tool's output.
fn check_with(tool: &str, file: &std::path::Path) {
    let o = Command::new(tool).arg(file).output().unwrap_or_else(|e| {
        panic!("{tool} is needed to check cross-compiled shaders ({e}); install spirv-tools and glslang-tools (.ci/run does)")
    });
    assert!(
        o.status.success(),
        "{tool} {}: {}{}",
        file.display(),
        text(&o.stdout),
        text(&o.stderr)
    );
}

/// Runs `tool` over many files at once (glslangValidator takes a list: its
/// start-up, not the check, was most of this test's time), in batches.
fn check_all_with(tool: &str, files: &[std::path::PathBuf]) {
    for chunk in files.chunks(256) {
        let o = Command::new(tool).args(chunk).output().unwrap_or_else(|e| {
            panic!("{tool} is needed to check cross-compiled shaders ({e}); install spirv-tools and glslang-tools (.ci/run does)")
        });
        assert!(
            o.status.success(),
            "{tool} over {} files: {}{}",
            chunk.len(),
            text(&o.stdout),
            text(&o.stderr)
        );
    }
}

#[test]
fn cross_compiled_targets_validate() {
    let d = temp("targets");
    let o = glaze(&[
        "build",
        "--out",
        d.to_str().unwrap(),
        "--target",
        "wgsl,spirv,glsl,msl,hlsl",
    ]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    let m: serde_json::Value =
        serde_json::from_slice(&std::fs::read(d.join("manifest.json")).unwrap()).unwrap();
    let (mut spv, mut glsl, mut other) = (0, 0, 0);
    let mut glsl_files = Vec::new();
    let mut seen = std::collections::BTreeSet::new();
    for v in m["variants"].as_array().unwrap() {
        let mut records = vec![v];
        if !v["hoist"].is_null() {
            records.push(&v["hoist"]);
        }
        for r in records {
            let targets = r["targets"].as_object().unwrap();
            assert_eq!(
                targets.keys().collect::<Vec<_>>(),
                ["glsl", "hlsl", "msl", "spirv"]
            );
            for files in targets.values() {
                for f in files.as_array().unwrap() {
                    let f = f.as_str().unwrap();
                    if !seen.insert(f.to_string()) {
                        continue;
                    }
                    let path = d.join(f);
                    if f.ends_with(".spv") {
                        check_with("spirv-val", &path);
                        spv += 1;
                    } else if f.ends_with(".glsl") {
                        glsl_files.push(path);
                        glsl += 1;
                    } else {
                        assert!(path.metadata().unwrap().len() > 100, "{f}");
                        other += 1;
                    }
                }
            }
        }
    }
    check_all_with("glslangValidator", &glsl_files);
    // Every distinct shader once per target; GLSL once per entry point.
    let shaders = std::fs::read_dir(d.join("shaders"))
        .unwrap()
        .filter(|e| e.as_ref().unwrap().path().extension().unwrap() == "wgsl")
        .count();
    let hoists: std::collections::BTreeSet<&str> = m["variants"]
        .as_array()
        .unwrap()
        .iter()
        .filter_map(|v| v["hoist"]["hash"].as_str())
        .collect();
    assert_eq!(spv, shaders);
    // A variant has a vertex and a fragment entry point, a hoist shader
    // one compute entry point.
    assert_eq!(glsl, 2 * (shaders - hoists.len()) + hoists.len());
    assert_eq!(other, 2 * shaders);
    // Without --target the next build removes them, and only them.
    let o = glaze(&["build", "--out", d.to_str().unwrap()]);
    assert!(o.status.success());
    let left: Vec<_> = std::fs::read_dir(d.join("shaders"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().unwrap() != "wgsl")
        .collect();
    assert!(
        left.is_empty(),
        "{} files left, e.g. {:?}",
        left.len(),
        left.first()
    );
    std::fs::remove_dir_all(&d).unwrap();
}

#[test]
fn sharded_builds_merge_into_the_single_machine_output_byte_for_byte() {
    let d = temp("shards");
    let whole = d.join("whole");
    let o = glaze(&[
        "build",
        "--out",
        whole.to_str().unwrap(),
        "--target",
        "wgsl,spirv",
    ]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    let mut parts = Vec::new();
    let mut counted = 0;
    for k in 1..=3 {
        let part = d.join(format!("part{k}"));
        let o = glaze(&[
            "build",
            "--shard",
            &format!("{k}/3"),
            "--out",
            part.to_str().unwrap(),
            "--target",
            "wgsl,spirv",
        ]);
        assert!(o.status.success(), "{}", text(&o.stderr));
        assert!(!text(&o.stderr).contains("warning"), "{}", text(&o.stderr));
        let m: serde_json::Value =
            serde_json::from_slice(&std::fs::read(part.join("manifest.json")).unwrap()).unwrap();
        let n = m["variants"].as_array().unwrap().len();
        assert!(n > 0);
        counted += n;
        parts.push(part);
    }
    // Given in any order.
    let merged = d.join("merged");
    let mut args = vec!["merge", "--out", merged.to_str().unwrap()];
    args.extend([2, 0, 1].map(|i| parts[i].to_str().unwrap()));
    let o = glaze(&args);
    assert!(o.status.success(), "{}", text(&o.stderr));
    let whole_manifest = std::fs::read(whole.join("manifest.json")).unwrap();
    let v: serde_json::Value = serde_json::from_slice(&whole_manifest).unwrap();
    assert_eq!(counted, v["variants"].as_array().unwrap().len());
    assert_eq!(
        std::fs::read(merged.join("manifest.json")).unwrap(),
        whole_manifest
    );
    let files = |dir: &std::path::Path| {
        let mut f: Vec<(String, Vec<u8>)> = std::fs::read_dir(dir.join("shaders"))
            .unwrap()
            .map(|e| {
                let p = e.unwrap().path();
                (
                    p.file_name().unwrap().to_string_lossy().into_owned(),
                    std::fs::read(&p).unwrap(),
                )
            })
            .collect();
        f.sort();
        f
    };
    assert_eq!(files(&merged), files(&whole));
    // A part missing, or a part of another split, is an error.
    let o = glaze(&[
        "merge",
        "--out",
        d.join("bad").to_str().unwrap(),
        parts[0].to_str().unwrap(),
        parts[2].to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(1));
    assert!(
        text(&o.stderr).contains("part 2 of 3 is missing"),
        "{}",
        text(&o.stderr)
    );
    let o = glaze(&[
        "merge",
        "--out",
        d.join("bad").to_str().unwrap(),
        whole.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(1));
    assert!(text(&o.stderr).contains("is not the output of a sharded build"));
    std::fs::remove_dir_all(&d).unwrap();
}

#[test]
fn json_messages_and_a_depfile_for_build_systems() {
    let d = temp("json");
    let out = d.join("out");
    let dep = d.join("shaders.d");
    let args = [
        "build",
        "--out",
        out.to_str().unwrap(),
        "--material",
        "gooch-rim",
        "--material",
        "gooch-stages",
        "--message-format",
        "json",
        "--depfile",
        dep.to_str().unwrap(),
    ];
    let lines = |o: &Output| -> Vec<serde_json::Value> {
        text(&o.stdout)
            .lines()
            .map(|l| serde_json::from_str(l).unwrap_or_else(|e| panic!("{l}: {e}")))
            .collect()
    };
    let o = glaze(&args);
    assert!(o.status.success(), "{}", text(&o.stderr));
    let msgs = lines(&o);
    let of = |r: &str| msgs.iter().filter(|m| m["reason"] == r).count();
    // 120 exact variants and 4 ubershaders (gooch-rim's, and one per
    // stage of gooch-stages'), 107 distinct shaders: the variants without
    // lights of each material are one shader whatever their features
    // (nothing but the sums reads them), and gooch-stages' flat ones
    // equal others (threads racing on one shader may both validate it).
    assert_eq!(of("compiled") + of("reused"), 124);
    assert!((107..124).contains(&of("compiled")), "{}", of("compiled"));
    let end = msgs.last().unwrap();
    assert_eq!(end["reason"], "build-finished");
    assert_eq!(end["success"], true);
    assert_eq!(end["validated"], of("compiled"));
    // The depfile names the manifest and every input, rim.wgsl included.
    let depfile = std::fs::read_to_string(&dep).unwrap();
    assert!(depfile.starts_with(&format!("{}:", out.join("manifest.json").display())));
    for input in [
        "materials/gooch-rim.toml",
        "materials/rim.wgsl",
        "templates/library.toml",
    ] {
        assert!(depfile.contains(input), "{input}: {depfile}");
    }
    // Nothing to do is said too.
    let msgs = lines(&glaze(&args));
    assert_eq!(msgs.len(), 1);
    assert_eq!(msgs[0]["up_to_date"], true);
    // An error carries its file, line and column.
    let bad = d.join("materials");
    std::fs::create_dir_all(&bad).unwrap();
    std::fs::write(bad.join("broken.toml"), "description = \"x\"\noutput = 3\n").unwrap();
    let o = glaze(&[
        "build",
        "--out",
        out.to_str().unwrap(),
        "--materials",
        bad.to_str().unwrap(),
        "--message-format",
        "json",
    ]);
    assert_eq!(o.status.code(), Some(1));
    let msgs = lines(&o);
    let e = msgs
        .iter()
        .find(|m| m["reason"] == "error")
        .expect("an error message");
    assert!(e["file"].as_str().unwrap().ends_with("broken.toml"), "{e}");
    assert_eq!(e["line"], 2, "{e}");
    assert!(e["column"].as_u64().unwrap() >= 1);
    assert_eq!(msgs.last().unwrap()["success"], false);
    std::fs::remove_dir_all(&d).unwrap();
}

/// Regression (#31, minor): in `--message-format json` only the project's
/// own diagnostics were JSON; a bad `--target` or `--lights`, a scene's
/// mistake, a depfile path make cannot read back and an unwritable output
/// were printed as human text on stderr, and stdout ended with no
/// `build-finished`. Each is an `error` message now (located where it has
/// a file), followed by `build-finished` with `success: false`, and
/// nothing on stderr.
#[test]
fn json_mode_reports_every_error_as_a_message() {
    let d = temp("json-errors");
    std::fs::create_dir_all(&d).unwrap();
    let out = d.join("out");
    let out = out.to_str().unwrap();
    let bad_scene = d.join("bad.toml");
    let scene = std::fs::read_to_string(root().join("tests/scenes/gpu/gooch-plane.toml")).unwrap();
    std::fs::write(
        &bad_scene,
        scene.replace("fov_y_degrees = 50.0", "fov_y_degrees = 0.0"),
    )
    .unwrap();
    let blocker = d.join("file");
    std::fs::write(&blocker, "not a directory").unwrap();
    let cases: Vec<(Vec<&str>, &str, Option<&str>)> = vec![
        (vec!["--target", "wgsl,dxil"], "--target", None),
        (vec!["--lights", "point=1..x"], "--lights", None),
        (
            vec!["--scene", bad_scene.to_str().unwrap()],
            "fov_y_degrees",
            Some("bad.toml"),
        ),
    ];
    // A `;` in the manifest's path, which make cannot read back.
    let odd_out = d.join("o;x");
    let dep = d.join("x.d");
    let depfile_case = vec!["--material", "lambert", "--depfile", dep.to_str().unwrap()];
    let cases = cases
        .into_iter()
        .map(|(e, says, file)| (out, e, says, file))
        .chain([(odd_out.to_str().unwrap(), depfile_case, "--depfile", None)]);
    for (out, extra, says, file) in cases {
        let mut args = vec!["build", "--out", out, "--message-format", "json"];
        args.extend(&extra);
        let o = glaze(&args);
        assert_eq!(o.status.code(), Some(1), "{extra:?}");
        assert_eq!(text(&o.stderr), "", "{extra:?}: nothing as human text");
        let msgs: Vec<serde_json::Value> = text(&o.stdout)
            .lines()
            .map(|l| serde_json::from_str(l).unwrap_or_else(|e| panic!("{l}: {e}")))
            .collect();
        let e = msgs
            .iter()
            .find(|m| m["reason"] == "error")
            .unwrap_or_else(|| panic!("{extra:?}: no error message in {msgs:?}"));
        assert!(e["message"].as_str().unwrap().contains(says), "{e}");
        assert!(e["rendered"].as_str().unwrap().starts_with("error"), "{e}");
        match file {
            Some(f) => {
                assert!(e["file"].as_str().unwrap().ends_with(f), "{e}");
                assert!(e["line"].as_u64().unwrap() >= 1, "{e}");
            }
            None => assert!(e["file"].is_null(), "{e}"),
        }
        let end = msgs.last().unwrap();
        assert_eq!(end["reason"], "build-finished", "{extra:?}");
        assert_eq!(end["success"], false, "{extra:?}");
    }
    // An output that cannot be written.
    let o = glaze(&[
        "build",
        "--out",
        blocker.join("out").to_str().unwrap(),
        "--material",
        "lambert",
        "--message-format",
        "json",
    ]);
    assert_eq!(o.status.code(), Some(1));
    assert_eq!(text(&o.stderr), "");
    let last: serde_json::Value =
        serde_json::from_str(text(&o.stdout).lines().last().unwrap()).unwrap();
    assert_eq!(last["success"], false);
    assert!(
        text(&o.stdout).contains("cannot write"),
        "{}",
        text(&o.stdout)
    );
    std::fs::remove_dir_all(&d).unwrap();
}

/// `glaze` with arguments that need not be UTF-8.
fn glaze_os(args: &[&std::ffi::OsStr]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_glaze"))
        .args(args)
        .current_dir(root())
        .output()
        .expect("glaze runs")
}

/// Regression (reliability class 8): `--message-format json` panicked on
/// a non-UTF-8 `--out` after writing the output, with no build-finished
/// message.
#[cfg(unix)]
#[test]
fn json_messages_spell_a_non_utf8_path_instead_of_panicking() {
    use std::os::unix::ffi::OsStrExt;
    let d = temp("json-bytes");
    std::fs::create_dir_all(&d).unwrap();
    let out = d.join(std::ffi::OsStr::from_bytes(b"out-\xff"));
    let o = glaze_os(&[
        "build".as_ref(),
        "--out".as_ref(),
        out.as_os_str(),
        "--material".as_ref(),
        "lambert".as_ref(),
        "--message-format".as_ref(),
        "json".as_ref(),
    ]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    let last = text(&o.stdout).lines().last().unwrap_or("").to_string();
    let v: serde_json::Value = serde_json::from_str(&last).unwrap();
    assert_eq!(v["reason"], "build-finished");
    assert!(v["out"].as_str().unwrap().contains("out-\u{fffd}"), "{v}");
    std::fs::remove_dir_all(d).unwrap();
}

/// Regression (class 11): `build --scene` ignored `--target`.
#[test]
fn a_scene_build_writes_the_targets_it_is_asked_for() {
    let d = temp("scene-targets");
    let out = glaze(&[
        "build",
        "--out",
        d.to_str().unwrap(),
        "--scene",
        "tests/scenes/gpu/lambert-several-objects.toml",
        "--target",
        "wgsl,spirv",
    ]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let manifest: serde_json::Value =
        serde_json::from_slice(&std::fs::read(d.join("manifest.json")).unwrap()).unwrap();
    let variants = manifest["variants"].as_array().unwrap();
    assert_eq!(variants.len(), 2);
    for v in variants {
        let spv = v["targets"]["spirv"][0].as_str().expect("a spirv file");
        assert!(d.join(spv).is_file(), "{spv}");
    }
    std::fs::remove_dir_all(d).unwrap();
}

/// Options a scene's (or a miss log's) build has no use for are refused,
/// not ignored.
#[test]
fn a_scene_build_refuses_the_options_the_scene_decides() {
    for extra in [
        &["--lights", "point=1"][..],
        &["--material", "gooch"],
        &["--shard", "1/2"],
        &["--max-variants", "10"],
        &["--variants", "x.json"],
    ] {
        let mut args = vec![
            "build",
            "--out",
            "target/never",
            "--scene",
            "tests/scenes/gpu/lambert-several-objects.toml",
        ];
        args.extend_from_slice(extra);
        let o = glaze(&args);
        assert_eq!(o.status.code(), Some(2), "{extra:?}: {}", text(&o.stderr));
        assert!(
            text(&o.stderr).contains("cannot be used with"),
            "{}",
            text(&o.stderr)
        );
    }
}

/// Regression (class 7): a material computing NaN was refused for
/// `-o out.pfm` but written as black pixels to `-o out.png`.
#[test]
fn a_frame_of_nan_is_refused_for_every_output() {
    let d = temp("nan");
    std::fs::create_dir_all(d.join("materials")).unwrap();
    std::fs::write(
        d.join("materials/nan.wgsl"),
        "fn not_a_number(n: vec3<f32>) -> vec3<f32> {\n    return vec3<f32>(sqrt(dot(n, n) - 2.0));\n}\n",
    )
    .unwrap();
    std::fs::write(
        d.join("materials/nan.toml"),
        "description = \"computes sqrt(-1)\"\nwgsl = [\"nan.wgsl\"]\noutput = \"c\"\n[nodes.c]\nfn = \"not_a_number\"\n",
    )
    .unwrap();
    std::fs::write(
        d.join("scene.toml"),
        "[output]\nwidth = 16\nheight = 16\n[camera]\nposition = [0.0, 0.0, 3.0]\ntarget = [0.0, 0.0, 0.0]\nfov_y_degrees = 45.0\n[[object]]\nmesh = \"plane\"\nmaterial = \"nan\"\n",
    )
    .unwrap();
    let materials = d.join("materials");
    let scene = d.join("scene.toml");
    let templates = root().join("templates");
    for out in ["out.pfm", "out.png"] {
        let o = glaze(&[
            "render",
            "--materials",
            materials.to_str().unwrap(),
            "--templates",
            templates.to_str().unwrap(),
            scene.to_str().unwrap(),
            "-o",
            d.join(out).to_str().unwrap(),
        ]);
        assert_eq!(o.status.code(), Some(1), "{out}: {}", text(&o.stderr));
        assert!(
            text(&o.stderr).contains("NaN or infinite"),
            "{out}: {}",
            text(&o.stderr)
        );
        assert!(!d.join(out).exists(), "{out} was written");
    }
    std::fs::remove_dir_all(d).unwrap();
}

/// `--antialias` goes through the scene's own check of antialiasing
/// against transparency: a method that cannot run with the override is an
/// error at the flag, before anything is drawn (it used to draw with
/// every blended layer missing, or skip the supersampling asked for).
#[test]
fn an_antialias_override_is_checked_against_the_scenes_transparency() {
    let d = temp("aa-override");
    std::fs::create_dir_all(&d).unwrap();
    let out = d.join("x.png");
    for (name, scene, spec, says) in [
        (
            "weighted-msaa",
            "tests/scenes/forms/weighted-average.toml",
            "msaa:4",
            "does not run on a multisampled target",
        ),
        (
            "a2c-none",
            "tests/scenes/forms/alpha-to-coverage.toml",
            "none",
            "alpha to coverage needs a multisampled target",
        ),
        (
            "a2c-ssaa",
            "tests/scenes/forms/alpha-to-coverage.toml",
            "ssaa:grid:4",
            "alpha to coverage needs a multisampled target",
        ),
        (
            "stochastic-ssaa",
            "tests/scenes/forms/stochastic.toml",
            "ssaa:rgss",
            "does not combine with supersampling",
        ),
        (
            "stochastic-msaa",
            "tests/scenes/forms/stochastic.toml",
            "msaa:4",
            "does not run on a multisampled target",
        ),
    ] {
        let o = glaze(&[
            "render",
            scene,
            "--antialias",
            spec,
            "-o",
            out.to_str().unwrap(),
        ]);
        let err = text(&o.stderr);
        assert_eq!(o.status.code(), Some(1), "{name}: {err}");
        assert!(err.contains(says), "{name}: {err}");
        assert!(
            err.contains(&format!("--antialias {spec}")),
            "{name}: {err}"
        );
        assert!(!out.exists(), "{name}");
        insta::with_settings!({ snapshot_suffix => name, prepend_module_to_snapshot => false }, {
            insta::assert_snapshot!("antialias-override", err);
        });
    }
    // What the scene allows still runs: alpha to coverage with MSAA.
    let o = glaze(&[
        "render",
        "tests/scenes/forms/alpha-to-coverage.toml",
        "--backend",
        "vulkan",
        "--antialias",
        "msaa:4",
        "-o",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    std::fs::remove_dir_all(d).unwrap();
}

/// A budget raised past what glaze can hold (`--max-variants` at its
/// maximum, or a material's own `max_variants`) is refused before
/// anything is allocated: `variants` counts (it used to enumerate 2^40 x
/// 15 specs until the process ran out of memory), and what must list or
/// build them names the ceiling.
#[test]
fn a_raised_budget_is_refused_past_what_glaze_holds_before_allocating() {
    let d = temp("ceiling");
    let templates = root().join("templates");
    let by_flag = wide_material(&d.join("flag"), 40, None);
    let own = wide_material(&d.join("own"), 40, Some(i64::MAX as u64));
    let max = u64::MAX.to_string();
    for (m, extra) in [
        (&by_flag, vec!["--max-variants", max.as_str()]),
        (&own, vec![]),
    ] {
        let dirs = [
            "--materials",
            m.to_str().unwrap(),
            "--templates",
            templates.to_str().unwrap(),
        ];
        let run = |cmd: &[&str]| glaze(&[cmd, &dirs[..], &extra[..]].concat());
        // Counted: 2^40 x 15, printed, nothing made.
        let o = run(&["variants", "wide"]);
        assert!(o.status.success(), "{}", text(&o.stderr));
        let n = (1u128 << 40) * 15;
        assert!(
            text(&o.stdout).contains(&format!(
                "{n} variants (1099511627776 feature combinations x 15 light combinations)"
            )),
            "{}",
            text(&o.stdout)
        );
        let out = d.join("out");
        let wide = m.join("wide.toml");
        for cmd in [
            vec!["variants", "-v", "wide"],
            vec!["build", "--out", out.to_str().unwrap()],
            vec!["check", wide.to_str().unwrap()],
        ] {
            let o = run(&cmd);
            let err = text(&o.stderr);
            assert_eq!(o.status.code(), Some(1), "{cmd:?}: {err}");
            assert!(
                err.contains("= 16,492,674,416,640 variants, more than glaze holds at once (4,194,304) whatever the budget"),
                "{cmd:?}: {err}"
            );
            assert!(err.contains("nothing was compiled or allocated"), "{err}");
        }
        assert!(!out.join("manifest.json").exists());
    }
    std::fs::remove_dir_all(&d).unwrap();
}
