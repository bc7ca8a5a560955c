//! One frame: prepared (`prepare`), its pass graph (`graph`, one per
//! frame shape) recorded (`execute`), read back, reported. A scene
//! without `[output.antialias]` draws one opaque pass into one colour
//! target, as it always did.

use std::sync::Arc;
use std::sync::atomic::Ordering;

use glaze_runtime::ScopeError;
use glaze_scene::Scene;

use super::antialias::Sampling;
use super::draws::{DrawInputs, Draws, DrawsShape};
use super::execute::Recorder;
use super::graph::{FrameGraph, FrameShape};
use super::readback::Readback;
use super::shadow;
use super::transparency::Compositing;
use super::{BITS_FORMAT, FLOAT_FORMAT, FrameReport, Output, Renderer, encode};
use crate::RenderError;

impl Renderer {
    /// Draws a scene and reads back its final target: 16-byte linear
    /// texels, or 4-byte codes after the encode pass.
    pub(super) fn draw(
        &mut self,
        scene: &Scene,
        output: Output,
    ) -> Result<(Vec<u8>, FrameReport), RenderError> {
        let (w, h) = (scene.output.width, scene.output.height);
        self.check_size(w, h)?;
        let sampling = Sampling::of(scene);
        let comp = Compositing::of(scene);
        self.check_sampling(scene, &sampling)?;
        self.check_transparency(scene, &comp)?;
        let mut report = FrameReport::default();
        let prepared = self.prepare(scene, &comp, &mut report)?;
        if let Output::Display(e) = &output
            && !self.encoders.contains_key(e)
        {
            let pass = encode::EncodePass::new(self.gpu(), &self.project().library, e)?;
            self.encoders.insert(e.clone(), pass);
        }
        let this: &Self = self;
        let encoder_pass = match &output {
            Output::Display(e) => Some(&this.encoders[e]),
            Output::Linear => None,
        };
        let views = scene.shadow_views();
        let shape = this.frame_shape(scene, &sampling, &comp, views.len(), encoder_pass);
        let graph = this.frame_graph(&shape);
        let frames = sampling.frames(scene);
        let device = &this.gpu().device;
        // Shadow maps only for a scene with shadowed lights: kept while
        // their size and layers stay, their data written every frame.
        let mut maps = this.shadow_maps.lock().unwrap_or_else(|e| e.into_inner());
        let shadow_pipe = (!views.is_empty()).then(|| {
            this.shadow_pipeline
                .get_or_init(|| shadow::ShadowPipeline::new(this.gpu()))
        });
        if let Some(pipe) = shadow_pipe {
            if !maps.as_ref().is_some_and(|m| m.fits(&views)) {
                let made = this
                    .gpu()
                    .scoped(|| shadow::ShadowMaps::new(this.gpu(), pipe, scene, &views))
                    .map_err(|message| RenderError::Frame {
                        during: "making the shadow maps",
                        message: message.to_string(),
                    })??;
                *maps = Some(made);
            }
            if let Some(m) = maps.as_mut() {
                m.write(device, &this.gpu().queue, pipe, scene, &views);
            }
        }
        let shadows = match (maps.as_ref(), shadow_pipe) {
            (Some(m), Some(p)) => Some((m, p)),
            _ => None,
        };
        let timed = graph.timed().count() as u32;
        let result = this.gpu().scoped(|| -> Result<_, RenderError> {
            let inputs = DrawInputs {
                project: this.project(),
                materials: &this.materials,
                scene,
                keys: &prepared.keys,
                material_bytes: &prepared.material_bytes,
                hoisted: &prepared.hoisted,
                textures: &prepared.textures,
                frames: &frames,
                seeds: &comp.seeds,
                meshes: &this.meshes,
                shadows: shadows.map(|(m, _)| m),
            };
            // A frame of the scene drawn last, in the same shape, rewrites
            // what changed in its buffers and makes nothing.
            let draws_shape = DrawsShape::of(&inputs);
            let kept = this.drawn.lock().ok().and_then(|mut d| d.take());
            let draws = match kept {
                Some((s, mut d)) if s == draws_shape => {
                    d.update(&this.gpu().queue, &inputs);
                    this.draw_counts.reused.fetch_add(1, Ordering::Relaxed);
                    d
                }
                _ => {
                    this.draw_counts.built.fetch_add(1, Ordering::Relaxed);
                    Draws::new(device, &this.gpu().limits, inputs, &draws_shape)?
                }
            };
            let mut rec = Recorder::new(
                this,
                scene,
                &graph,
                &draws,
                &prepared.keys,
                &comp,
                &shape,
                shadows,
                encoder_pass,
            );
            let out = rec.record(&graph, sampling.plan())?;
            let readback =
                Readback::record(device, &mut rec.encoder, &out, w, h, graph.output_texel);
            // A display frame's linear colours are read back too: NaN and
            // infinity are refused for every output, and 8-bit codes
            // cannot show them.
            let linear = (graph.linear != graph.output).then(|| {
                let t = rec.texture(graph.linear).clone();
                Readback::record(device, &mut rec.encoder, &t, w, h, 16)
            });
            let overflow = graph.overflow.map(|r| {
                let counter = rec.buffer(r).clone();
                read_back_counter(device, &mut rec.encoder, &counter)
            });
            if let Some(t) = &rec.timer.stamps {
                t.resolve(&mut rec.encoder, timed);
            }
            this.gpu().queue.submit([rec.encoder.finish()]);
            let (timer, targets) = (rec.timer, rec.targets);
            let calls = draws.take_calls();
            if let Ok(mut d) = this.drawn.lock() {
                *d = Some((draws_shape, draws));
            }
            Ok((readback, timer, targets, (overflow, calls, linear)))
        });
        let (readback, timer, targets, (overflow, calls, linear)) =
            result.map_err(|e| recording_error(e, &graph, w, h))??;
        // The maps stay for the next frame; the lock goes.
        drop(maps);
        let (texels, pass_ns) =
            readback.finish(self.gpu(), timer.stamps.as_ref().map(|t| (t, timed)))?;
        if let Some(l) = linear {
            let (linear, _) = l.finish(self.gpu(), None)?;
            if let Some(e) = super::non_finite(&linear, w) {
                return Err(e);
            }
        }
        if let Some(b) = overflow {
            report.list_overflow = Some(super::readback::read_u32(self.gpu(), &b)?);
        }
        self.describe_frame(scene, &sampling, &comp, &output, &mut report);
        report.targets = targets.records;
        report.draw_calls = calls;
        self.report_shadows(scene, &mut report);
        if !pass_ns.is_empty() {
            report.times(&timer, &pass_ns);
        }
        Ok((texels, report))
    }

