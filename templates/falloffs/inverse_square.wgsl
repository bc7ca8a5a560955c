// c_light(r) = c_light0 * (r0 / r)^2
fn falloff_inverse_square(r: f32, r0: f32) -> f32 {
    let q = r0 / r;
    return q * q;
}
