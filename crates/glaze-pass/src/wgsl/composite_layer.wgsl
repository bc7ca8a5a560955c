// A premultiplied layer over the opaque image: L + (1 - L.a) O.
@group(0) @binding(1) var glaze_layer: texture_2d<f32>;

@fragment
fn fs_main(@builtin(position) pos: vec4<f32>) -> @location(0) vec4<GlazeTexel> {
    let at = vec2<i32>(pos.xy);
    let l = textureLoad(glaze_layer, at, 0);
    return glaze_texel_out(vec4<f32>(l.rgb + (1.0 - l.a) * glaze_opaque_at(at), 1.0));
}
