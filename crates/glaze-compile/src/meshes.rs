//! The glTF files a scene's objects name: read within a size bound,
//! their external buffers read relative to the file, decoded by
//! glaze-gltf into each object's `file_mesh`, then checked to stay where
//! f32 can place them. Each failure is a diagnostic naming the file, at
//! the scene line that named it.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use glaze_diag::{Diagnostic, Sources, ToDiagnostic};
use glaze_scene::{Mesh, Scene};

use crate::project::read_bounded;
use crate::textures::texture_path;

/// The largest glTF, GLB or buffer file read.
pub const MAX_MESH_BYTES: u64 = 1 << 30;

/// `uri` percent-decoded (glTF URIs are RFC 3986), refused if it leaves
/// the directory of the file that names it.
fn buffer_path(dir: &Path, uri: &str) -> Result<PathBuf, String> {
    let hex = |b: u8| (b as char).to_digit(16).map(|d| d as u8);
    let mut bytes = Vec::with_capacity(uri.len());
    let raw = uri.as_bytes();
    let mut i = 0;
    while i < raw.len() {
        // Bytes, not chars: a `%` before a multi-byte character is kept as
        // it is, never sliced through.
        match (
            raw[i],
            raw.get(i + 1).and_then(|&b| hex(b)),
            raw.get(i + 2).and_then(|&b| hex(b)),
        ) {
            (b'%', Some(h), Some(l)) => {
                bytes.push(h * 16 + l);
                i += 3;
            }
            (b, _, _) => {
                bytes.push(b);
                i += 1;
            }
        }
    }
    let decoded = String::from_utf8(bytes).map_err(|_| format!("`{uri}` is not UTF-8"))?;
    let rel = Path::new(&decoded);
    if rel.is_absolute()
        || decoded.contains("://")
        || rel
            .components()
            .any(|c| matches!(c, std::path::Component::ParentDir))
    {
        return Err(format!(
            "`{uri}` is not a path inside the file's directory (glaze reads no other)"
        ));
    }
    Ok(dir.join(rel))
}

/// Reads and decodes one glTF file.
pub fn read_gltf(path: &Path) -> Result<Mesh, String> {
    let bytes = read_bounded(path, MAX_MESH_BYTES, "meshes")?;
    let dir = path.parent().unwrap_or(Path::new("")).to_path_buf();
    let mut read = |uri: &str| -> Result<Vec<u8>, String> {
        let p = buffer_path(&dir, uri)?;
        read_bounded(&p, MAX_MESH_BYTES, "buffers").map_err(|e| format!("`{}`: {e}", p.display()))
    };
    glaze_gltf::load(&bytes, &mut read).map_err(|e| e.to_string())
}

/// Reads every glTF file the scene's objects name (each once) into their
/// `file_mesh`, and checks each object's reach with its geometry.
pub fn load_scene_meshes(sources: &Sources, scene: &mut Scene) -> Result<(), Vec<Diagnostic>> {
    let mut read: BTreeMap<PathBuf, Option<Arc<Mesh>>> = BTreeMap::new();
    let mut errors = Vec::new();
    for o in &mut scene.objects {
        let Some(f) = o.file_mesh.as_mut() else {
            continue;
        };
        let file = texture_path(sources, f.from, &f.path);
        let loc = f.loc.clone();
        let mesh = read
            .entry(file.clone())
            .or_insert_with(|| match read_gltf(&file) {
                Ok(m) => Some(Arc::new(m)),
                Err(message) => {
                    errors.push(
                        Diagnostic::error()
                            .with_message(format!(
                                "cannot read the mesh `{}`: {message}",
                                file.display()
                            ))
                            .with_labels(vec![loc.primary("named here")]),
                    );
                    None
                }
            })
            .clone();
        if let Some(m) = &mesh
            && let Err(e) = glaze_scene::check_reach(m, o.transform, loc)
        {
            errors.push(e.to_diagnostic());
        }
        f.mesh = mesh;
    }
    if errors.is_empty() {
        Ok(())
    } else {
        Err(errors)
    }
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
    }
}
