//! Compiling exact variants off the render thread while a frame draws
//! the dynamic variant of the same material and features in their place
//! (`MaterialsOptions::fallback`). The worker shares the project (an
//! `Arc`, cloned when the first fallback is served); it generates and validates WGSL — naga, the slow part —
//! and hands the result back; the render thread makes the module and
//! pipeline when it next polls (`Materials::poll_compiled`).

use std::sync::Arc;
use std::sync::mpsc;
use std::time::{Duration, Instant};

use glaze_compile::{CompiledVariant, Project, VariantKey, VariantSpec};
use rustc_hash::FxHashSet;

/// One variant to compile.
pub(crate) struct Job {
    /// A dynamic variant compiled ahead of need (for the next light
    /// count), not one a frame asked for.
    pub speculative: bool,
    pub material: String,
    pub describe: String,
    /// The variant, with the key its request computed.
    pub spec: VariantSpec,
}

/// A compiled job, or its rendered diagnostics.
pub(crate) struct Done {
    pub key: VariantKey,
    pub material: String,
    pub describe: String,
    pub output: glaze_graph::FragmentOutput,
    pub speculative: bool,
    pub result: Result<CompiledVariant, String>,
    pub time: Duration,
}

pub(crate) struct Worker {
    jobs: mpsc::Sender<Job>,
    done: mpsc::Receiver<Done>,
    /// Keys submitted and not yet polled back.
    pending: FxHashSet<VariantKey>,
}

impl Worker {
    /// A worker thread sharing `project`, hoisting material-rate nodes or
    /// not.
    pub fn start(project: Arc<Project>, hoist: bool) -> Self {
        let (jobs, rx) = mpsc::channel::<Job>();
        let (tx, done) = mpsc::channel();
        std::thread::Builder::new()
            .name("glaze variant compiler".into())
            .spawn(move || {
                // Ends when the renderer (and its sender) is dropped.
                for job in rx {
                    let start = Instant::now();
                    let result = glaze_compile::compile_variant(&project, &job.spec, hoist)
                        .map_err(|d| project.sources.render(&d));
                    let out = Done {
                        key: job.spec.key,
                        material: job.material,
                        describe: job.describe,
                        output: job.spec.output,
                        speculative: job.speculative,
                        result,
                        time: start.elapsed(),
                    };
                    if tx.send(out).is_err() {
                        return;
                    }
                }
            })
            .expect("a thread can be spawned");
        Self {
            jobs,
            done,
            pending: FxHashSet::default(),
        }
    }

    pub fn pending(&self) -> usize {
        self.pending.len()
    }

    pub fn submit(&mut self, job: Job) {
        if self.pending.insert(job.spec.key) {
            // The thread lives as long as the receiver: a send cannot fail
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
