// Small building blocks that materials wire together.

fn add_vec3(a: vec3<f32>, b: vec3<f32>) -> vec3<f32> {
    return a + b;
}

fn mul_vec3(a: vec3<f32>, b: vec3<f32>) -> vec3<f32> {
    return a * b;
}

fn scale_vec3(a: vec3<f32>, s: f32) -> vec3<f32> {
    return a * s;
}

// One term of the light sum: (l.n)+ * c_light * f, where f is the lit
// response of the shading model.
fn light_term(l: vec3<f32>, n: vec3<f32>, c_light: vec3<f32>, f: vec3<f32>) -> vec3<f32> {
    return max(dot(l, n), 0.0) * c_light * f;
}
