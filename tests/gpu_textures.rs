//! Texture materials on the GPU against the f64 reference (glaze-reference's
//! texture reads, glaze-texture's sampling rules), on Vulkan and GL:
//! nearest and bilinear magnification of an 8-bit sRGB checker, a lit
//! textured Lambert and normal maps on a plane and a sphere, each light
//! shown to contribute.

mod gpu_support;

use std::sync::Arc;

use glaze_material::{ColorSpace, Filter};
use glaze_runtime::Backend;
use glaze_scene::Scene;
use glaze_texture::Texels;
use gpu_support::*;

/// lavapipe's and llvmpipe's sRGB decode against the exact inverse, the
/// worst over all 256 codes (measured by
/// `srgb_decoding_per_code_is_within_the_stated_bound`: 1.194e-3 at code
/// 218, on both backends; `Rgba8Unorm` is exact to 7.4e-8). Real GPUs
/// decode within a fraction of an 8-bit step; this bound is the
/// software drivers'.
const SRGB_DECODE: f64 = 1.25e-3;

/// lavapipe's bilinear weights have 8 fractional bits per axis,
/// truncated: a tap's weight is off by up to 2⁻⁸ on each axis, so a
/// filtered channel is off by up to 2 · 2⁻⁸ times the largest difference
/// between the four texels it blends.
fn bilinear_bound(contrast: f64) -> f64 {
    2.0 * contrast / 256.0
}

/// The largest difference between two neighbouring texels of `t` in any
/// channel, in `space`'s linear values.
fn contrast(t: &Texels, space: ColorSpace) -> f64 {
    let d = |c: u8, k: usize| glaze_texture::sample::decode_code(c, space, k == 3);
    let mut worst: f64 = 0.0;
    for y in 0..t.height {
        for x in 0..t.width {
            let a = t.get(x, y);
            for (nx, ny) in [((x + 1) % t.width, y), (x, (y + 1) % t.height)] {
                let b = t.get(nx, ny);
                for k in 0..3 {
                    worst = worst.max((d(a[k], k) - d(b[k], k)).abs());
                }
            }
        }
    }
    worst
}

fn texels_of(s: &Scene, name: &str) -> Arc<Texels> {
    s.objects
        .iter()
        .find_map(|o| o.textures.get(name).and_then(|t| t.texels.clone()))
        .expect("a loaded texture")
}

fn set(s: &Scene, name: &str, f: impl Fn(&mut glaze_scene::ObjectTexture)) -> Scene {
    let mut s = s.clone();
    for o in &mut s.objects {
        if let Some(t) = o.textures.get_mut(name) {
            f(t);
        }
    }
    s
}

/// `s` with the filter of every object's texture `name` replaced.
fn with_filter(s: &Scene, name: &str, filter: Filter) -> Scene {
    set(s, name, |t| t.sampling.filter = filter)
}

/// Nearest magnification: every pixel of the image is the checker's
/// texel under it, within the device's sRGB decode.
#[test]
fn nearest_magnification_matches_the_reference_texel_for_texel() {
    let mut p = project();
    let s = scene(&mut p, "gpu/texture-magnified.toml");
    let reference = glaze_reference::render(&s, &p.materials).unwrap();
    // Both colours of the checker are on screen, and nothing else.
    let distinct: std::collections::BTreeSet<[u64; 3]> = reference
        .pixels
        .iter()
        .map(|c| c.to_array().map(|x| (x * 1e6) as u64))
        .collect();
    assert_eq!(distinct.len(), 2, "{distinct:?}");
    for backend in [Backend::Vulkan, Backend::Gl] {
        let c = compare_with(&p, &s, backend, &|_, _| false, SRGB_DECODE);
        assert_eq!(c.compared, 160 * 160, "{backend}");
        eprintln!(
            "nearest {backend}: {} pixels, worst used {:.0}% of the tolerance",
            c.compared,
            c.worst * 100.0
        );
    }
}

