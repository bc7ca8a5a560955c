// The frame's texels as f32 bits in integers (`Rgba32Uint`): wgpu's GL
// renders no float targets, and bits keep the values exact.
alias GlazeTexel = u32;

fn glaze_texel_in(t: vec4<u32>) -> vec4<f32> {
    return bitcast<vec4<f32>>(t);
}

fn glaze_texel_out(c: vec4<f32>) -> vec4<u32> {
    return bitcast<vec4<u32>>(c);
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

// A float texture (the hardware's MSAA resolve in half floats) copied
// into the frame's texels.
@group(0) @binding(0) var glaze_resolved: texture_2d<f32>;

@fragment
fn fs_main(@builtin(position) pos: vec4<f32>) -> @location(0) vec4<GlazeTexel> {
    let c = textureLoad(glaze_resolved, vec2<i32>(pos.xy), 0).rgb;
    return glaze_texel_out(vec4<f32>(c, 1.0));
}
