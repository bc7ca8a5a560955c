//! Ubershaders: one variant per material and combination of its static
//! axes, reading its dynamic axes from `MaterialParams.glaze_features`.
//! Drawn while an exact variant compiles, it must draw what the exact
//! variant draws — the fallback changes the time, never the picture.

mod gpu_support;

use glaze_compile::{Count, FragmentOutput, LightKey, Project, Workflow};
use glaze_material::Material;
use glaze_render::Renderer;
use glaze_runtime::{Backend, Gpu, MaterialsOptions};
use gpu_support::*;

/// Pixels per object in the grids below.
const CELL: usize = 16;

/// A grid of spheres of `m`, one per combination in `combos`, under a
/// directional and a point light.
fn grid_scene(m: &Material, combos: &[Vec<usize>]) -> (String, usize) {
    let cols = (combos.len() as f64).sqrt().ceil() as usize;
    let rows = combos.len().div_ceil(cols);
    let spacing = 2.2;
    // The camera sees the grid's height and width (fov 40°, square pixels).
    let half = spacing * rows.max(cols) as f64 / 2.0;
    let distance = half / (20f64.to_radians().tan());
    let mut s = format!(
        "[output]\nwidth = {}\nheight = {}\n\n[camera]\nposition = [0.0, 0.0, {distance}]\ntarget = [0.0, 0.0, 0.0]\nfov_y_degrees = 40.0\n\n",
        CELL * rows.max(cols),
        CELL * rows.max(cols)
    );
    for (i, combo) in combos.iter().enumerate() {
        let (c, r) = (i % cols, i / cols);
        let x = (c as f64 - (cols as f64 - 1.0) / 2.0) * spacing;
        let y = ((rows as f64 - 1.0) / 2.0 - r as f64) * spacing;
        s += &format!(
            "[[object]]\nmesh = \"sphere\"\nmaterial = \"{}\"\ntranslate = [{x}, {y}, 0.0]\n",
            m.name
        );
        if !m.features.is_empty() {
            s += "[object.features]\n";
            for (f, v) in m.features.iter().zip(combo) {
                if f.is_bool {
                    s += &format!("{} = {}\n", f.name, *v == 1);
                } else {
                    s += &format!("{} = \"{}\"\n", f.name, f.values[*v]);
                }
            }
        }
        s += "\n";
    }
    // Two lights, or as many as the material takes.
    let lights = 2.max(m.lights.min).min(m.lights.max.unwrap_or(u32::MAX));
    for i in 0..lights {
        s += &if i == 0 {
            "[[light]]\ntype = \"directional\"\ndirection = [-0.4, -0.3, -1.0]\n\n".to_string()
        } else {
            format!(
                "[[light]]\ntype = \"point\"\nposition = [{}, 1.5, 3.0]\ncolor = [2.0, 2.0, 2.0]\n\n",
                1.5 * i as f64
            )
        };
    }
    (s, combos.len())
}

/// Every combination of `m`'s feature values, grouped by the values of
/// its static axes: one ubershader serves each group.
fn groups(p: &Project, m: &Material) -> Vec<(Vec<usize>, Vec<Vec<usize>>)> {
    let g = p.graph(m).unwrap();
    let mut out: Vec<(Vec<usize>, Vec<Vec<usize>>)> = Vec::new();
    for c in m.combinations() {
        let any = g.any_values(&c);
        match out.iter_mut().find(|(a, _)| *a == any) {
            Some((_, v)) => v.push(c),
            None => out.push((any, vec![c])),
        }
    }
    out
}

fn renderer(p: &Project, backend: Backend) -> Renderer {
    renderer_with(p, backend, true)
}

/// `hoist: false` for the comparison over every combination: its exact
/// variants then evaluate every node per pixel, as the ubershader does,
/// and each costs the software driver one pipeline compile, not two (the
/// hoist shader's); hoisting's own exactness is the `hoisting` family's.
fn renderer_with(p: &Project, backend: Backend, hoist: bool) -> Renderer {
    Renderer::with_options(
        Gpu::new(Some(backend)).unwrap(),
        p.clone(),
        MaterialsOptions {
            fallback: true,
            hoist,
            ..Default::default()
        },
    )
}

#[test]
fn every_shipped_material_s_ubershader_draws_what_its_exact_variants_draw() {
    let mut p = project();
    let materials: Vec<Material> = p.materials.concrete().cloned().collect();
    let mut cases = Vec::new();
    for m in &materials {
        for (any, combos) in groups(&p, m) {
            let (text, objects) = grid_scene(m, &combos);
            let scene = scene_text(&mut p, &format!("{} grid", m.name), text);
            cases.push((m.name.clone(), any, scene, objects));
        }
    }
    // The backends in parallel: most of the time is their shader JITs.
    std::thread::scope(|s| {
        for backend in [Backend::Vulkan, Backend::Gl] {
            let (p, cases, materials) = (&p, &cases, &materials);
            s.spawn(move || each_case(p, backend, cases, materials.len()));
        }
    });
}

type Case = (String, Vec<usize>, glaze_scene::Scene, usize);

