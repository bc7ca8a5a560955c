// An inverse-square falloff without the floor the shipped ones have
// (docs/numerics.md): infinite on the light, for tests/numerics_check.rs.
fn falloff_unguarded(r: f32, r0: f32) -> f32 {
    let q = r0 / r;
    return q * q;
}
