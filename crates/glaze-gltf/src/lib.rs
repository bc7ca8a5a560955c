//! glTF 2.0 geometry as one glaze [`Mesh`]: every triangle primitive of
//! the default scene's nodes (the first scene without a default), each
//! vertex through its node's transform (matrix or TRS, composed down the
//! hierarchy), POSITION, NORMAL, TEXCOORD_0 (float or normalized integer),
//! TANGENT and indices (u8/u16/u32, or none), sparse accessors included.
//!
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
//! - Materials are not read: glaze shades the mesh with the scene's
//!   material. Required extensions are refused by name.
//!
//! No I/O: external buffers come through the caller's `read`.

mod tangents;

use glam::{DMat3, DMat4, DVec3};
use glaze_scene::Mesh;
use gltf::accessor::{DataType, Dimensions};

/// The most vertices a file may bring (all primitives together).
pub const MAX_VERTICES: usize = 1 << 24;
/// The most triangles a file may bring.
pub const MAX_TRIANGLES: usize = 1 << 24;
/// The deepest node hierarchy followed.
pub const MAX_DEPTH: usize = 64;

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
    #[error("it requires the extension `{0}`, which glaze does not read")]
    Extension(String),
    #[error("buffer {index} cannot be read: {message}")]
    Buffer { index: usize, message: String },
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

