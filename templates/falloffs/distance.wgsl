// Distance falloffs: c_light(r) = c_light0 * falloff(r, ...). Arguments
// after r are read from the light struct's fields of the same name.
// Hard cases and their defined values are in docs/numerics.md.

// Below this distance r is treated as R_FLOOR, so (r0 / r)^2 stays finite
// (at most (r0 / 1e-4)^2) when the shaded point touches the light.
const R_FLOOR: f32 = 1e-4;

// c_light(r) = c_light0
fn falloff_none(r: f32) -> f32 {
    return 1.0;
}

// c_light(r) = c_light0 * (r0 / r)^2, r taken as at least R_FLOOR.
fn falloff_inverse_square(r: f32, r0: f32) -> f32 {
    let q = r0 / max(r, R_FLOOR);
    return q * q;
}

// c_light(r) = c_light0 * r0^2 / (r^2 + epsilon)
fn falloff_inverse_square_epsilon(r: f32, r0: f32, epsilon: f32) -> f32 {
    return r0 * r0 / (r * r + epsilon);
}

// c_light(r) = c_light0 * (r0 / max(r, r_min))^2
fn falloff_inverse_square_clamped(r: f32, r0: f32, r_min: f32) -> f32 {
    let q = r0 / max(r, r_min);
    return q * q;
}

// f_win(r) = ((1 - (r / r_max)^4)+)^2
fn window_quartic(r: f32, r_max: f32) -> f32 {
    let x = r / r_max;
    let x2 = x * x;
    let w = max(1.0 - x2 * x2, 0.0);
    return w * w;
}

// c_light(r) = c_light0 * r0^2 / (r^2 + epsilon) * f_win(r): the
// Unreal/Frostbite windowed inverse square.
fn falloff_windowed(r: f32, r0: f32, epsilon: f32, r_max: f32) -> f32 {
    return r0 * r0 / (r * r + epsilon) * window_quartic(r, r_max);
}

// c_light(r) = c_light0 * ((1 - (r / r_max)^2)+)^2
fn falloff_smooth(r: f32, r_max: f32) -> f32 {
    let x = r / r_max;
    let f = max(1.0 - x * x, 0.0);
    return f * f;
}
