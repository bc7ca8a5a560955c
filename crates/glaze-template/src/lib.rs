//! The WGSL template library.
//!
//! Templates are plain WGSL files, each valid on its own, so a mistake in one
//! is reported at its own file and line by naga. A template declares
//! functions, structs and constants, never bindings or entry points: glaze
//! generates those. A graph node's ports and types are read from naga's
//! parse of the function it calls; there is no second copy of a signature.
//!
//! `library.toml` gives templates their roles: which functions are
//! interfaces (template-based composition), which structs and functions
//! make a light kind, and which functions are distance falloffs. Adding a
//! light kind or a falloff is a new template and a line of TOML.
//!
//! This crate never does I/O: callers hand it text.

// Errors are cold and carry locations and help text; boxing them would only
// add noise at every construction site.
#![allow(clippy::result_large_err)]

mod builder;
mod depth;
mod error;
mod eval;
mod library;
mod lights;
pub mod names;
mod parse;
mod raw;
mod stages;
mod types;

pub use builder::LibraryBuilder;
pub use depth::MAX_EXPRESSION_DEPTH;
pub use error::TemplateError;
pub use eval::{Value, evaluate};
pub use library::{
    Axis, Encoding, Evaluation, Falloff, Interface, LIGHT_FIELD_DEFAULTS, Library, LightConfig,
    LightKind, LightOption, MAX_ENCODING_PARAMS, Method, Projection, ShadowFilter, ShadowMethod,
};
pub use parse::{Item, ItemKind, Port, Signature, identifiers, parse_template};
pub use types::TypeRef;
