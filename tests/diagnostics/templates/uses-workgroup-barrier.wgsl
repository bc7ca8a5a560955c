// Barriers exist only in compute shaders; a node never runs in one.
fn sync(x: f32) -> f32 {
    workgroupBarrier();
    return x;
}
