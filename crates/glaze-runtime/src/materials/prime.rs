//! Priming a new pipeline with one draw (and its hoist pipeline with one
//! dispatch) where it was made. Some drivers compile a pipeline's shaders
//! only when it first draws — Mesa's lavapipe and llvmpipe JIT the
//! fragment code then, seconds for a large variant in a software
//! rasteriser — so a variant a worker made would still stall the first
//! frame that draws it (measured: docs/performance.md). One triangle into a 1×1
//! target of the pipeline's own formats, from zeroed buffers of the sizes
//! its layouts declare, moves that compile to the thread that made the
//! pipeline (a worker, or the warm-up). Best effort: a device that
//! compiles at creation just draws one empty triangle.

use wgpu::util::DeviceExt;

use super::layouts::{Layouts, Shape};
use super::{FRAME_SIZE, INSTANCE_STRIDE, OBJECT_SIZE, TargetDesc, VERTEX_STRIDE};
use crate::Gpu;

/// A zeroed buffer of at least `size` bytes (a multiple of 16, at least
/// 16: what any binding of it needs).
fn zeroed(device: &wgpu::Device, size: u64, usage: wgpu::BufferUsages) -> wgpu::Buffer {
    device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
        label: Some("glaze prime"),
        contents: &vec![0u8; size.max(16).next_multiple_of(16) as usize],
        usage,
    })
}

/// A 1×1 texture of `format` with `samples`, and its view.
fn texel(
    device: &wgpu::Device,
    format: wgpu::TextureFormat,
    samples: u32,
    usage: wgpu::TextureUsages,
) -> wgpu::TextureView {
    device
        .create_texture(&wgpu::TextureDescriptor {
            label: Some("glaze prime"),
            size: wgpu::Extent3d {
                width: 1,
                height: 1,
                depth_or_array_layers: 1,
            },
            mip_level_count: 1,
            sample_count: samples,
            dimension: wgpu::TextureDimension::D2,
            format,
            usage,
            view_formats: &[],
        })
        .create_view(&Default::default())
}

