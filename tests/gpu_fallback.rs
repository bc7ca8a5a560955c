//! The dynamic fallback: a frame whose exact variants are not compiled
//! draws their objects with the dynamic variant of the same material and
//! features — the same image within the GPU tolerance — while the exact
//! ones compile on a worker thread; once they are in, frames draw them.

mod gpu_support;

use glaze_render::{LinearImage, Renderer};
use glaze_runtime::{Backend, Gpu, MaterialsOptions};
use gpu_support::*;

fn within(a: &LinearImage, b: &LinearImage) -> usize {
    assert_eq!((a.width, a.height), (b.width, b.height));
    assert_same_pixels(&a.pixels, &b.pixels, "fallback vs exact")
}

fn renderer(p: &glaze_compile::Project, backend: Backend, fallback: bool) -> Renderer {
    Renderer::with_options(
        Gpu::new(Some(backend)).unwrap(),
        p.clone(),
        MaterialsOptions {
            fallback,
            ..Default::default()
        },
    )
}

/// A scene, and the same scene with one more point light: a light count
/// whose exact variants nothing has compiled.
fn scenes(p: &mut glaze_compile::Project, name: &str) -> (glaze_scene::Scene, glaze_scene::Scene) {
    let text = std::fs::read_to_string(root().join("tests/scenes").join(name)).unwrap();
    let more = text.clone()
        + "\n[[light]]\ntype = \"point\"\nposition = [-1.5, 1.0, 1.0]\ncolor = [0.5, 0.6, 0.9]\n";
    (
        scene_text(p, name, text),
        scene_text(p, "one more light", more),
    )
}

/// The first frame of a cold cache compiles its exact variants (the
/// dynamic ones go to the worker, for later); a new light count is then
/// drawn by the dynamic variants at once.
fn warmed(r: &mut Renderer, first: &glaze_scene::Scene) {
    let (_, report) = r.render(first).unwrap();
    assert_eq!(report.compiled.len(), 2, "{report:?}");
    assert!(report.fallbacks.is_empty());
    let dynamic = r.materials_mut().wait_compiled().unwrap();
    assert_eq!(dynamic.len(), 2, "{dynamic:?}");
    assert!(dynamic.iter().all(|d| d.contains("dynamic")), "{dynamic:?}");
}

#[test]
fn the_fallback_draws_what_the_exact_variant_draws() {
    let mut p = project();
    let (s1, s2) = scenes(&mut p, "gpu/lambert-several-objects.toml");
    for backend in [Backend::Vulkan, Backend::Gl] {
        let mut exact = renderer(&p, backend, false);
        let (want, want_report) = exact.render(&s2).unwrap();
        assert!(want_report.fallbacks.is_empty());

        let mut r = renderer(&p, backend, true);
        warmed(&mut r, &s1);
        let (first, report) = r.render(&s2).unwrap();
        // Both materials' exact variants for the new count were missing:
        // their objects were drawn by the dynamic variants, and nothing
        // was compiled on this thread.
        assert_eq!(report.fallbacks.len(), 2, "{report:?}");
        assert!(report.compiled.is_empty(), "{report:?}");
        assert!(
            report
                .fallbacks
                .iter()
                .all(|f| want_report.variants.contains(f))
        );
        assert!(
            report.variants.iter().all(|v| v.contains("dynamic")),
            "{:?}",
            report.variants
        );
        let compared = within(&first, &want);
        let lit = first
            .pixels
            .iter()
            .filter(|p| p.iter().any(|c| *c > 0.05))
            .count();
        assert!(lit > 1000, "only {lit} lit pixels");
        eprintln!(
            "{backend}: fallback frame within tolerance of the exact one at {compared} pixels"
        );

        // The exact variants arrive; the next frame draws them, bit for
        // bit what the synchronous renderer drew.
        let swapped = r.materials_mut().wait_compiled().unwrap();
        assert_eq!(swapped.len(), 2);
        let (second, report) = r.render(&s2).unwrap();
        assert!(
            report.fallbacks.is_empty() && report.compiled.is_empty(),
            "{report:?}"
        );
        let mut a = report.variants.clone();
        let mut b = want_report.variants.clone();
        a.sort();
        b.sort();
        assert_eq!(a, b);
        assert_eq!(second.pixels, want.pixels);
    }
}

/// Without waiting: frames poll the worker and swap the exact variants in
/// when they are ready.
#[test]
fn frames_swap_the_exact_variants_in_when_they_are_ready() {
    let mut p = project();
    let (s1, s2) = scenes(&mut p, "gpu/gooch-rim-sphere.toml");
    let mut r = renderer(&p, Backend::Vulkan, true);
    warmed(&mut r, &s1);
    let (_, first) = r.render(&s2).unwrap();
    assert_eq!(first.fallbacks.len(), 2, "{first:?}");
    let start = std::time::Instant::now();
    let mut swapped = Vec::new();
    while swapped.len() < 2 {
        assert!(start.elapsed().as_secs() < 120, "the worker never finished");
        std::thread::sleep(std::time::Duration::from_millis(20));
        let (_, report) = r.render(&s2).unwrap();
        swapped.extend(report.swapped);
    }
    assert_eq!(r.materials().compiling(), 0);
    let (_, last) = r.render(&s2).unwrap();
    assert!(last.fallbacks.is_empty());
    assert!(
        last.variants.iter().all(|v| !v.contains("dynamic")),
        "{:?}",
        last.variants
    );
}

/// The miss log names what frames drew: a dynamic variant compiled
/// ahead of need joins it only when a frame draws with it.
#[test]
fn the_miss_log_names_only_what_frames_drew() {
    let mut p = project();
    let (s1, s2) = scenes(&mut p, "gpu/gooch-rim-sphere.toml");
    let mut r = renderer(&p, Backend::Vulkan, true);
    warmed(&mut r, &s1);
    let logged = |r: &Renderer| {
        let mut v: Vec<String> = r
            .materials()
            .cache()
            .miss_log()
            .variants
            .iter()
            .map(|m| format!("{} {:?}", m.material, m.lights))
            .collect();
        v.sort();
        v
    };
    // Two exact variants drawn; the two dynamic ones compiled on the side.
    assert_eq!(logged(&r).len(), 2, "{:?}", logged(&r));
    r.render(&s2).unwrap();
    r.materials_mut().wait_compiled().unwrap();
    // The dynamic ones drew the second scene, and its exact ones came.
    assert_eq!(logged(&r).len(), 6, "{:?}", logged(&r));
}

/// Without the fallback nothing runs on the worker: every miss compiles
/// before the frame, as before.
#[test]
fn without_the_fallback_every_miss_compiles_first() {
    let mut p = project();
    let (s1, s2) = scenes(&mut p, "gpu/gooch-rim-sphere.toml");
    let mut r = renderer(&p, Backend::Vulkan, false);
    for s in [&s1, &s2] {
        let (_, report) = r.render(s).unwrap();
        assert_eq!(report.compiled.len(), 2);
        assert!(report.fallbacks.is_empty());
    }
    assert_eq!(r.materials().compiling(), 0);
    assert!(r.materials_mut().wait_compiled().unwrap().is_empty());
}
