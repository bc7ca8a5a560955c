// The accumulation buffer: one sample frame added to the running sum
// through that frame's taps.
@group(0) @binding(0) var glaze_frame: texture_2d<GlazeTexel>;
@group(0) @binding(1) var<storage, read> glaze_taps: array<GlazeTap>;
@group(0) @binding(2) var<uniform> glaze_ranges: GlazeRanges;
@group(0) @binding(3) var glaze_sum: texture_2d<GlazeTexel>;

// The running sum is unclamped: a lanczos lobe's negative terms must
// cancel later frames' positive ones. The runtime clamps after the last.
@fragment
fn fs_main(@builtin(position) pos: vec4<f32>) -> @location(0) vec4<GlazeTexel> {
    let at = vec2<i32>(pos.xy);
    let size = textureDimensions(glaze_frame);
    let parity = u32(at.x & 1) + 2u * u32(at.y & 1);
    let range = glaze_ranges.ranges[parity];
    var c = glaze_texel_in(textureLoad(glaze_sum, at, 0)).rgb;
    for (var i = range.x; i < range.y; i += 1u) {
        let tap = glaze_taps[i];
        let p = glaze_clamp_at(at + vec2<i32>(tap.dx, tap.dy), size);
        c += tap.weight * glaze_texel_in(textureLoad(glaze_frame, p, 0)).rgb;
    }
    // The last frame's pass clamps (ranges[0].z is 1 there).
    if (glaze_ranges.ranges[0].z == 1u) {
        c = max(c, vec3<f32>(0.0));
    }
    return glaze_texel_out(vec4<f32>(c, 1.0));
}
