//! Area lights on the GPU against their own f64 definitions
//! (glaze-reference's `area`): every evaluation of the sphere, disk and
//! rectangle and the capsule's closed form, on Vulkan and GL, each light
//! shown to contribute; and the hard cases of docs/numerics.md — zero
//! sizes, a receiver inside or on the light, degenerate normals.

mod gpu_support;

use glam::DVec3;
use glaze_render::Renderer;
use glaze_runtime::{Backend, Gpu};
use glaze_scene::Scene;
use gpu_support::*;

/// Pixels where the reference changes by more than 1e-3 when light `i`
/// is left out: what the light contributes.
fn lit_by(p: &glaze_compile::Project, s: &Scene, i: usize) -> usize {
    let all = glaze_reference::render(s, &p.materials).unwrap();
    let mut without = s.clone();
    without.lights.remove(i);
    let less = glaze_reference::render(&without, &p.materials).unwrap();
    all.pixels
        .iter()
        .zip(&less.pixels)
        .filter(|(a, b)| (**a - **b).abs().max_element() > 1e-3)
        .count()
}

fn check_area_scene(name: &str) {
    let mut p = project();
    let s = scene(&mut p, name);
    for i in 0..s.lights.len() {
        let n = lit_by(&p, &s, i);
        assert!(
            n > 300,
            "{name}: light {i} ({}) lights only {n} pixels",
            s.lights[i].kind_name
        );
    }
    check_scene(name, 2000);
}

#[test]
fn area_lights_representative_match_reference() {
    check_area_scene("gpu/area-representative.toml");
}

#[test]
fn area_lights_sampled_match_reference() {
    check_area_scene("gpu/area-sampled16.toml");
}

#[test]
fn area_lights_closed_forms_match_reference() {
    check_area_scene("gpu/area-polygon.toml");
}

#[test]
fn capsule_segment_closed_form_matches_reference() {
    let mut p = project();
    let text = std::fs::read_to_string(root().join("tests/scenes/gpu/capsule-integrated.toml"))
        .unwrap()
        .replace("evaluation = \"integrated\"", "evaluation = \"segment\"")
        .replace("falloff = \"windowed\"\n", "");
    let s = scene_text(&mut p, "capsule-segment.toml", text);
    assert_eq!(s.lights[0].evaluation.as_deref(), Some("segment"));
    for i in 0..s.lights.len() {
        assert!(lit_by(&p, &s, i) > 200, "light {i} contributes nothing");
    }
    for backend in [Backend::Vulkan, Backend::Gl] {
        let c = compare(&p, &s, backend);
        assert!(c.compared > 2000, "{backend}: compared {}", c.compared);
    }
}

fn render(p: &glaze_compile::Project, s: &Scene, backend: Backend) -> Vec<[f32; 3]> {
    let gpu = Gpu::new(Some(backend)).unwrap();
    let mut r = Renderer::new(gpu, p.clone());
    r.render(s).unwrap().0.pixels
}

/// One light of `kind` over the Lambert plane, with `fields`.
fn one_light(p: &mut glaze_compile::Project, kind: &str, fields: &str) -> Scene {
    light_at_r0(p, kind, fields, 0.5)
}

/// As `one_light`, its colour given at distance `r0`.
fn light_at_r0(p: &mut glaze_compile::Project, kind: &str, fields: &str, r0: f64) -> Scene {
    let text = format!(
        "[output]\nwidth = 48\nheight = 32\n\n[camera]\nposition = [0.0, 0.0, 3.0]\ntarget = [0.0, 0.0, 0.0]\nfov_y_degrees = 50.0\n\n\
         [[object]]\nmesh = \"plane\"\nmaterial = \"lambert\"\nscale = [1.5, 1.0, 1.0]\n\n\
         [[light]]\ntype = \"{kind}\"\ncolor = [0.9, 0.7, 0.5]\nr0 = {r0:e}\n{fields}"
    );
    scene_text(p, &format!("{kind}.toml"), text)
}

#[test]
fn a_sphere_of_zero_radius_is_the_point_light_bit_for_bit() {
    let mut p = project();
    let point = one_light(&mut p, "point", "position = [0.2, 0.1, 0.4]\n");
    let sphere = one_light(
        &mut p,
        "sphere",
        "position = [0.2, 0.1, 0.4]\nradius = 0.0\n",
    );
    let sampled = one_light(
        &mut p,
        "sphere",
        "position = [0.2, 0.1, 0.4]\nradius = 0.0\nevaluation = \"sampled16\"\n",
    );
    for backend in [Backend::Vulkan, Backend::Gl] {
        let a = render(&p, &point, backend);
        let b = render(&p, &sphere, backend);
        let lit = a.iter().filter(|c| c[0] > 1e-3).count();
        assert!(lit > 500, "{backend}: only {lit} lit pixels");
        assert_eq!(
            a, b,
            "{backend}: zero-radius sphere differs from the point light"
        );
        // Sixteen samples of 1/16 at the centre: the same up to rounding.
        let c = render(&p, &sampled, backend);
        let worst = a
            .iter()
            .zip(&c)
            .map(|(x, y)| {
                (0..3)
                    .map(|k| (x[k] - y[k]).abs() / x[k].max(1e-3))
                    .fold(0.0, f32::max)
            })
            .fold(0.0, f32::max);
        assert!(
            worst < 1e-5,
            "{backend}: sampled zero sphere off by {worst}"
        );
    }
}

