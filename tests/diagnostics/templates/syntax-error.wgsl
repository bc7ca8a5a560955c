fn broken(a: f32) -> f32 {
    return a +;
}
