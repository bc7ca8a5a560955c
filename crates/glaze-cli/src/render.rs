//! `glaze render`: a scene drawn headlessly through glaze's renderer.

use std::path::Path;
use std::process::ExitCode;

use glaze_compile::Project;
use glaze_diag::ToDiagnostic;
use glaze_render::{Renderer, write_pfm};
use glaze_runtime::{Backend, Gpu, MaterialsOptions};
use glaze_scene::Scene;

fn fail(message: impl std::fmt::Display) -> ExitCode {
    eprintln!("error: {message}");
    ExitCode::FAILURE
}

/// `--antialias METHOD[:PATTERN[:SAMPLES]]` in place of the scene's
/// `[output.antialias]`: the fields it stands for, checked as a scene's
/// are, and against the scene's transparency (errors at `--antialias`).
/// For `msaa` the second part is the sample count (`msaa:4`).
pub fn override_antialias(
    project: &mut Project,
    scene: &mut Scene,
    spec: &str,
) -> Result<(), ExitCode> {
    let text = glaze_scene::antialias_flag_fields(spec).map_err(fail)?;
    let len = text.len();
    let file = project.sources.add(format!("--antialias {spec}"), text);
    let emit = |project: &Project, errors: Vec<glaze_scene::SceneError>| {
        let d: Vec<_> = errors.iter().map(ToDiagnostic::to_diagnostic).collect();
        project.sources.emit_stderr(&d);
        ExitCode::FAILURE
    };
    let aa = glaze_scene::parse_antialias(file, project.sources.text(file))
        .map_err(|e| emit(project, e))?;
    let at = glaze_diag::Loc::new(file, 0..len.saturating_sub(1));
    glaze_scene::override_antialias(scene, aa, at).map_err(|e| emit(project, e))
}

/// How `glaze render` was asked to run.
pub struct RenderArgs<'a> {
    pub out: &'a Path,
    pub backend: Option<&'a str>,
    pub prewarm: Option<&'a Path>,
    pub miss_log: Option<&'a Path>,
    pub verbose: bool,
    pub options: MaterialsOptions,
    /// Keep the driver's compiled pipelines here between runs.
    pub pipeline_cache: Option<&'a Path>,
}

pub fn render(project: Project, scene: &Scene, args: RenderArgs<'_>) -> Result<(), ExitCode> {
    let project = std::sync::Arc::new(project);
    let RenderArgs {
        out,
        backend,
        prewarm,
        miss_log,
        verbose,
        options,
        pipeline_cache,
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
    let mut gpu = Gpu::new(backend).map_err(fail)?;
    if let Some(dir) = pipeline_cache {
        for note in gpu.use_pipeline_cache(dir) {
            eprintln!("note: {note}");
        }
    }
    // Errors with a place in the user's files are shown there.
    let gpu_fail = |e: glaze_render::RenderError| match e.diagnostic() {
        Some(d) => {
            project.sources.emit_stderr(&[d]);
            ExitCode::FAILURE
        }
        None => fail(e),
    };
    if verbose {
        eprintln!("device: {} ({})", gpu.adapter.name, gpu.backend);
    }
    let mut renderer = Renderer::with_options(gpu, std::sync::Arc::clone(&project), options);
    if let Some(dir) = prewarm {
        let n = renderer
            .materials_mut()
            .prewarm(dir)
            .map_err(|e| gpu_fail(e.into()))?;
        if verbose {
            eprintln!("prewarmed {n} variant(s) from {}", dir.display());
        }
    }
    // PFM keeps the linear floats; PNG is encoded on the GPU by the
    // scene's encoding, as an engine would.
    let (bytes, report) = if ext == "pfm" {
        let (image, report) = renderer.render(scene).map_err(&gpu_fail)?;
        let mut b = Vec::new();
        write_pfm(&image, &mut b).map_err(fail)?;
        (b, report)
    } else {
        let (image, report) = renderer.render_display(scene).map_err(&gpu_fail)?;
        (image.png(), report)
    };
    if verbose {
        for v in &report.variants {
            let how = if report.compiled.contains(v) {
                "compiled"
            } else {
                "cached"
            };
            eprintln!("variant: {v} ({how})");
        }
        for v in &report.fallbacks {
            eprintln!(
                "fallback: {v} (drawn by its dynamic variant or ubershader while it compiles)"
            );
        }
        let d = report.drawn;
        eprintln!(
            "drawn with: {} exact, {} dynamic-lights, {} ubershader",
            d.exact, d.dynamic, d.ubershader
        );
        for p in &report.passes {
            eprintln!("pass: {p}");
        }
        for t in &report.targets {
            eprintln!("target: {t}");
        }
        if let Some(ns) = report.frame_ns {
            eprintln!("gpu time: {:.3} ms (timestamps)", ns / 1e6);
        }
        let s = renderer.materials().cache().stats();
        eprintln!(
            "cache: {} hit(s), {} miss(es), {} compiled in {:.1} ms; hoisted values evaluated {} time(s)",
            s.hits,
            s.misses,
            s.compiled,
            s.compile_time.as_secs_f64() * 1e3,
            s.hoist_evaluations
        );
    }
    glaze_compile::write_atomic(out, &bytes)
        .map_err(|e| fail(format!("cannot write `{}`: {e}", out.display())))?;
    // A cache that cannot be saved costs the next run its compiles only.
    if let Err(e) = renderer.gpu().save_pipeline_cache() {
        eprintln!("note: the pipeline cache was not saved: {e}");
    }
    if let Some(log) = miss_log {
        // The log names what the scene needs: the exact variants too.
        renderer
            .materials_mut()
            .wait_compiled()
            .map_err(|e| gpu_fail(e.into()))?;
        glaze_compile::write_atomic(
            log,
            renderer.materials().cache().miss_log().to_json().as_bytes(),
        )
        .map_err(|e| fail(format!("cannot write `{}`: {e}", log.display())))?;
    }
    Ok(())
}
