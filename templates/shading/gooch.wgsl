// The Gooch shading model (Real-Time Rendering 4th ed., section 5.1).

// c_cool = (0, 0, 0.55) + 0.25 c_surface
fn gooch_cool(surface: vec3<f32>) -> vec3<f32> {
    return vec3<f32>(0.0, 0.0, 0.55) + 0.25 * surface;
}

// c_warm = (0.3, 0.3, 0) + 0.25 c_surface
fn gooch_warm(surface: vec3<f32>) -> vec3<f32> {
    return vec3<f32>(0.3, 0.3, 0.0) + 0.25 * surface;
}

// Highlight blend factor s = clamp(100 (r.v) - 97, 0, 1), with r the
// reflection of l about n: r = 2 (n.l) n - l.
fn gooch_highlight(l: vec3<f32>, n: vec3<f32>, v: vec3<f32>) -> f32 {
    let r = 2.0 * dot(n, l) * n - l;
    return clamp(100.0 * dot(r, v) - 97.0, 0.0, 1.0);
}

// f_unlit of the multi-light form: 1/2 c_cool.
fn gooch_unlit(n: vec3<f32>, v: vec3<f32>, cool: vec3<f32>) -> vec3<f32> {
    return 0.5 * cool;
}

// f_lit of the multi-light form: s c_highlight + (1 - s) c_warm with
// c_highlight = (2, 2, 2).
fn gooch_lit(l: vec3<f32>, n: vec3<f32>, v: vec3<f32>, warm: vec3<f32>) -> vec3<f32> {
    let s = gooch_highlight(l, n, v);
    return s * vec3<f32>(2.0) + (1.0 - s) * warm;
}

// The single-light model: c = s c_highlight + (1 - s)(t c_warm + (1 - t) c_cool),
// t = (n.l + 1) / 2, c_highlight = (1, 1, 1).
fn gooch_classic(l: vec3<f32>, n: vec3<f32>, v: vec3<f32>, cool: vec3<f32>, warm: vec3<f32>) -> vec3<f32> {
    let t = (dot(n, l) + 1.0) * 0.5;
    let s = gooch_highlight(l, n, v);
    return s * vec3<f32>(1.0) + (1.0 - s) * (t * warm + (1.0 - t) * cool);
}
