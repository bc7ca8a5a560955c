//! A small engine of its own that draws glaze's materials through the
//! embedding API, as docs/embedding.md describes: it opens its device,
//! owns its targets (an 8-bit sRGB colour target, `Bgra8UnormSrgb` where
//! the backend renders it, and a `Depth24Plus` depth buffer — neither is
//! glaze's own), makes its own buffers and bind groups from the layouts
//! glaze hands out, and records its own pass. glaze gives it pipelines
//! by handle and writes the bytes its buffers hold.

use glaze_runtime::{
    Depth, FrameUniform, Gpu, LightBlock, Materials, ObjectUniform, ParamsWriter, RuntimeError,
    TargetDesc, TargetHandle, VariantHandle,
};
use wgpu::util::DeviceExt;

/// The engine's device, opened as an engine would (no glaze involved).
pub struct Device {
    pub adapter: wgpu::Adapter,
    pub device: wgpu::Device,
    pub queue: wgpu::Queue,
}

impl Device {
    pub fn open(backends: wgpu::Backends) -> Option<Self> {
        let mut desc = wgpu::InstanceDescriptor::new_without_display_handle();
        desc.backends = backends;
        let instance = wgpu::Instance::new(desc);
        let adapter =
            pollster::block_on(instance.request_adapter(&wgpu::RequestAdapterOptions::default()))
                .ok()?;
        let (device, queue) = pollster::block_on(adapter.request_device(&wgpu::DeviceDescriptor {
            label: Some("engine"),
            ..Default::default()
        }))
        .ok()?;
        Some(Self {
            adapter,
            device,
            queue,
        })
    }

    /// glaze on this device (clones of the handles: the engine keeps its own).
    pub fn gpu(&self) -> Result<Gpu, RuntimeError> {
        Gpu::from_device(&self.adapter, self.device.clone(), self.queue.clone())
    }

    /// The engine's colour format: `Bgra8UnormSrgb`, a typical swapchain's,
    /// where the backend renders it (wgpu's GL backend does not).
    pub fn color_format(&self) -> wgpu::TextureFormat {
        let bgra = wgpu::TextureFormat::Bgra8UnormSrgb;
        let usable = self
            .adapter
            .get_texture_format_features(bgra)
            .allowed_usages
            .contains(wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::COPY_SRC);
        if usable && self.adapter.get_info().backend != wgpu::Backend::Gl {
            bgra
        } else {
            wgpu::TextureFormat::Rgba8UnormSrgb
        }
    }
}

pub const DEPTH: wgpu::TextureFormat = wgpu::TextureFormat::Depth24Plus;

/// The engine's target description for glaze: its colour format and its
/// depth buffer.
pub fn target(format: wgpu::TextureFormat) -> TargetDesc {
    TargetDesc::new(format).with_depth(Depth::less(DEPTH))
}

/// One light of the frame: its configuration (`point`, `spot:windowed`,
/// ...), which light of that configuration it is, and its fields.
pub struct Light {
    pub config: String,
    pub index: u32,
    pub fields: Vec<(String, Vec<f32>)>,
}

/// What the engine draws: a mesh (positions and normals interleaved, as
/// glaze's vertex layout wants), a variant and its parameters.
pub struct Object {
    pub vertices: Vec<[f32; 6]>,
    pub indices: Vec<u32>,
    pub variant: VariantHandle,
    pub model: [f32; 16],
    pub params: ParamsWriter,
}

/// An object's GPU side, made once.
struct Prepared {
    vertices: wgpu::Buffer,
    /// The object's transform, glaze's instance layout (vertex slot 1).
    instance: wgpu::Buffer,
    indices: wgpu::Buffer,
    count: u32,
    frame: wgpu::BindGroup,
    material: Option<wgpu::BindGroup>,
    object: wgpu::BindGroup,
}

/// The engine's frame: its buffers and bind groups per object, and the
/// light buffers of each variant.
pub struct Frame {
    frame: wgpu::Buffer,
    prepared: Vec<(VariantHandle, Prepared)>,
}

