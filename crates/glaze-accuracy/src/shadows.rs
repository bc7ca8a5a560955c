//! The shadow families: each shadow method against shadow rays traced in
//! f64 (`glaze_reference::render_shadow_truth`), with the whole frame's
//! time (shadow passes included) and the maps' memory.
//!
//! - `shadows-hard`: the hard shadow of a point-sized spot light (one
//!   shadow ray), by map size (aliasing) and filter;
//! - `shadows-soft`: the soft shadow of a spot light 0.3 wide (64 rays
//!   over its disk): hard and PCF maps against PCSS;
//! - `shadows-bias`: the hard shadow by bias — acne below, peter-panning
//!   above — with the pixels each artefact costs;
//! - `shadows-area`: a disk light 0.6 wide (its closed form) against its
//!   definition with a shadow ray to every element.

use std::collections::BTreeMap;

use glaze_compile::Project;
use glaze_reference::ReferenceImage;
use glaze_render::{LinearImage, Renderer};
use glaze_runtime::MaterialsOptions;
use glaze_scene::Scene;

use crate::families::{entry, finish, header, parse};
use crate::{Entry, Options, Progress, Run};

/// One choice: its label, its `[[light]]` shadow fields.
struct Choice {
    label: String,
    params: BTreeMap<String, String>,
    scene: Scene,
}

pub(crate) struct ShadowScenes {
    hard: Vec<Choice>,
    soft: Vec<Choice>,
    bias: Vec<Choice>,
    area: Vec<Choice>,
    /// Rays per side over the light for the soft truth.
    rays: u32,
}

const SPOT: &str = "[[light]]\ntype = \"spot\"\nposition = [0.3, -0.4, 1.8]\ndirection = [-0.15, 0.2, -1.0]\numbra_degrees = 45.0\npenumbra_degrees = 38.0\ncolor = [2.0, 1.8, 1.5]\nr0 = 1.5\n";
const DISK: &str = "[[light]]\ntype = \"disk\"\nposition = [0.2, -0.3, 1.5]\nnormal = [-0.1, 0.2, -1.0]\nradius = 0.3\ncolor = [2.0, 1.8, 1.5]\nr0 = 1.5\nevaluation = \"polygon\"\n";

fn scene_text(w: u32, h: u32, light: &str, shadow: &str) -> String {
    header(w, h, 2.4).replace("position = [0.0, 0.0, 2.4]", "position = [0.0, -1.6, 2.4]")
        + "[[object]]\nmesh = \"plane\"\nmaterial = \"lambert\"\nscale = [1.6, 1.6, 1.0]\n\n\
         [[object]]\nmesh = \"sphere\"\nmaterial = \"lambert\"\ntranslate = [-0.35, 0.1, 0.35]\nscale = [0.25, 0.25, 0.25]\n\n\
         [[object]]\nmesh = \"cube\"\nmaterial = \"lambert\"\ntranslate = [0.45, 0.25, 0.2]\nscale = [0.15, 0.15, 0.2]\n\n"
        + light
        + shadow
}

