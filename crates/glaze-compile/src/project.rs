//! Reading a project from disk: template files, `library.toml`, material
//! files and the WGSL files materials bring. All of glaze's file reading
//! happens here; the crates before it only see text.

use std::path::{Path, PathBuf};

use glaze_diag::{Diagnostic, FileId, Sources, ToDiagnostic};
use glaze_graph::{GraphError, MaterialGraph};
use glaze_material::{Material, MaterialSet, load_materials, material_name};
use glaze_template::{Library, LibraryBuilder};

/// Diagnostics together with the sources they point into.
pub struct Report {
    pub sources: Sources,
    pub diagnostics: Vec<Diagnostic>,
}

impl Report {
    pub fn render(&self) -> String {
        self.sources.render(&self.diagnostics)
    }
}

impl std::fmt::Debug for Report {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.render())
    }
}

/// A loaded, checked project.
pub struct Project {
    pub sources: Sources,
    pub library: Library,
    pub materials: MaterialSet,
}

fn io_error(path: &Path, e: impl std::fmt::Display) -> Diagnostic {
    Diagnostic::error().with_message(format!("cannot read `{}`: {e}", path.display()))
}

/// Files under `dir` with extension `ext`, recursively, sorted by path so
/// that loading order (and so every later order) is the same everywhere.
fn files_with_ext(dir: &Path, ext: &str, out: &mut Vec<PathBuf>) -> Result<(), Diagnostic> {
    let entries = std::fs::read_dir(dir).map_err(|e| io_error(dir, e))?;
    for entry in entries {
        let path = entry.map_err(|e| io_error(dir, e))?.path();
        if path.is_dir() {
            files_with_ext(&path, ext, out)?;
        } else if path.extension().is_some_and(|e| e == ext) {
            out.push(path);
        }
    }
    out.sort();
    Ok(())
}

/// What to load: the two directories, and files given on their own
/// (`glaze check FILE...`) that join or replace what the directories hold.
#[derive(Clone, Debug, Default)]
pub struct LoadOptions {
    pub materials: PathBuf,
    pub templates: PathBuf,
    pub extra_files: Vec<PathBuf>,
}

impl LoadOptions {
    pub fn new(materials: impl Into<PathBuf>, templates: impl Into<PathBuf>) -> Self {
        Self {
            materials: materials.into(),
            templates: templates.into(),
            extra_files: Vec::new(),
        }
    }
}

fn display(path: &Path) -> String {
    path.to_string_lossy().replace('\\', "/")
}

fn same_file(a: &Path, b: &Path) -> bool {
    match (a.canonicalize(), b.canonicalize()) {
        (Ok(a), Ok(b)) => a == b,
        _ => a == b,
    }
}

impl Project {
    /// Loads and checks everything; every problem found is reported, not
    /// just the first.
    pub fn load(opts: &LoadOptions) -> Result<Project, Report> {
        let mut sources = Sources::default();
        let mut diagnostics = Vec::new();
        let read = |sources: &mut Sources, path: &Path, diags: &mut Vec<Diagnostic>| {
            match std::fs::read_to_string(path) {
                Ok(text) => Some(sources.add(display(path), text)),
                Err(e) => {
                    diags.push(io_error(path, e));
                    None
                }
            }
        };

        let mut template_paths = Vec::new();
        if let Err(d) = files_with_ext(&opts.templates, "wgsl", &mut template_paths) {
            diagnostics.push(d);
        }
        let mut material_paths = Vec::new();
        if let Err(d) = files_with_ext(&opts.materials, "toml", &mut material_paths) {
            diagnostics.push(d);
        }
        let mut manifest_path = opts.templates.join("library.toml");
        for extra in &opts.extra_files {
            let is = |e: &str| extra.extension().is_some_and(|x| x == e);
            if extra.file_name().is_some_and(|n| n == "library.toml") {
                manifest_path = extra.clone();
            } else if is("wgsl") {
                if !template_paths.iter().any(|p| same_file(p, extra)) {
                    template_paths.push(extra.clone());
                }
            } else if is("toml") {
                // A material given on its own replaces the project's
                // material of the same name.
                let name = material_name(&display(extra));
                material_paths.retain(|p| material_name(&display(p)) != name);
                material_paths.push(extra.clone());
            } else {
                diagnostics.push(Diagnostic::error().with_message(format!(
                    "`{}` is neither a material (.toml) nor a template (.wgsl)",
                    extra.display()
                )));
            }
        }

        let mut builder = LibraryBuilder::default();
        for p in &template_paths {
            if let Some(f) = read(&mut sources, p, &mut diagnostics) {
                builder.add_wgsl(f, sources.text(f));
            }
        }
        if let Some(f) = read(&mut sources, &manifest_path, &mut diagnostics) {
            builder.set_manifest(f, sources.text(f));
        }
        let material_files: Vec<FileId> = material_paths
            .iter()
            .filter_map(|p| read(&mut sources, p, &mut diagnostics))
            .collect();
        let (materials, errors) = load_materials(&sources, &material_files);
        diagnostics.extend(errors.iter().map(ToDiagnostic::to_diagnostic));

        // WGSL files that materials bring, relative to the material file.
        let mut local: Vec<PathBuf> = Vec::new();
        for m in materials.iter() {
            for w in &m.wgsl {
                let base = Path::new(sources.name(w.from))
                    .parent()
                    .unwrap_or(Path::new(""));
                let path = base.join(&w.path);
                if local.iter().any(|p| same_file(p, &path)) {
                    continue;
                }
                match std::fs::read_to_string(&path) {
                    Ok(text) => {
                        let f = sources.add(display(&path), text);
                        builder.add_wgsl(f, sources.text(f));
                        local.push(path);
                    }
                    Err(e) => diagnostics.push(
                        Diagnostic::error()
                            .with_message(format!("cannot read `{}`: {e}", path.display()))
                            .with_labels(vec![w.loc.primary("named here")]),
                    ),
                }
            }
        }
        let library = match builder.finish() {
            Ok(l) => l,
            Err(errors) => {
                diagnostics.extend(errors.iter().map(ToDiagnostic::to_diagnostic));
                Library::default()
            }
        };
        if !diagnostics.is_empty() {
            return Err(Report {
                sources,
                diagnostics,
            });
        }
        let project = Project {
            sources,
            library,
            materials,
        };
        let graph_errors: Vec<Diagnostic> = project
            .materials
            .iter()
            .filter(|m| !m.is_abstract)
            .filter_map(|m| project.graph(m).err())
            .flatten()
            .map(|e| e.to_diagnostic())
            .collect();
        if graph_errors.is_empty() {
            Ok(project)
        } else {
            Err(Report {
                sources: project.sources,
                diagnostics: graph_errors,
            })
        }
    }

    pub fn graph<'a>(
        &'a self,
        material: &'a Material,
    ) -> Result<MaterialGraph<'a>, Vec<GraphError>> {
        MaterialGraph::build(&self.library, material)
    }
}

/// What `glaze check FILE...` does: loads the project with the files given
/// joining (or replacing) it, then builds in memory every variant of the
/// materials among them, so that a check finds whatever a build would.
/// Returns how many variants were validated.
pub fn check(opts: &LoadOptions, lights: &str) -> Result<usize, Report> {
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
        ..crate::BuildOptions::new(spec)
    };
    match crate::build(&project, &build_opts) {
        Ok(out) => Ok(out.manifest.variants.len()),
        Err(d) => fail(project, d),
    }
}
