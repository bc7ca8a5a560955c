//! The variants of one project on one device: compiled (or loaded from an
//! offline build) on a miss, cached by [`VariantKey`], with their shader
//! modules, bind group layouts, hoisted material values and render
//! pipelines per target. [`Renderer`](crate::Renderer) draws scenes
//! through it; an engine uses it directly (`embed`): its own device,
//! its own targets, variants named by typed handles.
//!
//! - `compile`: the compile path of a miss (key, naga, module, pipeline);
//! - `fallback`, `worker`: the dynamic fallback and its worker thread;
//! - `names`: names to handles, and `EmbedError`;
//! - `embed`: handles, targets and the per-frame pipeline lookup;
//! - `writers`: the bytes of parameters, frame, object and light buffers;
//! - `layouts`: bind group and pipeline layouts per variant interface;
//! - `pipeline`: a variant's module and its pipeline for a target;
//! - `hoist`, `hoisted`: material-rate values, once per parameter change;
//! - `prewarm`: loading an offline build.

use std::collections::HashMap;
use std::sync::Arc;
use std::time::Duration;

use glaze_compile::{
    Count, Describe, KeySpace, LightBindingRecord, LightKey, LightLayout, Project, Specialization,
    VariantKey, Workflow,
};
use glaze_graph::FragmentOutput;

use crate::{Gpu, MissRecord, RuntimeError, VariantCache};

mod compile;
mod embed;
mod fallback;
mod hoist;
pub(crate) mod hoisted;
mod layouts;
mod make;
mod names;
mod pipeline;
mod prewarm;
mod prime;
mod worker;
mod writers;

use worker::Worker;

pub use embed::{
    BindGroupLayouts, Depth, FragmentTarget, MaterialHandle, TargetDesc, TargetHandle,
    VariantHandle,
};
use layouts::LayoutCache;
pub use layouts::{Layouts, LightSlot, Shape};
pub(crate) use make::Make;
pub use names::EmbedError;
pub use pipeline::Entries;
pub use writers::{
    FRAME_SIZE, FrameUniform, INSTANCE_ATTRIBUTES, INSTANCE_STRIDE, LightBlock, OBJECT_SIZE,
    ObjectUniform, ParamsWriter, VERTEX_ATTRIBUTES, VERTEX_STRIDE, param_bytes, put_features,
    surface_attributes,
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
    /// An opaque variant's pipeline for the eager target
    /// (`Materials::with_eager_target`; `None` without one); every other
    /// target's is made from `module` when it is first asked for.
    pub pipeline: Option<wgpu::RenderPipeline>,
    pub module: wgpu::ShaderModule,
    /// The module's fragment entry points for each `FragmentTarget`.
    pub entries: pipeline::Entries,
    /// `(name, offset, size)` per `MaterialParams` member, and its size.
    pub params: Vec<(String, u32, u32)>,
    pub params_size: u32,
    pub light_layouts: Vec<LightLayout>,
    /// How each light kind is bound.
    pub bindings: Vec<RuntimeBinding>,
    /// What the variant declares: the key of its layouts.
    pub shape: Shape,
    /// The layouts of its shape (every variant of one shape shares them).
    pub layouts: Arc<Layouts>,
    /// The texture parameters it binds at group 1, by name.
    pub textures: Vec<glaze_compile::TextureBindingRecord>,
    /// Light sums looping over the lights.
    pub light_sums: u32,
    pub compile_time: Duration,
    /// The compute pipeline of the material-rate nodes, and the size of
    /// the `Hoisted` struct it writes.
    pub hoist: Option<(wgpu::ComputePipeline, u32)>,
}

/// How the variants a lookup misses are built.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct MaterialsOptions {
    /// Hoist material-rate nodes (`false`: `--no-hoist`).
    pub hoist: bool,
    /// Which light counts are compile-time constants.
    pub specialize: Specialization,
    /// Hoisted value sets kept (least recently used out past it).
    pub hoisted_capacity: usize,
    /// Serve a missing variant by its dynamic one or its ubershader while
    /// the exact one is made on a worker thread (`variant_served`).
    pub fallback: bool,
    /// Threads that make variants for the fallback (at least one).
    pub workers: usize,
    /// With the fallback, make the missing variant on the workers (it
    /// replaces its fallback when ready). `false` keeps drawing the
    /// fallback: for pricing the fallback itself (`glaze accuracy`'s
    /// `fallback` family).
    pub make_missing: bool,
}

