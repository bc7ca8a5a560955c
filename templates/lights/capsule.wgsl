// A capsule light: a line segment from `start` to `end` that emits light.
// Two evaluations: the representative point (the point of the segment
// closest to the shaded point, treated as a point light) and an
// integration along the segment with a fixed number of samples.
struct CapsuleLight {
    start: vec3<f32>,
    r0: f32,
    end: vec3<f32>,
    epsilon: f32,
    color: vec3<f32>,
    r_min: f32,
    r_max: f32,
}

// The point of the segment closest to p; `start` for a zero-length
// segment, which then is a point light.
fn capsule_closest(light: CapsuleLight, p: vec3<f32>) -> vec3<f32> {
    let d = light.end - light.start;
    let len2 = dot(d, d);
    let t = select(0.0, clamp(dot(p - light.start, d) / len2, 0.0, 1.0), len2 > 1e-30);
    return light.start + t * d;
}

// Unit vector towards the representative point; zero on the segment.
fn capsule_l(light: CapsuleLight, p: vec3<f32>) -> vec3<f32> {
    let d = capsule_closest(light, p) - p;
    let r2 = dot(d, d);
    return select(vec3<f32>(0.0), d * inverseSqrt(r2), r2 > 1e-30);
}

fn capsule_distance(light: CapsuleLight, p: vec3<f32>) -> f32 {
    return length(capsule_closest(light, p) - p);
}

// Sample j of `count` for the integration: segment midpoints, each
// carrying 1/count of the light.
fn capsule_sample(light: CapsuleLight, j: u32, count: u32) -> vec3<f32> {
    let t = (f32(j) + 0.5) / f32(count);
    return mix(light.start, light.end, t);
}

// Closed form (Karis 2013, "Real Shading in Unreal Engine 4", eq. for
// tube lights): the integrated evaluation's limit of infinitely many
// samples under the inverse-square law, r0² ∫₀¹ L(t) / |L(t)|³ dt with
// L(t) = start + t (end − start) − p, is
// r0² (L0/|L0| + L1/|L1|) / (|L0| |L1| + L0·L1): energy-conserving where
// the representative point is up to ~5× too bright near the segment.
// The denominator vanishes on the segment; it is floored like R_FLOOR².
fn capsule_segment(light: CapsuleLight, p: vec3<f32>) -> vec3<f32> {
    let l0 = light.start - p;
    let l1 = light.end - p;
    let d0 = length(l0);
    let d1 = length(l1);
    let u0 = select(vec3<f32>(0.0), l0 / d0, d0 > 1e-30);
    let u1 = select(vec3<f32>(0.0), l1 / d1, d1 > 1e-30);
    let den = max(d0 * d1 + dot(l0, l1), 1e-8);
    return light.r0 * light.r0 * (u0 + u1) / den;
}
