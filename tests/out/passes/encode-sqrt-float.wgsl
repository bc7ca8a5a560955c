fn encode_sqrt(c: vec3<f32>) -> vec3<f32> {
    return sqrt(clamp(c, vec3<f32>(0.0), vec3<f32>(1.0)));
}


fn glaze_encoding(c: vec3<f32>) -> vec3<f32> {
    return encode_sqrt(c);
}

// The frame's texels as floats (`Rgba32Float`).
alias GlazeTexel = f32;

fn glaze_texel_in(t: vec4<f32>) -> vec4<f32> {
    return t;
}

fn glaze_texel_out(c: vec4<f32>) -> vec4<f32> {
    return c;
}

// One triangle covering the target.
@vertex
fn vs_main(@builtin(vertex_index) i: u32) -> @builtin(position) vec4<f32> {
    let uv = vec2<f32>(f32((i << 1u) & 2u), f32(i & 2u));
    return vec4<f32>(uv * 2.0 - 1.0, 0.0, 1.0);
}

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
