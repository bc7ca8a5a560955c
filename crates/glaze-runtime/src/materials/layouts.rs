//! Bind group and pipeline layouts, made from what a variant declares
//! (its interface) and shared by every variant that declares the same.

use std::collections::HashMap;

use glaze_compile::LightBindingRecord;
use glaze_graph::PassGroup;

use super::{FRAME_SIZE, OBJECT_SIZE};

/// The bindings a variant declares: enough to make its layouts. Each
/// buffer's least size (what naga lays the shader's type out to, from the
/// variant's records) is part of it and declared as the layout's
/// `min_binding_size`, so a buffer too small for the variant is refused
/// when its bind group is made — a typed error — not at draw.
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
pub struct Shape {
    /// Per light kind with lights, group 0.
    pub lights: Vec<LightSlot>,
    /// Bytes of `MaterialParams` at group 1, binding 0 (0: none).
    pub params_size: u32,
    /// Bytes of `Hoisted` at group 1, binding 1 (0: none).
    pub hoisted_size: u32,
    /// What a transparency pass binds at group 3.
    pub pass_group: Option<PassGroup>,
    /// The fragment stage reads `Object` (its seed and draw index).
    pub object_in_fragment: bool,
    /// The shadow data and the maps' texels at group 0, bindings 14 and 15 (storage).
    pub shadows: bool,
    /// `(texture, sampler)` bindings at group 1, one per texture parameter read.
    pub textures: Vec<(u32, u32)>,
    /// The mesh attributes of vertex buffer slot 2 the vertex stage reads.
    pub attributes: glaze_graph::SurfaceAttributes,
}

/// One light kind's group-0 buffer.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct LightSlot {
    pub binding: u32,
    /// A storage buffer (dynamic counts), else a uniform.
    pub dynamic: bool,
    /// Its least size: an exact binding's whole array; a dynamic one's
    /// counts and one light (naga sizes a runtime array as one element).
    pub min_size: u64,
}

impl LightSlot {
    /// The slot of binding `b`, whose lights are `stride` bytes apart.
    pub fn new(b: &LightBindingRecord, stride: u32) -> Self {
        let min_size = if b.dynamic {
            u64::from(b.lights_offset) + u64::from(stride)
        } else {
            u64::from(b.len) * u64::from(stride)
        };
        Self {
            binding: b.binding,
            dynamic: b.dynamic,
            min_size,
        }
    }
}

impl Shape {
    pub fn new(
        lights: Vec<LightSlot>,
        params_size: u32,
        hoisted_size: Option<u32>,
        output: glaze_graph::FragmentOutput,
        shadows: bool,
    ) -> Self {
        Self {
            lights,
            params_size,
            hoisted_size: hoisted_size.unwrap_or(0),
            pass_group: output.pass_group(),
            object_in_fragment: output.reads_object_seed(),
            shadows,
            textures: Vec::new(),
            attributes: Default::default(),
        }
    }

    /// The variant reads `MaterialParams`.
    pub fn params(&self) -> bool {
        self.params_size > 0
    }

    /// The variant reads hoisted values.
    pub fn hoisted(&self) -> bool {
        self.hoisted_size > 0
    }

    pub fn has_material_group(&self) -> bool {
        self.params() || self.hoisted() || !self.textures.is_empty()
    }
}

/// The layouts of one shape.
pub struct Layouts {
    pub frame: wgpu::BindGroupLayout,
    pub material: Option<wgpu::BindGroupLayout>,
    pub object: wgpu::BindGroupLayout,
    /// Group 3: a transparency pass's textures or storage.
    pub pass: Option<wgpu::BindGroupLayout>,
    pub pipeline: wgpu::PipelineLayout,
    /// The mesh attributes its pipelines read from vertex buffer slot 2.
    pub attributes: glaze_graph::SurfaceAttributes,
}

/// The group-3 layout of a transparency pass.
pub fn pass_layout(device: &wgpu::Device, group: PassGroup) -> wgpu::BindGroupLayout {
    let depth = |binding| wgpu::BindGroupLayoutEntry {
        binding,
        visibility: wgpu::ShaderStages::FRAGMENT,
        ty: wgpu::BindingType::Texture {
            // Read as unfilterable floats: GL's shading language cannot
            // load from a depth texture.
            sample_type: wgpu::TextureSampleType::Float { filterable: false },
            view_dimension: wgpu::TextureViewDimension::D2,
            multisampled: false,
        },
        count: None,
    };
    let storage = |binding| wgpu::BindGroupLayoutEntry {
        binding,
        visibility: wgpu::ShaderStages::FRAGMENT,
        ty: wgpu::BindingType::Buffer {
            ty: wgpu::BufferBindingType::Storage { read_only: false },
            has_dynamic_offset: false,
            min_binding_size: None,
        },
        count: None,
    };
    let entries = match group {
        PassGroup::PeelDepth => vec![depth(0), depth(1)],
        PassGroup::Fragments => vec![storage(0), storage(1), depth(2)],
    };
    device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
        label: Some("glaze transparency pass"),
        entries: &entries,
    })
}

