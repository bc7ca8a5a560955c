// Meshkin 2007: accum.rgb + opaque max(1 - accum.a, 0).
@fragment
fn fs_main(@builtin(position) pos: vec4<f32>) -> @location(0) vec4<GlazeTexel> {
    let at = vec2<i32>(pos.xy);
    let o = glaze_opaque_at(at);
    let acc = glaze_accum_at(at);
    return glaze_texel_out(vec4<f32>(acc.rgb + o * max(1.0 - acc.a, 0.0), 1.0));
}
