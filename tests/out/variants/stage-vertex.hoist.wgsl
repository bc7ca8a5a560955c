fn gooch_cool(surface: vec3<f32>) -> vec3<f32> {
    return vec3<f32>(0.0, 0.0, 0.55) + 0.25 * surface;
}

fn gooch_unlit(n: vec3<f32>, v: vec3<f32>, cool: vec3<f32>) -> vec3<f32> {
    return 0.5 * cool;
}

fn gooch_warm(surface: vec3<f32>) -> vec3<f32> {
    return vec3<f32>(0.3, 0.3, 0.0) + 0.25 * surface;
}

struct MaterialParams {
    surface: vec3<f32>,
}

// Material-rate values, evaluated once per parameter change.
struct Hoisted {
    unlit: vec3<f32>,
    warm: vec3<f32>,
}

@group(0) @binding(0) var<uniform> material: MaterialParams;
@group(0) @binding(1) var<storage, read_write> hoisted: Hoisted;

@compute @workgroup_size(1)
fn hoist_main() {
    let node_cool = gooch_cool(material.surface);
    let node_unlit = gooch_unlit(vec3<f32>(0.0), vec3<f32>(0.0), node_cool);
    let node_warm = gooch_warm(material.surface);
    hoisted.unlit = node_unlit;
    hoisted.warm = node_warm;
}
