// glTF 2.0's metallic-roughness BRDF (the specification's Appendix B,
// "BRDF Implementation"), in glaze's convention: a light adds
// (n·l)⁺ · c_light · π f(l, v), so each function here returns π times its
// part of the BRDF and the diffuse part of a white dielectric is glaze's
// Lambert. Each feature axis of materials/standard.toml picks one of the
// alternatives below; docs/pbr.md has the formulas and hard cases.

// Roughness below this is taken as it (a roughness of 0 is a delta lobe:
// no finite D). α = 0.03² = 9e-4 keeps D ≤ 1/(π α²) ≈ 3.9e5.
const STANDARD_MIN_ROUGHNESS: f32 = 0.03;

// n·v below this is taken as it: a normal bent away from the eye (a normal
// map, interpolation) shades as seen at grazing, never as 0/0.
const STANDARD_MIN_NV: f32 = 1e-4;

const STANDARD_PI: f32 = 3.14159265358979;

// The roughness evaluated: clamped into [STANDARD_MIN_ROUGHNESS, 1].
fn standard_roughness(roughness: f32) -> f32 {
    return clamp(roughness, STANDARD_MIN_ROUGHNESS, 1.0);
}

// α = roughness² (glTF, after Burley 2012's perceptual remapping).
fn standard_alpha(rough: f32) -> f32 {
    return rough * rough;
}

// The half vector of l and v; when they are opposite (no half vector),
// the normal.
fn standard_half(l: vec3<f32>, v: vec3<f32>, n: vec3<f32>) -> vec3<f32> {
    let s = l + v;
    let len2 = dot(s, s);
    return select(n, s * inverseSqrt(len2), len2 > 1e-12);
}

// (n·v), clamped to at least STANDARD_MIN_NV.
fn standard_nv(n: vec3<f32>, v: vec3<f32>) -> f32 {
    return max(dot(n, v), STANDARD_MIN_NV);
}

// Trowbridge-Reitz/GGX, D(h) = α² χ⁺(n·h) / (π ((n·h)² (α² − 1) + 1)²)
// (Walter et al. 2007; glTF's χ⁺: no microfacet faces away), written as
// Filament does so that 1 − (n·h)² does not cancel: |n × h|² + (n·h α)² is
// the same denominator. χ⁺ also defines the zero normal (a degenerate
// mesh's), whose denominator is 0: D = 0 there, not ∞ · 0 = NaN
// (`glaze check --numerics standard` found it).
fn ggx_d(n: vec3<f32>, h: vec3<f32>, a: f32) -> f32 {
    let nh = dot(n, h);
    let c = cross(n, h);
    let k = a / (dot(c, c) + nh * nh * a * a);
    return select(0.0, k * k / STANDARD_PI, nh > 0.0);
}

// Height-correlated Smith visibility V = G2 / (4 (n·l)(n·v)) (Heitz 2014;
// glTF's choice):
// V = 0.5 / (n·l √((n·v)²(1 − α²) + α²) + n·v √((n·l)²(1 − α²) + α²)).
fn vis_smith_height_correlated(l: vec3<f32>, n: vec3<f32>, v: vec3<f32>, a: f32) -> f32 {
    let nl = max(dot(n, l), 0.0);
    let nv = standard_nv(n, v);
    let a2 = a * a;
    let gv = nl * sqrt(nv * nv * (1.0 - a2) + a2);
    let gl = nv * sqrt(nl * nl * (1.0 - a2) + a2);
    return 0.5 / (gv + gl);
}

// Separable Smith: the product of the two G1 of Walter et al. 2007, over
// 4 (n·l)(n·v); with G1(x) = 2x / (x + √(α² + (1 − α²) x²)) the (n·l)(n·v)
// cancel: V = 1 / ((n·l + √(α² + (1 − α²)(n·l)²)) (n·v + √(…(n·v)²))).
fn vis_smith_separable(l: vec3<f32>, n: vec3<f32>, v: vec3<f32>, a: f32) -> f32 {
    let nl = max(dot(n, l), 0.0);
    let nv = standard_nv(n, v);
    let a2 = a * a;
    let ll = nl + sqrt(a2 + (1.0 - a2) * nl * nl);
    let vv = nv + sqrt(a2 + (1.0 - a2) * nv * nv);
    return 1.0 / (ll * vv);
}

