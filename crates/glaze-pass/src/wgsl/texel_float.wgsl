// The frame's texels as floats (`Rgba32Float`).
alias GlazeTexel = f32;

fn glaze_texel_in(t: vec4<f32>) -> vec4<f32> {
    return t;
}

fn glaze_texel_out(c: vec4<f32>) -> vec4<f32> {
    return c;
}
