//! The `texture` family: texture filtering priced (Real-Time Rendering
//! ch. 6). A checkerboard (sRGB, 8-texel squares) and a zone plate
//! (linear data, rings up to the texel Nyquist limit), 256² each, shown
//! by `unlit-texture` on a plane receding towards the horizon and on a
//! plane magnified 16× (a texel 16 pixels wide), through every filter —
//! nearest, bilinear, trilinear, anisotropic 2/4/8/16 — and the filters
//! under screen antialiasing (SSAA shades every sample, so its texture
//! derivatives are a sample's; MSAA shades once a pixel). The truth: the
//! texture, its texels as constant squares, integrated over each pixel's
//! footprint (the reference reading nearest texels at 16 × 16 stratified
//! samples a pixel, in f64, linear). Beside error and time: the texture
//! memory each filter allocates (level 0 alone, or its mip chain).

use std::collections::BTreeMap;
use std::sync::Arc;

use glaze_compile::Project;
use glaze_material::{ColorSpace, Filter};
use glaze_runtime::MaterialsOptions;
use glaze_scene::Scene;
use glaze_texture::Texels;

use crate::families::{header, parse};
use crate::{Crop, Entry, Options, Progress, Run};

/// Each choice: name, filter, anisotropy, and the `[output.antialias]`
/// fields it renders with ("" for one sample a pixel).
const CHOICES: [(&str, Filter, u8, &str); 10] = [
    ("nearest", Filter::Nearest, 1, ""),
    ("bilinear", Filter::Bilinear, 1, ""),
    ("trilinear", Filter::Trilinear, 1, ""),
    ("anisotropic 2", Filter::Anisotropic, 2, ""),
    ("anisotropic 4", Filter::Anisotropic, 4, ""),
    ("anisotropic 8", Filter::Anisotropic, 8, ""),
    ("anisotropic 16", Filter::Anisotropic, 16, ""),
    (
        "nearest + ssaa 4",
        Filter::Nearest,
        1,
        "method = \"ssaa\"\nsamples = 4\n",
    ),
    (
        "trilinear + ssaa 4",
        Filter::Trilinear,
        1,
        "method = \"ssaa\"\nsamples = 4\n",
    ),
    (
        "trilinear + msaa 4",
        Filter::Trilinear,
        1,
        "method = \"msaa\"\nsamples = 4\n",
    ),
];

/// The images: a checker of 8-texel squares and a zone plate whose local
/// frequency k r / π reaches half a cycle a texel at the image's edge.
pub(crate) fn checker() -> Texels {
    let n = 256u32;
    Texels {
        width: n,
        height: n,
        rgba: (0..n * n)
            .map(|i| {
                let (x, y) = (i % n, i / n);
                let c = if ((x / 8) + (y / 8)) % 2 == 0 { 255 } else { 0 };
                [c, c, c, 255]
            })
            .collect(),
    }
}

pub(crate) fn zone_plate() -> Texels {
    let n = 256u32;
    let k = std::f64::consts::PI * 0.5 / 128.0;
    Texels {
        width: n,
        height: n,
        rgba: (0..n * n)
            .map(|i| {
                let (x, y) = (
                    f64::from(i % n) + 0.5 - 128.0,
                    f64::from(i / n) + 0.5 - 128.0,
                );
                let v = 0.5 + 0.5 * (k * (x * x + y * y)).cos();
                let c = (v * 255.0).round() as u8;
                [c, c, c, 255]
            })
            .collect(),
    }
}

/// The two placements: receding to the horizon, and magnified 16×.
fn geometry(w: u32, h: u32, magnified: bool) -> String {
    if magnified {
        // The plane scaled 32: 256 texels over 64 units, 4 a unit; the
        // view h/64 units high (fov 50°) shows h/16 texels in h pixels:
        // 16 pixels a texel. Moved 16 units left, the view is centred on
        // texel column 192, 64 texels from the zone plate's centre, where
        // its rings are 4 texels apart.
        let z = 0.5 / (25f64.to_radians().tan()) * (f64::from(h) / 64.0);
        header(w, h, z)
            + "[[object]]\nmesh = \"plane\"\nmaterial = \"unlit-texture\"\ntranslate = [-16.0, 0.0, 0.0]\nscale = [32.0, 32.0, 1.0]\n"
    } else {
        "[output]\n".to_string()
            + &format!("width = {w}\nheight = {h}\n\n")
            + "[camera]\nposition = [0.0, 0.0, 1.0]\ntarget = [0.0, -0.35, -4.0]\nfov_y_degrees = 50.0\nnear = 0.05\nfar = 200.0\n\n\
               [[object]]\nmesh = \"plane\"\nmaterial = \"unlit-texture\"\ntranslate = [0.0, -0.6, -20.0]\nrotate_degrees = [-90.0, 0.0, 0.0]\nscale = [8.0, 20.0, 1.0]\n"
    }
}

