// glaze generates `vs_main` in every variant.
fn vs_main(x: f32) -> f32 {
    return x;
}
