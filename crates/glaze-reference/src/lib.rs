//! The f64 reference: every formula the templates implement, written from
//! the formulas, and a ray-traced renderer of scenes that uses them. It is
//! the oracle of the GPU tests.

pub mod encoding;
mod render;
pub mod shading;

pub use render::{
    CAPSULE_SAMPLES, KNOWN, ReferenceError, ReferenceImage, light_sample, light_samples, render,
    shade, unit,
};