    /// The shadow passes first among the frame's, and the maps among its
    /// targets.
    fn report_shadows(&self, scene: &Scene, report: &mut FrameReport) {
        if scene.shadowed().is_empty() {
            return;
        }
        let maps = self.shadow_maps.lock().unwrap_or_else(|e| e.into_inner());
        if let Some(m) = maps.as_ref() {
            let mut passes = m.describe(scene);
            passes.append(&mut report.passes);
            report.passes = passes;
            report.targets.extend(m.records());
        }
    }

    /// The image fits the device's textures and its readback buffer.
    fn check_size(&self, w: u32, h: u32) -> Result<(), RenderError> {
        let max = self.gpu().limits.max_texture_dimension_2d;
        if w > max || h > max {
            return Err(RenderError::ImageTooLarge {
                width: w,
                height: h,
                max,
            });
        }
        // The readback buffer holds 16 bytes a texel, rows padded to 256.
        let readback = (w as u64 * 16).div_ceil(256) * 256 * h as u64;
        if readback > self.gpu().limits.max_buffer_size {
            return Err(RenderError::Limit(glaze_runtime::Limit {
                what: format!("reading back a {w}x{h} image of 16-byte texels"),
                needed: readback,
                name: "max_buffer_size",
                limit: self.gpu().limits.max_buffer_size,
            }));
        }
        Ok(())
    }

    /// What decides the frame's pass graph.
    fn frame_shape(
        &self,
        scene: &Scene,
        sampling: &Sampling,
        comp: &Compositing,
        shadow_views: usize,
        encode: Option<&encode::EncodePass>,
    ) -> FrameShape {
        let gpu = self.gpu();
        let default_format = if gpu.float_target {
            FLOAT_FORMAT
        } else {
            BITS_FORMAT
        };
        // A frame that blends in its own target needs a blendable one: on
        // GL the frame is then composited in half floats and widened into
        // glaze's f32 bits at the end.
        let format = if comp.blends_in_frame() && gpu.blend_format != default_format {
            gpu.blend_format
        } else {
            default_format
        };
        FrameShape {
            width: scene.output.width,
            height: scene.output.height,
            sampling: sampling.shape(gpu.msaa_hardware_resolve),
            method: comp.method,
            format,
            default_format,
            blend_format: gpu.blend_format,
            shadow_views,
            encode: encode.map(|p| p.format),
        }
    }

