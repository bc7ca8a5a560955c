//! A variant's shader module, and its render pipeline for a target: the
//! one constructor both the renderer's states and an embedder's targets
//! go through.

use super::TargetDesc;
use super::layouts::Layouts;
use crate::{Gpu, RuntimeError};

pub(crate) const BITS_ENTRY: &str = "fs_main_bits";
/// The float entry point kept beside the bits one, for the half-float
/// multisampled target of hardware-resolved MSAA.
pub(crate) const FLOAT_ENTRY: &str = "fs_main_float";

/// Turns a variant's fragment entry point into a plain function and adds
/// an entry point that bit-casts its result for an `Rgba32Uint` target
/// (and one that returns it as it is, for a half-float target).
/// The variant's first fragment line is fixed (`FRAGMENT_SIGNATURE`), so
/// this is the one adaptation the runtime makes.
/// A variant whose fragment writes no frame colour (weighted
/// accumulation, fragment lists) is left as it is.
fn with_bits_entry(wgsl: &str) -> Option<String> {
    let sig = glaze_graph::FRAGMENT_SIGNATURE;
    if !wgsl.contains(sig) {
        return wgsl.contains("@fragment").then(|| wgsl.to_string());
    }
    Some({
        wgsl.replace(sig, "fn glaze_fragment(in: VertexOutput) -> vec4<f32> {\n")
            + "\n@fragment\nfn fs_main_bits(in: VertexOutput) -> @location(0) vec4<u32> {\n    return bitcast<vec4<u32>>(glaze_fragment(in));\n}\n"
            + "\n@fragment\nfn fs_main_float(in: VertexOutput) -> @location(0) vec4<f32> {\n    return glaze_fragment(in);\n}\n"
    })
}

/// A variant's shader module, adapted to the device's target (a bits
/// entry point where float targets cannot be rendered to).
pub(crate) fn module(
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

/// The render pipeline of a variant's module for `target`, its fragment
/// stage entering at `entry`.
pub(crate) fn create(
    gpu: &Gpu,
    layouts: &Layouts,
    module: &wgpu::ShaderModule,
    target: &TargetDesc,
    entry: &str,
    material: &str,
    describe: &str,
) -> Result<wgpu::RenderPipeline, RuntimeError> {
    let device = &gpu.device;
    let targets: Vec<Option<wgpu::ColorTargetState>> =
        target.colors.iter().cloned().map(Some).collect();
    gpu.scoped(|| {
        device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
            label: Some(describe),
            layout: Some(&layouts.pipeline),
            vertex: wgpu::VertexState {
                module,
                entry_point: Some(glaze_graph::VERTEX_ENTRY),
                compilation_options: Default::default(),
                buffers: &[
                    Some(wgpu::VertexBufferLayout {
                        array_stride: super::VERTEX_STRIDE,
                        step_mode: wgpu::VertexStepMode::Vertex,
                        attributes: &super::VERTEX_ATTRIBUTES,
                    }),
                    Some(wgpu::VertexBufferLayout {
                        array_stride: super::INSTANCE_STRIDE,
                        step_mode: wgpu::VertexStepMode::Instance,
                        attributes: &super::INSTANCE_ATTRIBUTES,
                    }),
                ],
            },
            primitive: wgpu::PrimitiveState {
                topology: wgpu::PrimitiveTopology::TriangleList,
                front_face: wgpu::FrontFace::Ccw,
                cull_mode: target.cull,
                ..Default::default()
            },
            depth_stencil: target.depth.map(|d| wgpu::DepthStencilState {
                format: d.format,
                depth_write_enabled: Some(d.write),
                depth_compare: Some(d.compare),
                stencil: Default::default(),
                bias: Default::default(),
            }),
            multisample: wgpu::MultisampleState {
                count: target.samples,
                alpha_to_coverage_enabled: target.alpha_to_coverage,
                ..Default::default()
            },
            fragment: Some(wgpu::FragmentState {
                module,
                entry_point: Some(entry),
                compilation_options: Default::default(),
                targets: &targets,
            }),
            multiview_mask: None,
            cache: gpu.pipeline_cache(),
        })
    })
    .map_err(|message| RuntimeError::Wgpu {
        during: "creating the pipeline",
        material: material.into(),
        variant: describe.into(),
        message,
    })
}
