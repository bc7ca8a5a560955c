//! The variants of one project on one device: compiled (or loaded from an
//! offline build) on a miss, cached by [`VariantKey`], with their shader
//! modules, bind group layouts, hoisted material values and render
//! pipelines per target. [`Renderer`](crate::Renderer) draws scenes
//! through it; an engine uses it directly (`embed`): its own device,
//! its own targets, variants named by typed handles.
//!
//! - `embed`: handles, targets and the per-frame pipeline lookup;
//! - `writers`: the bytes of parameters, frame, object and light buffers;
//! - `layouts`: bind group and pipeline layouts per variant interface;
//! - `pipeline`: a variant's module and its pipeline for a target;
//! - `hoist`, `hoisted`: material-rate values, once per parameter change;
//! - `prewarm`: loading an offline build.

use std::collections::HashMap;
use std::time::{Duration, Instant};

use glaze_compile::{
    Count, Describe, KeySpace, LightBindingRecord, LightKey, LightLayout, Project, Specialization,
    VariantKey,
};
use glaze_graph::FragmentOutput;

use crate::{Gpu, MissRecord, RuntimeError, VariantCache};

pub(crate) mod embed;
mod hoist;
pub(crate) mod hoisted;
pub(crate) mod layouts;
pub(crate) mod pipeline;
mod prewarm;
mod worker;
pub(crate) mod writers;

use worker::Worker;

pub use embed::{
    BindGroupLayouts, Depth, EmbedError, MaterialHandle, TargetDesc, TargetHandle, VariantHandle,
};
use layouts::LayoutCache;
pub use layouts::Shape;
pub use writers::{
    FRAME_SIZE, FrameUniform, LightBlock, OBJECT_SIZE, ObjectUniform, ParamsWriter,
    VERTEX_ATTRIBUTES, VERTEX_STRIDE,
};

/// How a variant binds one light kind (a manifest's `light_bindings`,
/// with slots instead of labels).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct RuntimeBinding {
    pub kind: usize,
    pub binding: u32,
    pub dynamic: bool,
    /// Configuration slots, in the order of the lights and the counts.
    pub slots: Vec<usize>,
    pub lights_offset: u32,
}

/// A variant ready to draw.
pub struct GpuVariant {
    pub material: String,
    pub description: String,
    /// The renderer's opaque one-sample pipeline of an opaque variant
    /// (`None` for an embedder, whose targets are its own); every other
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

/// How the variants a lookup misses are built.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct RendererOptions {
    /// Hoist material-rate nodes (`false`: `--no-hoist`).
    pub hoist: bool,
    /// Which light counts are compile-time constants.
    pub specialize: Specialization,
    /// Hoisted value sets kept (least recently used out past it).
    pub hoisted_capacity: usize,
    /// Serve a missing exact variant by its dynamic one while the exact
    /// one compiles on a worker thread (`variant_served`).
    pub fallback: bool,
}

impl Default for RendererOptions {
    fn default() -> Self {
        Self {
            hoist: true,
            specialize: Specialization::default(),
            hoisted_capacity: hoisted::HOISTED_CAPACITY,
            fallback: false,
        }
    }
}

/// What a compiled or loaded variant brings, before it has a pipeline.
pub(crate) struct VariantSource<'a> {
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

