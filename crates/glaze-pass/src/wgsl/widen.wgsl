// A float texture (the hardware's MSAA resolve in half floats) copied
// into the frame's texels.
@group(0) @binding(0) var glaze_resolved: texture_2d<f32>;

@fragment
fn fs_main(@builtin(position) pos: vec4<f32>) -> @location(0) vec4<GlazeTexel> {
    let c = textureLoad(glaze_resolved, vec2<i32>(pos.xy), 0).rgb;
    return glaze_texel_out(vec4<f32>(c, 1.0));
}
