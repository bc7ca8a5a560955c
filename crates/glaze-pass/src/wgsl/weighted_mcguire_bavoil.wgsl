// McGuire and Bavoil 2013: accum / max(accum.a, 1e-5) (1 - reveal) +
// opaque reveal.
@group(0) @binding(2) var glaze_second: texture_2d<f32>;

@fragment
fn fs_main(@builtin(position) pos: vec4<f32>) -> @location(0) vec4<GlazeTexel> {
    let at = vec2<i32>(pos.xy);
    let o = glaze_opaque_at(at);
    let acc = glaze_accum_at(at);
    let r = textureLoad(glaze_second, at, 0).r;
    return glaze_texel_out(vec4<f32>(acc.rgb / max(acc.a, 1e-5) * (1.0 - r) + o * r, 1.0));
}
