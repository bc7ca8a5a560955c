//! Transparency on the GPU, on both backends: every method against its
//! own definition in the f64 reference, the known answers of
//! compositing, the hard cases of docs/numerics.md, and an opaque scene
//! creating exactly what it always did.

mod gpu_support;

use glaze_compile::Project;
use glaze_reference::TransparencyImage;
use glaze_render::{FrameReport, LinearImage, Renderer};
use glaze_runtime::{Backend, Gpu};
use glaze_scene::Scene;
use gpu_support::*;

/// `base` with `[output.transparency]` replaced by `fields` (TOML).
fn with_method(p: &mut Project, base: &str, fields: &str) -> Scene {
    let path = root().join("tests/scenes").join(base);
    let text = std::fs::read_to_string(&path).unwrap();
    let start = text
        .find("[output.transparency]")
        .expect("the scene names its method");
    let end = text[start..].find("\n\n").map_or(text.len(), |e| start + e);
    let text = format!(
        "{}[output.transparency]\n{fields}{}",
        &text[..start],
        &text[end..]
    );
    scene_text(p, &format!("{base} [{fields}]"), text)
}

fn render(p: &Project, s: &Scene, backend: Backend) -> (LinearImage, FrameReport) {
    let mut r = Renderer::new(Gpu::new(Some(backend)).unwrap(), p.clone());
    r.render(s).unwrap_or_else(|e| panic!("{backend}: {e}"))
}

fn reference(p: &Project, s: &Scene) -> TransparencyImage {
    glaze_reference::render_transparency(s, &p.materials).unwrap()
}

const METHODS: [&str; 9] = [
    "method = \"sorted\"",
    "method = \"unsorted\"",
    "method = \"under\"",
    "method = \"screen_door\"",
    "method = \"stochastic\"\nsamples = 8\nseed = 3",
    "method = \"depth_peeling\"\nlayers = 4",
    "method = \"weighted\"\nformat = \"rgba32float\"",
    "method = \"weighted\"\nweight = \"meshkin\"\nformat = \"rgba32float\"",
    "method = \"per_pixel_list\"\nmax_fragments = 8",
];

#[test]
fn every_method_matches_its_reference_definition_on_both_backends() {
    let mut p = project();
    let mut extra = vec![
        "method = \"weighted\"\nweight = \"average\"\nformat = \"rgba32float\"",
        "method = \"weighted\"",
    ];
    extra.extend(METHODS);
    for fields in extra {
        let s = with_method(&mut p, "transparency/overlap.toml", fields);
        let want = reference(&p, &s);
        let blended = want.depth_complexity.iter().filter(|d| **d >= 2).count();
        assert!(
            blended > 100,
            "{fields}: {blended} pixels see two blended layers"
        );
        for backend in [Backend::Vulkan, Backend::Gl] {
            // GL renders to no Rgba32Float target.
            if backend == Backend::Gl && fields.contains("rgba32float") {
                continue;
            }
            let (img, report) = render(&p, &s, backend);
            let tol = Tolerance::of(&report);
            let c = compare_images(
                &img,
                &want.method,
                &format!("[{fields}] {backend}"),
                &|_, _| false,
                tol,
            );
            let n = want.method.pixels.len();
            assert!(
                c.compared > n * 3 / 4,
                "[{fields}] {backend}: compared {} of {n}",
                c.compared
            );
            eprintln!(
                "[{fields}] {backend}: {} pixels ({blended} behind two or more layers) within tolerance, worst {:.0}%; {:?}",
                c.compared,
                c.worst * 100.0,
                report.passes
            );
        }
    }
}

#[test]
fn alpha_to_coverage_approximates_the_composite_with_msaa() {
    let mut p = project();
    let base =
        std::fs::read_to_string(root().join("tests/scenes/transparency/overlap.toml")).unwrap();
    let text = base.replace(
        "[output.transparency]\nmethod = \"sorted\"",
        "[output.antialias]\nmethod = \"msaa\"\nsamples = 4\n\n[output.transparency]\nmethod = \"alpha_to_coverage\"",
    );
    let s = scene_text(&mut p, "a2c.toml", text);
    let want = reference(&p, &s);
    for backend in [Backend::Vulkan, Backend::Gl] {
        let (img, report) = render(&p, &s, backend);
        assert!(
            report
                .passes
                .iter()
                .any(|x| x.contains("alpha to coverage")),
            "{report:?}"
        );
        // The coverage pattern is the device's: a 4-sample mask
        // quantises α to quarters, dithered or not. Over a pixel the error
        // of one layer is at most ⅛ of its contrast plus the dither.
        let (mut sum, mut n) = (0.0, 0);
        for (i, g) in img.pixels.iter().enumerate() {
            assert!(g.iter().all(|c| c.is_finite()));
            if want.method.comparable[i] {
                sum += (0..3)
                    .map(|k| (g[k] as f64 - want.exact[i][k]).abs())
                    .sum::<f64>()
                    / 3.0;
                n += 1;
            }
        }
        let mean = sum / n as f64;
        eprintln!("alpha to coverage {backend}: mean error {mean:.4} over {n} pixels");
        assert!(mean < 0.08, "{backend}: {mean}");
    }
}

