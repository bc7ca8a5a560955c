//! The shadow-map pass: every opaque object's triangles seen from a
//! shadowed light, each texel keeping the nearest depth along the light's
//! axis over `far` — written as the fragment's colour, its f32 bits into
//! an `R32Uint` layer (the depth buffer only orders the fragments), so
//! that the value is the exact, perspective-correct depth at the texel's
//! centre for both projections, and the variants load integers: wgpu's
//! GL renders neither float colour targets nor loads depth textures.

/// `ShadowPass { view, proj, far }` at group 0, `Object { model }` (the
/// first 64 bytes of glaze's object uniform) at group 1; vertex input
/// `@location(0) position`.
pub const SHADOW_PASS: &str = include_str!("wgsl/shadow_map.wgsl");

#[cfg(test)]
mod tests {
    #[test]
    fn the_shadow_pass_validates() {
        let m = naga::front::wgsl::parse_str(super::SHADOW_PASS).unwrap();
        naga::valid::Validator::new(
            naga::valid::ValidationFlags::all(),
            naga::valid::Capabilities::all(),
        )
        .validate(&m)
        .unwrap();
    }
}
