// gooch as a hand-written naga_oil shader: the light counts are shader
// defs, the way Bevy writes MAX_DIRECTIONAL_LIGHTS.
#import glaze::lib::{glaze_unit, DirectionalLight, PointLight, directional_l, point_l, point_distance, falloff_inverse_square, gooch_cool, gooch_warm, gooch_unlit, gooch_lit, light_term, add_vec3}

struct Frame {
    view_proj: mat4x4<f32>,
    eye: vec3<f32>,
}

struct Object {
    model: mat4x4<f32>,
    normal_matrix: mat4x4<f32>,
}

struct MaterialParams {
    surface: vec3<f32>,
}

struct VertexInput {
    @location(0) position: vec3<f32>,
    @location(1) normal: vec3<f32>,
}

struct VertexOutput {
    @builtin(position) clip: vec4<f32>,
    @location(0) world_pos: vec3<f32>,
    @location(1) normal: vec3<f32>,
}

@group(0) @binding(0) var<uniform> frame: Frame;
#if DIRECTIONAL_COUNT > 0
@group(0) @binding(1) var<uniform> lights_directional: array<DirectionalLight, #{DIRECTIONAL_COUNT}u>;
#endif
#if POINT_COUNT > 0
@group(0) @binding(2) var<uniform> lights_point: array<PointLight, #{POINT_COUNT}u>;
#endif
@group(1) @binding(0) var<uniform> material: MaterialParams;
@group(2) @binding(0) var<uniform> object: Object;

@vertex
fn vs_main(in: VertexInput) -> VertexOutput {
    let world = object.model * vec4<f32>(in.position, 1.0);
    var out: VertexOutput;
    out.clip = frame.view_proj * world;
    out.world_pos = world.xyz;
    out.normal = glaze_unit((object.normal_matrix * vec4<f32>(in.normal, 0.0)).xyz);
    return out;
}

@fragment
fn fs_main(in: VertexOutput) -> @location(0) vec4<f32> {
    let n = glaze_unit(in.normal);
    let p = in.world_pos;
    let v = normalize(frame.eye - p);
    let cool = gooch_cool(material.surface);
    let unlit = gooch_unlit(n, v, cool);
    let warm = gooch_warm(material.surface);
    var lights = vec3<f32>();
#if DIRECTIONAL_COUNT > 0
    for (var i = 0u; i < #{DIRECTIONAL_COUNT}u; i += 1u) {
        let light = lights_directional[i];
        let l = directional_l(light, p);
        let c_light = light.color;
        lights += light_term(l, n, c_light, gooch_lit(l, n, v, warm));
    }
#endif
#if POINT_COUNT > 0
    for (var i = 0u; i < #{POINT_COUNT}u; i += 1u) {
        let light = lights_point[i];
        let l = point_l(light, p);
        let c_light = light.color * falloff_inverse_square(point_distance(light, p), light.ref_dist);
        lights += light_term(l, n, c_light, gooch_lit(l, n, v, warm));
    }
#endif
    return vec4<f32>(add_vec3(unlit, lights), 1.0);
}
