// Generated code calls the built-in `normalize`.
fn normalize(x: vec3<f32>) -> vec3<f32> {
    return x;
}
