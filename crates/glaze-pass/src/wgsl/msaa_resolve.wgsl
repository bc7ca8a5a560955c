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
