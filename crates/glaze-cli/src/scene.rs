//! `glaze render` and `glaze build --scene/--variants`: the scene side of
//! the CLI.

use std::path::Path;
use std::process::ExitCode;

use glaze_compile::{BuildOutput, Project, compile_variant};
use glaze_diag::ToDiagnostic;
use glaze_runtime::{Backend, Gpu, MissLog, Renderer, encode_png, write_pfm};
use glaze_scene::{Encoding, Scene, SceneContext, parse_scene};

fn fail(message: impl std::fmt::Display) -> ExitCode {
    eprintln!("error: {message}");
    ExitCode::FAILURE
}

/// Reads and checks a scene; `--width`/`--height` override its output size.
pub fn load(
    project: &mut Project,
    path: &Path,
    width: Option<u32>,
    height: Option<u32>,
) -> Result<Scene, ExitCode> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| fail(format!("cannot read `{}`: {e}", path.display())))?;
    let file = project
        .sources
        .add(path.to_string_lossy().replace('\\', "/"), text);
    let cx = SceneContext {
        materials: &project.materials,
        library: &project.library,
    };
    let mut scene = parse_scene(file, project.sources.text(file), &cx).map_err(|errors| {
        let d: Vec<_> = errors.iter().map(ToDiagnostic::to_diagnostic).collect();
        project.sources.emit_stderr(&d);
        ExitCode::FAILURE
    })?;
    for (v, what) in [(width, "--width"), (height, "--height")] {
        if let Some(v) = v
            && !(1..=glaze_scene::MAX_IMAGE_SIDE).contains(&v)
        {
            return Err(fail(format!(
                "{what} {v} is outside 1..={}",
                glaze_scene::MAX_IMAGE_SIDE
            )));
        }
    }
    scene.output.width = width.unwrap_or(scene.output.width);
    scene.output.height = height.unwrap_or(scene.output.height);
    Ok(scene)
}

/// Compiles exactly the variants the scene's objects need.
pub fn build_for(project: &Project, scene: &Scene, hoist: bool) -> Result<BuildOutput, ExitCode> {
    let counts = scene.light_counts(project.library.configs.len());
    let needs: Vec<(String, Vec<usize>)> = scene
        .objects
        .iter()
        .map(|o| (o.material.clone(), o.features.clone()))
        .collect();
    compile_set(
        project,
        hoist,
        needs
            .iter()
            .map(|(m, f)| (m.as_str(), f.clone(), counts.clone())),
    )
}

/// Compiles the variants a miss log lists.
pub fn build_from_log(
    project: &Project,
    path: &Path,
    hoist: bool,
) -> Result<BuildOutput, ExitCode> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| fail(format!("cannot read `{}`: {e}", path.display())))?;
    let log = MissLog::from_json(&text)
        .map_err(|e| fail(format!("`{}` is not a miss log: {e}", path.display())))?;
    let mut needs = Vec::new();
    for v in &log.variants {
        let Some(m) = project.materials.get(&v.material) else {
            return Err(fail(format!(
                "`{}` names unknown material `{}`",
                path.display(),
                v.material
            )));
        };
        let features: Vec<usize> = m
            .features
            .iter()
            .map(|f| match v.features.get(&f.name) {
                Some(serde_json::Value::Bool(b)) => *b as usize,
                Some(serde_json::Value::String(s)) => {
                    f.values.iter().position(|x| x == s).unwrap_or(f.default)
                }
                _ => f.default,
            })
            .collect();
        let lights: Vec<u32> = project
            .library
            .lights
            .iter()
            .map(|k| v.lights.get(&k.name).copied().unwrap_or(0))
            .collect();
        needs.push((v.material.clone(), features, lights));
    }
    compile_set(
        project,
        hoist,
        needs
            .iter()
            .map(|(m, f, l)| (m.as_str(), f.clone(), l.clone())),
    )
}

fn compile_set<'a>(
    project: &Project,
    hoist: bool,
    needs: impl Iterator<Item = (&'a str, Vec<usize>, Vec<u32>)>,
) -> Result<BuildOutput, ExitCode> {
    let mut compiled = Vec::new();
    for (material, features, lights) in needs {
        let c = compile_variant(project, material, &features, &lights, hoist).map_err(|d| {
            project.sources.emit_stderr(&d);
            ExitCode::FAILURE
        })?;
        if !compiled
            .iter()
            .any(|x: &glaze_compile::CompiledVariant| x.record.key == c.record.key)
        {
            compiled.push(c);
        }
    }
    Ok(glaze_compile::assemble(project, compiled))
}

/// How `glaze render` was asked to run.
pub struct RenderArgs<'a> {
    pub out: &'a Path,
    pub backend: Option<&'a str>,
    pub prewarm: Option<&'a Path>,
    pub miss_log: Option<&'a Path>,
    pub verbose: bool,
    pub hoist: bool,
}

pub fn render(project: &Project, scene: &Scene, args: RenderArgs<'_>) -> Result<(), ExitCode> {
    let RenderArgs {
        out,
        backend,
        prewarm,
        miss_log,
        verbose,
        hoist,
    } = args;
    let ext = out
        .extension()
        .and_then(|e| e.to_str())
        .unwrap_or("")
        .to_ascii_lowercase();
    if ext != "png" && ext != "pfm" {
        return Err(fail(format!(
            "`{}`: the output must end in .png or .pfm",
            out.display()
        )));
    }
    let backend = backend.map(Backend::parse).transpose().map_err(fail)?;
    let gpu = Gpu::new(backend).map_err(fail)?;
    if verbose {
        eprintln!("device: {} ({})", gpu.adapter.name, gpu.backend);
    }
    let mut renderer = Renderer::with_hoist(gpu, project, hoist);
    if let Some(dir) = prewarm {
        let n = renderer.prewarm(dir).map_err(fail)?;
        if verbose {
            eprintln!("prewarmed {n} variant(s) from {}", dir.display());
        }
    }
    let (image, report) = renderer.render(scene).map_err(fail)?;
    if verbose {
        for v in &report.variants {
            let how = if report.compiled.contains(v) {
                "compiled"
            } else {
                "cached"
            };
            eprintln!("variant: {v} ({how})");
        }
        for p in &report.passes {
            eprintln!("pass: {p}");
        }
        let s = renderer.cache().stats();
        eprintln!(
            "cache: {} hit(s), {} miss(es), {} compiled in {:.1} ms; hoisted values evaluated {} time(s)",
            s.hits,
            s.misses,
            s.compiled,
            s.compile_time.as_secs_f64() * 1e3,
            s.hoist_evaluations
        );
    }
    let bytes = if ext == "pfm" {
        let mut b = Vec::new();
        write_pfm(&image, &mut b).map_err(fail)?;
        b
    } else {
        match scene.output.encoding {
            Encoding::Srgb => encode_png(&image, glaze_reference::shading::srgb_encode),
            Encoding::Linear => encode_png(&image, |x| x),
        }
    };
    std::fs::write(out, bytes)
        .map_err(|e| fail(format!("cannot write `{}`: {e}", out.display())))?;
    if let Some(log) = miss_log {
        std::fs::write(log, renderer.cache().miss_log().to_json())
            .map_err(|e| fail(format!("cannot write `{}`: {e}", log.display())))?;
    }
    Ok(())
}
