//! Recording one frame's passes: the sample frames its sampling calls for,
//! each drawn as its transparency method says (`scene.rs`), and the
//! antialiasing pass that makes them one colour per pixel. What a frame
//! records is decided by `Sampling` and `Compositing` alone.

use std::sync::Arc;

use glam::DVec3;
use glaze_compile::VariantKey;
use glaze_pass::{AaPass, Source};
use glaze_sampling::Plan;
use glaze_scene::{Morphological, Scene};

use super::antialias::{Sampling, TapBuffers, uniform};
use super::draws::Draws;
use super::fullscreen::{FullScreen, FullScreenKey, PassKind};
use super::pipeline::{BlendMode, ColorTarget, HALF_FORMAT, PipelineState};
use super::readback::Timestamps;
use super::targets::{TargetDesc, Targets, layer_view};
use super::transparency::Compositing;
use super::{DEPTH_FORMAT, Renderer};
use crate::RenderError;

use wgpu::TextureUsages as U;

/// Timestamp writes handed out pass by pass, with each pass's name.
pub(super) struct Timer {
    pub stamps: Option<Timestamps>,
    pub names: Vec<&'static str>,
    capacity: usize,
}

impl Timer {
    pub fn new(device: &wgpu::Device, passes: usize) -> Self {
        Self {
            stamps: Timestamps::new(device, passes as u32),
            names: Vec::new(),
            capacity: passes,
        }
    }

    pub fn next(&mut self, name: &'static str) -> Option<wgpu::RenderPassTimestampWrites<'_>> {
        let i = self.names.len() as u32;
        self.names.push(name);
        debug_assert!(
            self.names.len() <= self.capacity,
            "more passes than counted"
        );
        self.stamps.as_ref().map(|t| t.writes(i))
    }

    /// The summed time of the passes `pick` selects, if any were timed.
    pub fn sum(&self, pass_ns: &[f64], pick: &dyn Fn(&str) -> bool) -> Option<f64> {
        let mut any = false;
        let mut s = 0.0;
        for (name, ns) in self.names.iter().zip(pass_ns) {
            if pick(name) {
                any = true;
                s += ns;
            }
        }
        any.then_some(s)
    }
}

/// The passes a frame records before any encode pass.
pub(super) fn passes(
    sampling: &Sampling,
    comp: &Compositing,
    antialias_pass: bool,
    widen: bool,
) -> usize {
    let per = comp.passes_per_frame();
    usize::from(widen)
        + match sampling {
            Sampling::Frames {
                plan, held: true, ..
            } => plan.frames.len() * per + 1,
            Sampling::Frames {
                plan, held: false, ..
            } => plan.frames.len() * (per + 1),
            _ => per + usize::from(antialias_pass),
        }
}

pub(super) fn entry<'a>(
    binding: u32,
    resource: wgpu::BindingResource<'a>,
) -> wgpu::BindGroupEntry<'a> {
    wgpu::BindGroupEntry { binding, resource }
}

pub(super) fn texture<'a>(binding: u32, view: &'a wgpu::TextureView) -> wgpu::BindGroupEntry<'a> {
    entry(binding, wgpu::BindingResource::TextureView(view))
}

pub(super) fn view(t: &wgpu::Texture) -> wgpu::TextureView {
    t.create_view(&Default::default())
}

pub(super) const COLOR: U = U::RENDER_ATTACHMENT
    .union(U::COPY_SRC)
    .union(U::TEXTURE_BINDING);

/// What one frame records into.
pub(super) struct Recorder<'a, 'p> {
    pub r: &'a Renderer<'p>,
    pub scene: &'a Scene,
    pub encoder: wgpu::CommandEncoder,
    pub targets: Targets,
    pub timer: Timer,
    pub draws: &'a Draws,
    /// Each object's variant, in the form the frame draws it.
    pub keys: &'a [VariantKey],
    pub comp: &'a Compositing,
    pub size: (u32, u32),
    /// The frame's texel format: glaze's f32 target (or its f32 bits), or
    /// the blend format where the frame blends and its own target cannot.
    pub format: wgpu::TextureFormat,
    /// Whether that format is float (else f32 bits in integers).
    pub float: bool,
    pub background: DVec3,
    /// Textures and buffers the transparency passes reuse across frames.
    pub scratch: super::scene::Scratch,
}

impl Recorder<'_, '_> {
    pub fn device(&self) -> &wgpu::Device {
        &self.r.gpu().device
    }