impl Default for MaterialsOptions {
    fn default() -> Self {
        Self {
            hoist: true,
            specialize: Specialization::default(),
            hoisted_capacity: hoisted::HOISTED_CAPACITY,
            fallback: false,
            workers: default_workers(),
            make_missing: true,
        }
    }
}

/// One fewer than the machine's cores (the render thread keeps one), at
/// least one.
pub fn default_workers() -> usize {
    std::thread::available_parallelism().map_or(1, |n| n.get().saturating_sub(1).max(1))
}

/// What a compiled or loaded variant brings, before it has a pipeline.
pub(crate) struct VariantSource<'a> {
    material: &'a str,
    describe: String,
    wgsl: &'a str,
    /// naga's IR of `wgsl`, where the compiler kept it.
    ir: Option<Arc<naga::Module>>,
    hoist: Option<(&'a str, u32)>,
    params: Vec<(String, u32, u32)>,
    params_size: u32,
    light_layouts: Vec<LightLayout>,
    bindings: &'a [LightBindingRecord],
    light_sums: u32,
    output: FragmentOutput,
    shadows: bool,
    textures: &'a [glaze_compile::TextureBindingRecord],
    attributes: &'a [String],
}

/// The variants of one project on one device, and everything made from
/// them: modules, layouts, hoisted values, pipelines per target.
pub struct Materials {
    pub gpu: Gpu,
    /// Shared, so an engine keeps the project and its materials side by
    /// side in one struct, and the fallback worker needs no copy.
    pub(crate) project: Arc<Project>,
    pub(crate) keys: KeySpace,
    pub(crate) cache: VariantCache<GpuVariant>,
    /// Shared with the fallback workers: one shape, one set of layouts.
    pub(crate) layouts: Arc<std::sync::Mutex<LayoutCache>>,
    /// What the render thread (every call on `Materials`) has validated
    /// and made, apart from the workers' share.
    pub(crate) work: ThreadWork,
    pub(crate) options: MaterialsOptions,
    /// Hoisted values by variant and parameter bytes: evaluated when the
    /// parameters change, reused on every other frame.
    pub(crate) hoisted: hoisted::HoistedValues,
    /// The target of the pipeline made with each opaque variant
    /// (`with_eager_target`): a renderer's own frame.
    eager_target: Option<TargetDesc>,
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
    /// Cached ubershaders by family (`KeySpace::ubershader_family` with
    /// the workflow and output form): the fallback of last resort.
    families: HashMap<VariantKey, Vec<VariantKey>, rustc_hash::FxBuildHasher>,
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
    /// The material's ubershader (its feature values read at run time:
    /// write them with `put_features`), while the exact variant
    /// (described) compiles on the worker.
    Ubershader {
        exact: String,
    },
}

/// Shader work done on one thread: naga validations (a variant compiled
/// from its graph), shader modules and render pipelines made.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Work {
    pub validations: u64,
    pub modules: u64,
    pub pipelines: u64,
}

/// `Work` counted through `&self` (pipelines are made by `&self` calls).
#[derive(Debug, Default)]
pub(crate) struct ThreadWork {
    validations: std::sync::atomic::AtomicU64,
    modules: std::sync::atomic::AtomicU64,
    pipelines: std::sync::atomic::AtomicU64,
}

impl ThreadWork {
    fn bump(c: &std::sync::atomic::AtomicU64) {
        c.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    }

    pub(crate) fn count_validation(&self) {
        Self::bump(&self.validations);
    }

    /// A module, and its eager pipeline where it gets one.
    pub(crate) fn count_module(&self, with_pipeline: bool) {
        Self::bump(&self.modules);
        if with_pipeline {
            Self::bump(&self.pipelines);
        }
    }

    pub(crate) fn count_pipeline(&self) {
        Self::bump(&self.pipelines);
    }

    fn get(&self) -> Work {
        let r = |c: &std::sync::atomic::AtomicU64| c.load(std::sync::atomic::Ordering::Relaxed);
        Work {
            validations: r(&self.validations),
            modules: r(&self.modules),
            pipelines: r(&self.pipelines),
        }
    }
}

/// Numbers for `Materials::id`.
static NEXT_ID: std::sync::atomic::AtomicU32 = std::sync::atomic::AtomicU32::new(1);

