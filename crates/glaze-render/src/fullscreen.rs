//! Full-screen passes (antialiasing, compositing) as pipelines: one per
//! pass, texel type of its source, output format and blending, made for
//! the frames that need them.

use glaze_pass::{AaPass, CompositePass, Source, WeightedComposite, aa_pass, composite_pass};

use super::pipeline::BlendMode;
use crate::{Gpu, RenderError};

/// Which full-screen pass.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub(crate) enum PassKind {
    Aa(AaPass),
    Composite(CompositePass),
}

impl PassKind {
    pub fn name(self) -> &'static str {
        match self {
            Self::Aa(p) => p.name(),
            Self::Composite(p) => p.name(),
        }
    }
}

/// A full-screen pipeline's key.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub(crate) struct FullScreenKey {
    pub kind: PassKind,
    /// How the frame's texels are read (and, but for `Copy`, written).
    pub source: Source,
    pub format: wgpu::TextureFormat,
    pub blend: BlendMode,
}

/// A compiled full-screen pass.
pub(crate) struct FullScreen {
    pub pipeline: wgpu::RenderPipeline,
    pub layout: wgpu::BindGroupLayout,
}

pub(super) fn texture_entry(
    binding: u32,
    source: Source,
    dimension: wgpu::TextureViewDimension,
    multisampled: bool,
) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry {
        binding,
        visibility: wgpu::ShaderStages::FRAGMENT,
        ty: wgpu::BindingType::Texture {
            sample_type: match source {
                Source::Float => wgpu::TextureSampleType::Float { filterable: false },
                Source::Bits => wgpu::TextureSampleType::Uint,
            },
            view_dimension: dimension,
            multisampled,
        },
        count: None,
    }
}

pub(super) fn buffer_entry(
    binding: u32,
    ty: wgpu::BufferBindingType,
) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry {
        binding,
        visibility: wgpu::ShaderStages::FRAGMENT,
        ty: wgpu::BindingType::Buffer {
            ty,
            has_dynamic_offset: false,
            min_binding_size: None,
        },
        count: None,
    }
}

const STORAGE: wgpu::BufferBindingType = wgpu::BufferBindingType::Storage { read_only: true };
const STORAGE_RW: wgpu::BufferBindingType = wgpu::BufferBindingType::Storage { read_only: false };
pub(super) const UNIFORM: wgpu::BufferBindingType = wgpu::BufferBindingType::Uniform;

/// A full-screen pipeline: one bind group of `entries`, glaze-pass's
/// vertex and fragment entry points, one colour target. The encode pass
/// and every other full-screen pass are made by it.
pub(super) fn pipeline(
    gpu: &Gpu,
    name: &str,
    wgsl: &str,
    entries: &[wgpu::BindGroupLayoutEntry],
    format: wgpu::TextureFormat,
    blend: Option<wgpu::BlendState>,
) -> Result<(wgpu::RenderPipeline, wgpu::BindGroupLayout), String> {
    let device = &gpu.device;
    gpu.scoped(|| {
        let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some(name),
            entries,
        });
        let pl = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some(name),
            bind_group_layouts: &[Some(&layout)],
            immediate_size: 0,
        });
        let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some(name),
            source: wgpu::ShaderSource::Wgsl(wgsl.into()),
        });
        let pipeline = device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
            label: Some(name),
            layout: Some(&pl),
            vertex: wgpu::VertexState {
                module: &module,
                entry_point: Some(glaze_pass::VERTEX_ENTRY),
                compilation_options: Default::default(),
                buffers: &[],
            },
            primitive: Default::default(),
            depth_stencil: None,
            multisample: Default::default(),
            fragment: Some(wgpu::FragmentState {
                module: &module,
                entry_point: Some(glaze_pass::FRAGMENT_ENTRY),
                compilation_options: Default::default(),
                targets: &[Some(wgpu::ColorTargetState {
                    format,
                    blend,
                    write_mask: wgpu::ColorWrites::ALL,
                })],
            }),
            multiview_mask: None,
            cache: gpu.pipeline_cache(),
        });
        (pipeline, layout)
    })
    .map_err(String::from)
}

