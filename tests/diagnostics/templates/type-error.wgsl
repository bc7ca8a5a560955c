fn half(c: vec3<f32>) -> f32 {
    return c * 0.5;
}
