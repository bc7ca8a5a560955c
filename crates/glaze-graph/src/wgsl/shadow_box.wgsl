fn glaze_shadow_box(i: u32, p: vec3<f32>) -> f32 {
    let s = glaze_shadows[i];
    let a = glaze_shadow_at(s, p);
    if (a.w == 0.0) {
        return 1.0;
    }
    return glaze_shadow_box_at(s, vec2<i32>(a.xy), a.z, i32(s.params.y));
}
