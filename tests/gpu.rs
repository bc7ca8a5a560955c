//! GPU tests on whatever adapter is present (lavapipe and llvmpipe here):
//! scenes rendered by the runtime and compared pixel by pixel with the
//! f64 reference, on both backends.

mod gpu_support;

use glaze_diag::ToDiagnostic;
use glaze_render::Renderer;
use glaze_runtime::{Backend, Gpu};
use glaze_scene::{SceneContext, parse_scene};
use gpu_support::*;

#[test]
fn gooch_plane_with_directional_and_point_light_matches_reference() {
    check_scene("gpu/gooch-plane.toml", 500);
}

#[test]
fn gooch_tilted_plane_under_five_lights_matches_reference() {
    check_scene("gpu/gooch-tilted-many-lights.toml", 500);
}

#[test]
fn gooch_classic_point_light_matches_reference() {
    check_scene("gpu/gooch-classic-point.toml", 500);
}

#[test]
fn gooch_classic_directional_light_matches_reference() {
    check_scene("gpu/gooch-classic-directional.toml", 500);
}

#[test]
fn several_objects_and_materials_match_reference() {
    check_scene("gpu/lambert-several-objects.toml", 1000);
}

#[test]
fn sphere_cube_and_rim_match_reference() {
    check_scene("gpu/gooch-rim-sphere.toml", 800);
}

#[test]
fn the_issue_example_scene_matches_reference() {
    check_scene("issue-example.toml", 500);
}

#[test]
fn a_warm_cache_hit_compiles_nothing() {
    let mut p = project();
    let s = scene(&mut p, "gpu/lambert-several-objects.toml");
    let gpu = Gpu::new(None).unwrap();
    let mut r = Renderer::new(gpu, p.clone());
    let (_, first) = r.render(&s).unwrap();
    // lambert and gooch, each at one directional + one point light.
    assert_eq!(first.compiled.len(), 2, "{:?}", first.compiled);
    let before = r.materials().cache().stats().clone();
    let (_, second) = r.render(&s).unwrap();
    assert!(second.compiled.is_empty());
    let after = r.materials().cache().stats();
    assert_eq!(after.compiled, before.compiled);
    assert_eq!(after.misses, before.misses);
    assert_eq!(
        after.hits - before.hits,
        3,
        "all three objects hit on the second frame"
    );
    assert_eq!(r.materials().cache().miss_log().variants.len(), 2);
}

#[test]
fn wgpu_validation_errors_come_back_as_results() {
    for backend in [Backend::Vulkan, Backend::Gl] {
        let gpu = Gpu::new(Some(backend)).unwrap();
        // MAP_READ may only be combined with COPY_DST: a validation error.
        let r = gpu.scoped(|| {
            gpu.device.create_buffer(&wgpu::BufferDescriptor {
                label: Some("invalid"),
                size: 16,
                usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::UNIFORM,
                mapped_at_creation: false,
            })
        });
        let err = r.err().unwrap_or_else(|| panic!("{backend}: no error"));
        assert!(!err.is_out_of_memory(), "{backend}: {err}");
        let err = err.to_string();
        assert!(
            err.contains("usage") || err.contains("Usage"),
            "{backend}: {err}"
        );
        // The scope is consumed: the next work is clean.
        assert!(gpu.scoped(|| ()).is_ok());
    }
}

#[test]
fn an_image_beyond_the_device_limit_is_an_error_not_a_panic() {
    let mut p = project();
    let mut s = scene(&mut p, "gpu/gooch-plane.toml");
    let gpu = Gpu::new(None).unwrap();
    s.output.width = gpu.limits.max_texture_dimension_2d + 1;
    let mut r = Renderer::new(gpu, p.clone());
    let Err(err) = r.render(&s) else {
        panic!("an image wider than the device allows rendered");
    };
    assert!(err.to_string().contains("at most"), "{err}");
}

#[test]
fn every_point_falloff_matches_reference() {
    check_scene("gpu/point-every-falloff.toml", 2500);
}

