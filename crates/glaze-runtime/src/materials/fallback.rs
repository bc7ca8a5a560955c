//! The fallback (`MaterialsOptions::fallback`): a missing variant's
//! objects drawn by the cached dynamic variant or the ubershader while the
//! worker compiles the exact one; polling and waiting for what it finished.

use std::sync::Arc;

use glaze_compile::{Count, LightKey, VariantKey, Workflow};
use glaze_graph::FragmentOutput;

use super::compile::Request;
use super::worker::{self, Worker};
use super::{MaterialHandle, Materials, Served};
use crate::RuntimeError;

impl Materials {
    /// As `variant_for`; with `MaterialsOptions::fallback`, a miss is
    /// drawn at once with the best cached variant while the exact one
    /// compiles on the worker (a later call after `poll_compiled` finds
    /// it): the dynamic variant of the same material, features and
    /// configurations (`Served::Fallback`), else the material's
    /// ubershader for its static axes with every configuration of the
    /// request dynamic (`Served::Ubershader`). Only with neither cached is
    /// the exact variant compiled now — compiling a fallback instead would
    /// cost as much, and measured more — and the dynamic one is compiled on
    /// the worker, ready for the next light count.
    pub fn variant_served(
        &mut self,
        material: u32,
        features: &[usize],
        lights: LightKey,
        workflow: Workflow,
        output: FragmentOutput,
    ) -> Result<(VariantKey, Served), RuntimeError> {
        let r = Request {
            material,
            features,
            lights,
            workflow,
            output,
        };
        let (key, hit) = self.look_up(r)?;
        if hit {
            return Ok((key, Served::Cached));
        }
        if !self.options.fallback || self.worker_failed.contains(&key) {
            self.compile_now(key, r)?;
            return Ok((key, Served::Compiled));
        }
        let exact = lights.iter().any(|(_, c)| c != Count::Dynamic);
        let dynamic = LightKey::new(lights.iter().map(|(s, _)| (s, Count::Dynamic)))
            .expect("the same slots as a valid key");
        let dynamic = Request {
            lights: dynamic,
            ..r
        };
        let dynamic_key = self.full_key(dynamic)?;
        // Peeked first: a missing fallback is no miss of the frame's.
        if exact && self.cache.peek(&dynamic_key).is_some() {
            let described = self.serve_instead(key, r, dynamic_key)?;
            return Ok((dynamic_key, Served::Fallback { exact: described }));
        }
        if let Some(uber) = self.ubershader_for(material, features, lights, workflow, output)
            && uber != key
        {
            let described = self.serve_instead(key, r, uber)?;
            return Ok((uber, Served::Ubershader { exact: described }));
        }
        // A dynamic variant the worker could not make (a device without
        // storage buffers in the fragment stage) is not tried again.
        if exact && !self.worker_failed.contains(&dynamic_key) {
            let job = self.job(dynamic_key, dynamic)?;
            self.submit(worker::Job {
                speculative: true,
                ..job
            });
        }
        self.compile_now(key, r)?;
        Ok((key, Served::Compiled))
    }

    /// Serves the cached `instead` for `key`, whose compile goes to the
    /// worker; returns `key`'s description.
    fn serve_instead(
        &mut self,
        key: VariantKey,
        r: Request<'_>,
        instead: VariantKey,
    ) -> Result<String, RuntimeError> {
        self.cache.lookup(&instead);
        // Frames ask again while the worker has it: no new job each time.
        let pending = self.worker.as_ref().and_then(|w| w.described(&key));
        let described = match pending {
            Some(d) => d.to_string(),
            None => {
                let job = self.job(key, r)?;
                let described = job.describe.clone();
                if self.options.make_missing {
                    self.submit(job);
                }
                described
            }
        };
        if let Some(miss) = self.unlogged.remove(&instead) {
            self.cache.record_miss(miss);
        }
        Ok(described)
    }

    fn submit(&mut self, job: worker::Job) {
        if self.worker.is_none() {
            let shared = worker::Shared {
                project: Arc::clone(&self.project),
                gpu: self.gpu.clone(),
                layouts: Arc::clone(&self.layouts),
                eager_target: self.eager_target.clone(),
                hoist: self.options.hoist,
            };
            self.worker = Some(Worker::start(shared, self.options.workers));
        }
        self.worker.as_mut().expect("started above").submit(job);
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
        match d.result {
            Ok((variant, miss)) => {
                let describe = variant.description.clone();
                // A dynamic variant made ahead of need is logged as a miss
                // only once a frame draws with it.
                self.insert_made(d.key, variant, miss, !d.speculative);
                Some(describe)
            }
            Err(_) => {
                self.worker_failed.insert(d.key);
                None
            }
        }
    }
}

impl Materials {
    /// Makes a material's ubershaders now, at load — one per combination
    /// of its static axes, with lights of `configs` (labels such as
    /// `point`, or kinds) all dynamic — so that the fallback draws any of
    /// its feature values at once from the first frame. A build's
    /// ubershaders come in with `prewarm` instead. Returns how many were
    /// made (one already cached is not made again); a material without
    /// dynamic axes gets its dynamic-lights variants.
    pub fn prewarm_ubershaders(
        &mut self,
        material: MaterialHandle,
        configs: &[&str],
    ) -> Result<usize, RuntimeError> {
        // The project outlives the borrows of `self` below.
        let project = Arc::clone(&self.project);
        let (name, _) = self.material_of(material)?;
        let name = name.to_string();
        let m = project.materials.get(&name).expect("material_of found it");
        let lib = &project.library;
        let mut ranges = vec![(0u32, 0u32); lib.configs.len()];
        for c in configs {
            ranges[self.config_slot(c)?] = (0, 1);
        }
        let failed = |message: String| RuntimeError::Compile {
            material: name.clone(),
            variant: "its ubershaders".into(),
            message,
        };
        let graph = project.graph(m).map_err(|e| {
            failed(
                e.iter()
                    .map(ToString::to_string)
                    .collect::<Vec<_>>()
                    .join("\n"),
            )
        })?;
        let specs = glaze_compile::ubershaders(
            material.index,
            m,
            &graph,
            lib,
            &glaze_compile::LightSpec { ranges },
        )
        .map_err(|e| failed(e.to_string()))?;
        drop(graph);
        let mut made = 0;
        for s in specs {
            let r = Request {
                material: material.index,
                features: &s.features,
                lights: s.key.lights,
                workflow: Workflow::Linear,
                output: s.output,
            };
            let (key, hit) = self.look_up(r)?;
            if !hit {
                self.compile_now(key, r)?;
                made += 1;
            }
        }
        Ok(made)
    }
}
