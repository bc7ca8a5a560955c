//! Antialiasing on the GPU, on both backends: every method against the
//! f64 reference at the method's own sample positions, every method's
//! error against the box-filtered truth where it should (and should not)
//! help, the hard cases of docs/numerics.md, and a scene without
//! antialiasing creating exactly what it always did.

mod gpu_support;

use glaze_compile::Project;
use glaze_render::{LinearImage, Renderer};
use glaze_runtime::{Backend, Gpu};
use glaze_scene::Scene;
use gpu_support::*;

/// `scene` with `[output.antialias]` replaced by `fields` (as a scene
/// writes them; `""` for none).
fn with_aa(p: &mut Project, scene: &Scene, fields: &str) -> Scene {
    let mut s = scene.clone();
    s.output.antialias = if fields.is_empty() {
        None
    } else {
        let file = p
            .sources
            .add(format!("antialias {fields}"), fields.to_string());
        glaze_scene::parse_antialias(file, p.sources.text(file)).unwrap_or_else(|e| {
            let d: Vec<_> = e
                .iter()
                .map(glaze_diag::ToDiagnostic::to_diagnostic)
                .collect();
            panic!("{}", p.sources.render(&d))
        })
    };
    s
}

fn render(p: &Project, s: &Scene, backend: Backend) -> (LinearImage, glaze_render::FrameReport) {
    let mut r = Renderer::new(Gpu::new(Some(backend)).unwrap(), p.clone());
    r.render(s).unwrap_or_else(|e| panic!("{backend}: {e}"))
}

/// Pixels strictly between the background and the surface: partly
/// covered, where antialiasing acts.
fn partial(reference: &glaze_reference::ReferenceImage, bg: f64, fg: f64) -> Vec<bool> {
    let (lo, hi) = (bg.min(fg), bg.max(fg));
    let margin = 0.02 * (hi - lo);
    reference
        .pixels
        .iter()
        .map(|c| c.y > lo + margin && c.y < hi - margin)
        .collect()
}

/// Checks a method on a scene against the reference at its own samples
/// on both backends; returns the pixels compared on the last.
fn check(p: &mut Project, scene: &str, fields: &str) -> usize {
    let base = scene_of(p, scene);
    let s = with_aa(p, &base, fields);
    let reference = glaze_reference::render_antialiased(&s, &p.materials).unwrap();
    let n = reference.pixels.len();
    let bg = s.output.background.y;
    let fg = reference.pixels.iter().map(|c| c.y).fold(bg, |a, b| {
        if (b - bg).abs() > (a - bg).abs() {
            b
        } else {
            a
        }
    });
    let partial = partial(&reference, bg, fg);
    let mut compared = 0;
    for backend in [Backend::Vulkan, Backend::Gl] {
        let (img, report) = render(p, &s, backend);
        let tol = Tolerance::of(&report);
        let c = compare_images(
            &img,
            &reference,
            &format!("{scene} [{fields}] {backend}"),
            &|_, _| false,
            tol,
        );
        let partial_compared = (0..n)
            .filter(|&i| partial[i] && reference.comparable[i])
            .count();
        assert!(
            c.compared > n / 2,
            "{scene} [{fields}] {backend}: compared only {} of {n} pixels",
            c.compared
        );
        eprintln!(
            "{scene} [{fields}] {backend}: {} pixels ({partial_compared} partly covered) within tolerance, worst {:.0}% of it; passes {:?}",
            c.compared,
            c.worst * 100.0,
            report.passes
        );
        compared = c.compared;
        if scene != "aa/zone-plate.toml" {
            assert!(
                partial_compared >= 10,
                "{scene} [{fields}] {backend}: only {partial_compared} partly covered pixels compared"
            );
        }
    }
    compared
}

fn scene_of(p: &mut Project, name: &str) -> Scene {
    scene(p, name)
}

