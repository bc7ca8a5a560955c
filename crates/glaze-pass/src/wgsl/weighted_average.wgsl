// The weighted average: accum / max(accum.a, 1e-5) (1 - T) + opaque T,
// T = (1 - accum.a / n)^n over the n fragments counted.
@group(0) @binding(2) var glaze_second: texture_2d<f32>;

@fragment
fn fs_main(@builtin(position) pos: vec4<f32>) -> @location(0) vec4<GlazeTexel> {
    let at = vec2<i32>(pos.xy);
    let o = glaze_opaque_at(at);
    let acc = glaze_accum_at(at);
    let n = textureLoad(glaze_second, at, 0).r;
    if (n < 0.5) {
        return glaze_texel_out(vec4<f32>(o, 1.0));
    }
    let t = pow(max(1.0 - acc.a / n, 0.0), n);
    return glaze_texel_out(vec4<f32>(acc.rgb / max(acc.a, 1e-5) * (1.0 - t) + o * t, 1.0));
}
