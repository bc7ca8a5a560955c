// A spot light: a point light whose light is confined to a cone around
// the axis `direction`. Cone angles are stored as cosines: umbra (outer,
// no light beyond) and penumbra (inner, full light within).
struct SpotLight {
    position: vec3<f32>,
    r0: f32,
    color: vec3<f32>,
    epsilon: f32,
    direction: vec3<f32>,
    r_min: f32,
    r_max: f32,
    cos_umbra: f32,
    cos_penumbra: f32,
}

// Unit vector towards the light; zero when p is on the light (see
// point.wgsl: each template file stands alone, so the helper is repeated).
fn spot_l(light: SpotLight, p: vec3<f32>) -> vec3<f32> {
    let d = light.position - p;
    let r2 = dot(d, d);
    return select(vec3<f32>(0.0), d * inverseSqrt(r2), r2 > 1e-30);
}

fn spot_distance(light: SpotLight, p: vec3<f32>) -> f32 {
    return length(light.position - p);
}

// t = clamp((cos θs − cos θu) / (cos θp − cos θu), 0, 1) with
// cos θs = s · (−l). When the band is empty (θp = θu, or too thin for
// f32) the cone has a hard edge: t = 1 inside, 0 outside.
fn spot_t(light: SpotLight, p: vec3<f32>) -> f32 {
    let s = normalize(light.direction);
    let cos_s = dot(s, -spot_l(light, p));
    let band = light.cos_penumbra - light.cos_umbra;
    let hard = select(0.0, 1.0, cos_s >= light.cos_umbra);
    let soft = clamp((cos_s - light.cos_umbra) / max(band, 1e-30), 0.0, 1.0);
    return select(hard, soft, band > 0.0);
}

// f_dir = t^2 (Frostbite)
fn spot_frostbite(light: SpotLight, p: vec3<f32>) -> f32 {
    let t = spot_t(light, p);
    return t * t;
}

// f_dir = smoothstep(t) = t^2 (3 - 2t)
fn spot_smoothstep(light: SpotLight, p: vec3<f32>) -> f32 {
    let t = spot_t(light, p);
    return t * t * (3.0 - 2.0 * t);
}
