// The shadow-map pass: every opaque object's triangles seen from a
// shadowed light, each texel keeping the nearest depth along the light's
// axis over `far`, as the f32 bits of its colour.

struct ShadowPass {
    view: mat4x4<f32>,
    proj: mat4x4<f32>,
    far: vec4<f32>,
}

struct Object {
    model: mat4x4<f32>,
}

@group(0) @binding(0) var<uniform> shadow: ShadowPass;
@group(1) @binding(0) var<uniform> object: Object;

struct Out {
    @builtin(position) clip: vec4<f32>,
    @location(0) depth: f32,
}

@vertex
fn vs_main(@location(0) position: vec3<f32>) -> Out {
    let v = shadow.view * object.model * vec4<f32>(position, 1.0);
    var o: Out;
    o.clip = shadow.proj * v;
    o.depth = -v.z;
    return o;
}

@fragment
fn fs_main(in: Out) -> @location(0) vec4<u32> {
    return vec4<u32>(bitcast<u32>(clamp(in.depth / shadow.far.x, 0.0, 1.0)), 0u, 0u, 1u);
}
