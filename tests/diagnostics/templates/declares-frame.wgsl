// `Frame` is the uniform struct of every variant.
struct Frame {
    view_proj: mat4x4<f32>,
}