// Hammon 2017's fit of the height-correlated form, as Filament writes it
// (V_SmithGGXCorrelated_Fast): V = 0.5 / mix(2 (n·l)(n·v), n·l + n·v, α).
fn vis_hammon(l: vec3<f32>, n: vec3<f32>, v: vec3<f32>, a: f32) -> f32 {
    let nl = max(dot(n, l), 0.0);
    let nv = standard_nv(n, v);
    return 0.5 / mix(2.0 * nl * nv, nl + nv, a);
}

// Kelemen and Szirmay-Kalos 2001: V = 1 / (4 (l·h)²), its (l·h)² kept
// from 0 where l and v are opposite.
fn vis_kelemen(l: vec3<f32>, h: vec3<f32>) -> f32 {
    let lh = dot(l, h);
    return 0.25 / max(lh * lh, 1e-8);
}

// (1 − cos)⁵ of Schlick's approximation, cos = (v·h) clamped into [0, 1].
fn schlick_weight(v: vec3<f32>, h: vec3<f32>) -> f32 {
    let m = 1.0 - clamp(dot(v, h), 0.0, 1.0);
    let m2 = m * m;
    return m2 * m2 * m;
}

// The dielectric's Fresnel by Schlick 1994, F0 = ((1 − η)/(1 + η))² = 0.04
// for η = 1.5 (glTF's fresnel_mix).
fn fresnel_dielectric_schlick(v: vec3<f32>, h: vec3<f32>) -> f32 {
    return 0.04 + 0.96 * schlick_weight(v, h);
}

// The dielectric Fresnel equations for unpolarised light, η = 1.5 (Cook
// and Torrance 1982; Walter et al. 2007 eq. 22), c = (v·h):
// F = ½ ((g − c)/(g + c))² (1 + ((c (g + c) − 1)/(c (g − c) + 1))²),
// g = √(η² − 1 + c²).
fn fresnel_dielectric_exact(v: vec3<f32>, h: vec3<f32>) -> f32 {
    let c = clamp(dot(v, h), 0.0, 1.0);
    let g = sqrt(1.25 + c * c);
    let a = (g - c) / (g + c);
    let b = (c * (g + c) - 1.0) / (c * (g - c) + 1.0);
    return 0.5 * a * a * (1.0 + b * b);
}

// π times Burley 2012's diffuse: c (1 + (F_D90 − 1)(1 − n·l)⁵)
// (1 + (F_D90 − 1)(1 − n·v)⁵), F_D90 = 0.5 + 2 roughness (l·h)².
fn diffuse_burley(l: vec3<f32>, n: vec3<f32>, v: vec3<f32>, h: vec3<f32>, base_color: vec3<f32>, rough: f32) -> vec3<f32> {
    let nl = max(dot(n, l), 0.0);
    let nv = standard_nv(n, v);
    let lh = clamp(dot(l, h), 0.0, 1.0);
    let fd90 = 0.5 + 2.0 * rough * lh * lh;
    let ml = 1.0 - nl;
    let mv = 1.0 - nv;
    let wl = 1.0 + (fd90 - 1.0) * ml * ml * ml * ml * ml;
    let wv = 1.0 + (fd90 - 1.0) * mv * mv * mv * mv * mv;
    return base_color * (wl * wv);
}

// π f of glTF's mix of the two BRDFs by `metallic`:
//   dielectric = (1 − F) · diffuse + F · V D   (fresnel_mix, F the dielectric's)
//   metal      = (c + (1 − c)(1 − v·h)⁵) · V D   (conductor_fresnel, F0 = c)
// with `diffuse` already π times the diffuse BRDF.
// `ms` scales the specular lobe: 1, or the multiscatter compensation.
fn standard_lit(v: vec3<f32>, h: vec3<f32>, base_color: vec3<f32>, metallic: f32, d: f32, vis: f32, f_dielectric: f32, diffuse: vec3<f32>, ms: vec3<f32>) -> vec3<f32> {
    let spec = STANDARD_PI * vis * d * ms;
    let f_metal = base_color + (vec3<f32>(1.0) - base_color) * schlick_weight(v, h);
    let dielectric = (1.0 - f_dielectric) * diffuse + f_dielectric * spec;
    let metal = f_metal * spec;
    return mix(dielectric, metal, vec3<f32>(metallic));
}

