// Chroma keying (the seed's compositing section): the "filmed" colour is
// a procedural pattern of the surface position — stripes of a foreground
// colour on a backdrop close to the key colour — and alpha comes from the
// colour's distance to the key, with a smooth threshold, so the backdrop
// drops out and its blend into the foreground keeps a soft edge.

// Stripes across x: the foreground where sin(k x) > 0, softened over
// `edge` of the stripe's half period.
fn chroma_film(p: vec3<f32>, foreground: vec3<f32>, backdrop: vec3<f32>, stripes: f32, edge: f32) -> vec3<f32> {
    let s = sin(stripes * p.x);
    let e = max(edge, 1e-6);
    let t = smoothstep(-e, e, s);
    return mix(backdrop, foreground, t);
}

// alpha = smoothstep(threshold, threshold + softness, |c - key|)
fn chroma_alpha(film: vec3<f32>, key: vec3<f32>, threshold: f32, softness: f32) -> f32 {
    let d = length(film - key);
    return smoothstep(threshold, threshold + max(softness, 1e-6), d);
}
