// The same template functions glaze uses, as one naga_oil composable
// module, for the comparison in compile.rs. (`r0` is `ref_dist` here:
// naga_oil rejects identifiers that end in a digit.)
#define_import_path glaze::lib

struct DirectionalLight {
    direction: vec3<f32>,
    color: vec3<f32>,
}

struct PointLight {
    position: vec3<f32>,
    ref_dist: f32,
    color: vec3<f32>,
}

fn directional_l(light: DirectionalLight, p: vec3<f32>) -> vec3<f32> {
    return -normalize(light.direction);
}

fn point_l(light: PointLight, p: vec3<f32>) -> vec3<f32> {
    return normalize(light.position - p);
}

fn point_distance(light: PointLight, p: vec3<f32>) -> f32 {
    return length(light.position - p);
}

fn falloff_inverse_square(r: f32, ref_dist: f32) -> f32 {
    let q = ref_dist / r;
    return q * q;
}

fn gooch_cool(surface: vec3<f32>) -> vec3<f32> {
    return vec3<f32>(0.0, 0.0, 0.55) + 0.25 * surface;
}

fn gooch_warm(surface: vec3<f32>) -> vec3<f32> {
    return vec3<f32>(0.3, 0.3, 0.0) + 0.25 * surface;
}

fn gooch_highlight(l: vec3<f32>, n: vec3<f32>, v: vec3<f32>) -> f32 {
    let r = 2.0 * dot(n, l) * n - l;
    return clamp(100.0 * dot(r, v) - 97.0, 0.0, 1.0);
}

fn gooch_unlit(n: vec3<f32>, v: vec3<f32>, cool: vec3<f32>) -> vec3<f32> {
    return 0.5 * cool;
}

fn gooch_lit(l: vec3<f32>, n: vec3<f32>, v: vec3<f32>, warm: vec3<f32>) -> vec3<f32> {
    let s = gooch_highlight(l, n, v);
    return s * vec3<f32>(2.0) + (1.0 - s) * warm;
}

fn light_term(l: vec3<f32>, n: vec3<f32>, c_light: vec3<f32>, f: vec3<f32>) -> vec3<f32> {
    return max(dot(l, n), 0.0) * c_light * f;
}

fn add_vec3(a: vec3<f32>, b: vec3<f32>) -> vec3<f32> {
    return a + b;
}

fn lambert_lit(l: vec3<f32>, n: vec3<f32>, v: vec3<f32>, surface: vec3<f32>) -> vec3<f32> {
    return surface;
}

fn gooch_classic(l: vec3<f32>, n: vec3<f32>, v: vec3<f32>, cool: vec3<f32>, warm: vec3<f32>) -> vec3<f32> {
    let t = (dot(n, l) + 1.0) * 0.5;
    let s = gooch_highlight(l, n, v);
    return s * vec3<f32>(1.0) + (1.0 - s) * (t * warm + (1.0 - t) * cool);
}
