//! Making variants off the render thread while frames draw a fallback in
//! their place (`MaterialsOptions::fallback`). A pool of workers shares
//! the project and the device (both `Arc`s inside, cloned when the first
//! fallback is served) and the layouts by shape; each generates and
//! validates a variant's WGSL — naga, the slow part — then makes its
//! shader module, its eager pipeline and its hoist pipeline, and hands the
//! variant back ready to draw: the render thread only caches it when it
//! next polls (`Materials::poll_compiled`).

use std::sync::mpsc;
use std::sync::{Arc, Mutex};
use std::time::Instant;

use glaze_compile::{MissRecord, Project, VariantKey, VariantSpec};
use rustc_hash::FxHashMap;

use super::compile::{miss_record, source_of};
use super::layouts::LayoutCache;
use super::{GpuVariant, Make, TargetDesc};
use crate::Gpu;

/// One variant to make.
pub(crate) struct Job {
    /// A dynamic variant made ahead of need (for the next light count),
    /// not one a frame asked for.
    pub speculative: bool,
    pub material: String,
    pub describe: String,
    /// The variant, with the key its request computed.
    pub spec: VariantSpec,
}

/// A made job, or its rendered diagnostics.
pub(crate) struct Done {
    pub key: VariantKey,
    pub speculative: bool,
    pub result: Result<(GpuVariant, MissRecord), String>,
}

/// What every worker shares.
pub(crate) struct Shared {
    pub project: Arc<Project>,
    pub gpu: Gpu,
    pub layouts: Arc<Mutex<LayoutCache>>,
    pub eager_target: Option<TargetDesc>,
    pub hoist: bool,
}

impl Shared {
    fn run(&self, job: Job) -> Done {
        let start = Instant::now();
        let result = glaze_compile::compile_variant(&self.project, &job.spec, self.hoist)
            .map_err(|d| self.project.sources.render(&d))
            .and_then(|mut compiled| {
                let ir = compiled.module.take();
                let source = source_of(&compiled, ir, &job.material, job.describe, job.spec.output);
                let made = Make {
                    gpu: &self.gpu,
                    library: &self.project.library,
                    layouts: &self.layouts,
                    eager_target: self.eager_target.as_ref(),
                }
                .make(source, start)
                .map_err(|e| e.to_string())?;
                Ok((made, miss_record(&compiled, &job.material)))
            });
        Done {
            key: job.spec.key,
            speculative: job.speculative,
            result,
        }
    }
}

pub(crate) struct Worker {
    jobs: mpsc::Sender<Job>,
    done: mpsc::Receiver<Done>,
    /// Keys submitted and not yet polled back, with their descriptions.
    pending: FxHashMap<VariantKey, String>,
}

impl Worker {
    /// `threads` workers (at least one) sharing `shared`.
    pub fn start(shared: Shared, threads: usize) -> Self {
        let (jobs, rx) = mpsc::channel::<Job>();
        let (tx, done) = mpsc::channel();
        let rx = Arc::new(Mutex::new(rx));
        let shared = Arc::new(shared);
        for i in 0..threads.max(1) {
            let (rx, tx, shared) = (Arc::clone(&rx), tx.clone(), Arc::clone(&shared));
            std::thread::Builder::new()
                .name(format!("glaze variant maker {i}"))
                .spawn(move || {
                    // Ends when the renderer (and its sender) is dropped.
                    loop {
                        let job = match rx.lock().map(|r| r.recv()) {
                            Ok(Ok(job)) => job,
                            _ => return,
                        };
                        if tx.send(shared.run(job)).is_err() {
                            return;
                        }
                    }
                })
                .expect("a thread can be spawned");
        }
        Self {
            jobs,
            done,
            pending: FxHashMap::default(),
        }
    }

    pub fn pending(&self) -> usize {
        self.pending.len()
    }

    /// The description of a variant submitted and not yet back.
    pub fn described(&self, key: &VariantKey) -> Option<&str> {
        self.pending.get(key).map(String::as_str)
    }

    pub fn submit(&mut self, job: Job) {
        if self
            .pending
            .insert(job.spec.key, job.describe.clone())
            .is_none()
        {
            // The threads live as long as the receiver: a send cannot fail
            // while `self` does.
            let _ = self.jobs.send(job);
        }
    }

    /// What finished, without waiting.
    pub fn finished(&mut self) -> Vec<Done> {
        let out: Vec<Done> = self.done.try_iter().collect();
        for d in &out {
            self.pending.remove(&d.key);
        }
        out
    }

    /// The next to finish, waiting for it; `None` when nothing is pending.
    pub fn wait_one(&mut self) -> Option<Done> {
        if self.pending.is_empty() {
            return None;
        }
        let d = self.done.recv().ok()?;
        self.pending.remove(&d.key);
        Some(d)
    }
}
