//! `glaze check`: a project loaded with the files given, and every variant
//! of the materials among them built in memory.

use glaze_diag::Diagnostic;
use glaze_material::material_name;

use crate::project::{LoadOptions, Project, Report, display};

/// What `glaze check FILE...` does: loads the project with the files given
/// joining (or replacing) it, then builds in memory every variant of the
/// materials among them, so that a check finds whatever a build would —
/// a space over `max_variants` included. Returns how many variants were
/// validated.
pub fn check(opts: &LoadOptions, lights: &str, max_variants: u64) -> Result<usize, Report> {
    let project = Project::load(opts)?;
    let fail = |project: Project, diagnostics| {
        Err(Report {
            sources: project.sources,
            diagnostics,
        })
    };
    let names: Vec<String> = opts
        .extra_files
        .iter()
        .filter(|f| f.extension().is_some_and(|e| e == "toml"))
        .map(|f| material_name(&display(f)))
        .filter(|n| project.materials.get(n).is_some_and(|m| !m.is_abstract))
        .collect();
    if names.is_empty() {
        return Ok(0);
    }
    let spec = match crate::LightSpec::parse(lights, &project.library) {
        Ok(s) => s,
        Err(e) => {
            let d = Diagnostic::error().with_message(format!("--lights {e}"));
            return fail(project, vec![d]);
        }
    };
    let build_opts = crate::BuildOptions {
        only: Some(names),
        max_variants,
        ..crate::BuildOptions::new(spec)
    };
    match crate::build(&project, &build_opts) {
        Ok(out) => Ok(out.manifest.variants.len()),
        Err(d) => fail(project, d),
    }
}
