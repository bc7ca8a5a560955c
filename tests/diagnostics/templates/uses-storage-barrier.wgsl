fn sync(x: f32) -> f32 {
    storageBarrier();
    return x;
}
