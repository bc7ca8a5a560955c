// A screen-space derivative: fragment stage only.
fn edge(p: vec3<f32>) -> vec3<f32> {
    return abs(dpdx(p)) + abs(dpdy(p));
}
