//! The compile path every variant takes on a miss: its key, the job,
//! naga through `glaze_compile::compile_variant`, then its module, layouts
//! and pipelines (`make_variant`), cached and logged.

use std::time::Instant;

use glaze_compile::{LightKey, VariantKey, VariantSpec, Workflow};
use glaze_graph::FragmentOutput;

use super::{GpuVariant, Made, Materials, VariantSource, worker};
use crate::{MissRecord, RuntimeError};

/// One variant asked for: a material (by index), a value index per
/// feature, the lights part of its key, the workflow and the fragment
/// output form. Its key is computed once (`full_key`); a miss compiles
/// the `VariantSpec` of that key.
#[derive(Clone, Copy)]
pub(super) struct Request<'a> {
    pub material: u32,
    pub features: &'a [usize],
    pub lights: LightKey,
    pub workflow: Workflow,
    pub output: FragmentOutput,
}

impl Materials {
    /// The variant of a material (by index) for feature value indices and
    /// the lights part of its key; on a miss it is compiled in-process
    /// and the miss is logged. Returns whether it was compiled now.
    pub fn variant(
        &mut self,
        material: u32,
        features: &[usize],
        lights: LightKey,
    ) -> Result<(VariantKey, bool), RuntimeError> {
        self.variant_in(material, features, lights, Workflow::Linear)
    }

    /// As `variant`, in `workflow` (the encoded one: light terms encoded
    /// with one of the library's encodings, `Library::workflow`).
    pub fn variant_in(
        &mut self,
        material: u32,
        features: &[usize],
        lights: LightKey,
        workflow: Workflow,
    ) -> Result<(VariantKey, bool), RuntimeError> {
        self.variant_for(material, features, lights, workflow, FragmentOutput::Opaque)
    }

    /// As `variant_in`, its fragment writing `output` (blended alpha, a
    /// transparency method's form).
    pub fn variant_for(
        &mut self,
        material: u32,
        features: &[usize],
        lights: LightKey,
        workflow: Workflow,
        output: FragmentOutput,
    ) -> Result<(VariantKey, bool), RuntimeError> {
        let r = Request {
            material,
            features,
            lights,
            workflow,
            output,
        };
        let (key, hit) = self.look_up(r)?;
        if !hit {
            self.compile_now(key, r)?;
        }
        Ok((key, !hit))
    }

    /// Compiles the variant `key` names (`r`'s) on this thread, and caches
    /// it.
    pub(super) fn compile_now(
        &mut self,
        key: VariantKey,
        r: Request<'_>,
    ) -> Result<(), RuntimeError> {
        let job = self.job(key, r)?;
        let start = Instant::now();
        self.work.count_validation();
        let compiled = glaze_compile::compile_variant(&self.project, &job.spec, self.options.hoist)
            .map_err(|d| RuntimeError::Compile {
                material: job.material.clone(),
                variant: job.describe.clone(),
                message: self.project.sources.render(&d),
            })?;
        let made = Made {
            key,
            name: job.material,
            describe: job.describe,
            output: r.output,
            log: true,
        };
        self.insert_compiled(made, compiled, start)
    }

    /// A variant's key, and whether the cache has it (counted as a hit or
    /// a miss).
    pub(super) fn look_up(&mut self, r: Request<'_>) -> Result<(VariantKey, bool), RuntimeError> {
        let key = self.full_key(r)?;
        let hit = self.cache.lookup(&key).is_some();
        Ok((key, hit))
    }

    /// The cache key of a variant: the material's key space, the workflow
    /// and the fragment output form. A workflow this project's library
    /// does not have is refused here, before any lookup.
    pub(super) fn full_key(&self, r: Request<'_>) -> Result<VariantKey, RuntimeError> {
        if let Some(e) = r.workflow.encoding()
            && self.project.library.workflow_encoding(r.workflow).is_none()
        {
            return Err(RuntimeError::UnknownWorkflow {
                encoding: e,
                encodings: self.project.library.encodings.len(),
            });
        }
        Ok(self
            .keys
            .key(r.material, r.features, r.lights)
            .with_workflow(r.workflow)
            .with_output(r.output.index()))
    }

    /// What compiling one variant takes: the spec of the key computed
    /// for the request, and its description.
    pub(super) fn job(&self, key: VariantKey, r: Request<'_>) -> Result<worker::Job, RuntimeError> {
        let name = self
            .keys
            .name(r.material)
            .ok_or(RuntimeError::UnknownMaterialIndex(r.material))?
            .to_string();
        let spec = VariantSpec::new(key, r.features.to_vec(), r.output);
        let describe = self.describe(&name, r.features, &spec.lights, r.output);
        Ok(worker::Job {
            speculative: false,
            material: name,
            describe,
            spec,
        })
    }

    /// A compiled variant made (module, pipelines) and cached, its miss
    /// logged.
    pub(super) fn insert_compiled(
        &mut self,
        made: Made,
        mut compiled: glaze_compile::CompiledVariant,
        start: Instant,
    ) -> Result<(), RuntimeError> {
        // The IR moves to wgpu: never cloned.
        let ir = compiled.module.take();
        let source = source_of(&compiled, ir, &made.name, made.describe, made.output);
        let variant = self.make_variant(source, start)?;
        let miss = miss_record(&compiled, &made.name);
        self.insert_made(made.key, variant, miss, made.log);
        Ok(())
    }

    /// A variant made (here or on a worker) cached, its miss logged now
    /// (`log`) or once a frame draws it.
    pub(super) fn insert_made(
        &mut self,
        key: VariantKey,
        variant: GpuVariant,
        miss: MissRecord,
        log: bool,
    ) {
        if log {
            self.cache.record_miss(miss);
        } else {
            self.unlogged.insert(key, miss);
        }
        let stats = self.cache.stats_mut();
        stats.compiled += 1;
        stats.compile_time += variant.compile_time;
        self.cache_insert(key, variant);
    }
}

/// What a compiled variant brings to be made: its WGSL (and the IR naga
/// validated, `ir`), layouts and bindings.
pub(super) fn source_of<'a>(
    compiled: &'a glaze_compile::CompiledVariant,
    ir: Option<std::sync::Arc<naga::Module>>,
    material: &'a str,
    describe: String,
    output: FragmentOutput,
) -> VariantSource<'a> {
    let (params, params_size) = compiled.param_layout();
    VariantSource {
        material,
        describe,
        wgsl: &compiled.wgsl,
        ir,
        hoist: match (&compiled.hoist_wgsl, &compiled.record.hoist) {
            (Some(w), Some(r)) => Some((w.as_str(), r.size)),
            _ => None,
        },
        params: params.to_vec(),
        params_size,
        light_layouts: compiled.light_layouts().to_vec(),
        bindings: &compiled.record.light_bindings,
        light_sums: compiled.record.light_sums,
        output,
        shadows: compiled.record.shadows,
        textures: &compiled.record.textures,
        attributes: &compiled.record.attributes,
    }
}

/// The miss log's record of a compiled variant.
pub(super) fn miss_record(compiled: &glaze_compile::CompiledVariant, material: &str) -> MissRecord {
    MissRecord {
        material: material.to_string(),
        workflow: compiled.record.workflow.clone(),
        output: compiled.record.output.clone(),
        features: compiled.record.features.clone(),
        lights: compiled.record.light_configs.clone(),
    }
}
