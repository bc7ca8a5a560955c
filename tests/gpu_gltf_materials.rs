//! A glTF file shaded by its own materials (glaze-compile's import into
//! `standard`) on the GPU against the f64 reference, on Vulkan and GL:
//! `tests/scenes/models/materials.gltf` has a transformed embedded
//! texture with emissive strength, an alpha MASK over a default-material
//! quad, BLEND, a double-sided quad seen from behind and an external
//! texture — each part shown to be drawn, the mask shown to cut.

mod gpu_support;

use glaze_render::Renderer;
use glaze_runtime::{Backend, Gpu};
use glaze_scene::Blend;
use gpu_support::*;

#[test]
fn a_gltf_file_renders_through_its_own_materials_on_both_backends() {
    let mut p = project();
    let s = scene(&mut p, "models/materials.toml");
    // One object per glTF part: the five materials and glTF's default.
    assert_eq!(s.objects.len(), 6, "one object per material");
    let reference = glaze_reference::render(&s, &p.materials).unwrap();
    for (i, o) in s.objects.iter().enumerate() {
        let seen = reference.object.iter().filter(|x| **x == Some(i)).count();
        assert!(
            seen > 200,
            "part {i} ({:?}, {:?}) shows at only {seen} pixels",
            o.blend,
            o.alpha_cutoff
        );
    }
    // Each light lights it.
    for l in 0..s.lights.len() {
        let mut without = s.clone();
        without.lights.remove(l);
        let dark = glaze_reference::render(&without, &p.materials).unwrap();
        let changed = (0..dark.pixels.len())
            .filter(|&i| (dark.pixels[i] - reference.pixels[i]).abs().max_element() > 1e-2)
            .count();
        assert!(changed > 2000, "light {l} changes only {changed} pixels");
    }
    // The mask cuts: the default-material quad behind it shows through.
    assert_eq!(
        s.objects
            .iter()
            .filter(|o| o.alpha_cutoff.is_some_and(|c| (c - 0.4).abs() < 1e-6))
            .count(),
        1,
        "the MASK part, its cutoff"
    );
    assert_eq!(
        s.objects.iter().filter(|o| o.blend == Blend::Over).count(),
        1,
        "the BLEND part"
    );
    // Parts come in material order, the primitives without one first:
    // glTF's default material, metallic and rough.
    let behind = 0;
    assert_eq!(s.objects[behind].params["metallic"], [1.0]);
    assert_eq!(s.objects[behind].blend, Blend::Opaque);
    // The quad behind lies wholly behind the mask's (the same size,
    // farther away): every pixel of it seen is seen through the cut.
    let through = reference
        .object
        .iter()
        .filter(|x| **x == Some(behind))
        .count();
    assert!(through > 100, "only {through} pixels seen through the mask");
    let lit = reference.object.iter().filter(|o| o.is_some()).count();
    // lavapipe's and llvmpipe's sRGB decode is off by up to 1.25e-3 of a
    // unit colour (tests/gpu_textures.rs); a pixel is linear in its
    // colour textures' values with a slope at most what it shows where
    // they are white, so that picture's brightest value scales the bound.
    let mut white = s.clone();
    for o in &mut white.objects {
        for (name, t) in &mut o.textures {
            if t.color_space == glaze_material::ColorSpace::Srgb {
                t.texels = Some(std::sync::Arc::new(glaze_texture::Texels::constant(
                    [1.0; 4],
                    t.color_space,
                )));
                assert!(name.ends_with("_texture"));
            }
        }
    }
    let brightest = glaze_reference::render(&white, &p.materials)
        .unwrap()
        .pixels
        .iter()
        .map(|c| c.max_element())
        .fold(0.0, f64::max);
    let decode = 1.25e-3 * brightest;
    // The blended part composited as the scene's method (sorted) does.
    let composite = glaze_reference::render_transparency(&s, &p.materials)
        .unwrap()
        .method;
    for backend in [Backend::Vulkan, Backend::Gl] {
        let gpu = Gpu::new(Some(backend)).unwrap_or_else(|e| panic!("{backend}: {e}"));
        let (img, report) = Renderer::new(gpu, p.clone())
            .render(&s)
            .unwrap_or_else(|e| panic!("{backend}: {e}"));
        let c = compare_images(
            &img,
            &composite,
            &backend.to_string(),
            &|_, _| false,
            // GL blends in a half-float target (Tolerance::of says so).
            {
                let t = Tolerance::of(&report);
                t.with_abs(t.abs + decode)
            },
        );
        assert!(
            c.compared > lit * 3 / 4,
            "{backend}: compared {} of {lit} covered pixels",
            c.compared
        );
        eprintln!(
            "materials.gltf {backend}: {} pixels (sRGB decode bound {decode:.2e}), worst at {:?} used {:.0}% of it",
            c.compared,
            c.worst_at,
            c.worst * 100.0
        );
    }
}
