//! A material's node graph, from declarations to WGSL.
//!
//! [`MaterialGraph::build`] binds every port of every node to a builtin,
//! a parameter, another node or a literal, checks the types against naga's
//! parse of the templates (ports come from the template functions
//! themselves), rejects cycles with petgraph's toposort and infers which
//! nodes are per-light. That is variant-independent: a mistake behind a
//! feature that is switched off is still found.
//!
//! [`MaterialGraph::generate`] then makes one variant: nodes switched off
//! by features are replaced by their `else` (or zero), everything the
//! output does not depend on is pruned with the template functions only it
//! used, and the rest is emitted in a deterministic topological order.
//! Per-light nodes become the body of one loop per light configuration:
//! bounded by a compile-time constant (`LIGHT_COUNT_<KIND>`) in exact
//! variants, by a count read from the light storage buffer in dynamic
//! ones.

// Errors are cold and carry locations and help text; boxing them would only
// add noise at every construction site.
#![allow(clippy::result_large_err)]

mod bind;
mod build;
mod emit;
mod error;
mod fold;
mod hoist;
mod model;
mod rate;
mod select;
#[cfg(test)]
mod tests;
mod uber;

pub use emit::{
    CountConstant, DYNAMIC_UNROLL, FRAGMENT_ENTRY, FRAGMENT_SIGNATURE, FragmentOutput, GROUP_FRAME,
    GROUP_MATERIAL, GROUP_OBJECT, GenerateOptions, Interface, LightBinding, MAX_SHADOWED,
    MAX_TEXTURES, Origin, PassGroup, Prepared, SHADOW_DATA_BINDING, SHADOW_ENTRY_SIZE,
    SHADOW_MAP_BINDING, Stage, SurfaceAttributes, TEXTURE_BINDING_BASE, TextureBinding,
    VERTEX_ENTRY, VariantCode, Weight, count_declarations,
};
pub use error::GraphError;
pub use glaze_key::Count;
pub use hoist::{HOIST_ENTRY, HoistCode, HoistPlan};
pub use model::{Arg, Builtin, GraphNode, MaterialGraph, Op, Vertex, literal_wgsl};
pub use rate::Rate;
pub use select::Selection;
pub use uber::{FEATURES_MEMBER, features_bytes, features_len};
