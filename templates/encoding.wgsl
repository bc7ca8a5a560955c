// Display encodings: a linear colour, clamped to [0, 1], to the value an
// 8-bit display code stores (the target's unorm conversion rounds it).
// library.toml names them under [encodings]; a scene's `[output] encoding`
// picks one, and only that one is compiled.

// The exact sRGB transfer function (IEC 61966-2-1).
fn encode_srgb(c: vec3<f32>) -> vec3<f32> {
    let x = clamp(c, vec3<f32>(0.0), vec3<f32>(1.0));
    let curve = 1.055 * pow(x, vec3<f32>(1.0 / 2.4)) - 0.055;
    return select(curve, 12.92 * x, x <= vec3<f32>(0.0031308));
}

// A pure power law, c^(1/gamma): the seed's "gamma 2.2".
fn encode_gamma(c: vec3<f32>, gamma: f32) -> vec3<f32> {
    let x = clamp(c, vec3<f32>(0.0), vec3<f32>(1.0));
    return pow(x, vec3<f32>(1.0 / gamma));
}

// The seed's cheap approximation: gamma 2.
fn encode_sqrt(c: vec3<f32>) -> vec3<f32> {
    return sqrt(clamp(c, vec3<f32>(0.0), vec3<f32>(1.0)));
}

// No encoding: the linear values as codes (and, into an sRGB target, what
// the hardware encodes).
fn encode_linear(c: vec3<f32>) -> vec3<f32> {
    return clamp(c, vec3<f32>(0.0), vec3<f32>(1.0));
}
