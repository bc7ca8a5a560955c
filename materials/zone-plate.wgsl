// A zone plate: rings whose frequency grows linearly with the distance
// from the centre, so every frequency up to far past any pixel's Nyquist
// limit is on the surface. It aliases in the shading itself: no edge is
// involved, so only more shading samples (supersampling) remove it.
//   c = surface (1/2 + 1/2 cos(k |p - centre|^2))
// The local frequency at radius r is k r / pi cycles per unit.
fn zone_plate(p: vec3<f32>, surface: vec3<f32>, centre: vec3<f32>, frequency: f32) -> vec3<f32> {
    let d = p - centre;
    return surface * (0.5 + 0.5 * cos(frequency * dot(d, d)));
}
