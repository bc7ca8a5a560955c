//! Render pipelines of variants, for glaze's own readback target.

use super::layouts::Layouts;
use crate::{Gpu, RuntimeError};

pub(super) const FLOAT_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba32Float;
/// Where float targets cannot be rendered to, the f32 bits are written
/// into an integer target instead, so the readback stays exact.
pub(super) const BITS_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba32Uint;
const BITS_ENTRY: &str = "fs_main_bits";
pub(super) const DEPTH_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Depth32Float;

/// Turns a variant's fragment entry point into a plain function and adds
/// an entry point that bit-casts its result for an `Rgba32Uint` target.
/// The variant's first fragment line is fixed (`FRAGMENT_SIGNATURE`), so
/// this is the one adaptation the runtime makes.
fn with_bits_entry(wgsl: &str) -> Option<String> {
    let sig = glaze_graph::FRAGMENT_SIGNATURE;
    wgsl.contains(sig).then(|| {
        wgsl.replace(sig, "fn glaze_fragment(in: VertexOutput) -> vec4<f32> {\n")
            + "\n@fragment\nfn fs_main_bits(in: VertexOutput) -> @location(0) vec4<u32> {\n    return bitcast<vec4<u32>>(glaze_fragment(in));\n}\n"
    })
}

pub(super) fn create(
    gpu: &Gpu,
    layouts: &Layouts,
    material: &str,
    wgsl: &str,
    describe: &str,
) -> Result<wgpu::RenderPipeline, RuntimeError> {
    let device = &gpu.device;
    let float = gpu.float_target;
    let source = if float {
        wgsl.to_string()
    } else {
        with_bits_entry(wgsl).ok_or_else(|| RuntimeError::Wgpu {
            during: "adapting the fragment entry point",
            material: material.into(),
            variant: describe.into(),
            message: "the WGSL has no glaze fragment entry point".into(),
        })?
    };
    let (format, entry) = if float {
        (FLOAT_FORMAT, glaze_graph::FRAGMENT_ENTRY)
    } else {
        (BITS_FORMAT, BITS_ENTRY)
    };
    gpu.scoped(|| {
        let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some(describe),
            source: wgpu::ShaderSource::Wgsl(source.as_str().into()),
        });
        let attrs = wgpu::vertex_attr_array![0 => Float32x3, 1 => Float32x3];
        device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
            label: Some(describe),
            layout: Some(&layouts.pipeline),
            vertex: wgpu::VertexState {
                module: &module,
                entry_point: Some(glaze_graph::VERTEX_ENTRY),
                compilation_options: Default::default(),
                buffers: &[Some(wgpu::VertexBufferLayout {
                    array_stride: 24,
                    step_mode: wgpu::VertexStepMode::Vertex,
                    attributes: &attrs,
                })],
            },
            primitive: wgpu::PrimitiveState {
                topology: wgpu::PrimitiveTopology::TriangleList,
                front_face: wgpu::FrontFace::Ccw,
                cull_mode: Some(wgpu::Face::Back),
                ..Default::default()
            },
            depth_stencil: Some(wgpu::DepthStencilState {
                format: DEPTH_FORMAT,
                depth_write_enabled: Some(true),
                depth_compare: Some(wgpu::CompareFunction::Less),
                stencil: Default::default(),
                bias: Default::default(),
            }),
            multisample: Default::default(),
            fragment: Some(wgpu::FragmentState {
                module: &module,
                entry_point: Some(entry),
                compilation_options: Default::default(),
                targets: &[Some(wgpu::ColorTargetState {
                    format,
                    blend: None,
                    write_mask: wgpu::ColorWrites::ALL,
                })],
            }),
            multiview_mask: None,
            cache: None,
        })
    })
    .map_err(|message| RuntimeError::Wgpu {
        during: "creating the pipeline",
        material: material.into(),
        variant: describe.into(),
        message,
    })
}
