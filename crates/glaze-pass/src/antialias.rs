//! Antialiasing passes: fixed full-screen shaders, one per method, over
//! the frame's f32 colours (float texels, or f32 bits in an integer
//! target on GL). A scene that asks for no antialiasing generates none.

use crate::Source;
use crate::compose::{PassCode, part, texel};

/// Which antialiasing pass to generate.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum AaPass {
    /// Every sample frame at once (a texture array, one layer per frame)
    /// through the taps of the resolve plan.
    Resolve,
    /// One sample frame added to the running sum through the taps of
    /// that frame (the accumulation buffer, ping-ponged).
    Accumulate,
    /// The samples of a multisampled target, averaged (a box over the
    /// pixel's own samples).
    MsaaResolve,
    /// The one-sample image with luminance edges blended across: FXAA
    /// 3.11's quality path with whole-pixel steps, the algorithm
    /// `glaze_reference::morphological` defines in f64.
    Morphological,
    /// A float texture copied into the frame's texel type: where the
    /// device cannot bind a multisampled texture (wgpu's GL backend,
    /// gfx-rs/wgpu#6084), MSAA resolves in the hardware into half floats,
    /// which this widens to the frame's f32 bits.
    Widen,
}

impl AaPass {
    pub fn name(self) -> &'static str {
        match self {
            Self::Resolve => "resolve",
            Self::Accumulate => "accumulate",
            Self::MsaaResolve => "msaa-resolve",
            Self::Morphological => "morphological",
            Self::Widen => "widen",
        }
    }
}

/// Pixels the morphological pass's edge search walks each way (as
/// `glaze_reference::morphological::SEARCH`; `GLAZE_SEARCH` in
/// `morphological.wgsl`, checked by a test).
pub const MORPHOLOGICAL_SEARCH: i32 = 32;

/// An antialiasing pass reading `source` and writing the same kind of
/// texel. Bindings (group 0) by pass:
///
/// - `Resolve`: 0 `texture_2d_array` of the frames, 1 `glaze_taps:
///   array<GlazeTap>` (storage), 2 `glaze_ranges` (uniform: per parity
///   class of output pixel, its taps' range);
/// - `Accumulate`: 0 the frame `texture_2d`, 1 taps, 2 ranges (of this
///   frame's taps; `ranges[0].z` is 1 for the last frame, whose sum is
///   clamped), 3 the running sum `texture_2d`;
/// - `MsaaResolve`: 0 `texture_multisampled_2d`, 2 `glaze_samples`
///   (uniform: `count: u32`);
/// - `Morphological`: 0 `texture_2d`, 2 `glaze_edges` (uniform:
///   `threshold`, `relative`, `subpixel`);
/// - `Widen`: 0 `texture_2d<f32>` whatever the source.
///
/// The resolves clamp their result to zero below (a lanczos lobe can make
/// it negative); reads beyond the image are clamped to its edge.
pub fn aa_pass(pass: AaPass, source: Source) -> PassCode {
    let own = match pass {
        AaPass::Resolve => part!("resolve"),
        AaPass::Accumulate => part!("accumulate"),
        AaPass::MsaaResolve => part!("msaa_resolve"),
        AaPass::Morphological => part!("morphological"),
        AaPass::Widen => part!("widen"),
    };
    PassCode::compose(
        &[texel(source), part!("full_screen"), part!("aa_common"), own],
        &[],
    )
}
