//! Full-screen passes: shaders glaze runs over a whole frame after the
//! materials have drawn it, generated from the template library like the
//! material variants and validated by naga.
//!
//! - The **encode pass** (`encode`) reads the frame's linear colours and
//!   writes the 8-bit output through the scene's display encoding
//!   (`[encodings]` in library.toml): the encoding's template function,
//!   its parameters as a uniform, a full-screen triangle. Only the
//!   encoding a scene uses is generated. Into an sRGB target the hardware
//!   applies the curve.
//! - The **antialiasing passes** (`antialias`): the resolve of
//!   supersampled frames through a filter's taps, the accumulation
//!   buffer's sum, the resolve of a multisampled target, and the
//!   morphological post-process (FXAA 3.11 quality) — only the one a
//!   scene asks for.
//! - The **compositing passes** (`composite`) of the transparency
//!   methods: a layer over the opaque image, a peel under the peels before
//!   it, the weighted blended composite, the per-pixel list resolve.
//! - The **shadow-map pass** (`shadow`): a shadowed light's view of the
//!   opaque objects, its linear depth per texel.
//!
//! ```
//! # let lib = glaze_template::Library::default();
//! // With the shipped templates: `encode_pass(&lib, "srgb", Source::Float)`.
//! assert!(glaze_pass::encode_pass(&lib, "srgb", glaze_pass::Source::Float).is_err());
//! ```

mod antialias;
mod composite;
mod encode;
mod shadow;

pub use antialias::{AaPass, aa_pass};
pub use composite::{CompositePass, LIST_CAPACITY, WeightedComposite, composite_pass};
pub use encode::{PassError, encode_pass};
pub use shadow::SHADOW_PASS;

pub use glaze_template::names::{FRAGMENT_ENTRY, VERTEX_ENTRY};

/// What the frame's linear colours are stored in.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Source {
    /// An `Rgba32Float` texture.
    Float,
    /// An `Rgba32Uint` texture holding f32 bits (wgpu's GL, where float
    /// targets cannot be rendered to).
    Bits,
}

/// A generated pass.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct PassCode {
    pub wgsl: String,
    /// The `[output]` fields the pass reads, in the order of
    /// `glaze_encode.params` (x, y, z, w).
    pub params: Vec<String>,
    /// Write into an sRGB target (the hardware encodes).
    pub srgb_target: bool,
}

/// One triangle covering the target.
pub(crate) const FULL_SCREEN: &str = "
@vertex
fn vs_main(@builtin(vertex_index) i: u32) -> @builtin(position) vec4<f32> {
    let uv = vec2<f32>(f32((i << 1u) & 2u), f32(i & 2u));
    return vec4<f32>(uv * 2.0 - 1.0, 0.0, 1.0);
}
";

/// Parses and validates a pass's WGSL with naga.
pub fn validate(code: &PassCode) -> Result<naga::Module, String> {
    let module =
        naga::front::wgsl::parse_str(&code.wgsl).map_err(|e| e.emit_to_string(&code.wgsl))?;
    naga::valid::Validator::new(
        naga::valid::ValidationFlags::all(),
        naga::valid::Capabilities::default(),
    )
    .validate(&module)
    .map_err(|e| e.emit_to_string(&code.wgsl))?;
    Ok(module)
}