    pub fn target(
        &mut self,
        name: &'static str,
        layers: u32,
        samples: u32,
        format: wgpu::TextureFormat,
        usage: U,
    ) -> wgpu::Texture {
        let (width, height) = self.size;
        let device = &self.r.gpu().device;
        self.targets.create(
            device,
            TargetDesc {
                name,
                width,
                height,
                layers,
                samples,
                format,
                usage,
            },
        )
    }

    /// How the frame's texels are read by full-screen passes.
    pub fn source(&self) -> Source {
        if self.float {
            Source::Float
        } else {
            Source::Bits
        }
    }

    /// The frame target as pipelines see it.
    pub fn frame_target(&self) -> ColorTarget {
        if self.format == super::FLOAT_FORMAT || self.format == super::BITS_FORMAT {
            ColorTarget::Frame
        } else {
            ColorTarget::Blend(self.format)
        }
    }

    /// The pipeline of object `i` in `state`.
    pub fn pipeline(
        &self,
        i: usize,
        state: PipelineState,
    ) -> Result<wgpu::RenderPipeline, RenderError> {
        self.r.pipeline_for(self.keys[i], state)
    }

    pub fn fullscreen(
        &self,
        kind: PassKind,
        source: Source,
        format: wgpu::TextureFormat,
        blend: BlendMode,
    ) -> Result<Arc<FullScreen>, RenderError> {
        self.r.fullscreen(FullScreenKey {
            kind,
            source,
            format,
            blend,
        })
    }

