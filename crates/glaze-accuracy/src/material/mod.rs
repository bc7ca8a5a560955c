//! `glaze accuracy --material NAME`: one material of the project — shipped
//! or the user's own, with or without a hand formula — priced against its
//! own f64 reference: glaze-reference's interpreter of the very variant
//! the GPU draws (`Programs`, `Which::All`).
//!
//! - `<name>-features`: every feature combination its variants take (the
//!   first [`MAX_COMBINATIONS`] in key order): the GPU image's error
//!   against the combination's own f64 reference (f32 rounding: what the
//!   choice costs in accuracy on the GPU), how far the combination moves
//!   the picture from the default combination's f64 reference (`extra.
//!   change_from_default`: a stage or an approximation's error where the
//!   default is the exact one), and the material pass's time.
//! - `<name>-encoding`: each display encoding of the library on the
//!   material's own pixel values, its 8-bit codes against the exact sRGB
//!   codes of the f64 reference, and the encode pass's time.
//! - `<name>-antialiasing`: none, SSAA (RGSS, 16-grid), accumulation,
//!   MSAA 4 and the morphological pass on the material's scene against
//!   the box-filtered truth of its interpreted reference, over the edge
//!   pixels, with the whole frame's time.
//! - `<name>-transparency`, for a material with an alpha: seven
//!   transparency methods on four layers of it against the exact composite
//!   of its interpreted reference (colour and alpha).
//! - `<name>-lights-<kind>`: each evaluation of each area light kind it takes
//!   (representative point, sampled, closed forms) under one such light,
//!   against the interpreted f64 reference of the kind's finest sampled
//!   evaluation (the most samples; the densest estimate of the light's
//!   integral the library offers for this material, not the integral
//!   itself), with the GPU's own rounding in `extra.gpu_rounding` and the
//!   time.

use glaze_reference::{ReferenceImage, render_with};
use glaze_runtime::MaterialsOptions;
use glaze_scene::Scene;

use crate::families::{entry, finish, header, image_error, parse, reference_error};
use crate::{Entry, Progress, Run};

mod output;

use output::{antialiasing, encoding, transparency};

/// Combinations priced at most: a material with more is priced on the
/// first ones in key order (the report says how many it has).
pub const MAX_COMBINATIONS: usize = 64;

/// The light of each area kind glaze ships, placed before the scene's
/// sphere (kinds a library adds are not priced here).
const AREA_LIGHTS: [(&str, &str); 4] = [
    (
        "sphere",
        "type = \"sphere\"\nposition = [-0.9, 0.7, 1.4]\nradius = 0.35\ncolor = [1.6, 1.4, 1.2]\n",
    ),
    (
        "disk",
        "type = \"disk\"\nposition = [-0.9, 0.7, 1.4]\nradius = 0.35\nnormal = [0.9, -0.7, -1.4]\ncolor = [1.6, 1.4, 1.2]\n",
    ),
    (
        "rect",
        "type = \"rect\"\nposition = [-0.9, 0.7, 1.4]\nhalf_u = [0.35, 0.0, 0.0]\nhalf_v = [0.0, -0.2, 0.1]\ncolor = [1.6, 1.4, 1.2]\n",
    ),
    (
        "capsule",
        "type = \"capsule\"\nstart = [-1.0, 0.6, 1.2]\nend = [0.2, 0.9, 1.4]\ncolor = [1.6, 1.4, 1.2]\nr0 = 0.6\n",
    ),
];

fn objects(material: &str) -> String {
    format!(
        "[[object]]\nmesh = \"sphere\"\nmaterial = {material:?}\nscale = [0.8, 0.8, 0.8]\n\n\
         [[object]]\nmesh = \"plane\"\nmaterial = {material:?}\ntranslate = [0.0, 0.0, -0.9]\nscale = [1.8, 1.4, 1.0]\n\n"
    )
}

