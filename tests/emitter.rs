//! The emitter's corpus, in naga's `tests/in` → `tests/out` habit: each
//! `tests/in/variants/NAME.toml` names one variant of the shipped project
//! (a material, its features, lights by configuration, workflow, fragment
//! output form, hoisting) chosen to take one path of the emitter — no
//! lights, exact uniform arrays, dynamic loops, falloffs and options,
//! each shading stage, the encoded workflow, a feature's `else`, every
//! shadow filter (cube maps among them), sampled and closed-form area
//! lights, every fragment output form — and its generated WGSL (and hoist
//! shader) must equal `tests/out/variants/NAME.wgsl` (`.hoist.wgsl`)
//! byte for byte. Every full-screen pass and the shadow-map pass, for both
//! texel sources, likewise in `tests/out/passes/`. A case that does not
//! take its path fails (its expectation says what the output must hold).
//!
//! After an intended change: `GLAZE_BLESS=1 cargo test -p glaze-compile
//! --test emitter` rewrites `tests/out`, and the diff is reviewed.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use glaze_compile::{Count, LoadOptions, MissRecord, Project, compile_variant};
use glaze_pass::{AaPass, CompositePass, Source, WeightedComposite};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../..")
        .canonicalize()
        .unwrap()
}

fn project() -> Project {
    let r = root();
    Project::load(&LoadOptions::new(r.join("materials"), r.join("templates")))
        .unwrap_or_else(|e| panic!("{}", e.render()))
}

/// A case: the miss record's fields (the request as a runtime logs it)
/// and whether the variant hoists.
#[derive(serde::Deserialize)]
#[serde(deny_unknown_fields)]
struct Case {
    material: String,
    #[serde(default = "linear")]
    workflow: String,
    #[serde(default = "opaque")]
    output: String,
    #[serde(default)]
    features: BTreeMap<String, serde_json::Value>,
    #[serde(default)]
    lights: BTreeMap<String, toml::Value>,
    #[serde(default = "yes")]
    hoist: bool,
}

fn linear() -> String {
    "linear".into()
}

fn opaque() -> String {
    "opaque".into()
}

fn yes() -> bool {
    true
}

/// Compares `text` with `out`, or writes it there when blessing; returns
/// a mismatch's description.
fn expect(out: &Path, text: &str) -> Option<String> {
    if std::env::var_os("GLAZE_BLESS").is_some() {
        std::fs::create_dir_all(out.parent().unwrap()).unwrap();
        std::fs::write(out, text).unwrap();
        return None;
    }
    match std::fs::read_to_string(out) {
        Ok(want) if want == text => None,
        Ok(want) => {
            let line = want
                .lines()
                .zip(text.lines())
                .position(|(a, b)| a != b)
                .map_or(want.lines().count().min(text.lines().count()), |l| l);
            Some(format!(
                "{} differs from line {} (GLAZE_BLESS=1 to accept)",
                out.display(),
                line + 1
            ))
        }
        Err(_) => Some(format!(
            "{} is missing (GLAZE_BLESS=1 writes it)",
            out.display()
        )),
    }
}

/// What each case's output must hold: the path it is there to take.
fn takes_its_path(name: &str, wgsl: &str, hoist: Option<&str>) -> bool {
    match name {
        "no-lights" => !wgsl.contains("for (") && wgsl.contains("let node_lights = vec3<f32>(0.0"),
        "exact-uniform-arrays" => wgsl.contains("LIGHT_COUNT_POINT") && hoist.is_some(),
        "no-hoist" => hoist.is_none() && !wgsl.contains("hoisted"),
        "dynamic-loop" => wgsl.contains("var<storage, read> lights_point"),
        "falloff-options" => wgsl.contains("falloff_windowed") && wgsl.contains("falloff_smooth"),
        "stage-vertex" => wgsl.contains("fn glaze_shade("),
        "stage-flat" => wgsl.contains("glaze_face_normal(in.world_pos"),
        "encoded-workflow" => wgsl.contains("encode_gamma(") && wgsl.contains("frame.encode.x"),
        "feature-off-else" => !wgsl.contains("node_rim "),
        "shadow-hard-cube" => {
            wgsl.contains("glaze_shadow_nearest") && wgsl.contains("glaze_cube_face")
        }
        "shadow-pcf-dynamic" => {
            wgsl.contains("glaze_shadow_box") && wgsl.contains("var<storage, read> lights_spot")
        }
        "shadow-pcss" => {
            wgsl.contains("glaze_shadow_pcss") && wgsl.contains("LIGHT_COUNT_DIRECTIONAL")
        }
        "area-sampled" => wgsl.contains("glaze_towards"),
        "area-polygon" => wgsl.contains("rect_polygon"),
        "capsule-integrated" => wgsl.contains("capsule"),
        "ubershader" => {
            wgsl.contains("glaze_features: array<vec4<u32>, 2>")
                && wgsl.contains("if (material.glaze_features[1].y == 2u)")
                && wgsl.contains("var<storage, read> lights_point")
        }
        _ => false,
    }
}

