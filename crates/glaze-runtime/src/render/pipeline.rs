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

/// How a variant's pipeline draws: part of a pipeline's key, beside the
/// variant's.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub(crate) struct PipelineState {
    /// Samples of the targets.
    pub samples: u32,
    pub target: ColorTarget,
    pub blend: BlendMode,
    /// Depth is always tested (less); written by opaque-like draws.
    pub depth_write: bool,
    pub alpha_to_coverage: bool,
}

impl PipelineState {
    /// An opaque draw into the frame's target.
    pub fn opaque(samples: u32) -> Self {
        Self {
            samples,
            target: ColorTarget::Frame,
            blend: BlendMode::Replace,
            depth_write: true,
            alpha_to_coverage: false,
        }
    }
}

/// What a pipeline's fragment writes into.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub(crate) enum ColorTarget {
    /// glaze's frame target: `Rgba32Float`, or its f32 bits in
    /// `Rgba32Uint` (GL).
    Frame,
    /// A blendable float target where the frame's is not (GL blends in
    /// `Rgba16Float`; Vulkan blends `Rgba32Float` itself).
    Blend(wgpu::TextureFormat),
    /// Weighted blended accumulation: the accumulation format, and the
    /// second target's (revealage or count), if the weight has one.
    Weighted(wgpu::TextureFormat, Option<wgpu::TextureFormat>),
    /// No colour: fragment lists write storage.
    None,
}

/// Fixed-function blending of the colour target(s).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub(crate) enum BlendMode {
    Replace,
    /// Premultiplied over: src + (1 − αs) dst.
    Over,
    /// Straight over: αs src + (1 − αs) dst (alpha: αs + (1 − αs) αd).
    OverStraight,
    /// Premultiplied additive: src + dst (alpha unchanged).
    Additive,
    /// Straight additive: αs src + dst.
    AdditiveStraight,
    /// Premultiplied under, front to back: (1 − αd) src + dst.
    Under,
    /// An additive surface under: (1 − αd) src + dst, alpha unchanged.
    UnderAdditive,
    /// Weighted accumulation: target 0 added, target 1 multiplied by
    /// (1 − src) (revealage) or added (count).
    Weighted {
        reveal: bool,
    },
}

fn component(src: wgpu::BlendFactor, dst: wgpu::BlendFactor) -> wgpu::BlendComponent {
    wgpu::BlendComponent {
        src_factor: src,
        dst_factor: dst,
        operation: wgpu::BlendOperation::Add,
    }
}

impl BlendMode {
    /// The blend state of colour target `i`.
    pub fn state(self, i: usize) -> Option<wgpu::BlendState> {
        use wgpu::BlendFactor as F;
        let both = |c: wgpu::BlendComponent, a: wgpu::BlendComponent| {
            Some(wgpu::BlendState { color: c, alpha: a })
        };
        match self {
            Self::Replace => None,
            Self::Over => both(
                component(F::One, F::OneMinusSrcAlpha),
                component(F::One, F::OneMinusSrcAlpha),
            ),
            Self::OverStraight => both(
                component(F::SrcAlpha, F::OneMinusSrcAlpha),
                component(F::One, F::OneMinusSrcAlpha),
            ),
            Self::Additive => both(component(F::One, F::One), component(F::Zero, F::One)),
            Self::AdditiveStraight => {
                both(component(F::SrcAlpha, F::One), component(F::Zero, F::One))
            }
            Self::Under => both(
                component(F::OneMinusDstAlpha, F::One),
                component(F::OneMinusDstAlpha, F::One),
            ),
            Self::UnderAdditive => both(
                component(F::OneMinusDstAlpha, F::One),
                component(F::Zero, F::One),
            ),
            Self::Weighted { reveal } => match i {
                0 => both(component(F::One, F::One), component(F::One, F::One)),
                _ if reveal => both(
                    component(F::Zero, F::OneMinusSrc),
                    component(F::Zero, F::OneMinusSrc),
                ),
                _ => both(component(F::One, F::One), component(F::One, F::One)),
            },
        }
    }
}

/// The render pipeline of a variant's module drawn as `state` says.
pub(super) fn create(
    gpu: &Gpu,
    layouts: &Layouts,
    module: &wgpu::ShaderModule,
    state: PipelineState,
    material: &str,
    describe: &str,
) -> Result<wgpu::RenderPipeline, RuntimeError> {
    let device = &gpu.device;
    let samples = state.samples;
    // The entry point for the target: the variant's own on float targets,
    // its float copy on GL's half-float ones, the bit cast on GL's frame.
    let float_entry = if gpu.float_target {
        glaze_graph::FRAGMENT_ENTRY
    } else {
        FLOAT_ENTRY
    };
    let (formats, entry): (Vec<wgpu::TextureFormat>, &str) = match state.target {
        ColorTarget::Frame if samples > 1 && gpu.msaa_hardware_resolve => {
            (vec![HALF_FORMAT], FLOAT_ENTRY)
        }
        ColorTarget::Frame if gpu.float_target => (vec![FLOAT_FORMAT], glaze_graph::FRAGMENT_ENTRY),
        ColorTarget::Frame => (vec![BITS_FORMAT], BITS_ENTRY),
        ColorTarget::Blend(f) => (vec![f], float_entry),
        ColorTarget::Weighted(a, r) => (
            std::iter::once(a).chain(r).collect(),
            glaze_graph::FRAGMENT_ENTRY,
        ),
        ColorTarget::None => (Vec::new(), glaze_graph::FRAGMENT_ENTRY),
    };
    let targets: Vec<Option<wgpu::ColorTargetState>> = formats
        .iter()
        .enumerate()
        .map(|(i, &format)| {
            Some(wgpu::ColorTargetState {
                format,
                blend: state.blend.state(i),
                write_mask: wgpu::ColorWrites::ALL,
            })
        })
        .collect();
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
                depth_write_enabled: Some(state.depth_write),
                depth_compare: Some(wgpu::CompareFunction::Less),
                stencil: Default::default(),
                bias: Default::default(),
            }),
            multisample: wgpu::MultisampleState {
                count: samples,
                alpha_to_coverage_enabled: state.alpha_to_coverage,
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
