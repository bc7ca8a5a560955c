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

/// Bytes of one `GlazeShadow` (`wgsl/shadow_common.wgsl`) in a storage
/// buffer, as naga lays it out (a test checks): what the renderer writes
/// per shadowed light, and with [`MAX_SHADOWED`] the least size a
/// variant's `glaze_shadows` binding declares.
pub const SHADOW_ENTRY_SIZE: u32 = 176;

/// Group 0 bindings of the shadow data and map, after the light kinds'.
pub const SHADOW_DATA_BINDING: u32 = 14;
pub const SHADOW_MAP_BINDING: u32 = 15;

/// The struct, the bindings and the helpers every filter uses.
const COMMON: &str = concat!("\n", include_str!("../wgsl/shadow_common.wgsl"));

const NEAREST: &str = concat!("\n", include_str!("../wgsl/shadow_nearest.wgsl"));

const BOX: &str = concat!("\n", include_str!("../wgsl/shadow_box.wgsl"));

/// Fernando 2005: the blockers' mean depth z_b over the (2k + 1)² texels
/// around p, the penumbra's width at the receiver w = size · (d − z_b) /
/// z_b (a spot light of diameter `size`; a directional light's size is
/// 2 tan(θ/2) and w = size · (d − z_b)), then the box of that radius in
/// texels (at most k).
const PCSS: &str = concat!("\n", include_str!("../wgsl/shadow_pcss.wgsl"));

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

#[cfg(test)]
mod tests {
    use super::*;

    /// The filter files (`src/wgsl/shadow_*.wgsl`) with the bindings the
    /// emitter declares: a module naga validates, whatever filters a
    /// variant has.
    #[test]
    fn the_shadow_filter_files_validate_with_their_bindings() {
        let all = [ShadowFilter::Nearest, ShadowFilter::Box, ShadowFilter::Pcss];
        for n in 0..=all.len() {
            let filters: BTreeSet<ShadowFilter> = all[..n].iter().copied().collect();
            let wgsl = declarations(&filters);
            let m = naga::front::wgsl::parse_str(&wgsl)
                .unwrap_or_else(|e| panic!("{}", e.emit_to_string(&wgsl)));
            naga::valid::Validator::new(
                naga::valid::ValidationFlags::all(),
                naga::valid::Capabilities::all(),
            )
            .validate(&m)
            .unwrap_or_else(|e| panic!("{}", e.emit_to_string(&wgsl)));
            let (_, entry) = m
                .types
                .iter()
                .find(|(_, t)| t.name.as_deref() == Some("GlazeShadow"))
                .expect("the struct");
            assert_eq!(entry.inner.size(m.to_ctx()), SHADOW_ENTRY_SIZE);
            for f in &filters {
                assert!(
                    m.functions
                        .iter()
                        .any(|(_, g)| g.name.as_deref() == Some(function(*f))),
                    "{f:?}"
                );
            }
        }
    }
}
