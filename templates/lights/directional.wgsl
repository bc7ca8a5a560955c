// A directional light: `direction` is the way the light travels, so the
// unit vector towards the light is -normalize(direction). No falloff.
struct DirectionalLight {
    direction: vec3<f32>,
    color: vec3<f32>,
}

fn directional_l(light: DirectionalLight, p: vec3<f32>) -> vec3<f32> {
    return -normalize(light.direction);
}
