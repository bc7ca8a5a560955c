//! glTF 2.0 models for glaze: the geometry of every triangle primitive
//! of the default scene's nodes (the first scene without a default), one
//! [`Part`] per material, and the materials, samplers and images those
//! parts name, as plain data a caller maps onto its own material.
//!
//! - Each vertex goes through its node's transform (matrix or TRS,
//!   composed down the hierarchy); POSITION, NORMAL, TEXCOORD_0 (float or
//!   normalized integer), TANGENT and indices (u8/u16/u32, or none),
//!   sparse accessors included.
//! - Every accessor is checked against its buffer view and buffer before
//!   it is read (a crafted file is an error naming the accessor, never a
//!   panic or a read past the data); counts are bounded by
//!   [`MAX_VERTICES`] and [`MAX_TRIANGLES`].
//! - Normals are generated flat where a primitive has none; tangents with
//!   MikkTSpace (`mikktspace`) where it has none, from uv = (u, 1 − v) so
//!   that `cross(n, t) · w` points along decreasing v — glTF's normal-map
//!   +y, the convention of glaze's built-in meshes.
//! - A transform with a negative determinant (a mirror) flips winding, as
//!   the specification says, and the tangent's handedness with it.
//! - Materials: `pbrMetallicRoughness` and its textures, `normalTexture`,
//!   `occlusionTexture`, `emissiveTexture`/`emissiveFactor`,
//!   `alphaMode`/`alphaCutoff`, `doubleSided` (its part gains the back
//!   faces: every triangle again, wound the other way, its normal,
//!   tangent and bitangent reversed — what the glTF Sample Viewer does
//!   for a back face — so a renderer that culls back faces draws both
//!   sides with no shader of its own), with
//!   `KHR_texture_transform` (applied to the part's uvs, where it is
//!   exact: the transform is affine) and `KHR_materials_emissive_strength`
//!   ([`SUPPORTED_EXTENSIONS`]). Another extension the file requires is an
//!   error located in its JSON; one it only uses is a [`Warning`].
//!
//! No I/O: external buffers come through the caller's `read`; external
//! images are returned as their URIs.

mod geometry;
mod material;
mod tangents;

use std::ops::Range;

use glam::DMat4;
use glaze_scene::Mesh;

pub use material::{AlphaMode, ImageData, MaterialDef, TextureRef, UvTransform};

/// The most vertices a file may bring (all primitives together).
pub const MAX_VERTICES: usize = 1 << 24;
/// The most triangles a file may bring.
pub const MAX_TRIANGLES: usize = 1 << 24;
/// The deepest node hierarchy followed.
pub const MAX_DEPTH: usize = 64;

/// The extensions glaze reads; a file may require these and no others.
pub const SUPPORTED_EXTENSIONS: [&str; 2] =
    ["KHR_materials_emissive_strength", "KHR_texture_transform"];

/// What is wrong with a glTF file; the caller names the file.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum GltfError {
    #[error("the JSON is malformed at line {line}, column {column}: {message}")]
    Json {
        line: usize,
        column: usize,
        message: String,
    },
    #[error("the file is not valid glTF 2.0: {0}")]
    Invalid(String),
    /// `at`: where the JSON names it (bytes of [`json_text`]).
    #[error("it requires the extension `{name}`, which glaze does not read")]
    Extension {
        name: String,
        at: Option<Range<usize>>,
    },
    #[error("buffer {index} cannot be read: {message}")]
    Buffer { index: usize, message: String },
    #[error("image {index} cannot be read: {message}")]
    Image { index: usize, message: String },
    #[error("mesh {mesh} primitive {primitive}: {message}")]
    Primitive {
        mesh: usize,
        primitive: usize,
        message: String,
    },
    #[error("{what} {count} exceeds the limit of {limit}")]
    TooMany {
        what: &'static str,
        count: usize,
        limit: usize,
    },
    #[error("the node hierarchy is deeper than {MAX_DEPTH} levels (or has a cycle)")]
    TooDeep,
    #[error("the scene has no triangles")]
    Empty,
}

/// Something the file asks for that glaze shows otherwise; `at` is where
/// its JSON says it, where that can be found (bytes of [`json_text`]).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Warning {
    pub message: String,
    pub at: Option<Range<usize>>,
}

