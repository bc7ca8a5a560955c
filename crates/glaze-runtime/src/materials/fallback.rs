//! The dynamic fallback (`MaterialsOptions::fallback`): a missing exact
//! variant's objects drawn by the cached dynamic variant while the worker
//! compiles the exact one; polling and waiting for what it finished.

use std::sync::Arc;
use std::time::Instant;

use glaze_compile::{Count, LightKey, VariantKey, Workflow};
use glaze_graph::FragmentOutput;

use super::compile::Request;
use super::worker::{self, Worker};
use super::{Made, Materials, Served};
use crate::RuntimeError;

impl Materials {
    /// As `variant_for`; with `MaterialsOptions::fallback`, a miss of a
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
        let exact = lights.iter().any(|(_, c)| c != Count::Dynamic);
        if self.options.fallback && exact && !self.worker_failed.contains(&key) {
            let dynamic = LightKey::new(lights.iter().map(|(s, _)| (s, Count::Dynamic)))
                .expect("the same slots as a valid key");
            let dynamic = Request {
                lights: dynamic,
                ..r
            };
            let fallback = self.full_key(dynamic)?;
            // Peeked first: a missing fallback is no miss of the frame's.
            if self.cache.peek(&fallback).is_some() {
                self.cache.lookup(&fallback);
                let job = self.job(key, r)?;
                let exact = job.describe.clone();
                self.submit(job);
                if let Some(miss) = self.unlogged.remove(&fallback) {
                    self.cache.record_miss(miss);
                }
                return Ok((fallback, Served::Fallback { exact }));
            }
            // A dynamic variant the worker could not make (a device without
            // storage buffers in the fragment stage) is not tried again.
            if !self.worker_failed.contains(&fallback) {
                let job = self.job(fallback, dynamic)?;
                self.submit(worker::Job {
                    speculative: true,
                    ..job
                });
            }
        }
        self.compile_now(key, r)?;
        Ok((key, Served::Compiled))
    }

    fn submit(&mut self, job: worker::Job) {
        let (project, hoist) = (Arc::clone(&self.project), self.options.hoist);
        self.worker
            .get_or_insert_with(|| Worker::start(project, hoist))
            .submit(job);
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
            self.insert_compiled(made, compiled, start).ok()
        });
        if made.is_none() {
            self.worker_failed.insert(key);
        }
        made.map(|()| describe)
    }
}