    /// Records a full-screen pass of the frame's texel type into `out`.
    pub fn run(
        &mut self,
        kind: PassKind,
        name: &'static str,
        entries: &[wgpu::BindGroupEntry<'_>],
        out: &wgpu::TextureView,
    ) -> Result<(), RenderError> {
        let p = self.fullscreen(kind, self.source(), self.format, BlendMode::Replace)?;
        let stamps = self.timer.next(name);
        p.record(
            &self.r.gpu().device,
            &mut self.encoder,
            entries,
            out,
            false,
            stamps,
        );
        Ok(())
    }

    /// Records the frame's passes; returns its one-sample colour target.
    pub fn record(&mut self, sampling: &Sampling) -> Result<wgpu::Texture, RenderError> {
        let hardware = self.r.gpu().msaa_hardware_resolve;
        match sampling {
            Sampling::Single | Sampling::Msaa { samples: 1 } => self.single(),
            Sampling::Morphological(m) => self.morphological(m),
            Sampling::Frames {
                plan, held: true, ..
            } => self.held(plan),
            Sampling::Frames {
                plan, held: false, ..
            } => self.accumulated(plan),
            Sampling::Msaa { samples } if hardware => self.msaa_hardware(*samples),
            Sampling::Msaa { samples } => self.msaa(*samples),
        }
    }

    fn depth_target(&mut self) -> wgpu::Texture {
        // Depth peeling reads the opaque depth.
        let usage = if self.comp.reads_opaque_depth() {
            U::RENDER_ATTACHMENT | U::TEXTURE_BINDING
        } else {
            U::RENDER_ATTACHMENT
        };
        self.target("depth", 1, 1, DEPTH_FORMAT, usage)
    }

    /// One sample at each pixel centre: the frame as it always was.
    fn single(&mut self) -> Result<wgpu::Texture, RenderError> {
        let color = self.target("color", 1, 1, self.format, COLOR);
        let depth = self.depth_target();
        self.scene_frame(&view(&color), &depth, 0)?;
        Ok(color)
    }

    fn morphological(&mut self, m: &Morphological) -> Result<wgpu::Texture, RenderError> {
        let color = self.single()?;
        let out = self.target("antialiased", 1, 1, self.format, COLOR);
        let params = uniform(
            self.device(),
            &[
                (m.threshold as f32).to_le_bytes(),
                (m.relative as f32).to_le_bytes(),
                (m.subpixel as f32).to_le_bytes(),
            ],
        );
        let source = view(&color);
        self.run(
            PassKind::Aa(AaPass::Morphological),
            "morphological",
            &[texture(0, &source), entry(2, params.as_entire_binding())],
            &view(&out),
        )?;
        Ok(out)
    }

    /// SSAA: every frame into a layer of one array, resolved at once.
    fn held(&mut self, plan: &Plan) -> Result<wgpu::Texture, RenderError> {
        let n = plan.frames.len() as u32;
        let frames = self.target(
            "sample frames",
            n,
            1,
            self.format,
            U::RENDER_ATTACHMENT | U::TEXTURE_BINDING,
        );
        let depth = self.depth_target();
        for f in 0..n {
            self.scene_frame(&layer_view(&frames, f), &depth, f as usize)?;
        }
        let taps = TapBuffers::all(self.device(), plan);
        let out = self.target("color", 1, 1, self.format, COLOR);
        let array = frames.create_view(&wgpu::TextureViewDescriptor {
            dimension: Some(wgpu::TextureViewDimension::D2Array),
            ..Default::default()
        });
        self.run(
            PassKind::Aa(AaPass::Resolve),
            "resolve",
            &[
                texture(0, &array),
                entry(1, taps.taps.as_entire_binding()),
                entry(2, taps.ranges[0].as_entire_binding()),
            ],
            &view(&out),
        )?;
        Ok(out)
    }

    /// The accumulation buffer: each frame drawn, then added through its
    /// taps into an f32 sum, ping-ponged (the first reads wgpu's
    /// zero-initialised texture).
    fn accumulated(&mut self, plan: &Plan) -> Result<wgpu::Texture, RenderError> {
        let n = plan.frames.len();
        let frame = self.target(
            "sample frame",
            1,
            1,
            self.format,
            U::RENDER_ATTACHMENT | U::TEXTURE_BINDING,
        );
        let depth = self.depth_target();
        let sums = [
            self.target("accumulation", 1, 1, self.format, COLOR),
            self.target("accumulation", 1, 1, self.format, COLOR),
        ];
        let taps = TapBuffers::per_frame(self.device(), plan);
        let frame_view = view(&frame);
        for f in 0..n {
            self.scene_frame(&frame_view, &depth, f)?;
            let from = view(&sums[f % 2]);
            self.run(
                PassKind::Aa(AaPass::Accumulate),
                "accumulate",
                &[
                    texture(0, &frame_view),
                    entry(1, taps.taps.as_entire_binding()),
                    entry(2, taps.ranges[f].as_entire_binding()),
                    texture(3, &from),
                ],
                &view(&sums[(f + 1) % 2]),
            )?;
        }
        let [a, b] = sums;
        Ok(if n % 2 == 1 { b } else { a })
    }

    /// MSAA into glaze's f32 target, resolved by glaze's box pass.
    fn msaa(&mut self, samples: u32) -> Result<wgpu::Texture, RenderError> {
        let color = self.target(
            "color (multisampled)",
            1,
            samples,
            self.format,
            U::RENDER_ATTACHMENT | U::TEXTURE_BINDING,
        );
        let depth = self.target(
            "depth (multisampled)",
            1,
            samples,
            DEPTH_FORMAT,
            U::RENDER_ATTACHMENT,
        );
        self.one_pass(&view(&color), None, &view(&depth), 0, samples)?;
        let out = self.target("color", 1, 1, self.format, COLOR);
        let count = uniform(self.device(), &[samples.to_le_bytes()]);
        let source = view(&color);
        self.run(
            PassKind::Aa(AaPass::MsaaResolve),
            "msaa-resolve",
            &[texture(0, &source), entry(2, count.as_entire_binding())],
            &view(&out),
        )?;
        Ok(out)
    }

    /// MSAA where a multisampled texture cannot be bound (wgpu's GL,
    /// gfx-rs/wgpu#6084): a half-float renderbuffer resolved by the
    /// hardware, widened into the frame's texels.
    fn msaa_hardware(&mut self, samples: u32) -> Result<wgpu::Texture, RenderError> {
        let color = self.target(
            "color (multisampled)",
            1,
            samples,
            HALF_FORMAT,
            U::RENDER_ATTACHMENT,
        );
        let depth = self.target(
            "depth (multisampled)",
            1,
            samples,
            DEPTH_FORMAT,
            U::RENDER_ATTACHMENT,
        );
        let resolved = self.target(
            "resolved",
            1,
            1,
            HALF_FORMAT,
            U::RENDER_ATTACHMENT | U::TEXTURE_BINDING,
        );
        let resolved_view = view(&resolved);
        self.one_pass(
            &view(&color),
            Some(&resolved_view),
            &view(&depth),
            0,
            samples,
        )?;
        let out = self.target("color", 1, 1, self.format, COLOR);
        self.run(
            PassKind::Aa(AaPass::Widen),
            "widen",
            &[texture(0, &resolved_view)],
            &view(&out),
        )?;
        Ok(out)
    }
}
