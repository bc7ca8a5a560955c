//! Reading a scene file as the project's sources are read (a regular
//! file, bounded) and checking it against the project: its text joins the
//! project's sources, so its diagnostics quote it. One loader for
//! `glaze render`, `glaze build --scene`, `glaze watch` and the viewer.

use std::path::Path;

use glaze_diag::{Diagnostic, ToDiagnostic};
use glaze_scene::{Scene, SceneContext, parse_scene};

use crate::project::{Project, read_source};

/// A scene that cannot be read, or does not check: its diagnostics
/// (rendered against the project's sources).
#[derive(Debug)]
pub struct SceneLoadError(pub Vec<Diagnostic>);

/// Reads and checks the scene at `path` against `project`.
pub fn load_scene(project: &mut Project, path: &Path) -> Result<Scene, SceneLoadError> {
    let text = read_source(path).map_err(|e| {
        SceneLoadError(vec![
            Diagnostic::error().with_message(format!("cannot read `{}`: {e}", path.display())),
        ])
    })?;
    let file = project
        .sources
        .add(path.to_string_lossy().replace('\\', "/"), text);
    let cx = SceneContext {
        materials: &project.materials,
        library: &project.library,
    };
    let mut scene = parse_scene(file, project.sources.text(file), &cx).map_err(|errors| {
        SceneLoadError(errors.iter().map(ToDiagnostic::to_diagnostic).collect())
    })?;
    crate::meshes::load_scene_meshes(&mut project.sources, &project.materials, &mut scene)
        .map_err(SceneLoadError)?;
    crate::textures::load_scene_textures(&project.sources, &mut scene).map_err(SceneLoadError)?;
    Ok(scene)
}

/// The files a loaded scene read besides itself: its objects' glTF files
/// and image files (each once, in first-use order) — what a watcher of
/// the scene watches too.
pub fn scene_inputs(sources: &glaze_diag::Sources, scene: &Scene) -> Vec<std::path::PathBuf> {
    let mut out: Vec<std::path::PathBuf> = Vec::new();
    let mut add = |p: std::path::PathBuf| {
        if !out.contains(&p) {
            out.push(p);
        }
    };
    for o in &scene.objects {
        if let Some(f) = &o.file_mesh {
            add(crate::project::relative_to(sources, f.from, &f.path));
        }
        for t in o.textures.values() {
            if let glaze_material::TextureSource::File { path, from } = &t.source {
                add(crate::project::relative_to(sources, *from, path));
            }
        }
    }
    out
}

/// What a caller should say about a loaded scene: what its loading found
/// (`Scene::warnings`: a model's extension glaze does not read, ...) and
/// each object that lies entirely outside the camera's view, said rather
/// than drawn silently away.
pub fn scene_warnings(scene: &Scene) -> Vec<Diagnostic> {
    let out_of_view = scene.out_of_view().into_iter().map(|i| {
        Diagnostic::warning()
            .with_message("this object lies entirely outside the camera's view")
            .with_labels(vec![scene.objects[i].loc.primary("not visible")])
            .with_notes(vec![
                "check its translate and scale against the camera's position, target, near and far"
                    .into(),
            ])
    });
    scene.warnings.iter().cloned().chain(out_of_view).collect()
}
