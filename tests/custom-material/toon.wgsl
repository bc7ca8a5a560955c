// The toon ramp: dark below the terminator, lit above, blended over
// `softness` in n·l; light_term multiplies it by (n·l)⁺ and c_light.
fn toon_lit(l: vec3<f32>, n: vec3<f32>, v: vec3<f32>, surface: vec3<f32>, softness: f32) -> vec3<f32> {
    let t = smoothstep(0.05, 0.05 + softness, dot(l, n));
    return surface * (0.3 + 0.7 * t);
}

// Schlick-like rim weight (1 − n·v)⁵.
fn toon_rim_weight(n: vec3<f32>, v: vec3<f32>) -> f32 {
    let k = 1.0 - clamp(dot(n, v), 0.0, 1.0);
    let k2 = k * k;
    return k2 * k2 * k;
}

// A little ambient and the rim, unlit.
fn toon_unlit(n: vec3<f32>, v: vec3<f32>, surface: vec3<f32>, rim_color: vec3<f32>) -> vec3<f32> {
    return 0.05 * surface + rim_color * toon_rim_weight(n, v);
}