/// The variants of one project on one device, and everything made from
/// them: modules, layouts, hoisted values, pipelines per target.
pub struct Materials<'p> {
    pub gpu: Gpu,
    pub(crate) project: &'p Project,
    pub(crate) keys: KeySpace,
    pub(crate) cache: VariantCache<GpuVariant>,
    pub(crate) layouts: LayoutCache,
    pub(crate) options: RendererOptions,
    /// Hoisted values by variant and parameter bytes: evaluated when the
    /// parameters change, reused on every other frame.
    pub(crate) hoisted: hoisted::HoistedValues,
    /// The target (and fragment entry) of the pipeline made with each
    /// opaque variant: the renderer's own frame; `None` for an embedder.
    frame_target: Option<(TargetDesc, &'static str)>,
    /// This instance's number: handles carry it, so a handle of other
    /// materials is an error, never another variant.
    pub(crate) id: u32,
    /// An embedder's targets and variants, by handle index.
    pub(crate) targets: Vec<TargetDesc>,
    pub(crate) handles: Vec<VariantKey>,
    pub(crate) handle_of: HashMap<VariantKey, u32, rustc_hash::FxBuildHasher>,
    /// Pipelines by variant handle, then target handle: the per-frame
    /// lookup is two indexings.
    pub(crate) table: Vec<Vec<Option<wgpu::RenderPipeline>>>,
    /// Compiles exact variants while their dynamic ones are drawn;
    /// started by the first fallback.
    worker: Option<Worker>,
    /// Variants the worker could not make: compiled on the caller's
    /// thread when asked for again, so their error is returned there.
    worker_failed: rustc_hash::FxHashSet<VariantKey>,
    /// The miss records of dynamic variants compiled ahead of need, kept
    /// until a frame draws with one (then it is a miss the run had).
    unlogged: HashMap<VariantKey, MissRecord, rustc_hash::FxBuildHasher>,
}

/// A compiled variant's identity, for `insert_compiled`; `log`: record
/// it as a miss now.
struct Made {
    key: VariantKey,
    name: String,
    describe: String,
    output: FragmentOutput,
    log: bool,
}

/// How `variant_served` served a variant.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Served {
    Cached,
    /// Compiled now, on the caller's thread.
    Compiled,
    /// The dynamic variant, while the exact one (described) compiles on
    /// the worker.
    Fallback {
        exact: String,
    },
}

/// Numbers for `Materials::id`.
static NEXT_ID: std::sync::atomic::AtomicU32 = std::sync::atomic::AtomicU32::new(1);

