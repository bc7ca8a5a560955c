//! An engine with its own device and an 8-bit sRGB + `Depth24Plus` target
//! draws the shipped materials through the embedding API, and the
//! picture matches glaze's f64 reference encoded the same way.

mod gpu_support;

use glaze_compile::Project;
use glaze_diag::ToDiagnostic;
use glaze_runtime::{EmbedError, Materials, RuntimeError};
use glaze_scene::Scene;
use glaze_viewer::engine::{Device, target};
use glaze_viewer::scene::draw_offscreen;
use gpu_support::{project, scene};

fn draw(
    project: &Project,
    scene: &Scene,
    device: &Device,
    dark: Option<usize>,
) -> Result<Vec<[u8; 4]>, Box<dyn std::error::Error>> {
    let mut materials = Materials::new(device.gpu()?, project);
    draw_offscreen(&mut materials, device, scene, dark)
}

fn backends() -> Vec<(&'static str, Device)> {
    let mut out = Vec::new();
    for (name, b) in [
        ("vulkan", wgpu::Backends::VULKAN),
        ("gl", wgpu::Backends::GL),
    ] {
        let d = Device::open(b).unwrap_or_else(|| panic!("no {name} adapter"));
        out.push((name, d));
    }
    out
}

/// Every comparable pixel within one 8-bit code of the reference's sRGB
/// code (the GPU's f32 shading and its own sRGB conversion round where
/// the f64 reference does not); every light changes the picture.
fn check(name: &str) {
    let mut p = project();
    let s = scene(&mut p, &format!("gpu/{name}"));
    let reference = glaze_reference::render(&s, &p.materials).unwrap();
    let lit = reference.object.iter().filter(|o| o.is_some()).count();
    for (backend, device) in backends() {
        let codes = draw(&p, &s, &device, None).unwrap_or_else(|e| panic!("{name} {backend}: {e}"));
        let mut compared = 0;
        let mut exact = 0;
        for (i, got) in codes.iter().enumerate() {
            if !reference.comparable[i] {
                continue;
            }
            let want = reference.pixels[i]
                .to_array()
                .map(glaze_reference::encoding::srgb_code);
            for ch in 0..3 {
                let d = (i32::from(got[ch]) - i32::from(want[ch])).abs();
                assert!(
                    d <= 1,
                    "{name} {backend}: pixel {i} channel {ch}: engine code {} vs reference {} ",
                    got[ch],
                    want[ch]
                );
            }
            exact += usize::from(got[..3] == want[..]);
            compared += 1;
        }
        assert!(
            compared > lit / 2 && lit > 100,
            "{name} {backend}: compared {compared} of {lit} lit pixels"
        );
        for l in 0..s.lights.len() {
            let dark = draw(&p, &s, &device, Some(l)).unwrap();
            let changed = codes
                .iter()
                .zip(&dark)
                .filter(|(a, b)| a[..3].iter().zip(&b[..3]).any(|(x, y)| x.abs_diff(*y) > 2))
                .count();
            assert!(
                changed >= 20,
                "{name} {backend}: light {l} changes only {changed} pixels"
            );
        }
        eprintln!(
            "{name} {backend} ({:?}): {compared} pixels within one code, {exact} exact",
            device.color_format()
        );
    }
}

#[test]
fn gooch_rim_sphere_matches_the_reference() {
    check("gooch-rim-sphere.toml");
}

#[test]
fn several_materials_and_parameters_match_the_reference() {
    check("lambert-several-objects.toml");
}

#[test]
fn spot_falloffs_match_the_reference() {
    check("spot-both-falloffs.toml");
}

#[test]
fn vertex_stage_matches_the_reference() {
    check("stage-vertex-true.toml");
}

