//! One frame: the variants and values a scene needs, its sample frames
//! drawn, antialiased and encoded as the scene asks, read back. Which
//! passes and targets exist is decided by `Sampling::of(scene)` and the
//! output; a scene without `[output.antialias]` draws one opaque pass into
//! one colour target, as it always did.

use std::collections::BTreeMap;

use glaze_compile::{LightKey, VariantKey};
use glaze_pass::AaPass;
use glaze_scene::Scene;

use super::antialias::{AaPipeline, Sampling, TapBuffers, uniform};
use super::draws::{DrawInputs, Draws};
use super::frame::put;
use super::pipeline::HALF_FORMAT;
use super::readback::{Readback, Timestamps};
use super::targets::{TargetDesc, Targets, layer_view};
use super::{
    BITS_FORMAT, DEPTH_FORMAT, FLOAT_FORMAT, FrameReport, GpuVariant, Output, Renderer, encode,
    pipeline,
};
use crate::RuntimeError;

/// The variants of a scene's objects and their material values.
struct Prepared {
    keys: Vec<VariantKey>,
    material_bytes: Vec<Vec<u8>>,
    hoisted: Vec<Option<wgpu::Buffer>>,
}

/// Timestamp writes handed out pass by pass, with each pass's name.
struct Timer {
    stamps: Option<Timestamps>,
    names: Vec<&'static str>,
}

impl Timer {
    fn next(&mut self, name: &'static str) -> Option<wgpu::RenderPassTimestampWrites<'_>> {
        let i = self.names.len() as u32;
        self.names.push(name);
        self.stamps.as_ref().map(|t| t.writes(i))
    }
}

fn entry<'a>(binding: u32, resource: wgpu::BindingResource<'a>) -> wgpu::BindGroupEntry<'a> {
    wgpu::BindGroupEntry { binding, resource }
}

