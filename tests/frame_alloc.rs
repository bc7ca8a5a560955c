//! What a warm frame allocates on the CPU, counted by a global allocator:
//! the frame's fixed cost (wgpu's command encoder and passes, the
//! readback, the image) and what each object adds once its buffers and
//! bind groups are kept from the last frame.

mod counting_alloc;

use std::sync::atomic::Ordering;

use counting_alloc::ALLOCATIONS;

mod gpu_support;

use glaze_runtime::{Backend, Gpu, Renderer};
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
    let mut r = Renderer::new(Gpu::new(Some(Backend::Vulkan)).unwrap(), &p);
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

/// Measured 2026-12-15 (lavapipe): 218 allocations for a frame of one
/// object, 2.3 more per object; with the draws made again every frame (as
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
}