/// The same variant for two targets: two pipelines, one module, one
/// compile; the same target description twice: one handle.
#[test]
fn two_targets_share_the_variant() {
    let p = project();
    let d = Device::open(wgpu::Backends::VULKAN).unwrap();
    let mut m = Materials::new(d.gpu().unwrap(), &p);
    let gooch = m.material("gooch").unwrap();
    let v = m.variant_handle(gooch, &[], &[("directional", 1)]).unwrap();
    let a = m.target(target(wgpu::TextureFormat::Bgra8UnormSrgb));
    let b = m.target(target(wgpu::TextureFormat::Rgba16Float));
    assert_eq!(a, m.target(target(wgpu::TextureFormat::Bgra8UnormSrgb)));
    assert_ne!(a, b);
    let pa = m.pipeline(v, a).unwrap().clone();
    let pb = m.pipeline(v, b).unwrap().clone();
    assert_ne!(pa, pb);
    assert_eq!(m.pipeline(v, a).unwrap(), &pa, "looked up, not made again");
    assert_eq!(m.cache().stats().compiled, 1);
    assert_eq!(m.cache().len(), 1);
    assert_eq!(m.pipelines_made(), 2);
    // Resolving the same variant again gives the same handle.
    let again = m.variant_handle(gooch, &[], &[("directional", 1)]).unwrap();
    assert_eq!(again, v);
    // Another instance's handle is refused, never taken for its own.
    let mut other = Materials::new(d.gpu().unwrap(), &p);
    let lambert = other.material("lambert").unwrap();
    let w = other
        .variant_handle(lambert, &[], &[("directional", 1)])
        .unwrap();
    let t = other.target(target(wgpu::TextureFormat::Bgra8UnormSrgb));
    assert!(matches!(
        m.pipeline(w, a),
        Err(RuntimeError::Embed(EmbedError::ForeignHandle))
    ));
    assert!(m.cached_pipeline(v, t).is_none());
    assert!(other.pipeline(w, t).is_ok());
}

/// A name the material does not have is a typed error naming the nearest
/// one, and its diagnostic points at the material's file.
#[test]
fn misspelled_names_are_located_errors() {
    let p = project();
    let d = Device::open(wgpu::Backends::VULKAN).unwrap();
    let mut m = Materials::new(d.gpu().unwrap(), &p);
    let err = m.material("goch").unwrap_err();
    assert!(err.to_string().contains("did you mean `gooch`"), "{err}");
    let rim = m.material("gooch-rim").unwrap();
    let embed = |e: RuntimeError| match e {
        RuntimeError::Embed(e) => e,
        other => panic!("not an embedding error: {other}"),
    };
    let e = embed(m.variant_handle(rim, &[("rimm", "true")], &[]).unwrap_err());
    assert!(matches!(e, EmbedError::UnknownFeature { .. }), "{e}");
    assert!(e.to_string().contains("did you mean `rim`"), "{e}");
    let shown = p.sources.render(&[e.to_diagnostic()]);
    assert!(shown.contains("gooch-rim.toml"), "{shown}");
    let e = embed(m.variant_handle(rim, &[("rim", "yes")], &[]).unwrap_err());
    assert!(
        e.to_string().contains("`true`") && e.to_string().contains("`false`"),
        "{e}"
    );
    let shown = p.sources.render(&[e.to_diagnostic()]);
    assert!(
        shown.contains("gooch-rim.toml:"),
        "located at the feature: {shown}"
    );
    let e = embed(m.variant_handle(rim, &[], &[("pointt", 1)]).unwrap_err());
    assert!(e.to_string().contains("did you mean `point`"), "{e}");
    let v = m
        .variant_handle(rim, &[("rim", "true")], &[("point", 1)])
        .unwrap();
    let mut params = m.params(v).unwrap();
    assert!(matches!(
        params.set("rim_colr", &[1.0, 0.0, 0.0]),
        Err(EmbedError::UnknownParam { .. })
    ));
    assert!(matches!(
        params.set("rim_color", &[1.0]),
        Err(EmbedError::ParamValue { .. })
    ));
    assert!(matches!(
        params.set("rim_color", &[f32::NAN, 0.0, 0.0]),
        Err(EmbedError::ParamValue { .. })
    ));
    let e = params.set("rim_power", &[100.0]).unwrap_err();
    assert!(e.to_string().contains("outside its range 0.5..=16"), "{e}");
    assert!(params.set("rim_power", &[4.0]).is_ok());
    let mut blocks = m.lights(v).unwrap();
    assert_eq!(blocks.len(), 1);
    assert!(matches!(
        blocks[0].set(0, "positon", &[0.0; 3]),
        Err(EmbedError::UnknownLightField { .. })
    ));
    assert!(matches!(
        blocks[0].set(1, "position", &[0.0; 3]),
        Err(EmbedError::LightValue { .. })
    ));
    assert!(blocks[0].set(0, "position", &[1.0, 2.0, 3.0]).is_ok());
}

