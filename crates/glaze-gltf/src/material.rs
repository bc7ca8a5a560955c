//! The materials of a glTF file as plain data: glTF 2.0's metallic-
//! roughness factors and textures (each with its sampler and
//! `KHR_texture_transform`), `KHR_materials_emissive_strength` folded into
//! the emissive factor, and the images those textures read.

use std::ops::Range;

use glaze_material::{Address, Filter, Sampling};
use glaze_scene::Mesh;

use crate::{GltfError, Warning, span_of};

/// glTF's `alphaMode`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum AlphaMode {
    /// Alpha ignored.
    Opaque,
    /// Opaque where alpha ≥ `cutoff` (default 0.5), absent elsewhere.
    Mask { cutoff: f64 },
    /// Blended over what is behind.
    Blend,
}

/// `KHR_texture_transform`: uv' = T(offset) · R(rotation) · S(scale) · uv,
/// R rotating by `rotation` radians as the extension defines it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct UvTransform {
    pub offset: [f64; 2],
    pub rotation: f64,
    pub scale: [f64; 2],
}

impl UvTransform {
    pub const IDENTITY: Self = Self {
        offset: [0.0, 0.0],
        rotation: 0.0,
        scale: [1.0, 1.0],
    };

    /// The extension's matrix applied to `uv` (its README:
    /// `translation * rotation * scale`, rotation = [[c, s], [−s, c]]).
    pub fn apply(&self, uv: [f32; 2]) -> [f32; 2] {
        let (s, c) = self.rotation.sin_cos();
        let (u, v) = (uv[0] as f64 * self.scale[0], uv[1] as f64 * self.scale[1]);
        [
            (c * u + s * v + self.offset[0]) as f32,
            (-s * u + c * v + self.offset[1]) as f32,
        ]
    }
}

/// A material's reference to a texture.
#[derive(Clone, Debug, PartialEq)]
pub struct TextureRef {
    /// The image's index among [`crate::Model::images`].
    pub image: usize,
    /// The texture's sampler as glaze's (glTF's default: trilinear,
    /// repeat).
    pub sampling: Sampling,
    /// Its `texCoord` (after the transform's override); glaze reads set 0.
    pub tex_coord: u32,
    pub transform: UvTransform,
}

/// One glTF material, every field resolved to its value (defaults
/// included).
#[derive(Clone, Debug, PartialEq)]
pub struct MaterialDef {
    pub index: Option<usize>,
    pub name: Option<String>,
    /// `baseColorFactor`: linear RGB and alpha.
    pub base_color: [f64; 4],
    pub metallic: f64,
    pub roughness: f64,
    /// `emissiveFactor` × `KHR_materials_emissive_strength`.
    pub emissive: [f64; 3],
    pub base_color_texture: Option<TextureRef>,
    pub metallic_roughness_texture: Option<TextureRef>,
    pub normal_texture: Option<TextureRef>,
    pub normal_scale: f64,
    pub occlusion_texture: Option<TextureRef>,
    pub occlusion_strength: f64,
    pub emissive_texture: Option<TextureRef>,
    pub alpha_mode: AlphaMode,
    pub double_sided: bool,
}

impl Default for MaterialDef {
    /// glTF's default material: every property at its default.
    fn default() -> Self {
        Self {
            index: None,
            name: None,
            base_color: [1.0; 4],
            metallic: 1.0,
            roughness: 1.0,
            emissive: [0.0; 3],
            base_color_texture: None,
            metallic_roughness_texture: None,
            normal_texture: None,
            normal_scale: 1.0,
            occlusion_texture: None,
            occlusion_strength: 1.0,
            emissive_texture: None,
            alpha_mode: AlphaMode::Opaque,
            double_sided: false,
        }
    }
}

