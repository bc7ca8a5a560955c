//! Bind group and pipeline layouts, made from what a variant declares
//! (its interface) and shared by every variant that declares the same.

use std::collections::HashMap;

use glaze_compile::LightBindingRecord;

/// The bindings a variant declares: enough to make its layouts.
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
pub struct Shape {
    /// `(binding, dynamic)` per light kind with lights, group 0.
    pub lights: Vec<(u32, bool)>,
    /// `MaterialParams` at group 1, binding 0.
    pub params: bool,
    /// `Hoisted` at group 1, binding 1.
    pub hoisted: bool,
}

impl Shape {
    pub fn new(bindings: &[LightBindingRecord], params: bool, hoisted: bool) -> Self {
        Self {
            lights: bindings.iter().map(|b| (b.binding, b.dynamic)).collect(),
            params,
            hoisted,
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
    pub pipeline: wgpu::PipelineLayout,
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
            // The object's transform is read by the vertex stage only.
            let object = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
                label: Some("glaze object"),
                entries: &[wgpu::BindGroupLayoutEntry {
                    visibility: wgpu::ShaderStages::VERTEX,
                    ..entry(0, UNIFORM)
                }],
            });
            let pipeline = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
                label: Some("glaze variant"),
                bind_group_layouts: &[Some(&frame), material.as_ref(), Some(&object)],
                immediate_size: 0,
            });
            self.by_shape.insert(
                shape.clone(),
                Layouts {
                    frame,
                    material,
                    object,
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
