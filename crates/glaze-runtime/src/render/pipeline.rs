//! Render pipelines of variants, for glaze's own readback target.

use super::layouts::Layouts;
use crate::{Gpu, RuntimeError};

pub(super) const FLOAT_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba32Float;
/// Where float targets cannot be rendered to, the f32 bits are written
/// into an integer target instead, so the readback stays exact.
pub(super) const BITS_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba32Uint;
const BITS_ENTRY: &str = "fs_main_bits";
/// The float entry point kept beside the bits one, for the half-float
/// multisampled target of hardware-resolved MSAA.
const FLOAT_ENTRY: &str = "fs_main_float";
/// The multisampled target where the hardware resolves.
pub(super) const HALF_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba16Float;
pub(super) const DEPTH_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Depth32Float;

/// Turns a variant's fragment entry point into a plain function and adds
/// an entry point that bit-casts its result for an `Rgba32Uint` target
/// (and one that returns it as it is, for a half-float target).
/// The variant's first fragment line is fixed (`FRAGMENT_SIGNATURE`), so
/// this is the one adaptation the runtime makes.
fn with_bits_entry(wgsl: &str) -> Option<String> {
    let sig = glaze_graph::FRAGMENT_SIGNATURE;
    wgsl.contains(sig).then(|| {
        wgsl.replace(sig, "fn glaze_fragment(in: VertexOutput) -> vec4<f32> {\n")
            + "\n@fragment\nfn fs_main_bits(in: VertexOutput) -> @location(0) vec4<u32> {\n    return bitcast<vec4<u32>>(glaze_fragment(in));\n}\n"
            + "\n@fragment\nfn fs_main_float(in: VertexOutput) -> @location(0) vec4<f32> {\n    return glaze_fragment(in);\n}\n"
    })
}

/// A variant's shader module, adapted to the device's target (a bits
/// entry point where float targets cannot be rendered to).
pub(super) fn module(
    gpu: &Gpu,
    material: &str,
    wgsl: &str,
    describe: &str,
) -> Result<wgpu::ShaderModule, RuntimeError> {
    let source = if gpu.float_target {
        wgsl.to_string()
    } else {
        with_bits_entry(wgsl).ok_or_else(|| RuntimeError::Wgpu {
            during: "adapting the fragment entry point",
            material: material.into(),
            variant: describe.into(),
            message: "the WGSL has no glaze fragment entry point".into(),
        })?
    };
    gpu.scoped(|| {
        gpu.device
            .create_shader_module(wgpu::ShaderModuleDescriptor {
                label: Some(describe),
                source: wgpu::ShaderSource::Wgsl(source.as_str().into()),
            })
    })
    .map_err(|message| RuntimeError::Wgpu {
        during: "creating the shader module",
        material: material.into(),
        variant: describe.into(),
        message,
    })
}

/// The render pipeline of a variant's module for targets of `samples`
/// samples a pixel: part of a pipeline's key, as each sample count needs
/// its own.
pub(super) fn create(
    gpu: &Gpu,
    layouts: &Layouts,
    module: &wgpu::ShaderModule,
    samples: u32,
    material: &str,
    describe: &str,
) -> Result<wgpu::RenderPipeline, RuntimeError> {
    let device = &gpu.device;
    let (format, entry) = if samples > 1 && gpu.msaa_hardware_resolve {
        (HALF_FORMAT, FLOAT_ENTRY)
    } else if gpu.float_target {
        (FLOAT_FORMAT, glaze_graph::FRAGMENT_ENTRY)
    } else {
        (BITS_FORMAT, BITS_ENTRY)
    };
    gpu.scoped(|| {
        let attrs = wgpu::vertex_attr_array![0 => Float32x3, 1 => Float32x3];
        device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
            label: Some(describe),
            layout: Some(&layouts.pipeline),
            vertex: wgpu::VertexState {
                module,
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
            multisample: wgpu::MultisampleState {
                count: samples,
                ..Default::default()
            },
            fragment: Some(wgpu::FragmentState {
                module,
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