/// Bilinear magnification, of the sRGB checker and of the same codes read
/// as linear data: within the decode and weight bounds above, which
/// follow from the driver, not from the comparison.
#[test]
fn bilinear_magnification_matches_the_reference_within_the_weights_precision() {
    let mut p = project();
    let base = with_filter(
        &scene(&mut p, "gpu/texture-magnified.toml"),
        "albedo",
        Filter::Bilinear,
    );
    let texels = texels_of(&base, "albedo");
    for space in [ColorSpace::Srgb, ColorSpace::Linear] {
        let s = set(&base, "albedo", |t| t.color_space = space);
        let decode = if space == ColorSpace::Srgb {
            SRGB_DECODE
        } else {
            0.0
        };
        let abs = decode + bilinear_bound(contrast(&texels, space));
        for backend in [Backend::Vulkan, Backend::Gl] {
            let c = compare_with(&p, &s, backend, &|_, _| false, abs);
            assert_eq!(c.compared, 160 * 160, "{backend}");
            eprintln!(
                "bilinear {space:?} {backend}: tolerance {abs:.2e}, worst used {:.0}% of it at {:?}",
                c.worst * 100.0,
                c.worst_at
            );
        }
    }
}

/// The device's sRGB decode, code by code: each of the 256 codes read
/// through an `Rgba8UnormSrgb` texture (nearest, 10 pixels a texel)
/// against the exact IEC 61966-2-1 inverse, within `SRGB_DECODE`; and
/// the same codes through `color_space = "linear"` exactly code / 255.
#[test]
fn srgb_decoding_per_code_is_within_the_stated_bound() {
    let mut p = project();
    let srgb = scene(&mut p, "gpu/texture-codes.toml");
    let linear = set(&srgb, "albedo", |t| t.color_space = ColorSpace::Linear);
    for backend in [Backend::Vulkan, Backend::Gl] {
        for (s, space, bound) in [(&srgb, "srgb", SRGB_DECODE), (&linear, "linear", 1e-6)] {
            let gpu = glaze_runtime::Gpu::new(Some(backend)).unwrap();
            let (img, _) = glaze_render::Renderer::new(gpu, p.clone())
                .render(s)
                .unwrap();
            let mut worst: (f64, u32) = (0.0, 0);
            for code in 0..256u32 {
                let (x, y) = ((code % 16) * 10 + 5, (code / 16) * 10 + 5);
                let got = f64::from(img.get(x, y)[0]);
                let c = f64::from(code) / 255.0;
                let want = if space == "srgb" {
                    glaze_material::srgb::decode(c)
                } else {
                    c
                };
                let err = (got - want).abs();
                if err > worst.0 {
                    worst = (err, code);
                }
            }
            eprintln!(
                "{backend} {space}: worst decode error {:.3e} at code {}",
                worst.0, worst.1
            );
            assert!(
                worst.0 <= bound,
                "{backend} {space}: {:.3e} at code {}",
                worst.0,
                worst.1
            );
        }
    }
}

/// lambert-texture and lambert-normal-map, lit by two lights: with a
/// nearest normal map the frame math (tangents through the model,
/// Gram-Schmidt, the map's decode) matches to the albedo's sRGB decode
/// times the light; with a bilinear one, to what lavapipe's weights make
/// of the map's steepest step (the bound below, derived per texel).
#[test]
fn textured_lambert_and_normal_maps_match_the_reference() {
    let mut p = project();
    let s = scene(&mut p, "gpu/texture-lit.toml");
    let reference = glaze_reference::render(&s, &p.materials).unwrap();
    let lit = reference.object.iter().filter(|o| o.is_some()).count();
    assert!(lit > 15000, "{lit} pixels show an object");
    // Light reaching a point: at most the sum of the lights' colours.
    let light: f64 = s
        .lights
        .iter()
        .map(|l| l.values["color"].iter().cloned().fold(0.0, f64::max))
        .sum();
    let nearest = with_filter(&s, "normal_map", Filter::Nearest);
    // Bilinear: a map texel off by e (linear) moves m = 2 texel − 1 by 2e
    // per component, the xy by the strength (1.5 at most here); the unit
    // normal by at most √3 of that; the shade by that times the light.
    let e = bilinear_bound(contrast(&texels_of(&s, "normal_map"), ColorSpace::Linear));
    let bilinear_abs = SRGB_DECODE * light + 3f64.sqrt() * 2.0 * e * 1.5 * light;
    for backend in [Backend::Vulkan, Backend::Gl] {
        for (scene, what, abs) in [
            (&nearest, "nearest normals", SRGB_DECODE * light),
            (&s, "bilinear normals", bilinear_abs),
        ] {
            let c = compare_with(&p, scene, backend, &|_, _| false, abs);
            assert!(
                c.compared > lit * 9 / 10,
                "{what} {backend}: compared {}",
                c.compared
            );
            eprintln!(
                "{what} {backend}: {} pixels, tolerance {abs:.2e}, worst used {:.0}% of it at {:?}",
                c.compared,
                c.worst * 100.0,
                c.worst_at
            );
        }
    }
}

