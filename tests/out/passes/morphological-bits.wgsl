// The frame's texels as f32 bits in integers (`Rgba32Uint`): wgpu's GL
// renders no float targets, and bits keep the values exact.
alias GlazeTexel = u32;

fn glaze_texel_in(t: vec4<u32>) -> vec4<f32> {
    return bitcast<vec4<f32>>(t);
}

fn glaze_texel_out(c: vec4<f32>) -> vec4<u32> {
    return bitcast<vec4<u32>>(c);
}

// One triangle covering the target.
@vertex
fn vs_main(@builtin(vertex_index) i: u32) -> @builtin(position) vec4<f32> {
    let uv = vec2<f32>(f32((i << 1u) & 2u), f32(i & 2u));
    return vec4<f32>(uv * 2.0 - 1.0, 0.0, 1.0);
}

// What the antialiasing passes share, laid out as the renderer writes it.

struct GlazeTap {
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

// The morphological pass: FXAA 3.11's quality path with whole-pixel
// steps, the algorithm glaze_reference::morphological defines in f64.

// Pixels the edge search walks each way
// (glaze_reference::morphological::SEARCH).
const GLAZE_SEARCH: i32 = 32;

@group(0) @binding(0) var glaze_image: texture_2d<GlazeTexel>;
@group(0) @binding(2) var<uniform> glaze_edges: GlazeEdges;

fn glaze_at(p: vec2<i32>) -> vec3<f32> {
    let size = textureDimensions(glaze_image);
    return glaze_texel_in(textureLoad(glaze_image, glaze_clamp_at(p, size), 0)).rgb;
}

// Perceptual luma: the square root of the Rec. 709 luminance.
fn glaze_luma(p: vec2<i32>) -> f32 {
    return sqrt(max(dot(glaze_at(p), vec3<f32>(0.2126, 0.7152, 0.0722)), 0.0));
}

// FXAA 3.11 quality with whole-pixel steps; each step as
// glaze_reference::morphological documents it.
@fragment
fn fs_main(@builtin(position) pos: vec4<f32>) -> @location(0) vec4<GlazeTexel> {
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
    if (range <= 0.0 || range < max(glaze_edges.threshold, glaze_edges.relative * hi)) {
        return glaze_texel_out(vec4<f32>(me, 1.0));
    }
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
    if (horizontal) {
        l1 = ln;
        l2 = ls;
    }
    let g1 = l1 - lm;
    let g2 = l2 - lm;
    let negative = abs(g1) >= abs(g2);
    let gradient = max(abs(g1), abs(g2));
    var step = 1;
    var pair = l2;
    if (negative) {
        step = -1;
        pair = l1;
    }
    let local = 0.5 * (lm + pair);
    let scaled = 0.25 * gradient;
    var along = vec2<i32>(0, 1);
    var across = vec2<i32>(step, 0);
    if (horizontal) {
        along = vec2<i32>(1, 0);
        across = vec2<i32>(0, step);
    }
    var dn = GLAZE_SEARCH;
    var en = 0.5 * (glaze_luma(at - GLAZE_SEARCH * along) + glaze_luma(at - GLAZE_SEARCH * along + across)) - local;
    for (var k = 1; k <= GLAZE_SEARCH; k += 1) {
        let q = at - k * along;
        let e = 0.5 * (glaze_luma(q) + glaze_luma(q + across)) - local;
        if (abs(e) >= scaled) {
            dn = k;
            en = e;
            break;
        }
    }
    var dp = GLAZE_SEARCH;
    var ep = 0.5 * (glaze_luma(at + GLAZE_SEARCH * along) + glaze_luma(at + GLAZE_SEARCH * along + across)) - local;
    for (var k = 1; k <= GLAZE_SEARCH; k += 1) {
        let q = at + k * along;
        let e = 0.5 * (glaze_luma(q) + glaze_luma(q + across)) - local;
        if (abs(e) >= scaled) {
            dp = k;
            ep = e;
            break;
        }
    }
    let below = lm - local < 0.0;
    let good_n = (en < 0.0) != below;
    let good_p = (ep < 0.0) != below;
    var dst = dp;
    var good = good_p;
    if (dn < dp) {
        dst = dn;
        good = good_n;
    }
    let span = f32(dn + dp);
    var offset = 0.0;
    if (good) {
        offset = 0.5 - f32(dst) / span;
    }
    offset = max(offset, subpix);
    let other = glaze_at(at + across);
    return glaze_texel_out(vec4<f32>(me + (other - me) * offset, 1.0));
}
