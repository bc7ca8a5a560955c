//! The families of choices, each measured on one scene in one run.

use std::collections::BTreeMap;

use glaze_compile::{Project, Specialization};
use glaze_reference::{ReferenceImage, encoding as enc};
use glaze_render::LinearImage;
use glaze_runtime::MaterialsOptions;
use glaze_scene::{Scene, SceneContext, parse_scene};

use crate::{Entry, Options, Progress, Run};

/// Every scene the suite renders, parsed once.
pub(crate) struct Scenes {
    capsule: Vec<(String, Scene)>,
    capsule_truth: Scene,
    stages: Vec<(String, Scene)>,
    hoisting: Scene,
    lights: Scene,
    encode_pass: Scene,
}

pub(crate) fn parse(p: &mut Project, name: &str, text: String) -> Result<Scene, String> {
    let file = p.sources.add(name, text);
    let cx = SceneContext {
        materials: &p.materials,
        library: &p.library,
    };
    parse_scene(file, p.sources.text(file), &cx).map_err(|e| {
        let d: Vec<_> = e
            .iter()
            .map(glaze_diag::ToDiagnostic::to_diagnostic)
            .collect();
        p.sources.render(&d)
    })
}

pub(crate) fn header(w: u32, h: u32, z: f64) -> String {
    format!(
        "[output]\nwidth = {w}\nheight = {h}\n\n[camera]\nposition = [0.0, 0.0, {z}]\ntarget = [0.0, 0.0, 0.0]\nfov_y_degrees = 50.0\n\n"
    )
}

impl Scenes {
    pub fn new(p: &mut Project, opts: Options<'_>) -> Result<Self, String> {
        let (w, h) = opts.size();
        let capsule_text = |evaluation: &str| {
            header(w, h, 2.6)
                + "[[object]]\nmesh = \"plane\"\nmaterial = \"lambert\"\nscale = [1.6, 1.2, 1.0]\n\n\
                   [[light]]\ntype = \"capsule\"\nstart = [-0.6, -0.1, 0.25]\nend = [0.6, 0.15, 0.35]\ncolor = [1.0, 0.9, 0.8]\nr0 = 0.3\n"
                + &format!("evaluation = \"{evaluation}\"\n")
        };
        let mut capsule = Vec::new();
        for e in [
            "representative",
            "integrated4",
            "integrated8",
            "integrated",
            "integrated32",
            "segment",
        ] {
            capsule.push((
                e.to_string(),
                parse(p, &format!("capsule-{e}.toml"), capsule_text(e))?,
            ));
        }
        // The truth: the same capsule integrated densely, in f64 only.
        let mut capsule_truth = capsule[0].1.clone();
        capsule_truth.lights[0].samples = Some(1024);
        let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
        let file = |p: &mut Project, rel: &str| -> Result<Scene, String> {
            let text = std::fs::read_to_string(root.join("tests/scenes").join(rel))
                .map_err(|e| format!("{rel}: {e}"))?;
            let mut s = parse(p, rel, text)?;
            s.output.width = w;
            s.output.height = h;
            Ok(s)
        };
        let mut stages = Vec::new();
        for s in ["pixel-true", "pixel-false", "vertex-true", "flat-true"] {
            stages.push((s.to_string(), file(p, &format!("gpu/stage-{s}.toml"))?));
        }
        let hoisting = file(p, "gpu/gooch-tilted-many-lights.toml")?;
        let mut lights_text = header(w, h, 3.0)
            + "[[object]]\nmesh = \"plane\"\nmaterial = \"lambert\"\nscale = [2.0, 1.5, 1.0]\n";
        for i in 0..16 {
            let a = i as f64 * 2.399_963;
            let r = 0.2 + 0.9 * i as f64 / 16.0;
            lights_text += &format!(
                "\n[[light]]\ntype = \"point\"\nposition = [{:.4}, {:.4}, 0.5]\ncolor = [0.08, 0.07, 0.06]\n",
                r * a.cos(),
                r * a.sin()
            );
        }
        let lights = parse(p, "sixteen-lights.toml", lights_text)?;
        let side = if opts.quick { 128 } else { 1024 };
        let encode_pass = parse(p, "encode-pass.toml", header(side, side, 3.0))?;
        Ok(Self {
            capsule,
            capsule_truth,
            stages,
            hoisting,
            lights,
            encode_pass,
        })
    }
}

