// What every weighted blended composite reads: the accumulation, clamped
// to its format's largest finite value.
@group(0) @binding(1) var glaze_accum: texture_2d<f32>;

struct GlazeLimit {
    max: f32,
}
@group(0) @binding(3) var<uniform> glaze_limit: GlazeLimit;

// An accumulation past the format's range saturates (half floats
// overflow to infinity): clamped, the composite stays finite.
fn glaze_accum_at(at: vec2<i32>) -> vec4<f32> {
    return min(textureLoad(glaze_accum, at, 0), vec4<f32>(glaze_limit.max));
}
