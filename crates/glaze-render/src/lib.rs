//! glaze's scene renderer: a scene's variants (and nothing else), got
//! through the embedding runtime's public API like any engine's, their
//! uniforms filled from the layouts naga gave, the frame's passes into an
//! `Rgba32Float` target (f32 bits in `Rgba32Uint` on GL), read back as
//! linear RGB or encoded for display.
//!
//! - `draw`: one frame, from the scene to the texels read back;
//! - `prepare`: its variants, values, device checks and pipelines;
//! - `record`: its passes, as its sampling asks;
//! - `draws`: the objects' buffers and bind groups, one opaque pass;
//! - `antialias`: the sampling a scene asks for and its passes;
//! - `transparency`: how blended objects are drawn and composited;
//! - `fullscreen`: the antialiasing and compositing passes' pipelines;
//! - `targets`: the frame's textures and their memory;
//! - `pipeline`: the states it draws variants in, as targets;
//! - `frame`: the camera and light buffers of a frame;
//! - `readback`: the copy to the CPU and the passes' timestamps;
//! - `encode`: the display encoding pass.
//!
//! Variants, layouts, hoisting and prewarming are the runtime's
//! (`glaze_runtime::Materials`, which a renderer has).

use std::collections::{BTreeMap, HashMap};
use std::sync::{Arc, Mutex};

use glaze_compile::{Project, VariantKey};
use glaze_scene::Scene;

pub use error::RenderError;
pub use glaze_image::{DisplayImage, LinearImage, encode_png, read_pfm, write_pfm};
use glaze_runtime::{Gpu, Materials, MaterialsOptions};

mod antialias;
mod draw;
mod draws;
mod encode;
mod error;
mod execute;
mod frame;
mod fullscreen;
mod graph;
mod meshes;
mod pipeline;
mod prepare;
mod readback;
mod report;
mod shadow;
mod targets;
mod textures;
mod transparency;

use fullscreen::{FullScreen, FullScreenKey};
use pipeline::{BITS_FORMAT, FLOAT_FORMAT, PipelineState};
use readback::Readback;
use report::DrawCounts;
pub use report::{DrawnWith, FrameReport, Resources};
pub use targets::TargetRecord;

/// Draws scenes of one project. It has a [`Materials`] — the embedding
/// runtime an engine uses, through its public API only — for variants,
/// layouts, hoisted values and pipelines, and adds glaze's own targets,
/// passes and per-scene buffers.
pub struct Renderer {
    materials: Materials,
    /// Built-in meshes, uploaded once.
    meshes: meshes::Meshes,
    /// The objects' texture images and samplers, uploaded once.
    textures: textures::Textures,
    /// The last frame's draws, kept for a next frame of the same shape.
    drawn: Mutex<Option<(draws::DrawsShape, draws::Draws)>>,
    draw_counts: DrawCounts,
    /// Encode passes by encoding, made for the scenes that use them.
    encoders: BTreeMap<String, encode::EncodePass>,
    /// Variant pipelines beyond the opaque one-sample ones, by variant and
    /// state (sample count, target, blending): made when a frame first
    /// draws with them.
    pipelines: Mutex<HashMap<(VariantKey, PipelineState), wgpu::RenderPipeline>>,
    /// Full-screen passes (antialiasing, compositing), made likewise.
    passes: Mutex<HashMap<FullScreenKey, Arc<FullScreen>>>,
    /// The shadow pass's pipeline, made when a scene first casts shadows,
    /// and the last frame's maps.
    shadow_pipeline: std::sync::OnceLock<shadow::ShadowPipeline>,
    shadow_maps: Mutex<Option<shadow::ShadowMaps>>,
    /// The last frame's pass graph, kept for frames of the same shape.
    graph: Mutex<Option<(graph::FrameShape, Arc<graph::FrameGraph>)>>,
}

