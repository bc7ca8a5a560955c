//! A frame's buffers: the camera, and each light kind's lights laid out
//! by the struct layout naga gave, as a uniform array (exact variants) or
//! a storage buffer with per-configuration counts (dynamic variants).

use std::collections::{BTreeMap, HashMap};

use glam::DMat4;
use glaze_compile::LightLayout;
use glaze_scene::{Light, Scene};
use wgpu::util::DeviceExt;

use crate::RuntimeError;

/// How a variant binds one light kind (a manifest's `light_bindings`,
/// with slots instead of labels).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct RuntimeBinding {
    pub kind: usize,
    pub binding: u32,
    pub dynamic: bool,
    /// Configuration slots, in the order of the lights and the counts.
    pub slots: Vec<usize>,
    pub lights_offset: u32,
}

pub(super) fn mat4_bytes(m: DMat4) -> Vec<u8> {
    bytemuck::cast_slice(&m.as_mat4().to_cols_array()).to_vec()
}

pub(super) fn put(buf: &mut [u8], offset: u32, values: &[f64]) {
    for (i, v) in values.iter().enumerate() {
        let at = offset as usize + 4 * i;
        buf[at..at + 4].copy_from_slice(&(*v as f32).to_le_bytes());
    }
}

/// The lights of a scene grouped by kind, each kind's in configuration
/// slot order (file order within a slot): the order the loops of every
/// variant read them in.
pub(super) struct LightBuffers<'s> {
    by_kind: BTreeMap<usize, Vec<&'s Light>>,
    uniform: HashMap<usize, wgpu::Buffer>,
    storage: HashMap<(usize, u32), wgpu::Buffer>,
    /// Bound where a kind has no lights in the scene but a shape needs a
    /// buffer (never for a variant compiled for this scene).
    pub placeholder: wgpu::Buffer,
}

impl<'s> LightBuffers<'s> {
    pub fn new(device: &wgpu::Device, scene: &'s Scene) -> Self {
        let mut by_kind: BTreeMap<usize, Vec<&Light>> = BTreeMap::new();
        for l in &scene.lights {
            by_kind.entry(l.kind).or_default().push(l);
        }
        for lights in by_kind.values_mut() {
            lights.sort_by_key(|l| l.slot);
        }
        Self {
            by_kind,
            uniform: HashMap::new(),
            storage: HashMap::new(),
            placeholder: device.create_buffer(&wgpu::BufferDescriptor {
                label: Some("no lights"),
                size: 256,
                usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::STORAGE,
                mapped_at_creation: false,
            }),
        }
    }

    fn write_lights(bytes: &mut [u8], at: u32, layout: &LightLayout, lights: &[&Light]) {
        for (i, light) in lights.iter().enumerate() {
            for (field, offset, _) in &layout.fields {
                if let Some(v) = light.values.get(field) {
                    put(bytes, at + layout.stride * i as u32 + offset, v);
                }
            }
        }
    }

    /// The buffer a variant binds for one kind, made once per frame.
    pub fn buffer(
        &mut self,
        device: &wgpu::Device,
        limits: &wgpu::Limits,
        binding: &RuntimeBinding,
        layout: &LightLayout,
    ) -> Result<&wgpu::Buffer, RuntimeError> {
        let Some(lights) = self.by_kind.get(&binding.kind) else {
            return Ok(&self.placeholder);
        };
        let too_big = |size: u64, limit: u64, what: &str, name| RuntimeError::Limit {
            what: format!(
                "{} {} lights ({} bytes each) in a {what}",
                lights.len(),
                layout.kind,
                layout.stride
            ),
            needed: size,
            name,
            limit,
        };
        use std::collections::hash_map::Entry;
        if !binding.dynamic {
            return match self.uniform.entry(binding.kind) {
                Entry::Occupied(e) => Ok(e.into_mut()),
                Entry::Vacant(e) => {
                    let size = (layout.stride as u64 * lights.len() as u64).max(16);
                    let limit = limits.max_uniform_buffer_binding_size;
                    if size > limit {
                        return Err(too_big(
                            size,
                            limit,
                            "uniform buffer",
                            "max_uniform_buffer_binding_size",
                        ));
                    }
                    let mut bytes = vec![0u8; size as usize];
                    Self::write_lights(&mut bytes, 0, layout, lights);
                    Ok(e.insert(
                        device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                            label: Some(&layout.kind),
                            contents: &bytes,
                            usage: wgpu::BufferUsages::UNIFORM,
                        }),
                    ))
                }
            };
        }
        match self.storage.entry((binding.kind, binding.lights_offset)) {
            Entry::Occupied(e) => Ok(e.into_mut()),
            Entry::Vacant(e) => {
                let size =
                    binding.lights_offset as u64 + layout.stride as u64 * lights.len() as u64;
                let limit = limits.max_storage_buffer_binding_size;
                if size > limit {
                    return Err(too_big(
                        size,
                        limit,
                        "storage buffer",
                        "max_storage_buffer_binding_size",
                    ));
                }
                let mut bytes = vec![0u8; size.max(16) as usize];
                // One count per configuration, in the binding's order.
                for (j, slot) in binding.slots.iter().enumerate() {
                    let n = lights.iter().filter(|l| l.slot == *slot).count() as u32;
                    bytes[4 * j..4 * j + 4].copy_from_slice(&n.to_le_bytes());
                }
                Self::write_lights(&mut bytes, binding.lights_offset, layout, lights);
                Ok(e.insert(
                    device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                        label: Some(&layout.kind),
                        contents: &bytes,
                        usage: wgpu::BufferUsages::STORAGE,
                    }),
                ))
            }
        }
    }
}