impl Frame {
    /// Makes every buffer and bind group the objects need: the frame
    /// uniform, each variant's light buffers (filled from `lights`), the
    /// material groups (glaze evaluates hoisted values here) and the
    /// object uniforms.
    pub fn new(
        materials: &mut Materials,
        objects: &[Object],
        frame: &FrameUniform,
        lights: &[Light],
    ) -> Result<Self, Box<dyn std::error::Error>> {
        let device = materials.gpu.device.clone();
        let frame_buf = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("engine frame"),
            contents: &frame.bytes(),
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
        });
        let mut prepared = Vec::new();
        for o in objects {
            let blocks = light_blocks(materials, o.variant, lights)?;
            let light_bufs: Vec<(u32, wgpu::Buffer)> = blocks
                .iter()
                .map(|b| {
                    let buf = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                        label: Some(&b.kind),
                        contents: b.bytes(),
                        usage: b.usage(),
                    });
                    (b.binding, buf)
                })
                .collect();
            let material = materials.material_bind_group(o.variant, &o.params)?;
            let layouts = materials.bind_group_layouts(o.variant)?;
            let mut entries = vec![wgpu::BindGroupEntry {
                binding: 0,
                resource: frame_buf.as_entire_binding(),
            }];
            for (binding, buf) in &light_bufs {
                entries.push(wgpu::BindGroupEntry {
                    binding: *binding,
                    resource: buf.as_entire_binding(),
                });
            }
            let frame_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
                label: Some("engine frame"),
                layout: layouts.frame,
                entries: &entries,
            });
            let object = ObjectUniform::new(o.model);
            let object_buf = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some("engine object"),
                contents: &object.bytes(),
                usage: wgpu::BufferUsages::UNIFORM,
            });
            let instance = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some("engine instance"),
                contents: &object.instance_bytes(),
                usage: wgpu::BufferUsages::VERTEX,
            });
            let object = device.create_bind_group(&wgpu::BindGroupDescriptor {
                label: Some("engine object"),
                layout: layouts.object,
                entries: &[wgpu::BindGroupEntry {
                    binding: 0,
                    resource: object_buf.as_entire_binding(),
                }],
            });
            prepared.push((
                o.variant,
                Prepared {
                    instance,
                    vertices: device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                        label: Some("engine vertices"),
                        contents: bytemuck::cast_slice(&o.vertices),
                        usage: wgpu::BufferUsages::VERTEX,
                    }),
                    indices: device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                        label: Some("engine indices"),
                        contents: bytemuck::cast_slice(&o.indices),
                        usage: wgpu::BufferUsages::INDEX,
                    }),
                    count: o.indices.len() as u32,
                    frame: frame_group,
                    material,
                    object,
                },
            ));
        }
        Ok(Self {
            frame: frame_buf,
            prepared,
        })
    }

    /// A new camera: the one buffer every variant's frame group shares.
    pub fn write_frame(&self, queue: &wgpu::Queue, frame: &FrameUniform) {
        queue.write_buffer(&self.frame, 0, &frame.bytes());
    }

    /// Records the engine's pass: every object with the pipeline glaze
    /// looks up by handle for the engine's target.
    pub fn record(
        &self,
        materials: &mut Materials,
        target: TargetHandle,
        encoder: &mut wgpu::CommandEncoder,
        color: &wgpu::TextureView,
        depth: &wgpu::TextureView,
        clear: wgpu::Color,
    ) -> Result<(), RuntimeError> {
        // Pipelines first (made on first use), then the pass that uses them.
        let mut pipelines = Vec::with_capacity(self.prepared.len());
        for (v, _) in &self.prepared {
            pipelines.push(materials.pipeline(*v, target)?.clone());
        }
        let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("engine opaque"),
            color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                view: color,
                depth_slice: None,
                resolve_target: None,
                ops: wgpu::Operations {
                    load: wgpu::LoadOp::Clear(clear),
                    store: wgpu::StoreOp::Store,
                },
            })],
            depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                view: depth,
                depth_ops: Some(wgpu::Operations {
                    load: wgpu::LoadOp::Clear(1.0),
                    store: wgpu::StoreOp::Store,
                }),
                stencil_ops: None,
            }),
            ..Default::default()
        });
        for ((_, p), pipeline) in self.prepared.iter().zip(&pipelines) {
            pass.set_pipeline(pipeline);
            pass.set_bind_group(0, &p.frame, &[]);
            // The object is group 2 whether or not the variant has a
            // material group (its layout leaves group 1 empty then).
            if let Some(m) = &p.material {
                pass.set_bind_group(1, m, &[]);
            }
            pass.set_bind_group(2, &p.object, &[]);
            pass.set_vertex_buffer(0, p.vertices.slice(..));
            pass.set_vertex_buffer(1, p.instance.slice(..));
            pass.set_index_buffer(p.indices.slice(..), wgpu::IndexFormat::Uint32);
            pass.draw_indexed(0..p.count, 0, 0..1);
        }
        Ok(())
    }
}