/// The error for a frame of 16-byte linear texels (rows of `width`)
/// holding NaN or infinity, if it does: how many pixels, and the first.
fn non_finite(texels: &[u8], width: u32) -> Option<RenderError> {
    let rgb = |px: &[u8]| {
        let f: &[f32] = bytemuck::cast_slice(px);
        [f[0], f[1], f[2]]
    };
    let mut bad = texels
        .chunks_exact(16)
        .enumerate()
        .filter(|(_, px)| rgb(px).iter().any(|c| !c.is_finite()));
    let (first, px) = bad.next()?;
    Some(RenderError::NonFinite {
        count: 1 + bad.count(),
        x: first as u32 % width,
        y: first as u32 / width,
        value: rgb(px),
    })
}

/// What a frame ends in.
enum Output {
    /// The linear colours, read back exactly.
    Linear,
    /// 8-bit codes from the encode pass with this encoding.
    Display(String),
}

impl Renderer {
    /// The texture images on the device: how many, and their bytes (every
    /// mip level included).
    pub fn texture_memory(&self) -> (usize, u64) {
        self.textures.memory()
    }

    /// The device back, for a renderer of another project (`glaze watch`
    /// renders each round's project on the same device).
    pub fn into_gpu(self) -> Gpu {
        self.materials.into_gpu()
    }

    /// The variants, layouts and pipelines the renderer draws with.
    pub fn materials(&self) -> &Materials {
        &self.materials
    }

    /// The same, to prewarm from a build or resolve handles.
    pub fn materials_mut(&mut self) -> &mut Materials {
        &mut self.materials
    }

    /// The device it draws on.
    pub fn gpu(&self) -> &Gpu {
        &self.materials.gpu
    }

    pub(crate) fn project(&self) -> &Arc<Project> {
        self.materials.project()
    }

    /// A renderer of `project` (by value, or an `Arc` shared with the
    /// caller).
    pub fn new(gpu: Gpu, project: impl Into<Arc<Project>>) -> Self {
        Self::with_options(gpu, project, MaterialsOptions::default())
    }

    /// A renderer whose variants hoist material-rate nodes or not.
    pub fn with_hoist(gpu: Gpu, project: impl Into<Arc<Project>>, hoist: bool) -> Self {
        Self::with_options(
            gpu,
            project,
            MaterialsOptions {
                hoist,
                ..Default::default()
            },
        )
    }

    pub fn with_options(
        gpu: Gpu,
        project: impl Into<Arc<Project>>,
        options: MaterialsOptions,
    ) -> Self {
        let target = PipelineState::opaque(1).target(&gpu);
        Self {
            materials: Materials::with_options(gpu, project, options).with_eager_target(target),
            meshes: meshes::Meshes::default(),
            textures: textures::Textures::default(),
            drawn: Mutex::new(None),
            draw_counts: DrawCounts::default(),
            encoders: BTreeMap::new(),
            pipelines: Mutex::new(HashMap::new()),
            passes: Mutex::new(HashMap::new()),
            shadow_pipeline: std::sync::OnceLock::new(),
            shadow_maps: Mutex::new(None),
            graph: Mutex::new(None),
        }
    }

    /// The pipelines and passes this renderer has made: a scene that asks
    /// for no antialiasing makes none beyond its variants' own.
    pub fn resources(&self) -> Resources {
        let mut by_samples = BTreeMap::new();
        let opaque = self
            .materials
            .cache()
            .iter()
            .filter(|(_, v)| v.pipeline.is_some())
            .count();
        if opaque > 0 {
            by_samples.insert(1, opaque);
        }
        let pipelines = self.pipelines.lock().expect("not poisoned");
        let mut blended = 0;
        for (_, state) in pipelines.keys() {
            *by_samples.entry(state.samples).or_insert(0) += 1;
            if state.blend != pipeline::BlendMode::Replace
                || state.target != pipeline::ColorTarget::Frame
                || !state.depth_write
                || state.alpha_to_coverage
            {
                blended += 1;
            }
        }
        let passes = self.passes.lock().expect("not poisoned");
        let mut aa: Vec<&'static str> = Vec::new();
        let mut composite: Vec<&'static str> = Vec::new();
        for k in passes.keys() {
            match k.kind {
                fullscreen::PassKind::Aa(p) => aa.push(p.name()),
                fullscreen::PassKind::Composite(p) => composite.push(p.name()),
            }
        }
        for v in [&mut aa, &mut composite] {
            v.sort();
            v.dedup();
        }
        Resources {
            pipelines_by_samples: by_samples,
            blended_pipelines: blended,
            antialias_passes: aa,
            composite_passes: composite,
            encode_passes: self.encoders.keys().cloned().collect(),
            hoisted_sets: self.materials.hoisted_sets(),
            meshes: self.meshes.len(),
            draws_built: self
                .draw_counts
                .built
                .load(std::sync::atomic::Ordering::Relaxed),
            draws_reused: self
                .draw_counts
                .reused
                .load(std::sync::atomic::Ordering::Relaxed),
        }
    }

