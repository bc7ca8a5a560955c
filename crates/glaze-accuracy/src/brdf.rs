//! The `brdf` family: `standard`'s approximation axes (Schlick's
//! Fresnel, the visibility fits) and its options (Burley's diffuse,
//! multiscatter), each variant rendered on a grid of spheres at roughness
//! 0.05, 0.25, 0.5 and 1, dielectric and metal, under a point and a
//! sphere light, and priced against the exact form in f64 — the Fresnel
//! equations and height-correlated Smith, with the choice's diffuse lobe
//! and multiscatter — beside its GPU time; and `brdf-area`: a disk
//! light's evaluations (representative point, 4/16/64 samples, the
//! polygon closed form) shading `standard`'s specular lobe, against the
//! light's definition integrated in f64 — the polygon form is exact for
//! Lambert only, and here an approximation.

use glaze_compile::Project;
use glaze_runtime::MaterialsOptions;
use glaze_scene::Scene;

use crate::families::{entry, finish, header, image_error, parse, reference};
use crate::{Entry, Options, Progress, Run};

/// Roughness of the grid's columns; its rows are metallic 0 and 1.
pub(crate) const ROUGHNESS: [f64; 4] = [0.05, 0.25, 0.5, 1.0];

/// Each choice: its name and the feature values it sets (the rest at
/// glTF's defaults).
const CHOICES: [(&str, &[(&str, &str)]); 7] = [
    ("gltf", &[]),
    ("fresnel exact", &[("fresnel", "exact")]),
    (
        "visibility smith_separable",
        &[("visibility", "smith_separable")],
    ),
    ("visibility hammon", &[("visibility", "hammon")]),
    ("visibility kelemen", &[("visibility", "kelemen")]),
    ("diffuse burley", &[("diffuse", "burley")]),
    ("multiscatter", &[("multiscatter", "true")]),
];

/// The disk light's evaluations, in table order.
const AREA_EVALUATIONS: [&str; 5] = [
    "representative",
    "sampled4",
    "sampled16",
    "sampled64",
    "polygon",
];

/// The grid of spheres, and the disk-lit scene per evaluation, parsed
/// once.
pub(crate) struct BrdfScene {
    scene: Scene,
    area: Vec<(String, Scene)>,
    /// Elements per side of the area truth's grid.
    grid: u32,
}

impl BrdfScene {
    pub fn new(p: &mut Project, opts: Options<'_>) -> Result<Self, String> {
        let (w, h) = opts.size();
        let mut text = header(w, h, 4.2);
        for (row, metallic) in [0.0, 1.0].into_iter().enumerate() {
            for (col, rough) in ROUGHNESS.into_iter().enumerate() {
                let x = -1.2 + 0.8 * col as f64;
                let y = 0.45 - 0.9 * row as f64;
                text += &format!(
                    "[[object]]\nmesh = \"sphere\"\nmaterial = \"standard\"\ntranslate = [{x}, {y}, 0.0]\nscale = [0.36, 0.36, 0.36]\n[object.params]\nbase_color = [0.9, 0.6, 0.4]\nmetallic = {metallic}\nroughness = {rough}\n\n"
                );
            }
        }
        // A point and an area light (#25): the sphere light sampled alike
        // on the GPU and in the reference, so the error is the BRDF's.
        text += "[[light]]\ntype = \"sphere\"\nposition = [-1.6, 1.4, 2.2]\nradius = 0.5\ncolor = [6.0, 6.0, 6.0]\nevaluation = \"sampled16\"\n\n\
                 [[light]]\ntype = \"point\"\nposition = [1.5, 1.5, 2.0]\ncolor = [4.0, 4.0, 4.0]\n";
        let mut area = Vec::new();
        for ev in AREA_EVALUATIONS {
            // A glossy dielectric floor and a metal ball under a disk close
            // enough that its size matters.
            let text = header(w, h, 2.6)
                + "[[object]]\nmesh = \"plane\"\nmaterial = \"standard\"\nscale = [1.6, 1.2, 1.0]\n[object.params]\nbase_color = [0.5, 0.5, 0.5]\nmetallic = 0.0\nroughness = 0.3\n\n\
                   [[object]]\nmesh = \"sphere\"\nmaterial = \"standard\"\ntranslate = [0.45, -0.3, 0.22]\nscale = [0.22, 0.22, 0.22]\n[object.params]\nbase_color = [0.95, 0.64, 0.54]\nmetallic = 1.0\nroughness = 0.3\n\n"
                + &format!(
                    "[[light]]\ntype = \"disk\"\ncolor = [1.0, 0.9, 0.8]\nr0 = 0.4\nevaluation = \"{ev}\"\nposition = [-0.2, 0.1, 0.45]\nnormal = [0.3, 0.2, -1.0]\nradius = 0.35\n"
                );
            area.push((
                ev.to_string(),
                parse(p, &format!("brdf-area-{ev}.toml"), text)?,
            ));
        }
        Ok(Self {
            scene: parse(p, "brdf.toml", text)?,
            area,
            grid: if opts.quick { 16 } else { 96 },
        })
    }
}