#[test]
fn every_supersampling_pattern_and_filter_matches_the_reference_at_its_samples() {
    let mut p = project();
    for fields in [
        "method = \"ssaa\"\npattern = \"grid\"\nsamples = 4",
        "method = \"ssaa\"\npattern = \"grid\"\nsamples = 16",
        "method = \"ssaa\"\npattern = \"rgss\"",
        "method = \"ssaa\"\npattern = \"jitter\"\nsamples = 9\nseed = 7",
        "method = \"ssaa\"\npattern = \"halton\"\nsamples = 8",
        "method = \"ssaa\"\npattern = \"quincunx\"",
        "method = \"ssaa\"\npattern = \"flipquad\"",
        "method = \"ssaa\"\npattern = \"rgss\"\nfilter = \"tent\"",
        "method = \"ssaa\"\npattern = \"rgss\"\nfilter = \"gaussian\"",
        "method = \"ssaa\"\npattern = \"grid\"\nsamples = 4\nfilter = \"lanczos\"",
    ] {
        check(&mut p, "aa/edge-30deg.toml", fields);
    }
}

#[test]
fn accumulation_matches_the_reference_at_its_samples() {
    let mut p = project();
    for fields in [
        "method = \"accumulation\"\npattern = \"rgss\"",
        "method = \"accumulation\"\npattern = \"halton\"\nsamples = 8\nfilter = \"tent\"",
        "method = \"accumulation\"\npattern = \"grid\"\nsamples = 4\nfilter = \"lanczos\"",
    ] {
        check(&mut p, "aa/edge-2deg.toml", fields);
    }
    check(
        &mut p,
        "aa/star.toml",
        "method = \"accumulation\"\npattern = \"jitter\"\nsamples = 4",
    );
}

#[test]
fn msaa_matches_the_reference_at_the_standard_positions() {
    let mut p = project();
    for scene in [
        "aa/edge-2deg.toml",
        "aa/edge-45deg.toml",
        "aa/star.toml",
        "aa/sliver.toml",
    ] {
        check(&mut p, scene, "method = \"msaa\"\nsamples = 4");
    }
    // Every other count a backend offers (llvmpipe's GL: 2), at its
    // standard positions.
    let base = scene_of(&mut p, "aa/edge-30deg.toml");
    for n in [2u32, 8, 16] {
        let s = with_aa(&mut p, &base, &format!("method = \"msaa\"\nsamples = {n}"));
        let reference = glaze_reference::render_antialiased(&s, &p.materials).unwrap();
        for backend in [Backend::Vulkan, Backend::Gl] {
            let gpu = Gpu::new(Some(backend)).unwrap();
            if !gpu.msaa_counts.contains(&n) {
                continue;
            }
            let (img, report) = Renderer::new(gpu, p.clone()).render(&s).unwrap();
            let tol = Tolerance::of(&report);
            let c = compare_images(
                &img,
                &reference,
                &format!("msaa {n} {backend}"),
                &|_, _| false,
                tol,
            );
            assert!(c.compared > 64 * 64 / 2);
            eprintln!("msaa {n} {backend}: {} pixels within tolerance", c.compared);
        }
    }
    // The zone plate: shaded once per pixel at its centre, so exactly the
    // one-sample image wherever no edge is.
    check(
        &mut p,
        "aa/zone-plate.toml",
        "method = \"msaa\"\nsamples = 4",
    );
}

#[test]
fn every_edge_scene_matches_with_supersampling() {
    let mut p = project();
    for scene in [
        "aa/edge-2deg.toml",
        "aa/edge-45deg.toml",
        "aa/sliver.toml",
        "aa/star.toml",
        "aa/zone-plate.toml",
    ] {
        check(
            &mut p,
            scene,
            "method = \"ssaa\"\npattern = \"grid\"\nsamples = 16",
        );
    }
}

