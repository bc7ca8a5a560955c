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

/// A loaded, checked project. The runtime shares one (`Arc<Project>`)
/// between an engine, its `Materials` and their fallback worker; a clone
/// is a deep copy.
#[derive(Clone)]
pub struct Project {
    pub sources: Sources,
    pub library: Library,
    pub materials: MaterialSet,
}

fn io_error(path: &Path, e: impl std::fmt::Display) -> Diagnostic {
    Diagnostic::error().with_message(format!("cannot read `{}`: {e}", path.display()))
}

/// The largest source file glaze reads (a template, material,
/// library.toml, scene or miss log): parsing is linear, but a diagnostic
/// or a TOML value tree of a huge file is not cheap, and `/dev/zero` never
/// ends.
pub const MAX_SOURCE_BYTES: u64 = 16 << 20;

/// Directory entries a project walk visits before it stops: a wrong
/// `--templates /` fails in well under a second instead of walking the
/// disk.
pub const MAX_WALK_ENTRIES: usize = 100_000;

/// How deep a project walk descends.
pub const MAX_WALK_DEPTH: usize = 32;

/// Reads a UTF-8 source file of at most `MAX_SOURCE_BYTES`, refusing
/// anything that is not a regular file (a FIFO or a device would block or
/// never end).
pub fn read_source(path: &Path) -> Result<String, String> {
    let bytes = read_bounded(path, MAX_SOURCE_BYTES, "sources")?;
    String::from_utf8(bytes).map_err(|e| format!("it is not UTF-8 text ({e})"))
}

/// The file `path` names, relative to the directory of the file `from`
/// that wrote it (a scene's texture or mesh, a material's texture).
pub fn relative_to(sources: &Sources, from: FileId, path: &str) -> PathBuf {
    Path::new(sources.name(from))
        .parent()
        .unwrap_or(Path::new(""))
        .join(path)
}

/// Reads a regular file of at most `max` bytes (a link is followed to
/// what it names, which must be a regular file too): a FIFO, a device, a
/// directory or a file past `max` is an error, never a read that blocks
/// or does not end; `what` names such files in the error. What glaze reads that it did not write itself — a
/// build's cache entries, a pipeline cache, a merge's parts — comes
/// through here.
pub fn read_bounded(path: &Path, max: u64, what: &str) -> Result<Vec<u8>, String> {
    use std::io::Read;
    let meta = std::fs::metadata(path).map_err(|e| e.to_string())?;
    if !meta.is_file() {
        return Err("it is not a regular file".into());
    }
    let mib = |b: u64| format!("{} MiB", b >> 20);
    if meta.len() > max {
        return Err(format!(
            "it is {} bytes; glaze reads {what} of at most {}",
            meta.len(),
            mib(max)
        ));
    }
    let mut bytes = Vec::new();
    std::fs::File::open(path)
        .map_err(|e| e.to_string())?
        .take(max + 1)
        .read_to_end(&mut bytes)
        .map_err(|e| e.to_string())?;
    if bytes.len() as u64 > max {
        return Err(format!("it grew past {} while being read", mib(max)));
    }
    Ok(bytes)
}