#[test]
fn red_over_green_over_blue_is_the_known_answer_on_the_gpu() {
    let mut p = project();
    let want = [0.45, 0.2475, 0.3025];
    for (fields, exact) in [
        ("method = \"sorted\"", true),
        ("method = \"under\"", true),
        ("method = \"depth_peeling\"\nlayers = 2", true),
        ("method = \"per_pixel_list\"\nmax_fragments = 4", true),
        ("method = \"unsorted\"", false),
    ] {
        let s = with_method(&mut p, "transparency/known-answer.toml", fields);
        for backend in [Backend::Vulkan, Backend::Gl] {
            let (img, report) = render(&p, &s, backend);
            let tol = Tolerance::of(&report);
            let c = img.get(16, 16);
            let close = (0..3).all(|k| tol.allows(c[k] as f64, want[k]));
            assert_eq!(close, exact, "[{fields}] {backend}: {c:?} against {want:?}");
        }
    }
    // The reference agrees.
    let s = with_method(
        &mut p,
        "transparency/known-answer.toml",
        "method = \"sorted\"",
    );
    let r = reference(&p, &s);
    let c = r.exact[16 * 32 + 16];
    assert!(
        (c - glam::DVec3::from_array(want)).abs().max_element() < 1e-6,
        "{c}"
    );
}

#[test]
fn four_quarter_layers_over_grey_on_the_gpu() {
    let mut p = project();
    let mut text = String::from(
        "[output]\nwidth = 16\nheight = 16\nbackground = [0.25, 0.25, 0.25]\n\n[output.transparency]\nmethod = \"sorted\"\n\n[camera]\nposition = [0.0, 0.0, 4.0]\ntarget = [0.0, 0.0, 0.0]\nfov_y_degrees = 30.0\n",
    );
    for k in 0..4 {
        text += &format!(
            "\n[[object]]\nmesh = \"plane\"\nmaterial = \"lambert-alpha\"\ntranslate = [0.0, 0.0, {}]\nblend = \"over\"\n[object.params]\nsurface = [1.0, 1.0, 1.0]\nalpha = 0.25\n",
            0.2 * k as f64
        );
    }
    text += "\n[[light]]\ntype = \"directional\"\ndirection = [0.0, 0.0, -1.0]\ncolor = [1.0, 1.0, 1.0]\n";
    let t = 0.75f64.powi(4);
    let want = (1.0 - t) + 0.25 * t;
    for m in ["sorted", "under", "per_pixel_list", "depth_peeling"] {
        let s = scene_text(
            &mut p,
            &format!("quarters-{m}.toml"),
            text.replace("method = \"sorted\"", &format!("method = \"{m}\"")),
        );
        for backend in [Backend::Vulkan, Backend::Gl] {
            let (img, report) = render(&p, &s, backend);
            let tol = Tolerance::of(&report);
            let c = img.get(8, 8)[0] as f64;
            assert!(tol.allows(c, want), "{m} {backend}: {c} against {want}");
        }
    }
}

#[test]
fn an_opaque_scene_creates_exactly_what_it_did_before() {
    let mut p = project();
    // A transparency method, but no blended object.
    let mut text =
        std::fs::read_to_string(root().join("tests/scenes/transparency/known-answer.toml"))
            .unwrap();
    text = text
        .replace("blend = \"over\"\n", "")
        .replace("method = \"sorted\"", "method = \"per_pixel_list\"");
    let s = scene_text(&mut p, "opaque-only.toml", text);
    for backend in [Backend::Vulkan, Backend::Gl] {
        let mut r = Renderer::new(Gpu::new(Some(backend)).unwrap(), p.clone());
        let (_, report) = r.render(&s).unwrap();
        assert_eq!(report.passes.len(), 1, "{:?}", report.passes);
        let names: Vec<_> = report.targets.iter().map(|t| t.name).collect();
        assert_eq!(names, ["color", "depth"]);
        let res = r.resources();
        assert_eq!(res.blended_pipelines, 0);
        assert!(res.composite_passes.is_empty());
        assert!(report.list_overflow.is_none());
        // Every variant is the opaque one.
        assert!(
            report.variants.iter().all(|v| !v.contains('(')),
            "{:?}",
            report.variants
        );
    }
}

