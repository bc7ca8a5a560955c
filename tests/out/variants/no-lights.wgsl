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
    let node_lights = vec3<f32>(0.0);
    return vec4<f32>(node_lights, 1.0);
}
