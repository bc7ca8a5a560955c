//! `standard` (glTF's metallic-roughness BRDF) on the GPU against its f64
//! formula (glaze-reference's `standard`), on Vulkan and GL, for every
//! value of every feature axis; each light shown to contribute; and the
//! hard cases of docs/pbr.md finite on both backends.

mod gpu_support;

use glaze_compile::Project;
use glaze_runtime::Backend;
use glaze_scene::Scene;
use gpu_support::*;

/// Every combination of `standard`'s BRDF axes, as (axis, value) pairs
/// (its texture axes have their own test, `textured_standard_matches_its_formula`).
fn combinations(p: &Project) -> Vec<Vec<(String, String)>> {
    let m = p.materials.get("standard").expect("the shipped material");
    let mut out: Vec<Vec<(String, String)>> = vec![Vec::new()];
    let brdf = ["fresnel", "visibility", "diffuse", "multiscatter"];
    for f in m
        .features
        .iter()
        .filter(|f| brdf.contains(&f.name.as_str()))
    {
        out = out
            .into_iter()
            .flat_map(|c| {
                f.values.iter().map(move |v| {
                    let mut c = c.clone();
                    c.push((f.name.clone(), v.clone()));
                    c
                })
            })
            .collect();
    }
    out
}

/// `s` with every `standard` object at these feature values.
fn with_features(p: &Project, s: &Scene, values: &[(String, String)]) -> Scene {
    let values: Vec<(&str, &str)> = values
        .iter()
        .map(|(a, v)| (a.as_str(), v.as_str()))
        .collect();
    let mut s = s.clone();
    s.set_features(p.materials.get("standard").unwrap(), &values)
        .unwrap();
    s
}

/// The four spheres (dielectric and metal, rough and glossy) match the
/// f64 formula in every one of the 32 combinations of the BRDF axes, on both
/// backends; the axes change the picture (no axis value is ignored).
#[test]
fn standard_matches_its_formula_for_every_feature_combination() {
    let mut p = project();
    let base = scene(&mut p, "gpu/standard-spheres.toml");
    let mut pictures = Vec::new();
    for values in combinations(&p) {
        let s = with_features(&p, &base, &values);
        let reference = glaze_reference::render(&s, &p.materials).unwrap();
        let lit = reference.object.iter().filter(|o| o.is_some()).count();
        assert!(lit > 2500, "{values:?}: {lit} pixels show a sphere");
        for backend in [Backend::Vulkan, Backend::Gl] {
            let c = compare(&p, &s, backend);
            assert!(
                c.compared > lit * 9 / 10,
                "{values:?} {backend}: compared {}",
                c.compared
            );
            eprintln!(
                "{values:?} {backend}: {} pixels, worst used {:.0}% of the tolerance",
                c.compared,
                c.worst * 100.0
            );
        }
        pictures.push((values, reference.pixels));
    }
    // Each axis value changes the reference picture somewhere.
    for (i, (a, pa)) in pictures.iter().enumerate() {
        for (b, pb) in &pictures[i + 1..] {
            let differ = pa
                .iter()
                .zip(pb)
                .filter(|(x, y)| (**x - **y).abs().max_element() > 1e-3)
                .count();
            assert!(differ > 50, "{a:?} and {b:?} differ in {differ} pixels");
        }
    }
}

/// Each light of the scene lights the spheres: darkening either changes
/// the GPU's picture by more than the tolerance at many pixels.
#[test]
fn each_light_contributes_to_standard() {
    let mut p = project();
    let s = scene(&mut p, "gpu/standard-spheres.toml");
    let gpu = || glaze_runtime::Gpu::new(Some(Backend::Vulkan)).unwrap();
    let render = |s: &Scene| {
        glaze_render::Renderer::new(gpu(), p.clone())
            .render(s)
            .unwrap()
            .0
            .pixels
    };
    let all = render(&s);
    for i in 0..s.lights.len() {
        let mut dark = s.clone();
        dark.lights[i].values.insert("color".into(), vec![0.0; 3]);
        let without = render(&dark);
        let changed = all
            .iter()
            .zip(&without)
            .filter(|(a, b)| (0..3).any(|c| (a[c] - b[c]).abs() > 1e-3))
            .count();
        assert!(changed > 1000, "light {i} changes {changed} pixels");
    }
}

