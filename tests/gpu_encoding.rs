//! Display encoding on the GPU: every encoding of the library through the
//! final pass, on both backends, against the f64 encoding of the same
//! linear image and of the reference; the encoded workflow against its
//! own reference; sRGB-written inputs.

mod gpu_support;

use glaze_reference::encoding;
use glaze_render::Renderer;
use glaze_runtime::{Backend, Gpu};
use glaze_scene::Scene;
use gpu_support::*;

/// A gooch plane under a point and a directional light: a smooth range of
/// values, highlights past 1 and shadowed sides near 0.
fn gradient(p: &mut glaze_compile::Project, encoding: &str, extra: &str) -> Scene {
    let text = format!(
        "[output]\nwidth = 64\nheight = 48\nencoding = \"{encoding}\"\n{extra}\n\n[camera]\nposition = [0.0, 0.0, 2.4]\ntarget = [0.0, 0.0, 0.0]\nfov_y_degrees = 50.0\n\n\
         [[object]]\nmesh = \"plane\"\nmaterial = \"gooch\"\nscale = [1.6, 1.2, 1.0]\n\n\
         [[light]]\ntype = \"point\"\nposition = [0.4, 0.3, 0.6]\ncolor = [1.2, 1.0, 0.8]\n\n\
         [[light]]\ntype = \"directional\"\ndirection = [-0.3, -0.2, -1.0]\ncolor = [0.3, 0.3, 0.35]\n"
    );
    scene_text(p, &format!("encoding-{encoding}.toml"), text)
}

#[test]
fn every_encoding_matches_the_f64_encoding_within_one_code() {
    let mut p = project();
    let encodings: Vec<String> = p.library.encodings.keys().cloned().collect();
    assert!(encodings.len() >= 5);
    for name in &encodings {
        let extra = if name == "gamma" { "gamma = 2.2" } else { "" };
        let s = gradient(&mut p, name, extra);
        let params = s.output.encoding_params.clone();
        let reference = glaze_reference::render(&s, &p.materials).unwrap();
        let want_ref = encoding::display(&reference, name, &params).unwrap();
        for backend in [Backend::Vulkan, Backend::Gl] {
            let mut r = Renderer::new(Gpu::new(Some(backend)).unwrap(), p.clone());
            let (linear, _) = r.render(&s).unwrap();
            let (shown, report) = r.render_display(&s).unwrap();
            assert!(
                report
                    .passes
                    .iter()
                    .any(|x| x.contains(&format!("encode: {name}")))
            );
            let (mut same, mut off_by_one, mut compared) = (0usize, 0usize, 0usize);
            let mut distinct = std::collections::BTreeSet::new();
            for (i, (code, lin)) in shown.codes.iter().zip(&linear.pixels).enumerate() {
                for c in 0..3 {
                    // The same image encoded in f64.
                    let want =
                        encoding::code(encoding::encode(name, &params, lin[c] as f64).unwrap());
                    let d = (code[c] as i32 - want as i32).abs();
                    assert!(
                        d <= 1,
                        "{name} {backend}: pixel {i} channel {c}: GPU code {} vs f64 {want} of {}",
                        code[c],
                        lin[c]
                    );
                    if d == 0 {
                        same += 1
                    } else {
                        off_by_one += 1
                    }
                    distinct.insert(code[c]);
                    // And the reference image, where it is comparable.
                    if reference.comparable[i] {
                        let d = (code[c] as i32 - want_ref[i][c] as i32).abs();
                        assert!(
                            d <= 1,
                            "{name} {backend}: pixel {i} channel {c}: GPU code {} vs reference {}",
                            code[c],
                            want_ref[i][c]
                        );
                        compared += 1;
                    }
                }
            }
            assert!(
                distinct.len() > 40,
                "{name}: only {} distinct codes: not a gradient",
                distinct.len()
            );
            assert!(
                compared > 3 * 2000,
                "{name} {backend}: compared {compared} channels"
            );
            eprintln!(
                "encoding {name} {backend}: {same} channels on the f64 code, {off_by_one} one code off ({:.3}%), {} distinct codes",
                100.0 * off_by_one as f64 / (same + off_by_one) as f64,
                distinct.len()
            );
            // The exact curve in f32 misses only where rounding sits on a
            // code boundary; a pure function of the input everywhere else.
            if name == "linear" || name == "sqrt" {
                assert!(
                    off_by_one * 1000 <= same,
                    "{name} {backend}: {off_by_one} off"
                );
            }
        }
    }
}