#[test]
fn spot_lights_with_both_angular_falloffs_match_reference() {
    check_scene("gpu/spot-both-falloffs.toml", 2500);
}

#[test]
fn hard_case_lights_on_the_surface_for_every_falloff() {
    // The centre pixel shades a point within ~1e-7 (f32 rounding of the
    // hit) of lights 0 and 1e-6 away: there n·l moves by percents with
    // that rounding, so only finiteness is checked (compare() asserts it
    // for every pixel); every other pixel is compared.
    check_hard_except("hard/point-at-surface.toml", &|x, y| (x, y) == (16, 16));
}

#[test]
fn hard_case_r_at_r_min_and_r_max() {
    check_hard("hard/r-bounds.toml");
}

#[test]
fn hard_case_degenerate_and_thin_cones() {
    check_hard("hard/spot-cones.toml");
}

#[test]
fn hard_case_huge_intensities_and_distances() {
    check_hard("hard/huge.toml");
}

/// A random scene: a tilted plane, one to three lights of random kinds,
/// falloffs and cones, kept where f32 rounding of positions cannot move
/// the result past the tolerance (lights ≥ 0.35 from the surface, cone
/// bands ≥ 2°).
fn random_scene(seed: &[f64], material: &str, kinds: &[u8]) -> String {
    let mut it = seed.iter().copied();
    let mut next = || it.next().unwrap_or(0.5);
    let mut s = format!(
        "[output]\nwidth = 32\nheight = 24\n\n[camera]\nposition = [0.0, 0.0, 3.0]\ntarget = [0.0, 0.0, 0.0]\nfov_y_degrees = 50.0\n\n\
         [[object]]\nmesh = \"plane\"\nmaterial = \"{material}\"\nrotate_degrees = [{:.3}, {:.3}, {:.3}]\n",
        50.0 * next() - 25.0,
        50.0 * next() - 25.0,
        360.0 * next()
    );
    let falloffs = [
        "none",
        "inverse_square",
        "inverse_square_epsilon",
        "inverse_square_clamped",
        "windowed",
        "smooth",
    ];
    for (i, k) in kinds.iter().enumerate() {
        let color = format!(
            "[{:.3}, {:.3}, {:.3}]",
            2.0 * next(),
            2.0 * next(),
            2.0 * next()
        );
        let pos = format!(
            "[{:.3}, {:.3}, {:.3}]",
            2.0 * next() - 1.0,
            2.0 * next() - 1.0,
            0.8 + 0.8 * next()
        );
        let falloff = falloffs[(next() * 5.999) as usize];
        let params = format!(
            "falloff = \"{falloff}\"\nr0 = {:.3}\nepsilon = {:.4}\nr_min = {:.3}\nr_max = {:.3}\n",
            0.3 + next(),
            0.001 + 0.1 * next(),
            0.05 + 0.2 * next(),
            1.0 + 2.0 * next()
        );
        s += &match k % 4 {
            3 => {
                let ev = if next() < 0.5 {
                    "representative"
                } else {
                    "integrated"
                };
                format!(
                    "\n[[light]]\ntype = \"capsule\"\nstart = {pos}\nend = [{:.3}, {:.3}, {:.3}]\nevaluation = \"{ev}\"\ncolor = {color}\n{params}",
                    2.0 * next() - 1.0,
                    2.0 * next() - 1.0,
                    0.8 + 0.8 * next()
                )
            }
            0 => format!(
                "\n[[light]]\ntype = \"directional\"\ndirection = [{:.3}, {:.3}, -1.0]\ncolor = {color}\n",
                next() - 0.5,
                next() - 0.5
            ),
            1 => format!(
                "\n[[light]]\ntype = \"point\"\nposition = {pos}\ncolor = {color}\n{params}"
            ),
            _ => {
                let umbra = 10.0 + 50.0 * next();
                let penumbra = (umbra - 2.0) * next();
                let which = if i % 2 == 0 {
                    "smoothstep"
                } else {
                    "frostbite"
                };
                format!(
                    "\n[[light]]\ntype = \"spot\"\nposition = {pos}\ndirection = [{:.3}, {:.3}, -1.0]\numbra_degrees = {umbra:.3}\npenumbra_degrees = {penumbra:.3}\nspot_falloff = \"{which}\"\ncolor = {color}\n{params}",
                    next() - 0.5,
                    next() - 0.5
                )
            }
        };
    }
    s
}

