// A point light at `position`; its colour c_light0 is scaled by the
// distance falloff the scene chooses. The struct holds every falloff's
// parameters; a falloff reads those it names.
struct PointLight {
    position: vec3<f32>,
    // Reference distance: c_light = c_light0 at r = r0.
    r0: f32,
    color: vec3<f32>,
    epsilon: f32,
    r_min: f32,
    r_max: f32,
}

// Unit vector towards a light at `q`; zero when p is on the light, so the
// light adds nothing there instead of NaN.
fn towards(q: vec3<f32>, p: vec3<f32>) -> vec3<f32> {
    let d = q - p;
    let r2 = dot(d, d);
    return select(vec3<f32>(0.0), d * inverseSqrt(r2), r2 > 1e-30);
}

fn point_l(light: PointLight, p: vec3<f32>) -> vec3<f32> {
    return towards(light.position, p);
}

fn point_distance(light: PointLight, p: vec3<f32>) -> f32 {
    return length(light.position - p);
}