#[test]
fn the_encoded_workflow_sums_encoded_light_terms_and_shows_it() {
    // Two equal lights, each adding 0.25 of the surface head-on: encoded
    // once (correct), 0.5 shows as sRGB code 188; encoded per light and
    // summed, 2 × 0.537 saturates at 255.
    let mut p = project();
    let text = |workflow: &str| {
        format!(
            "[output]\nwidth = 16\nheight = 16\nworkflow = \"{workflow}\"\n\n[camera]\nposition = [0.0, 0.0, 3.0]\ntarget = [0.0, 0.0, 0.0]\nfov_y_degrees = 20.0\n\n\
             [[object]]\nmesh = \"plane\"\nmaterial = \"lambert\"\n[object.params]\nsurface = [1.0, 1.0, 1.0]\n\n\
             [[light]]\ntype = \"directional\"\ndirection = [0.0, 0.0, -1.0]\ncolor = [0.25, 0.25, 0.25]\n\n\
             [[light]]\ntype = \"directional\"\ndirection = [0.0, 0.0, -1.0]\ncolor = [0.25, 0.25, 0.25]\n"
        )
    };
    let right = scene_text(&mut p, "right.toml", text("linear"));
    let wrong = scene_text(&mut p, "wrong.toml", text("encoded"));
    let ref_wrong = glaze_reference::render(&wrong, &p.materials).unwrap();
    let want_wrong = encoding::display(&ref_wrong, "linear", &[]).unwrap();
    for backend in [Backend::Vulkan, Backend::Gl] {
        let mut r = Renderer::new(Gpu::new(Some(backend)).unwrap(), p.clone());
        let (a, _) = r.render_display(&right).unwrap();
        let (b, report) = r.render_display(&wrong).unwrap();
        assert!(report.variants.iter().all(|v| v.contains("lambert")));
        assert_eq!(a.get(8, 8), [188; 3], "{backend}: linear workflow");
        assert_eq!(b.get(8, 8), [255; 3], "{backend}: encoded workflow");
        for (i, (got, want)) in b.codes.iter().zip(&want_wrong).enumerate() {
            for c in 0..3 {
                assert!(
                    (got[c] as i32 - want[c] as i32).abs() <= 1,
                    "{backend}: pixel {i}: {got:?} vs {want:?}"
                );
            }
        }
        // Two variants: the encoded workflow is its own key.
        assert_eq!(r.materials().cache().len(), 2);
    }
}

#[test]
fn colours_written_in_srgb_are_decoded_exactly() {
    let mut p = project();
    let s = scene_text(
        &mut p,
        "srgb.toml",
        "[output]\nwidth = 8\nheight = 8\nbackground = { srgb = \"#808080\" }\n\n[camera]\nposition = [0.0, 0.0, 3.0]\ntarget = [0.0, 0.0, 0.0]\nfov_y_degrees = 50.0\n\n\
         [[object]]\nmesh = \"plane\"\nmaterial = \"lambert\"\n[object.params]\nsurface = { srgb = [204, 102, 51] }\n"
            .into(),
    );
    let want = glaze_reference::shading::srgb_decode(128.0 / 255.0);
    assert!((s.output.background.x - want).abs() < 1e-15);
    let surface = &s.objects[0].params["surface"];
    assert!((surface[0] - glaze_reference::shading::srgb_decode(0.8)).abs() < 1e-15);
    // Shown through the exact encoding, the background is code 128 again.
    let mut r = Renderer::new(Gpu::new(None).unwrap(), p.clone());
    let (img, _) = r.render_display(&s).unwrap();
    assert_eq!(img.get(0, 0), [128; 3]);
}