const KEY_AND_FILL: &str = "[[light]]\ntype = \"directional\"\ndirection = [-0.5, -0.6, -1.0]\ncolor = [0.9, 0.9, 0.85]\n\n\
     [[light]]\ntype = \"point\"\nposition = [1.2, 0.8, 1.2]\ncolor = [0.5, 0.35, 0.2]\n";

/// The material's own f64 reference of `s`.
fn interpreted(run: &Run<'_>, s: &Scene) -> Result<ReferenceImage, String> {
    let programs = run.programs(s)?;
    render_with(s, &run.project.materials, &programs).map_err(|e| e.to_string())
}

fn with_features(s: &Scene, combo: &[usize]) -> Scene {
    let mut s = s.clone();
    for o in &mut s.objects {
        o.features = combo.to_vec();
    }
    s
}

/// The `<name>-features` and `<name>-lights` families.
pub(crate) fn material(
    run: &Run<'_>,
    project: &mut glaze_compile::Project,
    name: &str,
    progress: &mut dyn Progress,
) -> Result<Vec<Entry>, String> {
    let m = project
        .materials
        .get(name)
        .filter(|m| !m.is_abstract)
        .cloned()
        .ok_or_else(|| format!("`{name}` is no concrete material of the project"))?;
    let (w, h) = run.opts.size();
    let head = header(w, h, 3.0) + &objects(name);
    let takes_one = m.lights.max == Some(1);
    let lights = if m.lights.max == Some(0) {
        ""
    } else if takes_one {
        &KEY_AND_FILL[..KEY_AND_FILL.find("\n\n").unwrap_or(KEY_AND_FILL.len()) + 1]
    } else {
        KEY_AND_FILL
    };
    let mut base = parse(
        project,
        &format!("<{name}: features>"),
        head.clone() + lights,
    )?;
    glaze_compile::textures::load_scene_textures(&project.sources, &mut base)
        .map_err(|d| project.sources.render(&d))?;
    let mut entries = features(run, name, &m, &base, progress)?;
    entries.extend(encoding(run, name, &base, progress)?);
    entries.extend(antialiasing(run, project, name, &base, progress)?);
    if m.alpha.is_some() {
        entries.extend(transparency(run, project, name, &m, lights, progress)?);
    }
    let takes = |kind: &str| {
        m.lights
            .kinds
            .as_ref()
            .is_none_or(|ks| ks.iter().any(|k| k.name == kind))
    };
    for (kind, light) in AREA_LIGHTS {
        let Some((_, k)) = project.library.light(kind) else {
            continue;
        };
        if !takes(kind) || m.lights.max == Some(0) {
            continue;
        }
        let k = k.clone();
        let mut choices: Vec<(String, Option<u32>)> = vec![("representative".into(), None)];
        choices.extend(
            k.evaluations
                .iter()
                .map(|e| (e.name.clone(), Some(e.samples()).filter(|&n| n > 0))),
        );
        // The finest sampled evaluation is the truth.
        let Some(finest) = choices
            .iter()
            .filter_map(|(c, n)| n.map(|n| (n, c.clone())))
            .max()
            .map(|(_, c)| c)
        else {
            continue;
        };
        let mut scenes = Vec::new();
        for (choice, _) in &choices {
            let eval = if choice == "representative" {
                String::new()
            } else {
                format!("evaluation = {choice:?}\n")
            };
            let text = head.clone() + "[[light]]\n" + light + &eval;
            let mut s = parse(project, &format!("<{name}: {kind} {choice}>"), text)?;
            glaze_compile::textures::load_scene_textures(&project.sources, &mut s)
                .map_err(|d| project.sources.render(&d))?;
            scenes.push((choice.clone(), s));
        }
        entries.extend(lights_family(run, name, kind, &finest, &scenes, progress)?);
    }
    Ok(entries)
}

