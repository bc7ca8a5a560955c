const LIGHT_COUNT_POINT: u32 = 1u;
const LIGHT_COUNT_SPOT: u32 = 1u;

struct PointLight {
    position: vec3<f32>,
    // Reference distance: c_light = c_light0 at r = r0.
    r0: f32,
    color: vec3<f32>,
    epsilon: f32,
    r_min: f32,
    r_max: f32,
}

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

fn falloff_smooth(r: f32, r_max: f32) -> f32 {
    let x = r / r_max;
    let f = max(1.0 - x * x, 0.0);
    return f * f;
}

fn falloff_windowed(r: f32, r0: f32, epsilon: f32, r_max: f32) -> f32 {
    return r0 * r0 / (r * r + epsilon) * window_quartic(r, r_max);
}

fn lambert_lit(l: vec3<f32>, n: vec3<f32>, v: vec3<f32>, surface: vec3<f32>) -> vec3<f32> {
    return surface;
}

fn light_term(l: vec3<f32>, n: vec3<f32>, c_light: vec3<f32>, f: vec3<f32>) -> vec3<f32> {
    return max(dot(l, n), 0.0) * c_light * f;
}

fn point_distance(light: PointLight, p: vec3<f32>) -> f32 {
    return length(light.position - p);
}

fn point_l(light: PointLight, p: vec3<f32>) -> vec3<f32> {
    return towards(light.position, p);
}

fn spot_distance(light: SpotLight, p: vec3<f32>) -> f32 {
    return length(light.position - p);
}

fn spot_frostbite(light: SpotLight, p: vec3<f32>) -> f32 {
    let t = spot_t(light, p);
    return t * t;
}

fn spot_l(light: SpotLight, p: vec3<f32>) -> vec3<f32> {
    let d = light.position - p;
    let r2 = dot(d, d);
    return select(vec3<f32>(0.0), d * inverseSqrt(r2), r2 > 1e-30);
}

fn spot_t(light: SpotLight, p: vec3<f32>) -> f32 {
    let s = normalize(light.direction);
    let cos_s = dot(s, -spot_l(light, p));
    let band = light.cos_penumbra - light.cos_umbra;
    let hard = select(0.0, 1.0, cos_s >= light.cos_umbra);
    let soft = clamp((cos_s - light.cos_umbra) / max(band, 1e-30), 0.0, 1.0);
    return select(hard, soft, band > 0.0);
}

fn towards(q: vec3<f32>, p: vec3<f32>) -> vec3<f32> {
    let d = q - p;
    let r2 = dot(d, d);
    return select(vec3<f32>(0.0), d * inverseSqrt(r2), r2 > 1e-30);
}

fn window_quartic(r: f32, r_max: f32) -> f32 {
    let x = r / r_max;
    let x2 = x * x;
    let w = max(1.0 - x2 * x2, 0.0);
    return w * w;
}

struct Frame {
    view_proj: mat4x4<f32>,
    eye: vec3<f32>,
}

struct Object {
    model: mat4x4<f32>,
    // Inverse transpose of `model`: normals transform by it.
    normal_matrix: mat4x4<f32>,
}

struct VertexInput {
    @location(0) position: vec3<f32>,
    @location(1) normal: vec3<f32>,
}

// One instance's transform and normal matrix, column by column (vertex
// buffer slot 1, stepped per instance).
struct Instance {
    @location(2) model_0: vec4<f32>,
    @location(3) model_1: vec4<f32>,
    @location(4) model_2: vec4<f32>,
    @location(5) model_3: vec4<f32>,
    @location(6) normal_0: vec4<f32>,
    @location(7) normal_1: vec4<f32>,
    @location(8) normal_2: vec4<f32>,
    @location(9) normal_3: vec4<f32>,
}

struct VertexOutput {
    @builtin(position) clip: vec4<f32>,
    @location(0) world_pos: vec3<f32>,
    @location(1) normal: vec3<f32>,
}

// x / |x|, or zero for a zero x. Scaled by its largest component first, so
// huge, tiny and denormal vectors (a normal from a scale of 1e10 or
// 1e-30) keep their direction instead of overflowing or flushing to zero
// (docs/numerics.md).
fn glaze_unit(x: vec3<f32>) -> vec3<f32> {
    let a = abs(x);
    let m = max(a.x, max(a.y, a.z));
    let y = x / select(1.0, m, m > 0.0);
    let d = dot(y, y);
    return select(vec3<f32>(0.0), y * inverseSqrt(d), d > 0.0);
}

struct MaterialParams {
    surface: vec3<f32>,
}

@group(0) @binding(0) var<uniform> frame: Frame;
@group(0) @binding(2) var<uniform> lights_point: array<PointLight, LIGHT_COUNT_POINT>;
@group(0) @binding(3) var<uniform> lights_spot: array<SpotLight, LIGHT_COUNT_SPOT>;
@group(1) @binding(0) var<uniform> material: MaterialParams;
@group(2) @binding(0) var<uniform> object: Object;

@vertex
fn vs_main(in: VertexInput, instance: Instance) -> VertexOutput {
    let model = mat4x4<f32>(instance.model_0, instance.model_1, instance.model_2, instance.model_3);
    let normal_matrix = mat4x4<f32>(instance.normal_0, instance.normal_1, instance.normal_2, instance.normal_3);
    let world = model * vec4<f32>(in.position, 1.0);
    var out: VertexOutput;
    out.clip = frame.view_proj * world;
    out.world_pos = world.xyz;
    out.normal = glaze_unit((normal_matrix * vec4<f32>(in.normal, 0.0)).xyz);
    return out;
}

@fragment
fn fs_main(in: VertexOutput) -> @location(0) vec4<f32> {
    let n = glaze_unit(in.normal);
    let p = in.world_pos;
    let v = normalize(frame.eye - p);
    var node_lights = vec3<f32>(0.0);
    for (var i = 0u; i < LIGHT_COUNT_POINT; i += 1u) {
        let light = lights_point[i];
        let l = point_l(light, p);
        let c_light = light.color * falloff_windowed(point_distance(light, p), light.r0, light.epsilon, light.r_max);
        let node_lit = lambert_lit(l, n, v, material.surface);
        let node_term = light_term(l, n, c_light, node_lit);
        node_lights += node_term;
    }
    for (var i = 0u; i < LIGHT_COUNT_SPOT; i += 1u) {
        let light = lights_spot[i];
        let l = spot_l(light, p);
        let c_light = light.color * falloff_smooth(spot_distance(light, p), light.r_max) * spot_frostbite(light, p);
        let node_lit = lambert_lit(l, n, v, material.surface);
        let node_term = light_term(l, n, c_light, node_lit);
        node_lights += node_term;
    }
    return vec4<f32>(node_lights, 1.0);
}
