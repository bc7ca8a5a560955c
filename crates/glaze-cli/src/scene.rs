//! Scenes on the command line: reading one (with `--width`/`--height`
//! and `--antialias`), and the variants `glaze build --scene/--variants`
//! compiles for it. No GPU: `render.rs` draws.

use std::path::Path;
use std::process::ExitCode;

use glaze_compile::{BuildOutput, KeySpace, MissLog, Project, Specialization, VariantSpec};
use glaze_scene::Scene;

use crate::messages::Messages;

/// Reads and checks a scene; `--width`/`--height` override its output
/// size. Errors and warnings go to `msg`.
pub fn load(
    project: &mut Project,
    path: &Path,
    width: Option<u32>,
    height: Option<u32>,
    msg: Messages,
) -> Result<Scene, ExitCode> {
    let fail = |m: String| msg.error(m);
    let mut scene = glaze_compile::load_scene(project, path)
        .map_err(|e| msg.diagnostics(&project.sources, &e.0))?;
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
    let warnings = glaze_compile::scene_warnings(&scene);
    if !warnings.is_empty() {
        msg.warnings(&project.sources, &warnings);
    }
    Ok(scene)
}

/// How a set of variants (a scene's, a miss log's) is built: as a build
/// would, hoisting or not, in its targets, with its cache.
#[derive(Clone, Copy)]
pub struct SetOptions<'a> {
    pub hoist: bool,
    pub policy: Specialization,
    pub targets: &'a [glaze_compile::Target],
    pub cache: Option<&'a Path>,
    /// Where its errors go.
    pub messages: Messages,
}

/// Compiles exactly the variants the scene's objects need, keyed as a
/// renderer with the same policy keys them.
pub fn build_for(
    project: &Project,
    scene: &Scene,
    b: &SetOptions<'_>,
) -> Result<BuildOutput, ExitCode> {
    let fail = |m: String| b.messages.error(m);
    let keys = KeySpace::new(project, b.policy);
    let counts = scene.light_counts();
    let workflow = scene.workflow(&project.library).ok_or_else(|| {
        fail(format!(
            "library.toml has no encoding `{}`",
            scene.output.encoding
        ))
    })?;
    let mut specs = Vec::with_capacity(scene.objects.len());
    for (i, o) in scene.objects.iter().enumerate() {
        let lights = keys
            .lights(&project.library, o.material_index, &counts)
            .map_err(|e| fail(e.to_string()))?;
        let key = keys.key(o.material_index, &o.features, lights);
        specs.push(
            VariantSpec::new(key, o.features.clone(), scene.fragment_output(i))
                .with_workflow(workflow),
        );
    }
    compile_set(project, b, &specs)
}

/// Compiles exactly the variants a miss log lists: each as the run that
/// recorded it used it, exact counts or dynamic. Anything the log names
/// that this project does not have is an error.
pub fn build_from_log(
    project: &Project,
    path: &Path,
    b: &SetOptions<'_>,
) -> Result<BuildOutput, ExitCode> {
    let fail = |m: String| b.messages.error(m);
    let text = glaze_compile::read_source(path)
        .map_err(|e| fail(format!("cannot read `{}`: {e}", path.display())))?;
    let log = MissLog::from_json(&text)
        .map_err(|e| fail(format!("`{}` is not a miss log: {e}", path.display())))?;
    let specs = log
        .variants
        .iter()
        .map(|v| v.spec(project))
        .collect::<Result<Vec<_>, _>>()
        .map_err(|e| fail(format!("`{}` {e}", path.display())))?;
    compile_set(project, b, &specs)
}

fn compile_set(
    project: &Project,
    b: &SetOptions<'_>,
    specs: &[VariantSpec],
) -> Result<BuildOutput, ExitCode> {
    let SetOptions {
        hoist,
        policy,
        targets,
        cache,
        messages,
    } = *b;
    glaze_compile::build_variants(project, specs, hoist, policy, targets, cache)
        .map_err(|d| messages.diagnostics(&project.sources, &d))
}