impl FullScreen {
    pub fn new(gpu: &Gpu, key: FullScreenKey) -> Result<Self, RenderError> {
        let source = key.source;
        let d2 = wgpu::TextureViewDimension::D2;
        let float = |b| texture_entry(b, Source::Float, d2, false);
        let (code, entries) = match key.kind {
            PassKind::Aa(pass) => (
                aa_pass(pass, source),
                match pass {
                    AaPass::Resolve => vec![
                        texture_entry(0, source, wgpu::TextureViewDimension::D2Array, false),
                        buffer_entry(1, STORAGE),
                        buffer_entry(2, UNIFORM),
                    ],
                    AaPass::Accumulate => vec![
                        texture_entry(0, source, d2, false),
                        buffer_entry(1, STORAGE),
                        buffer_entry(2, UNIFORM),
                        texture_entry(3, source, d2, false),
                    ],
                    AaPass::MsaaResolve => {
                        vec![texture_entry(0, source, d2, true), buffer_entry(2, UNIFORM)]
                    }
                    AaPass::Widen => vec![float(0)],
                    AaPass::Morphological => {
                        vec![
                            texture_entry(0, source, d2, false),
                            buffer_entry(2, UNIFORM),
                        ]
                    }
                },
            ),
            PassKind::Composite(pass) => (
                composite_pass(pass, source),
                match pass {
                    CompositePass::Layer => vec![texture_entry(0, source, d2, false), float(1)],
                    CompositePass::Copy => vec![float(1)],
                    CompositePass::Weighted(WeightedComposite::Meshkin) => vec![
                        texture_entry(0, source, d2, false),
                        float(1),
                        buffer_entry(3, UNIFORM),
                    ],
                    CompositePass::Weighted(_) => vec![
                        texture_entry(0, source, d2, false),
                        float(1),
                        float(2),
                        buffer_entry(3, UNIFORM),
                    ],
                    CompositePass::List => vec![
                        texture_entry(0, source, d2, false),
                        buffer_entry(1, STORAGE),
                        buffer_entry(2, STORAGE),
                        buffer_entry(3, UNIFORM),
                        buffer_entry(4, STORAGE_RW),
                    ],
                },
            ),
        };
        let name = key.kind.name();
        pipeline(
            gpu,
            name,
            &code.wgsl,
            &entries,
            key.format,
            key.blend.state(0),
        )
        .map(|(pipeline, layout)| Self { pipeline, layout })
        .map_err(|message| RenderError::Pass {
            during: "creating a full-screen pipeline",
            pass: format!("the {name} pass"),
            message,
        })
    }

    /// Records the pass over the full target with `entries` bound; a
    /// blending pass loads the target, the others clear it.
    pub fn record(
        &self,
        device: &wgpu::Device,
        encoder: &mut wgpu::CommandEncoder,
        entries: &[wgpu::BindGroupEntry<'_>],
        target: &wgpu::TextureView,
        load: bool,
        timestamps: Option<wgpu::RenderPassTimestampWrites<'_>>,
    ) {
        let bg = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("full-screen pass"),
            layout: &self.layout,
            entries,
        });
        let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("full-screen pass"),
            color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                view: target,
                depth_slice: None,
                resolve_target: None,
                ops: wgpu::Operations {
                    load: if load {
                        wgpu::LoadOp::Load
                    } else {
                        wgpu::LoadOp::Clear(wgpu::Color::TRANSPARENT)
                    },
                    store: wgpu::StoreOp::Store,
                },
            })],
            depth_stencil_attachment: None,
            timestamp_writes: timestamps,
            occlusion_query_set: None,
            multiview_mask: None,
        });
        pass.set_pipeline(&self.pipeline);
        pass.set_bind_group(0, &bg, &[]);
        pass.draw(0..3, 0..1);
    }
}
