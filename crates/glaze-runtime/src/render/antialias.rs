//! Antialiasing on the GPU, as the scene's `[output.antialias]` asks:
//! which sample frames are drawn, into which targets, and the pass that
//! turns them into the frame's one colour per pixel. Without
//! `[output.antialias]` nothing here runs or is allocated.

use glaze_pass::{AaPass, Source, aa_pass};
use glaze_sampling::Plan;
use glaze_scene::{AaMethod, Morphological, Scene};
use wgpu::util::DeviceExt;

use crate::{Gpu, RuntimeError};

/// How a frame samples.
pub(super) enum Sampling {
    /// One sample at each pixel centre.
    Single,
    /// One frame per distinct sample position, all held in a texture array
    /// (`held`, SSAA) or summed into an accumulation buffer as each is
    /// drawn; resolved through the plan's taps.
    Frames {
        plan: Plan,
        held: bool,
        what: String,
    },
    /// A multisampled target, shaded once per pixel.
    Msaa { samples: u32 },
    /// The one-sample image, post-processed.
    Morphological(Morphological),
}

impl Sampling {
    pub fn of(scene: &Scene) -> Self {
        let Some(aa) = &scene.output.antialias else {
            return Self::Single;
        };
        match &aa.method {
            AaMethod::Ssaa(ss) | AaMethod::Accumulation(ss) => {
                let filter = match ss.filter {
                    Some((f, r)) => format!(" through {} r={r}", f.name()),
                    None => " at its own weights".into(),
                };
                Self::Frames {
                    plan: ss.plan(),
                    held: matches!(aa.method, AaMethod::Ssaa(_)),
                    what: format!("{} {}{filter}", ss.pattern.name(), ss.samples),
                }
            }
            AaMethod::Msaa { samples } => Self::Msaa { samples: *samples },
            AaMethod::Morphological(m) => Self::Morphological(*m),
        }
    }

    /// The fractional sample position of each frame drawn.
    pub fn offsets(&self) -> Vec<(f64, f64)> {
        match self {
            Self::Frames { plan, .. } => plan.frames.clone(),
            _ => vec![(0.5, 0.5)],
        }
    }

    /// Samples a pixel of the drawn targets has: the pipelines' count.
    pub fn target_samples(&self) -> u32 {
        match self {
            Self::Msaa { samples } => *samples,
            _ => 1,
        }
    }

    /// The antialiasing pass the frame runs, if any.
    pub fn pass(&self) -> Option<AaPass> {
        match self {
            Self::Single => None,
            Self::Frames { held: true, .. } => Some(AaPass::Resolve),
            Self::Frames { held: false, .. } => Some(AaPass::Accumulate),
            Self::Msaa { samples: 1 } => None,
            Self::Msaa { .. } => Some(AaPass::MsaaResolve),
            Self::Morphological(_) => Some(AaPass::Morphological),
        }
    }
}

/// A compiled antialiasing pass.
pub(super) struct AaPipeline {
    pub pipeline: wgpu::RenderPipeline,
    pub layout: wgpu::BindGroupLayout,
}