/// Draws one triangle with `pipeline` into a 1×1 `target`, every binding
/// of `layouts` zeroed, and submits it. A pass group (transparency) is not
/// primed: opaque pipelines are the eager ones.
pub(crate) fn prime(
    gpu: &Gpu,
    layouts: &Layouts,
    shape: &Shape,
    pipeline: &wgpu::RenderPipeline,
    target: &TargetDesc,
) {
    if layouts.pass.is_some() {
        return;
    }
    let device = &gpu.device;
    let uniform = wgpu::BufferUsages::UNIFORM;
    let storage = wgpu::BufferUsages::STORAGE;
    let _ = gpu.scoped(|| {
        let mut frame_buffers = vec![(0, zeroed(device, FRAME_SIZE as u64, uniform))];
        for l in &shape.lights {
            let usage = if l.dynamic { storage } else { uniform };
            frame_buffers.push((l.binding, zeroed(device, l.min_size, usage)));
        }
        if shape.shadows {
            let data =
                u64::from(glaze_graph::SHADOW_ENTRY_SIZE) * u64::from(glaze_graph::MAX_SHADOWED);
            frame_buffers.push((
                glaze_graph::SHADOW_DATA_BINDING,
                zeroed(device, data, storage),
            ));
            frame_buffers.push((glaze_graph::SHADOW_MAP_BINDING, zeroed(device, 16, storage)));
        }
        let group = |layout: &wgpu::BindGroupLayout, entries: &[wgpu::BindGroupEntry<'_>]| {
            device.create_bind_group(&wgpu::BindGroupDescriptor {
                label: Some("glaze prime"),
                layout,
                entries,
            })
        };
        let entries: Vec<wgpu::BindGroupEntry<'_>> = frame_buffers
            .iter()
            .map(|(binding, b)| wgpu::BindGroupEntry {
                binding: *binding,
                resource: b.as_entire_binding(),
            })
            .collect();
        let frame = group(&layouts.frame, &entries);
        let params = zeroed(device, u64::from(shape.params_size), uniform);
        let hoisted = zeroed(device, u64::from(shape.hoisted_size), uniform);
        let view = texel(
            device,
            wgpu::TextureFormat::Rgba8Unorm,
            1,
            wgpu::TextureUsages::TEXTURE_BINDING,
        );
        let sampler = device.create_sampler(&wgpu::SamplerDescriptor {
            mag_filter: wgpu::FilterMode::Linear,
            min_filter: wgpu::FilterMode::Linear,
            ..Default::default()
        });
        let material = layouts.material.as_ref().map(|layout| {
            let mut entries = Vec::new();
            if shape.params() {
                entries.push(wgpu::BindGroupEntry {
                    binding: 0,
                    resource: params.as_entire_binding(),
                });
            }
            if shape.hoisted() {
                entries.push(wgpu::BindGroupEntry {
                    binding: 1,
                    resource: hoisted.as_entire_binding(),
                });
            }
            for (t, s) in &shape.textures {
                entries.push(wgpu::BindGroupEntry {
                    binding: *t,
                    resource: wgpu::BindingResource::TextureView(&view),
                });
                entries.push(wgpu::BindGroupEntry {
                    binding: *s,
                    resource: wgpu::BindingResource::Sampler(&sampler),
                });
            }
            group(layout, &entries)
        });
        let object_buffer = zeroed(device, OBJECT_SIZE as u64, uniform);
        let object = group(
            &layouts.object,
            &[wgpu::BindGroupEntry {
                binding: 0,
                resource: object_buffer.as_entire_binding(),
            }],
        );
        let vertex = wgpu::BufferUsages::VERTEX;
        let vertices = zeroed(device, 3 * VERTEX_STRIDE, vertex);
        let instance = zeroed(device, INSTANCE_STRIDE, vertex);
        let surface = zeroed(device, 3 * glaze_graph::SurfaceAttributes::STRIDE, vertex);
        let attachment = wgpu::TextureUsages::RENDER_ATTACHMENT;
        let colors: Vec<wgpu::TextureView> = target
            .colors
            .iter()
            .map(|c| texel(device, c.format, target.samples, attachment))
            .collect();
        let depth = target
            .depth
            .map(|d| texel(device, d.format, target.samples, attachment));
        let mut encoder = device.create_command_encoder(&Default::default());
        {
            let color_attachments: Vec<Option<wgpu::RenderPassColorAttachment<'_>>> = colors
                .iter()
                .map(|view| {
                    Some(wgpu::RenderPassColorAttachment {
                        view,
                        depth_slice: None,
                        resolve_target: None,
                        ops: wgpu::Operations {
                            load: wgpu::LoadOp::Clear(wgpu::Color::TRANSPARENT),
                            store: wgpu::StoreOp::Discard,
                        },
                    })
                })
                .collect();
            let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some("glaze prime"),
                color_attachments: &color_attachments,
                depth_stencil_attachment: depth.as_ref().map(|view| {
                    wgpu::RenderPassDepthStencilAttachment {
                        view,
                        depth_ops: Some(wgpu::Operations {
                            load: wgpu::LoadOp::Clear(1.0),
                            store: wgpu::StoreOp::Discard,
                        }),
                        stencil_ops: None,
                    }
                }),
                ..Default::default()
            });
            pass.set_pipeline(pipeline);
            pass.set_bind_group(0, &frame, &[]);
            if let Some(m) = &material {
                pass.set_bind_group(1, m, &[]);
            }
            pass.set_bind_group(2, &object, &[]);
            pass.set_vertex_buffer(0, vertices.slice(..));
            pass.set_vertex_buffer(1, instance.slice(..));
            if layouts.attributes.uv || layouts.attributes.tangent {
                pass.set_vertex_buffer(2, surface.slice(..));
            }
            pass.draw(0..3, 0..1);
        }
        gpu.queue.submit([encoder.finish()]);
    });
}

/// As `prime`, for a variant's hoist compute pipeline: one dispatch from
/// zeroed parameters (`params_size` bytes; 0: it binds none) into a
/// zeroed `Hoisted` of `size` bytes.
pub(crate) fn prime_hoist(
    gpu: &Gpu,
    pipeline: &wgpu::ComputePipeline,
    params_size: u32,
    size: u32,
) {
    let device = &gpu.device;
    let _ = gpu.scoped(|| {
        let params = zeroed(device, u64::from(params_size), wgpu::BufferUsages::UNIFORM);
        let out = zeroed(device, u64::from(size), wgpu::BufferUsages::STORAGE);
        let bg = hoist_group(device, pipeline, (params_size > 0).then_some(&params), &out);
        let mut encoder = device.create_command_encoder(&Default::default());
        {
            let mut pass = encoder.begin_compute_pass(&Default::default());
            pass.set_pipeline(pipeline);
            pass.set_bind_group(0, &bg, &[]);
            pass.dispatch_workgroups(1, 1, 1);
        }
        gpu.queue.submit([encoder.finish()]);
    });
}

/// The bind group of a hoist dispatch: its parameters at binding 0 (none
/// for a material without any) and the `Hoisted` it writes at 1.
pub(crate) fn hoist_group(
    device: &wgpu::Device,
    pipeline: &wgpu::ComputePipeline,
    params: Option<&wgpu::Buffer>,
    out: &wgpu::Buffer,
) -> wgpu::BindGroup {
    let mut entries = vec![wgpu::BindGroupEntry {
        binding: 1,
        resource: out.as_entire_binding(),
    }];
    if let Some(p) = params {
        entries.insert(
            0,
            wgpu::BindGroupEntry {
                binding: 0,
                resource: p.as_entire_binding(),
            },
        );
    }
    device.create_bind_group(&wgpu::BindGroupDescriptor {
        label: Some("hoist"),
        layout: &pipeline.get_bind_group_layout(0),
        entries: &entries,
    })
}