/// Mean and max error of a GPU image against a truth over the pixels
/// that show an object and are comparable (not on a silhouette); the
/// error of a pixel is its largest channel error, absolute or relative to
/// the truth (floored at 1e-3).
pub(crate) fn image_error(
    gpu: &LinearImage,
    truth: &ReferenceImage,
    relative: bool,
) -> (f64, f64, usize) {
    let (mut sum, mut max, mut n) = (0.0, 0.0f64, 0usize);
    for (i, px) in gpu.pixels.iter().enumerate() {
        if !truth.comparable[i] || truth.object[i].is_none() {
            continue;
        }
        let t = truth.pixels[i].to_array();
        let e = (0..3)
            .map(|c| {
                let d = (px[c] as f64 - t[c]).abs();
                if relative {
                    d / t[c].abs().max(1e-3)
                } else {
                    d
                }
            })
            .fold(0.0, f64::max);
        sum += e;
        max = max.max(e);
        n += 1;
    }
    (sum / n.max(1) as f64, max, n)
}

/// As [`image_error`] (relative), between two f64 images.
pub(crate) fn reference_error(a: &ReferenceImage, truth: &ReferenceImage) -> (f64, f64, usize) {
    let (mut sum, mut max, mut n) = (0.0, 0.0f64, 0usize);
    for (i, px) in a.pixels.iter().enumerate() {
        if !truth.comparable[i] || truth.object[i].is_none() {
            continue;
        }
        let e = (*px - truth.pixels[i])
            .abs()
            .to_array()
            .iter()
            .zip(truth.pixels[i].to_array())
            .map(|(d, t)| d / t.abs().max(1e-3))
            .fold(0.0, f64::max);
        sum += e;
        max = max.max(e);
        n += 1;
    }
    (sum / n.max(1) as f64, max, n)
}

pub(crate) fn entry(
    family: &str,
    choice: &str,
    metric: &str,
    (mean, max, n): (f64, f64, usize),
) -> Entry {
    Entry {
        family: family.into(),
        choice: choice.into(),
        params: BTreeMap::new(),
        metric: metric.into(),
        mean_error: mean,
        max_error: max,
        extra: BTreeMap::from([("pixels".to_string(), n as f64)]),
        time_ms: None,
        timed: "render pass".into(),
        repeat_ratio: None,
        baseline: false,
    }
}

/// Marks the first entry the baseline and records the ratio of its
/// repeated timing.
pub(crate) fn finish(mut entries: Vec<Entry>, repeat: Option<f64>) -> Vec<Entry> {
    if let Some(first) = entries.first_mut() {
        first.baseline = true;
        first.repeat_ratio = match (repeat, first.time_ms) {
            (Some(r), Some(t)) if t > 0.0 => Some(r / t),
            _ => None,
        };
    }
    let ratio = entries.first().and_then(|e| e.repeat_ratio);
    for e in &mut entries {
        e.repeat_ratio = ratio;
    }
    entries
}

pub(crate) fn reference(s: &Scene, run: &Run<'_>) -> Result<ReferenceImage, String> {
    glaze_reference::render(s, &run.project.materials).map_err(|e| e.to_string())
}

pub(crate) fn capsule(
    run: &Run<'_>,
    scenes: &mut Scenes,
    progress: &mut dyn Progress,
) -> Result<Vec<Entry>, String> {
    progress.start("capsule", scenes.capsule.len() + 2);
    let truth = reference(&scenes.capsule_truth, run)?;
    progress.step("the 1024-sample truth");
    let mut r = run.renderer(MaterialsOptions::default())?;
    let mut entries = Vec::new();
    for (choice, s) in &scenes.capsule {
        let (img, _) = r.render(s).map_err(|e| e.to_string())?;
        let mut e = entry(
            "capsule",
            choice,
            "relative error of the lit plane against a 1024-sample f64 integral",
            image_error(&img, &truth, true),
        );
        e.params.insert(
            "samples".into(),
            match (s.lights[0].samples, s.lights[0].evaluation.as_deref()) {
                (Some(n), _) => n.to_string(),
                (None, Some(_)) => "closed form".into(),
                (None, None) => "1 (closest point)".into(),
            },
        );
        e.time_ms = run.median_ms(&mut r, s, false)?;
        entries.push(e);
        progress.step(choice);
    }
    let repeat = run.median_ms(&mut r, &scenes.capsule[0].1, false)?;
    progress.step("baseline again");
    Ok(finish(entries, repeat))
}

