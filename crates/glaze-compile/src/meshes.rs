//! The glTF files a scene's objects name: read within a size bound,
//! their external buffers read relative to the file, decoded by
//! glaze-gltf into each object's `file_mesh` (one object per material of
//! the file where it is shaded by `standard`: `crate::import`), then
//! checked to stay where f32 can place them. Each failure is a diagnostic
//! naming the file, at the scene line that named it and, where the file's
//! JSON says it, there too.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use glaze_diag::{Diagnostic, FileId, Loc, Sources, ToDiagnostic};
use glaze_material::MaterialSet;
use glaze_scene::{Mesh, Scene};

use crate::project::{read_bounded, relative_to};

/// The largest glTF, GLB or buffer file read.
pub const MAX_MESH_BYTES: u64 = 1 << 30;

fn buffer_path(dir: &Path, uri: &str) -> Result<PathBuf, String> {
    crate::paths::model_relative(dir, uri).map(|r| dir.join(r))
}

/// Why a glTF file cannot be read: the message, and where its JSON says
/// so (bytes of the JSON text) when that is known.
pub struct GltfReadError {
    pub message: String,
    pub json: Option<String>,
    pub at: Option<std::ops::Range<usize>>,
}

/// Reads and decodes one glTF file: the model and its JSON text (which
/// its warnings' ranges point into).
pub fn read_gltf(path: &Path) -> Result<(glaze_gltf::Model, String), GltfReadError> {
    let plain = |message: String| GltfReadError {
        message,
        json: None,
        at: None,
    };
    let bytes = read_bounded(path, MAX_MESH_BYTES, "meshes").map_err(plain)?;
    let json = glaze_gltf::json_text(&bytes).unwrap_or_default();
    let dir = path.parent().unwrap_or(Path::new("")).to_path_buf();
    let mut read = |uri: &str| -> Result<Vec<u8>, String> {
        let p = buffer_path(&dir, uri)?;
        read_bounded(&p, MAX_MESH_BYTES, "buffers").map_err(|e| format!("`{}`: {e}", p.display()))
    };
    match glaze_gltf::load(&bytes, &mut read) {
        Ok(m) => Ok((m, json)),
        Err(e) => {
            let at = match &e {
                glaze_gltf::GltfError::Extension { at, .. } => at.clone(),
                _ => None,
            };
            Err(GltfReadError {
                message: e.to_string(),
                json: Some(json),
                at,
            })
        }
    }
}

/// A model as the scene loader keeps it: read once per file, its JSON
/// among the sources (so diagnostics quote it), its parts merged for
/// materials that are not the file's.
struct Loaded {
    model: glaze_gltf::Model,
    json: FileId,
    merged: Arc<Mesh>,
    parts: Vec<Arc<Mesh>>,
}