    /// The pass graph of a frame of `shape`: the last frame's when the
    /// shape is the same, else built anew.
    fn frame_graph(&self, shape: &FrameShape) -> Arc<FrameGraph> {
        let mut kept = self.graph.lock().unwrap_or_else(|e| e.into_inner());
        match kept.as_ref() {
            Some((s, g)) if s == shape => g.clone(),
            _ => {
                let g = Arc::new(FrameGraph::build(shape));
                *kept = Some((shape.clone(), g.clone()));
                g
            }
        }
    }

    /// The frame's passes, for `glaze render -v` and tests.
    fn describe_frame(
        &self,
        scene: &Scene,
        sampling: &Sampling,
        comp: &Compositing,
        output: &Output,
        report: &mut FrameReport,
    ) {
        let (w, h) = (scene.output.width, scene.output.height);
        let target = self.target_name();
        let draws = scene.objects.len();
        let passes = &mut report.passes;
        match sampling {
            Sampling::Single | Sampling::Msaa { samples: 1 } => {
                passes.push(format!("opaque: {draws} draw(s) into {w}x{h} {target}"));
            }
            Sampling::Frames { plan, held, what } => {
                let n = plan.frames.len();
                if *held {
                    passes.push(format!(
                        "opaque x{n}: {draws} draw(s) per jittered frame into {w}x{h}x{n} {target} layers"
                    ));
                    passes.push(format!(
                        "resolve: {what}, {} taps, into {w}x{h}",
                        plan.taps()
                    ));
                } else {
                    passes.push(format!(
                        "opaque x{n}: {draws} draw(s) per jittered frame into {w}x{h} {target}"
                    ));
                    passes.push(format!(
                        "accumulate x{n}: {what}, {} taps, into 2 {w}x{h} f32 sums",
                        plan.taps()
                    ));
                }
            }
            Sampling::Msaa { samples } if self.gpu().msaa_hardware_resolve => {
                passes.push(format!(
                    "opaque: {draws} draw(s) into {w}x{h} Rgba16Float {samples}x MSAA, shaded at pixel centres, resolved by the hardware"
                ));
                passes.push(format!("widen: {w}x{h} Rgba16Float into {target}"));
            }
            Sampling::Msaa { samples } => {
                passes.push(format!(
                    "opaque: {draws} draw(s) into {w}x{h} {target} {samples}x MSAA, shaded at pixel centres"
                ));
                passes.push(format!(
                    "msaa-resolve: box over {samples} samples into {w}x{h}"
                ));
            }
            Sampling::Morphological(m) => {
                passes.push(format!("opaque: {draws} draw(s) into {w}x{h} {target}"));
                passes.push(format!(
                    "morphological: FXAA 3.11 quality (threshold {}, relative {}, subpixel {}) into {w}x{h}",
                    m.threshold, m.relative, m.subpixel
                ));
            }
        }
        if let Some(t) = comp.describe(scene) {
            passes.push(t);
        }
        if let Output::Display(e) = output {
            passes.push(format!("encode: {e} into {w}x{h} 8-bit"));
        }
    }
}

/// A 16-byte staging copy of a counter buffer (the lists' overflow),
/// recorded into the frame's encoder.
fn read_back_counter(
    device: &wgpu::Device,
    encoder: &mut wgpu::CommandEncoder,
    counter: &wgpu::Buffer,
) -> wgpu::Buffer {
    let staging = device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("list overflow readback"),
        size: 16,
        usage: wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::MAP_READ,
        mapped_at_creation: false,
    });
    encoder.copy_buffer_to_buffer(counter, 0, &staging, 0, 16);
    staging
}

/// A wgpu error caught while recording a frame of `graph`: out of memory
/// says what the frame needs and its largest target.
fn recording_error(e: ScopeError, graph: &FrameGraph, w: u32, h: u32) -> RenderError {
    match e {
        ScopeError::OutOfMemory(message) => {
            let bytes = graph.bytes(w, h);
            let (largest, largest_bytes) = bytes
                .iter()
                .copied()
                .max_by_key(|&(_, b)| b)
                .unwrap_or(("", 0));
            RenderError::OutOfMemory {
                needed: bytes.iter().map(|&(_, b)| b).sum(),
                largest,
                largest_bytes,
                message,
            }
        }
        ScopeError::Validation(message) => RenderError::Frame {
            during: "recording the frame",
            message,
        },
    }
}
