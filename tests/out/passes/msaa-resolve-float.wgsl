// The frame's texels as floats (`Rgba32Float`).
alias GlazeTexel = f32;

fn glaze_texel_in(t: vec4<f32>) -> vec4<f32> {
    return t;
}

fn glaze_texel_out(c: vec4<f32>) -> vec4<f32> {
    return c;
}

// One triangle covering the target.
@vertex
fn vs_main(@builtin(vertex_index) i: u32) -> @builtin(position) vec4<f32> {
    let uv = vec2<f32>(f32((i << 1u) & 2u), f32(i & 2u));
    return vec4<f32>(uv * 2.0 - 1.0, 0.0, 1.0);
}

// What the antialiasing passes share, laid out as the renderer writes it.

struct GlazeTap {
    layer: u32,
    dx: i32,
    dy: i32,
    weight: f32,
}

struct GlazeRanges {
    // Per parity class (x % 2 + 2 (y % 2)): first tap (x) and one past the
    // last (y).
    ranges: array<vec4<u32>, 4>,
}

struct GlazeSamples {
    count: u32,
}

struct GlazeEdges {
    threshold: f32,
    relative: f32,
    subpixel: f32,
}

fn glaze_clamp_at(p: vec2<i32>, size: vec2<u32>) -> vec2<i32> {
    return clamp(p, vec2<i32>(0), vec2<i32>(size) - 1);
}

// MSAA: a box over the pixel's own samples.
@group(0) @binding(0) var glaze_ms: texture_multisampled_2d<GlazeTexel>;
@group(0) @binding(2) var<uniform> glaze_samples: GlazeSamples;

@fragment
fn fs_main(@builtin(position) pos: vec4<f32>) -> @location(0) vec4<GlazeTexel> {
    let at = vec2<i32>(pos.xy);
    var c = vec3<f32>(0.0);
    for (var s = 0u; s < glaze_samples.count; s += 1u) {
        c += glaze_texel_in(textureLoad(glaze_ms, at, i32(s))).rgb;
    }
    return glaze_texel_out(vec4<f32>(c / f32(glaze_samples.count), 1.0));
}
