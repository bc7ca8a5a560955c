// Interface prototypes. A material's slot implementation must start with
// the same parameters and return the same type; the bodies here are the
// defaults used when a material leaves a slot empty.

// The part of the shade that does not depend on any light.
fn f_unlit(n: vec3<f32>, v: vec3<f32>) -> vec3<f32> {
    return vec3<f32>(0.0);
}

// The response to one light arriving from direction l (unit, towards the
// light); multiplied by (l.n)+ and c_light by the light sum.
fn f_lit(l: vec3<f32>, n: vec3<f32>, v: vec3<f32>) -> vec3<f32> {
    return vec3<f32>(1.0);
}
