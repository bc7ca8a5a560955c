// The encode pass: the frame's linear colours through the display
// encoding (`glaze_encoding`, which calls the library's encoding function
// with the output's parameters) into 8-bit output.
struct GlazeEncode {
    params: vec4<f32>,
}

@group(0) @binding(0) var glaze_source: texture_2d<GlazeTexel>;
@group(0) @binding(1) var<uniform> glaze_encode: GlazeEncode;

@fragment
fn fs_main(@builtin(position) pos: vec4<f32>) -> @location(0) vec4<f32> {
    let at = vec2<i32>(pos.xy);
    let linear = glaze_texel_in(textureLoad(glaze_source, at, 0));
    return vec4<f32>(glaze_encoding(linear.rgb), 1.0);
}
