//! Bind group and pipeline layouts, made from what a variant declares
//! (its interface) and shared by every variant that declares the same.

use std::collections::HashMap;

use glaze_compile::LightBindingRecord;
use glaze_graph::PassGroup;

/// The bindings a variant declares: enough to make its layouts.
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
pub struct Shape {
    /// `(binding, dynamic)` per light kind with lights, group 0.
    pub lights: Vec<(u32, bool)>,
    /// `MaterialParams` at group 1, binding 0.
    pub params: bool,
    /// `Hoisted` at group 1, binding 1.
    pub hoisted: bool,
    /// What a transparency pass binds at group 3.
    pub pass_group: Option<PassGroup>,
    /// The fragment stage reads `Object` (its seed and draw index).
    pub object_in_fragment: bool,
    /// The shadow data and the maps' texels at group 0, bindings 14 and 15 (storage).
    pub shadows: bool,
}

impl Shape {
    pub fn new(
        bindings: &[LightBindingRecord],
        params: bool,
        hoisted: bool,
        output: glaze_graph::FragmentOutput,
        shadows: bool,
    ) -> Self {
        Self {
            lights: bindings.iter().map(|b| (b.binding, b.dynamic)).collect(),
            params,
            hoisted,
            pass_group: output.pass_group(),
            object_in_fragment: output.reads_object_seed(),
            shadows,
        }
    }

    pub fn has_material_group(&self) -> bool {
        self.params || self.hoisted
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
        PassGroup::PeelDepth => [depth(0), depth(1)],
        PassGroup::Fragments => [storage(0), storage(1)],
    };
    device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
        label: Some("glaze transparency pass"),
        entries: &entries,
    })
}

fn entry(binding: u32, ty: wgpu::BufferBindingType) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry {
        binding,
        // Vertex lighting (stage = vertex) reads lights in the vertex stage.
        visibility: wgpu::ShaderStages::VERTEX_FRAGMENT,
        ty: wgpu::BindingType::Buffer {
            ty,
            has_dynamic_offset: false,
            min_binding_size: None,
        },
        count: None,
    }
}

const UNIFORM: wgpu::BufferBindingType = wgpu::BufferBindingType::Uniform;
const STORAGE: wgpu::BufferBindingType = wgpu::BufferBindingType::Storage { read_only: true };

/// Layouts by shape, made on first use.
#[derive(Default)]
pub struct LayoutCache {
    by_shape: HashMap<Shape, Layouts>,
}

impl LayoutCache {
    pub fn get(&mut self, device: &wgpu::Device, shape: &Shape) -> &Layouts {
        if !self.by_shape.contains_key(shape) {
            let mut frame_entries = vec![entry(0, UNIFORM)];
            frame_entries.extend(
                shape
                    .lights
                    .iter()
                    .map(|&(b, dynamic)| entry(b, if dynamic { STORAGE } else { UNIFORM })),
            );
            // The shadow data and the maps' texels (the f32 bits of each
            // depth, glaze-pass's shadow pass) are storage, not uniforms:
            // see glaze-graph's emit/shadow.rs.
            if shape.shadows {
                frame_entries.push(entry(glaze_graph::SHADOW_DATA_BINDING, STORAGE));
                frame_entries.push(entry(glaze_graph::SHADOW_MAP_BINDING, STORAGE));
            }
            let frame = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
                label: Some("glaze frame"),
                entries: &frame_entries,
            });
            let mut material_entries = Vec::new();
            if shape.params {
                material_entries.push(entry(0, UNIFORM));
            }
            if shape.hoisted {
                material_entries.push(entry(1, UNIFORM));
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
                ..entry(0, UNIFORM)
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
                Layouts {
                    frame,
                    material,
                    object,
                    pass,
                    pipeline,
                },
            );
        }
        &self.by_shape[shape]
    }

    pub fn peek(&self, shape: &Shape) -> Option<&Layouts> {
        self.by_shape.get(shape)
    }
}
