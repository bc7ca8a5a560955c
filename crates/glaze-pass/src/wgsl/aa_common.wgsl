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
