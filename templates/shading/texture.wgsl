// Texture reads. A texture parameter reaches a template as WGSL has it: a
// `texture_2d<f32>` port and a `sampler` port, bound by the texture's name
// and `<texture>_sampler`, or wired to the texture's name
// (`in = { tex = "albedo", tex_sampler = "albedo" }`). `textureSample`
// takes its level of detail from the pixel's derivatives, so these nodes
// run per pixel; a vertex-stage read would use `textureSampleLevel`.

// The texture's RGB at uv.
fn sample_rgb(uv: vec2<f32>, tex: texture_2d<f32>, tex_sampler: sampler) -> vec3<f32> {
    return textureSample(tex, tex_sampler, uv).rgb;
}

// The texture's RGBA at uv.
fn sample_rgba(uv: vec2<f32>, tex: texture_2d<f32>, tex_sampler: sampler) -> vec4<f32> {
    return textureSample(tex, tex_sampler, uv);
}

// Lambert with a textured albedo: f_lit = surface * albedo(uv).
fn lambert_texture_lit(l: vec3<f32>, n: vec3<f32>, v: vec3<f32>, surface: vec3<f32>, albedo_rgb: vec3<f32>) -> vec3<f32> {
    return surface * albedo_rgb;
}

// A tangent-space normal map: the texel (in [0, 1], linear) to a vector in
// [-1, 1], its xy scaled by `strength` (glTF's normalTexture.scale), then
// to world space through the tangent frame (t, b, n) and renormalised. A
// zero texel (an unwritten map) or a strength that cancels everything
// gives the unperturbed normal, never a zero vector.
fn normal_from_map(n: vec3<f32>, tangent: vec4<f32>, bitangent: vec3<f32>, texel: vec3<f32>, strength: f32) -> vec3<f32> {
    let m = texel * 2.0 - vec3<f32>(1.0);
    let s = vec3<f32>(m.xy * strength, m.z);
    let w = s.x * tangent.xyz + s.y * bitangent + s.z * n;
    let d = dot(w, w);
    return select(n, w * inverseSqrt(d), d > 1e-12);
}