fn texture_entry(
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

fn buffer_entry(binding: u32, ty: wgpu::BufferBindingType) -> wgpu::BindGroupLayoutEntry {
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
const UNIFORM: wgpu::BufferBindingType = wgpu::BufferBindingType::Uniform;

impl AaPipeline {
    pub fn new(gpu: &Gpu, pass: AaPass, format: wgpu::TextureFormat) -> Result<Self, RuntimeError> {
        let source = if gpu.float_target {
            Source::Float
        } else {
            Source::Bits
        };
        let code = aa_pass(pass, source);
        let d2 = wgpu::TextureViewDimension::D2;
        let entries = match pass {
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
            AaPass::Widen => vec![texture_entry(0, Source::Float, d2, false)],
            AaPass::Morphological => vec![
                texture_entry(0, source, d2, false),
                buffer_entry(2, UNIFORM),
            ],
        };
        let device = &gpu.device;
        gpu.scoped(|| {
            let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
                label: Some(pass.name()),
                entries: &entries,
            });
            let pl = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
                label: Some(pass.name()),
                bind_group_layouts: &[Some(&layout)],
                immediate_size: 0,
            });
            let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
                label: Some(pass.name()),
                source: wgpu::ShaderSource::Wgsl(code.wgsl.as_str().into()),
            });
            let pipeline = device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
                label: Some(pass.name()),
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
                        blend: None,
                        write_mask: wgpu::ColorWrites::ALL,
                    })],
                }),
                multiview_mask: None,
                cache: None,
            });
            Self { pipeline, layout }
        })
        .map_err(|message| RuntimeError::Wgpu {
            during: "creating the antialiasing pipeline",
            material: format!("({} pass)", pass.name()),
            variant: pass.name().into(),
            message,
        })
    }

    /// Records the pass over the full target with `entries` bound.
    pub fn record(
        &self,
        device: &wgpu::Device,
        encoder: &mut wgpu::CommandEncoder,
        entries: &[wgpu::BindGroupEntry<'_>],
        target: &wgpu::TextureView,
        timestamps: Option<wgpu::RenderPassTimestampWrites<'_>>,
    ) {
        let bg = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("antialias"),
            layout: &self.layout,
            entries,
        });
        let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("antialias"),
            color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                view: target,
                depth_slice: None,
                resolve_target: None,
                ops: wgpu::Operations {
                    load: wgpu::LoadOp::Clear(wgpu::Color::BLACK),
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

/// The taps of a plan as the resolve passes read them (`GlazeTap`: layer,
/// dx, dy, weight — 16 bytes), ordered by `order`, and per group of
/// `order`'s first key the ranges of each parity class.
pub(super) struct TapBuffers {
    pub taps: wgpu::Buffer,
    /// One `GlazeRanges` uniform per frame (accumulation) or one for all
    /// (SSAA).
    pub ranges: Vec<wgpu::Buffer>,
}

impl TapBuffers {
    /// For SSAA: every tap, grouped by class.
    pub fn all(device: &wgpu::Device, plan: &Plan) -> Self {
        let mut bytes = Vec::new();
        let mut ranges = [[0u32; 4]; 4];
        let mut n = 0u32;
        for (c, taps) in plan.classes.iter().enumerate() {
            ranges[c][0] = n;
            for t in taps {
                push_tap(&mut bytes, t);
                n += 1;
            }
            ranges[c][1] = n;
        }
        Self {
            taps: storage(device, &bytes),
            ranges: vec![ranges_buffer(device, &ranges)],
        }
    }

    /// For accumulation: per frame, its taps grouped by class; the last
    /// frame's ranges flag the final clamp.
    pub fn per_frame(device: &wgpu::Device, plan: &Plan) -> Self {
        let mut bytes = Vec::new();
        let mut all_ranges = Vec::new();
        let mut n = 0u32;
        let frames = plan.frames.len() as u32;
        for f in 0..frames {
            let mut ranges = [[0u32; 4]; 4];
            for (c, taps) in plan.classes.iter().enumerate() {
                ranges[c][0] = n;
                for t in taps.iter().filter(|t| t.frame == f) {
                    push_tap(&mut bytes, t);
                    n += 1;
                }
                ranges[c][1] = n;
            }
            ranges[0][2] = u32::from(f + 1 == frames);
            all_ranges.push(ranges_buffer(device, &ranges));
        }
        Self {
            taps: storage(device, &bytes),
            ranges: all_ranges,
        }
    }
}

fn push_tap(bytes: &mut Vec<u8>, t: &glaze_sampling::Tap) {
    bytes.extend(t.frame.to_le_bytes());
    bytes.extend(t.dx.to_le_bytes());
    bytes.extend(t.dy.to_le_bytes());
    bytes.extend((t.weight as f32).to_le_bytes());
}

fn storage(device: &wgpu::Device, bytes: &[u8]) -> wgpu::Buffer {
    // A class may have no taps in a frame; the buffer is never empty.
    let mut b = bytes.to_vec();
    b.resize(b.len().max(16), 0);
    device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
        label: Some("taps"),
        contents: &b,
        usage: wgpu::BufferUsages::STORAGE,
    })
}

fn ranges_buffer(device: &wgpu::Device, ranges: &[[u32; 4]; 4]) -> wgpu::Buffer {
    device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
        label: Some("tap ranges"),
        contents: bytemuck::cast_slice(ranges),
        usage: wgpu::BufferUsages::UNIFORM,
    })
}

/// A small uniform of f32 or u32 values, padded to 16 bytes.
pub(super) fn uniform(device: &wgpu::Device, words: &[[u8; 4]]) -> wgpu::Buffer {
    let mut bytes: Vec<u8> = words.iter().flatten().copied().collect();
    bytes.resize(bytes.len().div_ceil(16).max(1) * 16, 0);
    device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
        label: Some("antialias params"),
        contents: &bytes,
        usage: wgpu::BufferUsages::UNIFORM,
    })
}