impl Materials {
    /// The variants of `project` on `gpu` (the engine's device, through
    /// [`Gpu::from_device`], or glaze's own headless one). The project is
    /// shared: pass it by value, or an `Arc` the engine keeps a clone of.
    pub fn new(gpu: Gpu, project: impl Into<Arc<Project>>) -> Self {
        Self::with_options(gpu, project, MaterialsOptions::default())
    }

    pub fn with_options(
        gpu: Gpu,
        project: impl Into<Arc<Project>>,
        options: MaterialsOptions,
    ) -> Self {
        let project = project.into();
        Self {
            gpu,
            keys: KeySpace::new(&project, options.specialize),
            project,
            cache: VariantCache::default(),
            layouts: Default::default(),
            work: ThreadWork::default(),
            options,
            hoisted: hoisted::HoistedValues::new(options.hoisted_capacity),
            eager_target: None,
            id: NEXT_ID.fetch_add(1, std::sync::atomic::Ordering::Relaxed),
            targets: Vec::new(),
            handles: Vec::new(),
            handle_of: HashMap::default(),
            table: Vec::new(),
            worker: None,
            worker_failed: Default::default(),
            unlogged: HashMap::default(),
            families: HashMap::default(),
        }
    }

    /// Caches a variant made, indexing it among the ubershaders when it
    /// is one: every light dynamic, and its dynamic axes read at run time.
    pub(crate) fn cache_insert(&mut self, key: VariantKey, variant: GpuVariant) {
        let all_dynamic = key.lights.iter().all(|(_, c)| c == Count::Dynamic);
        let axes = self.keys.dynamic_axes(key.material);
        if all_dynamic && (key.any_features() || !axes.contains(&true)) {
            let family = VariantKey {
                lights: LightKey::NONE,
                ..key
            };
            let members = self.families.entry(family).or_default();
            if !members.contains(&key) {
                members.push(key);
            }
        }
        self.cache.insert(key, variant);
    }

    /// A cached ubershader that serves `features` with lights in every
    /// configuration of `lights` (its own may be more: those loop zero
    /// times), in `workflow` and `output` form.
    pub(crate) fn ubershader_for(
        &self,
        material: u32,
        features: &[usize],
        lights: LightKey,
        workflow: Workflow,
        output: FragmentOutput,
    ) -> Option<VariantKey> {
        let family = self
            .keys
            .ubershader_family(material, features)?
            .with_workflow(workflow)
            .with_output(output.index());
        self.families.get(&family)?.iter().copied().find(|k| {
            lights
                .iter()
                .all(|(slot, _)| k.lights.get(slot) == Count::Dynamic)
        })
    }

    /// Each opaque variant gets its pipeline for `target` as soon as it
    /// is compiled or loaded (so a prewarm makes them all, and a frame's
    /// first draw waits for none): the one pipeline every opaque object of
    /// a renderer's frame needs. Read it from [`GpuVariant::pipeline`].
    pub fn with_eager_target(mut self, target: TargetDesc) -> Self {
        self.eager_target = Some(target);
        self
    }

    /// The variant `key` names, if it is cached (no hit or miss counted).
    pub fn variant_by_key(&self, key: &VariantKey) -> Option<&GpuVariant> {
        self.cache.peek(key)
    }

    /// The layouts a cached variant was made with.
    pub fn layouts_of(&self, key: &VariantKey) -> Option<&Layouts> {
        Some(&self.cache.peek(key)?.layouts)
    }

    /// What the calls on this `Materials` — the render thread's — have
    /// validated with naga and made on the device since it was created;
    /// the fallback workers' share is not in it.
    pub fn thread_work(&self) -> Work {
        self.work.get()
    }

    /// Makes a variant on this thread (counted in `thread_work`).
    pub(crate) fn make_variant(
        &mut self,
        s: VariantSource<'_>,
        start: std::time::Instant,
    ) -> Result<GpuVariant, RuntimeError> {
        let made = make::Make {
            gpu: &self.gpu,
            library: &self.project.library,
            layouts: &self.layouts,
            eager_target: self.eager_target.as_ref(),
        }
        .make(s, start)?;
        self.work.count_module(made.pipeline.is_some());
        Ok(made)
    }

    /// Sets of hoisted values kept (one per variant and distinct
    /// parameter bytes).
    pub fn hoisted_sets(&self) -> usize {
        self.hoisted.len()
    }

    /// The project the variants are of (clone the `Arc` to keep it).
    pub fn project(&self) -> &Arc<Project> {
        &self.project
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
            .map_err(RuntimeError::Lights)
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
        Ok(self.material(material)?.index)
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
}
