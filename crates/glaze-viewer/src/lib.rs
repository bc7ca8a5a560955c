//! glaze inside an engine. `engine` is a small engine of its own — its
//! device, its targets, its bind groups and pass — drawing through
//! glaze's embedding API (`glaze_runtime::Materials`); `scene` turns a
//! glaze scene file into what that engine draws; the `glaze-viewer`
//! binary puts it in a window.

pub mod engine;
pub mod scene;
