//! A glTF material read into `standard` (glaze-scene's `GLTF_MATERIAL`):
//! its factors into the parameters of the same meaning, its textures —
//! images embedded in the file or beside it — into the texture
//! parameters (turning on the features they declare), its `alphaMode`
//! onto the object's blending. What the scene set itself stays as it is.
//!
//! The names are glTF's, mapped once here; a parameter the project's
//! `standard` lacks is skipped with a warning, never guessed.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use glaze_diag::{Diagnostic, FileId, Loc};
use glaze_gltf::{AlphaMode, ImageData, MaterialDef, Model, TextureRef};
use glaze_material::{Material, TextureSource};
use glaze_scene::{Blend, Object, ObjectTexture};
use glaze_texture::Texels;

/// Embedded images decoded once per file and image.
#[derive(Default)]
pub(crate) struct Images(BTreeMap<(PathBuf, usize), Option<Arc<Texels>>>);

/// The model being imported and where it came from.
pub(crate) struct Import<'a> {
    pub model: &'a Model,
    /// Its JSON among the sources (a texture's `from`, diagnostics' file).
    pub json: FileId,
    pub file: &'a Path,
    /// The scene line that named the model.
    pub at: &'a Loc,
}

impl Import<'_> {
    fn warn(&self, message: String) -> Diagnostic {
        Diagnostic::warning()
            .with_message(format!("the mesh `{}`: {message}", self.file.display()))
            .with_labels(vec![self.at.primary("named here")])
    }

    /// `def` into object `o` of material `m`.
    pub(crate) fn apply(
        &self,
        def: &MaterialDef,
        m: &Material,
        o: &mut Object,
        images: &mut Images,
        errors: &mut Vec<Diagnostic>,
        warnings: &mut Vec<Diagnostic>,
    ) {
        let [r, g, b, a] = def.base_color;
        let params: [(&str, Vec<f64>); 7] = [
            ("base_color", vec![r, g, b]),
            ("alpha", vec![a]),
            ("metallic", vec![def.metallic]),
            ("roughness", vec![def.roughness]),
            ("emissive", def.emissive.to_vec()),
            ("normal_scale", vec![def.normal_scale]),
            ("occlusion_strength", vec![def.occlusion_strength]),
        ];
        for (name, mut value) in params {
            if o.set_in_scene.contains(name) {
                continue;
            }
            let Some(p) = m.params.get(name) else {
                warnings.push(self.warn(format!(
                    "`{}` has no parameter `{name}`: {}'s value is not shown",
                    m.name,
                    def.label()
                )));
                continue;
            };
            if value.len() != p.ty.components() {
                warnings.push(self.warn(format!(
                    "`{}`'s `{name}` has {} components, not glTF's {}: {}'s value is not shown",
                    m.name,
                    p.ty.components(),
                    value.len(),
                    def.label()
                )));
                continue;
            }
            let (lo, hi) = (p.min.unwrap_or(f64::MIN), p.max.unwrap_or(f64::MAX));
            if value.iter().any(|x| !(lo..=hi).contains(x)) {
                warnings.push(self.warn(format!(
                    "{}'s {name} {value:?} is outside `{}`'s range; clamped to it",
                    def.label(),
                    m.name
                )));
                value.iter_mut().for_each(|x| *x = x.clamp(lo, hi));
            }
            o.params.insert(name.to_string(), value);
        }
        let textures: [(&str, Option<&TextureRef>); 5] = [
            ("base_color_texture", def.base_color_texture.as_ref()),
            (
                "metallic_roughness_texture",
                def.metallic_roughness_texture.as_ref(),
            ),
            ("normal_texture", def.normal_texture.as_ref()),
            ("occlusion_texture", def.occlusion_texture.as_ref()),
            ("emissive_texture", def.emissive_texture.as_ref()),
        ];
        for (name, t) in textures {
            let Some(t) = t else { continue };
            if o.set_in_scene.contains(name) {
                continue;
            }
            let Some(decl) = m.textures.get(name) else {
                warnings.push(self.warn(format!(
                    "`{}` has no texture `{name}`: {}'s is not shown",
                    m.name,
                    def.label()
                )));
                continue;
            };
            match self.texture(t, decl, images) {
                Ok(x) => o.set_texture(m, name, x),
                Err(d) => errors.push(d),
            }
        }
        // The scene's own blending wins; else glTF's alpha mode.
        if o.blend_loc.is_none() && o.alpha_cutoff.is_none() {
            match def.alpha_mode {
                AlphaMode::Opaque => {}
                AlphaMode::Mask { cutoff } => o.alpha_cutoff = Some(cutoff.clamp(0.0, 1.0)),
                AlphaMode::Blend => o.blend = Blend::Over,
            }
        }
    }

    /// The object texture of `t`, in the colour space `standard`
    /// declares for it (glTF's: sRGB colour, linear data).
    fn texture(
        &self,
        t: &TextureRef,
        decl: &glaze_material::TextureParam,
        images: &mut Images,
    ) -> Result<ObjectTexture, Diagnostic> {
        let mut x = ObjectTexture::default_of(decl);
        x.sampling = t.sampling;
        x.loc = self.at.clone();
        let fail = |message: String| {
            Diagnostic::error()
                .with_message(format!(
                    "the mesh `{}`: image {} cannot be read: {message}",
                    self.file.display(),
                    t.image
                ))
                .with_labels(vec![self.at.primary("named here")])
        };
        match self.model.images.get(t.image).and_then(Option::as_ref) {
            Some(ImageData::Uri { uri, at }) => {
                let dir = self.file.parent().unwrap_or(Path::new(""));
                let path = crate::paths::model_relative(dir, uri).map_err(fail)?;
                if let Some(r) = at {
                    x.loc = Loc::new(self.json, r.clone());
                }
                x.source = TextureSource::File {
                    path,
                    from: self.json,
                };
                x.texels = None; // read by load_scene_textures
            }
            Some(ImageData::Bytes(bytes)) => {
                let texels = images
                    .0
                    .entry((self.file.to_path_buf(), t.image))
                    .or_insert_with(|| glaze_texture::decode(bytes).ok().map(Arc::new))
                    .clone();
                let texels = match texels {
                    Some(t) => t,
                    None => {
                        let e = glaze_texture::decode(bytes)
                            .err()
                            .map_or_else(|| "it cannot be decoded".into(), |e| e.to_string());
                        return Err(fail(e));
                    }
                };
                x.source = TextureSource::Embedded {
                    file: self.json,
                    image: t.image,
                };
                x.texels = Some(texels);
            }
            None => return Err(fail("the file holds no such image".into())),
        }
        Ok(x)
    }
}
