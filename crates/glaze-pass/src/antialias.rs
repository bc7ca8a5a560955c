//! Antialiasing passes: fixed full-screen shaders, one per method, over
//! the frame's f32 colours (float texels, or f32 bits in an integer
//! target on GL). A scene that asks for no antialiasing generates none.

use std::fmt::Write;

use crate::{FULL_SCREEN, PassCode, Source};

/// Which antialiasing pass to generate.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum AaPass {
    /// Every sample frame at once (a texture array, one layer per frame)
    /// through the taps of the resolve plan.
    Resolve,
    /// One sample frame added to the running sum through the taps of
    /// that frame (the accumulation buffer, ping-ponged).
    Accumulate,
    /// The samples of a multisampled target, averaged (a box over the
    /// pixel's own samples).
    MsaaResolve,
    /// The one-sample image with luminance edges blended across: FXAA
    /// 3.11's quality path with whole-pixel steps, the algorithm
    /// `glaze_reference::morphological` defines in f64.
    Morphological,
    /// A float texture copied into the frame's texel type: where the
    /// device cannot bind a multisampled texture (wgpu's GL backend,
    /// gfx-rs/wgpu#6084), MSAA resolves in the hardware into half floats,
    /// which this widens to the frame's f32 bits.
    Widen,
}

impl AaPass {
    pub fn name(self) -> &'static str {
        match self {
            Self::Resolve => "resolve",
            Self::Accumulate => "accumulate",
            Self::MsaaResolve => "msaa-resolve",
            Self::Morphological => "morphological",
            Self::Widen => "widen",
        }
    }
}

/// Pixels the morphological pass's edge search walks each way (as
/// `glaze_reference::morphological::SEARCH`).
pub const MORPHOLOGICAL_SEARCH: i32 = 32;

/// The structs the passes share, by their layouts in the runtime.
const STRUCTS: &str = "struct GlazeTap {
    layer: u32,
    dx: i32,
    dy: i32,
    weight: f32,
}

struct GlazeRanges {
    // Per parity class (x % 2 + 2 (y % 2)): first tap (x) and one past the
    // last (y).
    ranges: array<vec4<u32>, 4>,
}

struct GlazeSamples {
    count: u32,
}

struct GlazeEdges {
    threshold: f32,
    relative: f32,
    subpixel: f32,
}

fn glaze_clamp_at(p: vec2<i32>, size: vec2<u32>) -> vec2<i32> {
    return clamp(p, vec2<i32>(0), vec2<i32>(size) - 1);
}
";