#[test]
fn each_method_builds_only_its_own_passes() {
    let mut p = project();
    for (fields, composite) in [
        ("method = \"sorted\"", vec![]),
        ("method = \"under\"", vec!["composite"]),
        ("method = \"weighted\"", vec!["weighted composite"]),
        ("method = \"per_pixel_list\"", vec!["list resolve"]),
        ("method = \"depth_peeling\"", vec!["composite", "peel"]),
    ] {
        let s = with_method(&mut p, "transparency/known-answer.toml", fields);
        let mut r = Renderer::new(Gpu::new(Some(Backend::Vulkan)).unwrap(), p.clone());
        let (_, report) = r.render(&s).unwrap();
        assert_eq!(r.resources().composite_passes, composite, "[{fields}]");
        assert!(r.resources().antialias_passes.is_empty());
        assert_eq!(report.list_overflow.is_some(), fields.contains("list"));
    }
}

fn layers_scene(n: usize, alpha: f64, near: f64, far: f64, method: &str) -> String {
    let mut text = format!(
        "[output]\nwidth = 16\nheight = 16\nbackground = [0.2, 0.3, 0.4]\n\n[output.transparency]\n{method}\n\n[camera]\nposition = [0.0, 0.0, 0.0]\ntarget = [0.0, 0.0, -1.0]\nfov_y_degrees = 30.0\nnear = {}\nfar = {}\n",
        near * 0.5,
        far * 2.0
    );
    for k in 0..n {
        // Geometric spacing from near to far; each plane fills the view.
        let z = if n == 1 {
            near
        } else {
            near * (far / near).powf(k as f64 / (n - 1) as f64)
        };
        let s = z * 0.6;
        let c = [
            (k % 3) as f64 * 0.4 + 0.1,
            ((k / 3) % 3) as f64 * 0.4 + 0.1,
            0.6,
        ];
        text += &format!(
            "\n[[object]]\nmesh = \"plane\"\nmaterial = \"lambert-alpha\"\ntranslate = [0.0, 0.0, {}]\nscale = [{s}, {s}, 1.0]\nblend = \"over\"\n[object.params]\nsurface = [{}, {}, {}]\nalpha = {alpha}\n",
            -z, c[0], c[1], c[2]
        );
    }
    text + "\n[[light]]\ntype = \"directional\"\ndirection = [0.0, 0.0, -1.0]\ncolor = [1.0, 1.0, 1.0]\n"
}

#[test]
fn zero_and_full_alpha_are_defined_by_every_method() {
    let mut p = project();
    for alpha in [0.0, 1.0] {
        for fields in METHODS {
            let s = scene_text(
                &mut p,
                &format!("alpha-{alpha}"),
                layers_scene(4, alpha, 1.0, 4.0, fields),
            );
            let want = reference(&p, &s);
            for backend in [Backend::Vulkan, Backend::Gl] {
                if backend == Backend::Gl && fields.contains("rgba32float") {
                    continue;
                }
                let (img, report) = render(&p, &s, backend);
                let tol = Tolerance::of(&report);
                compare_images(
                    &img,
                    &want.method,
                    &format!("α={alpha} [{fields}] {backend}"),
                    &|_, _| false,
                    tol,
                );
                if alpha == 0.0 {
                    // Nothing is added: the background shows.
                    let c = img.get(8, 8);
                    assert!(
                        (c[2] as f64 - 0.4).abs() < 1e-3,
                        "α=0 [{fields}] {backend}: {c:?}"
                    );
                }
            }
        }
    }
}

