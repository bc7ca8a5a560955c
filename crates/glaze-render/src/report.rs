//! What a frame reports (`FrameReport`, for `glaze render -v`, the tests
//! and the accuracy runs) and what a renderer has made (`Resources`).

use std::collections::BTreeMap;

use super::TargetRecord;

/// What a frame needed and did, for `glaze render -v`.
#[derive(Clone, Debug, Default)]
pub struct FrameReport {
    /// One line per distinct variant used: `material {features} [lights]`.
    pub variants: Vec<String>,
    /// Variants compiled for this frame.
    pub compiled: Vec<String>,
    /// Exact variants missing from the cache whose objects this frame
    /// drew with the dynamic variant instead, while they compile on the
    /// worker (`MaterialsOptions::fallback`).
    pub fallbacks: Vec<String>,
    /// Exact variants the worker finished before this frame: from now on
    /// drawn in place of their fallbacks.
    pub swapped: Vec<String>,
    /// How many objects this frame drew with each kind of variant.
    pub drawn: DrawnWith,
    pub passes: Vec<String>,
    /// GPU time of the render pass from timestamp queries, in
    /// nanoseconds, where the device offers them (lavapipe: CPU time of
    /// its execution).
    pub pass_ns: Option<f64>,
    /// GPU time of the encode pass (8-bit output), likewise.
    pub encode_ns: Option<f64>,
    /// GPU time of the antialiasing passes (resolve, accumulation, MSAA
    /// resolve, morphological), likewise.
    pub antialias_ns: Option<f64>,
    /// GPU time of the transparency passes beyond the opaque one
    /// (layers, peels, accumulation, lists, composites), likewise.
    pub transparency_ns: Option<f64>,
    /// GPU time of every pass of the frame.
    pub frame_ns: Option<f64>,
    /// Pixels whose fragments overflowed the per-pixel lists (summed over
    /// the frame's sample frames); `None` without lists.
    pub list_overflow: Option<u32>,
    /// Every texture the frame allocated.
    pub targets: Vec<TargetRecord>,
    /// Draw calls of the frame's scene passes (every pass, every sample
    /// frame): a run of identical objects is one instanced draw.
    pub draw_calls: u32,
}

impl FrameReport {
    /// The frame's GPU times from its passes' timestamps, summed by the
    /// passes' labels.
    pub(super) fn times(&mut self, timer: &super::execute::Timer, pass_ns: &[f64]) {
        let transparency = |n: &str| {
            matches!(
                n,
                "transparency"
                    | "composite"
                    | "peel"
                    | "peel under"
                    | "peel clear"
                    | "list resolve"
            )
        };
        self.pass_ns = timer.sum(pass_ns, &|n| n == "opaque");
        self.encode_ns = timer.sum(pass_ns, &|n| n == "encode");
        self.transparency_ns = timer.sum(pass_ns, &transparency);
        self.antialias_ns = timer.sum(pass_ns, &|n| {
            n != "opaque" && n != "encode" && n != "widen" && n != "shadow" && !transparency(n)
        });
        self.frame_ns = timer.sum(pass_ns, &|_| true);
    }

    /// Bytes of every texture the frame allocated.
    pub fn target_bytes(&self) -> u64 {
        self.targets.iter().map(|t| t.bytes).sum()
    }
}

/// Objects of a frame by the kind of variant that drew them: the exact
/// one (cached or compiled now), the dynamic-lights fallback, or the
/// material's ubershader.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct DrawnWith {
    pub exact: usize,
    pub dynamic: usize,
    pub ubershader: usize,
}

/// What a renderer has made beyond its variants' one-sample pipelines.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Resources {
    /// Variant pipelines by sample count.
    pub pipelines_by_samples: BTreeMap<u32, usize>,
    /// Variant pipelines that blend, or test or write what an opaque draw
    /// does not (transparency).
    pub blended_pipelines: usize,
    /// Antialiasing passes made, by name.
    pub antialias_passes: Vec<&'static str>,
    /// Compositing passes made (transparency), by name.
    pub composite_passes: Vec<&'static str>,
    /// Encode passes made, by encoding.
    pub encode_passes: Vec<String>,
    /// Hoisted value sets kept (at most `HOISTED_CAPACITY`).
    pub hoisted_sets: usize,
    /// Meshes uploaded (each kind once, whatever the frames and objects).
    pub meshes: usize,
    /// Frames whose draws (buffers, bind groups) were made, and frames
    /// that reused the last frame's, rewriting only what changed.
    pub draws_built: usize,
    pub draws_reused: usize,
}

/// How often a frame made its draws, and how often it reused them.
#[derive(Default)]
pub(super) struct DrawCounts {
    pub built: std::sync::atomic::AtomicUsize,
    pub reused: std::sync::atomic::AtomicUsize,
}
