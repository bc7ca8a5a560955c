// The frame's texels as f32 bits in integers (`Rgba32Uint`): wgpu's GL
// renders no float targets, and bits keep the values exact.
alias GlazeTexel = u32;

fn glaze_texel_in(t: vec4<u32>) -> vec4<f32> {
    return bitcast<vec4<f32>>(t);
}

fn glaze_texel_out(c: vec4<f32>) -> vec4<u32> {
    return bitcast<vec4<u32>>(c);
}