/// The triangles of one material, in world space.
#[derive(Debug, Clone)]
pub struct Part {
    /// Its index among [`Model::materials`]; `None` for primitives with
    /// no material (glTF's default material: [`MaterialDef::default`]).
    pub material: Option<usize>,
    /// Its uvs carry the material's `KHR_texture_transform`.
    pub mesh: Mesh,
}

/// A loaded file.
#[derive(Debug, Clone)]
pub struct Model {
    /// One per material the scene's primitives use, in material order
    /// (primitives with no material first).
    pub parts: Vec<Part>,
    /// Every material of the file, by index.
    pub materials: Vec<MaterialDef>,
    /// Every image of the file, by index: the data of those a material
    /// reads, `None` for the others.
    pub images: Vec<Option<ImageData>>,
    pub warnings: Vec<Warning>,
}

impl Model {
    /// Every part as one mesh (for a material that is not the file's).
    pub fn mesh(&self) -> Mesh {
        let mut out = Mesh::default();
        for p in &self.parts {
            let base = out.positions.len() as u32;
            out.positions.extend(&p.mesh.positions);
            out.normals.extend(&p.mesh.normals);
            out.uvs.extend(&p.mesh.uvs);
            out.tangents.extend(&p.mesh.tangents);
            out.indices.extend(p.mesh.indices.iter().map(|i| base + i));
        }
        out
    }

    /// The material of `part` (glTF's default for none).
    pub fn material_of(&self, part: &Part) -> MaterialDef {
        part.material
            .and_then(|i| self.materials.get(i).cloned())
            .unwrap_or_default()
    }
}

/// The JSON of a glTF file (a GLB's JSON chunk), which the byte ranges of
/// errors and warnings point into; `None` if it is neither.
pub fn json_text(bytes: &[u8]) -> Option<String> {
    if bytes.starts_with(b"glTF") {
        let glb = gltf::Glb::from_slice(bytes).ok()?;
        String::from_utf8(glb.json.into_owned()).ok()
    } else {
        String::from_utf8(bytes.to_vec()).ok()
    }
}

/// Where `"value"` first appears after `"key"` in `json`.
pub(crate) fn span_of(json: &str, key: &str, value: &str) -> Option<Range<usize>> {
    let k = json.find(&format!("\"{key}\""))?;
    let quoted = format!("\"{value}\"");
    let at = k + json[k..].find(&quoted)?;
    Some(at..at + quoted.len())
}

/// The model of a glTF or GLB file. `read(uri)` returns an external
/// buffer's bytes (a path relative to the file, percent-decoded); data
/// URIs are decoded here.
pub fn load(
    bytes: &[u8],
    read: &mut dyn FnMut(&str) -> Result<Vec<u8>, String>,
) -> Result<Model, GltfError> {
    let json = json_text(bytes).unwrap_or_default();
    let gltf = parse(bytes, &json)?;
    let mut warnings: Vec<Warning> = gltf
        .extensions_used()
        .filter(|e| !SUPPORTED_EXTENSIONS.contains(e))
        .map(|e| Warning {
            message: format!("it uses the extension `{e}`, which glaze does not read: the model is shown without it"),
            at: span_of(&json, "extensionsUsed", e),
        })
        .collect();
    let buffers = buffers(&gltf, read)?;
    let scene = gltf
        .default_scene()
        .or_else(|| gltf.scenes().next())
        .ok_or_else(|| GltfError::Invalid("it has no scene".into()))?;
    let mut parts = geometry::Parts::default();
    for node in scene.nodes() {
        geometry::visit(&node, DMat4::IDENTITY, 0, &buffers, &mut parts)?;
    }
    if parts.by_material.values().all(|m| m.indices.is_empty()) {
        return Err(GltfError::Empty);
    }
    let materials = material::materials(&gltf, &mut warnings);
    let used: Vec<usize> = parts
        .by_material
        .keys()
        .flatten()
        .flat_map(|&m| {
            materials[m]
                .textures()
                .into_iter()
                .filter_map(|(_, t)| t.map(|t| t.image))
        })
        .collect();
    let images = material::images(&gltf, &buffers, &json, &used)?;
    let parts = parts
        .by_material
        .into_iter()
        .map(|(material, mut mesh)| {
            if let Some(m) = material {
                material::apply_uv_transform(&materials[m], &mut mesh, &mut warnings);
                if materials[m].double_sided {
                    geometry::add_back_faces(&mut mesh);
                }
            }
            Part { material, mesh }
        })
        .collect();
    Ok(Model {
        parts,
        materials,
        images,
        warnings,
    })
}

