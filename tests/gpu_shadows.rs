//! Shadow maps on the GPU against their own f64 definition
//! (glaze-reference's `shadow`: each map traced texel by texel, the same
//! lookups), on Vulkan and GL; the shadows shown to darken pixels; only
//! shadowed lights getting maps and code; and the hard cases.
//!
//! A shadow test is a comparison of two depths, so where a receiver's
//! depth and the map's meet within f32 rounding — or a texel's centre
//! lies on a triangle's edge in the light's view, where rasteriser and
//! ray may disagree — GPU and reference can pick different sides. Those
//! pixels are counted, bounded and reported; every other pixel matches
//! to the usual tolerance.

mod gpu_support;

use glaze_render::Renderer;
use glaze_runtime::{Backend, Gpu};
use glaze_scene::Scene;
use gpu_support::*;

/// Pixels compared, pixels off by more than the tolerance, pixels the
/// shadows darken (against the scene without shadows).
fn shadow_comparison(
    p: &glaze_compile::Project,
    s: &Scene,
    backend: Backend,
) -> (usize, usize, f64) {
    let gpu = Gpu::new(Some(backend)).unwrap();
    let mut r = Renderer::new(gpu, p.clone());
    let (img, _) = r.render(s).unwrap_or_else(|e| panic!("{backend}: {e}"));
    let reference = glaze_reference::render(s, &p.materials).unwrap();
    let (mut compared, mut off, mut worst) = (0, 0, 0.0f64);
    for (i, px) in img.pixels.iter().enumerate() {
        assert!(
            px.iter().all(|v| v.is_finite()),
            "{backend}: non-finite pixel {i}"
        );
        if !reference.comparable[i] || reference.object[i].is_none() {
            continue;
        }
        compared += 1;
        let want = reference.pixels[i].to_array();
        let err = (0..3)
            .map(|c| (px[c] as f64 - want[c]).abs() / (ABS + REL * want[c].abs()))
            .fold(0.0, f64::max);
        if err > 1.0 {
            off += 1;
            worst = worst.max(err);
        }
    }
    (compared, off, worst)
}

/// Pixels whose reference shade drops by more than 1e-3 with shadows.
fn darkened(p: &glaze_compile::Project, s: &Scene) -> usize {
    let with = glaze_reference::render(s, &p.materials).unwrap();
    let mut without = s.clone();
    for l in &mut without.lights {
        l.shadow = None;
    }
    let plain = glaze_reference::render(&without, &p.materials).unwrap();
    with.pixels
        .iter()
        .zip(&plain.pixels)
        .filter(|(a, b)| (**b - **a).max_element() > 1e-3)
        .count()
}

fn check_shadow_scene(name: &str, max_off_fraction: f64) {
    let mut p = project();
    let s = scene(&mut p, name);
    let dark = darkened(&p, &s);
    assert!(dark > 100, "{name}: the shadows darken only {dark} pixels");
    for backend in [Backend::Vulkan, Backend::Gl] {
        let (compared, off, worst) = shadow_comparison(&p, &s, backend);
        eprintln!(
            "{name} {backend}: {compared} pixels compared, {dark} in shadow, {off} on the other side of a depth test (worst {worst:.1}× the tolerance)"
        );
        assert!(compared > 3000, "{name} {backend}: compared {compared}");
        assert!(
            (off as f64) <= max_off_fraction * dark as f64,
            "{name} {backend}: {off} pixels differ (> {:.0}% of the {dark} shadowed)",
            max_off_fraction * 100.0
        );
    }
}

#[test]
fn hard_shadows_match_their_definition() {
    check_shadow_scene("shadows/spot-hard.toml", 0.05);
}

#[test]
fn pcf_shadows_match_their_definition() {
    check_shadow_scene("shadows/spot-pcf.toml", 0.05);
}

