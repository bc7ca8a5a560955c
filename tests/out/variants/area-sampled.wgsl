const LIGHT_COUNT_SPHERE: u32 = 1u;

const AREA_PI: f32 = 3.14159265358979;

const R_FLOOR: f32 = 1e-4;

struct SphereLight {
    position: vec3<f32>,
    radius: f32,
    color: vec3<f32>,
    r0: f32,
}

fn area_bitangent(a: vec3<f32>) -> vec3<f32> {
    let s = select(-1.0, 1.0, a.z >= 0.0);
    let k = -1.0 / (s + a.z);
    return vec3<f32>(a.x * a.y * k, s + a.y * a.y * k, -a.y);
}

fn area_cell(j: u32, count: u32) -> vec2<f32> {
    let cols = max(u32(ceil(sqrt(f32(count)) - 1e-3)), 1u);
    let rows = (count + cols - 1u) / cols;
    return vec2<f32>((f32(j % cols) + 0.5) / f32(cols), (f32(j / cols) + 0.5) / f32(rows));
}

fn area_tangent(a: vec3<f32>) -> vec3<f32> {
    let s = select(-1.0, 1.0, a.z >= 0.0);
    let k = -1.0 / (s + a.z);
    return vec3<f32>(1.0 + s * a.x * a.x * k, s * a.x * a.y * k, -s * a.x);
}

fn falloff_inverse_square(r: f32, r0: f32) -> f32 {
    let q = r0 / max(r, R_FLOOR);
    return q * q;
}

fn lambert_lit(l: vec3<f32>, n: vec3<f32>, v: vec3<f32>, surface: vec3<f32>) -> vec3<f32> {
    return surface;
}

fn light_term(l: vec3<f32>, n: vec3<f32>, c_light: vec3<f32>, f: vec3<f32>) -> vec3<f32> {
    return max(dot(l, n), 0.0) * c_light * f;
}

fn sphere_sample(light: SphereLight, p: vec3<f32>, j: u32, count: u32) -> vec3<f32> {
    let cell = area_cell(j, count);
    let to_c = light.position - p;
    let d = length(to_c);
    let axis = select(vec3<f32>(0.0, 0.0, 1.0), to_c / d, d > 1e-30);
    let sc = sphere_sin_cos(light, p);
    let one_minus_cos = sc.x * sc.x / (1.0 + sc.y);
    let cos_t = 1.0 - cell.x * one_minus_cos;
    let sin_t = sqrt(max(1.0 - cos_t * cos_t, 0.0));
    let phi = 2.0 * AREA_PI * cell.y;
    let dir = cos_t * axis
        + sin_t * (cos(phi) * area_tangent(axis) + sin(phi) * area_bitangent(axis));
    // The nearer meeting with the sphere (p outside it).
    let tc = dot(to_c, dir);
    let h = light.radius * light.radius - (d * d - tc * tc);
    let t = tc - sqrt(max(h, 0.0));
    return p + max(t, 0.0) * dir;
}

fn sphere_sin_cos(light: SphereLight, p: vec3<f32>) -> vec2<f32> {
    let d = length(light.position - p);
    let sin_a = min(light.radius / max(d, 1e-30), 1.0);
    return vec2<f32>(sin_a, sqrt(max(1.0 - sin_a * sin_a, 0.0)));
}

fn sphere_weight(light: SphereLight, p: vec3<f32>, q: vec3<f32>) -> f32 {
    let d = length(light.position - p);
    let sc = sphere_sin_cos(light, p);
    let r2 = dot(q - p, q - p);
    let w = r2 * 2.0 / ((1.0 + sc.y) * max(d * d, 1e-30));
    return select(w, 0.0, d < light.radius);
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

fn glaze_towards(q: vec3<f32>, p: vec3<f32>) -> vec3<f32> {
    let d = q - p;
    let r2 = dot(d, d);
    return select(vec3<f32>(0.0), d * inverseSqrt(r2), r2 > 1e-30);
}

struct MaterialParams {
    surface: vec3<f32>,
}

@group(0) @binding(0) var<uniform> frame: Frame;
@group(0) @binding(5) var<uniform> lights_sphere: array<SphereLight, LIGHT_COUNT_SPHERE>;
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
    for (var i = 0u; i < LIGHT_COUNT_SPHERE; i += 1u) {
        let light = lights_sphere[i];
        for (var j = 0u; j < 16u; j += 1u) {
            let q = sphere_sample(light, p, j, 16u);
            let l = glaze_towards(q, p);
            let c_light = light.color * 0.0625 * sphere_weight(light, p, q) * falloff_inverse_square(length(q - p), light.r0);
            let node_lit = lambert_lit(l, n, v, material.surface);
            let node_term = light_term(l, n, c_light, node_lit);
            node_lights += node_term;
        }
    }
    return vec4<f32>(node_lights, 1.0);
}