/// An antialiasing pass reading `source` and writing the same kind of
/// texel. Bindings (group 0) by pass:
///
/// - `Resolve`: 0 `texture_2d_array` of the frames, 1 `glaze_taps:
///   array<GlazeTap>` (storage), 2 `glaze_ranges` (uniform: per parity
///   class of output pixel, its taps' range);
/// - `Accumulate`: 0 the frame `texture_2d`, 1 taps, 2 ranges (of this
///   frame's taps; `ranges[0].z` is 1 for the last frame, whose sum is
///   clamped), 3 the running sum `texture_2d`;
/// - `MsaaResolve`: 0 `texture_multisampled_2d`, 2 `glaze_samples`
///   (uniform: `count: u32`);
/// - `Morphological`: 0 `texture_2d`, 2 `glaze_edges` (uniform:
///   `threshold`, `relative`, `subpixel`);
/// - `Widen`: 0 `texture_2d<f32>` whatever the source.
///
/// The resolves clamp their result to zero below (a lanczos lobe can make
/// it negative); reads beyond the image are clamped to its edge.
pub fn aa_pass(pass: AaPass, source: Source) -> PassCode {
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
    s.push_str(STRUCTS);
    s.push_str(FULL_SCREEN);
    let _ = match pass {
        AaPass::Resolve => write!(
            s,
            "
@group(0) @binding(0) var glaze_frames: texture_2d_array<{t}>;
@group(0) @binding(1) var<storage, read> glaze_taps: array<GlazeTap>;
@group(0) @binding(2) var<uniform> glaze_ranges: GlazeRanges;

@fragment
fn fs_main(@builtin(position) pos: vec4<f32>) -> @location(0) {out_ty} {{
    let at = vec2<i32>(pos.xy);
    let size = textureDimensions(glaze_frames);
    let parity = u32(at.x & 1) + 2u * u32(at.y & 1);
    let range = glaze_ranges.ranges[parity];
    var c = vec3<f32>(0.0);
    for (var i = range.x; i < range.y; i += 1u) {{
        let tap = glaze_taps[i];
        let p = glaze_clamp_at(at + vec2<i32>(tap.dx, tap.dy), size);
        c += tap.weight * {load}(textureLoad(glaze_frames, p, tap.layer, 0)).rgb;
    }}
    return {out}(vec4<f32>(max(c, vec3<f32>(0.0)), 1.0));
}}
"
        ),
        AaPass::Accumulate => write!(
            s,
            "
@group(0) @binding(0) var glaze_frame: texture_2d<{t}>;
@group(0) @binding(1) var<storage, read> glaze_taps: array<GlazeTap>;
@group(0) @binding(2) var<uniform> glaze_ranges: GlazeRanges;
@group(0) @binding(3) var glaze_sum: texture_2d<{t}>;

// The running sum is unclamped: a lanczos lobe's negative terms must
// cancel later frames' positive ones. The runtime clamps after the last.
@fragment
fn fs_main(@builtin(position) pos: vec4<f32>) -> @location(0) {out_ty} {{
    let at = vec2<i32>(pos.xy);
    let size = textureDimensions(glaze_frame);
    let parity = u32(at.x & 1) + 2u * u32(at.y & 1);
    let range = glaze_ranges.ranges[parity];
    var c = {load}(textureLoad(glaze_sum, at, 0)).rgb;
    for (var i = range.x; i < range.y; i += 1u) {{
        let tap = glaze_taps[i];
        let p = glaze_clamp_at(at + vec2<i32>(tap.dx, tap.dy), size);
        c += tap.weight * {load}(textureLoad(glaze_frame, p, 0)).rgb;
    }}
    // The last frame's pass clamps (ranges[0].z is 1 there).
    if (glaze_ranges.ranges[0].z == 1u) {{
        c = max(c, vec3<f32>(0.0));
    }}
    return {out}(vec4<f32>(c, 1.0));
}}
"
        ),
        AaPass::MsaaResolve => write!(
            s,
            "
@group(0) @binding(0) var glaze_ms: texture_multisampled_2d<{t}>;
@group(0) @binding(2) var<uniform> glaze_samples: GlazeSamples;

@fragment
fn fs_main(@builtin(position) pos: vec4<f32>) -> @location(0) {out_ty} {{
    let at = vec2<i32>(pos.xy);
    var c = vec3<f32>(0.0);
    for (var s = 0u; s < glaze_samples.count; s += 1u) {{
        c += {load}(textureLoad(glaze_ms, at, i32(s))).rgb;
    }}
    return {out}(vec4<f32>(c / f32(glaze_samples.count), 1.0));
}}
"
        ),
        AaPass::Widen => write!(
            s,
            "
@group(0) @binding(0) var glaze_resolved: texture_2d<f32>;

@fragment
fn fs_main(@builtin(position) pos: vec4<f32>) -> @location(0) {out_ty} {{
    let c = textureLoad(glaze_resolved, vec2<i32>(pos.xy), 0).rgb;
    return {out}(vec4<f32>(c, 1.0));
}}
"
        ),
        AaPass::Morphological => write!(
            s,
            "
@group(0) @binding(0) var glaze_image: texture_2d<{t}>;
@group(0) @binding(2) var<uniform> glaze_edges: GlazeEdges;

fn glaze_at(p: vec2<i32>) -> vec3<f32> {{
    let size = textureDimensions(glaze_image);
    return {load}(textureLoad(glaze_image, glaze_clamp_at(p, size), 0)).rgb;
}}

// Perceptual luma: the square root of the Rec. 709 luminance.
fn glaze_luma(p: vec2<i32>) -> f32 {{
    return sqrt(max(dot(glaze_at(p), vec3<f32>(0.2126, 0.7152, 0.0722)), 0.0));
}}

// FXAA 3.11 quality with whole-pixel steps; each step as
// glaze_reference::morphological documents it.
@fragment
fn fs_main(@builtin(position) pos: vec4<f32>) -> @location(0) {out_ty} {{
    let at = vec2<i32>(pos.xy);
    let lm = glaze_luma(at);
    let ln = glaze_luma(at + vec2<i32>(0, -1));
    let ls = glaze_luma(at + vec2<i32>(0, 1));
    let lw = glaze_luma(at + vec2<i32>(-1, 0));
    let le = glaze_luma(at + vec2<i32>(1, 0));
    let hi = max(lm, max(max(ln, ls), max(lw, le)));
    let lo = min(lm, min(min(ln, ls), min(lw, le)));
    let range = hi - lo;
    let me = glaze_at(at);
    if (range <= 0.0 || range < max(glaze_edges.threshold, glaze_edges.relative * hi)) {{
        return {out}(vec4<f32>(me, 1.0));
    }}
    let lnw = glaze_luma(at + vec2<i32>(-1, -1));
    let lne = glaze_luma(at + vec2<i32>(1, -1));
    let lsw = glaze_luma(at + vec2<i32>(-1, 1));
    let lse = glaze_luma(at + vec2<i32>(1, 1));
    let edge_h = abs(lnw + lsw - 2.0 * lw) + 2.0 * abs(ln + ls - 2.0 * lm) + abs(lne + lse - 2.0 * le);
    let edge_v = abs(lnw + lne - 2.0 * ln) + 2.0 * abs(lw + le - 2.0 * lm) + abs(lsw + lse - 2.0 * ls);
    let horizontal = edge_h >= edge_v;
    let average = (2.0 * (ln + ls + lw + le) + (lnw + lne + lsw + lse)) / 12.0;
    let sc = clamp(abs(average - lm) / range, 0.0, 1.0);
    let sf = (3.0 - 2.0 * sc) * sc * sc;
    let subpix = sf * sf * glaze_edges.subpixel;
    var l1 = lw;
    var l2 = le;
    if (horizontal) {{
        l1 = ln;
        l2 = ls;
    }}
    let g1 = l1 - lm;
    let g2 = l2 - lm;
    let negative = abs(g1) >= abs(g2);
    let gradient = max(abs(g1), abs(g2));
    var step = 1;
    var pair = l2;
    if (negative) {{
        step = -1;
        pair = l1;
    }}
    let local = 0.5 * (lm + pair);
    let scaled = 0.25 * gradient;
    var along = vec2<i32>(0, 1);
    var across = vec2<i32>(step, 0);
    if (horizontal) {{
        along = vec2<i32>(1, 0);
        across = vec2<i32>(0, step);
    }}
    var dn = {search};
    var en = 0.5 * (glaze_luma(at - {search} * along) + glaze_luma(at - {search} * along + across)) - local;
    for (var k = 1; k <= {search}; k += 1) {{
        let q = at - k * along;
        let e = 0.5 * (glaze_luma(q) + glaze_luma(q + across)) - local;
        if (abs(e) >= scaled) {{
            dn = k;
            en = e;
            break;
        }}
    }}
    var dp = {search};
    var ep = 0.5 * (glaze_luma(at + {search} * along) + glaze_luma(at + {search} * along + across)) - local;
    for (var k = 1; k <= {search}; k += 1) {{
        let q = at + k * along;
        let e = 0.5 * (glaze_luma(q) + glaze_luma(q + across)) - local;
        if (abs(e) >= scaled) {{
            dp = k;
            ep = e;
            break;
        }}
    }}
    let below = lm - local < 0.0;
    let good_n = (en < 0.0) != below;
    let good_p = (ep < 0.0) != below;
    var dst = dp;
    var good = good_p;
    if (dn < dp) {{
        dst = dn;
        good = good_n;
    }}
    let span = f32(dn + dp);
    var offset = 0.0;
    if (good) {{
        offset = 0.5 - f32(dst) / span;
    }}
    offset = max(offset, subpix);
    let other = glaze_at(at + across);
    return {out}(vec4<f32>(me + (other - me) * offset, 1.0));
}}
",
            search = MORPHOLOGICAL_SEARCH
        ),
    };
    PassCode {
        wgsl: s,
        params: Vec::new(),
        srgb_target: false,
    }
}