/// A buffer of at least `min_size` bytes at `binding`.
fn entry(binding: u32, ty: wgpu::BufferBindingType, min_size: u64) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry {
        binding,
        // Vertex lighting (stage = vertex) reads lights in the vertex stage.
        visibility: wgpu::ShaderStages::VERTEX_FRAGMENT,
        ty: wgpu::BindingType::Buffer {
            ty,
            has_dynamic_offset: false,
            min_binding_size: wgpu::BufferSize::new(min_size),
        },
        count: None,
    }
}

/// A texture parameter's texture (filterable floats: sRGB and unorm
/// formats) and its filtering sampler.
fn texture_entries(texture: u32, sampler: u32) -> [wgpu::BindGroupLayoutEntry; 2] {
    [
        wgpu::BindGroupLayoutEntry {
            binding: texture,
            visibility: wgpu::ShaderStages::VERTEX_FRAGMENT,
            ty: wgpu::BindingType::Texture {
                sample_type: wgpu::TextureSampleType::Float { filterable: true },
                view_dimension: wgpu::TextureViewDimension::D2,
                multisampled: false,
            },
            count: None,
        },
        wgpu::BindGroupLayoutEntry {
            binding: sampler,
            visibility: wgpu::ShaderStages::VERTEX_FRAGMENT,
            ty: wgpu::BindingType::Sampler(wgpu::SamplerBindingType::Filtering),
            count: None,
        },
    ]
}

const UNIFORM: wgpu::BufferBindingType = wgpu::BufferBindingType::Uniform;
const STORAGE: wgpu::BufferBindingType = wgpu::BufferBindingType::Storage { read_only: true };

/// Layouts by shape, made on first use.
#[derive(Default)]
pub struct LayoutCache {
    by_shape: HashMap<Shape, std::sync::Arc<Layouts>>,
}

impl LayoutCache {
    pub fn get(&mut self, device: &wgpu::Device, shape: &Shape) -> std::sync::Arc<Layouts> {
        if !self.by_shape.contains_key(shape) {
            let mut frame_entries = vec![entry(0, UNIFORM, FRAME_SIZE as u64)];
            frame_entries.extend(shape.lights.iter().map(|l| {
                entry(
                    l.binding,
                    if l.dynamic { STORAGE } else { UNIFORM },
                    l.min_size,
                )
            }));
            // The shadow data and the maps' texels (the f32 bits of each
            // depth, glaze-pass's shadow pass) are storage, not uniforms:
            // see glaze-graph's emit/shadow.rs.
            if shape.shadows {
                let data = u64::from(glaze_graph::SHADOW_ENTRY_SIZE)
                    * u64::from(glaze_graph::MAX_SHADOWED);
                frame_entries.push(entry(glaze_graph::SHADOW_DATA_BINDING, STORAGE, data));
                // `array<u32>`: one texel at least.
                frame_entries.push(entry(glaze_graph::SHADOW_MAP_BINDING, STORAGE, 4));
            }
            let frame = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
                label: Some("glaze frame"),
                entries: &frame_entries,
            });
            let mut material_entries = Vec::new();
            if shape.params() {
                material_entries.push(entry(0, UNIFORM, shape.params_size.into()));
            }
            if shape.hoisted() {
                material_entries.push(entry(1, UNIFORM, shape.hoisted_size.into()));
            }
            for &(texture, sampler) in &shape.textures {
                material_entries.extend(texture_entries(texture, sampler));
            }
            let material = shape.has_material_group().then(|| {
                device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
                    label: Some("glaze material"),
                    entries: &material_entries,
                })
            });
            // The object's transform is read by the vertex stage; its seed
            // and draw index by the fragments of transparency passes.
            let object_entries = vec![wgpu::BindGroupLayoutEntry {
                visibility: if shape.pass_group.is_some() || shape.object_in_fragment {
                    wgpu::ShaderStages::VERTEX_FRAGMENT
                } else {
                    wgpu::ShaderStages::VERTEX
                },
                ..entry(0, UNIFORM, OBJECT_SIZE as u64)
            }];
            let object = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
                label: Some("glaze object"),
                entries: &object_entries,
            });
            let pass = shape.pass_group.map(|g| pass_layout(device, g));
            let mut groups = vec![Some(&frame), material.as_ref(), Some(&object)];
            if let Some(p) = &pass {
                groups.push(Some(p));
            }
            let pipeline = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
                label: Some("glaze variant"),
                bind_group_layouts: &groups,
                immediate_size: 0,
            });
            self.by_shape.insert(
                shape.clone(),
                std::sync::Arc::new(Layouts {
                    frame,
                    material,
                    object,
                    pass,
                    pipeline,
                    attributes: shape.attributes,
                }),
            );
        }
        self.by_shape[shape].clone()
    }
}
