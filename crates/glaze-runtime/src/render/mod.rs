//! Rendering a scene: the variants its objects need (and nothing else),
//! their uniforms filled from the layouts naga gave, render passes into
//! an `Rgba32Float` target (f32 bits in `Rgba32Uint` on GL), read back as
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
//! - `layouts`: bind group and pipeline layouts per variant interface;
//! - `pipeline`: a variant's module and render pipelines per sample count;
//! - `frame`: the camera and light buffers of a frame;
//! - `readback`: the copy to the CPU and the passes' timestamps;
//! - `encode`: the display encoding pass;
//! - `hoist`, `prewarm`: material-rate values and offline builds.

use std::collections::{BTreeMap, HashMap};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use glaze_compile::{
    Count, Describe, KeySpace, LightBindingRecord, LightKey, LightLayout, Project, Specialization,
    VariantKey,
};
use glaze_graph::FragmentOutput;
use glaze_scene::Scene;

use crate::{DisplayImage, Gpu, LinearImage, MissRecord, RuntimeError, VariantCache};

mod antialias;
mod draw;
mod draws;
mod encode;
mod frame;
mod fullscreen;
mod hoist;
mod hoisted;
pub use hoisted::HOISTED_CAPACITY;
mod layouts;
mod pipeline;
mod prepare;
mod prewarm;
mod readback;
mod record;
mod report;
mod scene;
mod shadow;
mod targets;
mod transparency;

pub use frame::RuntimeBinding;
use fullscreen::{FullScreen, FullScreenKey};
use layouts::LayoutCache;
pub use layouts::Shape;
use pipeline::{BITS_FORMAT, DEPTH_FORMAT, FLOAT_FORMAT, PipelineState};
use readback::Readback;
use report::DrawCounts;
pub use report::{FrameReport, Resources};
pub use targets::TargetRecord;

/// A variant ready to draw.
pub struct GpuVariant {
    pub material: String,
    pub description: String,
    /// The opaque one-sample pipeline of an opaque variant; every other
    /// (sample count, target, blending) is made from `module` when a
    /// frame first needs it.
    pub pipeline: Option<wgpu::RenderPipeline>,
    pub module: wgpu::ShaderModule,
    /// `(name, offset, size)` per `MaterialParams` member, and its size.
    pub params: Vec<(String, u32, u32)>,
    pub params_size: u32,
    pub light_layouts: Vec<LightLayout>,
    /// How each light kind is bound.
    pub bindings: Vec<RuntimeBinding>,
    /// What the variant declares: the key of its layouts.
    pub shape: Shape,
    /// Light sums looping over the lights.
    pub light_sums: u32,
    pub compile_time: Duration,
    /// The compute pipeline of the material-rate nodes, and the size of
    /// the `Hoisted` struct it writes.
    pub hoist: Option<(wgpu::ComputePipeline, u32)>,
}

/// How a renderer builds the variants it misses.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct RendererOptions {
    /// Hoist material-rate nodes (`false`: `--no-hoist`).
    pub hoist: bool,
    /// Which light counts are compile-time constants.
    pub specialize: Specialization,
    /// Hoisted value sets kept (least recently used out past it).
    pub hoisted_capacity: usize,
}

impl Default for RendererOptions {
    fn default() -> Self {
        Self {
            hoist: true,
            specialize: Specialization::default(),
            hoisted_capacity: hoisted::HOISTED_CAPACITY,
        }
    }
}

/// What a compiled or loaded variant brings, before it has a pipeline.
struct VariantSource<'a> {
    material: &'a str,
    describe: String,
    wgsl: &'a str,
    hoist: Option<(&'a str, u32)>,
    params: Vec<(String, u32, u32)>,
    params_size: u32,
    light_layouts: Vec<LightLayout>,
    bindings: &'a [LightBindingRecord],
    light_sums: u32,
    output: FragmentOutput,
    shadows: bool,
}