/// The mesh of a glTF or GLB file. `read(uri)` returns an external
/// buffer's bytes (a path relative to the file, percent-decoded); data
/// URIs are decoded here.
pub fn load(
    bytes: &[u8],
    read: &mut dyn FnMut(&str) -> Result<Vec<u8>, String>,
) -> Result<Mesh, GltfError> {
    let gltf = parse(bytes)?;
    if let Some(ext) = gltf.extensions_required().next() {
        return Err(GltfError::Extension(ext.to_string()));
    }
    let buffers = buffers(&gltf, read)?;
    let scene = gltf
        .default_scene()
        .or_else(|| gltf.scenes().next())
        .ok_or_else(|| GltfError::Invalid("it has no scene".into()))?;
    let mut out = Mesh::default();
    for node in scene.nodes() {
        visit(&node, DMat4::IDENTITY, 0, &buffers, &mut out)?;
    }
    if out.indices.is_empty() {
        return Err(GltfError::Empty);
    }
    Ok(out)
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
fn parse(bytes: &[u8]) -> Result<gltf::Gltf, GltfError> {
    let raw = gltf::Gltf::from_slice_without_validation(bytes).map_err(json_error)?;
    let json = raw.document.into_json();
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

fn buffers(
    gltf: &gltf::Gltf,
    read: &mut dyn FnMut(&str) -> Result<Vec<u8>, String>,
) -> Result<Vec<Vec<u8>>, GltfError> {
    use base64::Engine;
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
                let (_, payload) = uri
                    .split_once(";base64,")
                    .ok_or_else(|| fail("a data URI that is not base64".into()))?;
                base64::engine::general_purpose::STANDARD
                    .decode(payload)
                    .map_err(|e| fail(format!("its base64 is corrupt: {e}")))?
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

fn visit(
    node: &gltf::Node<'_>,
    parent: DMat4,
    depth: usize,
    buffers: &[Vec<u8>],
    out: &mut Mesh,
) -> Result<(), GltfError> {
    if depth >= MAX_DEPTH {
        return Err(GltfError::TooDeep);
    }
    let local = DMat4::from_cols_array_2d(&node.transform().matrix().map(|c| c.map(f64::from)));
    let world = parent * local;
    if let Some(mesh) = node.mesh() {
        for p in mesh.primitives() {
            primitive(&mesh, &p, world, buffers, out)?;
        }
    }
    for child in node.children() {
        visit(&child, world, depth + 1, buffers, out)?;
    }
    Ok(())
}

/// Checks that `a` lies within its view and buffer, as `ty` × `dims`.
fn check_accessor(
    a: &gltf::Accessor<'_>,
    buffers: &[Vec<u8>],
    types: &[DataType],
    dims: Dimensions,
    what: &str,
) -> Result<(), String> {
    if !types.contains(&a.data_type()) || a.dimensions() != dims {
        return Err(format!(
            "{what} (accessor {}) is {:?} {:?}; glaze reads {:?} of {types:?}",
            a.index(),
            a.dimensions(),
            a.data_type(),
            dims
        ));
    }
    if a.count() == 0 {
        return Err(format!("{what} (accessor {}) has no elements", a.index()));
    }
    let elem = a.size();
    let within = |view: gltf::buffer::View<'_>, offset: usize, count: usize, elem: usize| {
        let stride = view.stride().unwrap_or(elem);
        let need = (count - 1)
            .checked_mul(stride)
            .and_then(|x| x.checked_add(offset))
            .and_then(|x| x.checked_add(elem));
        let buffer = buffers.get(view.buffer().index()).map_or(0, Vec::len);
        match need {
            Some(n) if n <= view.length() && view.offset() + view.length() <= buffer => Ok(()),
            _ => Err(format!(
                "{what} (accessor {}): {count} elements of {elem} bytes from offset {offset} do not fit buffer view {} ({} bytes)",
                a.index(),
                view.index(),
                view.length()
            )),
        }
    };
    if let Some(view) = a.view() {
        within(view, a.offset(), a.count(), elem)?;
    }
    if let Some(s) = a.sparse() {
        let ix = match s.indices().index_type() {
            gltf::accessor::sparse::IndexType::U8 => 1,
            gltf::accessor::sparse::IndexType::U16 => 2,
            gltf::accessor::sparse::IndexType::U32 => 4,
        };
        if s.count() > a.count() {
            return Err(format!(
                "{what} (accessor {}) replaces {} of its {} elements",
                a.index(),
                s.count(),
                a.count()
            ));
        }
        if s.count() > 0 {
            within(s.indices().view(), s.indices().offset(), s.count(), ix)?;
            within(s.values().view(), s.values().offset(), s.count(), elem)?;
        }
    }
    Ok(())
}

fn primitive(
    mesh: &gltf::Mesh<'_>,
    p: &gltf::Primitive<'_>,
    world: DMat4,
    buffers: &[Vec<u8>],
    out: &mut Mesh,
) -> Result<(), GltfError> {
    let fail = |message: String| GltfError::Primitive {
        mesh: mesh.index(),
        primitive: p.index(),
        message,
    };
    if p.mode() != gltf::mesh::Mode::Triangles {
        return Err(fail(format!(
            "its mode is {:?}; glaze draws triangle lists",
            p.mode()
        )));
    }
    use gltf::Semantic;
    let f32s = [DataType::F32];
    let uv_types = [DataType::F32, DataType::U8, DataType::U16];
    for (semantic, a) in p.attributes() {
        let (types, dims, what): (&[DataType], _, &str) = match semantic {
            Semantic::Positions => (&f32s, Dimensions::Vec3, "POSITION"),
            Semantic::Normals => (&f32s, Dimensions::Vec3, "NORMAL"),
            Semantic::Tangents => (&f32s, Dimensions::Vec4, "TANGENT"),
            Semantic::TexCoords(0) => (&uv_types, Dimensions::Vec2, "TEXCOORD_0"),
            _ => continue,
        };
        check_accessor(&a, buffers, types, dims, what).map_err(fail)?;
    }
    if let Some(ix) = p.indices() {
        check_accessor(
            &ix,
            buffers,
            &[DataType::U8, DataType::U16, DataType::U32],
            Dimensions::Scalar,
            "indices",
        )
        .map_err(fail)?;
    }
    let reader = p.reader(|b| buffers.get(b.index()).map(Vec::as_slice));
    let positions: Vec<[f32; 3]> = reader
        .read_positions()
        .ok_or_else(|| fail("it has no POSITION".into()))?
        .collect();
    let n = positions.len();
    if out.positions.len() + n > MAX_VERTICES {
        return Err(GltfError::TooMany {
            what: "vertices",
            count: out.positions.len() + n,
            limit: MAX_VERTICES,
        });
    }
    let indices: Vec<u32> = match reader.read_indices() {
        Some(ix) => ix.into_u32().collect(),
        None => (0..n as u32).collect(),
    };
    if !indices.len().is_multiple_of(3) {
        return Err(fail(format!(
            "{} indices are not whole triangles",
            indices.len()
        )));
    }
    if let Some(i) = indices.iter().find(|&&i| i as usize >= n) {
        return Err(fail(format!("index {i} is past its {n} vertices")));
    }
    if out.indices.len() / 3 + indices.len() / 3 > MAX_TRIANGLES {
        return Err(GltfError::TooMany {
            what: "triangles",
            count: out.indices.len() / 3 + indices.len() / 3,
            limit: MAX_TRIANGLES,
        });
    }
    let normals: Option<Vec<[f32; 3]>> = reader.read_normals().map(Iterator::collect);
    let uvs: Option<Vec<[f32; 2]>> = reader.read_tex_coords(0).map(|t| t.into_f32().collect());
    let tangents: Option<Vec<[f32; 4]>> = reader.read_tangents().map(Iterator::collect);
    // Every count as the accessor says, every value finite: a NaN corner
    // has no defined shading (and MikkTSpace's comparisons misread it).
    let finite = |v: &[f32]| v.iter().all(|x| x.is_finite());
    let attrs: [(&str, usize, bool); 4] = [
        (
            "POSITION",
            positions.len(),
            positions.iter().all(|p| finite(p)),
        ),
        (
            "NORMAL",
            normals.as_ref().map_or(n, Vec::len),
            normals.iter().flatten().all(|p| finite(p)),
        ),
        (
            "TEXCOORD_0",
            uvs.as_ref().map_or(n, Vec::len),
            uvs.iter().flatten().all(|p| finite(p)),
        ),
        (
            "TANGENT",
            tangents.as_ref().map_or(n, Vec::len),
            tangents.iter().flatten().all(|p| finite(p)),
        ),
    ];
    for (what, len, ok) in attrs {
        if len != n {
            return Err(fail(format!("{what} has {len} elements, POSITION {n}")));
        }
        if !ok {
            return Err(fail(format!("{what} holds NaN or infinity")));
        }
    }
    let part = tangents::complete(tangents::Part {
        positions,
        normals,
        uvs,
        tangents,
        indices,
    });
    append(out, part, world);
    Ok(())
}

/// `part` through `world` into `out`: positions by it, normals by its
/// inverse transpose, tangents by it; a mirror flips winding and the
/// tangents' handedness.
fn append(out: &mut Mesh, part: tangents::Complete, world: DMat4) {
    let normal_m = DMat3::from_mat4(world).inverse().transpose();
    let mirror = DMat3::from_mat4(world).determinant() < 0.0;
    let base = out.positions.len() as u32;
    let unit = |v: DVec3| {
        let l = v.length();
        if l > 0.0 && l.is_finite() {
            v / l
        } else {
            DVec3::ZERO
        }
    };
    let d = |a: [f32; 3]| DVec3::new(a[0].into(), a[1].into(), a[2].into());
    for i in 0..part.positions.len() {
        out.positions.push(
            world
                .transform_point3(d(part.positions[i]))
                .as_vec3()
                .to_array(),
        );
        out.normals
            .push(unit(normal_m * d(part.normals[i])).as_vec3().to_array());
        out.uvs.push(part.uvs[i]);
        let t = part.tangents[i];
        let tw = unit(world.transform_vector3(d([t[0], t[1], t[2]])));
        let w = if mirror { -t[3] } else { t[3] };
        out.tangents.push([
            tw.x as f32,
            tw.y as f32,
            tw.z as f32,
            if w < 0.0 { -1.0 } else { 1.0 },
        ]);
    }
    for t in part.indices.chunks_exact(3) {
        if mirror {
            out.indices.extend([base + t[0], base + t[2], base + t[1]]);
        } else {
            out.indices.extend([base + t[0], base + t[1], base + t[2]]);
        }
    }
}
