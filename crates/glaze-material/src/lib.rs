//! Material files: the TOML schema, `extends` resolution, parameters,
//! feature axes and node declarations, each checked and located.
//!
//! This crate knows nothing about templates: whether a function exists or
//! a port's type fits is glaze-graph's business. What it guarantees is a
//! [`Material`] whose own declarations are consistent.
//!
//! ```
//! use glaze_diag::Sources;
//! let mut sources = Sources::default();
//! let base = sources.add("materials/base.toml", r#"
//! output = "c"
//! [params.surface]
//! type = "vec3"
//! default = [0.5, 0.5, 0.5]
//! [nodes.c]
//! fn = "scale_vec3"
//! in = { a = "surface", s = 2.0 }
//! "#);
//! let red = sources.add("materials/red.toml", r#"
//! extends = "base"
//! [params.surface]
//! default = [1.0, 0.0, 0.0]
//! "#);
//! let (set, errors) = glaze_material::load_materials(&sources, &[base, red]);
//! assert!(errors.is_empty());
//! let red = set.get("red").unwrap();
//! assert_eq!(red.params["surface"].default, vec![1.0, 0.0, 0.0]);
//! assert_eq!(red.chain, ["red", "base"]);
//! ```

// Errors are cold and carry locations and help text; boxing them would only
// add noise at every construction site.
#![allow(clippy::result_large_err)]

mod error;
mod model;
mod raw;
mod resolve;
pub mod srgb;
mod texture;
mod texture_param;
mod values;

pub use error::MaterialError;
pub use model::*;
pub use resolve::{MAX_EXTENDS_DEPTH, MaterialSet, load_materials, material_name};
pub use texture::*;
