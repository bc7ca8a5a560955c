fn glaze_shadow_pcss(i: u32, p: vec3<f32>) -> f32 {
    let s = glaze_shadows[i];
    let a = glaze_shadow_at(s, p);
    if (a.w == 0.0) {
        return 1.0;
    }
    let k = i32(s.params.y);
    let t = vec2<i32>(a.xy);
    let d = a.z;
    var blockers = 0.0;
    var depth = 0.0;
    for (var y = -k; y <= k; y += 1) {
        for (var x = -k; x <= k; x += 1) {
            let m = glaze_shadow_depth(s, t + vec2<i32>(x, y));
            if (d - s.params.x > m) {
                blockers += 1.0;
                depth += m;
            }
        }
    }
    if (blockers == 0.0) {
        return 1.0;
    }
    let zb = depth / blockers;
    let perspective = s.extra.z > 0.0;
    let width = s.params.z * (d - zb) / select(1.0, max(zb, 1e-6), perspective);
    let texel = (s.extra.z * d + s.extra.w) / s.params.w;
    let r = clamp(round(0.5 * width / max(texel, 1e-30)), 0.0, f32(k));
    return glaze_shadow_box_at(s, t, d, i32(r));
}
