// Lambert: f_lit = c_surface, no unlit term.
fn lambert_lit(l: vec3<f32>, n: vec3<f32>, v: vec3<f32>, surface: vec3<f32>) -> vec3<f32> {
    return surface;
}