#[test]
fn a_disk_of_zero_radius_is_a_point_light_times_its_cosine() {
    let mut p = project();
    let s = one_light(
        &mut p,
        "disk",
        "position = [0.2, 0.1, 0.4]\nnormal = [0.3, 0.0, -1.0]\nradius = 0.0\n",
    );
    let q = DVec3::new(-0.3, 0.2, 0.0);
    let (n, c) = (
        DVec3::new(0.3, 0.0, -1.0).normalize(),
        DVec3::new(0.2, 0.1, 0.4),
    );
    let cos = n.dot((q - c).normalize());
    let pt = glaze_reference::shading::point(
        c,
        DVec3::new(0.9, 0.7, 0.5),
        "inverse_square",
        &glaze_reference::shading::FalloffParams {
            r0: 0.5,
            ..Default::default()
        },
        q,
    );
    for ev in [None, Some("sampled16"), Some("polygon")] {
        let mut l = s.lights[0].clone();
        l.evaluation = ev.map(String::from);
        l.samples = ev
            .and_then(|e| e.strip_prefix("sampled"))
            .map(|n| n.parse().unwrap());
        let got: DVec3 = glaze_reference::light_samples(&l, q)
            .unwrap()
            .iter()
            .map(|x| x.c_light * x.l.z.max(0.0))
            .sum();
        let want = pt.c_light * cos * pt.l.z;
        // The polygon of a zero disk is its point limit too (it used to
        // be dark: a zero disk and one of radius 1e-30 disagreed).
        assert!(
            (got - want).length() < 1e-9 * want.length(),
            "{ev:?}: {got} vs {want}"
        );
    }
    check_gpu_finite_and_matching(&p, &s, 500);
}

fn check_gpu_finite_and_matching(p: &glaze_compile::Project, s: &Scene, min_compared: usize) {
    for backend in [Backend::Vulkan, Backend::Gl] {
        let c = compare(p, s, backend);
        assert!(
            c.compared >= min_compared,
            "{backend}: compared only {}",
            c.compared
        );
    }
}

/// The plane cuts the sphere light, the disk and the rectangle: points
/// inside the sphere (dark: it emits outwards), on the emitters and
/// behind them (dark) get defined, finite values on both backends, equal
/// to the reference.
#[test]
fn receivers_inside_or_on_area_lights_are_finite() {
    let mut p = project();
    for (kind, fields) in [
        ("sphere", "position = [0.1, 0.0, 0.1]\nradius = 0.4\n"),
        (
            "disk",
            "position = [0.1, 0.0, 0.1]\nnormal = [0.0, 0.8, -1.0]\nradius = 0.4\n",
        ),
        (
            "rect",
            "position = [0.1, 0.0, 0.1]\nhalf_u = [0.4, 0.0, 0.0]\nhalf_v = [0.0, -0.3, 0.2]\n",
        ),
    ] {
        let evals: &[&str] = match kind {
            "sphere" => &["representative", "sampled4", "sampled64"],
            _ => &["representative", "sampled4", "sampled64", "polygon"],
        };
        for ev in evals {
            let s = one_light(&mut p, kind, &format!("{fields}evaluation = \"{ev}\"\n"));
            let reference = glaze_reference::render(&s, &p.materials).unwrap();
            assert!(reference.pixels.iter().all(|c| c.is_finite()));
            let lit = reference.pixels.iter().filter(|c| c.x > 1e-3).count();
            assert!(lit > 100, "{kind} {ev}: lights only {lit} pixels");
            check_gpu_finite_and_matching(&p, &s, 1000);
        }
    }
}

/// A disk with a zero normal and a rectangle with parallel edges have no
/// front: they emit nothing, under every evaluation, never NaN.
#[test]
fn degenerate_area_lights_emit_nothing() {
    let mut p = project();
    for (kind, fields) in [
        (
            "disk",
            "position = [0.1, 0.0, 0.5]\nnormal = [0.0, 0.0, 0.0]\nradius = 0.4\n",
        ),
        (
            "rect",
            "position = [0.1, 0.0, 0.5]\nhalf_u = [0.4, 0.0, 0.0]\nhalf_v = [0.8, 0.0, 0.0]\n",
        ),
    ] {
        for ev in ["representative", "sampled16", "polygon"] {
            let s = one_light(&mut p, kind, &format!("{fields}evaluation = \"{ev}\"\n"));
            for backend in [Backend::Vulkan, Backend::Gl] {
                let img = render(&p, &s, backend);
                assert!(
                    img.iter()
                        .all(|c| c[0] == 0.0 && c[1] == 0.0 && c[2] == 0.0),
                    "{kind} {ev} {backend}: a degenerate light lit something"
                );
            }
        }
    }
}