impl ShadowScenes {
    pub fn new(p: &mut Project, opts: Options<'_>) -> Result<Self, String> {
        let (w, h) = opts.size();
        let mut make_with =
            |light: &str, label: &str, fields: &[(&str, String)]| -> Result<Choice, String> {
                let mut s = String::new();
                let mut params = BTreeMap::new();
                for (k, v) in fields {
                    s += &format!("{k} = {v}\n");
                    if *k != "shadows" {
                        params.insert(k.to_string(), v.trim_matches('"').to_string());
                    }
                }
                Ok(Choice {
                    label: label.into(),
                    params,
                    scene: parse(
                        p,
                        &format!("shadow-{label}.toml"),
                        scene_text(w, h, light, &s),
                    )?,
                })
            };
        let mut make = |label: &str, fields: &[(&str, String)]| make_with(SPOT, label, fields);
        let q = |s: &str| format!("\"{s}\"");
        let mut hard = Vec::new();
        for size in [64u32, 256, 1024] {
            hard.push(make(
                &format!("hard {size}"),
                &[
                    ("shadows", q("hard")),
                    ("shadow_map_size", size.to_string()),
                    ("shadow_bias", "0.02".into()),
                ],
            )?);
        }
        for k in [1u32, 2] {
            hard.push(make(
                &format!("pcf {k} (256)"),
                &[
                    ("shadows", q("pcf")),
                    ("shadow_map_size", "256".into()),
                    ("shadow_kernel", k.to_string()),
                    ("shadow_bias", "0.03".into()),
                ],
            )?);
        }
        let mut soft = Vec::new();
        soft.push(make(
            "hard (256)",
            &[
                ("shadows", q("hard")),
                ("shadow_map_size", "256".into()),
                ("shadow_bias", "0.02".into()),
                ("light_size", "0.3".into()),
            ],
        )?);
        for k in [1u32, 2, 4] {
            soft.push(make(
                &format!("pcf {k} (256)"),
                &[
                    ("shadows", q("pcf")),
                    ("shadow_map_size", "256".into()),
                    ("shadow_kernel", k.to_string()),
                    ("shadow_bias", "0.03".into()),
                    ("light_size", "0.3".into()),
                ],
            )?);
        }
        for k in [4u32, 8] {
            soft.push(make(
                &format!("pcss {k} (256)"),
                &[
                    ("shadows", q("pcss")),
                    ("shadow_map_size", "256".into()),
                    ("shadow_kernel", k.to_string()),
                    ("shadow_bias", "0.03".into()),
                    ("light_size", "0.3".into()),
                ],
            )?);
        }
        let mut bias = Vec::new();
        for b in ["0", "0.002", "0.01", "0.03", "0.1", "0.3"] {
            bias.push(make(
                &format!("bias {b}"),
                &[
                    ("shadows", q("hard")),
                    ("shadow_map_size", "256".into()),
                    ("shadow_bias", b.into()),
                ],
            )?);
        }
        let mut area = Vec::new();
        for (label, method, size, k) in [
            ("hard 256", "hard", 256u32, 1u32),
            ("pcf 2 (256)", "pcf", 256, 2),
            ("pcss 4 (256)", "pcss", 256, 4),
            ("pcss 8 (256)", "pcss", 256, 8),
            ("hard 1024", "hard", 1024, 1),
            ("pcss 8 (1024)", "pcss", 1024, 8),
        ] {
            area.push(make_with(
                DISK,
                &format!("disk {label}"),
                &[
                    ("shadows", q(method)),
                    ("shadow_map_size", size.to_string()),
                    ("shadow_kernel", k.to_string()),
                    ("shadow_bias", "0.03".into()),
                    ("light_size", "0.6".into()),
                ],
            )?);
        }
        Ok(Self {
            hard,
            soft,
            bias,
            area,
            rays: if opts.quick { 3 } else { 8 },
        })
    }
}

/// Mean and max absolute error over the comparable object pixels, the
/// pixels darker and lighter than the truth by more than 0.05, and the
/// mean error over the `penumbra` pixels (where the soft truth differs
/// from the hard one).
fn errors(
    img: &LinearImage,
    truth: &ReferenceImage,
    penumbra: &[bool],
) -> ((f64, f64, usize), f64, f64, (f64, usize)) {
    let (mut sum, mut max, mut n, mut dark, mut light) = (0.0, 0.0f64, 0usize, 0usize, 0usize);
    let (mut psum, mut pn) = (0.0, 0usize);
    for (i, px) in img.pixels.iter().enumerate() {
        if !truth.comparable[i] || truth.object[i].is_none() {
            continue;
        }
        let t = truth.pixels[i].to_array();
        let d: Vec<f64> = (0..3).map(|c| px[c] as f64 - t[c]).collect();
        let e = d.iter().map(|x| x.abs()).fold(0.0, f64::max);
        let mean_d = d.iter().sum::<f64>() / 3.0;
        if mean_d < -0.05 {
            dark += 1;
        } else if mean_d > 0.05 {
            light += 1;
        }
        sum += e;
        max = max.max(e);
        n += 1;
        if penumbra.get(i).copied().unwrap_or(false) {
            psum += e;
            pn += 1;
        }
    }
    (
        (sum / n.max(1) as f64, max, n),
        dark as f64,
        light as f64,
        (psum / pn.max(1) as f64, pn),
    )
}

/// Pixels where the soft truth and the hard one differ by more than 0.01.
fn penumbra(hard: &ReferenceImage, soft: &ReferenceImage) -> Vec<bool> {
    hard.pixels
        .iter()
        .zip(&soft.pixels)
        .map(|(a, b)| (*a - *b).abs().max_element() > 0.01)
        .collect()
}

/// Median whole-frame time (shadow passes included) over the run's frames.
fn frame_ms(run: &Run<'_>, r: &mut Renderer, s: &Scene) -> Result<Option<f64>, String> {
    let mut t = Vec::new();
    for k in 0..run.opts.warmup() + run.opts.frames() {
        let (_, f) = r.render(s).map_err(|e| e.to_string())?;
        if k >= run.opts.warmup()
            && let Some(ns) = f.frame_ns
        {
            t.push(ns / 1e6);
        }
    }
    t.sort_by(f64::total_cmp);
    Ok(t.get(t.len() / 2).copied())
}

