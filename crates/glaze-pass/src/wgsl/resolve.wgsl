// SSAA: every sample frame (a layer each) through the plan's taps.
@group(0) @binding(0) var glaze_frames: texture_2d_array<GlazeTexel>;
@group(0) @binding(1) var<storage, read> glaze_taps: array<GlazeTap>;
@group(0) @binding(2) var<uniform> glaze_ranges: GlazeRanges;

@fragment
fn fs_main(@builtin(position) pos: vec4<f32>) -> @location(0) vec4<GlazeTexel> {
    let at = vec2<i32>(pos.xy);
    let size = textureDimensions(glaze_frames);
    let parity = u32(at.x & 1) + 2u * u32(at.y & 1);
    let range = glaze_ranges.ranges[parity];
    var c = vec3<f32>(0.0);
    for (var i = range.x; i < range.y; i += 1u) {
        let tap = glaze_taps[i];
        let p = glaze_clamp_at(at + vec2<i32>(tap.dx, tap.dy), size);
        c += tap.weight * glaze_texel_in(textureLoad(glaze_frames, p, tap.layer, 0)).rgb;
    }
    return glaze_texel_out(vec4<f32>(max(c, vec3<f32>(0.0)), 1.0));
}