#[test]
fn coplanar_surfaces_composite_in_a_defined_order() {
    let mut p = project();
    // Two planes at the same depth: sorted and lists put the later drawn
    // in front; the reference says the same.
    let text = layers_scene(1, 0.5, 2.0, 2.0, "method = \"sorted\"");
    let second = text
        .split("\n[[object]]")
        .nth(1)
        .unwrap()
        .replace("[0.1, 0.1, 0.6]", "[0.9, 0.1, 0.1]");
    let text = text.replace("\n[[light]]", &format!("\n[[object]]{second}\n[[light]]"));
    for m in ["sorted", "per_pixel_list", "unsorted", "weighted"] {
        let s = scene_text(
            &mut p,
            &format!("coplanar-{m}"),
            text.replace("method = \"sorted\"", &format!("method = \"{m}\"")),
        );
        let want = reference(&p, &s);
        let (img, report) = render(&p, &s, Backend::Vulkan);
        let tol = Tolerance::of(&report);
        compare_images(
            &img,
            &want.method,
            &format!("coplanar {m}"),
            &|_, _| false,
            tol,
        );
        if m != "weighted" {
            // Red (the later) in front: more red than blue.
            let c = img.get(8, 8);
            assert!(c[0] > c[2], "{m}: {c:?}");
        }
    }
}

#[test]
fn many_layers_and_extreme_depths_stay_finite() {
    let mut p = project();
    // 64 and 1000 layers; depths from 1e-3 to 1e4.
    for (n, near, far) in [(64, 1.0, 8.0), (1000, 1.0, 8.0), (8, 1e-3, 1e4)] {
        for fields in [
            "method = \"sorted\"",
            "method = \"weighted\"",
            "method = \"weighted\"\nformat = \"rgba32float\"",
            "method = \"per_pixel_list\"\nmax_fragments = 16",
            "method = \"depth_peeling\"\nlayers = 8",
        ] {
            let s = scene_text(
                &mut p,
                &format!("layers-{n}"),
                layers_scene(n, 0.1, near, far, fields),
            );
            let (img, report) = render(&p, &s, Backend::Vulkan);
            assert!(
                img.pixels.iter().all(|c| c.iter().all(|v| v.is_finite())),
                "{n} [{fields}]"
            );
            if fields.contains("per_pixel_list") {
                let over = report.list_overflow.unwrap();
                // Every pixel sees all n layers: past 16, every pixel
                // overflows, and says so.
                assert_eq!(over > 0, n > 16, "{n}: {over}");
                if n > 16 {
                    assert_eq!(over, 16 * 16, "{n}");
                }
            }
            if n == 8 && fields == "method = \"sorted\"" {
                let want = reference(&p, &s);
                let tol = Tolerance::of(&report);
                compare_images(&img, &want.method, "extreme depths", &|_, _| false, tol);
            }
        }
    }
}

#[test]
fn straight_alpha_fringes_once_a_layer_is_filtered_and_glaze_never_filters_one() {
    let mut p = project();
    let base =
        std::fs::read_to_string(root().join("tests/scenes/transparency/straight-fringe.toml"))
            .unwrap();
    let s = scene_text(&mut p, "straight-fringe.toml", base.clone());
    // In f64: a layer filtered over 4x4 samples a pixel, then composited.
    let f = glaze_reference::filtered_layer(&s, &p.materials, 4).unwrap();
    let edges: Vec<usize> = (0..f.edge.len()).filter(|&i| f.edge[i]).collect();
    assert!(edges.len() > 100, "{} edge pixels", edges.len());
    let worst = |img: &[glam::DVec3]| {
        edges
            .iter()
            .map(|&i| (img[i] - f.truth[i]).abs().max_element())
            .fold(0.0, f64::max)
    };
    assert!(
        worst(&f.premultiplied) < 1e-12,
        "{}",
        worst(&f.premultiplied)
    );
    assert!(worst(&f.straight) > 0.05, "{}", worst(&f.straight));
    // The fringes go both ways: green brighter at the keyed stripes, every
    // channel darker at the lambert panel's rim.
    let (mut bright, mut dark) = (0, 0);
    for &i in &edges {
        let d = f.straight[i] - f.truth[i];
        if d.y > 0.02 && d.x < 0.0 {
            bright += 1;
        }
        if d.max_element() < -0.02 {
            dark += 1;
        }
    }
    assert!(bright > 10 && dark > 10, "{bright} bright, {dark} dark");
    // On the GPU the samples are composited before they are resolved:
    // straight and premultiplied give the same supersampled image.
    let aa = "[output.antialias]\nmethod = \"ssaa\"\npattern = \"grid\"\nsamples = 16\n\n[output.transparency]";
    let straight = scene_text(
        &mut p,
        "straight-fringe ssaa.toml",
        base.replace("[output.transparency]", aa),
    );
    let premultiplied = scene_text(
        &mut p,
        "premultiplied-fringe ssaa.toml",
        base.replace("[output.transparency]", aa)
            .replace("alpha_mode = \"straight\"\n", ""),
    );
    for backend in [Backend::Vulkan, Backend::Gl] {
        let (a, report) = render(&p, &straight, backend);
        let (b, _) = render(&p, &premultiplied, backend);
        let tol = Tolerance::of(&report);
        let mut compared = 0;
        for (i, (x, y)) in a.pixels.iter().zip(&b.pixels).enumerate() {
            for k in 0..3 {
                assert!(
                    tol.allows(x[k] as f64, y[k] as f64),
                    "{backend}: pixel {i}: {x:?} against {y:?}"
                );
            }
            compared += 1;
        }
        assert_eq!(compared, 48 * 32);
    }
}

