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

// A layer copied out as it is, for the pipeline's blending (a depth peel
// added under the peels before it).
@group(0) @binding(1) var glaze_layer: texture_2d<f32>;

@fragment
fn fs_main(@builtin(position) pos: vec4<f32>) -> @location(0) vec4<f32> {
    return textureLoad(glaze_layer, vec2<i32>(pos.xy), 0);
}