impl MaterialDef {
    /// Its textures by glTF's names, in a fixed order.
    pub fn textures(&self) -> [(&'static str, Option<&TextureRef>); 5] {
        [
            ("baseColorTexture", self.base_color_texture.as_ref()),
            (
                "metallicRoughnessTexture",
                self.metallic_roughness_texture.as_ref(),
            ),
            ("normalTexture", self.normal_texture.as_ref()),
            ("occlusionTexture", self.occlusion_texture.as_ref()),
            ("emissiveTexture", self.emissive_texture.as_ref()),
        ]
    }

    /// How messages name it: `material 2 ("Brass")`, or glTF's default.
    pub fn label(&self) -> String {
        match (self.index, &self.name) {
            (Some(i), Some(n)) => format!("material {i} (\"{n}\")"),
            (Some(i), None) => format!("material {i}"),
            (None, _) => "the default material".into(),
        }
    }
}

/// An image's encoded bytes, or the URI of a file beside the model
/// (undecoded, as the JSON writes it).
#[derive(Clone, Debug, PartialEq)]
pub enum ImageData {
    Bytes(Vec<u8>),
    Uri {
        uri: String,
        /// Where the JSON writes it (bytes of [`crate::json_text`]).
        at: Option<Range<usize>>,
    },
}

fn sampling(s: gltf::texture::Sampler<'_>, what: &str, warnings: &mut Vec<Warning>) -> Sampling {
    use gltf::texture::{MagFilter, MinFilter, WrappingMode};
    // glaze's filters are one per sampler: nearest only where both
    // filters are, bilinear where minification reads no mips.
    let filter = match (s.mag_filter(), s.min_filter()) {
        (
            Some(MagFilter::Nearest),
            None | Some(MinFilter::Nearest | MinFilter::NearestMipmapNearest),
        ) => Filter::Nearest,
        (_, Some(MinFilter::Nearest | MinFilter::Linear)) => Filter::Bilinear,
        _ => Filter::Trilinear,
    };
    let address = |w: WrappingMode| match w {
        WrappingMode::Repeat => Address::Repeat,
        WrappingMode::ClampToEdge => Address::Clamp,
        WrappingMode::MirroredRepeat => Address::Mirror,
    };
    let (s_mode, t_mode) = (address(s.wrap_s()), address(s.wrap_t()));
    if s_mode != t_mode {
        warnings.push(Warning {
            message: format!(
                "{what}'s sampler wraps s by {} and t by {}; glaze addresses both axes alike and uses {}",
                s_mode.name(),
                t_mode.name(),
                s_mode.name()
            ),
            at: None,
        });
    }
    Sampling {
        filter,
        anisotropy: 1,
        address: s_mode,
    }
}

fn info(
    t: gltf::texture::Texture<'_>,
    tex_coord: u32,
    transform: Option<UvTransform>,
    transform_tex_coord: Option<u32>,
    what: &str,
    warnings: &mut Vec<Warning>,
) -> TextureRef {
    TextureRef {
        image: t.source().index(),
        sampling: sampling(t.sampler(), what, warnings),
        tex_coord: transform_tex_coord.unwrap_or(tex_coord),
        transform: transform.unwrap_or(UvTransform::IDENTITY),
    }
}

fn transform_of(
    t: Option<gltf::texture::TextureTransform<'_>>,
) -> (Option<UvTransform>, Option<u32>) {
    match t {
        Some(t) => (
            Some(UvTransform {
                offset: t.offset().map(f64::from),
                rotation: t.rotation().into(),
                scale: t.scale().map(f64::from),
            }),
            t.tex_coord(),
        ),
        None => (None, None),
    }
}

/// The same from the JSON (gltf 1.4 types it only on plain texture infos,
/// not on the normal and occlusion textures). A malformed field is the
/// extension's default, as a reader that ignored it would show.
fn transform_of_json(v: Option<&gltf::json::Value>) -> (Option<UvTransform>, Option<u32>) {
    let Some(v) = v else {
        return (None, None);
    };
    let pair = |key: &str, default: [f64; 2]| {
        v.get(key)
            .and_then(|a| Some([a.get(0)?.as_f64()?, a.get(1)?.as_f64()?]))
            .unwrap_or(default)
    };
    let t = UvTransform {
        offset: pair("offset", [0.0, 0.0]),
        rotation: v.get("rotation").and_then(|r| r.as_f64()).unwrap_or(0.0),
        scale: pair("scale", [1.0, 1.0]),
    };
    let tex_coord = v
        .get("texCoord")
        .and_then(|c| c.as_u64())
        .and_then(|c| u32::try_from(c).ok());
    (Some(t), tex_coord)
}

/// Every material of the file.
pub(crate) fn materials(gltf: &gltf::Gltf, warnings: &mut Vec<Warning>) -> Vec<MaterialDef> {
    gltf.materials()
        .map(|m| {
            let mut def = MaterialDef {
                index: m.index(),
                name: m.name().map(str::to_string),
                ..MaterialDef::default()
            };
            let label = def.label();
            let pbr = m.pbr_metallic_roughness();
            def.base_color = pbr.base_color_factor().map(f64::from);
            def.metallic = pbr.metallic_factor().into();
            def.roughness = pbr.roughness_factor().into();
            let strength = f64::from(m.emissive_strength().unwrap_or(1.0));
            def.emissive = m.emissive_factor().map(|e| f64::from(e) * strength);
            let mut read = |i: Option<gltf::texture::Info<'_>>, name: &str| {
                i.map(|i| {
                    let (tr, tc) = transform_of(i.texture_transform());
                    let what = format!("{label}'s {name}");
                    info(i.texture(), i.tex_coord(), tr, tc, &what, warnings)
                })
            };
            def.base_color_texture = read(pbr.base_color_texture(), "baseColorTexture");
            def.metallic_roughness_texture =
                read(pbr.metallic_roughness_texture(), "metallicRoughnessTexture");
            def.emissive_texture = read(m.emissive_texture(), "emissiveTexture");
            if let Some(n) = m.normal_texture() {
                def.normal_scale = n.scale().into();
                let (tr, tc) = transform_of_json(n.extension_value("KHR_texture_transform"));
                let what = format!("{label}'s normalTexture");
                def.normal_texture =
                    Some(info(n.texture(), n.tex_coord(), tr, tc, &what, warnings));
            }
            if let Some(o) = m.occlusion_texture() {
                def.occlusion_strength = o.strength().into();
                let (tr, tc) = transform_of_json(o.extension_value("KHR_texture_transform"));
                let what = format!("{label}'s occlusionTexture");
                def.occlusion_texture =
                    Some(info(o.texture(), o.tex_coord(), tr, tc, &what, warnings));
            }
            def.alpha_mode = match m.alpha_mode() {
                gltf::material::AlphaMode::Opaque => AlphaMode::Opaque,
                gltf::material::AlphaMode::Mask => AlphaMode::Mask {
                    cutoff: m.alpha_cutoff().unwrap_or(0.5).into(),
                },
                gltf::material::AlphaMode::Blend => AlphaMode::Blend,
            };
            def.double_sided = m.double_sided();
            def
        })
        .collect()
}

