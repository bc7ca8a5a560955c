//! `glaze preview`, `glaze gallery` and `glaze watch`: argument handling
//! and printing around glaze-author.

use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::sync::Arc;
use std::time::Duration;

use glaze_author::{gallery, preview, watch};
use glaze_compile::{LoadOptions, Project};
use glaze_render::Renderer;
use glaze_runtime::{Backend, Gpu};

use crate::Dirs;

fn fail(message: impl std::fmt::Display) -> ExitCode {
    eprintln!("error: {message}");
    ExitCode::FAILURE
}

fn gpu(backend: Option<&str>) -> Result<Gpu, ExitCode> {
    let backend = backend.map(Backend::parse).transpose().map_err(fail)?;
    Gpu::new(backend).map_err(fail)
}

pub use crate::flags::parse_features;

/// The contact sheet of one material: one tile per combination. The
/// project gains the tiles' scene sources; it is shared with the renderer
/// only while the sheet renders, so a caller's next sheet (the gallery's)
/// adds to it again without a copy.
pub fn sheet(
    project: &mut Arc<Project>,
    material: &str,
    fixed: &[(String, String)],
    size: u32,
    renderer_gpu: Gpu,
) -> Result<(glaze_render::DisplayImage, Gpu), String> {
    let m = project.materials.get(material).cloned().ok_or_else(|| {
        let names: Vec<&str> = project
            .materials
            .concrete()
            .map(|m| m.name.as_str())
            .collect();
        format!(
            "no material `{material}`{}",
            glaze_diag::suggestion(material, names.iter().copied())
        )
    })?;
    if m.is_abstract {
        return Err(format!(
            "`{material}` is abstract: it has no variants to preview"
        ));
    }
    let combos = preview::combinations(&m, fixed)?;
    let mut scenes = Vec::new();
    let p = Arc::make_mut(project);
    for c in &combos {
        scenes.push((preview::label(c), preview::scene(p, &m, c, size)?));
    }
    let mut r = Renderer::new(renderer_gpu, Arc::clone(project));
    let img = preview::sheet(&mut r, &scenes)?;
    Ok((img, r.into_gpu()))
}

pub fn run_preview(
    dirs: &Dirs,
    material: &str,
    out: &Path,
    features: Option<&str>,
    size: u32,
    backend: Option<&str>,
) -> Result<(), ExitCode> {
    let mut project = Arc::new(crate::load(dirs, Vec::new())?);
    let fixed = features
        .map(parse_features)
        .transpose()?
        .unwrap_or_default();
    let g = gpu(backend)?;
    let (img, _) = sheet(&mut project, material, &fixed, size, g).map_err(fail)?;
    glaze_compile::write_atomic(out, &img.png())
        .map_err(|e| fail(format!("cannot write `{}`: {e}", out.display())))?;
    out!(
        "{}: {}×{} contact sheet in {}",
        material,
        img.width,
        img.height,
        out.display()
    );
    Ok(())
}