fn family(
    run: &Run<'_>,
    name: &str,
    metric: &str,
    choices: &[Choice],
    truth: &ReferenceImage,
    penumbra: &[bool],
    progress: &mut dyn Progress,
) -> Result<Vec<Entry>, String> {
    let mut r = run.renderer(MaterialsOptions::default())?;
    let mut entries = Vec::new();
    for c in choices {
        let (img, report) = r.render(&c.scene).map_err(|e| e.to_string())?;
        let (err, dark, light, (pen, pen_n)) = errors(&img, truth, penumbra);
        let mut e = entry(name, &c.label, metric, err);
        e.extra.insert("penumbra_mean_error".into(), pen);
        e.extra.insert("penumbra_pixels".into(), pen_n as f64);
        e.params = c.params.clone();
        e.extra.insert("darker_pixels".into(), dark);
        e.extra.insert("lighter_pixels".into(), light);
        let bytes: u64 = report
            .targets
            .iter()
            .filter(|t| t.name.starts_with("shadow") || t.name == "glaze_shadows")
            .map(|t| t.bytes)
            .sum();
        e.extra.insert("shadow_kib".into(), (bytes / 1024) as f64);
        e.timed = "whole frame".into();
        e.time_ms = frame_ms(run, &mut r, &c.scene)?;
        entries.push(e);
        progress.step(&format!("{name} {}", c.label));
    }
    let repeat = frame_ms(run, &mut r, &choices[0].scene)?;
    Ok(finish(entries, repeat))
}

pub(crate) fn shadows(
    run: &Run<'_>,
    scenes: &ShadowScenes,
    progress: &mut dyn Progress,
) -> Result<Vec<Entry>, String> {
    progress.start(
        "shadows",
        scenes.hard.len() + scenes.soft.len() + scenes.bias.len() + scenes.area.len() + 3,
    );
    let materials = &run.project.materials;
    let hard_truth = glaze_reference::render_shadow_truth(&scenes.hard[0].scene, materials, 1)
        .map_err(|e| e.to_string())?;
    let soft_truth =
        glaze_reference::render_shadow_truth(&scenes.soft[0].scene, materials, scenes.rays)
            .map_err(|e| e.to_string())?;
    let soft_hard = glaze_reference::render_shadow_truth(&scenes.soft[0].scene, materials, 1)
        .map_err(|e| e.to_string())?;
    let pen = penumbra(&soft_hard, &soft_truth);
    progress.step("the traced truths");
    let mut out = family(
        run,
        "shadows-hard",
        "absolute error against one shadow ray per pixel (a point-sized light)",
        &scenes.hard,
        &hard_truth,
        &pen,
        progress,
    )?;
    out.extend(family(
        run,
        "shadows-soft",
        &format!(
            "absolute error against {0}×{0} shadow rays over the spot's disk 0.3 wide",
            scenes.rays
        ),
        &scenes.soft,
        &soft_truth,
        &pen,
        progress,
    )?);
    out.extend(family(
        run,
        "shadows-bias",
        "absolute error against one shadow ray per pixel; darker: acne or false shadow, lighter: light leaking past the occluder's foot",
        &scenes.bias,
        &hard_truth,
        &pen,
        progress,
    )?);
    let area_truth =
        glaze_reference::render_shadow_truth(&scenes.area[0].scene, materials, scenes.rays)
            .map_err(|e| e.to_string())?;
    // The disk's penumbra: pixels that see part of it (a single light on
    // a Lambert surface, so the shade's ratio to the unshadowed one is the
    // visible fraction).
    let mut unshadowed = scenes.area[0].scene.clone();
    for l in &mut unshadowed.lights {
        l.shadow = None;
    }
    let open = glaze_reference::render(&unshadowed, materials).map_err(|e| e.to_string())?;
    let area_pen: Vec<bool> = area_truth
        .pixels
        .iter()
        .zip(&open.pixels)
        .map(|(t, o)| {
            let f = t.x / o.x.max(1e-9);
            o.x > 1e-3 && f > 0.02 && f < 0.98
        })
        .collect();
    progress.step("the disk's traced truth");
    out.extend(family(
        run,
        "shadows-area",
        &format!(
            "absolute error against the disk's definition with a shadow ray to each of its {0}×{0} elements",
            2 * scenes.rays
        ),
        &scenes.area,
        &area_truth,
        &area_pen,
        progress,
    )?);
    progress.step("done");
    Ok(out)
}
