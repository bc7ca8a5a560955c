const R_FLOOR: f32 = 1e-4;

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

fn spot_distance(light: SpotLight, p: vec3<f32>) -> f32 {
    return length(light.position - p);
}

fn spot_l(light: SpotLight, p: vec3<f32>) -> vec3<f32> {
    let d = light.position - p;
    let r2 = dot(d, d);
    return select(vec3<f32>(0.0), d * inverseSqrt(r2), r2 > 1e-30);
}

fn spot_smoothstep(light: SpotLight, p: vec3<f32>) -> f32 {
    let t = spot_t(light, p);
    return t * t * (3.0 - 2.0 * t);
}

fn spot_t(light: SpotLight, p: vec3<f32>) -> f32 {
    let s = normalize(light.direction);
    let cos_s = dot(s, -spot_l(light, p));
    let band = light.cos_penumbra - light.cos_umbra;
    let hard = select(0.0, 1.0, cos_s >= light.cos_umbra);
    let soft = clamp((cos_s - light.cos_umbra) / max(band, 1e-30), 0.0, 1.0);
    return select(hard, soft, band > 0.0);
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

// Lights of kind `spot` at run time: one count per configuration, then the lights.
struct glaze_lights_spot {
    counts: array<u32, 1>,
    lights: array<SpotLight>,
}

@group(0) @binding(0) var<uniform> frame: Frame;
@group(0) @binding(3) var<storage, read> lights_spot: glaze_lights_spot;
@group(1) @binding(0) var<uniform> material: MaterialParams;
@group(2) @binding(0) var<uniform> object: Object;


// One shadowed light: its view and projection, and
// params = (bias in world units, kernel k, light size, map size),
// extra = (layer, far, lateral extent per unit depth (perspective) or 0,
//          the orthographic extent or 0),
// texels = (first texel of its map in glaze_shadow_map, row pitch, map
//           size, 0).
struct GlazeShadow {
    view: mat4x4<f32>,
    proj: mat4x4<f32>,
    params: vec4<f32>,
    extra: vec4<f32>,
    texels: vec4<u32>,
}

// Where p falls in the map: its texel (x, y), its depth along the light's
// axis in world units, and w = 1 inside the map (0 outside: lit).
fn glaze_shadow_at(s: GlazeShadow, p: vec3<f32>) -> vec4<f32> {
    let v = s.view * vec4<f32>(p, 1.0);
    let c = s.proj * v;
    let w = select(1e-30, c.w, abs(c.w) > 1e-30);
    let uv = vec2<f32>(c.x / w * 0.5 + 0.5, 0.5 - c.y / w * 0.5);
    let inside = c.w > 0.0 && -v.z > 0.0 && all(uv >= vec2<f32>(0.0)) && all(uv < vec2<f32>(1.0));
    return vec4<f32>(floor(uv * s.params.w), -v.z, select(0.0, 1.0, inside));
}

// The face of a cube of maps a direction from its centre falls in (+x,
// -x, +y, -y, +z, -z): the largest component's axis, x before y before z
// on a tie, and its sign (glaze_scene::cube_face, in f64, for the
// reference).
fn glaze_cube_face(d: vec3<f32>) -> u32 {
    let a = abs(d);
    if (a.x >= a.y && a.x >= a.z) {
        return select(0u, 1u, d.x < 0.0);
    }
    if (a.y >= a.z) {
        return select(2u, 3u, d.y < 0.0);
    }
    return select(4u, 5u, d.z < 0.0);
}

// The map's depth at texel t (clamped to the map), in world units.
// The texel is clamped into the map and the index into the buffer,
// whatever the data says.
fn glaze_shadow_depth(s: GlazeShadow, t: vec2<i32>) -> f32 {
    let last = i32(max(s.texels.z, 1u)) - 1;
    let c = vec2<u32>(clamp(t, vec2<i32>(0), vec2<i32>(last)));
    let k = min(s.texels.x + c.y * s.texels.y + c.x, arrayLength(&glaze_shadow_map) - 1u);
    return bitcast<f32>(glaze_shadow_map[k]) * s.extra.y;
}

// One texel's test: 1 where the receiver at depth d is not behind the
// map's surface by more than the bias.
fn glaze_shadow_test(s: GlazeShadow, t: vec2<i32>, d: f32) -> f32 {
    return select(0.0, 1.0, d - s.params.x <= glaze_shadow_depth(s, t));
}

// The mean test over the (2k + 1)² texels around t.
fn glaze_shadow_box_at(s: GlazeShadow, t: vec2<i32>, d: f32, k: i32) -> f32 {
    var sum = 0.0;
    for (var y = -k; y <= k; y += 1) {
        for (var x = -k; x <= k; x += 1) {
            sum += glaze_shadow_test(s, t + vec2<i32>(x, y), d);
        }
    }
    let n = f32(2 * k + 1);
    return sum / (n * n);
}

@group(0) @binding(14) var<storage, read> glaze_shadows: array<GlazeShadow, 48>;
@group(0) @binding(15) var<storage, read> glaze_shadow_map: array<u32>;

fn glaze_shadow_box(i: u32, p: vec3<f32>) -> f32 {
    let s = glaze_shadows[i];
    let a = glaze_shadow_at(s, p);
    if (a.w == 0.0) {
        return 1.0;
    }
    return glaze_shadow_box_at(s, vec2<i32>(a.xy), a.z, i32(s.params.y));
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
fn fs_main(in: VertexOutput) -> @location(0) vec4<f32> {
    let n = glaze_unit(in.normal);
    let p = in.world_pos;
    let v = normalize(frame.eye - p);
    var node_lights = vec3<f32>(0.0);
    {
        let glaze_end = lights_spot.counts[0];
        for (var glaze_i = 0u; glaze_i < glaze_end; glaze_i += 4u) {
            if (glaze_i + 0u < glaze_end) {
                let i = glaze_i + 0u;
                let light = lights_spot.lights[i];
                let l = spot_l(light, p);
                let c_light = light.color * falloff_inverse_square(spot_distance(light, p), light.r0) * spot_smoothstep(light, p) * glaze_shadow_box(0u + 1u * (i - (0u)), p);
                let node_lit = lambert_lit(l, n, v, material.surface);
                let node_term = light_term(l, n, c_light, node_lit);
                node_lights += node_term;
            }
            if (glaze_i + 1u < glaze_end) {
                let i = glaze_i + 1u;
                let light = lights_spot.lights[i];
                let l = spot_l(light, p);
                let c_light = light.color * falloff_inverse_square(spot_distance(light, p), light.r0) * spot_smoothstep(light, p) * glaze_shadow_box(0u + 1u * (i - (0u)), p);
                let node_lit = lambert_lit(l, n, v, material.surface);
                let node_term = light_term(l, n, c_light, node_lit);
                node_lights += node_term;
            }
            if (glaze_i + 2u < glaze_end) {
                let i = glaze_i + 2u;
                let light = lights_spot.lights[i];
                let l = spot_l(light, p);
                let c_light = light.color * falloff_inverse_square(spot_distance(light, p), light.r0) * spot_smoothstep(light, p) * glaze_shadow_box(0u + 1u * (i - (0u)), p);
                let node_lit = lambert_lit(l, n, v, material.surface);
                let node_term = light_term(l, n, c_light, node_lit);
                node_lights += node_term;
            }
            if (glaze_i + 3u < glaze_end) {
                let i = glaze_i + 3u;
                let light = lights_spot.lights[i];
                let l = spot_l(light, p);
                let c_light = light.color * falloff_inverse_square(spot_distance(light, p), light.r0) * spot_smoothstep(light, p) * glaze_shadow_box(0u + 1u * (i - (0u)), p);
                let node_lit = lambert_lit(l, n, v, material.surface);
                let node_term = light_term(l, n, c_light, node_lit);
                node_lights += node_term;
            }
        }
    }
    return vec4<f32>(node_lights, 1.0);
}