/// Each light lights the textured objects, and the normal map changes the
/// picture: darkening a light or flattening the map (strength 0, a flat
/// texel) changes many pixels by more than the tolerance.
#[test]
fn each_light_and_the_normal_map_contribute() {
    let mut p = project();
    let s = with_filter(
        &scene(&mut p, "gpu/texture-lit.toml"),
        "normal_map",
        Filter::Nearest,
    );
    let render = |s: &Scene| {
        let gpu = glaze_runtime::Gpu::new(Some(Backend::Vulkan)).unwrap();
        glaze_render::Renderer::new(gpu, p.clone())
            .render(s)
            .unwrap()
            .0
            .pixels
    };
    let all = render(&s);
    let changed = |other: &Scene| {
        let b = render(other);
        all.iter()
            .zip(&b)
            .filter(|(x, y)| (0..3).any(|c| (x[c] - y[c]).abs() > 1e-2))
            .count()
    };
    for i in 0..s.lights.len() {
        let mut dark = s.clone();
        dark.lights[i].values.insert("color".into(), vec![0.0; 3]);
        let n = changed(&dark);
        assert!(n > 1000, "light {i} changes {n} pixels");
    }
    let flat = set(&s, "normal_map", |t| {
        t.texels = Some(Arc::new(Texels::constant(
            [0.5, 0.5, 1.0, 1.0],
            ColorSpace::Linear,
        )))
    });
    let n = changed(&flat);
    assert!(n > 1000, "the normal map changes {n} pixels");
}

/// Hard cases: a 1×1 texture (a constant), a non-power-of-two 3×5 image
/// under every address mode, and a normal map of zero texels (m = −1 in
/// every component) at strength 0: defined, finite and matching the
/// reference on both backends.
#[test]
fn one_texel_non_power_of_two_and_degenerate_maps_are_defined() {
    let mut p = project();
    let base = scene(&mut p, "gpu/texture-magnified.toml");
    let one = set(&base, "albedo", |t| {
        t.texels = Some(Arc::new(Texels::constant(
            [0.25, 0.5, 0.75, 1.0],
            ColorSpace::Srgb,
        )))
    });
    let npot = Texels {
        width: 3,
        height: 5,
        rgba: (0..15u32)
            .map(|i| [i * 17, 255 - i * 17, (i * 40) % 255, 255].map(|c| c as u8))
            .collect(),
    };
    let npot = Arc::new(npot);
    for backend in [Backend::Vulkan, Backend::Gl] {
        let c = compare_with(&p, &one, backend, &|_, _| false, SRGB_DECODE);
        assert_eq!(c.compared, 160 * 160, "1x1 {backend}");
        for address in [
            glaze_material::Address::Repeat,
            glaze_material::Address::Clamp,
            glaze_material::Address::Mirror,
        ] {
            for filter in [Filter::Nearest, Filter::Bilinear] {
                let s = set(&base, "albedo", |t| {
                    t.texels = Some(npot.clone());
                    t.sampling.address = address;
                    t.sampling.filter = filter;
                });
                let abs = SRGB_DECODE
                    + if filter == Filter::Bilinear {
                        bilinear_bound(contrast(&npot, ColorSpace::Srgb))
                    } else {
                        0.0
                    };
                // 3 × 5 texels over 160 pixels: nearest edges fall inside
                // pixels; those within 1e-3 texel of an edge are skipped.
                let edge = |x: u32, y: u32| {
                    let near = |px: u32, n: f64| {
                        let t = (f64::from(px) + 0.5) / 160.0 * n;
                        (t - t.round()).abs() < 1e-3
                    };
                    filter == Filter::Nearest && (near(x, 3.0) || near(y, 5.0))
                };
                let c = compare_with(&p, &s, backend, &edge, abs);
                assert!(
                    c.compared > 25000,
                    "3x5 {address:?} {filter:?} {backend}: {}",
                    c.compared
                );
            }
        }
    }
    let mut flat = scene(&mut p, "gpu/texture-lit.toml");
    flat = set(&flat, "normal_map", |t| {
        t.texels = Some(Arc::new(Texels::constant(
            [0.0, 0.0, 0.0, 1.0],
            ColorSpace::Linear,
        )));
        t.sampling.filter = Filter::Nearest;
    });
    for o in &mut flat.objects {
        if o.params.contains_key("normal_strength") || o.textures.contains_key("normal_map") {
            o.params.insert("normal_strength".into(), vec![0.0]);
        }
    }
    for backend in [Backend::Vulkan, Backend::Gl] {
        let light = 1.5;
        let c = compare_with(&p, &flat, backend, &|_, _| false, SRGB_DECODE * light);
        assert!(c.compared > 15000, "zero map {backend}: {}", c.compared);
    }
}

