//! Shadow lookups: what a shadowed light configuration multiplies into
//! c_light. The library's `[shadows]` names a filter per method; the
//! emitter knows the filters (`ShadowFilter`), never the method names.
//!
//! Every shadowed light of a frame has an entry of `glaze_shadows` and a
//! layer of `glaze_shadow_map`, in the order of its configuration's slot
//! and then of the scene (glaze_scene::Scene::shadowed), so a light's
//! entry is the number of shadowed lights before its configuration plus
//! its index within it.
//!
//! The map holds, per texel, the f32 bits of the depth of the nearest
//! surface along the light's axis over `far` (written by glaze-pass's
//! shadow pass and copied into a storage buffer, row by row), read by
//! index — no sampler, so the GPU and the f64 reference
//! (glaze_reference::shadow) apply the same tests to the same texels.
//! Both are storage buffers: as uniforms, lavapipe (Mesa 22.3) crashed
//! drawing some variants that read the map (its uniform inlining
//! specialises shaders on uniform contents).

use std::collections::BTreeSet;
use std::fmt::Write;

use glaze_key::Count;
use glaze_template::{Library, ShadowFilter};

use super::LightBinding;

/// `glaze_shadows`' length: the entries of the most shadowed lights a
/// frame binds, each a cube.
pub const MAX_SHADOWED: u32 = glaze_key::MAX_SHADOW_ENTRIES as u32;

/// Group 0 bindings of the shadow data and map, after the light kinds'.
pub const SHADOW_DATA_BINDING: u32 = 14;
pub const SHADOW_MAP_BINDING: u32 = 15;

/// The struct, the bindings and the helpers every filter uses.
const COMMON: &str = "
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
";

const NEAREST: &str = "
fn glaze_shadow_nearest(i: u32, p: vec3<f32>) -> f32 {
    let s = glaze_shadows[i];
    let a = glaze_shadow_at(s, p);
    if (a.w == 0.0) {
        return 1.0;
    }
    return glaze_shadow_test(s, vec2<i32>(a.xy), a.z);
}
";

const BOX: &str = "
fn glaze_shadow_box(i: u32, p: vec3<f32>) -> f32 {
    let s = glaze_shadows[i];
    let a = glaze_shadow_at(s, p);
    if (a.w == 0.0) {
        return 1.0;
    }
    return glaze_shadow_box_at(s, vec2<i32>(a.xy), a.z, i32(s.params.y));
}
";

/// Fernando 2005: the blockers' mean depth z_b over the (2k + 1)² texels
/// around p, the penumbra's width at the receiver w = size · (d − z_b) /
/// z_b (a spot light of diameter `size`; a directional light's size is
/// 2 tan(θ/2) and w = size · (d − z_b)), then the box of that radius in
/// texels (at most k).
const PCSS: &str = "
fn glaze_shadow_pcss(i: u32, p: vec3<f32>) -> f32 {
    let s = glaze_shadows[i];
    let a = glaze_shadow_at(s, p);
    if (a.w == 0.0) {
        return 1.0;
    }
    let k = i32(s.params.y);
    let t = vec2<i32>(a.xy);
    let d = a.z;
    var blockers = 0.0;
    var depth = 0.0;
    for (var y = -k; y <= k; y += 1) {
        for (var x = -k; x <= k; x += 1) {
            let m = glaze_shadow_depth(s, t + vec2<i32>(x, y));
            if (d - s.params.x > m) {
                blockers += 1.0;
                depth += m;
            }
        }
    }
    if (blockers == 0.0) {
        return 1.0;
    }
    let zb = depth / blockers;
    let perspective = s.extra.z > 0.0;
    let width = s.params.z * (d - zb) / select(1.0, max(zb, 1e-6), perspective);
    let texel = (s.extra.z * d + s.extra.w) / s.params.w;
    let r = clamp(round(0.5 * width / max(texel, 1e-30)), 0.0, f32(k));
    return glaze_shadow_box_at(s, t, d, i32(r));
}
";

/// The WGSL a variant needs for these filters: the common part once,
/// then each filter's function.
pub(crate) fn declarations(filters: &BTreeSet<ShadowFilter>) -> String {
    let mut s = String::from(COMMON);
    let _ = write!(
        s,
        "\n@group(0) @binding({SHADOW_DATA_BINDING}) var<storage, read> glaze_shadows: array<GlazeShadow, {MAX_SHADOWED}>;\n\
         @group(0) @binding({SHADOW_MAP_BINDING}) var<storage, read> glaze_shadow_map: array<u32>;\n"
    );
    for f in filters {
        s.push_str(match f {
            ShadowFilter::Nearest => NEAREST,
            ShadowFilter::Box => BOX,
            ShadowFilter::Pcss => PCSS,
        });
    }
    s
}

/// The function a filter's lookup calls.
pub(crate) fn function(f: ShadowFilter) -> &'static str {
    match f {
        ShadowFilter::Nearest => "glaze_shadow_nearest",
        ShadowFilter::Box => "glaze_shadow_box",
        ShadowFilter::Pcss => "glaze_shadow_pcss",
    }
}

/// The maps (and entries) one light of a configuration has: six for a
/// cube, else one.
pub(crate) fn maps_of(lib: &Library, slot: usize) -> u32 {
    let kind = &lib.lights[lib.configs[slot].kind];
    kind.shadow.as_ref().map_or(1, |p| p.maps())
}

/// The filter of a configuration's shadow method, if it has one.
pub(crate) fn filter_of(lib: &Library, slot: usize) -> Option<ShadowFilter> {
    let m = lib.configs[slot].shadow.as_ref()?;
    lib.shadows.get(m).map(|s| s.filter)
}

/// The expression of the first `glaze_shadows` entry of configuration
/// `j` of binding `b`: the shadowed lights of every configuration before
/// it, in slot order.
pub(crate) fn base(lib: &Library, bindings: &[LightBinding], b: usize, j: usize) -> String {
    let mut terms: Vec<String> = Vec::new();
    let mut constant = 0u32;
    for (bi, binding) in bindings.iter().enumerate() {
        let kind = &lib.lights[binding.kind].name;
        for (ji, (slot, count)) in binding.configs.iter().enumerate() {
            if (bi, ji) >= (b, j) {
                return join(constant, terms);
            }
            if filter_of(lib, *slot).is_none() {
                continue;
            }
            let m = maps_of(lib, *slot);
            match count {
                Count::Exact(n) => constant += n * m,
                Count::Dynamic if m == 1 => terms.push(format!("lights_{kind}.counts[{ji}]")),
                Count::Dynamic => terms.push(format!("{m}u * lights_{kind}.counts[{ji}]")),
            }
        }
    }
    join(constant, terms)
}

fn join(constant: u32, mut terms: Vec<String>) -> String {
    if constant > 0 || terms.is_empty() {
        terms.insert(0, format!("{constant}u"));
    }
    terms.join(" + ")
}
