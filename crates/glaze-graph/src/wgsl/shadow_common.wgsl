// One shadowed light: its view and projection, and
// params = (bias in world units, kernel k, light size, map size),
// extra = (layer, far, lateral extent per unit depth (perspective) or 0,
//          the orthographic extent or 0),
// texels = (first texel of its map in glaze_shadow_map, row pitch, map
//           size, 0).
struct GlazeShadow {
    view: mat4x4<f32>,
    proj: mat4x4<f32>,
    params: vec4<f32>,
    extra: vec4<f32>,
    texels: vec4<u32>,
}

// Where p falls in the map: its texel (x, y), its depth along the light's
// axis in world units, and w = 1 inside the map (0 outside: lit).
fn glaze_shadow_at(s: GlazeShadow, p: vec3<f32>) -> vec4<f32> {
    let v = s.view * vec4<f32>(p, 1.0);
    let c = s.proj * v;
    let w = select(1e-30, c.w, abs(c.w) > 1e-30);
    let uv = vec2<f32>(c.x / w * 0.5 + 0.5, 0.5 - c.y / w * 0.5);
    let inside = c.w > 0.0 && -v.z > 0.0 && all(uv >= vec2<f32>(0.0)) && all(uv < vec2<f32>(1.0));
    return vec4<f32>(floor(uv * s.params.w), -v.z, select(0.0, 1.0, inside));
}

// The face of a cube of maps a direction from its centre falls in (+x,
// -x, +y, -y, +z, -z): the largest component's axis, x before y before z
// on a tie, and its sign (glaze_scene::cube_face, in f64, for the
// reference).
fn glaze_cube_face(d: vec3<f32>) -> u32 {
    let a = abs(d);
    if (a.x >= a.y && a.x >= a.z) {
        return select(0u, 1u, d.x < 0.0);
    }
    if (a.y >= a.z) {
        return select(2u, 3u, d.y < 0.0);
    }
    return select(4u, 5u, d.z < 0.0);
}

// The map's depth at texel t (clamped to the map), in world units.
// The texel is clamped into the map and the index into the buffer,
// whatever the data says.
fn glaze_shadow_depth(s: GlazeShadow, t: vec2<i32>) -> f32 {
    let last = i32(max(s.texels.z, 1u)) - 1;
    let c = vec2<u32>(clamp(t, vec2<i32>(0), vec2<i32>(last)));
    let k = min(s.texels.x + c.y * s.texels.y + c.x, arrayLength(&glaze_shadow_map) - 1u);
    return bitcast<f32>(glaze_shadow_map[k]) * s.extra.y;
}

// One texel's test: 1 where the receiver at depth d is not behind the
// map's surface by more than the bias.
fn glaze_shadow_test(s: GlazeShadow, t: vec2<i32>, d: f32) -> f32 {
    return select(0.0, 1.0, d - s.params.x <= glaze_shadow_depth(s, t));
}

// The mean test over the (2k + 1)² texels around t.
fn glaze_shadow_box_at(s: GlazeShadow, t: vec2<i32>, d: f32, k: i32) -> f32 {
    var sum = 0.0;
    for (var y = -k; y <= k; y += 1) {
        for (var x = -k; x <= k; x += 1) {
            sum += glaze_shadow_test(s, t + vec2<i32>(x, y), d);
        }
    }
    let n = f32(2 * k + 1);
    return sum / (n * n);
}
