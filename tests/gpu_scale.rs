//! Correct at any scale, on the GPU: any number of lights (variants with
//! exact counts up to the specialisation threshold, the dynamic variant
//! above it) against the f64 reference on both backends, and variant keys
//! that never let two different variants share a shader.

mod gpu_support;

use glaze_compile::{Count, LoadOptions, Project, Specialization};
use glaze_diag::ToDiagnostic;
use glaze_render::Renderer;
use glaze_runtime::{Backend, Gpu, MaterialsOptions};
use glaze_scene::{Scene, SceneContext, parse_scene};
use gpu_support::*;

/// A plane lit by `n` point lights on a spiral above it, each with 1/n of
/// a half-white, and one more light, last in the file, as bright as all
/// the others together: a variant that drops any tail of the lights —
/// the old key clamped counts to 255 — is off by far more than the
/// tolerance.
fn spiral_scene(n: usize) -> String {
    let mut s = String::from(
        "[output]\nwidth = 24\nheight = 16\n\n[camera]\nposition = [0.0, 0.0, 3.0]\ntarget = [0.0, 0.0, 0.0]\nfov_y_degrees = 50.0\n\n[[object]]\nmesh = \"plane\"\nmaterial = \"lambert\"\nscale = [2.5, 2.5, 1.0]\n",
    );
    let w = 0.5 / (n - 1) as f64;
    for i in 0..n - 1 {
        let a = i as f64 * 2.399_963;
        let r = 0.2 + 0.8 * i as f64 / n as f64;
        s += &format!(
            "\n[[light]]\ntype = \"point\"\nposition = [{:.5}, {:.5}, {:.5}]\ncolor = [{w:.9}, {:.9}, {:.9}]\n",
            r * a.cos(),
            r * a.sin(),
            0.4 + 0.3 * ((i * 7919) % 101) as f64 / 101.0,
            0.8 * w,
            0.6 * w
        );
    }
    s += "\n[[light]]\ntype = \"point\"\nposition = [0.25, -0.15, 0.5]\ncolor = [0.5, 0.4, 0.3]\n";
    s
}

fn parse(p: &mut Project, name: &str, text: String) -> Scene {
    let file = p.sources.add(name, text);
    let cx = SceneContext {
        materials: &p.materials,
        library: &p.library,
    };
    parse_scene(file, p.sources.text(file), &cx).unwrap_or_else(|e| {
        let d: Vec<_> = e.iter().map(ToDiagnostic::to_diagnostic).collect();
        panic!("{}", p.sources.render(&d))
    })
}

/// Renders `n` lights on both backends against the reference. The lights
/// are summed in f32 in file order: recursive summation of n positive
/// terms is within (n − 1)·2⁻²⁴ of the sum relatively, so the tolerance
/// grows by that much (4e-3 at 65,536 lights, still 60× below the last
/// light's share).
fn check_lights(n: usize) {
    let mut p = project();
    let s = parse(&mut p, "spiral.toml", spiral_scene(n));
    assert_eq!(s.lights.len(), n);
    let reference = glaze_reference::render(&s, &p.materials).unwrap();
    let mut without_last = s.clone();
    without_last.lights.pop();
    let partial = glaze_reference::render(&without_last, &p.materials).unwrap();
    let rel = REL + (n - 1) as f64 * 2f64.powi(-24);
    // The scene is sensitive to the tail: the last light moves every lit
    // pixel by many tolerances.
    let lit: Vec<usize> = (0..reference.pixels.len())
        .filter(|&i| reference.comparable[i] && reference.object[i].is_some())
        .collect();
    assert!(lit.len() > 300, "only {} lit pixels", lit.len());
    for &i in &lit {
        let (a, b) = (reference.pixels[i], partial.pixels[i]);
        assert!(
            (a - b).abs().max_element() > 20.0 * (ABS + rel * a.abs().max_element()),
            "the last light hardly shows at pixel {i}: {a} vs {b}"
        );
    }
    for backend in [Backend::Vulkan, Backend::Gl] {
        let gpu = Gpu::new(Some(backend)).unwrap();
        let mut r = Renderer::new(gpu, p.clone());
        let (img, report) = r.render(&s).unwrap_or_else(|e| panic!("{backend}: {e}"));
        assert_eq!(report.variants.len(), 1);
        assert!(
            report.variants[0].contains("point=dynamic"),
            "{n} lights past the threshold use the dynamic variant: {:?}",
            report.variants
        );
        let c = compare_images(
            &img,
            &reference,
            &format!("{n} lights {backend}"),
            &|_, _| false,
            Tolerance { abs: ABS, rel },
        );
        assert!(c.compared >= lit.len(), "compared {} pixels", c.compared);
        eprintln!(
            "{n} lights {backend}: {} pixels within tolerance (rel {rel:.2e}), worst used {:.0}% of it",
            c.compared,
            c.worst * 100.0
        );
    }
}

