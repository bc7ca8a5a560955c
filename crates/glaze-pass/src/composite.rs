//! Compositing passes of the transparency methods: a layer over the
//! opaque image (under, depth peeling), one peel added under the layers
//! before it, the weighted blended composite, and the resolve of
//! per-pixel fragment lists. Each reads the opaque image as the frame's
//! texels (`Source`) and writes them; layers and accumulations are float
//! textures. A scene without blended objects generates none.

use std::fmt::Write;

use crate::{FULL_SCREEN, PassCode, Source};

/// The weight function whose accumulation a weighted composite reads.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum WeightedComposite {
    /// accum / max(accum.a, 10⁻⁵) · (1 − reveal) + opaque · reveal.
    McGuireBavoil,
    /// accum.rgb + opaque · max(1 − accum.a, 0).
    Meshkin,
    /// accum / max(accum.a, 10⁻⁵) · (1 − T) + opaque · T, T = (1 − accum.a/n)ⁿ.
    Average,
}

/// Which compositing pass to generate.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum CompositePass {
    /// A premultiplied layer over the opaque image: L + (1 − L.a) O.
    /// Bindings: 0 opaque, 1 layer (`texture_2d<f32>`).
    Layer,
    /// A layer copied out, for the pipeline's blending (a depth peel
    /// added under the peels before it). Binding 1: the layer; writes
    /// `vec4<f32>`.
    Copy,
    /// Bindings: 0 opaque, 1 accumulation, 2 revealage or count
    /// (`texture_2d<f32>`), 3 `glaze_limit` (uniform `max: f32`: the
    /// accumulation format's largest finite value).
    Weighted(WeightedComposite),
    /// Bindings: 0 opaque, 1 counts (`array<u32>`), 2 fragments, 3
    /// `glaze_lists` (uniform: `width`, `capacity`), 4 `glaze_overflow`
    /// (`atomic<u32>`: pixels whose fragments overflowed).
    List,
}

impl CompositePass {
    pub fn name(self) -> &'static str {
        match self {
            Self::Layer => "composite",
            Self::Copy => "peel",
            Self::Weighted(_) => "weighted composite",
            Self::List => "list resolve",
        }
    }
}

/// Slots the list resolve sorts a pixel's fragments in: the most a scene
/// may ask for (`glaze_scene::MAX_TRANSPARENCY_LAYERS`).
pub const LIST_CAPACITY: u32 = 64;