impl<'p> Materials<'p> {
    /// The variants of `project` on `gpu` (the engine's device, through
    /// [`Gpu::from_device`], or glaze's own headless one).
    pub fn new(gpu: Gpu, project: &'p Project) -> Self {
        Self::with_options(gpu, project, RendererOptions::default())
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
            frame_target: None,
            id: NEXT_ID.fetch_add(1, std::sync::atomic::Ordering::Relaxed),
            targets: Vec::new(),
            handles: Vec::new(),
            handle_of: HashMap::default(),
            table: Vec::new(),
            worker: None,
            worker_failed: Default::default(),
            unlogged: HashMap::default(),
        }
    }

    /// The renderer's: each opaque variant gets its pipeline for this
    /// target when it is compiled (a prewarm makes them all).
    pub(crate) fn with_frame_target(mut self, target: TargetDesc, entry: &'static str) -> Self {
        self.frame_target = Some((target, entry));
        self
    }

    /// The project the variants are of.
    pub fn project(&self) -> &'p Project {
        self.project
    }

    /// The device back.
    pub fn into_gpu(self) -> Gpu {
        self.gpu
    }

    pub fn cache(&self) -> &VariantCache<GpuVariant> {
        &self.cache
    }

    /// The key space keys are computed in.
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

    pub(crate) fn material_index(&self, material: &str) -> Result<u32, RuntimeError> {
        self.keys
            .index(material)
            .ok_or_else(|| RuntimeError::Scene(format!("unknown material `{material}`")))
    }

    pub(crate) fn describe(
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
        let (key, hit) = self.look_up(material, features, lights, encoded, output)?;
        if hit {
            return Ok((key, false));
        }
        let job = self.job(key, material, features, lights, encoded, output)?;
        let start = Instant::now();
        let compiled = glaze_compile::compile_variant(
            self.project,
            &job.material,
            &job.features,
            &job.lights,
            &job.options,
        )
        .map_err(|d| RuntimeError::Compile {
            material: job.material.clone(),
            variant: job.describe.clone(),
            message: self.project.sources.render(&d),
        })?;
        let made = Made {
            key,
            name: job.material,
            describe: job.describe,
            output,
            log: true,
        };
        self.insert_compiled(made, &compiled, start)?;
        Ok((key, true))
    }

    /// As `variant_for`; with `RendererOptions::fallback`, a miss of a
    /// variant with exact light counts is served at once by the dynamic
    /// variant of the same material, features and configurations when
    /// that is cached, while the exact one compiles on the worker (a later
    /// call after `poll_compiled` finds it). When the dynamic variant is
    /// missing too, the exact one is compiled now — compiling the dynamic
    /// one instead would cost as much, and measured more — and the dynamic
    /// one is compiled on the worker, ready for the next light count.
    pub fn variant_served(
        &mut self,
        material: u32,
        features: &[usize],
        lights: LightKey,
        encoded: Option<&str>,
        output: FragmentOutput,
    ) -> Result<(VariantKey, Served), RuntimeError> {
        let (key, hit) = self.look_up(material, features, lights, encoded, output)?;
        if hit {
            return Ok((key, Served::Cached));
        }
        let exact = lights.iter().any(|(_, c)| c != Count::Dynamic);
        if !(self.options.fallback && exact) || self.worker_failed.contains(&key) {
            return self
                .variant_for(material, features, lights, encoded, output)
                .map(|(k, _)| (k, Served::Compiled));
        }
        let dynamic = LightKey::new(lights.iter().map(|(s, _)| (s, Count::Dynamic)))
            .expect("the same slots as a valid key");
        let fallback = self.full_key(material, features, dynamic, encoded, output)?;
        // A dynamic variant the worker could not make (a device without
        // storage buffers in the fragment stage): no fallback.
        let ready = self.cache.peek(&fallback).is_some();
        if !ready && self.worker_failed.contains(&fallback) {
            return self
                .variant_for(material, features, lights, encoded, output)
                .map(|(k, _)| (k, Served::Compiled));
        }
        let background = if ready {
            self.job(key, material, features, lights, encoded, output)?
        } else {
            worker::Job {
                speculative: true,
                ..self.job(fallback, material, features, dynamic, encoded, output)?
            }
        };
        let exact_describe = self
            .job(key, material, features, lights, encoded, output)?
            .describe;
        let project = self.project;
        self.worker
            .get_or_insert_with(|| Worker::start(project))
            .submit(background);
        if ready {
            self.cache.lookup(&fallback);
            if let Some(miss) = self.unlogged.remove(&fallback) {
                self.cache.record_miss(miss);
            }
            return Ok((
                fallback,
                Served::Fallback {
                    exact: exact_describe,
                },
            ));
        }
        self.variant_for(material, features, lights, encoded, output)
            .map(|(k, _)| (k, Served::Compiled))
    }

    /// Exact variants the worker finished, made and cached: the next
    /// lookup finds them. Returns their descriptions.
    ///
    /// A variant the worker could not make is not an error here: its key
    /// is remembered, and the next request of it compiles on the caller's
    /// thread, where its error is returned.
    pub fn poll_compiled(&mut self) -> Result<Vec<String>, RuntimeError> {
        let done = match &mut self.worker {
            Some(w) => w.finished(),
            None => return Ok(Vec::new()),
        };
        Ok(done.into_iter().filter_map(|d| self.take_done(d)).collect())
    }

    /// Waits for every variant the worker has, and caches them.
    pub fn wait_compiled(&mut self) -> Result<Vec<String>, RuntimeError> {
        let mut out = Vec::new();
        while let Some(d) = self.worker.as_mut().and_then(Worker::wait_one) {
            out.extend(self.take_done(d));
        }
        Ok(out)
    }

    /// Exact variants still compiling on the worker.
    pub fn compiling(&self) -> usize {
        self.worker.as_ref().map_or(0, Worker::pending)
    }

    fn take_done(&mut self, d: worker::Done) -> Option<String> {
        let key = d.key;
        let describe = d.describe.clone();
        let start = Instant::now() - d.time;
        let made = d.result.ok().and_then(|compiled| {
            // A dynamic variant compiled ahead of need is logged as a
            // miss only once a frame draws with it.
            let made = Made {
                key,
                name: d.material,
                describe: d.describe,
                output: d.output,
                log: !d.speculative,
            };
            self.insert_compiled(made, &compiled, start).ok()
        });
        if made.is_none() {
            self.worker_failed.insert(key);
        }
        made.map(|()| describe)
    }

    /// A variant's key, and whether the cache has it (counted as a hit or
    /// a miss).
    fn look_up(
        &mut self,
        material: u32,
        features: &[usize],
        lights: LightKey,
        encoded: Option<&str>,
        output: FragmentOutput,
    ) -> Result<(VariantKey, bool), RuntimeError> {
        let key = self.full_key(material, features, lights, encoded, output)?;
        let hit = self.cache.lookup(&key).is_some();
        Ok((key, hit))
    }

    /// The cache key of a variant: the material's key space, the workflow
    /// and the fragment output form.
    fn full_key(
        &self,
        material: u32,
        features: &[usize],
        lights: LightKey,
        encoded: Option<&str>,
        output: FragmentOutput,
    ) -> Result<VariantKey, RuntimeError> {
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
        Ok(self
            .keys
            .key(material, features, lights)
            .with_workflow(workflow)
            .with_output(output.index()))
    }

    /// What compiling one variant takes.
    fn job(
        &self,
        key: VariantKey,
        material: u32,
        features: &[usize],
        lights: LightKey,
        encoded: Option<&str>,
        output: FragmentOutput,
    ) -> Result<worker::Job, RuntimeError> {
        let name = self
            .keys
            .name(material)
            .ok_or_else(|| RuntimeError::Scene(format!("no material has index {material}")))?
            .to_string();
        let light_list: Vec<(usize, Count)> = lights.iter().collect();
        let describe = self.describe(&name, features, &light_list, output);
        Ok(worker::Job {
            speculative: false,
            key,
            material: name,
            describe,
            features: features.to_vec(),
            lights: light_list,
            options: glaze_compile::VariantOptions {
                hoist: self.options.hoist,
                encoded: encoded.map(str::to_string),
                output,
            },
        })
    }

    /// A compiled variant made (module, pipelines) and cached, its miss
    /// logged.
    fn insert_compiled(
        &mut self,
        made: Made,
        compiled: &glaze_compile::CompiledVariant,
        start: Instant,
    ) -> Result<(), RuntimeError> {
        let Made {
            key,
            name,
            describe,
            output,
            log,
        } = made;
        let name = name.as_str();
        let (params, params_size) = compiled.param_layout();
        let source = VariantSource {
            material: name,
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
        let miss = MissRecord {
            material: name.to_string(),
            workflow: compiled.record.workflow.clone(),
            output: compiled.record.output.clone(),
            features: compiled.record.features.clone(),
            lights: compiled.record.light_configs.clone(),
        };
        if log {
            self.cache.record_miss(miss);
        } else {
            self.unlogged.insert(key, miss);
        }
        let stats = self.cache.stats_mut();
        stats.compiled += 1;
        stats.compile_time += variant.compile_time;
        self.cache.insert(key, variant);
        Ok(())
    }

    /// Pipelines for a variant's WGSL (compiled now or loaded).
    pub(crate) fn make_variant(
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
        let pipeline = match (&self.frame_target, s.output) {
            (Some((target, entry)), FragmentOutput::Opaque) => Some(pipeline::create(
                &self.gpu,
                layouts,
                &module,
                target,
                entry,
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
}
