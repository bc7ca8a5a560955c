// The frame's texels as f32 bits in integers (`Rgba32Uint`): wgpu's GL
// renders no float targets, and bits keep the values exact.
alias GlazeTexel = u32;

fn glaze_texel_in(t: vec4<u32>) -> vec4<f32> {
    return bitcast<vec4<f32>>(t);
}

fn glaze_texel_out(c: vec4<f32>) -> vec4<u32> {
    return bitcast<vec4<u32>>(c);
}

// One triangle covering the target.
@vertex
fn vs_main(@builtin(vertex_index) i: u32) -> @builtin(position) vec4<f32> {
    let uv = vec2<f32>(f32((i << 1u) & 2u), f32(i & 2u));
    return vec4<f32>(uv * 2.0 - 1.0, 0.0, 1.0);
}

// The opaque image a composite reads, as the frame's texels.
@group(0) @binding(0) var glaze_opaque: texture_2d<GlazeTexel>;

fn glaze_opaque_at(p: vec2<i32>) -> vec3<f32> {
    return glaze_texel_in(textureLoad(glaze_opaque, p, 0)).rgb;
}

// A premultiplied layer over the opaque image: L + (1 - L.a) O.
@group(0) @binding(1) var glaze_layer: texture_2d<f32>;

@fragment
fn fs_main(@builtin(position) pos: vec4<f32>) -> @location(0) vec4<GlazeTexel> {
    let at = vec2<i32>(pos.xy);
    let l = textureLoad(glaze_layer, at, 0);
    return glaze_texel_out(vec4<f32>(l.rgb + (1.0 - l.a) * glaze_opaque_at(at), 1.0));
}
