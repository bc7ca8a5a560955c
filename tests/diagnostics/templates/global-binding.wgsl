@group(0) @binding(0) var<uniform> tint: vec4<f32>;

fn tinted(c: vec3<f32>) -> vec3<f32> {
    return c * tint.rgb;
}