proptest::proptest! {
    #![proptest_config(proptest::prelude::ProptestConfig { cases: 6, failure_persistence: None, ..Default::default() })]

    #[test]
    fn random_lights_falloffs_and_cones_match_reference_and_stay_finite(
        seed in proptest::collection::vec(0.0f64..1.0, 64),
        kinds in proptest::collection::vec(0u8..4, 1..4),
        gooch in proptest::bool::ANY,
    ) {
        let material = if gooch { "gooch" } else { "lambert" };
        let text = random_scene(&seed, material, &kinds);
        let mut p = project();
        let file = p.sources.add("random.toml", text.clone());
        let cx = SceneContext { materials: &p.materials, library: &p.library };
        let s = parse_scene(file, p.sources.text(file), &cx).unwrap_or_else(|e| {
            let d: Vec<_> = e.iter().map(ToDiagnostic::to_diagnostic).collect();
            panic!("{}\n{text}", p.sources.render(&d))
        });
        // Random lights reach c_light ≈ 20 and Gooch's highlight slope of
        // 100 multiplies f32 rounding by it, so the absolute part of the
        // tolerance scales with the image: 1e-4 of its brightest channel.
        let reference = glaze_reference::render(&s, &p.materials).unwrap();
        let brightest = reference.pixels.iter().map(|c| c.max_element()).fold(0.0, f64::max);
        for backend in [Backend::Vulkan, Backend::Gl] {
            // Asserts every pixel finite and within tolerance.
            compare_with(&p, &s, backend, &|_, _| false, ABS + 1e-4 * brightest);
        }
    }
}

#[test]
fn capsule_representative_point_matches_reference() {
    check_scene("gpu/capsule-representative.toml", 1500);
}

#[test]
fn capsule_integrated_matches_reference() {
    check_scene("gpu/capsule-integrated.toml", 1500);
}

#[test]
fn a_zero_length_capsule_is_a_point_light() {
    let mut p = project();
    let s = scene(&mut p, "gpu/capsule-representative.toml");
    let capsule = &s.lights[1];
    let mut point = capsule.clone();
    let (slot, _) = p.library.config("point:windowed").unwrap();
    point.kind = p.library.light("point").unwrap().0;
    point.kind_name = "point".into();
    point.slot = slot;
    point
        .values
        .insert("position".into(), capsule.values["start"].clone());
    for q in [
        glam::DVec3::new(0.2, -0.3, 0.0),
        glam::DVec3::new(0.9, 0.6, 0.0),
    ] {
        for ev in [None, Some("integrated".to_string())] {
            let mut c = capsule.clone();
            c.evaluation = ev;
            let a: glam::DVec3 = glaze_reference::light_samples(&c, q)
                .unwrap()
                .iter()
                .map(|s| s.c_light * s.l.z)
                .sum();
            let b = glaze_reference::light_sample(&point, q).unwrap();
            assert!(
                (a - b.c_light * b.l.z).length() < 1e-12,
                "{a} vs {}",
                b.c_light * b.l.z
            );
        }
    }
}