/// A variant's light buffers with the frame's lights written in: each
/// light at its place among its configuration's (`LightBlock::index`).
pub fn light_blocks(
    materials: &Materials,
    variant: VariantHandle,
    lights: &[Light],
) -> Result<Vec<LightBlock>, Box<dyn std::error::Error>> {
    // Sized for the frame's lights: as many of each configuration as it
    // has (a dynamic variant holds any number; an exact one its own).
    let mut counts: Vec<(&str, u32)> = Vec::new();
    for l in lights {
        match counts.iter_mut().find(|(c, _)| *c == l.config) {
            Some((_, n)) => *n = (*n).max(l.index + 1),
            None => counts.push((&l.config, l.index + 1)),
        }
    }
    let mut blocks = materials.lights_for(variant, &counts)?;
    let library = &materials.project().library;
    for l in lights {
        let (slot, _) = library
            .config(&l.config)
            .ok_or_else(|| format!("no light configuration `{}`", l.config))?;
        for b in &mut blocks {
            if let Some(at) = b.index(slot, l.index) {
                for (field, values) in &l.fields {
                    b.set(at, field, values)?;
                }
            }
        }
    }
    Ok(blocks)
}

/// The engine's colour and depth textures, and a readback of the colour.
pub struct Targets {
    pub color: wgpu::Texture,
    pub depth: wgpu::Texture,
    pub width: u32,
    pub height: u32,
}

impl Targets {
    pub fn new(
        device: &wgpu::Device,
        format: wgpu::TextureFormat,
        width: u32,
        height: u32,
    ) -> Self {
        let make = |format, usage, label| {
            device.create_texture(&wgpu::TextureDescriptor {
                label: Some(label),
                size: wgpu::Extent3d {
                    width,
                    height,
                    depth_or_array_layers: 1,
                },
                mip_level_count: 1,
                sample_count: 1,
                dimension: wgpu::TextureDimension::D2,
                format,
                usage,
                view_formats: &[],
            })
        };
        Self {
            color: make(
                format,
                wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::COPY_SRC,
                "engine colour",
            ),
            depth: make(
                DEPTH,
                wgpu::TextureUsages::RENDER_ATTACHMENT,
                "engine depth",
            ),
            width,
            height,
        }
    }

    /// The colour target's texels as RGBA8 codes, row by row.
    pub fn read(&self, device: &wgpu::Device, queue: &wgpu::Queue) -> Vec<[u8; 4]> {
        read_rgba8(device, queue, &self.color)
    }
}

/// An 8-bit RGBA or BGRA texture's texels as RGBA8 codes, row by row (a
/// surface's texture too, where it may be copied from).
pub fn read_rgba8(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    texture: &wgpu::Texture,
) -> Vec<[u8; 4]> {
    let (width, height) = (texture.width(), texture.height());
    let row = (width * 4).div_ceil(256) * 256;
    let buf = device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("engine readback"),
        size: u64::from(row * height),
        usage: wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::MAP_READ,
        mapped_at_creation: false,
    });
    let mut encoder = device.create_command_encoder(&Default::default());
    encoder.copy_texture_to_buffer(
        texture.as_image_copy(),
        wgpu::TexelCopyBufferInfo {
            buffer: &buf,
            layout: wgpu::TexelCopyBufferLayout {
                offset: 0,
                bytes_per_row: Some(row),
                rows_per_image: None,
            },
        },
        texture.size(),
    );
    queue.submit([encoder.finish()]);
    buf.slice(..).map_async(wgpu::MapMode::Read, |_| {});
    device
        .poll(wgpu::PollType::wait_indefinitely())
        .expect("the readback finishes");
    let data = buf.slice(..).get_mapped_range().expect("mapped above");
    let bgra = matches!(
        texture.format(),
        wgpu::TextureFormat::Bgra8UnormSrgb | wgpu::TextureFormat::Bgra8Unorm
    );
    let mut out = Vec::with_capacity((width * height) as usize);
    for y in 0..height {
        for x in 0..width {
            let i = (y * row + x * 4) as usize;
            let t = [data[i], data[i + 1], data[i + 2], data[i + 3]];
            out.push(if bgra { [t[2], t[1], t[0], t[3]] } else { t });
        }
    }
    out
}