fn json_error(e: gltf::Error) -> GltfError {
    match e {
        gltf::Error::Deserialize(j) => GltfError::Json {
            line: j.line(),
            column: j.column(),
            message: j.to_string(),
        },
        gltf::Error::Validation(v) => GltfError::Invalid(
            v.iter()
                .take(3)
                .map(|(path, e)| format!("{}: {e}", path.as_str()))
                .collect::<Vec<_>>()
                .join("; "),
        ),
        other => GltfError::Invalid(other.to_string()),
    }
}

/// The file parsed and validated. gltf-json 1.4.1's validator indexes a
/// primitive's POSITION accessor before checking that it exists (a panic
/// on a file whose index is past its accessors), so every primitive's
/// accessor indices are checked here first; and should its validator
/// panic on another malformed file, that is this file's error, not glaze's
/// crash.
fn parse(bytes: &[u8], text: &str) -> Result<gltf::Gltf, GltfError> {
    let raw = gltf::Gltf::from_slice_without_validation(bytes).map_err(json_error)?;
    let json = raw.document.into_json();
    // Before the validator, which reports an unsupported required
    // extension among its generic errors.
    if let Some(name) = json
        .extensions_required
        .iter()
        .find(|e| !SUPPORTED_EXTENSIONS.contains(&e.as_str()))
    {
        return Err(GltfError::Extension {
            name: name.clone(),
            at: span_of(text, "extensionsRequired", name),
        });
    }
    let accessors = json.accessors.len();
    for (mi, m) in json.meshes.iter().enumerate() {
        for (pi, p) in m.primitives.iter().enumerate() {
            let bad = p
                .attributes
                .values()
                .chain(p.indices.iter())
                .map(|i| i.value())
                .find(|&i| i >= accessors);
            if let Some(i) = bad {
                return Err(GltfError::Primitive {
                    mesh: mi,
                    primitive: pi,
                    message: format!("accessor {i} is past the file's {accessors} accessors"),
                });
            }
        }
    }
    let validated = std::panic::catch_unwind(move || gltf::Document::from_json(json))
        .map_err(|_| GltfError::Invalid("the glTF validator failed on this file".into()))?
        .map_err(json_error)?;
    Ok(gltf::Gltf {
        document: validated,
        blob: raw.blob,
    })
}

/// The bytes of a `data:` URI.
pub(crate) fn data_uri(uri: &str) -> Result<Vec<u8>, String> {
    use base64::Engine;
    let (_, payload) = uri
        .split_once(";base64,")
        .ok_or_else(|| "a data URI that is not base64".to_string())?;
    base64::engine::general_purpose::STANDARD
        .decode(payload)
        .map_err(|e| format!("its base64 is corrupt: {e}"))
}

fn buffers(
    gltf: &gltf::Gltf,
    read: &mut dyn FnMut(&str) -> Result<Vec<u8>, String>,
) -> Result<Vec<Vec<u8>>, GltfError> {
    let mut out = Vec::new();
    for b in gltf.buffers() {
        let fail = |message: String| GltfError::Buffer {
            index: b.index(),
            message,
        };
        let data = match b.source() {
            gltf::buffer::Source::Bin => gltf
                .blob
                .clone()
                .ok_or_else(|| fail("the GLB has no BIN chunk".into()))?,
            gltf::buffer::Source::Uri(uri) if uri.starts_with("data:") => {
                data_uri(uri).map_err(fail)?
            }
            gltf::buffer::Source::Uri(uri) => read(uri).map_err(fail)?,
        };
        if data.len() < b.length() {
            return Err(fail(format!(
                "it declares {} bytes and holds {}",
                b.length(),
                data.len()
            )));
        }
        out.push(data);
    }
    Ok(out)
}
