//! Authoring tools for technical artists: the standard preview scene and
//! contact sheets of a material (`preview`), the project's static gallery
//! page (`gallery`) with its check of every variant on a browser's WebGPU
//! (`webgpu`), and the loop behind `glaze watch` (`watch`). The
//! CLI's `preview`, `gallery` and `watch` commands are thin wrappers.

pub mod gallery;
pub mod live;
pub mod preview;
pub mod watch;
pub mod webgpu;
