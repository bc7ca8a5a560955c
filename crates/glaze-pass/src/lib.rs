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
mod compose;
mod composite;
mod encode;
mod shadow;

pub use antialias::{AaPass, MORPHOLOGICAL_SEARCH, aa_pass};
pub use compose::{Part, PassCode};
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

/// A pass that does not parse or validate: a glaze bug, located in the
/// file of glaze-pass it is in.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("{file}:{line}:{column}: {message} (a bug in glaze's passes, please report it)")]
pub struct InvalidPass {
    pub file: String,
    pub line: usize,
    pub column: usize,
    pub message: String,
}

/// Parses and validates a pass's WGSL with naga.
pub fn validate(code: &PassCode) -> Result<naga::Module, InvalidPass> {
    let fail = |offset: Option<usize>, message: String| {
        let (file, line, column) = offset
            .and_then(|o| code.locate(o))
            .map_or(("(pass)".to_string(), 0, 0), |(f, l, c)| {
                (f.to_string(), l, c)
            });
        InvalidPass {
            file,
            line,
            column,
            message,
        }
    };
    let module = naga::front::wgsl::parse_str(&code.wgsl).map_err(|e| {
        let offset = e
            .labels()
            .next()
            .map(|(span, _)| span.to_range().map_or(0, |r| r.start));
        fail(offset, e.message().to_string())
    })?;
    naga::valid::Validator::new(
        naga::valid::ValidationFlags::all(),
        naga::valid::Capabilities::default(),
    )
    .validate(&module)
    .map_err(|e| {
        let offset = e
            .spans()
            .next()
            .and_then(|(span, _)| span.to_range())
            .map(|r| r.start);
        fail(offset, e.as_inner().to_string())
    })?;
    Ok(module)
}