/// A point light's cube of six maps: shadows on the floor and the wall
/// fall in different faces, each lookup in the face its direction from
/// the light selects.
#[test]
fn point_light_cube_shadows_match_their_definition() {
    check_shadow_scene("shadows/point-hard.toml", 0.05);
}

#[test]
fn sphere_light_cube_shadows_match_their_definition() {
    check_shadow_scene("shadows/sphere-pcf.toml", 0.05);
}

#[test]
fn pcss_shadows_match_their_definition() {
    check_shadow_scene("shadows/spot-pcss.toml", 0.05);
}

fn render(
    p: &glaze_compile::Project,
    s: &Scene,
    backend: Backend,
) -> (Vec<[f32; 3]>, glaze_render::FrameReport) {
    let gpu = Gpu::new(Some(backend)).unwrap();
    let mut r = Renderer::new(gpu, p.clone());
    let (img, report) = r.render(s).unwrap_or_else(|e| panic!("{backend}: {e}"));
    (img.pixels, report)
}

#[test]
fn only_shadowed_lights_get_maps_passes_and_code() {
    let mut p = project();
    let s = scene(&mut p, "shadows/spot-hard.toml");
    let mut one = s.clone();
    one.lights[1].shadow = None;
    let mut none = s.clone();
    for l in &mut none.lights {
        l.shadow = None;
    }
    // Keep each light's configuration slot in step with its shadow.
    let relabel = |p: &glaze_compile::Project, s: &mut Scene| {
        for l in &mut s.lights {
            let opts: Vec<(&str, &str)> = l
                .options
                .iter()
                .map(|(a, b)| (a.as_str(), b.as_str()))
                .collect();
            l.slot = p
                .library
                .config_shadowed(
                    l.kind,
                    l.falloff.as_deref(),
                    &opts,
                    l.evaluation.as_deref(),
                    l.shadow.as_ref().map(|x| x.method.as_str()),
                )
                .unwrap();
        }
    };
    relabel(&p, &mut one);
    relabel(&p, &mut none);
    for backend in [Backend::Vulkan, Backend::Gl] {
        let shadow_passes = |r: &glaze_render::FrameReport| {
            r.passes.iter().filter(|x| x.starts_with("shadow:")).count()
        };
        let has_maps =
            |r: &glaze_render::FrameReport| r.targets.iter().any(|t| t.name == "shadow maps");
        let (_, both) = render(&p, &s, backend);
        assert_eq!(shadow_passes(&both), 2, "{:?}", both.passes);
        let (_, single) = render(&p, &one, backend);
        assert_eq!(shadow_passes(&single), 1, "{:?}", single.passes);
        assert!(has_maps(&single));
        let (_, plain) = render(&p, &none, backend);
        assert_eq!(shadow_passes(&plain), 0, "{:?}", plain.passes);
        assert!(!has_maps(&plain), "{:?}", plain.targets);
    }
    // The unshadowed variant has no shadow code.
    let out = glaze_compile::build(
        &p,
        &glaze_compile::BuildOptions {
            only: Some(vec!["lambert".into()]),
            // The exact variants: the ubershader (dynamic spots) has both.
            ubershader: false,
            ..glaze_compile::BuildOptions::new(
                glaze_compile::LightSpec::parse("spot=1,spot:hard=0..1", &p.library).unwrap(),
            )
        },
    )
    .unwrap();
    let (with, without): (Vec<_>, Vec<_>) = out
        .manifest
        .variants
        .iter()
        .partition(|v| v.light_configs.contains_key("spot:hard"));
    assert_eq!((with.len(), without.len()), (1, 1));
    let text = |v: &glaze_compile::VariantRecord| out.shaders[&v.hash].clone();
    assert!(text(with[0]).contains("glaze_shadow_nearest("));
    assert!(with[0].shadows);
    assert!(!text(without[0]).contains("glaze_shadow"));
    assert!(!without[0].shadows);
}