/// The morphological pass reads the one-sample image, so it is checked on
/// the GPU's own one-sample image: the f64 pass applied to it.
#[test]
fn the_morphological_pass_matches_its_f64_definition() {
    let mut p = project();
    for scene in [
        "aa/edge-2deg.toml",
        "aa/edge-30deg.toml",
        "aa/star.toml",
        "aa/sliver.toml",
    ] {
        let base = scene_of(&mut p, scene);
        let one = with_aa(&mut p, &base, "");
        let s = with_aa(&mut p, &base, "method = \"morphological\"");
        let glaze_scene::AaMethod::Morphological(m) = s.output.antialias.as_ref().unwrap().method
        else {
            unreachable!()
        };
        for backend in [Backend::Vulkan, Backend::Gl] {
            let (input, _) = render(&p, &one, backend);
            let (got, _) = render(&p, &s, backend);
            let pixels: Vec<glam::DVec3> = input
                .pixels
                .iter()
                .map(|c| glam::DVec3::new(c[0] as f64, c[1] as f64, c[2] as f64))
                .collect();
            let want = glaze_reference::morphological::morphological(
                input.width,
                input.height,
                &pixels,
                &m,
            );
            let (mut changed, mut off) = (0, Vec::new());
            for (i, (g, w)) in got.pixels.iter().zip(&want).enumerate() {
                if (*w - pixels[i]).abs().max_element() > 1e-6 {
                    changed += 1;
                }
                let err = (0..3)
                    .map(|k| (g[k] as f64 - w[k]).abs())
                    .fold(0.0, f64::max);
                if err > ABS + REL * w.abs().max_element() {
                    off.push((i as u32 % got.width, i as u32 / got.width, err));
                }
            }
            eprintln!(
                "{scene} {backend}: {changed} pixels blended, {} differ from the f64 pass",
                off.len()
            );
            // The sliver shows in few pixels of the one-sample image.
            assert!(
                changed >= 8,
                "{scene} {backend}: only {changed} pixels blended"
            );
            // f32 against f64 may flip an edge test that lands exactly on
            // its threshold; anything more is a bug.
            assert!(off.len() <= changed / 50, "{scene} {backend}: {off:?}");
        }
    }
}

/// Mean absolute error (luminance channel) against the truth over the
/// pixels `pick` selects, and how many there were.
fn error(
    img: &LinearImage,
    truth: &glaze_reference::Truth,
    pick: &dyn Fn(usize) -> bool,
) -> (f64, usize) {
    let mut sum = 0.0;
    let mut n = 0;
    for (i, (g, t)) in img.pixels.iter().zip(&truth.pixels).enumerate() {
        if pick(i) {
            sum += (0..3).map(|k| (g[k] as f64 - t[k]).abs()).sum::<f64>() / 3.0;
            n += 1;
        }
    }
    (sum / n.max(1) as f64, n)
}

#[test]
fn the_zone_plate_aliases_in_the_shading_and_only_supersampling_removes_it() {
    let mut p = project();
    let base = scene_of(&mut p, "aa/zone-plate.toml");
    let truth = glaze_reference::truth(&base, &p.materials, 16).unwrap();
    let mut errors = Vec::new();
    for fields in [
        "",
        "method = \"msaa\"\nsamples = 4",
        "method = \"morphological\"",
        "method = \"ssaa\"\npattern = \"grid\"\nsamples = 16",
    ] {
        let s = with_aa(&mut p, &base, fields);
        let (img, _) = render(&p, &s, Backend::Vulkan);
        let (e, n) = error(&img, &truth, &|_| true);
        assert_eq!(n, (s.output.width * s.output.height) as usize);
        eprintln!("zone plate [{fields}]: mean error {e:.4}");
        errors.push(e);
    }
    let none = errors[0];
    assert!(none > 0.05, "the zone plate should alias: {none}");
    assert!(
        errors[1] > 0.9 * none,
        "MSAA does not shade more often: {errors:?}"
    );
    // Blending across the moire's false edges pulls it towards grey, which
    // lowers the mean error, but the rings stay wrong: far from what more
    // shading samples give.
    assert!(
        errors[2] > 0.5 * none && errors[2] > 10.0 * errors[3],
        "a post-process cannot restore rings: {errors:?}"
    );
    assert!(
        errors[3] < 0.6 * none,
        "16 samples a pixel remove most of it: {errors:?}"
    );
}

#[test]
fn every_method_reduces_the_error_at_edges() {
    let mut p = project();
    for scene in ["aa/edge-2deg.toml", "aa/star.toml"] {
        let base = scene_of(&mut p, scene);
        let truth = glaze_reference::truth(&base, &p.materials, 16).unwrap();
        let edges = |i: usize| truth.edge[i];
        let one = with_aa(&mut p, &base, "");
        let (img, _) = render(&p, &one, Backend::Vulkan);
        let (none, n) = error(&img, &truth, &edges);
        assert!(n >= 40, "{scene}: {n} edge pixels");
        for fields in [
            "method = \"ssaa\"\npattern = \"rgss\"",
            "method = \"ssaa\"\npattern = \"grid\"\nsamples = 16",
            "method = \"ssaa\"\npattern = \"flipquad\"",
            "method = \"ssaa\"\npattern = \"quincunx\"",
            "method = \"accumulation\"\npattern = \"halton\"\nsamples = 8",
            "method = \"msaa\"\nsamples = 4",
            "method = \"morphological\"",
        ] {
            let s = with_aa(&mut p, &base, fields);
            let (img, _) = render(&p, &s, Backend::Vulkan);
            let (e, _) = error(&img, &truth, &edges);
            eprintln!("{scene} [{fields}]: edge error {e:.4} (none {none:.4})");
            assert!(e < none, "{scene} [{fields}]: {e} is no better than {none}");
        }
    }
}

