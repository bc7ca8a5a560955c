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
    epsilon: f32,
    r_min: f32,
    r_max: f32,
}

// Zero vector for a zero input, as glaze's templates define it.
fn towards(q: vec3<f32>, p: vec3<f32>) -> vec3<f32> {
    let d = q - p;
    let r2 = dot(d, d);
    return select(vec3<f32>(0.0), d * inverseSqrt(r2), r2 > 1e-30);
}

fn glaze_unit(x: vec3<f32>) -> vec3<f32> {
    let a = abs(x);
    let m = max(a.x, max(a.y, a.z));
    let y = x / select(1.0, m, m > 0.0);
    let d = dot(y, y);
    return select(vec3<f32>(0.0), y * inverseSqrt(d), d > 0.0);
}

fn directional_l(light: DirectionalLight, p: vec3<f32>) -> vec3<f32> {
    return -normalize(light.direction);
}

fn point_l(light: PointLight, p: vec3<f32>) -> vec3<f32> {
    return towards(light.position, p);
}

fn point_distance(light: PointLight, p: vec3<f32>) -> f32 {
    return length(light.position - p);
}

fn falloff_inverse_square(r: f32, ref_dist: f32) -> f32 {
    let q = ref_dist / max(r, 1e-4);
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