/// PCSS with a light of size 0 has no penumbra: it is the hard shadow,
/// bit for bit.
#[test]
fn pcss_of_a_zero_size_light_is_the_hard_shadow_bit_for_bit() {
    let mut p = project();
    let hard = scene(&mut p, "shadows/spot-hard.toml");
    let text = std::fs::read_to_string(root().join("tests/scenes/shadows/spot-pcss.toml"))
        .unwrap()
        .replace("light_size = 0.3", "light_size = 0.0")
        .replace("shadow_bias = 0.03", "shadow_bias = 0.01");
    let mut pcss = scene_text(&mut p, "pcss-zero.toml", text);
    pcss.lights[1].shadow.as_mut().unwrap().light_size = 0.0;
    for backend in [Backend::Vulkan, Backend::Gl] {
        let (a, _) = render(&p, &hard, backend);
        let (b, _) = render(&p, &pcss, backend);
        assert_eq!(a, b, "{backend}");
    }
}

/// A 1×1 map, a grazing light, a map past the device's largest texture.
#[test]
fn hard_cases_of_shadow_maps() {
    let mut p = project();
    let base = std::fs::read_to_string(root().join("tests/scenes/shadows/spot-pcf.toml")).unwrap();
    // The largest map a device allows is checked before anything is made.
    let tiny = scene_text(
        &mut p,
        "tiny-map.toml",
        base.replace("shadow_map_size = 256", "shadow_map_size = 1"),
    );
    let grazing = scene_text(
        &mut p,
        "grazing.toml",
        base.replace(
            "direction = [0.5, 0.3, -1.0]",
            "direction = [1.0, 0.2, -0.02]",
        ),
    );
    finite_and_as_defined(&p, &[&tiny, &grazing]);
    for backend in [Backend::Vulkan, Backend::Gl] {
        let gpu = Gpu::new(Some(backend)).unwrap();
        let max = gpu.limits.max_texture_dimension_2d;
        // Past what a scene file may ask for, where the device allows
        // that much: set on the parsed scene, so the device's check runs.
        let mut big = scene_text(&mut p, "big-map.toml", base.clone());
        big.lights[0].shadow.as_mut().unwrap().map_size = max + 1;
        let mut r = Renderer::new(gpu, p.clone());
        let e = r.render(&big).unwrap_err();
        let d = e.diagnostic().expect("located");
        let shown = p.sources.render(&[d]);
        assert!(
            shown.contains("larger than the device's largest texture"),
            "{shown}"
        );
        assert!(shown.contains("big-map.toml:"), "{shown}");
    }
}

/// A cube of 1×1 maps, and a point light on its receiver (the floor
/// through the light's centre): finite, and what the reference says.
#[test]
fn hard_cases_of_cube_shadows() {
    let mut p = project();
    let base =
        std::fs::read_to_string(root().join("tests/scenes/shadows/point-hard.toml")).unwrap();
    let tiny = scene_text(
        &mut p,
        "tiny-cube.toml",
        base.replace("shadow_map_size = 256", "shadow_map_size = 1"),
    );
    let on_floor = scene_text(
        &mut p,
        "on-floor.toml",
        base.replace("position = [0.0, 0.1, 0.75]", "position = [0.0, 0.1, 0.0]"),
    );
    finite_and_as_defined(&p, &[&tiny, &on_floor]);
}

/// Each scene's reference is finite, and on both backends at most 2% of
/// its pixels lie on the other side of a depth test from it.
fn finite_and_as_defined(p: &glaze_compile::Project, scenes: &[&Scene]) {
    for s in scenes {
        let reference = glaze_reference::render(s, &p.materials).unwrap();
        assert!(reference.pixels.iter().all(|c| c.is_finite()));
        for backend in [Backend::Vulkan, Backend::Gl] {
            let (compared, off, _) = shadow_comparison(p, s, backend);
            assert!(compared > 3000);
            assert!(
                off * 50 <= compared,
                "{backend}: {off} of {compared} differ"
            );
        }
    }
}

