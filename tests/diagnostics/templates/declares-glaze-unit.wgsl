// `glaze_` names are glaze's own.
fn glaze_unit(x: vec3<f32>) -> vec3<f32> {
    return normalize(x);
}