/// The images of the file; the data of those in `used` (a buffer view's
/// bytes, checked against its buffer, or a data URI's), the others `None`.
pub(crate) fn images(
    gltf: &gltf::Gltf,
    buffers: &[Vec<u8>],
    json: &str,
    used: &[usize],
) -> Result<Vec<Option<ImageData>>, GltfError> {
    let root = gltf.as_json();
    let views: Vec<gltf::buffer::View<'_>> = gltf.views().collect();
    let mut out = Vec::with_capacity(root.images.len());
    for (index, im) in root.images.iter().enumerate() {
        if !used.contains(&index) {
            out.push(None);
            continue;
        }
        let fail = |message: String| GltfError::Image { index, message };
        // Read from the JSON: gltf's accessor unwraps a missing mimeType.
        let data = match (&im.buffer_view, &im.uri) {
            (Some(v), _) => {
                let view = views
                    .get(v.value())
                    .ok_or_else(|| fail(format!("buffer view {} does not exist", v.value())))?;
                let buffer = buffers
                    .get(view.buffer().index())
                    .map_or(&[][..], Vec::as_slice);
                let bytes = view
                    .offset()
                    .checked_add(view.length())
                    .and_then(|end| buffer.get(view.offset()..end))
                    .ok_or_else(|| {
                        fail(format!(
                            "buffer view {} ({} bytes from {}) is past its buffer's {} bytes",
                            view.index(),
                            view.length(),
                            view.offset(),
                            buffer.len()
                        ))
                    })?;
                ImageData::Bytes(bytes.to_vec())
            }
            (None, Some(uri)) if uri.starts_with("data:") => {
                ImageData::Bytes(crate::data_uri(uri).map_err(fail)?)
            }
            (None, Some(uri)) => ImageData::Uri {
                uri: uri.clone(),
                at: span_of(json, "images", uri),
            },
            (None, None) => return Err(fail("it has neither a uri nor a bufferView".into())),
        };
        out.push(Some(data));
    }
    Ok(out)
}

/// The part's uvs through its material's texture transform. glaze reads
/// one uv set per vertex, so one transform per material: the first
/// texture's (in [`MaterialDef::textures`] order) that has one; a texture
/// asking for another, or for a uv set other than 0, is a warning.
pub(crate) fn apply_uv_transform(m: &MaterialDef, mesh: &mut Mesh, warnings: &mut Vec<Warning>) {
    let textures: Vec<(&str, &TextureRef)> = m
        .textures()
        .into_iter()
        .filter_map(|(n, t)| t.map(|t| (n, t)))
        .collect();
    for (name, t) in &textures {
        if t.tex_coord != 0 {
            warnings.push(Warning {
                message: format!(
                    "{}'s {name} reads TEXCOORD_{}; glaze reads TEXCOORD_0 and shows it with that",
                    m.label(),
                    t.tex_coord
                ),
                at: None,
            });
        }
    }
    let chosen = textures
        .iter()
        .map(|(_, t)| t.transform)
        .find(|t| *t != UvTransform::IDENTITY);
    let Some(chosen) = chosen else {
        return;
    };
    for (name, t) in &textures {
        if t.transform != chosen {
            warnings.push(Warning {
                message: format!(
                    "{}'s {name} has another KHR_texture_transform than its other textures; glaze applies one per material and shows it with {:?}",
                    m.label(),
                    chosen
                ),
                at: None,
            });
        }
    }
    for uv in &mut mesh.uvs {
        *uv = chosen.apply(*uv);
    }
}
