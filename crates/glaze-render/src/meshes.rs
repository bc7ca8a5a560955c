//! The built-in meshes on the GPU: each kind built and uploaded once per
//! renderer, then shared by every object and frame that draws it (the
//! scene passes and the shadow passes alike).

use std::sync::Arc;

use glaze_scene::{Mesh, MeshKind, Object};
use wgpu::util::DeviceExt;

/// A built-in mesh on the GPU: built and uploaded once per renderer, then
/// shared by every object and frame that draws it.
#[derive(Clone)]
pub(crate) struct MeshBuffers {
    pub vertices: wgpu::Buffer,
    pub indices: wgpu::Buffer,
    pub count: u32,
}

/// Which mesh: a built-in kind, or a file's geometry (by its allocation,
/// kept alive by the map that holds it: a scene loaded again is new).
#[derive(Clone, Debug)]
pub(crate) enum MeshKey {
    Builtin(MeshKind),
    File(Arc<Mesh>),
}

impl MeshKey {
    pub fn of(o: &Object) -> Self {
        match o.file_mesh.as_ref().and_then(|f| f.mesh.clone()) {
            Some(m) => Self::File(m),
            None => Self::Builtin(o.mesh),
        }
    }

    fn mesh(&self) -> Arc<Mesh> {
        match self {
            Self::Builtin(k) => Arc::new(Mesh::build(*k)),
            Self::File(m) => m.clone(),
        }
    }
}

impl PartialEq for MeshKey {
    fn eq(&self, other: &Self) -> bool {
        match (self, other) {
            (Self::Builtin(a), Self::Builtin(b)) => a == b,
            (Self::File(a), Self::File(b)) => Arc::ptr_eq(a, b),
            _ => false,
        }
    }
}

impl Eq for MeshKey {}

impl std::hash::Hash for MeshKey {
    fn hash<H: std::hash::Hasher>(&self, h: &mut H) {
        match self {
            Self::Builtin(k) => k.hash(h),
            Self::File(m) => Arc::as_ptr(m).hash(h),
        }
    }
}

/// The renderer's meshes, and their surface attributes (uv and tangent,
/// vertex slot 2) for the meshes a variant reading them draws.
#[derive(Default)]
pub(crate) struct Meshes(
    std::sync::Mutex<std::collections::HashMap<MeshKey, MeshBuffers>>,
    std::sync::Mutex<std::collections::HashMap<MeshKey, wgpu::Buffer>>,
);

impl Meshes {
    pub fn get(&self, device: &wgpu::Device, key: &MeshKey) -> MeshBuffers {
        let mut map = self.0.lock().unwrap_or_else(|e| e.into_inner());
        map.entry(key.clone())
            .or_insert_with(|| {
                let mesh = key.mesh();
                let mut verts: Vec<f32> = Vec::with_capacity(mesh.positions.len() * 6);
                for (p, n) in mesh.positions.iter().zip(&mesh.normals) {
                    verts.extend_from_slice(p);
                    verts.extend_from_slice(n);
                }
                MeshBuffers {
                    vertices: device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                        label: Some("vertices"),
                        contents: bytemuck::cast_slice(&verts),
                        usage: wgpu::BufferUsages::VERTEX,
                    }),
                    indices: device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                        label: Some("indices"),
                        contents: bytemuck::cast_slice(&mesh.indices),
                        usage: wgpu::BufferUsages::INDEX,
                    }),
                    count: mesh.indices.len() as u32,
                }
            })
            .clone()
    }

    /// The mesh's uv and tangent per vertex (24 bytes each), made on the
    /// first draw of a variant that reads them.
    pub fn surface(&self, device: &wgpu::Device, key: &MeshKey) -> wgpu::Buffer {
        let mut map = self.1.lock().unwrap_or_else(|e| e.into_inner());
        map.entry(key.clone())
            .or_insert_with(|| {
                let mesh = key.mesh();
                let mut data: Vec<f32> = Vec::with_capacity(mesh.positions.len() * 6);
                for (uv, t) in mesh.uvs.iter().zip(&mesh.tangents) {
                    data.extend_from_slice(uv);
                    data.extend_from_slice(t);
                }
                device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                    label: Some("surface attributes"),
                    contents: bytemuck::cast_slice(&data),
                    usage: wgpu::BufferUsages::VERTEX,
                })
            })
            .clone()
    }

    pub fn len(&self) -> usize {
        self.0.lock().map_or(0, |m| m.len())
    }
}
