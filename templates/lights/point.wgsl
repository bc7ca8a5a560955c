// A point light at `position`; its colour c_light0 is scaled by the
// falloff of the distance r to the shaded point.
struct PointLight {
    position: vec3<f32>,
    // Reference distance of the falloff (c_light = c_light0 at r = r0).
    r0: f32,
    color: vec3<f32>,
}

fn point_l(light: PointLight, p: vec3<f32>) -> vec3<f32> {
    return normalize(light.position - p);
}

fn point_distance(light: PointLight, p: vec3<f32>) -> f32 {
    return length(light.position - p);
}
