// A Phong-like highlight divided by n·l to "normalise" it: infinite where
// the light grazes the surface, and (n·l)⁺ · ∞ is NaN.
fn glint_lit(l: vec3<f32>, n: vec3<f32>, v: vec3<f32>, surface: vec3<f32>) -> vec3<f32> {
    let h = normalize(l + v);
    let spec = pow(max(dot(n, h), 0.0), 32.0) / dot(n, l);
    return surface + vec3<f32>(spec);
}

fn glint_unlit(n: vec3<f32>, v: vec3<f32>, surface: vec3<f32>) -> vec3<f32> {
    return 0.05 * surface;
}
