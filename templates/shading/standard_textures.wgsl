// glTF's material textures, as its specification combines them with the
// factors (glTF 2.0, §3.9.2 and §3.9.3): every texture multiplies its
// factor; metallic is the B channel and roughness the G channel of
// metallicRoughnessTexture; the base colour's alpha multiplies the
// coverage. Sampled textures are read with `sample_rgb`/`sample_rgba`
// (texture.wgsl).

// factor × texel.rgb: baseColorFactor × baseColorTexture, emissive × its texture.
fn factor_rgb(factor: vec3<f32>, texel: vec4<f32>) -> vec3<f32> {
    return factor * texel.rgb;
}

// factor × texel.a: the coverage of baseColorFactor.a × baseColorTexture.a.
fn factor_alpha(factor: f32, texel: vec4<f32>) -> f32 {
    return factor * texel.a;
}

// metallicFactor × the texture's B channel.
fn mr_metallic(factor: f32, texel: vec3<f32>) -> f32 {
    return factor * texel.b;
}

// roughnessFactor × the texture's G channel.
fn mr_roughness(factor: f32, texel: vec3<f32>) -> f32 {
    return factor * texel.g;
}
