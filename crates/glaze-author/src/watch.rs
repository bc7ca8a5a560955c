//! `glaze watch`: on every save under the materials and templates
//! directories (and of the scene, and of the models and images it reads),
//! load the project again, re-render the
//! preview and say how long it took — or print the located diagnostics
//! and keep watching. A mistake never stops the loop; the next good save
//! brings the preview back.
//!
//! What a round rebuilds: the project is re-read (parsing is cheap next to
//! compiling) and the renderer compiles only the variants the preview
//! scene draws — one material's, for a one-material edit.

use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use glaze_compile::{LoadOptions, Project};
use glaze_render::Renderer;
use glaze_runtime::Gpu;
use glaze_watch::Changes;

/// What the preview shows.
#[derive(Clone, Debug)]
pub enum Subject {
    /// A scene file, rendered as `glaze render` would.
    Scene(PathBuf),
    /// A material on the standard preview scene, at its default features.
    Material(String),
    /// The material whose file was saved last (at first, the first
    /// concrete material by name) on the standard preview scene; a
    /// template's save re-renders the same one.
    Edited,
}

pub struct WatchOptions {
    pub load: LoadOptions,
    pub subject: Subject,
    /// The PNG each good round writes (atomically).
    pub out: PathBuf,
    /// The preview's size (the standard scene; a scene keeps its own).
    pub size: u32,
    /// Saves closer together than this are one round.
    pub debounce: Duration,
    /// Stop after this many rounds (`None`: until killed).
    pub rounds: Option<u64>,
}

/// One round's outcome, as printed.
#[derive(Clone, Debug, PartialEq)]
pub enum Round {
    /// The preview was written: times in ms (load, render and write).
    Wrote {
        /// What was rendered: the scene's path or the material's name.
        what: String,
        load_ms: f64,
        total_ms: f64,
        compiled: usize,
    },
    /// The project or scene has mistakes: the rendered diagnostics.
    Failed(String),
}

/// Loads the project and renders the subject into `out`; for
/// [`Subject::Edited`], `edited` holds the material last saved (updated
/// from `changed`, the paths this round's saves touched).
pub fn round(
    gpu: Gpu,
    opts: &WatchOptions,
    changed: &[PathBuf],
    edited: &mut Option<String>,
) -> (Gpu, Round) {
    let (gpu, round, _) = round_reading(gpu, opts, changed, edited);
    (gpu, round)
}

/// As [`round`], with the files the scene read besides itself (its
/// models and images), which the loop watches too.
fn round_reading(
    gpu: Gpu,
    opts: &WatchOptions,
    changed: &[PathBuf],
    edited: &mut Option<String>,
) -> (Gpu, Round, Vec<PathBuf>) {
    let t0 = Instant::now();
    let mut project = match Project::load(&opts.load) {
        Ok(p) => p,
        Err(report) => return (gpu, Round::Failed(report.render()), Vec::new()),
    };
    let load_ms = t0.elapsed().as_secs_f64() * 1e3;
    let mut what = String::new();
    let scene = match &opts.subject {
        Subject::Scene(path) => {
            what = path.display().to_string();
            load_scene(&mut project, path)
        }
        Subject::Material(name) => {
            what.clone_from(name);
            material_preview(&mut project, name, opts.size)
        }
        Subject::Edited => {
            let saved = project.materials.concrete().find(|m| {
                let file = std::fs::canonicalize(project.sources.name(m.file)).ok();
                changed
                    .iter()
                    .any(|c| file.is_some() && std::fs::canonicalize(c).ok() == file)
            });
            if let Some(m) = saved {
                *edited = Some(m.name.clone());
            }
            let name = edited
                .clone()
                .or_else(|| project.materials.concrete().map(|m| m.name.clone()).min());
            match name {
                Some(n) => {
                    what.clone_from(&n);
                    material_preview(&mut project, &n, opts.size)
                }
                None => Err("error: the project has no concrete material to preview".into()),
            }
        }
    };
    let scene = match scene {
        Ok(s) => s,
        Err(d) => return (gpu, Round::Failed(d), Vec::new()),
    };
    let inputs = glaze_compile::scene_inputs(&project.sources, &scene);
    let project = std::sync::Arc::new(project);
    let mut renderer = Renderer::new(gpu, std::sync::Arc::clone(&project));
    let result = renderer.render_display(&scene);
    let outcome = match result {
        Ok((img, report)) => match glaze_compile::write_atomic(&opts.out, &img.png()) {
            Ok(()) => Round::Wrote {
                what,
                load_ms,
                total_ms: t0.elapsed().as_secs_f64() * 1e3,
                compiled: report.compiled.len(),
            },
            Err(e) => Round::Failed(format!("error: cannot write `{}`: {e}", opts.out.display())),
        },
        Err(e) => Round::Failed(match e.diagnostic() {
            Some(d) => project.sources.render(&[d]),
            None => format!("error: {e}"),
        }),
    };
    (renderer.into_gpu(), outcome, inputs)
}

fn material_preview(
    project: &mut Project,
    name: &str,
    size: u32,
) -> Result<glaze_scene::Scene, String> {
    match project.materials.get(name).cloned() {
        Some(m) => crate::preview::scene(project, &m, &[], size),
        None => Err(format!("error: no material `{name}` in the project")),
    }
}

/// A scene read and checked, or its diagnostics rendered.
pub fn load_scene(project: &mut Project, path: &Path) -> Result<glaze_scene::Scene, String> {
    glaze_compile::load_scene(project, path).map_err(|e| project.sources.render(&e.0))
}

/// Runs rounds until `opts.rounds` or forever: one now, then one per
/// debounced burst of changes; `report` sees each round as it ends.
pub fn watch(
    gpu: Gpu,
    opts: &WatchOptions,
    mut report: impl FnMut(u64, &Round),
) -> Result<(), String> {
    let mut watched = vec![opts.load.materials.clone(), opts.load.templates.clone()];
    if let Subject::Scene(s) = &opts.subject {
        watched.push(s.clone());
    }
    let mut changes = Changes::new(&watched)?;
    let out = std::fs::canonicalize(opts.out.parent().unwrap_or(Path::new(".")))
        .ok()
        .map(|d| d.join(opts.out.file_name().unwrap_or_default()));
    let mut gpu = Some(gpu);
    let mut n = 0u64;
    let mut changed: Vec<PathBuf> = Vec::new();
    let mut edited = None;
    loop {
        n += 1;
        let (g, r, inputs) = round_reading(
            gpu.take().expect("the GPU is back after each round"),
            opts,
            &changed,
            &mut edited,
        );
        gpu = Some(g);
        // A model or image the scene reads is watched from the round that
        // first read it (one that is missing is the round's error).
        for p in inputs.iter().filter(|p| p.exists()) {
            changes.add(p)?;
        }
        report(n, &r);
        if opts.rounds.is_some_and(|max| n >= max) {
            return Ok(());
        }
        // Wait for a change that is not our own output, then let the
        // burst settle.
        changed.clear();
        loop {
            let paths = changes.recv()?;
            changed.extend(paths.iter().cloned());
            let ours = |p: &PathBuf| {
                out.as_ref()
                    .is_some_and(|o| std::fs::canonicalize(p).ok().as_ref() == Some(o))
                    || p.file_name().is_some_and(|f| {
                        let f = f.to_string_lossy();
                        f.starts_with('.') && f.contains(".tmp-")
                    })
            };
            if paths.iter().any(|p| !ours(p)) {
                break;
            }
        }
        changes.settle(opts.debounce, &mut changed);
    }
}
