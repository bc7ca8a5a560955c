// A layer copied out as it is, for the pipeline's blending (a depth peel
// added under the peels before it).
@group(0) @binding(1) var glaze_layer: texture_2d<f32>;

@fragment
fn fs_main(@builtin(position) pos: vec4<f32>) -> @location(0) vec4<f32> {
    return textureLoad(glaze_layer, vec2<i32>(pos.xy), 0);
}
