/// A scene file that cannot be drawn as written: every mistake a scene
/// can hold is one of the kinds every stage reports alike.
pub type SceneError = glaze_diag::Mistake;
