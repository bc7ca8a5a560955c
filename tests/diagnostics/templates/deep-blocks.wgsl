// Blocks nested 200 deep.
fn deep(x: f32) -> f32 {
    var y = x;
    if y > 0.0 {
    if y > 0.0 {
    if y > 0.0 {
    if y > 0.0 {
    if y > 0.0 {
    if y > 0.0 {
    if y > 0.0 {
    if y > 0.0 {
    if y > 0.0 {
    if y > 0.0 {
    if y > 0.0 {
    if y > 0.0 {
    if y > 0.0 {
    if y > 0.0 {
    if y > 0.0 {
    if y > 0.0 {
    if y > 0.0 {
    if y > 0.0 {
    if y > 0.0 {
    if y > 0.0 {
    if y > 0.0 {
    if y > 0.0 {
    if y > 0.0 {
    if y > 0.0 {
    if y > 0.0 {
    if y > 0.0 {
    if y > 0.0 {
    if y > 0.0 {
    if y > 0.0 {
    if y > 0.0 {
    if y > 0.0 {
    if y > 0.0 {
    if y > 0.0 {
    if y > 0.0 {
    if y > 0.0 {
    if y > 0.0 {
    if y > 0.0 {
    if y > 0.0 {
    if y > 0.0 {
    if y > 0.0 {
    if y > 0.0 {
    if y > 0.0 {
    if y > 0.0 {
    if y > 0.0 {
    if y > 0.0 {
    if y > 0.0 {
    if y > 0.0 {
    if y > 0.0 {
    if y > 0.0 {
    if y > 0.0 {
    if y > 0.0 {
    if y > 0.0 {
    if y > 0.0 {
    if y > 0.0 {
    if y > 0.0 {
    if y > 0.0 {
    if y > 0.0 {
    if y > 0.0 {
    if y > 0.0 {
    if y > 0.0 {
    if y > 0.0 {
    if y > 0.0 {
    if y > 0.0 {
    if y > 0.0 {
    if y > 0.0 {
    if y > 0.0 {
    if y > 0.0 {
    if y > 0.0 {
    if y > 0.0 {
    if y > 0.0 {
    if y > 0.0 {
    if y > 0.0 {
    if y > 0.0 {
    if y > 0.0 {
    if y > 0.0 {
    if y > 0.0 {
    if y > 0.0 {
    if y > 0.0 {
    if y > 0.0 {
    if y > 0.0 {
    if y > 0.0 {
    if y > 0.0 {
    if y > 0.0 {
    if y > 0.0 {
    if y > 0.0 {
    if y > 0.0 {
    if y > 0.0 {
    if y > 0.0 {
    if y > 0.0 {
    if y > 0.0 {
    if y > 0.0 {
    if y > 0.0 {
    if y > 0.0 {
    if y > 0.0 {
    if y > 0.0 {
    if y > 0.0 {
    if y > 0.0 {
    if y > 0.0 {
    if y > 0.0 {
    if y > 0.0 {
    if y > 0.0 {
    if y > 0.0 {
    if y > 0.0 {
    if y > 0.0 {
    if y > 0.0 {
    if y > 0.0 {
    if y > 0.0 {
    if y > 0.0 {
    if y > 0.0 {
    if y > 0.0 {
    if y > 0.0 {
    if y > 0.0 {
    if y > 0.0 {
    if y > 0.0 {
    if y > 0.0 {
    if y > 0.0 {
    if y > 0.0 {
    if y > 0.0 {
    if y > 0.0 {
    if y > 0.0 {
    if y > 0.0 {
    if y > 0.0 {
    if y > 0.0 {
    if y > 0.0 {
    if y > 0.0 {
    if y > 0.0 {
    if y > 0.0 {
    if y > 0.0 {
    if y > 0.0 {
    if y > 0.0 {
    if y > 0.0 {
    if y > 0.0 {
    if y > 0.0 {
    if y > 0.0 {
    if y > 0.0 {
    if y > 0.0 {
    if y > 0.0 {
    if y > 0.0 {
    if y > 0.0 {
    if y > 0.0 {
    if y > 0.0 {
    if y > 0.0 {
    if y > 0.0 {
    if y > 0.0 {
    if y > 0.0 {
    if y > 0.0 {
    if y > 0.0 {
    if y > 0.0 {
    if y > 0.0 {
    if y > 0.0 {
    if y > 0.0 {
    if y > 0.0 {
    if y > 0.0 {
    if y > 0.0 {
    if y > 0.0 {
    if y > 0.0 {
    if y > 0.0 {
    if y > 0.0 {
    if y > 0.0 {
    if y > 0.0 {
    if y > 0.0 {
    if y > 0.0 {
    if y > 0.0 {
    if y > 0.0 {
    if y > 0.0 {
    if y > 0.0 {
    if y > 0.0 {
    if y > 0.0 {
    if y > 0.0 {
    if y > 0.0 {
    if y > 0.0 {
    if y > 0.0 {
    if y > 0.0 {
    if y > 0.0 {
    if y > 0.0 {
    if y > 0.0 {
    if y > 0.0 {
    if y > 0.0 {
    if y > 0.0 {
    if y > 0.0 {
    if y > 0.0 {
    if y > 0.0 {
    if y > 0.0 {
    if y > 0.0 {
    if y > 0.0 {
    if y > 0.0 {
    if y > 0.0 {
    if y > 0.0 {
    if y > 0.0 {
    if y > 0.0 {
    if y > 0.0 {
    if y > 0.0 {
    if y > 0.0 {
    if y > 0.0 {
    if y > 0.0 {
    if y > 0.0 {
    if y > 0.0 {
    if y > 0.0 {
    if y > 0.0 {
    if y > 0.0 {
    y = 1.0;
}
}
}
}
}
}
}
}
}
}
}
}
}
}
}
}
}
}
}
}
}
}
}
}
}
}
}
}
}
}
}
}
}
}
}
}
}
}
}
}
}
}
}
}
}
}
}
}
}
}
}
}
}
}
}
}
}
}
}
}
}
}
}
}
}
}
}
}
}
}
}
}
}
}
}
}
}
}
}
}
}
}
}
}
}
}
}
}
}
}
}
}
}
}
}
}
}
}
}
}
}
}
}
}
}
}
}
}
}
}
}
}
}
}
}
}
}
}
}
}
}
}
}
}
}
}
}
}
}
}
}
}
}
}
}
}
}
}
}
}
}
}
}
}
}
}
}
}
}
}
}
}
}
}
}
}
}
}
}
}
}
}
}
}
}
}
}
}
}
}
}
}
}
}
}
}
}
}
}
}
}
}
}
}
}
}
}
}
}
}
}
}
}
}
}
}
}
}
}
}
    return y;
}