#[test]
fn a_scene_without_antialiasing_creates_exactly_what_it_did_before() {
    let mut p = project();
    let base = scene_of(&mut p, "aa/edge-30deg.toml");
    let s = with_aa(&mut p, &base, "");
    let none = with_aa(&mut p, &base, "method = \"none\"");
    let aa = with_aa(&mut p, &base, "method = \"msaa\"\nsamples = 4");
    for backend in [Backend::Vulkan, Backend::Gl] {
        let mut r = Renderer::new(Gpu::new(Some(backend)).unwrap(), p.clone());
        let (img, report) = r.render(&s).unwrap();
        let target = if r.gpu().float_target {
            "Rgba32Float"
        } else {
            "Rgba32Uint (f32 bits)"
        };
        assert_eq!(
            report.passes,
            [format!("opaque: 1 draw(s) into 64x64 {target}")]
        );
        let names: Vec<_> = report.targets.iter().map(|t| t.name).collect();
        assert_eq!(names, ["color", "depth"]);
        assert_eq!(report.target_bytes(), 64 * 64 * 16 + 64 * 64 * 4);
        let res = r.resources();
        assert_eq!(
            res.pipelines_by_samples.into_iter().collect::<Vec<_>>(),
            [(1, 1)]
        );
        assert!(res.antialias_passes.is_empty());
        // `method = "none"` is the same scene.
        assert!(none.output.antialias.is_none());
        let (again, _) = r.render(&none).unwrap();
        assert_eq!(img, again);
        // An antialiased frame makes its pass, and the plain frame after it
        // still draws what it did.
        let (_, report) = r.render(&aa).unwrap();
        // Resolved by glaze's pass, or by the hardware and widened (GL).
        let pass = if r.gpu().msaa_hardware_resolve {
            "widen"
        } else {
            "msaa-resolve"
        };
        assert!(
            report.passes.iter().any(|x| x.starts_with(pass)),
            "{report:?}"
        );
        assert_eq!(r.resources().antialias_passes, [pass]);
        assert_eq!(
            r.resources()
                .pipelines_by_samples
                .into_iter()
                .collect::<Vec<_>>(),
            [(1, 1), (4, 1)]
        );
        assert_eq!(r.render(&s).unwrap().0, img, "{backend}");
    }
}

#[test]
fn samples_on_a_shared_edge_are_counted_once() {
    let mut p = project();
    let base = scene_of(&mut p, "aa/shared-edge.toml");
    let reference = glaze_reference::render(&base, &p.materials).unwrap();
    let flat = reference.pixels[0];
    assert!(
        reference
            .pixels
            .iter()
            .all(|c| (*c - flat).abs().max_element() < 1e-9)
    );
    for fields in [
        "",
        "method = \"ssaa\"\npattern = \"quincunx\"",
        "method = \"ssaa\"\npattern = \"flipquad\"",
        "method = \"ssaa\"\npattern = \"grid\"\nsamples = 9",
        "method = \"accumulation\"\npattern = \"grid\"\nsamples = 9\nfilter = \"tent\"",
        "method = \"msaa\"\nsamples = 4",
        "method = \"morphological\"",
    ] {
        let s = with_aa(&mut p, &base, fields);
        for backend in [Backend::Vulkan, Backend::Gl] {
            let (img, report) = render(&p, &s, backend);
            let tol = Tolerance::of(&report);
            // Every pixel, the diagonal's included, shows the one colour:
            // a sample lost on the edge would darken it, one counted twice
            // brighten it.
            assert_eq!(img.pixels.len(), 256);
            for (i, c) in img.pixels.iter().enumerate() {
                for k in 0..3 {
                    assert!(
                        tol.allows(c[k] as f64, flat[k]),
                        "[{fields}] {backend}: pixel ({}, {}) = {c:?}, not {flat:?}",
                        i % 16,
                        i / 16
                    );
                }
            }
        }
    }
}