/// Draws scenes of one project, caching variants across frames.
pub struct Renderer<'p> {
    pub gpu: Gpu,
    project: &'p Project,
    keys: KeySpace,
    cache: VariantCache<GpuVariant>,
    layouts: LayoutCache,
    options: RendererOptions,
    /// Hoisted values by variant and parameter bytes: evaluated when the
    /// parameters change, reused on every other frame.
    hoisted: hoisted::HoistedValues,
    /// Built-in meshes, uploaded once.
    meshes: draws::Meshes,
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
}

/// The form each object of a scene draws its variant in (`glaze build
/// --scene` compiles those): opaque, or its transparency method's.
pub fn fragment_outputs(scene: &Scene) -> Vec<FragmentOutput> {
    let comp = transparency::Compositing::of(scene);
    (0..scene.objects.len())
        .map(|i| comp.form(scene, i))
        .collect()
}

/// What a frame ends in.
enum Output {
    /// The linear colours, read back exactly.
    Linear,
    /// 8-bit codes from the encode pass with this encoding.
    Display(String),
}

impl<'p> Renderer<'p> {
    /// The device back, for a renderer of another project (`glaze watch`
    /// renders each round's project on the same device).
    pub fn into_gpu(self) -> Gpu {
        self.gpu
    }

    pub fn new(gpu: Gpu, project: &'p Project) -> Self {
        Self::with_options(gpu, project, RendererOptions::default())
    }

    /// A renderer whose variants hoist material-rate nodes or not.
    pub fn with_hoist(gpu: Gpu, project: &'p Project, hoist: bool) -> Self {
        Self::with_options(
            gpu,
            project,
            RendererOptions {
                hoist,
                ..Default::default()
            },
        )
    }

    pub fn with_options(gpu: Gpu, project: &'p Project, options: RendererOptions) -> Self {
        Self {
            gpu,
            project,
            keys: KeySpace::new(project, options.specialize),
            cache: VariantCache::default(),
            layouts: LayoutCache::default(),
            options,
            hoisted: hoisted::HoistedValues::new(options.hoisted_capacity),
            meshes: draws::Meshes::default(),
            drawn: Mutex::new(None),
            draw_counts: DrawCounts::default(),
            encoders: BTreeMap::new(),
            pipelines: Mutex::new(HashMap::new()),
            passes: Mutex::new(HashMap::new()),
            shadow_pipeline: std::sync::OnceLock::new(),
            shadow_maps: Mutex::new(None),
        }
    }