pub(crate) fn stage(
    run: &Run<'_>,
    scenes: &mut Scenes,
    progress: &mut dyn Progress,
) -> Result<Vec<Entry>, String> {
    progress.start("stage", scenes.stages.len() + 2);
    // The truth: per pixel, renormalised, in f64.
    let truth = reference(&scenes.stages[0].1, run)?;
    progress.step("the per-pixel truth");
    let mut r = run.renderer(MaterialsOptions::default())?;
    let mut entries = Vec::new();
    for (choice, s) in &scenes.stages {
        let (img, _) = r.render(s).map_err(|e| e.to_string())?;
        let mut e = entry(
            "stage",
            choice,
            "absolute error against the per-pixel, renormalised f64 shade",
            image_error(&img, &truth, false),
        );
        e.time_ms = run.median_ms(&mut r, s, false)?;
        entries.push(e);
        progress.step(choice);
    }
    let repeat = run.median_ms(&mut r, &scenes.stages[0].1, false)?;
    progress.step("baseline again");
    Ok(finish(entries, repeat))
}

pub(crate) fn hoisting(
    run: &Run<'_>,
    scenes: &mut Scenes,
    progress: &mut dyn Progress,
) -> Result<Vec<Entry>, String> {
    progress.start("hoisting", 4);
    let s = &scenes.hoisting;
    let truth = reference(s, run)?;
    progress.step("reference");
    let mut per_pixel = run.renderer(MaterialsOptions {
        hoist: false,
        ..Default::default()
    })?;
    let mut hoisted = run.renderer(MaterialsOptions::default())?;
    let mut entries = Vec::new();
    for (choice, r) in [("per_pixel", &mut per_pixel), ("hoisted", &mut hoisted)] {
        let (img, _) = r.render(s).map_err(|e| e.to_string())?;
        let mut e = entry(
            "hoisting",
            choice,
            "absolute error against the f64 reference (both exact: f32 rounding)",
            image_error(&img, &truth, false),
        );
        e.time_ms = run.median_ms(r, s, false)?;
        entries.push(e);
        progress.step(choice);
    }
    let repeat = run.median_ms(&mut per_pixel, s, false)?;
    progress.step("baseline again");
    Ok(finish(entries, repeat))
}

pub(crate) fn light_count(
    run: &Run<'_>,
    scenes: &mut Scenes,
    progress: &mut dyn Progress,
) -> Result<Vec<Entry>, String> {
    progress.start("light_count", 4);
    let s = &scenes.lights;
    let truth = reference(s, run)?;
    progress.step("reference");
    let mut exact = run.renderer(MaterialsOptions {
        specialize: Specialization::up_to(glaze_compile::MAX_SPECIALIZE_UP_TO),
        ..Default::default()
    })?;
    let mut dynamic = run.renderer(MaterialsOptions {
        specialize: Specialization::up_to(0),
        ..Default::default()
    })?;
    let mut entries = Vec::new();
    for (choice, r) in [("exact", &mut exact), ("dynamic", &mut dynamic)] {
        let (img, _) = r.render(s).map_err(|e| e.to_string())?;
        let mut e = entry(
            "light_count",
            choice,
            "absolute error against the f64 reference at 16 point lights (both exact: f32 rounding)",
            image_error(&img, &truth, false),
        );
        e.params.insert("lights".into(), "16".into());
        e.time_ms = run.median_ms(r, s, false)?;
        entries.push(e);
        progress.step(choice);
    }
    let repeat = run.median_ms(&mut exact, s, false)?;
    progress.step("baseline again");
    Ok(finish(entries, repeat))
}

