//! The images texture parameters name: where a path points (relative to
//! the file that wrote it), read within a size bound and decoded, each
//! failure a diagnostic naming the file and, where a scene or material
//! wrote the path, that place.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use glaze_diag::{Diagnostic, Loc, Sources};
use glaze_material::{ColorSpace, TextureParam, TextureSource};

use glaze_scene::{ObjectTexture, Scene};
use glaze_texture::Texels;

use crate::manifest::TextureRecord;
use crate::project::{read_bounded, relative_to};

/// The largest image file read: a 16384² RGBA PNG that does not compress.
pub const MAX_TEXTURE_BYTES: u64 = 1 << 30;

/// A texture's manifest record: its default as a colour or a file path
/// relative to where glaze ran (as the sources are named).
pub fn texture_record(sources: &Sources, t: &TextureParam) -> TextureRecord {
    let default = match &t.default {
        TextureSource::Constant(c) => serde_json::json!(c),
        TextureSource::File { path, from } => serde_json::json!({
            "file": relative_to(sources, *from, path).to_string_lossy().replace('\\', "/")
        }),
        TextureSource::Embedded { file, image } => serde_json::json!({
            "file": sources.name(*file), "image": image
        }),
    };
    TextureRecord {
        name: t.name.clone(),
        default,
        color_space: t.color_space.name().into(),
        filter: t.sampling.filter.name().into(),
        anisotropy: t.sampling.anisotropy,
        address: t.sampling.address.name().into(),
    }
}

/// Reads and decodes one image; `at` is where its path was written.
pub fn read_texture(path: &Path, at: Option<&Loc>) -> Result<Texels, Diagnostic> {
    let fail = |message: String| {
        let d = Diagnostic::error().with_message(format!(
            "cannot read the texture `{}`: {message}",
            path.display()
        ));
        match at {
            Some(l) => d.with_labels(vec![l.primary("named here")]),
            None => d,
        }
    };
    let bytes = read_bounded(path, MAX_TEXTURE_BYTES, "images").map_err(fail)?;
    glaze_texture::decode(&bytes).map_err(|e| fail(e.to_string()))
}

/// One image of a frame: a file or a constant in a colour space. The
/// same file in two colour spaces is two textures.
#[derive(Clone, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum TextureId {
    File(PathBuf, ColorSpace),
    /// Image `usize` of a glTF file (its path as the sources name it).
    Embedded(PathBuf, usize, ColorSpace),
    /// The linear colour's codes in the colour space.
    Constant([u8; 4], ColorSpace),
}

impl TextureId {
    pub fn of(sources: &Sources, t: &ObjectTexture) -> Self {
        match &t.source {
            TextureSource::File { path, from } => {
                Self::File(relative_to(sources, *from, path), t.color_space)
            }
            TextureSource::Embedded { file, image } => {
                Self::Embedded(PathBuf::from(sources.name(*file)), *image, t.color_space)
            }
            TextureSource::Constant(c) => {
                Self::Constant(Texels::constant(*c, t.color_space).rgba[0], t.color_space)
            }
        }
    }

    pub fn color_space(&self) -> ColorSpace {
        match self {
            Self::File(_, c) | Self::Embedded(_, _, c) | Self::Constant(_, c) => *c,
        }
    }
}

/// Reads every image the scene's objects name (each file once per colour
/// space) into their `texels`; every failure a diagnostic at the line
/// that named the file.
pub fn load_scene_textures(sources: &Sources, scene: &mut Scene) -> Result<(), Vec<Diagnostic>> {
    let mut read: BTreeMap<PathBuf, Option<Arc<Texels>>> = BTreeMap::new();
    let mut errors = Vec::new();
    for o in &mut scene.objects {
        for t in o.textures.values_mut() {
            let TextureSource::File { path, from } = &t.source else {
                continue;
            };
            let file = relative_to(sources, *from, path);
            let texels = read
                .entry(file.clone())
                .or_insert_with(|| match read_texture(&file, Some(&t.loc)) {
                    Ok(x) => Some(Arc::new(x)),
                    Err(d) => {
                        errors.push(d);
                        None
                    }
                })
                .clone();
            t.texels = texels;
        }
    }
    if errors.is_empty() {
        Ok(())
    } else {
        Err(errors)
    }
}
