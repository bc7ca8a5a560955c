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

use crate::project::{read_bounded, relative_to};

/// The largest glTF, GLB or buffer file read.
pub const MAX_MESH_BYTES: u64 = 1 << 30;

/// `uri` percent-decoded (glTF URIs are RFC 3986), refused if it leaves
/// the directory of the file that names it: by its components, and — for
/// a file that exists — through a link (`paths::inside`, the check every
/// other path glaze reads back goes through). A missing file is the
/// read's error, which names it.
fn buffer_path(dir: &Path, uri: &str) -> Result<PathBuf, String> {
    let decoded = percent_encoding::percent_decode_str(uri)
        .decode_utf8()
        .map_err(|_| format!("`{uri}` is not UTF-8"))?;
    let rel = Path::new(decoded.as_ref());
    let outside =
        || format!("`{uri}` is not a path inside the file's directory (glaze reads no other)");
    if decoded.contains("://")
        || !rel.components().all(|c| {
            matches!(
                c,
                std::path::Component::Normal(_) | std::path::Component::CurDir
            )
        })
    {
        return Err(outside());
    }
    let path = dir.join(rel);
    if path.exists() {
        let dir = if dir.as_os_str().is_empty() {
            Path::new(".")
        } else {
            dir
        };
        crate::paths::inside(dir, &decoded).map_err(|e| format!("{}: {e}", outside()))?;
    }
    Ok(path)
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
        let file = relative_to(sources, f.from, &f.path);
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