pub fn run_gallery(
    dirs: &Dirs,
    out: &Path,
    size: u32,
    backend: Option<&str>,
) -> Result<(), ExitCode> {
    let images = out.join("images");
    std::fs::create_dir_all(&images)
        .map_err(|e| fail(format!("cannot create `{}`: {e}", images.display())))?;
    let write = |path: &Path, bytes: &[u8]| {
        glaze_compile::write_atomic(path, bytes)
            .map_err(|e| fail(format!("cannot write `{}`: {e}", path.display())))
    };
    let opts = LoadOptions::new(&dirs.materials, &dirs.templates);
    let mut project = match Project::load(&opts) {
        Ok(p) => Arc::new(p),
        Err(report) => {
            let text = report.render();
            write(
                &out.join("index.html"),
                gallery::broken_page(&text).as_bytes(),
            )?;
            eprint!("{text}");
            return Err(fail(format!(
                "the project does not load; {} shows its diagnostics",
                out.join("index.html").display()
            )));
        }
    };
    let mut g = gpu(backend)?;
    let mut names: Vec<String> = project.materials.iter().map(|m| m.name.clone()).collect();
    names.sort();
    let mut previews = Vec::new();
    for name in &names {
        let m = project.materials.get(name).expect("listed").clone();
        if m.is_abstract {
            previews.push(Err("abstract".to_string()));
            continue;
        }
        // Every combination while there are few, else the defaults.
        let fixed: Vec<(String, String)> = match preview::combinations(&m, &[]) {
            Ok(c) if c.len() <= 8 => Vec::new(),
            _ => m
                .features
                .iter()
                .map(|f| (f.name.clone(), f.values[f.default].clone()))
                .collect(),
        };
        match sheet(&mut project, name, &fixed, size, g) {
            Ok((img, back)) => {
                g = back;
                let rel = format!("images/{name}.png");
                write(&out.join(&rel), &img.png())?;
                previews.push(Ok(rel));
            }
            Err(e) => {
                g = gpu(backend)?;
                previews.push(Err(e));
            }
        }
    }
    // The build the page's WebGPU check and live view read: every variant
    // of the default light spec, as `glaze build` writes it.
    let spec = glaze_compile::LightSpec::parse(glaze_compile::DEFAULT_LIGHTS, &project.library)
        .map_err(|e| fail(e.to_string()))?;
    let opts = glaze_compile::BuildOptions::new(spec);
    let built = glaze_compile::build(&project, &opts).map_err(|d| {
        eprint!("{}", project.sources.render(&d));
        fail("the project's variants do not build".to_string())
    })?;
    built.write(&out.join("variants")).map_err(|e| {
        fail(format!(
            "cannot write `{}`: {e}",
            out.join("variants").display()
        ))
    })?;
    // The live view's scenes and glaze's renders of them.
    let (live_files, _g) =
        glaze_author::live::files(&mut project, &built.manifest, g).map_err(fail)?;
    for (rel, bytes) in &live_files {
        let path = out.join(rel);
        if let Some(dir) = path.parent() {
            std::fs::create_dir_all(dir)
                .map_err(|e| fail(format!("cannot create `{}`: {e}", dir.display())))?;
        }
        write(&path, bytes)?;
    }
    write(&out.join("live.js"), glaze_author::live::SCRIPT.as_bytes())?;
    write(
        &out.join("layouts.js"),
        glaze_author::webgpu::LAYOUTS_SCRIPT.as_bytes(),
    )?;
    let entries: Vec<gallery::Entry<'_>> = names
        .iter()
        .zip(previews)
        .map(|(n, preview)| gallery::Entry {
            material: project.materials.get(n).expect("listed"),
            preview,
        })
        .collect();
    let html = gallery::page(&project, &entries);
    write(&out.join("index.html"), html.as_bytes())?;
    write(
        &out.join("webgpu.html"),
        glaze_author::webgpu::CHECK_PAGE.as_bytes(),
    )?;
    out!(
        "{} materials in {}; {} variants in {}, checked on a browser's WebGPU by {} (served: `python3 -m http.server` there)",
        entries.len(),
        out.join("index.html").display(),
        built.manifest.variants.len(),
        out.join("variants").display(),
        out.join("webgpu.html").display()
    );
    Ok(())
}

pub struct WatchArgs {
    pub scene: Option<PathBuf>,
    pub material: Option<String>,
    pub out: PathBuf,
    pub size: u32,
    pub rounds: Option<u64>,
    pub debounce_ms: u64,
    pub backend: Option<String>,
}

pub fn run_watch(dirs: &Dirs, a: WatchArgs) -> Result<(), ExitCode> {
    let subject = match (a.scene, a.material) {
        (Some(s), None) => watch::Subject::Scene(s),
        (None, Some(m)) => watch::Subject::Material(m),
        (None, None) => watch::Subject::Edited,
        _ => {
            return Err(fail(
                "give a scene (--scene FILE) or a material (--material NAME), not both",
            ));
        }
    };
    let opts = watch::WatchOptions {
        load: LoadOptions::new(&dirs.materials, &dirs.templates),
        subject,
        out: a.out.clone(),
        size: a.size,
        debounce: Duration::from_millis(a.debounce_ms),
        rounds: a.rounds,
    };
    let g = gpu(a.backend.as_deref())?;
    out!(
        "watching {} and {}; preview in {}",
        dirs.materials.display(),
        dirs.templates.display(),
        a.out.display()
    );
    watch::watch(g, &opts, |n, r| match r {
        watch::Round::Wrote {
            what,
            load_ms,
            total_ms,
            compiled,
        } => out!(
            "round {n}: wrote {} ({what}) in {total_ms:.0} ms (load {load_ms:.0} ms, {compiled} variant(s) compiled)",
            a.out.display()
        ),
        watch::Round::Failed(d) => {
            eprint!("{d}");
            out!("round {n}: errors (the last good preview stays); watching");
        }
    })
    .map_err(fail)
}
