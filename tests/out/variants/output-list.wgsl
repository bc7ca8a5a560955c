const LIGHT_COUNT_DIRECTIONAL: u32 = 1u;

struct DirectionalLight {
    direction: vec3<f32>,
    color: vec3<f32>,
}

fn directional_l(light: DirectionalLight, p: vec3<f32>) -> vec3<f32> {
    return -normalize(light.direction);
}

fn lambert_lit(l: vec3<f32>, n: vec3<f32>, v: vec3<f32>, surface: vec3<f32>) -> vec3<f32> {
    return surface;
}

fn light_term(l: vec3<f32>, n: vec3<f32>, c_light: vec3<f32>, f: vec3<f32>) -> vec3<f32> {
    return max(dot(l, n), 0.0) * c_light * f;
}

struct Frame {
    view_proj: mat4x4<f32>,
    eye: vec3<f32>,
    // The display encoding's parameters (the encoded workflow).
    encode: vec4<f32>,
    // The pass: sample frame (x); image width (x) and list capacity (y).
    pass_params: vec4<u32>,
}

struct Object {
    model: mat4x4<f32>,
    // Inverse transpose of `model`: normals transform by it.
    normal_matrix: mat4x4<f32>,
    // The object's random seed (x) and draw index (y).
    seed: vec4<u32>,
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
    alpha: f32,
    surface: vec3<f32>,
}

@group(0) @binding(0) var<uniform> frame: Frame;
@group(0) @binding(1) var<uniform> lights_directional: array<DirectionalLight, LIGHT_COUNT_DIRECTIONAL>;
@group(1) @binding(0) var<uniform> material: MaterialParams;
@group(2) @binding(0) var<uniform> object: Object;

struct GlazeFragment {
    color: vec4<f32>,
    depth: f32,
    // The draw's index: equal depths resolve in draw order.
    order: u32,
}

@group(3) @binding(0) var<storage, read_write> glaze_counts: array<atomic<u32>>;
@group(3) @binding(1) var<storage, read_write> glaze_fragments: array<GlazeFragment>;
// The opaque surfaces' depth, read as floats (the peel form's binding).
@group(3) @binding(2) var glaze_opaque_depth: texture_2d<f32>;

fn glaze_append(p: vec2<u32>, color: vec4<f32>, depth: f32) {
    let pixel = p.y * frame.pass_params.x + p.x;
    let slot = atomicAdd(&glaze_counts[pixel], 1u);
    if (slot < frame.pass_params.y) {
        glaze_fragments[pixel * frame.pass_params.y + slot] = GlazeFragment(color, depth, object.seed.y);
    }
}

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
fn fs_main(in: VertexOutput) {
    let n = glaze_unit(in.normal);
    let p = in.world_pos;
    let v = normalize(frame.eye - p);
    var node_lights = vec3<f32>(0.0);
    for (var i = 0u; i < LIGHT_COUNT_DIRECTIONAL; i += 1u) {
        let light = lights_directional[i];
        let l = directional_l(light, p);
        let c_light = light.color;
        let node_lit = lambert_lit(l, n, v, material.surface);
        let node_term = light_term(l, n, c_light, node_lit);
        node_lights += node_term;
    }
    if (in.clip.z >= textureLoad(glaze_opaque_depth, vec2<i32>(in.clip.xy), 0).r) {
        discard;
    }
    glaze_append(vec2<u32>(in.clip.xy), vec4<f32>(node_lights * clamp(material.alpha, 0.0, 1.0), clamp(material.alpha, 0.0, 1.0)), in.clip.z);
}