/// Against shadow rays: the hard shadows of the test scene (a spot and a
/// directional light, 256² maps, bias 0.01) stay within a bound — mean
/// error under 5e-3 (measured 2.75e-3 on both backends, 2026-12-15) and
/// under 2% of pixels off by more than 0.05 (measured 1.1%): the error
/// lives on the shadows' edges, a texel wide, and in acne the bias
/// leaves (docs/shadows.md prices both).
#[test]
fn hard_shadows_are_within_the_published_bound_of_the_traced_truth() {
    within_the_bound_of_the_traced_truth("shadows/spot-hard.toml");
}

/// The same bound for a point light's cube of maps (measured 2026-12-15:
/// see docs/shadows.md).
#[test]
fn cube_shadows_are_within_the_published_bound_of_the_traced_truth() {
    within_the_bound_of_the_traced_truth("shadows/point-hard.toml");
}

fn within_the_bound_of_the_traced_truth(name: &str) {
    let mut p = project();
    let s = scene(&mut p, name);
    let truth = glaze_reference::render_shadow_truth(&s, &p.materials, 1).unwrap();
    for backend in [Backend::Vulkan, Backend::Gl] {
        let (img, _) = render(&p, &s, backend);
        let (mut sum, mut n, mut edge) = (0.0, 0usize, 0usize);
        for (i, px) in img.iter().enumerate() {
            if !truth.comparable[i] || truth.object[i].is_none() {
                continue;
            }
            let e = (0..3)
                .map(|c| (px[c] as f64 - truth.pixels[i][c]).abs())
                .fold(0.0, f64::max);
            sum += e;
            n += 1;
            edge += usize::from(e > 0.05);
        }
        let mean = sum / n as f64;
        eprintln!(
            "{name} {backend}: {n} pixels, mean error {mean:.2e} against the traced truth, {edge} off by more than 0.05"
        );
        assert!(n > 3000);
        assert!(mean < 5e-3, "{backend}: mean error {mean}");
        assert!(edge * 50 < n, "{backend}: {edge} pixels off");
    }
}

#[test]
fn disk_light_shadows_match_their_definition() {
    check_shadow_scene("shadows/disk-hard.toml", 0.05);
    check_shadow_scene("shadows/disk-pcss.toml", 0.05);
}

/// The truth of a shadowed area light is its definition with a shadow
/// ray to every element: PCSS of the disk is nearer to it in the
/// penumbra than the hard shadow (measured in docs/shadows.md).
#[test]
fn pcss_of_a_disk_is_nearer_its_traced_truth_than_the_hard_shadow() {
    let mut p = project();
    let hard = scene(&mut p, "shadows/disk-hard.toml");
    let pcss = scene(&mut p, "shadows/disk-pcss.toml");
    let truth = glaze_reference::render_shadow_truth(&hard, &p.materials, 4).unwrap();
    let mean = |img: &[[f32; 3]]| {
        let (mut sum, mut n) = (0.0, 0usize);
        for (i, px) in img.iter().enumerate() {
            if truth.comparable[i] && truth.object[i].is_some() {
                sum += (0..3)
                    .map(|c| (px[c] as f64 - truth.pixels[i][c]).abs())
                    .fold(0.0, f64::max);
                n += 1;
            }
        }
        sum / n as f64
    };
    let (a, _) = render(&p, &hard, Backend::Vulkan);
    let (b, _) = render(&p, &pcss, Backend::Vulkan);
    let (ea, eb) = (mean(&a), mean(&b));
    eprintln!("disk against its traced truth: hard {ea:.2e}, pcss {eb:.2e}");
    assert!(eb < ea, "pcss {eb} is not nearer the truth than hard {ea}");
}