#[test]
fn three_hundred_lights_all_reach_the_image_not_255() {
    check_lights(300);
}

#[test]
fn five_thousand_lights_render_from_a_storage_buffer() {
    check_lights(5000);
}

#[test]
fn sixty_five_thousand_five_hundred_thirty_six_lights_render() {
    check_lights(65_536);
}

#[test]
fn exact_and_dynamic_variants_draw_the_same_image() {
    let mut p = project();
    let s = parse(&mut p, "six.toml", spiral_scene(6));
    for backend in [Backend::Vulkan, Backend::Gl] {
        let render = |up_to: u32| {
            let gpu = Gpu::new(Some(backend)).unwrap();
            let mut r = Renderer::with_options(
                gpu,
                p.clone(),
                MaterialsOptions {
                    hoist: true,
                    specialize: Specialization::up_to(up_to),
                    ..Default::default()
                },
            );
            let (img, report) = r.render(&s).unwrap();
            (img, report.variants)
        };
        let (exact, ve) = render(8);
        let (dynamic, vd) = render(0);
        assert!(ve[0].contains("point=6"), "{ve:?}");
        assert!(vd[0].contains("point=dynamic"), "{vd:?}");
        let mut compared = 0;
        for (a, b) in exact.pixels.iter().zip(&dynamic.pixels) {
            for c in 0..3 {
                assert!(
                    (a[c] - b[c]).abs() <= 1e-6 * (1.0 + a[c].abs()),
                    "{backend}: exact {a:?} vs dynamic {b:?}"
                );
            }
            compared += 1;
        }
        assert_eq!(compared, 24 * 16);
    }
}

#[test]
fn the_threshold_makes_n_lights_exact_and_one_more_dynamic() {
    let p = project();
    let gpu = Gpu::new(None).unwrap();
    let r = Renderer::new(gpu, p.clone());
    let point = p.library.config("point").unwrap().0;
    let lambert = r.materials().keys().index("lambert").unwrap();
    let t = r.materials().keys().threshold(lambert).unwrap();
    assert_eq!(t, glaze_compile::DEFAULT_SPECIALIZE_UP_TO);
    let at = r.materials().light_key(lambert, &[(point, t)]).unwrap();
    let past = r.materials().light_key(lambert, &[(point, t + 1)]).unwrap();
    let far = r
        .materials()
        .light_key(lambert, &[(point, 65_536)])
        .unwrap();
    assert_eq!(at.get(point), Count::Exact(t));
    assert_eq!(past.get(point), Count::Dynamic);
    assert_eq!(
        past, far,
        "one dynamic variant for any count past the threshold"
    );
}

