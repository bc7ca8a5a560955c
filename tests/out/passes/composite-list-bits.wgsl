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

// The opaque image a composite reads, as the frame's texels.
@group(0) @binding(0) var glaze_opaque: texture_2d<GlazeTexel>;

fn glaze_opaque_at(p: vec2<i32>) -> vec3<f32> {
    return glaze_texel_in(textureLoad(glaze_opaque, p, 0)).rgb;
}

// The per-pixel lists' resolve: a pixel's fragments sorted nearest
// first and composited over the opaque image; pixels whose fragments
// overflowed the lists are counted.

// Slots a pixel's fragments are sorted in: the most a scene may ask for
// (glaze_scene::MAX_TRANSPARENCY_LAYERS).
const GLAZE_LIST_CAPACITY: u32 = 64u;

struct GlazeFragment {
    color: vec4<f32>,
    depth: f32,
    order: u32,
}

struct GlazeLists {
    width: u32,
    capacity: u32,
}

@group(0) @binding(1) var<storage, read> glaze_counts: array<u32>;
@group(0) @binding(2) var<storage, read> glaze_fragments: array<GlazeFragment>;
@group(0) @binding(3) var<uniform> glaze_lists: GlazeLists;
@group(0) @binding(4) var<storage, read_write> glaze_overflow: atomic<u32>;

// Nearer first; at equal depth the later drawn is in front.
fn glaze_before(a: GlazeFragment, b: GlazeFragment) -> bool {
    return a.depth < b.depth || (a.depth == b.depth && a.order > b.order);
}

@fragment
fn fs_main(@builtin(position) pos: vec4<f32>) -> @location(0) vec4<GlazeTexel> {
    let at = vec2<i32>(pos.xy);
    let pixel = u32(at.y) * glaze_lists.width + u32(at.x);
    let count = glaze_counts[pixel];
    if (count > glaze_lists.capacity) {
        atomicAdd(&glaze_overflow, 1u);
    }
    let n = min(count, glaze_lists.capacity);
    // Insertion sort of the pixel's fragments.
    var f: array<GlazeFragment, GLAZE_LIST_CAPACITY>;
    for (var i = 0u; i < n; i += 1u) {
        let x = glaze_fragments[pixel * glaze_lists.capacity + i];
        var j = i;
        // The tests in the body: as one `while (j > 0u && before(..))`
        // condition, llvmpipe's GL sorted every fragment after the first
        // into zeros (found by the red-over-green known answer; naga's IR
        // short-circuits correctly, the fault was not isolated further).
        loop {
            if (j == 0u) {
                break;
            }
            let y = f[j - 1u];
            if (!glaze_before(x, y)) {
                break;
            }
            f[j] = y;
            j -= 1u;
        }
        f[j] = x;
    }
    var c = vec3<f32>(0.0);
    var t = 1.0;
    for (var i = 0u; i < n; i += 1u) {
        c += t * f[i].color.rgb;
        t *= 1.0 - f[i].color.a;
    }
    return glaze_texel_out(vec4<f32>(c + t * glaze_opaque_at(at), 1.0));
}
