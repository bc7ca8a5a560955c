// The opaque image a composite reads, as the frame's texels.
@group(0) @binding(0) var glaze_opaque: texture_2d<GlazeTexel>;

fn glaze_opaque_at(p: vec2<i32>) -> vec3<f32> {
    return glaze_texel_in(textureLoad(glaze_opaque, p, 0)).rgb;
}