/// The hard cases of docs/pbr.md, each on a sphere whose normals also
/// turn away from the eye at its silhouette (n·v ≤ 0 after
/// interpolation): roughness 0 (taken as 0.03), roughness 1, F0 = 0 (a
/// black dielectric's specular is still 0.04) and F0 = 1 (a white metal),
/// a black metal, a light at grazing incidence and lights of intensity
/// 1e20. Every pixel is finite on both backends and, away from the
/// glossiest highlight (where f32 rounding of the normal moves a 3.9e5
/// peak), within tolerance of the reference.
#[test]
fn hard_cases_of_standard_are_finite_and_as_defined() {
    let mut p = project();
    let base = scene(&mut p, "gpu/standard-spheres.toml");
    let cases: [(&str, [f64; 3], f64, f64); 6] = [
        ("roughness 0", [0.9, 0.9, 0.9], 1.0, 0.0),
        ("roughness 1", [0.5, 0.5, 0.5], 0.0, 1.0),
        ("black dielectric", [0.0, 0.0, 0.0], 0.0, 0.4),
        ("white metal", [1.0, 1.0, 1.0], 1.0, 0.4),
        ("black metal", [0.0, 0.0, 0.0], 1.0, 0.4),
        ("glossy dielectric", [0.5, 0.5, 0.5], 0.0, 0.0),
    ];
    for (what, color, metallic, roughness) in cases {
        for intensity in [1.0, 1e20] {
            let all = combinations(&p);
            for values in [all[0].clone(), all[all.len() - 1].clone()] {
                let mut s = with_features(&p, &base, &values);
                for o in &mut s.objects {
                    o.params.insert("base_color".into(), color.to_vec());
                    o.params.insert("metallic".into(), vec![metallic]);
                    o.params.insert("roughness".into(), vec![roughness]);
                }
                // The directional light at grazing incidence on the
                // spheres' rims: perpendicular to the view.
                s.lights[0]
                    .values
                    .insert("direction".into(), vec![-1.0, 0.0, 0.0]);
                for l in &mut s.lights {
                    for c in l.values.get_mut("color").unwrap() {
                        *c *= intensity;
                    }
                }
                let reference = glaze_reference::render(&s, &p.materials).unwrap();
                assert!(
                    reference.pixels.iter().all(|c| c.is_finite()),
                    "{what} ×{intensity}: reference not finite"
                );
                let tol = Tolerance::F32;
                for backend in [Backend::Vulkan, Backend::Gl] {
                    let gpu = glaze_runtime::Gpu::new(Some(backend)).unwrap();
                    let (img, _) = glaze_render::Renderer::new(gpu, p.clone())
                        .render(&s)
                        .unwrap_or_else(|e| panic!("{what} {backend}: {e}"));
                    let mut off = 0;
                    let mut compared = 0;
                    for (i, px) in img.pixels.iter().enumerate() {
                        assert!(
                            px.iter().all(|v| v.is_finite()),
                            "{what} ×{intensity} {values:?} {backend}: pixel {i} is {px:?}"
                        );
                        if !reference.comparable[i] {
                            continue;
                        }
                        compared += 1;
                        let want = reference.pixels[i].to_array();
                        if (0..3)
                            .any(|c| !tol.allows(px[c] as f64 / intensity, want[c] / intensity))
                        {
                            off += 1;
                        }
                    }
                    eprintln!(
                        "{what} ×{intensity} {values:?} {backend}: {compared} compared, {off} off"
                    );
                    let allowed = if roughness == 0.0 { compared / 20 } else { 0 };
                    assert!(
                        off <= allowed,
                        "{what} ×{intensity} {values:?} {backend}: {off} of {compared} pixels off"
                    );
                }
            }
        }
    }
}

/// `standard`'s material-rate nodes (the clamped roughness and α) are
/// hoisted into a compute shader; evaluated per pixel instead
/// (`--no-hoist`) the picture is the same, on both backends.
#[test]
fn standard_hoisted_and_per_pixel_render_the_same() {
    let mut p = project();
    let s = scene(&mut p, "gpu/standard-spheres.toml");
    for backend in [Backend::Vulkan, Backend::Gl] {
        let render = |hoist: bool| {
            let gpu = glaze_runtime::Gpu::new(Some(backend)).unwrap();
            glaze_render::Renderer::with_hoist(gpu, p.clone(), hoist)
                .render(&s)
                .unwrap()
                .0
                .pixels
        };
        let (hoisted, per_pixel) = (render(true), render(false));
        let lit = hoisted.iter().filter(|px| px[0] > 0.0).count();
        assert!(lit > 2500, "{backend}: {lit} lit pixels");
        assert_same_pixels(
            &hoisted,
            &per_pixel,
            &format!("{backend}: hoisted vs per pixel"),
        );
    }
}