/// A glTF file made for the tests (tests/scenes/models/make_quads.py:
/// TRS, matrix and mirrored nodes; generated and given tangents;
/// normalized integer uvs; flat generated normals; a sparse accessor),
/// normal-mapped, matches the reference, which traces the same loaded
/// triangles, on both backends.
#[test]
fn a_gltf_mesh_renders_and_matches_the_reference() {
    let mut p = project();
    let s = scene(&mut p, "models/quads.toml");
    let reference = glaze_reference::render(&s, &p.materials).unwrap();
    let lit = reference.object.iter().filter(|o| o.is_some()).count();
    assert!(lit > 15000, "{lit} pixels show the mesh");
    let light: f64 = s
        .lights
        .iter()
        .map(|l| l.values["color"].iter().cloned().fold(0.0, f64::max))
        .sum();
    for backend in [Backend::Vulkan, Backend::Gl] {
        let c = compare_with(&p, &s, backend, &|_, _| false, SRGB_DECODE * light);
        assert!(
            c.compared > lit * 9 / 10,
            "{backend}: compared {}",
            c.compared
        );
        eprintln!(
            "quads.gltf {backend}: {} pixels, worst used {:.0}% of the tolerance",
            c.compared,
            c.worst * 100.0
        );
    }
}

/// UVs far from the origin: the magnified checker (nearest, repeat) on a
/// plane whose uvs are offset by a whole number of repeats, read as a
/// mesh the scene brings. Offsets of 1e3 keep 14 bits below the uv unit:
/// every pixel matches. At 1e6, f32 holds uv in steps of 2⁻⁴ — half a
/// texel of the 8-texel checker — so the interpolated uv is off by up to
/// a quarter texel: some pixels read the neighbouring texel (measured and
/// printed), none reads anything but a texel of the image, none is NaN.
#[test]
fn uvs_far_from_the_origin_lose_precision_as_f32_says() {
    let mut p = project();
    let base = scene(&mut p, "gpu/texture-magnified.toml");
    let reference_of = |offset: f64| {
        let mut s = base.clone();
        let mut mesh = glaze_scene::Mesh::build(glaze_scene::MeshKind::Plane);
        for uv in &mut mesh.uvs {
            uv[0] = (f64::from(uv[0]) + offset) as f32;
            uv[1] = (f64::from(uv[1]) + offset) as f32;
        }
        let o = &mut s.objects[0];
        o.mesh = glaze_scene::MeshKind::File;
        o.file_mesh = Some(glaze_scene::FileMesh {
            path: format!("plane-uv-{offset}.gltf"),
            from: o.loc.file,
            loc: o.loc.clone(),
            mesh: Some(Arc::new(mesh)),
        });
        s
    };
    let checker = texels_of(&base, "albedo");
    let colours: Vec<[f64; 3]> = checker
        .rgba
        .iter()
        .map(|c| std::array::from_fn(|k| glaze_material::srgb::decode(f64::from(c[k]) / 255.0)))
        .collect();
    for backend in [Backend::Vulkan, Backend::Gl] {
        let near = reference_of(1000.0);
        let c = compare_with(&p, &near, backend, &|_, _| false, SRGB_DECODE);
        assert_eq!(c.compared, 160 * 160, "1e3 {backend}");
        let far = reference_of(1_000_000.0);
        let reference = glaze_reference::render(&far, &p.materials).unwrap();
        let gpu = glaze_runtime::Gpu::new(Some(backend)).unwrap();
        let (img, _) = glaze_render::Renderer::new(gpu, p.clone())
            .render(&far)
            .unwrap();
        let mut wrong = 0;
        for (i, px) in img.pixels.iter().enumerate() {
            assert!(px.iter().all(|v| v.is_finite()), "{backend}: pixel {i}");
            let is = |c: &[f64; 3]| (0..3).all(|k| (f64::from(px[k]) - c[k]).abs() <= SRGB_DECODE);
            assert!(
                colours.iter().any(is),
                "{backend}: pixel {i} = {px:?}, no texel's colour"
            );
            if !is(&reference.pixels[i].to_array()) {
                wrong += 1;
            }
        }
        eprintln!(
            "uv offset 1e6 {backend}: {wrong} of {} pixels read a neighbouring texel ({:.1}%)",
            img.pixels.len(),
            100.0 * wrong as f64 / img.pixels.len() as f64
        );
        assert!(wrong < img.pixels.len() / 2, "{backend}: {wrong}");
    }
}

