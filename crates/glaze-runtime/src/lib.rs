//! The wgpu runtime: a headless device, the variant cache (one pipeline
//! per material, feature values and light count per kind, looked up by
//! [`VariantKey`]), and rendering of scenes.
//!
//! On a miss a variant is compiled in-process through glaze-compile, or
//! loaded from an offline build's manifest ([`Renderer::prewarm`]). Every
//! miss is logged; `glaze build --variants LOG` builds exactly what a run
//! needed.

mod cache;
mod device;
mod error;
mod image;
mod materials;
mod pipeline_cache;
mod render;

pub use cache::{Stats, VariantCache};
pub use device::{Backend, Gpu};
pub use error::RuntimeError;
pub use glaze_compile::VariantKey;
pub use glaze_compile::{MissLog, MissRecord};
pub use image::{DisplayImage, LinearImage, encode_png, read_pfm, write_pfm};
pub use materials::hoisted::HOISTED_CAPACITY;
pub use materials::{
    BindGroupLayouts, Depth, EmbedError, FRAME_SIZE, FrameUniform, GpuVariant, INSTANCE_ATTRIBUTES,
    INSTANCE_STRIDE, LightBlock, MaterialHandle, Materials, OBJECT_SIZE, ObjectUniform,
    ParamsWriter, RendererOptions, RuntimeBinding, Served, Shape, TargetDesc, TargetHandle,
    VERTEX_ATTRIBUTES, VERTEX_STRIDE, VariantHandle,
};
pub use render::{FrameReport, Renderer, Resources, TargetRecord};
