//! A frame's buffers: the camera, and each light kind's lights laid out
//! by the struct layout naga gave, as a uniform array (exact variants) or
//! a storage buffer with per-configuration counts (dynamic variants).

use std::collections::{BTreeMap, HashMap};

use glaze_compile::LightLayout;
use glaze_scene::{Light, Scene};
use wgpu::util::DeviceExt;

use crate::RenderError;
use glaze_runtime::{LightBlock, RuntimeBinding};

/// What one light buffer holds: the kind, how it is bound, its layout.
#[derive(Clone, Debug, PartialEq)]
pub(super) struct LightRecipe {
    pub kind: usize,
    pub dynamic: bool,
    pub lights_offset: u32,
    pub slots: Vec<usize>,
    pub layout: LightLayout,
}

impl LightRecipe {
    fn of(b: &RuntimeBinding, layout: &LightLayout) -> Self {
        Self {
            kind: b.kind,
            dynamic: b.dynamic,
            lights_offset: b.lights_offset,
            slots: b.slots.clone(),
            layout: layout.clone(),
        }
    }
}

/// The lights of a scene grouped by kind, each kind's in configuration
/// slot order (file order within a slot): the order the loops of every
/// variant read them in.
pub(super) struct LightBuffers<'s> {
    by_kind: BTreeMap<usize, Vec<&'s Light>>,
    uniform: HashMap<usize, wgpu::Buffer>,
    storage: HashMap<(usize, u32), wgpu::Buffer>,
    /// Every buffer made, with what it holds: a later frame of the same
    /// shape writes each again from its scene (`bytes`).
    pub made: Vec<(wgpu::Buffer, LightRecipe)>,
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
            made: Vec::new(),
            placeholder: device.create_buffer(&wgpu::BufferDescriptor {
                label: Some("no lights"),
                size: 256,
                usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::STORAGE,
                mapped_at_creation: false,
            }),
        }
    }

    /// The scene's lights by kind, for `bytes` alone (no buffer made).
    pub fn bytes_only(scene: &'s Scene) -> LightsBytes<'s> {
        let mut by_kind: BTreeMap<usize, Vec<&Light>> = BTreeMap::new();
        for l in &scene.lights {
            by_kind.entry(l.kind).or_default().push(l);
        }
        for lights in by_kind.values_mut() {
            lights.sort_by_key(|l| l.slot);
        }
        LightsBytes { by_kind }
    }

    /// The bytes of the buffer `recipe` describes, from this scene's
    /// lights (the same size as long as the counts are).
    pub fn bytes(&self, recipe: &LightRecipe) -> Vec<u8> {
        light_bytes(&self.by_kind, recipe)
    }

    /// The buffer a variant binds for one kind, made once per frame.
    pub fn buffer(
        &mut self,
        device: &wgpu::Device,
        limits: &wgpu::Limits,
        binding: &RuntimeBinding,
        layout: &LightLayout,
    ) -> Result<&wgpu::Buffer, RenderError> {
        let Some(lights) = self.by_kind.get(&binding.kind) else {
            return Ok(&self.placeholder);
        };
        let too_big = |size: u64, limit: u64, what: &str, name| {
            RenderError::Limit(glaze_runtime::Limit {
                what: format!(
                    "{} {} lights ({} bytes each) in a {what}",
                    lights.len(),
                    layout.kind,
                    layout.stride
                ),
                needed: size,
                name,
                limit,
            })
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
                    let recipe = LightRecipe::of(binding, layout);
                    let bytes = light_bytes(&self.by_kind, &recipe);
                    let b = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                        label: Some(&layout.kind),
                        contents: &bytes,
                        usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
                    });
                    self.made.push((b.clone(), recipe));
                    Ok(e.insert(b))
                }
            };
        }
        match self.storage.entry((binding.kind, binding.lights_offset)) {
            Entry::Occupied(e) => Ok(e.into_mut()),
            Entry::Vacant(e) => {
                // Room for one light at least, as `LightBlock` makes it.
                let size = binding.lights_offset as u64
                    + layout.stride as u64 * lights.len().max(1) as u64;
                let limit = limits.max_storage_buffer_binding_size;
                if size > limit {
                    return Err(too_big(
                        size,
                        limit,
                        "storage buffer",
                        "max_storage_buffer_binding_size",
                    ));
                }
                let recipe = LightRecipe::of(binding, layout);
                let bytes = light_bytes(&self.by_kind, &recipe);
                let b = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                    label: Some(&layout.kind),
                    contents: &bytes,
                    usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_DST,
                });
                self.made.push((b.clone(), recipe));
                Ok(e.insert(b))
            }
        }
    }
}

/// A scene's lights by kind, to compute buffer contents from.
pub(super) struct LightsBytes<'s> {
    by_kind: BTreeMap<usize, Vec<&'s Light>>,
}

impl LightsBytes<'_> {
    pub fn bytes(&self, recipe: &LightRecipe) -> Vec<u8> {
        light_bytes(&self.by_kind, recipe)
    }
}

/// The bytes of the light buffer `recipe` describes: each configuration's
/// count from the scene, its lights in slot order.
fn light_bytes(by_kind: &BTreeMap<usize, Vec<&Light>>, recipe: &LightRecipe) -> Vec<u8> {
    let none = Vec::new();
    let lights = by_kind.get(&recipe.kind).unwrap_or(&none);
    let binding = RuntimeBinding {
        kind: recipe.kind,
        binding: 0,
        dynamic: recipe.dynamic,
        slots: recipe.slots.clone(),
        lights_offset: recipe.lights_offset,
    };
    let mut block = LightBlock::new(&binding, &recipe.layout, |slot| {
        lights.iter().filter(|l| l.slot == slot).count() as u32
    });
    for (i, light) in lights.iter().enumerate() {
        for (field, values) in &light.values {
            block.put(i as u32, field, values);
        }
    }
    block.bytes().to_vec()
}
