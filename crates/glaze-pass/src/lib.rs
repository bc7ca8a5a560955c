//! Full-screen passes: shaders glaze runs over a whole frame after the
//! materials have drawn it, generated from the template library like the
//! material variants and validated by naga.
//!
//! The **encode pass** reads the frame's linear colours and writes the
//! 8-bit output through the scene's display encoding (`[encodings]` in
//! library.toml): the encoding's template function, its parameters as a
//! uniform, a full-screen triangle. Only the encoding a scene uses is
//! generated. Into an sRGB target the hardware applies the curve.
//!
//! ```
//! # let lib = glaze_template::Library::default();
//! // With the shipped templates: `encode_pass(&lib, "srgb", Source::Float)`.
//! assert!(glaze_pass::encode_pass(&lib, "srgb", glaze_pass::Source::Float).is_err());
//! ```

use std::fmt::Write;

use glaze_template::Library;

pub const VERTEX_ENTRY: &str = "vs_main";
pub const FRAGMENT_ENTRY: &str = "fs_main";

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

#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum PassError {
    #[error("library.toml has no encoding `{0}`")]
    UnknownEncoding(String),
}

/// The encode pass for `encoding` reading `source`. Bindings: group 0,
/// binding 0 the source texture, binding 1 `glaze_encode` (`params:
/// vec4<f32>`).
pub fn encode_pass(
    library: &Library,
    encoding: &str,
    source: Source,
) -> Result<PassCode, PassError> {
    let e = library
        .encodings
        .get(encoding)
        .ok_or_else(|| PassError::UnknownEncoding(encoding.into()))?;
    let mut wgsl = String::new();
    for item in library.closure([e.function.as_str()]) {
        wgsl.push_str(&item.text);
        wgsl.push_str("\n\n");
    }
    let (texture, load) = match source {
        Source::Float => ("texture_2d<f32>", "textureLoad(glaze_source, at, 0)"),
        Source::Bits => (
            "texture_2d<u32>",
            "bitcast<vec4<f32>>(textureLoad(glaze_source, at, 0))",
        ),
    };
    let args: String = ["x", "y", "z", "w"]
        .iter()
        .take(e.params.len())
        .map(|c| format!(", glaze_encode.params.{c}"))
        .collect();
    let _ = write!(
        wgsl,
        "struct GlazeEncode {{
    params: vec4<f32>,
}}

@group(0) @binding(0) var glaze_source: {texture};
@group(0) @binding(1) var<uniform> glaze_encode: GlazeEncode;

// One triangle covering the target.
@vertex
fn vs_main(@builtin(vertex_index) i: u32) -> @builtin(position) vec4<f32> {{
    let uv = vec2<f32>(f32((i << 1u) & 2u), f32(i & 2u));
    return vec4<f32>(uv * 2.0 - 1.0, 0.0, 1.0);
}}

@fragment
fn fs_main(@builtin(position) pos: vec4<f32>) -> @location(0) vec4<f32> {{
    let at = vec2<i32>(pos.xy);
    let linear = {load};
    return vec4<f32>({}(linear.rgb{args}), 1.0);
}}
",
        e.function
    );
    Ok(PassCode {
        wgsl,
        params: e.params.clone(),
        srgb_target: e.srgb_target,
    })
}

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