/// A project of the shipped templates and the given material files.
fn temp_project(name: &str, files: &[(&str, String)]) -> (Project, std::path::PathBuf) {
    let dir = std::env::temp_dir().join(format!("glaze-scale-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    for (f, text) in files {
        std::fs::write(dir.join(f), text).unwrap();
    }
    let p = Project::load(&LoadOptions::new(&dir, root().join("templates")))
        .unwrap_or_else(|e| panic!("{}", e.render()));
    (p, dir)
}

fn centre_colour(img: &glaze_render::LinearImage, x: u32, y: u32) -> [f32; 3] {
    img.pixels[(y * img.width + x) as usize]
}

#[test]
fn thirty_three_boolean_features_draw_their_own_shaders() {
    // The regression: a u32 feature number wrapped at 33 booleans, so the
    // cache gave the second object the first object's shader. The most
    // significant feature (`f00`, first by name) picks the colour.
    let mut m = String::from(
        "output = \"c\"\n[nodes.c]\nfn = \"scale_vec3\"\nin = { a = [1.0, 0.0, 0.0], s = 1.0 }\nwhen = \"f00\"\nelse = [0.0, 1.0, 0.0]\n",
    );
    for i in 0..33 {
        m += &format!("[features.f{i:02}]\ndefault = false\n");
    }
    let (mut p, dir) = temp_project("features", &[("many.toml", m)]);
    let scene = "[output]\nwidth = 32\nheight = 16\n\n[camera]\nposition = [0.0, 0.0, 3.0]\ntarget = [0.0, 0.0, 0.0]\nfov_y_degrees = 50.0\n\n\
        [[object]]\nmesh = \"plane\"\nmaterial = \"many\"\ntranslate = [-1.2, 0.0, 0.0]\nfeatures = { f00 = true }\n\n\
        [[object]]\nmesh = \"plane\"\nmaterial = \"many\"\ntranslate = [1.2, 0.0, 0.0]\n";
    let s = parse(&mut p, "two.toml", scene.into());
    for backend in [Backend::Vulkan, Backend::Gl] {
        let mut r = Renderer::new(Gpu::new(Some(backend)).unwrap(), p.clone());
        let (img, report) = r.render(&s).unwrap();
        assert_eq!(report.compiled.len(), 2, "{:?}", report.compiled);
        assert_eq!(
            centre_colour(&img, 8, 8),
            [1.0, 0.0, 0.0],
            "{backend}: left is f00 = true"
        );
        assert_eq!(
            centre_colour(&img, 24, 8),
            [0.0, 1.0, 0.0],
            "{backend}: right is f00 = false"
        );
    }
    std::fs::remove_dir_all(dir).unwrap();
}

#[test]
fn a_material_without_parameters_hoists_its_unfoldable_constant_and_draws() {
    let (mut p, dir) = temp_project(
        "no-params",
        &[
            (
                "fx.toml",
                std::fs::read_to_string(root().join("tests/fixtures/fx-no-params.toml"))
                    .unwrap()
                    .replace("output", "wgsl = [\"fx.wgsl\"]\noutput"),
            ),
            (
                "fx.wgsl",
                std::fs::read_to_string(root().join("tests/fixtures/fx-no-params.wgsl")).unwrap(),
            ),
        ],
    );
    let scene = "[output]\nwidth = 16\nheight = 16\n\n[camera]\nposition = [0.0, 0.0, 3.0]\ntarget = [0.0, 0.0, 0.0]\nfov_y_degrees = 50.0\n\n[[object]]\nmesh = \"plane\"\nmaterial = \"fx\"\n";
    let s = parse(&mut p, "one.toml", scene.into());
    for backend in [Backend::Vulkan, Backend::Gl] {
        let mut r = Renderer::new(Gpu::new(Some(backend)).unwrap(), p.clone());
        let (img, _) = r.render(&s).unwrap_or_else(|e| panic!("{backend}: {e}"));
        assert_eq!(
            r.materials().cache().stats().hoist_evaluations,
            1,
            "the constant is hoisted"
        );
        let c = centre_colour(&img, 8, 8);
        for (got, want) in c.iter().zip([0.3f32, 0.6, 0.9]) {
            assert!((got - want).abs() < 1e-6, "{backend}: {c:?}");
        }
    }
    std::fs::remove_dir_all(dir).unwrap();
}

#[test]
fn more_lights_than_llvmpipe_loops_over_is_an_error_not_a_dimmer_image() {
    let mut p = project();
    let mut s = parse(&mut p, "few.toml", spiral_scene(4));
    for backend in [Backend::Vulkan, Backend::Gl] {
        let gpu = Gpu::new(Some(backend)).unwrap();
        let Some(limit) = gpu.loop_limit() else {
            eprintln!("{backend}: {} stops no loops", gpu.adapter.name);
            continue;
        };
        // Past 4 × 65,535 lights the unrolled loop would be cut short.
        let light = s.lights[0].clone();
        s.lights.resize(4 * limit as usize + 1, light);
        let mut r = Renderer::new(gpu, p.clone());
        let err = r.render(&s).expect_err("rendered past the loop limit");
        let text = err.to_string();
        assert!(
            text.contains("loop iterations") && text.contains("65536") && text.contains("65535"),
            "{backend}: {text}"
        );
    }
}

#[test]
fn a_constant_black_output_builds_on_every_backend() {
    // The regression: lambert without lights returned `vec4(vec3<f32>(),
    // 1.0)`, which naga 30 writes as an invalid SPIR-V constant composite;
    // lavapipe lost the device building the pipeline.
    let mut p = project();
    let s = parse(
        &mut p,
        "dark.toml",
        "[output]\nwidth = 8\nheight = 8\n\n[camera]\nposition = [0.0, 0.0, 3.0]\ntarget = [0.0, 0.0, 0.0]\nfov_y_degrees = 50.0\n\n[[object]]\nmesh = \"plane\"\nmaterial = \"lambert\"\n".into(),
    );
    for backend in [Backend::Vulkan, Backend::Gl] {
        let mut r = Renderer::new(Gpu::new(Some(backend)).unwrap(), p.clone());
        let (img, _) = r.render(&s).unwrap_or_else(|e| panic!("{backend}: {e}"));
        assert_eq!(img.get(4, 4), [0.0; 3]);
        let (shown, _) = r
            .render_display(&s)
            .unwrap_or_else(|e| panic!("{backend}: {e}"));
        assert_eq!(shown.get(4, 4), [0; 3]);
    }
}