pub(crate) fn encoding(
    run: &Run<'_>,
    scenes: &mut Scenes,
    progress: &mut dyn Progress,
) -> Result<Vec<Entry>, String> {
    let names: Vec<String> = run.project.library.encodings.keys().cloned().collect();
    // Baseline first: the exact curve.
    let mut order: Vec<String> = names.iter().filter(|n| *n == "srgb").cloned().collect();
    order.extend(names.iter().filter(|n| *n != "srgb").cloned());
    progress.start("encoding", order.len() + 1);
    let inputs = enc::exhaustive_inputs(if run.opts.quick { 4096 } else { 65_536 });
    let exact: Vec<u8> = inputs.iter().map(|x| enc::srgb_code(*x as f64)).collect();
    let mut r = run.renderer(MaterialsOptions::default())?;
    let mut entries = Vec::new();
    let pixels = (scenes.encode_pass.output.width * scenes.encode_pass.output.height) as f64;
    for name in &order {
        let params: Vec<f64> = run.project.library.encodings[name]
            .params
            .iter()
            .map(|p| if p == "gamma" { 2.2 } else { 1.0 })
            .collect();
        let codes = r
            .encode_values(name, &params, &inputs)
            .map_err(|e| e.to_string())?;
        let errs: Vec<u32> = codes
            .iter()
            .zip(&exact)
            .map(|(a, b)| (*a as i32 - *b as i32).unsigned_abs())
            .collect();
        let wrong = errs.iter().filter(|e| **e > 0).count();
        let mut e = entry(
            "encoding",
            name,
            "8-bit code against the exact sRGB code",
            (
                errs.iter().map(|e| *e as f64).sum::<f64>() / errs.len() as f64,
                errs.iter().copied().max().unwrap_or(0) as f64,
                errs.len(),
            ),
        );
        e.extra.remove("pixels");
        e.extra.insert("inputs".into(), inputs.len() as f64);
        e.extra.insert("wrong_codes".into(), wrong as f64);
        if !params.is_empty() {
            e.params.insert("gamma".into(), "2.2".into());
        }
        // The encode pass over a whole frame, per megapixel.
        let mut s = scenes.encode_pass.clone();
        s.output.encoding = name.clone();
        s.output.encoding_params = params.clone();
        e.time_ms = run.median_ms(&mut r, &s, true)?.map(|t| t * 1e6 / pixels);
        e.timed = "encode pass, per megapixel".into();
        entries.push(e);
        progress.step(name);
    }
    let mut s = scenes.encode_pass.clone();
    s.output.encoding = order[0].clone();
    s.output.encoding_params = Vec::new();
    let repeat = run.median_ms(&mut r, &s, true)?.map(|t| t * 1e6 / pixels);
    progress.step("baseline again");
    Ok(finish(entries, repeat))
}

pub(crate) fn decoding(progress: &mut dyn Progress) -> Vec<Entry> {
    progress.start("decoding", 3);
    let mut entries = Vec::new();
    for (choice, name, params) in [
        ("exact", "srgb", vec![]),
        ("square", "square", vec![]),
        ("gamma", "gamma", vec![2.2]),
    ] {
        let (mut sum, mut max, mut wrong) = (0.0, 0.0f64, 0usize);
        for code in 0..=255u8 {
            let exact = enc::decode("srgb", &[], code).expect("srgb decodes");
            let got = enc::decode(name, &params, code).expect("known decoding");
            let d = (got - exact).abs();
            sum += d;
            max = max.max(d);
            if enc::srgb_code(got) != code {
                wrong += 1;
            }
        }
        let mut e = entry(
            "decoding",
            choice,
            "linear value of each 8-bit code against the exact inverse",
            (sum / 256.0, max, 256),
        );
        e.extra.remove("pixels");
        e.extra.insert("codes".into(), 256.0);
        e.extra
            .insert("codes_not_round_tripping".into(), wrong as f64);
        if choice == "gamma" {
            e.params.insert("gamma".into(), "2.2".into());
        }
        e.timed = "none (CPU, once per input)".into();
        entries.push(e);
        progress.step(choice);
    }
    finish(entries, None)
}