/// The accuracy half of the capsule pair: on a grid of plane points of
/// the capsule scene, the f64 shade with the representative point and with
/// 16 samples, each against a 4096-sample integral. Prints the figures
/// for docs/performance.md.
#[test]
fn capsule_evaluation_error_against_a_fine_integral() {
    use glam::DVec3;
    use glaze_reference::shading;
    let mut p = project();
    let s = scene(&mut p, "gpu/capsule-representative.toml");
    let l = &s.lights[0];
    let f = shading::FalloffParams {
        r0: l.scalar("r0"),
        ..Default::default()
    };
    let (a, b, color) = (l.vec3("start"), l.vec3("end"), l.vec3("color"));
    let surface = DVec3::new(0.8, 0.3, 0.2);
    let (mut rep_sum, mut int_sum, mut rep_max, mut int_max, mut count) =
        (0.0, 0.0, 0.0f64, 0.0f64, 0);
    for iy in 0..32 {
        for ix in 0..32 {
            let q = DVec3::new(
                -1.4 + 2.8 * (ix as f64 + 0.5) / 32.0,
                -1.0 + 2.0 * (iy as f64 + 0.5) / 32.0,
                0.0,
            );
            let shade = |samples: &[shading::LightSample]| {
                shading::lambert(DVec3::Z, surface, samples).length()
            };
            let truth = shade(&shading::capsule_samples(
                a,
                b,
                color,
                "inverse_square",
                &f,
                q,
                4096,
            ));
            let rep = shade(&[shading::capsule_representative(
                a,
                b,
                color,
                "inverse_square",
                &f,
                q,
            )]);
            let int = shade(&shading::capsule_samples(
                a,
                b,
                color,
                "inverse_square",
                &f,
                q,
                glaze_reference::CAPSULE_SAMPLES,
            ));
            let (er, ei) = ((rep - truth).abs() / truth, (int - truth).abs() / truth);
            rep_sum += er;
            int_sum += ei;
            rep_max = rep_max.max(er);
            int_max = int_max.max(ei);
            count += 1;
        }
    }
    let (rep_mean, int_mean) = (rep_sum / count as f64, int_sum / count as f64);
    eprintln!(
        "capsule (Lambert, inverse square) relative error vs 4096 samples: representative mean {rep_mean:.4} max {rep_max:.4}; 16 samples mean {int_mean:.5} max {int_max:.5}"
    );
    assert!(
        int_mean < rep_mean / 10.0,
        "integration should be far closer to the integral"
    );
}

