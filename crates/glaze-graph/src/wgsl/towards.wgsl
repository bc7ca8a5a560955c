fn glaze_towards(q: vec3<f32>, p: vec3<f32>) -> vec3<f32> {
    let d = q - p;
    let r2 = dot(d, d);
    return select(vec3<f32>(0.0), d * inverseSqrt(r2), r2 > 1e-30);
}
