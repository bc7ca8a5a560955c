// The tangent frame at a shaded point: t (xyz of the interpolated tangent)
// made orthogonal to the unit normal n (Gram-Schmidt) and unit, the sign w
// kept as ±1. Where t is zero or parallel to n — a degenerate UV triangle,
// a mesh without tangents — the tangent is undefined; the fallback is the
// branch-free orthonormal basis of Duff et al. (2017) around n, so the
// result is a unit vector orthogonal to n for every input, never NaN.
fn glaze_tangent(n: vec3<f32>, t: vec4<f32>) -> vec4<f32> {
    let o = t.xyz - n * dot(n, t.xyz);
    let sign = select(1.0, -1.0, t.w < 0.0);
    let s = select(-1.0, 1.0, n.z >= 0.0);
    let a = -1.0 / (s + n.z);
    let fallback = vec3<f32>(1.0 + s * n.x * n.x * a, s * n.x * n.y * a, -s * n.x);
    let d = dot(o, o);
    let unit = select(fallback, o * inverseSqrt(d), d > 1e-12);
    return vec4<f32>(unit, sign);
}