/// Every light configuration the library declares (kind × falloff ×
/// spot falloff × evaluation), one scene per kind with one light of each
/// of its configurations, on both backends. Generated from the library,
/// so a new falloff or kind is covered without a new test.
#[test]
fn every_light_configuration_matches_reference() {
    let mut p = project();
    let lib = p.library.clone();
    // A scene holds at most MAX_LIGHT_CONFIGS configurations: a kind with
    // more is covered by several scenes.
    let groups: Vec<(usize, Vec<&glaze_template::LightConfig>)> = lib
        .lights
        .iter()
        .enumerate()
        .flat_map(|(k, _)| {
            // Shadowed configurations apart: a scene has at most 8
            // shadowed lights.
            let plain: Vec<_> = lib
                .configs
                .iter()
                .filter(|c| c.kind == k && c.shadow.is_none())
                .collect();
            let shadowed: Vec<_> = lib
                .configs
                .iter()
                .filter(|c| c.kind == k && c.shadow.is_some())
                .collect();
            plain
                .chunks(glaze_compile::MAX_LIGHT_CONFIGS)
                .chain(shadowed.chunks(glaze_scene::MAX_SHADOWED_LIGHTS))
                .map(|c| (k, c.to_vec()))
                .collect::<Vec<_>>()
        })
        .collect();
    for (k, configs) in groups {
        let kind = &lib.lights[k];
        let mut text = String::from(
            "[output]\nwidth = 48\nheight = 32\n\n[camera]\nposition = [0.0, 0.0, 3.0]\ntarget = [0.0, 0.0, 0.0]\nfov_y_degrees = 50.0\n\n\
             [[object]]\nmesh = \"plane\"\nmaterial = \"lambert\"\nscale = [1.5, 1.0, 1.0]\n",
        );
        let n = configs.len() as f64;
        for (i, c) in configs.iter().enumerate() {
            let x = -1.2 + 2.4 * (i as f64 + 0.5) / n;
            let y = if i % 2 == 0 { 0.3 } else { -0.3 };
            let mut light = format!(
                "\n[[light]]\ntype = \"{}\"\ncolor = [{:.2}, 0.5, {:.2}]\n",
                kind.name,
                0.3 + 0.05 * i as f64,
                0.8 - 0.05 * i as f64
            );
            match kind.name.as_str() {
                "directional" => light += &format!("direction = [{x:.3}, {y:.3}, -1.0]\n"),
                "capsule" => {
                    light += &format!(
                        "start = [{:.3}, {y:.3}, 0.5]\nend = [{:.3}, {:.3}, 0.6]\n",
                        x - 0.2,
                        x + 0.2,
                        -y
                    )
                }
                "sphere" => light += &format!("position = [{x:.3}, {y:.3}, 0.6]\nradius = 0.15\n"),
                "disk" => {
                    light += &format!(
                        "position = [{x:.3}, {y:.3}, 0.6]\nnormal = [0.2, 0.1, -1.0]\nradius = 0.2\n"
                    )
                }
                "rect" => {
                    light += &format!(
                        "position = [{x:.3}, {y:.3}, 0.6]\nhalf_u = [0.2, 0.0, 0.0]\nhalf_v = [0.0, -0.15, 0.05]\n"
                    )
                }
                _ => light += &format!("position = [{x:.3}, {y:.3}, 0.6]\n"),
            }
            if let Some(f) = &c.falloff {
                light += &format!("falloff = \"{f}\"\nr0 = 0.5\n");
                // The falloff parameters the kind's struct has.
                let fields = &lib.item(&kind.struct_name).unwrap().fields;
                for (name, value) in [("epsilon", 0.02), ("r_min", 0.2), ("r_max", 1.5)] {
                    if fields.iter().any(|(n, _)| n == name) {
                        light += &format!("{name} = {value}\n");
                    }
                }
            }
            for (o, v) in &c.options {
                light += &format!("{o} = \"{v}\"\n");
            }
            if kind.name == "spot" {
                light +=
                    "direction = [0.1, 0.0, -1.0]\numbra_degrees = 40.0\npenumbra_degrees = 25.0\n";
            }
            if let Some(e) = &c.evaluation {
                light += &format!("evaluation = \"{e}\"\n");
            }
            if let Some(m) = &c.shadow {
                // A bias well above the plane's depth steps: nothing here
                // shadows the plane, so every pixel stays comparable.
                light += &format!("shadows = \"{m}\"\nshadow_map_size = 64\nshadow_bias = 0.1\n");
            }
            text += &light;
        }
        let file = p
            .sources
            .add(format!("every-{}.toml", kind.name), text.clone());
        let cx = SceneContext {
            materials: &p.materials,
            library: &p.library,
        };
        let s = parse_scene(file, p.sources.text(file), &cx).unwrap_or_else(|e| {
            let d: Vec<_> = e.iter().map(ToDiagnostic::to_diagnostic).collect();
            panic!("{}\n{text}", p.sources.render(&d))
        });
        let counts = s.light_counts();
        for c in &configs {
            let slot = lib.configs.iter().position(|x| x == *c).unwrap();
            assert!(counts.contains(&(slot, 1)), "{} has one light", c.id);
        }
        assert_eq!(counts.len(), configs.len());
        for backend in [Backend::Vulkan, Backend::Gl] {
            let r = compare(&p, &s, backend);
            eprintln!(
                "every {} configuration ({}) {backend}: worst used {:.0}% of the tolerance",
                kind.name,
                configs.len(),
                r.worst * 100.0
            );
        }
    }
}

#[test]
fn hard_case_huge_and_tiny_normals_from_the_vertex_stage() {
    check_hard("hard/normals.toml");
}