/// A degenerate UV triangle: every uv of the plane the same point, its
/// tangents zero (what a mesh with no uv area gives): the tangent frame
/// falls back to its defined basis around n, on the GPU as in the
/// reference, and the normal-mapped shade matches, finite, on both
/// backends.
#[test]
fn a_degenerate_uv_triangle_gets_the_defined_tangent_frame() {
    let mut p = project();
    let lit = with_filter(
        &scene(&mut p, "gpu/texture-lit.toml"),
        "normal_map",
        Filter::Nearest,
    );
    let mut s = lit.clone();
    s.objects
        .retain(|o| o.mesh == glaze_scene::MeshKind::Plane && o.material == "lambert-normal-map");
    assert_eq!(s.objects.len(), 1);
    let mut mesh = glaze_scene::Mesh::build(glaze_scene::MeshKind::Plane);
    for uv in &mut mesh.uvs {
        *uv = [0.3, 0.3];
    }
    for t in &mut mesh.tangents {
        *t = [0.0; 4];
    }
    let o = &mut s.objects[0];
    o.mesh = glaze_scene::MeshKind::File;
    o.file_mesh = Some(glaze_scene::FileMesh {
        path: "degenerate-uvs.gltf".into(),
        from: o.loc.file,
        loc: o.loc.clone(),
        mesh: Some(Arc::new(mesh)),
    });
    let light: f64 = s
        .lights
        .iter()
        .map(|l| l.values["color"].iter().cloned().fold(0.0, f64::max))
        .sum();
    let reference = glaze_reference::render(&s, &p.materials).unwrap();
    let shown = reference.object.iter().filter(|o| o.is_some()).count();
    assert!(shown > 3000, "{shown}");
    for backend in [Backend::Vulkan, Backend::Gl] {
        let c = compare_with(&p, &s, backend, &|_, _| false, SRGB_DECODE * light);
        assert!(c.compared > shown * 9 / 10, "{backend}: {}", c.compared);
    }
}

/// A texture as wide as the device allows samples like any other, and
/// one texel wider is the device's `Limit` error naming the texture —
/// refused before anything is allocated.
#[test]
fn a_texture_at_the_device_limit_draws_and_one_past_it_is_refused() {
    let mut p = project();
    let base = scene(&mut p, "gpu/texture-magnified.toml");
    for backend in [Backend::Vulkan, Backend::Gl] {
        let gpu = glaze_runtime::Gpu::new(Some(backend)).unwrap();
        let limit = gpu.limits.max_texture_dimension_2d;
        drop(gpu);
        // A gradient row: texel i holds code i mod 256.
        let wide = |w: u32| Texels {
            width: w,
            height: 1,
            rgba: (0..w).map(|i| [(i % 256) as u8, 128, 64, 255]).collect(),
        };
        let at = set(&base, "albedo", |t| t.texels = Some(Arc::new(wide(limit))));
        // Nearest texel edges fall inside pixels: skip those within 1e-2
        // texel of one (f32's uv step there is 1e-3 texel).
        let edge = |x: u32, _: u32| {
            let t = (f64::from(x) + 0.5) / 160.0 * f64::from(limit);
            (t - t.round()).abs() < 1e-2
        };
        let c = compare_with(&p, &at, backend, &edge, SRGB_DECODE);
        // At 16384 texels every fifth pixel centre falls on a texel edge.
        assert!(
            c.compared >= 160 * 160 * 4 / 5,
            "{limit} wide on {backend}: {}",
            c.compared
        );
        let past = set(&base, "albedo", |t| {
            t.texels = Some(Arc::new(wide(limit + 1)))
        });
        let gpu = glaze_runtime::Gpu::new(Some(backend)).unwrap();
        let e = glaze_render::Renderer::new(gpu, p.clone())
            .render(&past)
            .unwrap_err();
        let text = e.to_string();
        assert!(
            text.contains("max_texture_dimension_2d") && text.contains(&(limit + 1).to_string()),
            "{backend}: {text}"
        );
        eprintln!(
            "{backend}: {limit} texels wide draws; {} is refused: {text}",
            limit + 1
        );
    }
}
