//! How the renderer draws a variant into its own targets (its readback
//! frame, blend and accumulation targets): each state is a
//! [`TargetDesc`] for the runtime's one pipeline constructor
//! (`Materials::create_pipeline`), as an engine's targets are.

use glaze_runtime::{Depth, FragmentTarget, Gpu, TargetDesc};

pub(super) const FLOAT_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba32Float;
/// Where float targets cannot be rendered to, the f32 bits are written
/// into an integer target instead, so the readback stays exact.
pub(super) const BITS_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba32Uint;
/// The multisampled target where the hardware resolves.
pub(super) const HALF_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba16Float;
pub(super) const DEPTH_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Depth32Float;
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

impl PipelineState {
    /// The target this state draws into on `gpu`: the frame's f32
    /// target (its bits on GL), the half-float target the hardware
    /// resolves, a blend or accumulation target, or none (lists).
    pub fn target(&self, gpu: &Gpu) -> TargetDesc {
        let samples = self.samples;
        let (formats, fragment) = match self.target {
            ColorTarget::Frame if samples > 1 && gpu.msaa_hardware_resolve => {
                (vec![HALF_FORMAT], FragmentTarget::Float)
            }
            ColorTarget::Frame if gpu.float_target => (vec![FLOAT_FORMAT], FragmentTarget::Float),
            ColorTarget::Frame => (vec![BITS_FORMAT], FragmentTarget::Bits),
            ColorTarget::Blend(f) => (vec![f], FragmentTarget::Float),
            ColorTarget::Weighted(a, r) => {
                (std::iter::once(a).chain(r).collect(), FragmentTarget::Float)
            }
            ColorTarget::None => (Vec::new(), FragmentTarget::Float),
        };
        let colors = formats
            .iter()
            .enumerate()
            .map(|(i, &format)| wgpu::ColorTargetState {
                format,
                blend: self.blend.state(i),
                write_mask: wgpu::ColorWrites::ALL,
            })
            .collect();
        TargetDesc {
            colors,
            depth: Some(Depth {
                format: DEPTH_FORMAT,
                compare: wgpu::CompareFunction::Less,
                write: self.depth_write,
            }),
            samples,
            alpha_to_coverage: self.alpha_to_coverage,
            cull: Some(wgpu::Face::Back),
            fragment,
        }
    }
}
