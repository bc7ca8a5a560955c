//! One frame: prepared (`prepare`), its passes recorded as its sampling
//! and output ask (`record`), read back, reported. A scene without
//! `[output.antialias]` draws one opaque pass into one colour target, as
//! it always did.

use glaze_pass::AaPass;
use glaze_scene::Scene;

use super::antialias::Sampling;
use std::sync::atomic::Ordering;

use super::draws::{DrawInputs, Draws, DrawsShape};
use super::fullscreen::PassKind;
use super::pipeline::BlendMode;
use super::readback::Readback;
use super::record::{Recorder, Timer, passes};
use super::shadow;
use super::transparency::Compositing;
use super::{BITS_FORMAT, FLOAT_FORMAT, FrameReport, Output, Renderer, encode};
use crate::RenderError;

impl Renderer<'_> {
    /// Draws a scene and reads back its final target: 16-byte linear
    /// texels, or 4-byte codes after the encode pass.
    pub(super) fn draw(
        &mut self,
        scene: &Scene,
        output: Output,
    ) -> Result<(Vec<u8>, FrameReport), RenderError> {
        let (w, h) = (scene.output.width, scene.output.height);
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
        let frames = sampling.frames(scene);
        let limits = this.gpu().limits.clone();
        let device = &this.gpu().device;
        let default_format = if this.gpu().float_target {
            FLOAT_FORMAT
        } else {
            BITS_FORMAT
        };
        // A frame that blends in its own target needs a blendable one: on
        // GL the frame is then composited in half floats and widened into
        // glaze's f32 bits at the end.
        let format = if comp.blends_in_frame() && this.gpu().blend_format != default_format {
            this.gpu().blend_format
        } else {
            default_format
        };
        let widen = format != default_format;
        let aa = this.aa_pass(&sampling).is_some();
        // Shadow maps only for a scene with shadowed lights: kept while
        // their size and layers stay, their data written every frame.
        let views = scene.shadow_views();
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
                        message,
                    })??;
                *maps = Some(made);
            }
            if let Some(m) = maps.as_mut() {
                m.write(device, &this.gpu().queue, pipe, scene, &views);
            }
        }
        let shadow_maps = if views.is_empty() {
            None
        } else {
            maps.as_ref()
        };
        let timed =
            passes(&sampling, &comp, aa, widen) + usize::from(encoder_pass.is_some()) + views.len();
        let result = this.gpu().scoped(|| -> Result<_, RenderError> {
            let inputs = DrawInputs {
                project: this.project(),
                materials: &this.materials,
                scene,
                keys: &prepared.keys,
                material_bytes: &prepared.material_bytes,
                hoisted: &prepared.hoisted,
                frames: &frames,
                seeds: &comp.seeds,
                meshes: &this.meshes,
                shadows: shadow_maps,
            };
            // A frame of the scene drawn last, in the same shape, rewrites
            // what changed in its buffers and makes nothing.
            let shape = DrawsShape::of(&inputs);
            let kept = this.drawn.lock().ok().and_then(|mut d| d.take());
            let draws = match kept {
                Some((s, mut d)) if s == shape => {
                    d.update(&this.gpu().queue, &inputs);
                    this.draw_counts.reused.fetch_add(1, Ordering::Relaxed);
                    d
                }
                _ => {
                    this.draw_counts.built.fetch_add(1, Ordering::Relaxed);
                    Draws::new(device, &limits, inputs, &shape)?
                }
            };
            let mut rec = Recorder {
                r: this,
                scene,
                encoder: device.create_command_encoder(&Default::default()),
                targets: Default::default(),
                timer: Timer::new(device, timed),
                draws: &draws,
                keys: &prepared.keys,
                comp: &comp,
                size: (w, h),
                format,
                float: format != BITS_FORMAT,
                background: scene.output.background,
                scratch: Default::default(),
            };
            if let (Some(m), Some(pipe)) = (shadow_maps, shadow_pipe) {
                m.record(
                    device,
                    &mut rec.encoder,
                    pipe,
                    scene,
                    &this.meshes,
                    &mut rec.timer,
                );
            }
            let mut out = rec.record(&sampling)?;
            if widen {
                let wide = rec.target("color", 1, 1, default_format, super::record::COLOR);
                let p = rec.fullscreen(
                    PassKind::Aa(AaPass::Widen),
                    glaze_pass::Source::Bits,
                    default_format,
                    BlendMode::Replace,
                )?;
                let stamps = rec.timer.next("widen");
                p.record(
                    device,
                    &mut rec.encoder,
                    &[super::record::texture(
                        0,
                        &out.create_view(&Default::default()),
                    )],
                    &wide.create_view(&Default::default()),
                    false,
                    stamps,
                );
                out = wide;
            }
            let readback = match encoder_pass {
                None => Readback::record(device, &mut rec.encoder, &out, w, h, 16),
                Some(pass) => {
                    let display = rec.target(
                        "display",
                        1,
                        1,
                        pass.format,
                        wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::COPY_SRC,
                    );
                    let stamps = rec.timer.next("encode");
                    pass.record(
                        device,
                        &mut rec.encoder,
                        &out.create_view(&Default::default()),
                        &display.create_view(&Default::default()),
                        &scene.output.encoding_params,
                        stamps,
                    );
                    Readback::record(device, &mut rec.encoder, &display, w, h, 4)
                }
            };
            let overflow = rec.list_overflow().map(|b| {
                let staging = device.create_buffer(&wgpu::BufferDescriptor {
                    label: Some("list overflow readback"),
                    size: 16,
                    usage: wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::MAP_READ,
                    mapped_at_creation: false,
                });
                rec.encoder.copy_buffer_to_buffer(&b, 0, &staging, 0, 16);
                staging
            });
            debug_assert_eq!(rec.timer.names.len(), timed);
            if let Some(t) = &rec.timer.stamps {
                t.resolve(&mut rec.encoder, timed as u32);
            }
            this.gpu().queue.submit([rec.encoder.finish()]);
            let (timer, targets) = (rec.timer, rec.targets);
            let calls = draws.take_calls();
            if let Ok(mut d) = this.drawn.lock() {
                *d = Some((shape, draws));
            }
            Ok((readback, timer, targets, (overflow, calls)))
        });
        let (readback, timer, targets, (overflow, calls)) =
            result.map_err(|message| RenderError::Frame {
                during: "recording the frame",
                message,
            })??;
        // The maps stay for the next frame; the lock goes.
        drop(maps);
        let (texels, pass_ns) =
            readback.finish(self.gpu(), timer.stamps.as_ref().map(|t| (t, timed as u32)))?;
        if let Some(b) = overflow {
            report.list_overflow = Some(super::readback::read_u32(self.gpu(), &b)?);
        }
        self.describe_frame(scene, &sampling, &comp, &output, &mut report);
        report.targets = targets.records;
        report.draw_calls = calls;
        if !scene.shadowed().is_empty()
            && let Some(m) = self
                .shadow_maps
                .lock()
                .ok()
                .as_ref()
                .and_then(|m| m.as_ref())
        {
            let mut passes = m.describe(scene);
            passes.append(&mut report.passes);
            report.passes = passes;
            report.targets.extend(m.records());
        }
        if !pass_ns.is_empty() {
            let transparency = |n: &str| {
                matches!(
                    n,
                    "transparency"
                        | "composite"
                        | "peel"
                        | "peel under"
                        | "peel clear"
                        | "list resolve"
                )
            };
            report.pass_ns = timer.sum(&pass_ns, &|n| n == "opaque");
            report.encode_ns = timer.sum(&pass_ns, &|n| n == "encode");
            report.transparency_ns = timer.sum(&pass_ns, &transparency);
            report.antialias_ns = timer.sum(&pass_ns, &|n| {
                n != "opaque" && n != "encode" && n != "widen" && !transparency(n)
            });
            report.frame_ns = timer.sum(&pass_ns, &|_| true);
        }
        Ok((texels, report))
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