fn features(
    run: &Run<'_>,
    name: &str,
    m: &glaze_material::Material,
    base: &Scene,
    progress: &mut dyn Progress,
) -> Result<Vec<Entry>, String> {
    let family = format!("{name}-features");
    let all = m.combinations();
    let default = base.objects[0].features.clone();
    // The default first: it is the family's baseline.
    let mut combos: Vec<Vec<usize>> = std::iter::once(default.clone())
        .chain(all.iter().filter(|c| **c != default).cloned())
        .collect();
    combos.truncate(MAX_COMBINATIONS);
    progress.start(&family, combos.len() + 2);
    let default_truth = interpreted(run, base)?;
    progress.step("the default combination's f64 reference");
    let mut r = run.renderer(MaterialsOptions::default())?;
    let mut entries = Vec::new();
    let mut not_interpreted = Vec::new();
    for combo in &combos {
        let s = with_features(base, combo);
        let label: Vec<String> = m
            .features
            .iter()
            .zip(combo)
            .map(|(f, &v)| format!("{}={}", f.name, f.values[v]))
            .collect();
        let choice = if label.is_empty() {
            "default".to_string()
        } else {
            label.join(",")
        };
        let truth = match interpreted(run, &s) {
            Ok(t) => t,
            Err(why) => {
                // A derivative (the flat stage): said, not guessed.
                progress.step(&choice);
                not_interpreted.push(format!("{choice} ({why})"));
                continue;
            }
        };
        let (img, _) = r.render(&s).map_err(|e| e.to_string())?;
        let mut e = entry(
            &family,
            &choice,
            "absolute error of the GPU image against the combination's own f64 reference (the interpreter)",
            image_error(&img, &truth, false),
        );
        let (mean, max, _) = reference_error(&truth, &default_truth);
        e.extra.insert("change_from_default_mean".into(), mean);
        e.extra.insert("change_from_default_max".into(), max);
        if all.len() > combos.len() {
            e.params
                .insert("combinations".into(), all.len().to_string());
        }
        e.time_ms = run.median_ms(&mut r, &s, false)?;
        entries.push(e);
        progress.step(&choice);
    }
    let repeat = run.median_ms(&mut r, base, false)?;
    progress.step("baseline again");
    let mut entries = finish(entries, repeat);
    if let (Some(first), false) = (entries.first_mut(), not_interpreted.is_empty()) {
        first
            .params
            .insert("not_interpreted".into(), not_interpreted.join("; "));
    }
    Ok(entries)
}

fn lights_family(
    run: &Run<'_>,
    name: &str,
    kind: &str,
    finest: &str,
    scenes: &[(String, Scene)],
    progress: &mut dyn Progress,
) -> Result<Vec<Entry>, String> {
    let family = format!("{name}-lights-{kind}");
    progress.start(&family, scenes.len() + 2);
    let truth_scene = &scenes
        .iter()
        .find(|(c, _)| c == finest)
        .ok_or("the finest evaluation's scene")?
        .1;
    let truth = interpreted(run, truth_scene)?;
    progress.step(&format!("the f64 reference at {finest}"));
    let mut r = run.renderer(MaterialsOptions::default())?;
    let mut entries = Vec::new();
    for (choice, s) in scenes {
        let (img, _) = r.render(s).map_err(|e| e.to_string())?;
        let mut e = entry(
            &family,
            choice,
            &format!(
                "relative error against the material's f64 reference under `{finest}` (its finest evaluation)"
            ),
            image_error(&img, &truth, true),
        );
        let own = interpreted(run, s)?;
        e.extra
            .insert("gpu_rounding".into(), image_error(&img, &own, false).1);
        e.params.insert("light".into(), kind.into());
        e.time_ms = run.median_ms(&mut r, s, false)?;
        entries.push(e);
        progress.step(choice);
    }
    let repeat = run.median_ms(&mut r, &scenes[0].1, false)?;
    progress.step("baseline again");
    Ok(finish(entries, repeat))
}
