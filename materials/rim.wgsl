// A rim term for gooch-rim: brightens silhouettes, where n is nearly
// perpendicular to v. Material-local template: valid WGSL on its own.
fn rim_light(n: vec3<f32>, v: vec3<f32>, rim_color: vec3<f32>, rim_power: f32) -> vec3<f32> {
    let k = 1.0 - max(dot(n, v), 0.0);
    return rim_color * pow(k, rim_power);
}
