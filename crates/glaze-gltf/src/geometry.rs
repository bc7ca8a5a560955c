//! The triangles of the default scene: each primitive's accessors checked
//! and read, its missing attributes completed (`tangents`), and placed by
//! its node's world transform into the part of its material.

use std::collections::BTreeMap;

use glam::{DMat3, DMat4, DVec3};
use glaze_scene::Mesh;
use gltf::accessor::{DataType, Dimensions};

use crate::{GltfError, MAX_DEPTH, MAX_TRIANGLES, MAX_VERTICES, tangents};

/// The geometry so far, one mesh per glTF material (`None`: primitives
/// with no material), and the counts across all of them.
#[derive(Default)]
pub(crate) struct Parts {
    pub by_material: BTreeMap<Option<usize>, Mesh>,
    vertices: usize,
    triangles: usize,
}

pub(crate) fn visit(
    node: &gltf::Node<'_>,
    parent: DMat4,
    depth: usize,
    buffers: &[Vec<u8>],
    out: &mut Parts,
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
    out: &mut Parts,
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
    if out.vertices + n > MAX_VERTICES {
        return Err(GltfError::TooMany {
            what: "vertices",
            count: out.vertices + n,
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
    if out.triangles + indices.len() / 3 > MAX_TRIANGLES {
        return Err(GltfError::TooMany {
            what: "triangles",
            count: out.triangles + indices.len() / 3,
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
    out.vertices += part.positions.len();
    out.triangles += part.indices.len() / 3;
    let material = p.material().index();
    append(out.by_material.entry(material).or_default(), part, world);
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

/// A double-sided material's back faces: each triangle again, wound the
/// other way, seen from behind with its tangent frame reversed (normal,
/// tangent and bitangent negated — the glTF Sample Viewer's rule for a
/// back face; the bitangent `cross(n, t) · w` is reversed by keeping
/// n × t and negating w).
pub(crate) fn add_back_faces(mesh: &mut Mesh) {
    let n = mesh.positions.len() as u32;
    mesh.positions.extend_from_within(..);
    for i in 0..n as usize {
        let v = mesh.normals[i];
        mesh.normals.push([-v[0], -v[1], -v[2]]);
        let t = mesh.tangents[i];
        mesh.tangents.push([-t[0], -t[1], -t[2], -t[3]]);
    }
    mesh.uvs.extend_from_within(..);
    let back: Vec<u32> = mesh
        .indices
        .chunks_exact(3)
        .flat_map(|t| [n + t[0], n + t[2], n + t[1]])
        .collect();
    mesh.indices.extend(back);
}
