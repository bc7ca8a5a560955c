const LIGHT_COUNT_RECT: u32 = 1u;

const AREA_POINT_RATIO: f32 = 4e-3;

const AREA_R_FLOOR: f32 = 1e-4;

struct RectLight {
    position: vec3<f32>,
    r0: f32,
    half_u: vec3<f32>,
    half_v: vec3<f32>,
    color: vec3<f32>,
}

fn area_edge(o: vec3<f32>, va: vec3<f32>, vb: vec3<f32>) -> vec3<f32> {
    let k = 1.0 / max(max(area_max_abs(o), max(area_max_abs(va), area_max_abs(vb))), 1e-30);
    let os = o * k;
    let a = va * k;
    let b = vb * k;
    let c = cross(os, b - a) + cross(a, b);
    let d = dot(os, os) + dot(os, a + b) + dot(a, b);
    let s = length(c);
    return select(vec3<f32>(0.0), 0.5 * atan2(s, d) / s * c, s > 1e-30);
}

fn area_facing(nl: vec3<f32>, q: vec3<f32>, p: vec3<f32>) -> f32 {
    return max(dot(nl, area_towards(p, q)), 0.0);
}

fn area_max_abs(a: vec3<f32>) -> f32 {
    return max(abs(a.x), max(abs(a.y), abs(a.z)));
}

fn area_point_vector(l: vec3<f32>, d: f32, r0: f32, cos_e: f32) -> vec3<f32> {
    let q = r0 / max(d, AREA_R_FLOOR);
    return l * (q * q * cos_e);
}

fn area_towards(q: vec3<f32>, p: vec3<f32>) -> vec3<f32> {
    let d = q - p;
    let r2 = dot(d, d);
    return select(vec3<f32>(0.0), d * inverseSqrt(r2), r2 > 1e-30);
}

fn area_unit(a: vec3<f32>) -> vec3<f32> {
    let r2 = dot(a, a);
    return select(vec3<f32>(0.0), a * inverseSqrt(r2), r2 > 1e-30);
}

fn lambert_lit(l: vec3<f32>, n: vec3<f32>, v: vec3<f32>, surface: vec3<f32>) -> vec3<f32> {
    return surface;
}

fn light_term(l: vec3<f32>, n: vec3<f32>, c_light: vec3<f32>, f: vec3<f32>) -> vec3<f32> {
    return max(dot(l, n), 0.0) * c_light * f;
}

fn rect_l(light: RectLight, p: vec3<f32>) -> vec3<f32> {
    return area_towards(light.position, p);
}

fn rect_normal(light: RectLight) -> vec3<f32> {
    return area_unit(cross(light.half_u, light.half_v));
}

fn rect_polygon(light: RectLight, p: vec3<f32>) -> vec3<f32> {
    let o = light.position - p;
    let dist = length(o);
    let half_diagonal = sqrt(dot(light.half_u, light.half_u) + dot(light.half_v, light.half_v));
    let c0 = -light.half_u - light.half_v;
    let c1 = light.half_u - light.half_v;
    let c2 = light.half_u + light.half_v;
    let c3 = -light.half_u + light.half_v;
    let f = area_edge(o, c0, c1) + area_edge(o, c1, c2) + area_edge(o, c2, c3) + area_edge(o, c3, c0);
    let nl = rect_normal(light);
    let area = 4.0 * length(cross(light.half_u, light.half_v));
    let front = dot(-o, nl) > 0.0;
    let polygon = select(vec3<f32>(0.0), -light.r0 * light.r0 / max(area, 1e-30) * f, front);
    return select(
        polygon,
        area_point_vector(rect_l(light, p), dist, light.r0, rect_scale(light, p)),
        half_diagonal < AREA_POINT_RATIO * dist
    );
}

fn rect_scale(light: RectLight, p: vec3<f32>) -> f32 {
    return area_facing(rect_normal(light), light.position, p);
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
@group(0) @binding(7) var<uniform> lights_rect: array<RectLight, LIGHT_COUNT_RECT>;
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
    for (var i = 0u; i < LIGHT_COUNT_RECT; i += 1u) {
        let light = lights_rect[i];
        let glaze_e = rect_polygon(light, p);
        let l = glaze_towards(glaze_e, vec3<f32>(0.0));
        let c_light = light.color * length(glaze_e);
        let node_lit = lambert_lit(l, n, v, material.surface);
        let node_term = light_term(l, n, c_light, node_lit);
        node_lights += node_term;
    }
    return vec4<f32>(node_lights, 1.0);
}