    /// The pipelines and passes this renderer has made: a scene that asks
    /// for no antialiasing makes none beyond its variants' own.
    pub fn resources(&self) -> Resources {
        let mut by_samples = BTreeMap::new();
        let opaque = self
            .cache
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
            hoisted_sets: self.hoisted.len(),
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
    pub(super) fn pipeline_for(
        &self,
        key: VariantKey,
        state: PipelineState,
    ) -> Result<wgpu::RenderPipeline, RuntimeError> {
        let v = self.cache.peek(&key).expect("compiled before it is drawn");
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
        let layouts = self.layouts.peek(&v.shape).expect("made with the variant");
        let p = pipeline::create(
            &self.gpu,
            layouts,
            &v.module,
            state,
            &v.material,
            &v.description,
        )?;
        self.pipelines
            .lock()
            .expect("not poisoned")
            .insert((key, state), p.clone());
        Ok(p)
    }

    /// A full-screen pass, made on first use.
    pub(super) fn fullscreen(&self, key: FullScreenKey) -> Result<Arc<FullScreen>, RuntimeError> {
        if let Some(p) = self.passes.lock().expect("not poisoned").get(&key) {
            return Ok(p.clone());
        }
        let p = Arc::new(FullScreen::new(&self.gpu, key)?);
        self.passes
            .lock()
            .expect("not poisoned")
            .insert(key, p.clone());
        Ok(p)
    }

    pub fn cache(&self) -> &VariantCache<GpuVariant> {
        &self.cache
    }

    /// The key space this renderer computes keys in.
    pub fn keys(&self) -> &KeySpace {
        &self.keys
    }

    /// The lights part of a material's keys for a frame's `(slot,
    /// count)` pairs.
    pub fn light_key(
        &self,
        material: u32,
        counts: &[(usize, u32)],
    ) -> Result<LightKey, RuntimeError> {
        self.keys
            .lights(&self.project.library, material, counts)
            .map_err(|e| RuntimeError::Scene(e.to_string()))
    }

    /// The key of a material's variant by name, for feature value indices
    /// and a frame's `(slot, count)` pairs.
    pub fn key(
        &self,
        material: &str,
        features: &[usize],
        counts: &[(usize, u32)],
    ) -> Result<VariantKey, RuntimeError> {
        let index = self.material_index(material)?;
        let lights = self.light_key(index, counts)?;
        Ok(self.keys.key(index, features, lights))
    }

    fn material_index(&self, material: &str) -> Result<u32, RuntimeError> {
        self.keys
            .index(material)
            .ok_or_else(|| RuntimeError::Scene(format!("unknown material `{material}`")))
    }

    fn describe(
        &self,
        material: &str,
        features: &[usize],
        lights: &[(usize, Count)],
        output: FragmentOutput,
    ) -> String {
        match self.project.materials.get(material) {
            Some(m) => Describe {
                material: m,
                library: &self.project.library,
                features,
                lights,
                output,
            }
            .to_string(),
            None => material.to_string(),
        }
    }

    /// The variant of a material (by index) for feature value indices and
    /// the lights part of its key; on a miss it is compiled in-process
    /// and the miss is logged. Returns whether it was compiled now.
    pub fn variant(
        &mut self,
        material: u32,
        features: &[usize],
        lights: LightKey,
    ) -> Result<(VariantKey, bool), RuntimeError> {
        self.variant_in(material, features, lights, None)
    }

    /// As `variant`, in the encoded workflow with `encoded`'s encoding
    /// when it is given.
    pub fn variant_in(
        &mut self,
        material: u32,
        features: &[usize],
        lights: LightKey,
        encoded: Option<&str>,
    ) -> Result<(VariantKey, bool), RuntimeError> {
        self.variant_for(material, features, lights, encoded, FragmentOutput::Opaque)
    }

    /// As `variant_in`, its fragment writing `output` (blended alpha, a
    /// transparency method's form).
    pub fn variant_for(
        &mut self,
        material: u32,
        features: &[usize],
        lights: LightKey,
        encoded: Option<&str>,
        output: FragmentOutput,
    ) -> Result<(VariantKey, bool), RuntimeError> {
        let workflow = match encoded {
            None => 0,
            Some(e) => {
                // library.toml holds fewer than MAX_WORKFLOWS encodings.
                self.project
                    .library
                    .encoding(e)
                    .ok_or_else(|| RuntimeError::Scene(format!("unknown encoding `{e}`")))?
                    .0 as u16
                    + 1
            }
        };
        let key = self
            .keys
            .key(material, features, lights)
            .with_workflow(workflow)
            .with_output(output.index());
        if self.cache.lookup(&key).is_some() {
            return Ok((key, false));
        }
        let name = self
            .keys
            .name(material)
            .ok_or_else(|| RuntimeError::Scene(format!("no material has index {material}")))?
            .to_string();
        let light_list: Vec<(usize, Count)> = lights.iter().collect();
        let describe = self.describe(&name, features, &light_list, output);
        let start = Instant::now();
        let compiled = glaze_compile::compile_variant(
            self.project,
            &name,
            features,
            &light_list,
            &glaze_compile::VariantOptions {
                hoist: self.options.hoist,
                encoded: encoded.map(str::to_string),
                output,
            },
        )
        .map_err(|d| RuntimeError::Compile {
            material: name.clone(),
            variant: describe.clone(),
            message: self.project.sources.render(&d),
        })?;
        let (params, params_size) = compiled.param_layout();
        let source = VariantSource {
            material: &name,
            describe,
            wgsl: &compiled.wgsl,
            hoist: match (&compiled.hoist_wgsl, &compiled.record.hoist) {
                (Some(w), Some(r)) => Some((w.as_str(), r.size)),
                _ => None,
            },
            params: params.to_vec(),
            params_size,
            light_layouts: compiled.light_layouts.clone(),
            bindings: &compiled.record.light_bindings,
            light_sums: compiled.record.light_sums,
            output,
            shadows: compiled.record.shadows,
        };
        let variant = self.make_variant(source, start)?;
        self.cache.record_miss(MissRecord {
            material: name,
            workflow: compiled.record.workflow.clone(),
            output: compiled.record.output.clone(),
            features: compiled.record.features.clone(),
            lights: compiled.record.light_configs.clone(),
        });
        let stats = self.cache.stats_mut();
        stats.compiled += 1;
        stats.compile_time += variant.compile_time;
        self.cache.insert(key, variant);
        Ok((key, true))
    }

    /// Pipelines for a variant's WGSL (compiled now or loaded).
    fn make_variant(
        &mut self,
        s: VariantSource<'_>,
        start: Instant,
    ) -> Result<GpuVariant, RuntimeError> {
        let lib = &self.project.library;
        let mut bindings = Vec::with_capacity(s.bindings.len());
        for b in s.bindings {
            let kind = lib.light(&b.kind).map(|(k, _)| k);
            let slots: Option<Vec<usize>> = b
                .configs
                .iter()
                .map(|c| lib.config(c).map(|(s, _)| s))
                .collect();
            let (Some(kind), Some(slots)) = (kind, slots) else {
                return Err(RuntimeError::Scene(format!(
                    "variant `{}` binds light kind `{}` with configurations {:?} that this project's library.toml does not have",
                    s.describe, b.kind, b.configs
                )));
            };
            bindings.push(RuntimeBinding {
                kind,
                binding: b.binding,
                dynamic: b.dynamic,
                slots,
                lights_offset: b.lights_offset,
            });
        }
        let shape = Shape::new(
            s.bindings,
            s.params_size > 0,
            s.hoist.is_some(),
            s.output,
            s.shadows,
        );
        if bindings.iter().any(|b| b.dynamic) {
            let l = &self.gpu.limits;
            if l.max_storage_buffers_per_shader_stage == 0 {
                return Err(RuntimeError::Limit {
                    what: format!(
                        "`{}` reads its lights from a storage buffer, and this device has none in the vertex and fragment stages",
                        s.describe
                    ),
                    needed: 1,
                    name: "max_storage_buffers_per_shader_stage",
                    limit: 0,
                });
            }
        }
        let layouts = self.layouts.get(&self.gpu.device, &shape);
        let module = pipeline::module(&self.gpu, s.material, s.wgsl, &s.describe)?;
        // The one pipeline every opaque variant needs is made now (a
        // prewarm compiles it); the rest as frames ask for them.
        let pipeline = match s.output {
            FragmentOutput::Opaque => Some(pipeline::create(
                &self.gpu,
                layouts,
                &module,
                PipelineState::opaque(1),
                s.material,
                &s.describe,
            )?),
            _ => None,
        };
        let hoist = match s.hoist {
            Some((w, size)) => Some((
                self.create_hoist_pipeline(s.material, w, &s.describe)?,
                size,
            )),
            None => None,
        };
        Ok(GpuVariant {
            material: s.material.to_string(),
            description: s.describe,
            pipeline,
            module,
            params: s.params,
            params_size: s.params_size,
            light_layouts: s.light_layouts,
            bindings,
            shape,
            light_sums: s.light_sums,
            compile_time: start.elapsed(),
            hoist,
        })
    }

    /// Renders a scene and reads it back as linear RGB.
    pub fn render(&mut self, scene: &Scene) -> Result<(LinearImage, FrameReport), RuntimeError> {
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
        let bad: Vec<usize> = pixels
            .iter()
            .enumerate()
            .filter(|(_, p)| p.iter().any(|c| !c.is_finite()))
            .map(|(i, _)| i)
            .collect();
        if let Some(&first) = bad.first() {
            return Err(RuntimeError::NonFinite {
                count: bad.len(),
                x: first as u32 % w,
                y: first as u32 / w,
                value: pixels[first],
            });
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
    ) -> Result<(DisplayImage, FrameReport), RuntimeError> {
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