#[test]
fn the_cost_of_ignoring_gamma_is_measured_on_the_documented_scene() {
    // docs/encoding.md: the same two lights summed in linear values or as
    // encoded values; each workflow matches its own reference within a
    // code, and they differ by far more than that.
    let mut p = project();
    let linear = scene(&mut p, "encoding/workflow-linear.toml");
    let encoded = scene(&mut p, "encoding/workflow-encoded.toml");
    let truth = glaze_reference::render(&linear, &p.materials).unwrap();
    let want = encoding::display(&truth, "srgb", &[]).unwrap();
    let wrong_ref = glaze_reference::render(&encoded, &p.materials).unwrap();
    let wrong_want = encoding::display(&wrong_ref, "linear", &[]).unwrap();
    for backend in [Backend::Vulkan, Backend::Gl] {
        let mut r = Renderer::new(Gpu::new(Some(backend)).unwrap(), p.clone());
        let (a, _) = r.render_display(&linear).unwrap();
        let (b, _) = r.render_display(&encoded).unwrap();
        let (mut sum, mut max, mut n) = (0.0, 0i32, 0usize);
        for i in 0..a.codes.len() {
            if truth.object[i].is_none() || !truth.comparable[i] {
                continue;
            }
            for c in 0..3 {
                assert!(
                    (a.codes[i][c] as i32 - want[i][c] as i32).abs() <= 1,
                    "{backend}: linear {i}"
                );
                assert!(
                    (b.codes[i][c] as i32 - wrong_want[i][c] as i32).abs() <= 1,
                    "{backend}: encoded {i}"
                );
                let d = (b.codes[i][c] as i32 - a.codes[i][c] as i32).abs();
                sum += d as f64;
                max = max.max(d);
                n += 1;
            }
        }
        assert!(n > 10_000, "{backend}: {n} channels");
        let mean = sum / n as f64;
        eprintln!(
            "encoded vs linear workflow {backend}: mean {mean:.2} codes, max {max} codes over {n} channels"
        );
        assert!(
            mean > 5.0 && max > 30,
            "{backend}: the workflows barely differ ({mean}, {max})"
        );
    }
}

#[test]
fn the_exact_curve_misses_a_code_only_next_to_a_code_boundary() {
    // 2^16 evenly spaced inputs and the four f32 neighbours of every
    // boundary between exact sRGB codes, through the GPU's encode pass:
    // every input more than a few ulps from a boundary gets the exact
    // code; the misses are counted and located.
    let p = project();
    let inputs = encoding::exhaustive_inputs(65_536);
    for backend in [Backend::Vulkan, Backend::Gl] {
        let mut r = Renderer::new(Gpu::new(Some(backend)).unwrap(), p.clone());
        let codes = r.encode_values("srgb", &[], &inputs).unwrap();
        let mut misses = 0usize;
        let mut worst_ulps = 0u32;
        for (x, code) in inputs.iter().zip(&codes) {
            let exact = encoding::srgb_code(*x as f64);
            if *code == exact {
                continue;
            }
            misses += 1;
            assert_eq!((*code as i32 - exact as i32).abs(), 1, "{backend}: {x}");
            // How far, in f32 steps, from the boundary between the codes.
            let k = exact.min(*code);
            let b = encoding::srgb_boundary(k) as f32;
            let ulps = (x.to_bits() as i64 - b.to_bits() as i64).unsigned_abs() as u32;
            worst_ulps = worst_ulps.max(ulps);
        }
        eprintln!(
            "exact sRGB on {backend}: {misses} of {} inputs one code off, all within {worst_ulps} f32 steps of a code boundary",
            inputs.len()
        );
        assert!(
            worst_ulps <= 64,
            "{backend}: a miss {worst_ulps} ulps from a boundary"
        );
    }
}