#[test]
fn every_emitter_path_generates_its_expected_wgsl() {
    let project = project();
    let dir = root().join("tests/in/variants");
    let mut cases: Vec<PathBuf> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .collect();
    cases.sort();
    assert!(cases.len() >= 24, "{} cases", cases.len());
    let mut failures = Vec::new();
    for path in &cases {
        let name = path.file_stem().unwrap().to_string_lossy().into_owned();
        let case: Case = toml::from_str(&std::fs::read_to_string(path).unwrap())
            .unwrap_or_else(|e| panic!("{name}: {e}"));
        let record = MissRecord {
            material: case.material.clone(),
            workflow: case.workflow.clone(),
            output: case.output.clone(),
            features: case.features.clone(),
            lights: case
                .lights
                .iter()
                .map(|(k, v)| {
                    let c = match v {
                        toml::Value::Integer(n) => Count::Exact(*n as u32),
                        toml::Value::String(s) if s == "dynamic" => Count::Dynamic,
                        other => panic!("{name}: light count {other:?}"),
                    };
                    (k.clone(), c)
                })
                .collect(),
        };
        let spec = record
            .spec(&project)
            .unwrap_or_else(|e| panic!("{name}: {e}"));
        let compiled = compile_variant(&project, &spec, case.hoist)
            .unwrap_or_else(|d| panic!("{name}: {}", project.sources.render(&d)));
        let out = root().join("tests/out/variants");
        failures.extend(expect(&out.join(format!("{name}.wgsl")), &compiled.wgsl));
        let hoist_out = out.join(format!("{name}.hoist.wgsl"));
        match &compiled.hoist_wgsl {
            Some(h) => failures.extend(expect(&hoist_out, h)),
            None => assert!(
                !hoist_out.exists(),
                "{name}: no hoist shader, yet {hoist_out:?}"
            ),
        }
        // A fragment output form reaches the variant: its WGSL differs
        // from the opaque one's.
        let form_reached = spec.output == glaze_compile::FragmentOutput::Opaque || {
            let opaque = spec
                .clone()
                .with_output(glaze_compile::FragmentOutput::Opaque);
            compile_variant(&project, &opaque, case.hoist).unwrap().wgsl != compiled.wgsl
        };
        let path_taken = if name.starts_with("output-") {
            form_reached
        } else {
            takes_its_path(&name, &compiled.wgsl, compiled.hoist_wgsl.as_deref())
        };
        if !path_taken {
            failures.push(format!(
                "{name}: the variant does not take the path it is there for"
            ));
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

#[test]
fn every_pass_generates_its_expected_wgsl() {
    let project = project();
    let out = root().join("tests/out/passes");
    let mut failures = Vec::new();
    let sources = [(Source::Float, "float"), (Source::Bits, "bits")];
    for (source, s) in sources {
        for pass in [
            AaPass::Resolve,
            AaPass::Accumulate,
            AaPass::MsaaResolve,
            AaPass::Morphological,
            AaPass::Widen,
        ] {
            let code = glaze_pass::aa_pass(pass, source);
            glaze_pass::validate(&code).unwrap();
            failures.extend(expect(
                &out.join(format!("{}-{s}.wgsl", pass.name())),
                &code.wgsl,
            ));
        }
        for (pass, file) in [
            (CompositePass::Layer, "composite-layer"),
            (CompositePass::Copy, "composite-copy"),
            (
                CompositePass::Weighted(WeightedComposite::McGuireBavoil),
                "composite-weighted-mcguire-bavoil",
            ),
            (
                CompositePass::Weighted(WeightedComposite::Meshkin),
                "composite-weighted-meshkin",
            ),
            (
                CompositePass::Weighted(WeightedComposite::Average),
                "composite-weighted-average",
            ),
            (CompositePass::List, "composite-list"),
        ] {
            let code = glaze_pass::composite_pass(pass, source);
            glaze_pass::validate(&code).unwrap();
            failures.extend(expect(&out.join(format!("{file}-{s}.wgsl")), &code.wgsl));
        }
        for encoding in project.library.encodings.keys() {
            let code = glaze_pass::encode_pass(&project.library, encoding, source).unwrap();
            glaze_pass::validate(&code).unwrap();
            failures.extend(expect(
                &out.join(format!("encode-{encoding}-{s}.wgsl")),
                &code.wgsl,
            ));
        }
    }
    failures.extend(expect(
        &out.join("shadow-map.wgsl"),
        glaze_pass::SHADOW_PASS,
    ));
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}
