// x / |x|, or zero for a zero x. Scaled by its largest component first, so
// huge, tiny and denormal vectors (a normal from a scale of 1e10 or
// 1e-30) keep their direction instead of overflowing or flushing to zero
// (docs/numerics.md).
fn glaze_unit(x: vec3<f32>) -> vec3<f32> {
    let a = abs(x);
    let m = max(a.x, max(a.y, a.z));
    let y = x / select(1.0, m, m > 0.0);
    let d = dot(y, y);
    return select(vec3<f32>(0.0), y * inverseSqrt(d), d > 0.0);
}