fn each_case(p: &Project, backend: Backend, cases: &[Case], materials: usize) {
    {
        let mut r = renderer_with(p, backend, false);
        let (mut pixels, mut combinations) = (0, 0);
        for (name, any, scene, objects) in cases {
            let index = r.materials().keys().index(name).unwrap();
            let counts = scene.light_counts();
            let exact = r.materials().light_key(index, &counts).unwrap();
            let lights = LightKey::new(exact.iter().map(|(s, _)| (s, Count::Dynamic))).unwrap();
            // The ubershader alone is cached: every object is drawn by it.
            r.materials_mut()
                .variant_for(index, any, lights, Workflow::Linear, FragmentOutput::Opaque)
                .unwrap();
            let (uber, report) = r.render(scene).unwrap();
            if lights.is_empty() && !any.contains(&glaze_compile::ANY_VALUE) {
                // Nothing to stand in: its one variant is exact.
                assert_eq!(report.drawn.exact, *objects, "{name}: {report:?}");
                continue;
            }
            // Without a dynamic axis the dynamic-lights variant is the
            // ubershader, and counted as the dynamic fallback.
            let drawn = if any.contains(&glaze_compile::ANY_VALUE) {
                report.drawn.ubershader
            } else {
                report.drawn.dynamic
            };
            assert_eq!(drawn, *objects, "{name}: {report:?}");
            assert!(report.compiled.is_empty(), "{name}: {report:?}");
            assert_eq!(report.fallbacks.len(), *objects, "{name}: {report:?}");
            // The exact variants arrive from the worker; the next frame
            // draws every object with its own.
            r.materials_mut().wait_compiled().unwrap();
            let (exact, report) = r.render(scene).unwrap();
            assert_eq!(report.drawn.exact, *objects, "{name}: {report:?}");
            pixels += assert_same_pixels(
                &uber.pixels,
                &exact.pixels,
                &format!("{name} {any:?} on {backend}: ubershader vs exact"),
            );
            combinations += objects;
            // Each object drew: its cell's centre differs from the
            // background.
            let cols = (*objects as f64).sqrt().ceil() as usize;
            let rows = objects.div_ceil(cols);
            let side = exact.width as usize / CELL;
            for i in 0..*objects {
                let (c, row) = (i % cols, i / cols);
                let x = (side - cols) * CELL / 2 + c * CELL + CELL / 2;
                let y = (side - rows) * CELL / 2 + row * CELL + CELL / 2;
                let px = exact.pixels[y * exact.width as usize + x];
                let bg = exact.pixels[0];
                assert!(
                    px != bg,
                    "{name}: object {i} left its cell's centre as the background {bg:?}"
                );
            }
        }
        eprintln!(
            "{backend}: {combinations} feature combinations of {} materials, {pixels} pixels, ubershader within tolerance of the exact variant",
            materials
        );
        assert!(combinations >= 140, "{combinations}");
    }
}

#[path = "policy_support.rs"]
mod policy_support;

/// With only the ubershaders prewarmed, a run that changes feature values
/// and adds lights draws every frame at once: the render thread validates
/// nothing and makes no module or pipeline after the warm-up — the
/// workers make the exact variants, which then draw every object.
#[test]
fn after_warm_up_the_render_thread_never_validates_or_makes_a_pipeline_under_the_policy() {
    use policy_support::{State, ubershader_build};
    let mut p = project();
    let dir = std::env::temp_dir().join(format!("glaze-policy-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let built = ubershader_build(&p, &dir);
    let steps = 12;
    let scenes: Vec<glaze_scene::Scene> = (0..=steps)
        .map(|k| {
            let text = policy_support::scene_text(&State::after(k), 96);
            scene_text(&mut p, &format!("policy step {k}"), text)
        })
        .collect();
    let objects = scenes[0].objects.len();
    for backend in [Backend::Vulkan, Backend::Gl] {
        let mut r = renderer(&p, backend);
        let loaded = r.materials_mut().prewarm(&dir).unwrap();
        assert_eq!(loaded, built, "{backend}");
        let warm = r.materials().thread_work();
        assert!(
            warm.pipelines > 0,
            "{backend}: the warm-up made the ubershaders' pipelines"
        );
        let mut stood_in = 0;
        for (k, scene) in scenes.iter().enumerate() {
            for frame in 0..5 {
                let (_, report) = r.render(scene).unwrap();
                assert!(
                    report.compiled.is_empty(),
                    "{backend} step {k} frame {frame}: {report:?}"
                );
                let d = report.drawn;
                assert_eq!(d.exact + d.dynamic + d.ubershader, objects, "{report:?}");
                stood_in += d.dynamic + d.ubershader;
            }
        }
        assert_eq!(
            r.materials().thread_work(),
            warm,
            "{backend}: the render thread validated or made a shader after the warm-up"
        );
        assert!(
            stood_in >= objects,
            "{backend}: only {stood_in} draws by a fallback"
        );
        // The workers' exact variants draw every object of the last step.
        r.materials_mut().wait_compiled().unwrap();
        let (_, report) = r.render(&scenes[steps]).unwrap();
        assert_eq!(report.drawn.exact, objects, "{backend}: {report:?}");
        assert_eq!(r.materials().thread_work(), warm, "{backend}");
        eprintln!(
            "{backend}: {} frames, {stood_in} draws by a fallback, render thread {:?} after a warm-up of {built} ubershaders",
            5 * (steps + 1),
            r.materials().thread_work()
        );
    }
    let _ = std::fs::remove_dir_all(&dir);
}