/// The four scenes (placement × image) of one choice.
pub(crate) struct TextureScenes {
    /// (label, scene with no antialiasing, the image).
    base: Vec<(String, Scene, Arc<Texels>, ColorSpace)>,
    /// Per choice, the four scenes as it renders them.
    choices: Vec<(String, Vec<Scene>)>,
    /// Per base scene, each pixel's footprint in texels.
    footprints: Vec<Vec<Option<f64>>>,
    truths_n: u32,
}

fn set_texture(s: &mut Scene, texels: &Arc<Texels>, space: ColorSpace, filter: Filter, aniso: u8) {
    for o in &mut s.objects {
        if let Some(t) = o.textures.get_mut("albedo") {
            t.texels = Some(texels.clone());
            t.color_space = space;
            t.sampling.filter = filter;
            t.sampling.anisotropy = aniso;
        }
    }
}

impl TextureScenes {
    pub fn new(p: &mut Project, opts: Options<'_>) -> Result<Self, String> {
        let (w, h) = opts.size();
        let images = [
            ("checker", Arc::new(checker()), ColorSpace::Srgb),
            ("zone plate", Arc::new(zone_plate()), ColorSpace::Linear),
        ];
        let mut base = Vec::new();
        for (place, magnified) in [("receding", false), ("magnified", true)] {
            for (image, texels, space) in &images {
                let label = format!("{place} {image}");
                let text = geometry(w, h, magnified);
                let s = parse(p, &format!("texture-{place}-{image}.toml"), text)?;
                base.push((label, s, texels.clone(), *space));
            }
        }
        let mut choices = Vec::new();
        for (name, filter, aniso, aa) in CHOICES {
            let mut scenes = Vec::new();
            for (label, _, texels, space) in &base {
                let magnified = label.starts_with("magnified");
                let mut text = geometry(w, h, magnified);
                if !aa.is_empty() {
                    text = text.replacen(
                        "[camera]",
                        &format!("[output.antialias]\n{aa}\n[camera]"),
                        1,
                    );
                }
                let mut s = parse(p, &format!("texture-{name}-{label}.toml"), text)?;
                set_texture(&mut s, texels, *space, filter, aniso);
                scenes.push(s);
            }
            choices.push((name.to_string(), scenes));
        }
        for (_, s, texels, space) in &mut base {
            // The truth reads constant squares.
            set_texture(s, texels, *space, Filter::Nearest, 1);
        }
        let footprints = base.iter().map(|(_, s, t, _)| footprints(s, t)).collect();
        Ok(Self {
            base,
            choices,
            footprints,
            truths_n: if opts.quick { 4 } else { 16 },
        })
    }
}

/// Per pixel of a one-plane scene, the pixel's footprint in texels (the
/// longer of the texel-space steps to the next pixel right and down: the
/// GPU's level-of-detail measure), where the pixel centre's ray meets the
/// plane; `None` where it does not.
fn footprints(s: &Scene, texels: &Texels) -> Vec<Option<f64>> {
    use glam::{DVec3, DVec4};
    let (w, h) = (s.output.width, s.output.height);
    let inv = (s.camera.projection(s.aspect()) * s.camera.view()).inverse();
    let model = s.objects[0].transform;
    let to_local = model.inverse();
    let size = glam::DVec2::new(f64::from(texels.width), f64::from(texels.height));
    let texel_at = |x: f64, y: f64| -> Option<glam::DVec2> {
        let ndc = (2.0 * x / f64::from(w) - 1.0, 1.0 - 2.0 * y / f64::from(h));
        let a = inv * DVec4::new(ndc.0, ndc.1, 0.0, 1.0);
        let b = inv * DVec4::new(ndc.0, ndc.1, 1.0, 1.0);
        let (a, b) = (a.truncate() / a.w, b.truncate() / b.w);
        // In the plane's own space it is z = 0, x and y in [-1, 1].
        let (o, d): (DVec3, DVec3) = (
            to_local.transform_point3(a),
            to_local.transform_vector3(b - a),
        );
        if d.z.abs() < 1e-300 {
            return None;
        }
        let t = -o.z / d.z;
        let p = o + d * t;
        (t > 0.0 && p.x.abs() <= 1.0 && p.y.abs() <= 1.0)
            .then(|| glam::DVec2::new((p.x + 1.0) / 2.0, (1.0 - p.y) / 2.0) * size)
    };
    let mut out = Vec::with_capacity((w * h) as usize);
    for y in 0..h {
        for x in 0..w {
            let (cx, cy) = (f64::from(x) + 0.5, f64::from(y) + 0.5);
            out.push(
                match (
                    texel_at(cx, cy),
                    texel_at(cx + 1.0, cy),
                    texel_at(cx, cy + 1.0),
                ) {
                    (Some(c), Some(r), Some(d)) => Some((r - c).length().max((d - c).length())),
                    _ => None,
                },
            );
        }
    }
    out
}

/// Bytes on the device of `t` under `filter`: level 0, or the chain.
fn memory(t: &Texels, space: ColorSpace, filter: Filter) -> u64 {
    if filter.uses_mips() {
        glaze_texture::mip_chain(t, space)
            .iter()
            .map(Texels::bytes)
            .sum()
    } else {
        t.bytes()
    }
}