/// Reads every glTF file the scene's objects name (each once) into their
/// `file_mesh`; an object shaded by `standard` (`Object::imports_materials`)
/// becomes one object per material of its file, that material's values
/// set where the scene set none (`crate::import`). Each object's reach is
/// checked with its geometry. Warnings go to `scene.warnings`.
pub fn load_scene_meshes(
    sources: &mut Sources,
    materials: &MaterialSet,
    scene: &mut Scene,
) -> Result<(), Vec<Diagnostic>> {
    let mut read: BTreeMap<PathBuf, Option<Loaded>> = BTreeMap::new();
    let mut errors = Vec::new();
    let mut images = crate::import::Images::default();
    let mut objects = Vec::with_capacity(scene.objects.len());
    for o in std::mem::take(&mut scene.objects) {
        let Some(f) = o.file_mesh.as_ref() else {
            objects.push(o);
            continue;
        };
        let file = relative_to(sources, f.from, &f.path);
        let loc = f.loc.clone();
        let loaded = read.entry(file.clone()).or_insert_with(|| {
            let name = file.to_string_lossy().replace('\\', "/");
            match read_gltf(&file) {
                Ok((model, json)) => {
                    let json = sources.add(name, json);
                    for w in &model.warnings {
                        scene.warnings.push(located(
                            Diagnostic::warning(),
                            &file,
                            &w.message,
                            w.at.clone().map(|r| Loc::new(json, r)),
                            &loc,
                        ));
                    }
                    Some(Loaded {
                        merged: Arc::new(model.mesh()),
                        parts: model
                            .parts
                            .iter()
                            .map(|p| Arc::new(p.mesh.clone()))
                            .collect(),
                        model,
                        json,
                    })
                }
                Err(e) => {
                    let at = match (e.json, e.at) {
                        (Some(text), Some(r)) => Some(Loc::new(sources.add(name, text), r)),
                        _ => None,
                    };
                    errors.push(located(Diagnostic::error(), &file, &e.message, at, &loc));
                    None
                }
            }
        });
        let Some(loaded) = loaded else {
            objects.push(o);
            continue;
        };
        let shaded: Vec<glaze_scene::Object> = match materials.get(&o.material) {
            Some(m) if o.imports_materials() => loaded
                .model
                .parts
                .iter()
                .zip(&loaded.parts)
                .map(|(part, mesh)| {
                    let mut x = o.clone();
                    x.file_mesh.as_mut().expect("a file mesh").mesh = Some(mesh.clone());
                    let def = loaded.model.material_of(part);
                    let cx = crate::import::Import {
                        model: &loaded.model,
                        json: loaded.json,
                        file: &file,
                        at: &loc,
                    };
                    cx.apply(
                        &def,
                        m,
                        &mut x,
                        &mut images,
                        &mut errors,
                        &mut scene.warnings,
                    );
                    x
                })
                .collect(),
            _ => {
                let mut x = o;
                x.file_mesh.as_mut().expect("a file mesh").mesh = Some(loaded.merged.clone());
                vec![x]
            }
        };
        for x in shaded {
            if let Err(e) = glaze_scene::check_reach(&x.mesh_data(), x.transform, loc.clone()) {
                errors.push(e.to_diagnostic());
            }
            objects.push(x);
        }
    }
    scene.objects = objects;
    if errors.is_empty() {
        Ok(())
    } else {
        Err(errors)
    }
}

/// A diagnostic about the model `file`: at its JSON where `at` knows the
/// place, and at the scene line that named the file.
fn located(d: Diagnostic, file: &Path, message: &str, at: Option<Loc>, named: &Loc) -> Diagnostic {
    let mut labels = Vec::new();
    if let Some(at) = at {
        labels.push(at.primary("here"));
        labels.push(named.secondary("the model named here"));
    } else {
        labels.push(named.primary("named here"));
    }
    d.with_message(format!("the mesh `{}`: {message}", file.display()))
        .with_labels(labels)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn buffer_uris_are_percent_decoded_and_kept_inside() {
        let d = Path::new("models");
        assert_eq!(buffer_path(d, "a%20b.bin").unwrap(), d.join("a b.bin"));
        // A `%` before a multi-byte character, or at the end, is literal.
        assert_eq!(buffer_path(d, "x%é.bin").unwrap(), d.join("x%é.bin"));
        assert_eq!(buffer_path(d, "x%4").unwrap(), d.join("x%4"));
        for bad in ["../a.bin", "/etc/passwd", "http://x/y.bin", "a/%2E%2E/b"] {
            assert!(buffer_path(d, bad).is_err(), "{bad}");
        }
        // A link out of the directory is refused like `..`.
        let root = std::env::temp_dir().join(format!("glaze-buffer-link-{}", std::process::id()));
        std::fs::create_dir_all(root.join("model")).unwrap();
        std::fs::write(root.join("secret.bin"), b"x").unwrap();
        #[cfg(unix)]
        {
            std::os::unix::fs::symlink(root.join("secret.bin"), root.join("model/link.bin"))
                .unwrap();
            assert!(buffer_path(&root.join("model"), "link.bin").is_err());
        }
        std::fs::write(root.join("model/ok.bin"), b"x").unwrap();
        assert!(buffer_path(&root.join("model"), "ok.bin").is_ok());
        std::fs::remove_dir_all(&root).ok();
    }
}