#[test]
fn hard_cases_stay_defined() {
    let mut p = project();
    let base = scene_of(&mut p, "aa/edge-30deg.toml");
    // A 1x1 image, by every method: the resolve's neighbours clamp to the
    // one pixel.
    let mut tiny = base.clone();
    tiny.output.width = 1;
    tiny.output.height = 1;
    for fields in [
        "method = \"ssaa\"\npattern = \"flipquad\"",
        "method = \"ssaa\"\npattern = \"grid\"\nsamples = 4\nfilter = \"lanczos\"",
        "method = \"accumulation\"\npattern = \"rgss\"",
        "method = \"msaa\"\nsamples = 4",
        "method = \"morphological\"",
    ] {
        let s = with_aa(&mut p, &tiny, fields);
        let reference = glaze_reference::render_antialiased(&s, &p.materials).unwrap();
        for backend in [Backend::Vulkan, Backend::Gl] {
            let (img, report) = render(&p, &s, backend);
            let tol = Tolerance::of(&report);
            compare_images(
                &img,
                &reference,
                &format!("1x1 [{fields}] {backend}"),
                &|_, _| false,
                tol,
            );
        }
    }
    // One sample a pixel at the centre is the plain image, bit for bit.
    let one = with_aa(
        &mut p,
        &base,
        "method = \"ssaa\"\npattern = \"grid\"\nsamples = 1",
    );
    let plain = with_aa(&mut p, &base, "");
    assert_eq!(
        render(&p, &one, Backend::Vulkan).0,
        render(&p, &plain, Backend::Vulkan).0
    );
    // The most samples allowed (glaze_sampling::MAX_SAMPLES).
    assert_eq!(glaze_sampling::MAX_SAMPLES, 64);
    let mut small = base.clone();
    small.output.width = 24;
    small.output.height = 24;
    for fields in [
        "method = \"ssaa\"\npattern = \"grid\"\nsamples = 64",
        "method = \"accumulation\"\npattern = \"halton\"\nsamples = 64",
    ] {
        let s = with_aa(&mut p, &small, fields);
        let reference = glaze_reference::render_antialiased(&s, &p.materials).unwrap();
        let (img, report) = render(&p, &s, Backend::Vulkan);
        let c = compare_images(
            &img,
            &reference,
            &format!("[{fields}]"),
            &|_, _| false,
            Tolerance::F32,
        );
        assert!(c.compared > 24 * 24 / 2);
        assert!(
            report.passes[0].starts_with("opaque x64"),
            "{:?}",
            report.passes
        );
    }
}

#[test]
fn lanczos_negative_lobes_are_clamped_to_zero() {
    let mut p = project();
    let mut base = scene_of(&mut p, "aa/edge-30deg.toml");
    base.output.background = glam::DVec3::ZERO;
    for fields in [
        "method = \"ssaa\"\npattern = \"grid\"\nsamples = 16\nfilter = \"lanczos\"",
        "method = \"accumulation\"\npattern = \"grid\"\nsamples = 16\nfilter = \"lanczos\"",
    ] {
        let s = with_aa(&mut p, &base, fields);
        // Without the clamp, the dark side of the edge would go negative:
        // the resolve's weights there sum the bright side's samples with a
        // negative lobe.
        let plan = match &s.output.antialias.as_ref().unwrap().method {
            glaze_scene::AaMethod::Ssaa(ss) | glaze_scene::AaMethod::Accumulation(ss) => ss.plan(),
            _ => unreachable!(),
        };
        assert!(plan.classes[0].iter().any(|t| t.weight < 0.0));
        let reference = glaze_reference::render_antialiased(&s, &p.materials).unwrap();
        for backend in [Backend::Vulkan, Backend::Gl] {
            let (img, _) = render(&p, &s, backend);
            compare_images(
                &img,
                &reference,
                &format!("[{fields}] {backend}"),
                &|_, _| false,
                Tolerance::F32,
            );
            let clamped = img
                .pixels
                .iter()
                .zip(&reference.pixels)
                .filter(|(g, r)| g.iter().all(|c| *c == 0.0) && r.x == 0.0 && r.y == 0.0)
                .count();
            let ringing = img
                .pixels
                .iter()
                .filter(|g| g.iter().any(|c| *c < 0.0))
                .count();
            assert_eq!(ringing, 0, "[{fields}] {backend}");
            // Pixels next to the edge that ring below zero come out 0.
            let next_to_edge = (0..img.pixels.len())
                .filter(|&i| {
                    let (x, y) = (i as u32 % 64, i as u32 / 64);
                    img.pixels[i].iter().all(|c| *c == 0.0)
                        && [(1i32, 0i32), (-1, 0), (0, 1), (0, -1)]
                            .iter()
                            .any(|(dx, dy)| {
                                let (nx, ny) = (x as i32 + dx, y as i32 + dy);
                                (0..64).contains(&nx)
                                    && (0..64).contains(&ny)
                                    && img.pixels[(ny * 64 + nx) as usize][1] > 0.05
                            })
                })
                .count();
            eprintln!(
                "[{fields}] {backend}: {clamped} clamped pixels, {next_to_edge} beside the edge"
            );
            assert!(
                next_to_edge > 0,
                "[{fields}] {backend}: no clamped pixel beside the edge"
            );
        }
    }
}