/// `s` with every object at these feature values.
fn with(p: &Project, s: &Scene, values: &[(&str, &str)]) -> Result<Scene, String> {
    let m = p
        .materials
        .get("standard")
        .ok_or("no material `standard`")?;
    let mut s = s.clone();
    s.set_features(m, values)?;
    Ok(s)
}

pub(crate) fn brdf(
    run: &Run<'_>,
    scene: &BrdfScene,
    progress: &mut dyn Progress,
) -> Result<Vec<Entry>, String> {
    progress.start("brdf", CHOICES.len() + 1);
    let p = &run.project;
    let mut r = run.renderer(MaterialsOptions::default())?;
    let mut entries = Vec::new();
    let mut scenes = Vec::new();
    for (choice, values) in CHOICES {
        let s = with(p, &scene.scene, values)?;
        // The exact form with this choice's diffuse lobe and multiscatter.
        let mut exact = values.to_vec();
        exact.retain(|(a, _)| *a != "fresnel" && *a != "visibility");
        exact.extend([
            ("fresnel", "exact"),
            ("visibility", "smith_height_correlated"),
        ]);
        let truth = reference(&with(p, &scene.scene, &exact)?, run)?;
        let (img, _) = r.render(&s).map_err(|e| e.to_string())?;
        let mut e = entry(
            "brdf",
            choice,
            "relative error against the exact form in f64 (the Fresnel equations, height-correlated Smith; the choice's diffuse and multiscatter)",
            image_error(&img, &truth, true),
        );
        for (axis, value) in values {
            e.params.insert((*axis).into(), (*value).into());
        }
        e.time_ms = run.median_ms(&mut r, &s, false)?;
        entries.push(e);
        scenes.push(s);
        progress.step(choice);
    }
    let repeat = run.median_ms(&mut r, &scenes[0], false)?;
    progress.step("baseline again");
    Ok(finish(entries, repeat))
}

pub(crate) fn brdf_area(
    run: &Run<'_>,
    scene: &BrdfScene,
    progress: &mut dyn Progress,
) -> Result<Vec<Entry>, String> {
    progress.start("brdf-area", scene.area.len() + 2);
    let mut r = run.renderer(MaterialsOptions::default())?;
    let base = &scene.area[0].1;
    let truth = reference(&glaze_reference::truth_of(base, scene.grid), run)?;
    progress.step("the truth");
    let mut entries = Vec::new();
    for (ev, s) in &scene.area {
        let (img, _) = r.render(s).map_err(|e| e.to_string())?;
        let mut e = crate::area::evaluation_entry(
            ("brdf-area", ev),
            "relative error of `standard` (a glossy floor, a metal ball) lit by a disk, against the light's definition integrated in f64",
            (s, &img, &truth),
            scene.grid,
            "closed form (exact for Lambert only)",
        );
        e.time_ms = run.median_ms(&mut r, s, false)?;
        entries.push(e);
        progress.step(ev);
    }
    let repeat = run.median_ms(&mut r, base, false)?;
    progress.step("baseline again");
    Ok(finish(entries, repeat))
}

/// The white furnace of a white metal against roughness, at n·v = 1, 0.5
/// and 0.1, with and without `multiscatter`: single scattering's E_ss
/// (integrated in f64), and E_ss over the table the compensation divides
/// by. CPU only.
pub(crate) fn furnace(opts: Options<'_>) -> crate::Curve {
    use glaze_reference::standard as std_;
    let steps = if opts.quick { 8 } else { 40 };
    let cells = if opts.quick { 48 } else { 128 };
    let table = std_::shipped_energy_table();
    let roughness: Vec<f64> = (0..=steps)
        .map(|i| std_::MIN_ROUGHNESS + (1.0 - std_::MIN_ROUGHNESS) * i as f64 / steps as f64)
        .collect();
    let mut lines = Vec::new();
    for nv in [1.0, 0.5, 0.1] {
        let single: Vec<(f64, f64)> = roughness
            .iter()
            .map(|&r| (r, std_::single_scatter_albedo(nv, r, cells)))
            .collect();
        let compensated = single
            .iter()
            .map(|&(r, e)| (r, e / std_::energy_lookup(&table, nv, r)))
            .collect();
        lines.push((format!("single scattering, n·v = {nv}"), single));
        lines.push((format!("multiscatter, n·v = {nv}"), compensated));
    }
    crate::Curve {
        family: "brdf".into(),
        name: "furnace".into(),
        title: "white furnace of a white metal".into(),
        x: "roughness".into(),
        y: "energy returned".into(),
        lines,
    }
}
