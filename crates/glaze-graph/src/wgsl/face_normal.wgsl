fn glaze_face_normal(p: vec3<f32>, n: vec3<f32>) -> vec3<f32> {
    let f = glaze_unit(cross(dpdx(p), dpdy(p)));
    return select(f, -f, dot(f, n) < 0.0);
}