/// Tiny, huge and far lights stay finite on both backends.
#[test]
fn extreme_area_lights_are_finite() {
    let mut p = project();
    for (kind, fields) in [
        (
            "sphere",
            "position = [0.0, 0.0, 0.5]\nradius = 1e-6\nevaluation = \"sampled16\"\n",
        ),
        (
            "sphere",
            "position = [0.0, 0.0, 60.0]\nradius = 50.0\nevaluation = \"sampled16\"\n",
        ),
        (
            "rect",
            "position = [0.0, 0.0, 0.5]\nhalf_u = [1e-5, 0.0, 0.0]\nhalf_v = [0.0, -1e-5, 0.0]\nevaluation = \"polygon\"\n",
        ),
        (
            "rect",
            "position = [0.0, 0.0, 40.0]\nhalf_u = [100.0, 0.0, 0.0]\nhalf_v = [0.0, -100.0, 0.0]\nevaluation = \"polygon\"\n",
        ),
        (
            "disk",
            "position = [0.0, 0.0, 1e3]\nnormal = [0.0, 0.0, -1.0]\nradius = 0.5\nevaluation = \"polygon\"\n",
        ),
    ] {
        let s = one_light(&mut p, kind, fields);
        let reference = glaze_reference::render(&s, &p.materials).unwrap();
        assert!(
            reference.pixels.iter().all(|c| c.is_finite()),
            "{kind}: {fields}"
        );
        for backend in [Backend::Vulkan, Backend::Gl] {
            let img = render(&p, &s, backend);
            assert!(
                img.iter().all(|c| c.iter().all(|v| v.is_finite())),
                "{kind} {backend}: {fields}"
            );
        }
    }
}

/// The closed forms keep a tiny or far light's size (docs/numerics.md): a
/// disk or a rectangle of radius (half-side) `size` at `distance` above
/// the plane, facing it, with r0 = distance so that it lights the plane
/// by about its colour, against the f64 truth — the definition
/// integrated — on Vulkan and GL, every lit pixel compared. Guards the
/// f32 cancellation that made a disk of radius 1e-6 at 1000 about 3,000×
/// too bright, and one of 1e-4 at 1000 18% too bright.
#[test]
fn tiny_and_far_polygon_lights_keep_their_size_against_the_truth() {
    let mut p = project();
    let mut worst = Vec::new();
    for kind in ["disk", "rect"] {
        for size in [1e-6, 1e-4, 1e-2, 0.25] {
            for distance in [1.0, 30.0, 1000.0] {
                let shape = match kind {
                    "disk" => format!("normal = [0.0, 0.0, -1.0]\nradius = {size:e}\n"),
                    _ => format!("half_u = [{size:e}, 0.0, 0.0]\nhalf_v = [0.0, -{size:e}, 0.0]\n"),
                };
                let fields = format!(
                    "position = [0.1, 0.05, {distance:e}]\n{shape}evaluation = \"polygon\"\n"
                );
                let s = light_at_r0(&mut p, kind, &fields, distance);
                let truth =
                    glaze_reference::render(&glaze_reference::truth_of(&s, 48), &p.materials)
                        .unwrap();
                for backend in [Backend::Vulkan, Backend::Gl] {
                    let img = render(&p, &s, backend);
                    let (mut compared, mut max_rel) = (0usize, 0.0f64);
                    for (i, want) in truth.pixels.iter().enumerate() {
                        if !truth.comparable[i] || want.max_element() < 0.05 {
                            continue;
                        }
                        for (g, w) in img[i].iter().zip(want.to_array()) {
                            max_rel = max_rel.max((f64::from(*g) - w).abs() / w.max(1e-3));
                        }
                        compared += 1;
                    }
                    assert!(
                        compared > 500,
                        "{kind} {size} at {distance} {backend}: compared {compared}"
                    );
                    eprintln!(
                        "{kind} size {size:e} at {distance:e} {backend}: {compared} px, worst relative error {max_rel:.2e}"
                    );
                    worst.push((kind, size, distance, backend, max_rel));
                }
            }
        }
    }
    // Measured worst: 6.2e-5 (a 1e-2 rectangle at 1, on the polygon path
    // just above the switch); 3.6e-7 where the point stands in.
    let bad: Vec<_> = worst.iter().filter(|w| w.4 > 2.0 * REL).collect();
    assert!(bad.is_empty(), "past {}: {bad:?}", 2.0 * REL);
}
