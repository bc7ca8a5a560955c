//! The encode pass: a frame's linear colours through a display encoding
//! of the template library into 8-bit output.

use glaze_template::Library;

use crate::Source;
use crate::compose::{PassCode, part, texel};

#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum PassError {
    #[error("library.toml has no encoding `{0}`")]
    UnknownEncoding(String),
}

/// The encode pass for `encoding` reading `source`. Bindings: group 0,
/// binding 0 the source texture, binding 1 `glaze_encode` (`params:
/// vec4<f32>`). Its module: the encoding's template function and what it
/// needs (the library's closure), `glaze_encoding` — the one call glaze
/// writes from the library's structure, the function and as many of the
/// parameters as it takes — and `encode.wgsl`.
pub fn encode_pass(
    library: &Library,
    encoding: &str,
    source: Source,
) -> Result<PassCode, PassError> {
    let e = library
        .encodings
        .get(encoding)
        .ok_or_else(|| PassError::UnknownEncoding(encoding.into()))?;
    let mut templates = String::new();
    for item in library.closure([e.function.as_str()]) {
        templates.push_str(&item.text);
        templates.push_str("\n\n");
    }
    let args: String = ["x", "y", "z", "w"]
        .iter()
        .take(e.params.len())
        .map(|c| format!(", glaze_encode.params.{c}"))
        .collect();
    let call = format!(
        "fn glaze_encoding(c: vec3<f32>) -> vec3<f32> {{\n    return {}(c{args});\n}}\n",
        e.function
    );
    let mut code = PassCode::compose(
        &[texel(source), part!("full_screen"), part!("encode")],
        &[
            ("the library's encoding functions", templates),
            ("glaze_encoding (written from library.toml)", call),
        ],
    );
    code.params = e.params.clone();
    code.srgb_target = e.srgb_target;
    Ok(code)
}
