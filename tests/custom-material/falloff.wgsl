// A custom distance falloff, added to the library by the test:
// c_light(r) = c_light0 (r0 / sqrt(r² + ε))³ — a softened inverse cube.
fn falloff_inverse_cube_soft(r: f32, r0: f32, epsilon: f32) -> f32 {
    let q = r0 / sqrt(r * r + max(epsilon, 1e-8));
    return q * q * q;
}
