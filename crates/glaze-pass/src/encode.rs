//! The encode pass: a frame's linear colours through a display encoding
//! of the template library into 8-bit output.

use std::fmt::Write;

use glaze_template::Library;

use crate::{FULL_SCREEN, PassCode, Source};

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
{FULL_SCREEN}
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