/// `standard` with glTF's textures, each turned on by the scene that sets
/// it: the checker base colour and emissive (sRGB), the metallic-roughness
/// map (B, G) and the normal map match the f64 formula, which reads the
/// same texels, on both backends. The tolerance adds lavapipe's sRGB
/// decode (1.25e-3 of a unit colour, tests/gpu_textures.rs) scaled by the
/// brightest reference value; the linear maps decode exactly.
#[test]
fn textured_standard_matches_its_formula() {
    let mut p = project();
    let s = scene(&mut p, "pbr/textured-spheres.toml");
    let m = p.materials.get("standard").unwrap();
    let on = |o: &glaze_scene::Object, axis: &str| {
        let (i, _) = m.feature(axis).unwrap();
        o.features[i] == 1
    };
    assert!(on(&s.objects[0], "textured") && !on(&s.objects[0], "normal_mapped"));
    assert!(on(&s.objects[1], "textured"));
    assert!(on(&s.objects[2], "normal_mapped") && !on(&s.objects[2], "textured"));
    let reference = glaze_reference::render(&s, &p.materials).unwrap();
    let lit = reference.object.iter().filter(|o| o.is_some()).count();
    assert!(lit > 5000, "{lit}");
    let brightest = reference
        .pixels
        .iter()
        .map(|c| c.max_element())
        .fold(0.0, f64::max);
    let abs = ABS + 1.25e-3 * brightest;
    for backend in [Backend::Vulkan, Backend::Gl] {
        let c = compare_with(&p, &s, backend, &|_, _| false, abs);
        assert!(c.compared > lit * 9 / 10, "{backend}: {}", c.compared);
        eprintln!(
            "textured standard {backend}: {} pixels, tolerance {abs:.2e}, worst used {:.0}% of it",
            c.compared,
            c.worst * 100.0
        );
    }
    // Each texture changes the picture: the untextured spheres differ.
    let mut plain = s.clone();
    for o in &mut plain.objects {
        for axis in ["textured", "normal_mapped"] {
            let (i, _) = m.feature(axis).unwrap();
            o.features[i] = 0;
        }
    }
    let untextured = glaze_reference::render(&plain, &p.materials).unwrap();
    for oi in 0..3 {
        let differ = (0..reference.pixels.len())
            .filter(|&i| reference.object[i] == Some(oi))
            .filter(|&i| {
                (reference.pixels[i] - untextured.pixels[i])
                    .abs()
                    .max_element()
                    > 1e-2
            })
            .count();
        assert!(
            differ > 300,
            "object {oi}: its texture changes {differ} pixels"
        );
    }
}

/// A normal map bent as far as `normal_scale` allows (16, and −16: the map
/// read upside down) turns many shading normals away from the eye (n·v ≤
/// 0) and from the lights: every pixel stays finite on both backends and
/// in the reference, and the bent normals do change the picture.
#[test]
fn a_normal_map_bent_away_from_the_eye_stays_finite() {
    let mut p = project();
    let base = scene(&mut p, "pbr/textured-spheres.toml");
    let reference_of = |s: &Scene| glaze_reference::render(s, &p.materials).unwrap();
    let plain = reference_of(&base);
    for scale in [16.0, -16.0] {
        let mut s = base.clone();
        s.objects[2]
            .params
            .insert("normal_scale".into(), vec![scale]);
        let r = reference_of(&s);
        assert!(
            r.pixels.iter().all(|c| c.is_finite()),
            "reference at {scale}"
        );
        let changed = (0..r.pixels.len())
            .filter(|&i| r.object[i] == Some(2))
            .filter(|&i| (r.pixels[i] - plain.pixels[i]).abs().max_element() > 1e-2)
            .count();
        assert!(changed > 500, "scale {scale}: {changed} pixels change");
        for backend in [Backend::Vulkan, Backend::Gl] {
            let gpu = glaze_runtime::Gpu::new(Some(backend)).unwrap();
            let (img, _) = glaze_render::Renderer::new(gpu, p.clone())
                .render(&s)
                .unwrap_or_else(|e| panic!("{backend}: {e}"));
            assert!(
                img.pixels.iter().all(|c| c.iter().all(|x| x.is_finite())),
                "{backend} at {scale}"
            );
        }
    }
}