#[test]
fn hoisted_and_per_pixel_gooch_render_the_same_and_match_reference() {
    let mut p = project();
    let s = scene(&mut p, "gpu/gooch-tilted-many-lights.toml");
    for backend in [Backend::Vulkan, Backend::Gl] {
        let mut hoisted = Renderer::with_hoist(Gpu::new(Some(backend)).unwrap(), p.clone(), true);
        let mut per_pixel =
            Renderer::with_hoist(Gpu::new(Some(backend)).unwrap(), p.clone(), false);
        let (a, _) = hoisted.render(&s).unwrap();
        let (b, _) = per_pixel.render(&s).unwrap();
        assert_eq!(hoisted.materials().cache().stats().hoist_evaluations, 1);
        assert_eq!(per_pixel.materials().cache().stats().hoist_evaluations, 0);
        for (x, y) in a.pixels.iter().zip(&b.pixels) {
            for c in 0..3 {
                assert!(
                    (x[c] - y[c]).abs() <= 1e-6 * (1.0 + y[c].abs()),
                    "{backend}: {x:?} vs {y:?}"
                );
            }
        }
    }
    // And the hoisted path against the f64 reference.
    check_scene("gpu/gooch-tilted-many-lights.toml", 500);
}

#[test]
fn a_parameter_change_re_evaluates_hoisted_values_without_recompiling() {
    let mut p = project();
    let mut s = scene(&mut p, "gpu/gooch-plane.toml");
    let mut r = Renderer::new(Gpu::new(None).unwrap(), p.clone());
    let (first, _) = r.render(&s).unwrap();
    let (_, again) = r.render(&s).unwrap();
    assert!(again.compiled.is_empty());
    assert_eq!(
        r.materials().cache().stats().hoist_evaluations,
        1,
        "unchanged parameters reuse the hoisted values"
    );
    s.objects[0]
        .params
        .insert("surface".into(), vec![0.1, 0.7, 0.9]);
    let (changed, report) = r.render(&s).unwrap();
    assert!(report.compiled.is_empty(), "nothing is recompiled");
    assert_eq!(r.materials().cache().stats().compiled, 1);
    assert_eq!(r.materials().cache().stats().hoist_evaluations, 2);
    assert_ne!(
        first.pixels, changed.pixels,
        "the next frame shows the new surface colour"
    );
    let reference = glaze_reference::render(&s, &p.materials).unwrap();
    let centre = (24 * 64 + 32) as usize;
    let (got, want) = (changed.pixels[centre], reference.pixels[centre]);
    for c in 0..3 {
        assert!(
            Tolerance::F32.allows(got[c] as f64, want[c]),
            "{got:?} vs {want}"
        );
    }
}

#[test]
fn every_shading_stage_matches_its_reference() {
    // Per-pixel and vertex stages with renormalised normals: the standard
    // tolerance. Without renormalisation the rasteriser's f32 barycentrics
    // reach n undivided (2e-4 absolute), and flat normals come from f32
    // position differences across one pixel (dpdx, dpdy: about 1e-6
    // relative), which Gooch's highlight slope of 100 and c_light ≈ 3
    // multiply (1e-3 absolute).
    for (name, abs) in [
        ("gpu/stage-pixel-true.toml", ABS),
        ("gpu/stage-vertex-true.toml", ABS),
        ("gpu/stage-vertex-false.toml", ABS),
        ("gpu/stage-pixel-false.toml", 2e-4),
        ("gpu/stage-flat-true.toml", 1e-3),
    ] {
        check_scene_abs(name, 1000, abs);
    }
}

/// The accuracy half of the stage comparison: each stage rendered on the
/// GPU against the f64 per-pixel shade (interpolated, renormalised
/// normals) of the same sphere. Prints the figures for docs/performance.md.
#[test]
fn stage_errors_against_per_pixel_truth() {
    let mut p = project();
    let truth_scene = scene(&mut p, "gpu/stage-pixel-true.toml");
    let truth = glaze_reference::render(&truth_scene, &p.materials).unwrap();
    let mut errors = Vec::new();
    for name in ["pixel-true", "pixel-false", "vertex-true", "flat-true"] {
        let s = scene(&mut p, &format!("gpu/stage-{name}.toml"));
        let mut r = Renderer::new(Gpu::new(Some(Backend::Vulkan)).unwrap(), p.clone());
        let (img, _) = r.render(&s).unwrap();
        let (mut sum, mut max, mut n) = (0.0, 0.0f64, 0);
        for (i, px) in img.pixels.iter().enumerate() {
            if truth.object[i].is_none() || !truth.comparable[i] {
                continue;
            }
            let e = (0..3)
                .map(|c| (px[c] as f64 - truth.pixels[i][c]).abs())
                .fold(0.0, f64::max);
            sum += e;
            max = max.max(e);
            n += 1;
        }
        eprintln!(
            "stage {name}: mean abs error {:.2e}, max {:.2e} over {n} pixels",
            sum / n as f64,
            max
        );
        errors.push(sum / n as f64);
    }
    assert!(errors[0] < 1e-4, "per-pixel matches its own truth");
    assert!(
        errors[2] > errors[0] && errors[3] > errors[0],
        "vertex and flat lighting trade accuracy"
    );
}