#[test]
fn half_float_weighted_accumulation_saturates_near_the_eye_and_stays_finite() {
    let mut p = project();
    // 64 layers of α = 0.9 within 0.1 of the eye: McGuire–Bavoil's weight
    // is at its clamp of 3e3, so Σ α·w ≈ 1.7e5 passes half float's 65,504.
    let worst = |fields: &str, p: &mut Project| -> f64 {
        let s = scene_text(
            p,
            &format!("saturating [{fields}]"),
            layers_scene(64, 0.9, 0.01, 0.1, fields),
        );
        let want = reference(p, &s);
        let (img, _) = render(p, &s, Backend::Vulkan);
        assert!(
            img.pixels.iter().all(|c| c.iter().all(|v| v.is_finite())),
            "[{fields}]"
        );
        let mut worst = 0.0f64;
        for (g, r) in img.pixels.iter().zip(&want.method.pixels) {
            for k in 0..3 {
                worst = worst.max((g[k] as f64 - r[k]).abs());
            }
        }
        worst
    };
    let half = worst("method = \"weighted\"", &mut p);
    let full = worst("method = \"weighted\"\nformat = \"rgba32float\"", &mut p);
    eprintln!("weighted at saturation: rgba16float worst {half:.4}, rgba32float worst {full:.2e}");
    assert!(full < 1e-3, "{full}");
    assert!(half > 10.0 * full, "{half} against {full}");
}

#[test]
fn alpha_is_clamped_to_the_unit_interval() {
    // A material whose alpha parameter has no range: 1.5 and -0.5 are
    // accepted, and the shader clamps them to 1 (opaque) and 0 (nothing).
    let r = root();
    let dir = std::env::temp_dir().join(format!("glaze-alpha-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("loud-alpha.toml");
    std::fs::write(
        &file,
        "description = \"lambert with an unbounded alpha\"\nextends = \"lambert\"\nalpha = \"alpha\"\n\n[params.alpha]\ntype = \"f32\"\ndefault = 1.0\n",
    )
    .unwrap();
    let mut opts = glaze_compile::LoadOptions::new(r.join("materials"), r.join("templates"));
    opts.extra_files = vec![file];
    let mut p = Project::load(&opts).unwrap_or_else(|e| panic!("{}", e.render()));
    std::fs::remove_dir_all(&dir).unwrap();
    for (alpha, want) in [(1.5, [0.8, 0.6, 0.2]), (-0.5, [0.1, 0.2, 0.3])] {
        let text = format!(
            "[output]\nwidth = 8\nheight = 8\nbackground = [0.1, 0.2, 0.3]\n\n[camera]\nposition = [0.0, 0.0, 4.0]\ntarget = [0.0, 0.0, 0.0]\nfov_y_degrees = 20.0\n\n[[object]]\nmesh = \"plane\"\nmaterial = \"loud-alpha\"\nblend = \"over\"\n[object.params]\nsurface = [0.8, 0.6, 0.2]\nalpha = {alpha}\n\n[[light]]\ntype = \"directional\"\ndirection = [0.0, 0.0, -1.0]\ncolor = [1.0, 1.0, 1.0]\n"
        );
        for m in ["sorted", "weighted", "per_pixel_list"] {
            let s = scene_text(
                &mut p,
                &format!("loud-{alpha}-{m}"),
                text.replace(
                    "[camera]",
                    &format!("[output.transparency]\nmethod = \"{m}\"\n\n[camera]"),
                ),
            );
            for backend in [Backend::Vulkan, Backend::Gl] {
                let (img, report) = render(&p, &s, backend);
                let tol = Tolerance::of(&report);
                let c = img.get(4, 4);
                for k in 0..3 {
                    assert!(
                        tol.allows(c[k] as f64, want[k]),
                        "α = {alpha} [{m}] {backend}: {c:?} against {want:?}"
                    );
                }
            }
        }
    }
}