pub fn composite_pass(pass: CompositePass, source: Source) -> PassCode {
    let (t, load, out_ty, out) = match source {
        Source::Float => ("f32", "", "vec4<f32>", ""),
        Source::Bits => (
            "u32",
            "bitcast<vec4<f32>>",
            "vec4<u32>",
            "bitcast<vec4<u32>>",
        ),
    };
    let mut s = String::new();
    s.push_str(FULL_SCREEN);
    let opaque = format!(
        "\n@group(0) @binding(0) var glaze_opaque: texture_2d<{t}>;\n\nfn glaze_opaque_at(p: vec2<i32>) -> vec3<f32> {{\n    return {load}(textureLoad(glaze_opaque, p, 0)).rgb;\n}}\n"
    );
    let _ = match pass {
        CompositePass::Layer => write!(
            s,
            "{opaque}@group(0) @binding(1) var glaze_layer: texture_2d<f32>;

@fragment
fn fs_main(@builtin(position) pos: vec4<f32>) -> @location(0) {out_ty} {{
    let at = vec2<i32>(pos.xy);
    let l = textureLoad(glaze_layer, at, 0);
    return {out}(vec4<f32>(l.rgb + (1.0 - l.a) * glaze_opaque_at(at), 1.0));
}}
"
        ),
        CompositePass::Copy => write!(
            s,
            "
@group(0) @binding(1) var glaze_layer: texture_2d<f32>;

@fragment
fn fs_main(@builtin(position) pos: vec4<f32>) -> @location(0) vec4<f32> {{
    return textureLoad(glaze_layer, vec2<i32>(pos.xy), 0);
}}
"
        ),
        CompositePass::Weighted(w) => {
            let body = match w {
                WeightedComposite::McGuireBavoil => {
                    "    let r = textureLoad(glaze_second, at, 0).r;
    return {out}(vec4<f32>(rgb / max(a, 1e-5) * (1.0 - r) + o * r, 1.0));"
                }
                WeightedComposite::Meshkin => {
                    "    return {out}(vec4<f32>(rgb + o * max(1.0 - a, 0.0), 1.0));"
                }
                WeightedComposite::Average => {
                    "    let n = textureLoad(glaze_second, at, 0).r;
    if (n < 0.5) {
        return {out}(vec4<f32>(o, 1.0));
    }
    let t = pow(max(1.0 - a / n, 0.0), n);
    return {out}(vec4<f32>(rgb / max(a, 1e-5) * (1.0 - t) + o * t, 1.0));"
                }
            }
            .replace("{out}", out);
            let second = if w == WeightedComposite::Meshkin {
                ""
            } else {
                "@group(0) @binding(2) var glaze_second: texture_2d<f32>;\n"
            };
            write!(
                s,
                "{opaque}@group(0) @binding(1) var glaze_accum: texture_2d<f32>;
{second}
struct GlazeLimit {{
    max: f32,
}}
@group(0) @binding(3) var<uniform> glaze_limit: GlazeLimit;

@fragment
fn fs_main(@builtin(position) pos: vec4<f32>) -> @location(0) {out_ty} {{
    let at = vec2<i32>(pos.xy);
    let o = glaze_opaque_at(at);
    // An accumulation past the format's range saturates (half floats
    // overflow to infinity): clamped, the composite stays finite.
    let acc = min(textureLoad(glaze_accum, at, 0), vec4<f32>(glaze_limit.max));
    let rgb = acc.rgb;
    let a = acc.a;
{body}
}}
"
            )
        }
        CompositePass::List => write!(
            s,
            "{opaque}
struct GlazeFragment {{
    color: vec4<f32>,
    depth: f32,
    order: u32,
}}

struct GlazeLists {{
    width: u32,
    capacity: u32,
}}

@group(0) @binding(1) var<storage, read> glaze_counts: array<u32>;
@group(0) @binding(2) var<storage, read> glaze_fragments: array<GlazeFragment>;
@group(0) @binding(3) var<uniform> glaze_lists: GlazeLists;
@group(0) @binding(4) var<storage, read_write> glaze_overflow: atomic<u32>;

// Nearer first; at equal depth the later drawn is in front.
fn glaze_before(a: GlazeFragment, b: GlazeFragment) -> bool {{
    return a.depth < b.depth || (a.depth == b.depth && a.order > b.order);
}}

@fragment
fn fs_main(@builtin(position) pos: vec4<f32>) -> @location(0) {out_ty} {{
    let at = vec2<i32>(pos.xy);
    let pixel = u32(at.y) * glaze_lists.width + u32(at.x);
    let count = glaze_counts[pixel];
    if (count > glaze_lists.capacity) {{
        atomicAdd(&glaze_overflow, 1u);
    }}
    let n = min(count, glaze_lists.capacity);
    // Insertion sort of the pixel's fragments.
    var f: array<GlazeFragment, {LIST_CAPACITY}>;
    for (var i = 0u; i < n; i += 1u) {{
        let x = glaze_fragments[pixel * glaze_lists.capacity + i];
        var j = i;
        // The tests in the body: as one `while (j > 0u && before(..))`
        // condition, llvmpipe's GL sorted every fragment after the first
        // into zeros (found by the red-over-green known answer; naga's IR
        // short-circuits correctly, the fault was not isolated further).
        loop {{
            if (j == 0u) {{
                break;
            }}
            let y = f[j - 1u];
            if (!glaze_before(x, y)) {{
                break;
            }}
            f[j] = y;
            j -= 1u;
        }}
        f[j] = x;
    }}
    var c = vec3<f32>(0.0);
    var t = 1.0;
    for (var i = 0u; i < n; i += 1u) {{
        c += t * f[i].color.rgb;
        t *= 1.0 - f[i].color.a;
    }}
    return {out}(vec4<f32>(c + t * glaze_opaque_at(at), 1.0));
}}
"
        ),
    };
    PassCode {
        wgsl: s,
        params: Vec::new(),
        srgb_target: false,
    }
}