/// What the runtime does besides drawing works through the embedding API
/// the same: a prewarm from an offline build leaves nothing to compile,
/// and a miss is logged for `glaze build --variants`.
#[test]
fn prewarm_and_miss_log_work_through_handles() {
    let p = project();
    let dir = std::env::temp_dir().join(format!("glaze-engine-prewarm-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let out = glaze_compile::build(
        &p,
        &glaze_compile::BuildOptions {
            only: Some(vec!["gooch-rim".into()]),
            ..glaze_compile::BuildOptions::new(
                glaze_compile::LightSpec::parse("directional=1,point=0..2", &p.library).unwrap(),
            )
        },
    )
    .unwrap_or_else(|d| panic!("{}", p.sources.render(&d)));
    out.write(&dir).unwrap();
    let d = Device::open(wgpu::Backends::VULKAN).unwrap();
    let mut m = Materials::new(d.gpu().unwrap(), &p);
    let loaded = m.prewarm(&dir).unwrap();
    assert_eq!(loaded, 6, "2 feature values x 3 point counts");
    let rim = m.material("gooch-rim").unwrap();
    let t = m.target(target(wgpu::TextureFormat::Bgra8UnormSrgb));
    for on in ["true", "false"] {
        let v = m
            .variant_handle(rim, &[("rim", on)], &[("directional", 1), ("point", 2)])
            .unwrap();
        m.pipeline(v, t).unwrap();
    }
    assert_eq!(m.cache().stats().compiled, 0, "all prewarmed");
    assert!(m.cache().miss_log().variants.is_empty());
    let lambert = m.material("lambert").unwrap();
    m.variant_handle(lambert, &[], &[("directional", 1)])
        .unwrap();
    assert_eq!(m.cache().stats().compiled, 1);
    let log = m.cache().miss_log();
    assert_eq!(log.variants.len(), 1);
    assert_eq!(log.variants[0].material, "lambert");
    let _ = std::fs::remove_dir_all(&dir);
}

/// What an engine gets wrong is said in the engine's words, at what the
/// project wrote: a material-wide mistake points at the material's
/// declaration (never the comment on line 1), a configuration given twice
/// is named (not its key slot), counts agree in number, a NaN is called
/// what it is. Each rendered diagnostic is snapshotted.
#[test]
fn embedding_mistakes_are_named_and_located_as_written() {
    let p = project();
    let d = Device::open(wgpu::Backends::VULKAN).unwrap();
    let mut m = Materials::new(d.gpu().unwrap(), &p);
    let embed = |e: RuntimeError| match e {
        RuntimeError::Embed(e) => e,
        other => panic!("not an embedding error: {other}"),
    };
    let rim = m.material("gooch-rim").unwrap();
    let classic = m.material("gooch-classic").unwrap();
    let gooch = m.material("gooch").unwrap();
    let cases: Vec<(&str, EmbedError)> = vec![
        (
            "unknown-feature",
            embed(m.variant_handle(rim, &[("rimm", "true")], &[]).unwrap_err()),
        ),
        (
            "shadowed",
            embed(
                m.variant_handle(gooch, &[], &[("directional:hard", 1)])
                    .unwrap_err(),
            ),
        ),
        (
            "light-given-twice",
            embed(
                m.variant_handle(gooch, &[], &[("point", 1), ("point", 2)])
                    .unwrap_err(),
            ),
        ),
        (
            "exactly-one-light",
            embed(
                m.variant_handle(classic, &[], &[("directional", 2)])
                    .unwrap_err(),
            ),
        ),
    ];
    // Paths as the repository names them, wherever it is checked out.
    let root = format!("{}/../../", env!("CARGO_MANIFEST_DIR"));
    for (name, e) in &cases {
        let shown = p.sources.render(&[e.to_diagnostic()]).replace(&root, "");
        // A located diagnostic points past the file's leading comment.
        if shown.contains("┌─") {
            assert!(!shown.contains(".toml:1:"), "{name}: {shown}");
        }
        insta::with_settings!({ snapshot_suffix => *name, prepend_module_to_snapshot => false }, {
            insta::assert_snapshot!("embed", shown);
        });
    }
    let twice = cases[2].1.to_string();
    assert!(
        twice.contains("`point`") && !twice.contains("slot"),
        "{twice}"
    );
    let one = cases[3].1.to_string();
    assert!(one.contains("takes exactly 1 light in total"), "{one}");
    // A parameter that is NaN, past a bound.
    let v = m
        .variant_handle(rim, &[("rim", "true")], &[("point", 1)])
        .unwrap();
    let mut params = m.params(v).unwrap();
    let e = params
        .set("rim_power", &[f32::NAN])
        .unwrap_err()
        .to_string();
    assert!(e.contains("NaN is not a finite number"), "{e}");
    assert!(!e.contains("..="), "{e}");
    let e = params
        .set("rim_power", &[f32::INFINITY])
        .unwrap_err()
        .to_string();
    assert!(e.contains("inf is not a finite number"), "{e}");
}
