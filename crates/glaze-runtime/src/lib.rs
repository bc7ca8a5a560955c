//! The embedding runtime: what an engine links to draw glaze's variants
//! on its own wgpu device. [`Materials`] caches one variant per material,
//! feature values, light counts per kind, workflow and fragment output
//! (looked up by [`VariantKey`]), with its shader module, bind group
//! layouts, hoisted material values and a pipeline per target; typed
//! handles resolve names once, and writers fill the uniform buffers with
//! the layouts naga gave.
//!
//! On a miss a variant is compiled in-process through glaze-compile, or
//! loaded from an offline build's manifest ([`Materials::prewarm`]).
//! Every miss is logged; `glaze build --variants LOG` builds exactly what
//! a run needed. glaze's own scene renderer (glaze-render) is one more
//! user of this crate's public API.

mod cache;
mod device;
mod error;
mod materials;
mod pipeline_cache;
mod textures;

pub use cache::{Stats, VariantCache};
pub use device::{Backend, Gpu, ScopeError};
pub use error::{Limit, RuntimeError};
pub use glaze_compile::VariantKey;
pub use glaze_compile::{MissLog, MissRecord};
pub use materials::hoisted::HOISTED_CAPACITY;
pub use materials::{
    BindGroupLayouts, Depth, EmbedError, Entries, FRAME_SIZE, FragmentTarget, FrameUniform,
    GpuVariant, INSTANCE_ATTRIBUTES, INSTANCE_STRIDE, Layouts, LightBlock, LightSlot,
    MaterialHandle, Materials, MaterialsOptions, OBJECT_SIZE, ObjectUniform, ParamsWriter,
    RuntimeBinding, Served, Shape, TargetDesc, TargetHandle, VERTEX_ATTRIBUTES, VERTEX_STRIDE,
    VariantHandle, Work, default_workers, param_bytes, put_features, surface_attributes,
};
pub use pipeline_cache::MAX_PIPELINE_CACHE_BYTES;
pub use textures::{GpuTexture, create_sampler, texture_format, upload_texture};