pub(crate) fn texture(
    run: &Run<'_>,
    scenes: &TextureScenes,
    progress: &mut dyn Progress,
) -> Result<(Vec<Entry>, Vec<Crop>), String> {
    progress.start("texture", scenes.base.len() + scenes.choices.len() + 1);
    let n = scenes.truths_n;
    let materials = &run.project.materials;
    let mut truths = Vec::new();
    for (label, s, _, _) in &scenes.base {
        truths.push(glaze_reference::truth(s, materials, n).map_err(|e| e.to_string())?);
        progress.step(&format!("the truth of the {label}"));
    }
    let mut r = run.renderer(MaterialsOptions::default())?;
    let mut entries = Vec::new();
    let mut crops = Vec::new();
    for ((name, filter, aniso, aa), (_, scenes_of)) in CHOICES.iter().zip(&scenes.choices) {
        if let Some(samples) = aa
            .contains("msaa")
            .then_some(4)
            .filter(|s| !r.gpu().msaa_counts.contains(s))
        {
            progress.step(&format!("{name}: MSAA {samples} not offered"));
            continue;
        }
        let mut extra = BTreeMap::new();
        // The headline: minified pixels of the receding planes (a texel
        // smaller than a pixel), the textbook's case; the magnified ones
        // and the 16× planes are their own columns.
        let (mut sum, mut max, mut count) = (0.0, 0.0f64, 0usize);
        for (((label, _, texels, space), s), (truth, foot)) in scenes
            .base
            .iter()
            .zip(scenes_of)
            .zip(truths.iter().zip(&scenes.footprints))
        {
            let (img, _) = r.render(s).map_err(|e| e.to_string())?;
            let mut parts: BTreeMap<&str, (f64, usize)> = BTreeMap::new();
            for (i, px) in img.pixels.iter().enumerate() {
                let Some(f) = foot[i] else { continue };
                if truth.object[i].is_none() || truth.edge[i] {
                    continue;
                }
                let e = (0..3)
                    .map(|c| (f64::from(px[c]) - truth.pixels[i][c]).abs())
                    .fold(0.0, f64::max);
                let minified = f > 1.0;
                let part = parts
                    .entry(if minified { "minified" } else { "magnified" })
                    .or_default();
                part.0 += e;
                part.1 += 1;
                if minified && label.starts_with("receding") {
                    sum += e;
                    count += 1;
                    max = max.max(e);
                }
            }
            for (part, (m, k)) in parts {
                if label.starts_with("receding") || part == "magnified" {
                    let name = if label.starts_with("receding") {
                        format!("{label}, {part}: mean")
                    } else {
                        format!("{label}: mean")
                    };
                    extra.insert(name, m / k.max(1) as f64);
                }
            }
            if label == "receding checker" {
                extra.insert(
                    "texture memory (KiB)".into(),
                    memory(texels, *space, *filter) as f64 / 1024.0,
                );
            }
        }
        // The receding checker, the far rows by the horizon.
        let crop_scene = &scenes_of[0];
        let (shown, _) = r.render_display(crop_scene).map_err(|e| e.to_string())?;
        let side = (shown.height / 3).max(8);
        let (x0, y0) = ((shown.width - side) / 2, shown.height * 2 / 5);
        let codes = shown.crop(x0, y0, side, side);
        crops.push(Crop {
            family: "texture".into(),
            choice: (*name).into(),
            width: side,
            height: side,
            codes,
        });
        let timing = &scenes_of[0];
        let mut params = BTreeMap::from([("filter".to_string(), filter.name().to_string())]);
        if *aniso > 1 {
            params.insert("anisotropy".into(), aniso.to_string());
        }
        if !aa.is_empty() {
            params.insert(
                "antialias".into(),
                aa.lines().collect::<Vec<_>>().join(", "),
            );
        }
        extra.insert("pixels".into(), count as f64);
        entries.push(Entry {
            family: "texture".into(),
            choice: (*name).into(),
            params,
            metric: format!(
                "largest channel's absolute error against the texture's constant texels box-filtered over each pixel ({n}x{n} stratified samples a pixel, f64), a 256² checker (sRGB) and zone plate (linear) on a plane receding to the horizon and on one magnified 16×; mean and max over the receding planes' minified interior pixels (footprint above one texel), the other parts in their columns"
            ),
            mean_error: sum / count.max(1) as f64,
            max_error: max,
            extra,
            time_ms: run.median_frame_ms(&mut r, timing)?,
            timed: format!(
                "the whole frame, the receding checker at {}x{}",
                timing.output.width, timing.output.height
            ),
            repeat_ratio: None,
            baseline: false,
        });
        progress.step(name);
    }
    let repeat = run.median_frame_ms(&mut r, &scenes.choices[0].1[0])?;
    progress.step("baseline again");
    Ok((crate::families::finish(entries, repeat), crops))
}