#[test]
fn the_largest_image_a_scene_may_ask_for_is_a_named_limit_not_raw_wgpu_text() {
    // The regression: 16384² failed with wgpu's own error text.
    let mut p = project();
    let mut s = scene(&mut p, "gpu/gooch-plane.toml");
    s.output.width = glaze_scene::MAX_IMAGE_SIDE;
    s.output.height = glaze_scene::MAX_IMAGE_SIDE;
    for backend in [Backend::Vulkan, Backend::Gl] {
        let gpu = Gpu::new(Some(backend)).unwrap();
        let limits = gpu.limits.clone();
        let mut r = Renderer::new(gpu, p.clone());
        match r.render(&s) {
            Ok((img, _)) => assert_eq!(img.pixels.len(), 16384 * 16384, "{backend}"),
            Err(e) => {
                let text = e.to_string();
                assert!(
                    text.contains("max_buffer_size") || text.contains("at most"),
                    "{backend}: {text}"
                );
                eprintln!(
                    "{backend}: {text} (max_buffer_size {}, max_texture_dimension_2d {})",
                    limits.max_buffer_size, limits.max_texture_dimension_2d
                );
            }
        }
    }
}

#[test]
fn hoisted_values_are_bounded_and_evicted_least_recently_used() {
    // An animated parameter must not grow the renderer without end: past
    // the capacity the least recently used set goes, and coming back to
    // it evaluates again, with the right values.
    let mut p = project();
    let mut s = scene(&mut p, "gpu/gooch-plane.toml");
    let mut r = Renderer::with_options(
        Gpu::new(None).unwrap(),
        p.clone(),
        glaze_runtime::MaterialsOptions {
            hoisted_capacity: 4,
            ..Default::default()
        },
    );
    let colour = |i: usize| vec![0.1 + 0.05 * i as f64, 0.5, 0.3];
    for i in 0..10 {
        s.objects[0].params.insert("surface".into(), colour(i));
        r.render(&s).unwrap();
        assert!(r.resources().hoisted_sets <= 4);
    }
    assert_eq!(r.resources().hoisted_sets, 4);
    assert_eq!(r.materials().cache().stats().hoist_evaluations, 10);
    // The last four are kept: no evaluation.
    s.objects[0].params.insert("surface".into(), colour(9));
    r.render(&s).unwrap();
    assert_eq!(r.materials().cache().stats().hoist_evaluations, 10);
    // The first was evicted: evaluated again, and right.
    s.objects[0].params.insert("surface".into(), colour(0));
    let (img, _) = r.render(&s).unwrap();
    assert_eq!(r.materials().cache().stats().hoist_evaluations, 11);
    let reference = glaze_reference::render(&s, &p.materials).unwrap();
    let centre = (24 * 64 + 32) as usize;
    let (got, want) = (img.pixels[centre], reference.pixels[centre]);
    for c in 0..3 {
        assert!(
            Tolerance::F32.allows(got[c] as f64, want[c]),
            "{got:?} vs {want}"
        );
    }
}

