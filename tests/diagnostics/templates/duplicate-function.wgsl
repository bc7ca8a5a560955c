// add_vec3 is already in templates/math.wgsl.
fn add_vec3(a: vec3<f32>, b: vec3<f32>) -> vec3<f32> {
    return a + b;
}
