//! What a warm frame allocates on the CPU, counted by a global allocator:
//! the frame's fixed cost (wgpu's command encoder and passes, the
//! readback, the image) and what each object adds once its buffers and
//! bind groups are kept from the last frame.

mod counting_alloc;

use std::sync::atomic::Ordering;

use counting_alloc::ALLOCATIONS;

mod gpu_support;

use glaze_render::Renderer;
use glaze_runtime::{Backend, Gpu};
use gpu_support::*;

fn objects(n: usize) -> String {
    let mut s = String::from(
        "[output]\nwidth = 32\nheight = 32\n\n[camera]\nposition = [0.0, 0.0, 6.0]\ntarget = [0.0, 0.0, 0.0]\nfov_y_degrees = 50.0\n",
    );
    for i in 0..n {
        let (x, y) = ((i % 8) as f64 * 0.5 - 1.75, (i / 8) as f64 * 0.5 - 1.75);
        s += &format!(
            "\n[[object]]\nmesh = \"plane\"\nmaterial = \"gooch\"\ntranslate = [{x}, {y}, 0.0]\nscale = [0.2, 0.2, 1.0]\n"
        );
    }
    s + "\n[[light]]\ntype = \"directional\"\ndirection = [0.0, 0.0, -1.0]\ncolor = [1.0, 1.0, 1.0]\n"
}

/// Allocations of one warm frame (the least of five).
fn per_frame(n: usize) -> usize {
    let mut p = project();
    let s = scene_text(&mut p, &format!("{n} objects"), objects(n));
    let mut r = Renderer::new(Gpu::new(Some(Backend::Vulkan)).unwrap(), p.clone());
    for _ in 0..3 {
        r.render(&s).unwrap();
    }
    (0..5)
        .map(|_| {
            let before = ALLOCATIONS.load(Ordering::Relaxed);
            r.render(&s).unwrap();
            ALLOCATIONS.load(Ordering::Relaxed) - before
        })
        .min()
        .unwrap()
}

/// Measured 2026-12-15 (lavapipe): 230 allocations for a frame of one
/// object, 2.2 more per object; with the draws made again every frame (as
/// before they were kept) 438 and 128.6 per object. The bound catches that
/// regression; the rest per object is the frame's parameter bytes
/// (`prepare`) and wgpu's pass recording.
#[test]
fn a_warm_frame_allocates_a_bounded_amount_per_object() {
    let one = per_frame(1);
    let many = per_frame(64);
    let per_object = (many.saturating_sub(one)) as f64 / 63.0;
    eprintln!(
        "warm frame allocations: 1 object {one}, 64 objects {many}: {per_object:.1} per object"
    );
    assert!(
        per_object < 8.0,
        "{per_object} allocations per object per frame"
    );
    fixed_cost_is_bounded_over_wgpus_floor(one);
}

/// What wgpu itself allocates for the least a frame does — an encoder, a
/// render pass clearing a 32×32 colour and depth target, a copy of the
/// colour to a buffer, a submit, and the map, read and unmap of that
/// buffer — on the same device: the floor under glaze's fixed cost, which
/// a frame cannot go below without changes to wgpu.
fn wgpu_floor() -> usize {
    let gpu = Gpu::new(Some(Backend::Vulkan)).unwrap();
    let d = &gpu.device;
    let size = wgpu::Extent3d {
        width: 32,
        height: 32,
        depth_or_array_layers: 1,
    };
    let texture = |format, usage| {
        d.create_texture(&wgpu::TextureDescriptor {
            label: None,
            size,
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format,
            usage,
            view_formats: &[],
        })
    };
    let color = texture(
        wgpu::TextureFormat::Rgba32Float,
        wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::COPY_SRC,
    );
    let depth = texture(
        wgpu::TextureFormat::Depth32Float,
        wgpu::TextureUsages::RENDER_ATTACHMENT,
    );
    let (cv, dv) = (
        color.create_view(&Default::default()),
        depth.create_view(&Default::default()),
    );
    let buffer = d.create_buffer(&wgpu::BufferDescriptor {
        label: None,
        size: 32 * 32 * 16,
        usage: wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::MAP_READ,
        mapped_at_creation: false,
    });
    let frame = || {
        let mut e = d.create_command_encoder(&Default::default());
        drop(e.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: None,
            color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                view: &cv,
                depth_slice: None,
                resolve_target: None,
                ops: wgpu::Operations {
                    load: wgpu::LoadOp::Clear(wgpu::Color::BLACK),
                    store: wgpu::StoreOp::Store,
                },
            })],
            depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                view: &dv,
                depth_ops: Some(wgpu::Operations {
                    load: wgpu::LoadOp::Clear(1.0),
                    store: wgpu::StoreOp::Store,
                }),
                stencil_ops: None,
            }),
            ..Default::default()
        }));
        e.copy_texture_to_buffer(
            color.as_image_copy(),
            wgpu::TexelCopyBufferInfo {
                buffer: &buffer,
                layout: wgpu::TexelCopyBufferLayout {
                    offset: 0,
                    bytes_per_row: Some(32 * 16),
                    rows_per_image: None,
                },
            },
            size,
        );
        gpu.queue.submit([e.finish()]);
        buffer.slice(..).map_async(wgpu::MapMode::Read, |_| {});
        d.poll(wgpu::PollType::wait_indefinitely()).unwrap();
        drop(buffer.slice(..).get_mapped_range().unwrap());
        buffer.unmap();
    };
    for _ in 0..3 {
        frame();
    }
    (0..5)
        .map(|_| {
            let before = ALLOCATIONS.load(Ordering::Relaxed);
            frame();
            ALLOCATIONS.load(Ordering::Relaxed) - before
        })
        .min()
        .unwrap()
}

/// Measured 2026-12-15 (lavapipe): wgpu's floor 77 allocations, a glaze
/// frame of one object 230 — its passes' timestamps and their readback,
/// the light, frame and material uploads, the report and the image.
/// Bounded, so that a regression in the fixed cost shows. (Called from
/// the one test of this binary: the counter is global, and tests run in
/// parallel.)
fn fixed_cost_is_bounded_over_wgpus_floor(one: usize) {
    let floor = wgpu_floor();
    eprintln!("wgpu's floor {floor} allocations; a glaze frame of one object {one}");
    assert!(floor > 0, "wgpu allocates something for a frame");
    assert!(
        one < floor + 300,
        "a one-object frame allocates {one}, wgpu's floor is {floor}"
    );
}
