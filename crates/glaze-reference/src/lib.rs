//! The f64 reference: every formula the templates implement, written from
//! the formulas, and a ray-traced renderer of scenes that uses them — at
//! pixel centres, at any antialiasing method's own sample positions, and
//! as the box-filtered ground truth. It is the oracle of the GPU tests.

mod alpha_mode;
mod antialias;
pub mod area;
pub mod encoding;
mod error;
mod formulas;
pub mod morphological;
pub mod numerics;
pub mod program;
mod render;
pub mod shading;
pub mod shadow;
pub mod standard;
mod surface;
pub mod texture;
mod trace;
pub mod transparency;

pub use alpha_mode::{FilteredLayer, filtered_layer};
pub use antialias::{Truth, render_antialiased, truth, truth_with};
pub use program::{Program, Programs, Which};
pub use render::{ReferenceImage, render, render_frame, render_shadow_truth, render_with};
pub use surface::{
    CAPSULE_SAMPLES, KNOWN, ReferenceError, TRUTH, TRUTH_GRID, alpha, alpha_at, area_shape,
    light_sample, light_samples, shade, truth_of,
};
pub use trace::unit;
pub use transparency::{TransparencyImage, render_transparency, render_transparency_with};