impl Renderer<'_> {
    /// The variants of the scene's objects (compiled on a miss), the
    /// loop-limit check, and each object's parameter bytes and hoisted
    /// values.
    fn prepare(
        &mut self,
        scene: &Scene,
        report: &mut FrameReport,
    ) -> Result<Prepared, RuntimeError> {
        let counts = scene.light_counts();
        // The variants this scene calls for, and only those. The lights
        // part of a key is the same for every object of a material.
        let mut light_keys: BTreeMap<u32, LightKey> = BTreeMap::new();
        let mut keys = Vec::with_capacity(scene.objects.len());
        for o in &scene.objects {
            if self.keys.name(o.material_index) != Some(o.material.as_str()) {
                return Err(RuntimeError::Scene(format!(
                    "the scene was checked against another project: material `{}` is not this project's material {}",
                    o.material, o.material_index
                )));
            }
            let lights = match light_keys.get(&o.material_index) {
                Some(l) => *l,
                None => {
                    let l = self.light_key(o.material_index, &counts)?;
                    light_keys.insert(o.material_index, l);
                    l
                }
            };
            let encoded = match scene.output.workflow {
                glaze_scene::Workflow::Linear => None,
                glaze_scene::Workflow::Encoded => Some(scene.output.encoding.as_str()),
            };
            let (key, compiled) =
                self.variant_in(o.material_index, &o.features, lights, encoded)?;
            let desc = self
                .cache
                .peek(&key)
                .expect("just ensured")
                .description
                .clone();
            if compiled {
                report.compiled.push(desc.clone());
            }
            if !report.variants.contains(&desc) {
                report.variants.push(desc);
            }
            keys.push(key);
        }
        if let Some(limit) = self.gpu.loop_limit() {
            for key in &keys {
                let v = self.cache.peek(key).expect("ensured above");
                let needed = loop_iterations(&self.project.library, v, &counts);
                if needed > limit {
                    return Err(RuntimeError::Limit {
                        what: format!(
                            "`{}` on {}, whose shaders stop after {limit} loop iterations, loops over the scene's lights",
                            v.description, self.gpu.adapter.name
                        ),
                        needed,
                        name: "loop limiter (Mesa gallivm)",
                        limit,
                    });
                }
            }
        }
        // Material parameters per object, and the hoisted values they give
        // (evaluated only when they are new).
        let mut material_bytes = Vec::with_capacity(scene.objects.len());
        let mut hoisted = Vec::with_capacity(scene.objects.len());
        for (o, key) in scene.objects.iter().zip(&keys) {
            let v = self.cache.peek(key).expect("ensured above");
            let m = self.project.materials.get(&o.material).expect("known");
            let mut bytes = vec![0u8; v.params_size.max(16) as usize];
            for (name, offset, _) in &v.params {
                let value = o
                    .params
                    .get(name)
                    .or_else(|| m.params.get(name).map(|p| &p.default));
                if let Some(value) = value {
                    put(&mut bytes, *offset, value);
                }
            }
            hoisted.push(self.hoisted_buffer(*key, &bytes)?);
            material_bytes.push(bytes);
        }
        Ok(Prepared {
            keys,
            material_bytes,
            hoisted,
        })
    }

    /// What the device must offer for the scene's sampling, checked before
    /// anything is drawn: an MSAA count the adapter lacks is the scene's
    /// error, at the line that asked for it.
    fn check_sampling(&self, scene: &Scene, sampling: &Sampling) -> Result<(), RuntimeError> {
        let loc = scene.output.antialias.as_ref().map(|a| a.loc.clone());
        match sampling {
            Sampling::Msaa { samples } if *samples > 1 => {
                let offered = &self.gpu.msaa_counts;
                if !offered.contains(samples) {
                    let list: Vec<String> = std::iter::once(1)
                        .chain(offered.iter().copied())
                        .map(|n| n.to_string())
                        .collect();
                    return Err(RuntimeError::Unsupported {
                        loc: loc.expect("MSAA comes from [output.antialias]"),
                        message: format!(
                            "{} ({}) cannot multisample glaze's {} target with {samples} samples",
                            self.gpu.adapter.name,
                            self.gpu.backend,
                            if self.gpu.msaa_hardware_resolve {
                                "Rgba16Float"
                            } else {
                                self.target_name()
                            }
                        ),
                        help: format!("this device offers samples = {}", list.join(", ")),
                    });
                }
            }
            Sampling::Frames { plan, held, .. } => {
                let l = &self.gpu.limits;
                if l.max_storage_buffers_per_shader_stage == 0 {
                    return Err(RuntimeError::Limit {
                        what: "the resolve of supersampled frames reads its taps from a storage buffer".into(),
                        needed: 1,
                        name: "max_storage_buffers_per_shader_stage",
                        limit: 0,
                    });
                }
                let layers = plan.frames.len() as u64;
                if *held && layers > l.max_texture_array_layers as u64 {
                    return Err(RuntimeError::Limit {
                        what: format!("holding {layers} sample frames in one texture array"),
                        needed: layers,
                        name: "max_texture_array_layers",
                        limit: l.max_texture_array_layers as u64,
                    });
                }
            }
            _ => {}
        }
        Ok(())
    }

    fn target_name(&self) -> &'static str {
        if self.gpu.float_target {
            "Rgba32Float"
        } else {
            "Rgba32Uint (f32 bits)"
        }
    }

    /// The pipeline of a variant for `samples`-sample targets, made on
    /// first use from the variant's module.
    fn ensure_msaa_pipeline(&mut self, key: VariantKey, samples: u32) -> Result<(), RuntimeError> {
        if self.msaa_pipelines.contains_key(&(key, samples)) {
            return Ok(());
        }
        let v = self.cache.peek(&key).expect("ensured");
        let layouts = self.layouts.peek(&v.shape).expect("made with the variant");
        let p = pipeline::create(
            &self.gpu,
            layouts,
            &v.module,
            samples,
            &v.material,
            &v.description,
        )?;
        self.msaa_pipelines.insert((key, samples), p);
        Ok(())
    }

    /// The antialiasing pass of a frame on this device.
    fn aa_pass(&self, sampling: &Sampling) -> Option<AaPass> {
        match sampling.pass() {
            Some(AaPass::MsaaResolve) if self.gpu.msaa_hardware_resolve => Some(AaPass::Widen),
            p => p,
        }
    }

    fn ensure_aa_pipeline(&mut self, pass: AaPass) -> Result<(), RuntimeError> {
        if !self.aa_pipelines.contains_key(&pass) {
            let format = if self.gpu.float_target {
                FLOAT_FORMAT
            } else {
                BITS_FORMAT
            };
            let p = AaPipeline::new(&self.gpu, pass, format)?;
            self.aa_pipelines.insert(pass, p);
        }
        Ok(())
    }

    /// Draws a scene and reads back its final target: 16-byte linear
    /// texels, or 4-byte codes after the encode pass.
    pub(super) fn draw(
        &mut self,
        scene: &Scene,
        output: Output,
    ) -> Result<(Vec<u8>, FrameReport), RuntimeError> {
        let (w, h) = (scene.output.width, scene.output.height);
        let max = self.gpu.limits.max_texture_dimension_2d;
        if w > max || h > max {
            return Err(RuntimeError::ImageTooLarge {
                width: w,
                height: h,
                max,
            });
        }
        // The readback buffer holds 16 bytes a texel, rows padded to 256.
        let readback = (w as u64 * 16).div_ceil(256) * 256 * h as u64;
        if readback > self.gpu.limits.max_buffer_size {
            return Err(RuntimeError::Limit {
                what: format!("reading back a {w}x{h} image of 16-byte texels"),
                needed: readback,
                name: "max_buffer_size",
                limit: self.gpu.limits.max_buffer_size,
            });
        }
        let sampling = Sampling::of(scene);
        self.check_sampling(scene, &sampling)?;
        let mut report = FrameReport::default();
        let prepared = self.prepare(scene, &mut report)?;
        let samples = sampling.target_samples();
        if samples > 1 {
            for key in &prepared.keys {
                self.ensure_msaa_pipeline(*key, samples)?;
            }
        }
        if let Some(pass) = self.aa_pass(&sampling) {
            self.ensure_aa_pipeline(pass)?;
        }
        if let Output::Display(e) = &output
            && !self.encoders.contains_key(e)
        {
            let pass = encode::EncodePass::new(&self.gpu, &self.project.library, e)?;
            self.encoders.insert(e.clone(), pass);
        }
        let encoder_pass = match &output {
            Output::Display(e) => Some(&self.encoders[e]),
            Output::Linear => None,
        };
        let offsets = sampling.offsets();
        let hardware_resolve = self.gpu.msaa_hardware_resolve;
        let aa = self.aa_pass(&sampling).map(|p| &self.aa_pipelines[&p]);
        let limits = self.gpu.limits.clone();
        let device = &self.gpu.device;
        let cache = &self.cache;
        let msaa = &self.msaa_pipelines;
        let float_target = self.gpu.float_target;
        let format = if float_target {
            FLOAT_FORMAT
        } else {
            BITS_FORMAT
        };
        let bg = scene.output.background;
        let pipeline_of = |key: &VariantKey| -> &wgpu::RenderPipeline {
            if samples == 1 {
                &cache.peek(key).expect("ensured").pipeline
            } else {
                &msaa[&(*key, samples)]
            }
        };
        // Passes to time: each sample frame, the antialiasing passes, the
        // encode pass.
        let timed = match &sampling {
            Sampling::Frames { held: true, .. } => offsets.len() + 1,
            Sampling::Frames { held: false, .. } => 2 * offsets.len(),
            _ => 1 + usize::from(aa.is_some()),
        } + usize::from(encoder_pass.is_some());
        let result = self.gpu.scoped(|| -> Result<_, RuntimeError> {
            let draws = Draws::new(
                device,
                &limits,
                DrawInputs {
                    project: self.project,
                    cache,
                    layouts: &self.layouts,
                    scene,
                    keys: &prepared.keys,
                    material_bytes: &prepared.material_bytes,
                    hoisted: &prepared.hoisted,
                    offsets: &offsets,
                },
            )?;
            let mut targets = Targets::default();
            let mut timer = Timer {
                stamps: Timestamps::new(device, timed as u32),
                names: Vec::new(),
            };
            let make = |targets: &mut Targets,
                        name: &'static str,
                        layers: u32,
                        samples: u32,
                        format: wgpu::TextureFormat,
                        usage: wgpu::TextureUsages| {
                targets.create(
                    device,
                    TargetDesc {
                        name,
                        width: w,
                        height: h,
                        layers,
                        samples,
                        format,
                        usage,
                    },
                )
            };
            use wgpu::TextureUsages as U;
            let color_usage = U::RENDER_ATTACHMENT | U::COPY_SRC | U::TEXTURE_BINDING;
            let mut encoder = device.create_command_encoder(&Default::default());
            let view = |t: &wgpu::Texture| t.create_view(&Default::default());
            let out = match &sampling {
                Sampling::Single | Sampling::Msaa { samples: 1 } | Sampling::Morphological(_) => {
                    let color = make(&mut targets, "color", 1, 1, format, color_usage);
                    let depth = make(
                        &mut targets,
                        "depth",
                        1,
                        1,
                        DEPTH_FORMAT,
                        U::RENDER_ATTACHMENT,
                    );
                    draws.record(
                        &mut encoder,
                        &view(&color),
                        None,
                        &view(&depth),
                        bg,
                        float_target,
                        0,
                        &pipeline_of,
                        timer.next("opaque"),
                    );
                    match &sampling {
                        Sampling::Morphological(m) => {
                            let out = make(&mut targets, "antialiased", 1, 1, format, color_usage);
                            let params = uniform(
                                device,
                                &[
                                    (m.threshold as f32).to_le_bytes(),
                                    (m.relative as f32).to_le_bytes(),
                                    (m.subpixel as f32).to_le_bytes(),
                                ],
                            );
                            aa.expect("ensured").record(
                                device,
                                &mut encoder,
                                &[
                                    entry(0, wgpu::BindingResource::TextureView(&view(&color))),
                                    entry(2, params.as_entire_binding()),
                                ],
                                &view(&out),
                                timer.next("morphological"),
                            );
                            out
                        }
                        _ => color,
                    }
                }
                Sampling::Frames {
                    plan, held: true, ..
                } => {
                    let n = plan.frames.len() as u32;
                    let frames = make(
                        &mut targets,
                        "sample frames",
                        n,
                        1,
                        format,
                        U::RENDER_ATTACHMENT | U::TEXTURE_BINDING,
                    );
                    let depth = make(
                        &mut targets,
                        "depth",
                        1,
                        1,
                        DEPTH_FORMAT,
                        U::RENDER_ATTACHMENT,
                    );
                    let depth_view = view(&depth);
                    for f in 0..n {
                        draws.record(
                            &mut encoder,
                            &layer_view(&frames, f),
                            None,
                            &depth_view,
                            bg,
                            float_target,
                            f as usize,
                            &pipeline_of,
                            timer.next("opaque"),
                        );
                    }
                    let taps = TapBuffers::all(device, plan);
                    let out = make(&mut targets, "color", 1, 1, format, color_usage);
                    let array = frames.create_view(&wgpu::TextureViewDescriptor {
                        dimension: Some(wgpu::TextureViewDimension::D2Array),
                        ..Default::default()
                    });
                    aa.expect("ensured").record(
                        device,
                        &mut encoder,
                        &[
                            entry(0, wgpu::BindingResource::TextureView(&array)),
                            entry(1, taps.taps.as_entire_binding()),
                            entry(2, taps.ranges[0].as_entire_binding()),
                        ],
                        &view(&out),
                        timer.next("resolve"),
                    );
                    out
                }
                Sampling::Frames {
                    plan, held: false, ..
                } => {
                    let n = plan.frames.len();
                    let frame = make(
                        &mut targets,
                        "sample frame",
                        1,
                        1,
                        format,
                        U::RENDER_ATTACHMENT | U::TEXTURE_BINDING,
                    );
                    let depth = make(
                        &mut targets,
                        "depth",
                        1,
                        1,
                        DEPTH_FORMAT,
                        U::RENDER_ATTACHMENT,
                    );
                    // The accumulation buffer, ping-ponged: each pass reads
                    // the sum so far (zero-initialised) and writes the next.
                    let sums = [
                        make(&mut targets, "accumulation", 1, 1, format, color_usage),
                        make(&mut targets, "accumulation", 1, 1, format, color_usage),
                    ];
                    let taps = TapBuffers::per_frame(device, plan);
                    let (frame_view, depth_view) = (view(&frame), view(&depth));
                    for f in 0..n {
                        draws.record(
                            &mut encoder,
                            &frame_view,
                            None,
                            &depth_view,
                            bg,
                            float_target,
                            f,
                            &pipeline_of,
                            timer.next("opaque"),
                        );
                        let (from, to) = (&sums[f % 2], &sums[(f + 1) % 2]);
                        aa.expect("ensured").record(
                            device,
                            &mut encoder,
                            &[
                                entry(0, wgpu::BindingResource::TextureView(&frame_view)),
                                entry(1, taps.taps.as_entire_binding()),
                                entry(2, taps.ranges[f].as_entire_binding()),
                                entry(3, wgpu::BindingResource::TextureView(&view(from))),
                            ],
                            &view(to),
                            timer.next("accumulate"),
                        );
                    }
                    let [a, b] = sums;
                    if n % 2 == 1 { b } else { a }
                }
                Sampling::Msaa { samples } if hardware_resolve => {
                    // wgpu's GL backend cannot bind a multisampled texture:
                    // a half-float renderbuffer, resolved by the hardware,
                    // widened into the frame's f32 bits.
                    let color = make(
                        &mut targets,
                        "color (multisampled)",
                        1,
                        *samples,
                        HALF_FORMAT,
                        U::RENDER_ATTACHMENT,
                    );
                    let depth = make(
                        &mut targets,
                        "depth (multisampled)",
                        1,
                        *samples,
                        DEPTH_FORMAT,
                        U::RENDER_ATTACHMENT,
                    );
                    let resolved = make(
                        &mut targets,
                        "resolved",
                        1,
                        1,
                        HALF_FORMAT,
                        U::RENDER_ATTACHMENT | U::TEXTURE_BINDING,
                    );
                    draws.record(
                        &mut encoder,
                        &view(&color),
                        Some(&view(&resolved)),
                        &view(&depth),
                        bg,
                        float_target,
                        0,
                        &pipeline_of,
                        timer.next("opaque"),
                    );
                    let out = make(&mut targets, "color", 1, 1, format, color_usage);
                    aa.expect("ensured").record(
                        device,
                        &mut encoder,
                        &[entry(
                            0,
                            wgpu::BindingResource::TextureView(&view(&resolved)),
                        )],
                        &view(&out),
                        timer.next("widen"),
                    );
                    out
                }
                Sampling::Msaa { samples } => {
                    let color = make(
                        &mut targets,
                        "color (multisampled)",
                        1,
                        *samples,
                        format,
                        U::RENDER_ATTACHMENT | U::TEXTURE_BINDING,
                    );
                    let depth = make(
                        &mut targets,
                        "depth (multisampled)",
                        1,
                        *samples,
                        DEPTH_FORMAT,
                        U::RENDER_ATTACHMENT,
                    );
                    draws.record(
                        &mut encoder,
                        &view(&color),
                        None,
                        &view(&depth),
                        bg,
                        float_target,
                        0,
                        &pipeline_of,
                        timer.next("opaque"),
                    );
                    let out = make(&mut targets, "color", 1, 1, format, color_usage);
                    let count = uniform(device, &[samples.to_le_bytes()]);
                    aa.expect("ensured").record(
                        device,
                        &mut encoder,
                        &[
                            entry(0, wgpu::BindingResource::TextureView(&view(&color))),
                            entry(2, count.as_entire_binding()),
                        ],
                        &view(&out),
                        timer.next("msaa-resolve"),
                    );
                    out
                }
            };
            let readback = match encoder_pass {
                None => Readback::record(device, &mut encoder, &out, w, h, 16),
                Some(pass) => {
                    let display = make(
                        &mut targets,
                        "display",
                        1,
                        1,
                        pass.format,
                        U::RENDER_ATTACHMENT | U::COPY_SRC,
                    );
                    pass.record(
                        device,
                        &mut encoder,
                        &view(&out),
                        &view(&display),
                        &scene.output.encoding_params,
                        timer.next("encode"),
                    );
                    Readback::record(device, &mut encoder, &display, w, h, 4)
                }
            };
            debug_assert_eq!(timer.names.len(), timed);
            if let Some(t) = &timer.stamps {
                t.resolve(&mut encoder, timed as u32);
            }
            self.gpu.queue.submit([encoder.finish()]);
            Ok((readback, timer, targets))
        });
        let (readback, timer, targets) = result.map_err(|message| RuntimeError::Frame {
            during: "recording the frame",
            message,
        })??;
        let (texels, pass_ns) =
            readback.finish(&self.gpu, timer.stamps.as_ref().map(|t| (t, timed as u32)))?;
        self.describe_frame(scene, &sampling, &output, &mut report);
        report.targets = targets.records;
        if !pass_ns.is_empty() {
            let sum = |pick: &dyn Fn(&str) -> bool| -> Option<f64> {
                let mut any = false;
                let mut s = 0.0;
                for (name, ns) in timer.names.iter().zip(&pass_ns) {
                    if pick(name) {
                        any = true;
                        s += ns;
                    }
                }
                any.then_some(s)
            };
            report.pass_ns = sum(&|n| n == "opaque");
            report.encode_ns = sum(&|n| n == "encode");
            report.antialias_ns = sum(&|n| n != "opaque" && n != "encode");
            report.frame_ns = sum(&|_| true);
        }
        Ok((texels, report))
    }

    /// The frame's passes, for `glaze render -v` and tests.
    fn describe_frame(
        &self,
        scene: &Scene,
        sampling: &Sampling,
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
            Sampling::Msaa { samples } if self.gpu.msaa_hardware_resolve => {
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
        if let Output::Display(e) = output {
            passes.push(format!("encode: {e} into {w}x{h} 8-bit"));
        }
    }
}

/// Loop iterations one invocation of a variant runs over a frame's lights:
/// per light sum, each configuration's loop (a dynamic loop handles
/// `DYNAMIC_UNROLL` lights per iteration) and the sample loops of sampled
/// evaluations.
pub(super) fn loop_iterations(
    library: &glaze_template::Library,
    v: &GpuVariant,
    counts: &[(usize, u32)],
) -> u64 {
    let mut per_sum = 0u64;
    for b in &v.bindings {
        for slot in &b.slots {
            let n = counts
                .iter()
                .find(|(s, _)| s == slot)
                .map_or(0, |(_, c)| *c as u64);
            per_sum += if b.dynamic {
                n.div_ceil(glaze_graph::DYNAMIC_UNROLL as u64)
            } else {
                n
            };
            let config = &library.configs[*slot];
            let kind = &library.lights[config.kind];
            if let Some(e) = config
                .evaluation
                .as_ref()
                .and_then(|e| kind.evaluations.iter().find(|x| &x.name == e))
            {
                per_sum += n * e.samples as u64;
            }
        }
    }
    per_sum * v.light_sums as u64
}