#[test]
fn meshes_are_uploaded_once_per_renderer() {
    // The regression: every frame built and uploaded every object's mesh
    // again.
    let mut p = project();
    let s = scene(&mut p, "gpu/gooch-plane.toml");
    let mut r = Renderer::new(Gpu::new(None).unwrap(), p.clone());
    let (first, _) = r.render(&s).unwrap();
    for _ in 0..3 {
        let (img, _) = r.render(&s).unwrap();
        assert_eq!(img.pixels, first.pixels);
    }
    let kinds: std::collections::HashSet<_> = s.objects.iter().map(|o| o.mesh).collect();
    assert_eq!(r.resources().meshes, kinds.len());
}

#[test]
fn a_frame_of_the_same_shape_reuses_the_last_frames_buffers() {
    // Buffers, bind groups and meshes are made once per scene shape;
    // a moved object, a recoloured light or a new camera only rewrites
    // their bytes — and the image is the reference's for the new scene.
    let mut p = project();
    let s = scene(&mut p, "gpu/gooch-plane.toml");
    for backend in [Backend::Vulkan, Backend::Gl] {
        let mut r = Renderer::new(Gpu::new(Some(backend)).unwrap(), p.clone());
        r.render(&s).unwrap();
        r.render(&s).unwrap();
        assert_eq!(
            (r.resources().draws_built, r.resources().draws_reused),
            (1, 1)
        );
        let mut moved = s.clone();
        moved.objects[0].transform = glam::DMat4::from_rotation_y(0.4) * moved.objects[0].transform;
        moved.lights[0]
            .values
            .insert("color".into(), vec![0.3, 0.9, 0.5]);
        moved.camera.position += glam::DVec3::new(0.2, 0.1, 0.0);
        let (img, _) = r.render(&moved).unwrap();
        assert_eq!(r.resources().draws_built, 1, "{backend}: nothing made");
        let want = glaze_reference::render(&moved, &p.materials).unwrap();
        let c = compare_images(
            &img,
            &want,
            &format!("moved {backend}"),
            &|_, _| false,
            Tolerance::F32,
        );
        assert!(c.compared > 1000, "{backend}: {}", c.compared);
        // Another light: another shape, made anew.
        let mut more = moved.clone();
        more.lights.push(more.lights[0].clone());
        let _ = r.render(&more);
        assert_eq!(r.resources().draws_built, 2, "{backend}");
    }
}

/// Identical objects in a row (same variant, mesh and parameters) are one
/// instanced draw; an object that differs splits the run; the picture is
/// still the reference's, on both backends.
#[test]
fn identical_objects_are_one_instanced_draw() {
    let mut text = String::from(
        "[output]\nwidth = 64\nheight = 64\n\n[camera]\nposition = [0.0, 0.0, 6.0]\ntarget = [0.0, 0.0, 0.0]\nfov_y_degrees = 50.0\n",
    );
    for i in 0..64 {
        let (x, y) = ((i % 8) as f64 * 0.5 - 1.75, (i / 8) as f64 * 0.5 - 1.75);
        // Object 40 has its own parameters: the run breaks around it.
        let params = if i == 40 {
            "\n[object.params]\nsurface = [0.9, 0.2, 0.1]\n"
        } else {
            ""
        };
        text += &format!(
            "\n[[object]]\nmesh = \"plane\"\nmaterial = \"gooch\"\ntranslate = [{x}, {y}, 0.0]\nscale = [0.2, 0.2, 1.0]\n{params}"
        );
    }
    text += "\n[[light]]\ntype = \"directional\"\ndirection = [0.2, -0.3, -1.0]\ncolor = [1.0, 1.0, 1.0]\n";
    let mut p = project();
    let s = scene_text(&mut p, "64 planes", text);
    for backend in [Backend::Vulkan, Backend::Gl] {
        let mut r = Renderer::new(Gpu::new(Some(backend)).unwrap(), p.clone());
        let (_, report) = r.render(&s).unwrap();
        assert_eq!(report.draw_calls, 3, "{backend}: objects 0–39, 40, 41–63");
        let c = compare(&p, &s, backend);
        assert!(c.compared > 1000, "{backend}: compared {}", c.compared);
    }
}