/// Files under `dir` with extension `ext`, recursively, sorted by path so
/// that loading order (and so every later order) is the same everywhere.
/// Directory links are followed once each; a link back into a directory
/// being walked is a loop and an error naming it. The walk is bounded in
/// entries and depth.
fn files_with_ext(dir: &Path, ext: &str, out: &mut Vec<PathBuf>) -> Result<(), Diagnostic> {
    let root = dir.canonicalize().map_err(|e| io_error(dir, e))?;
    let mut visited = vec![root.clone()];
    let mut stack: Vec<(PathBuf, PathBuf, usize)> = vec![(dir.to_path_buf(), root, 0)];
    let mut seen = 0usize;
    while let Some((path, real, depth)) = stack.pop() {
        let entries = std::fs::read_dir(&path).map_err(|e| io_error(&path, e))?;
        for entry in entries {
            let entry = entry.map_err(|e| io_error(&path, e))?;
            seen += 1;
            if seen > MAX_WALK_ENTRIES {
                return Err(Diagnostic::error()
                    .with_message(format!(
                        "`{}` holds more than {MAX_WALK_ENTRIES} entries; is it the project's directory?",
                        dir.display()
                    ))
                    .with_notes(vec![
                        "glaze stops walking a directory that large; point --materials and --templates at the project's folders".into(),
                    ]));
            }
            let p = entry.path();
            let ty = entry.file_type().map_err(|e| io_error(&p, e))?;
            let is_dir = if ty.is_symlink() {
                std::fs::metadata(&p).is_ok_and(|m| m.is_dir())
            } else {
                ty.is_dir()
            };
            if is_dir {
                let target = p.canonicalize().map_err(|e| io_error(&p, e))?;
                if ty.is_symlink() && real.starts_with(&target) {
                    let to = std::fs::read_link(&p).unwrap_or_default();
                    return Err(Diagnostic::error()
                        .with_message(format!(
                            "directory link `{}` (to `{}`) leads back into a directory it is in: a loop",
                            p.display(),
                            to.display()
                        ))
                        .with_notes(vec!["remove the link or point it elsewhere".into()]));
                }
                // A second way to a directory already read: its files are in.
                if visited.contains(&target) {
                    continue;
                }
                if depth + 1 > MAX_WALK_DEPTH {
                    return Err(Diagnostic::error().with_message(format!(
                        "`{}` is more than {MAX_WALK_DEPTH} directories deep under `{}`",
                        p.display(),
                        dir.display()
                    )));
                }
                visited.push(target.clone());
                stack.push((p, target, depth + 1));
            } else if p.extension().is_some_and(|e| e == ext) {
                out.push(p);
            }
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

/// A path a material names, relative to its own directory: no absolute
/// paths, no `..`, and no link leading out of it.
fn local_file(base: &Path, rel: &str) -> Result<PathBuf, &'static str> {
    use std::path::Component;
    let r = Path::new(rel);
    if rel.is_empty()
        || !r
            .components()
            .all(|c| matches!(c, Component::Normal(_) | Component::CurDir))
    {
        return Err("absolute paths and `..` are not allowed");
    }
    let path = base.join(r);
    let dir = if base.as_os_str().is_empty() {
        Path::new(".")
    } else {
        base
    };
    if let (Ok(real), Ok(root)) = (path.canonicalize(), dir.canonicalize())
        && !real.starts_with(&root)
    {
        return Err("this path leads out of the material's directory through a link");
    }
    Ok(path)
}

pub(crate) fn display(path: &Path) -> String {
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
        let read =
            |sources: &mut Sources, path: &Path, diags: &mut Vec<Diagnostic>| match read_source(
                path,
            ) {
                Ok(text) => Some(sources.add(display(path), text)),
                Err(e) => {
                    diags.push(io_error(path, e));
                    None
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
        // A walk that failed found only some files: what they say would
        // be noise after the real problem.
        if !diagnostics.is_empty() {
            return Err(Report {
                sources,
                diagnostics,
            });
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
                let path = match local_file(base, &w.path) {
                    Ok(p) => p,
                    Err(why) => {
                        diagnostics.push(
                            Diagnostic::error()
                                .with_message(format!(
                                    "`{}` is not a file of the material's own directory",
                                    w.path.escape_debug()
                                ))
                                .with_labels(vec![w.loc.primary(why)])
                                .with_notes(vec![
                                    "a material brings WGSL files from its directory or below; put shared templates in the templates directory".into(),
                                ]),
                        );
                        continue;
                    }
                };
                if local.iter().any(|p| same_file(p, &path)) {
                    continue;
                }
                match read_source(&path) {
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
