// The barrier is one call away.
fn inner() {
    workgroupBarrier();
}

fn outer(x: f32) -> f32 {
    inner();
    return x;
}