    /// The pipeline of variant `key` in `state`, made on first use.
    pub(crate) fn pipeline_for(
        &self,
        key: VariantKey,
        state: PipelineState,
    ) -> Result<wgpu::RenderPipeline, RenderError> {
        let v = self
            .materials
            .variant_by_key(&key)
            .expect("compiled before it is drawn");
        if state == PipelineState::opaque(1)
            && let Some(p) = &v.pipeline
        {
            return Ok(p.clone());
        }
        if let Some(p) = self
            .pipelines
            .lock()
            .expect("not poisoned")
            .get(&(key, state))
        {
            return Ok(p.clone());
        }
        let p = self
            .materials
            .create_pipeline(&key, &state.target(self.gpu()))?;
        self.pipelines
            .lock()
            .expect("not poisoned")
            .insert((key, state), p.clone());
        Ok(p)
    }

    /// A full-screen pass, made on first use.
    pub(crate) fn fullscreen(&self, key: FullScreenKey) -> Result<Arc<FullScreen>, RenderError> {
        if let Some(p) = self.passes.lock().expect("not poisoned").get(&key) {
            return Ok(p.clone());
        }
        let p = Arc::new(FullScreen::new(self.gpu(), key)?);
        self.passes
            .lock()
            .expect("not poisoned")
            .insert(key, p.clone());
        Ok(p)
    }

    /// Renders a scene and reads it back as linear RGB.
    pub fn render(&mut self, scene: &Scene) -> Result<(LinearImage, FrameReport), RenderError> {
        let (w, h) = (scene.output.width, scene.output.height);
        let (texels, report) = self.draw(scene, Output::Linear)?;
        let pixels: Vec<[f32; 3]> = texels
            .chunks_exact(16)
            .map(|px| {
                // Float and bit-cast targets hold the same bytes.
                let f: &[f32] = bytemuck::cast_slice(px);
                [f[0], f[1], f[2]]
            })
            .collect();
        // Never hand back NaN or infinity as if it were an image.
        if let Some(e) = non_finite(&texels, w) {
            return Err(e);
        }
        Ok((
            LinearImage {
                width: w,
                height: h,
                pixels,
            },
            report,
        ))
    }

    /// Renders a scene for display: the frame's linear colours through the
    /// scene's encoding on the GPU (the final pass), read back as 8-bit
    /// codes. In the encoded workflow the light terms were encoded in the
    /// material already, and the final pass only clamps.
    pub fn render_display(
        &mut self,
        scene: &Scene,
    ) -> Result<(DisplayImage, FrameReport), RenderError> {
        let (w, h) = (scene.output.width, scene.output.height);
        let encoding = match scene.output.workflow {
            glaze_scene::Workflow::Linear => scene.output.encoding.clone(),
            glaze_scene::Workflow::Encoded => "linear".to_string(),
        };
        let (texels, report) = self.draw(scene, Output::Display(encoding))?;
        let codes = texels.chunks_exact(4).map(|c| [c[0], c[1], c[2]]).collect();
        Ok((
            DisplayImage {
                width: w,
                height: h,
                codes,
            },
            report,
        ))
    }
}
