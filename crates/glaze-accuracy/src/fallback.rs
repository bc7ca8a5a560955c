//! The `fallback` family: what drawing a material with its ubershader —
//! the stall-free policy's stand-in while the exact variant is made —
//! costs in GPU time against the exact variant. Its error is zero by
//! construction (the same nodes, branched on uniform values); the family
//! measures it anyway, as the largest channel difference between the two
//! images, so a broken ubershader shows here too.

use glaze_compile::{Count, FragmentOutput, LightKey, Workflow};
use glaze_runtime::MaterialsOptions;
use glaze_scene::Scene;

use super::families::{entry, finish};
use super::{Entry, Progress, Run};

/// One material on a sphere under a directional and a point light (as
/// many as it takes), at its default feature values.
fn scene(size: u32, project: &mut glaze_compile::Project, material: &str) -> Result<Scene, String> {
    let m = project
        .materials
        .get(material)
        .ok_or_else(|| format!("no material `{material}`"))?;
    let mut text = format!(
        "[output]\nwidth = {size}\nheight = {size}\n\n[camera]\nposition = [0.0, 0.0, 3.2]\ntarget = [0.0, 0.0, 0.0]\nfov_y_degrees = 40.0\n\n[[object]]\nmesh = \"sphere\"\nmaterial = \"{material}\"\n\n"
    );
    let lights = 2.max(m.lights.min).min(m.lights.max.unwrap_or(u32::MAX));
    for i in 0..lights {
        text += &if i == 0 {
            "[[light]]\ntype = \"directional\"\ndirection = [-0.4, -0.3, -1.0]\n\n".to_string()
        } else {
            format!(
                "[[light]]\ntype = \"point\"\nposition = [{}, 1.5, 2.0]\ncolor = [2.0, 2.0, 2.0]\n\n",
                1.5 * i as f64
            )
        };
    }
    let file = project.sources.add(format!("fallback {material}"), text);
    let cx = glaze_scene::SceneContext {
        materials: &project.materials,
        library: &project.library,
    };
    glaze_scene::parse_scene(file, project.sources.text(file), &cx)
        .map_err(|e| format!("the fallback scene of `{material}` does not parse: {e:?}"))
}

/// The materials whose ubershader differs from their exact variant: those
/// with a dynamic feature axis or with lights (whose ubershader reads
/// them from storage). In a quick run, those with a dynamic axis only.
pub(crate) fn materials(p: &glaze_compile::Project, quick: bool) -> Vec<String> {
    p.materials
        .concrete()
        .filter(|m| {
            let Ok(g) = p.graph(m) else { return false };
            let dynamic = g.dynamic_axes().contains(&true);
            dynamic || (!quick && g.uses_lights())
        })
        .map(|m| m.name.clone())
        .collect()
}

/// The scenes of `materials`, parsed into `project` before the run shares it.
pub(crate) fn scenes(
    size: u32,
    project: &mut glaze_compile::Project,
    names: &[String],
) -> Result<Vec<Scene>, String> {
    names.iter().map(|n| scene(size, project, n)).collect()
}

pub(crate) fn fallback(
    run: &Run<'_>,
    scenes: &[Scene],
    progress: &mut dyn Progress,
) -> Result<Vec<Entry>, String> {
    progress.start("fallback", 2 * scenes.len() + 1);
    let mut exact = run.renderer(MaterialsOptions::default())?;
    let mut entries = Vec::new();
    for s in scenes {
        let name = s.objects[0].material.clone();
        let (want, _) = exact.render(s).map_err(|e| e.to_string())?;
        let mut e = entry("fallback", &format!("{name} exact"), METRIC, (0.0, 0.0, 1));
        e.params.insert("material".into(), name.clone());
        e.time_ms = run.median_ms(&mut exact, s, false)?;
        let exact_ms = e.time_ms;
        entries.push(e);
        progress.step(&name);
        // Only the ubershader cached, and nothing made in its place.
        let mut uber = run.renderer(MaterialsOptions {
            fallback: true,
            make_missing: false,
            ..Default::default()
        })?;
        let m = uber
            .materials()
            .keys()
            .index(&name)
            .ok_or("an indexed material")?;
        let graph = run
            .project
            .graph(run.project.materials.get(&name).ok_or("known")?);
        let any = graph
            .map_err(|_| "its graph builds")?
            .any_values(&s.objects[0].features);
        let counts = s.light_counts();
        let lights = uber
            .materials()
            .light_key(m, &counts)
            .map_err(|e| e.to_string())?;
        let dynamic = LightKey::new(lights.iter().map(|(s, _)| (s, Count::Dynamic)))
            .map_err(|e| e.to_string())?;
        uber.materials_mut()
            .variant_for(m, &any, dynamic, Workflow::Linear, FragmentOutput::Opaque)
            .map_err(|e| e.to_string())?;
        let (got, report) = uber.render(s).map_err(|e| e.to_string())?;
        let d = report.drawn;
        if d.ubershader + d.dynamic != 1 {
            return Err(format!(
                "`{name}`'s fallback scene was not drawn by a fallback: {d:?}"
            ));
        }
        let diff = got
            .pixels
            .iter()
            .zip(&want.pixels)
            .flat_map(|(a, b)| (0..3).map(move |c| (a[c] - b[c]).abs() as f64))
            .fold(0.0, f64::max);
        let choice = if d.ubershader == 1 {
            "ubershader"
        } else {
            "dynamic lights"
        };
        let mut e = entry(
            "fallback",
            &format!("{name} {choice}"),
            METRIC,
            (diff, diff, want.pixels.len()),
        );
        e.params.insert("material".into(), name.clone());
        e.time_ms = run.median_ms(&mut uber, s, false)?;
        if let (Some(u), Some(x)) = (e.time_ms, exact_ms)
            && x > 0.0
        {
            e.extra.insert("time_vs_exact".into(), u / x);
        }
        entries.push(e);
        progress.step(choice);
    }
    let repeat = match scenes.first() {
        Some(s) => run.median_ms(&mut exact, s, false)?,
        None => None,
    };
    progress.step("baseline again");
    Ok(finish(entries, repeat))
}

const METRIC: &str = "largest channel difference from the exact variant's image (zero by construction: the price is time)";