#[test]
fn an_msaa_count_the_device_lacks_is_an_error_at_the_scene_line() {
    let mut p = project();
    let base = scene_of(&mut p, "aa/edge-30deg.toml");
    let s = with_aa(&mut p, &base, "method = \"msaa\"\nsamples = 16");
    let gpu = Gpu::new(Some(Backend::Vulkan)).unwrap();
    if gpu.msaa_counts.contains(&16) {
        return; // a device that has it
    }
    let offered = gpu.msaa_counts.clone();
    let mut r = Renderer::new(gpu, p.clone());
    let e = r.render(&s).unwrap_err();
    let d = e.diagnostic().expect("located");
    let text = p.sources.render(&[d]);
    assert!(text.contains("16 samples"), "{text}");
    for n in offered {
        assert!(text.contains(&n.to_string()), "{text}");
    }
    assert!(text.contains("samples = 16"), "points at the field: {text}");
    // Nothing was compiled for a frame that could not be drawn.
    assert!(r.materials().cache().is_empty());
}

/// Regression (#31, minor): a frame whose targets the device cannot
/// allocate (8192² pixels × 64 SSAA sample frames of 16-byte texels, 64
/// GiB) came back as wgpu's "Texture with 'sample frames' label is
/// invalid" — the validation error that follows the allocation failure.
/// It is `RenderError::OutOfMemory`, naming the largest target and what
/// the frame needs in all. Run where the machine cannot back 64 GiB (the
/// allocation then fails at once); skipped, saying so, where it could.
#[test]
fn a_frame_the_device_cannot_allocate_is_a_named_out_of_memory_error() {
    let meminfo = std::fs::read_to_string("/proc/meminfo").unwrap_or_default();
    let kib = |key: &str| -> u64 {
        meminfo
            .lines()
            .find_map(|l| l.strip_prefix(key))
            .and_then(|v| v.split_whitespace().next()?.parse().ok())
            .unwrap_or(u64::MAX / 2048)
    };
    let backed = (kib("MemTotal:") + kib("SwapTotal:")) * 1024;
    let frames = 8192u64 * 8192 * 64 * 16;
    if backed >= frames / 2 {
        eprintln!("skipped: this machine could back {backed} bytes");
        return;
    }
    // Only where the kernel refuses what it cannot back (heuristic or
    // strict overcommit): with overcommit always on, the allocation would
    // succeed and the frame be drawn.
    let overcommit = std::fs::read_to_string("/proc/sys/vm/overcommit_memory").unwrap_or_default();
    if overcommit.trim() == "1" {
        eprintln!("skipped: vm.overcommit_memory = 1 lets any allocation succeed");
        return;
    }
    let mut p = project();
    let s = scene(&mut p, "gpu/gooch-plane.toml");
    let mut s = with_aa(
        &mut p,
        &s,
        "method = \"ssaa\"\npattern = \"grid\"\nsamples = 64\n",
    );
    s.output.width = 8192;
    s.output.height = 8192;
    let mut r = Renderer::new(Gpu::new(Some(Backend::Vulkan)).unwrap(), p.clone());
    match r.render(&s).map(|_| ()) {
        Err(glaze_render::RenderError::OutOfMemory {
            needed,
            largest,
            largest_bytes,
            ..
        }) => {
            assert_eq!(largest, "sample frames");
            assert_eq!(largest_bytes, frames);
            assert!(needed > frames, "{needed}");
        }
        other => panic!("not a named out-of-memory error: {other:?}"),
    }
}