/// The price of PCSS's blocker search on curved casters, as
/// docs/shadows.md gives it: against the traced truth, pixels of the
/// ball and the cube (the casters) more than 0.05 too dark under PCSS
/// and under the hard shadow. The search averages depths over up to
/// `shadow_kernel` texels, where a caster's own curved surface nearer
/// the light counts as a blocker of itself.
#[test]
fn pcss_darkening_of_its_own_casters_is_priced() {
    let mut p = project();
    let hard = scene(&mut p, "shadows/disk-hard.toml");
    let pcss = scene(&mut p, "shadows/disk-pcss.toml");
    let truth = glaze_reference::render_shadow_truth(&hard, &p.materials, 4).unwrap();
    let too_dark = |img: &[[f32; 3]]| {
        let (mut n, mut dark) = (0usize, 0usize);
        for (i, px) in img.iter().enumerate() {
            if truth.comparable[i] && matches!(truth.object[i], Some(1 | 2)) {
                n += 1;
                let d = (0..3)
                    .map(|c| truth.pixels[i][c] - px[c] as f64)
                    .fold(f64::MIN, f64::max);
                dark += usize::from(d > 0.05);
            }
        }
        (n, dark)
    };
    let (a, _) = render(&p, &hard, Backend::Vulkan);
    let (b, _) = render(&p, &pcss, Backend::Vulkan);
    let ((n, hard_dark), (_, pcss_dark)) = (too_dark(&a), too_dark(&b));
    eprintln!("casters: {n} pixels; more than 0.05 too dark: hard {hard_dark}, pcss {pcss_dark}");
    assert!(n > 200, "{n} caster pixels");
    // Measured: 24 (hard) and 77 (PCSS) of 286. The hard shadow's are the
    // point-sized light's own error against the disk's truth.
    assert!(hard_dark <= n / 8, "hard {hard_dark} of {n}");
    // The documented artefact, bounded so that it cannot grow unseen.
    assert!(pcss_dark <= n / 2, "pcss {pcss_dark} of {n}");
}

/// Regression (#31, minor): shadow maps larger than the device's storage
/// limits came back as wgpu's raw "Buffer size … is greater than the
/// maximum buffer size" text. They are a located error at the light whose
/// map sets the side, naming the limit, with the largest side that fits —
/// and that side renders.
#[test]
fn shadow_maps_past_the_storage_limit_name_it_and_the_size_that_fits() {
    let mut p = project();
    let mut s = scene(&mut p, "shadows/point-hard.toml");
    let light = s.lights.iter().position(|l| l.shadow.is_some()).unwrap();
    s.lights[light].shadow.as_mut().unwrap().map_size = 16384;
    let gpu = Gpu::new(Some(Backend::Vulkan)).unwrap();
    let limit = gpu.limits.max_storage_buffer_binding_size;
    let mut r = Renderer::new(gpu, p.clone());
    let e = r.render(&s).map(|_| ()).unwrap_err();
    let text = e.to_string();
    assert!(
        text.contains("max_storage_buffer_binding_size") || text.contains("max_buffer_size"),
        "{text}"
    );
    let d = e.diagnostic().expect("a located error");
    let shown = p.sources.render(std::slice::from_ref(&d));
    assert!(shown.contains("shadows/point-hard.toml:"), "{shown}");
    let fits: u32 = d
        .notes
        .iter()
        .find_map(|n| n.strip_prefix("set `shadow_map_size` to at most "))
        .and_then(|n| n.split(' ').next())
        .and_then(|n| n.parse().ok())
        .unwrap_or_else(|| panic!("no size in {:?}", d.notes));
    // Six faces in 7 layers (see `allocated_layers`), rows padded to 256
    // bytes: the side that fits is the largest within the limit.
    let bytes = |side: u64| side.next_multiple_of(64) * side * 7 * 4;
    assert!(bytes(fits as u64) <= limit, "{fits}");
    assert!(bytes(fits as u64 + 1) > limit, "{fits} is not the largest");
    s.lights[light].shadow.as_mut().unwrap().map_size = fits;
    let (img, _) = r.render(&s).unwrap_or_else(|e| panic!("{fits}: {e}"));
    assert!(img.pixels.iter().flatten().all(|v| v.is_finite()));
}
