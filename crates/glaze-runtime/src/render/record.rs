//! Recording one frame's passes: the opaque pass or passes its sampling
//! calls for and its antialiasing pass, into the targets they need, each
//! pass timed. What a frame records is decided by `Sampling` alone.

use glam::DVec3;
use glaze_compile::VariantKey;
use glaze_sampling::Plan;
use glaze_scene::Morphological;

use super::DEPTH_FORMAT;
use super::antialias::{AaPipeline, Sampling, TapBuffers, uniform};
use super::draws::Draws;
use super::pipeline::HALF_FORMAT;
use super::readback::Timestamps;
use super::targets::{TargetDesc, Targets, layer_view};

use wgpu::TextureUsages as U;

/// Timestamp writes handed out pass by pass, with each pass's name.
pub(super) struct Timer {
    pub stamps: Option<Timestamps>,
    pub names: Vec<&'static str>,
}

impl Timer {
    pub fn new(device: &wgpu::Device, passes: usize) -> Self {
        Self {
            stamps: Timestamps::new(device, passes as u32),
            names: Vec::new(),
        }
    }

    pub fn next(&mut self, name: &'static str) -> Option<wgpu::RenderPassTimestampWrites<'_>> {
        let i = self.names.len() as u32;
        self.names.push(name);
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

/// The passes a frame of `sampling` records before any encode pass.
pub(super) fn passes(sampling: &Sampling, antialias_pass: bool) -> usize {
    match sampling {
        Sampling::Frames {
            plan, held: true, ..
        } => plan.frames.len() + 1,
        Sampling::Frames {
            plan, held: false, ..
        } => 2 * plan.frames.len(),
        _ => 1 + usize::from(antialias_pass),
    }
}

fn entry<'a>(binding: u32, resource: wgpu::BindingResource<'a>) -> wgpu::BindGroupEntry<'a> {
    wgpu::BindGroupEntry { binding, resource }
}

fn texture<'a>(binding: u32, view: &'a wgpu::TextureView) -> wgpu::BindGroupEntry<'a> {
    entry(binding, wgpu::BindingResource::TextureView(view))
}

fn view(t: &wgpu::Texture) -> wgpu::TextureView {
    t.create_view(&Default::default())
}

const COLOR: U = U::RENDER_ATTACHMENT
    .union(U::COPY_SRC)
    .union(U::TEXTURE_BINDING);

/// What one frame records into.
pub(super) struct Recorder<'a, 'p> {
    pub device: &'a wgpu::Device,
    pub encoder: wgpu::CommandEncoder,
    pub targets: Targets,
    pub timer: Timer,
    pub draws: &'a Draws,
    /// The pipeline of a variant for the frame's sample count.
    pub pipeline_of: &'a dyn Fn(&VariantKey) -> &'p wgpu::RenderPipeline,
    pub aa: Option<&'p AaPipeline>,
    pub size: (u32, u32),
    /// The frame's texel format (f32, or f32 bits).
    pub format: wgpu::TextureFormat,
    pub float_target: bool,
    pub background: DVec3,
}

impl Recorder<'_, '_> {
    pub fn target(
        &mut self,
        name: &'static str,
        layers: u32,
        samples: u32,
        format: wgpu::TextureFormat,
        usage: U,
    ) -> wgpu::Texture {
        let (width, height) = self.size;
        self.targets.create(
            self.device,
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

    fn opaque(
        &mut self,
        color: &wgpu::TextureView,
        resolve: Option<&wgpu::TextureView>,
        depth: &wgpu::TextureView,
        frame: usize,
    ) {
        let stamps = self.timer.next("opaque");
        self.draws.record(
            &mut self.encoder,
            color,
            resolve,
            depth,
            self.background,
            self.float_target,
            frame,
            self.pipeline_of,
            stamps,
        );
    }

    fn antialias(
        &mut self,
        name: &'static str,
        entries: &[wgpu::BindGroupEntry<'_>],
        out: &wgpu::Texture,
    ) {
        let stamps = self.timer.next(name);
        self.aa.expect("made for this sampling").record(
            self.device,
            &mut self.encoder,
            entries,
            &view(out),
            stamps,
        );
    }

    /// Records the frame's passes; returns its one-sample colour target.
    pub fn record(&mut self, sampling: &Sampling, hardware_resolve: bool) -> wgpu::Texture {
        match sampling {
            Sampling::Single | Sampling::Msaa { samples: 1 } => self.single(),
            Sampling::Morphological(m) => self.morphological(m),
            Sampling::Frames {
                plan, held: true, ..
            } => self.held(plan),
            Sampling::Frames {
                plan, held: false, ..
            } => self.accumulated(plan),
            Sampling::Msaa { samples } if hardware_resolve => self.msaa_hardware(*samples),
            Sampling::Msaa { samples } => self.msaa(*samples),
        }
    }

    /// One sample at each pixel centre: the frame as it always was.
    fn single(&mut self) -> wgpu::Texture {
        let color = self.target("color", 1, 1, self.format, COLOR);
        let depth = self.target("depth", 1, 1, DEPTH_FORMAT, U::RENDER_ATTACHMENT);
        self.opaque(&view(&color), None, &view(&depth), 0);
        color
    }

    fn morphological(&mut self, m: &Morphological) -> wgpu::Texture {
        let color = self.single();
        let out = self.target("antialiased", 1, 1, self.format, COLOR);
        let params = uniform(
            self.device,
            &[
                (m.threshold as f32).to_le_bytes(),
                (m.relative as f32).to_le_bytes(),
                (m.subpixel as f32).to_le_bytes(),
            ],
        );
        let source = view(&color);
        self.antialias(
            "morphological",
            &[texture(0, &source), entry(2, params.as_entire_binding())],
            &out,
        );
        out
    }

    /// SSAA: every frame into a layer of one array, resolved at once.
    fn held(&mut self, plan: &Plan) -> wgpu::Texture {
        let n = plan.frames.len() as u32;
        let frames = self.target(
            "sample frames",
            n,
            1,
            self.format,
            U::RENDER_ATTACHMENT | U::TEXTURE_BINDING,
        );
        let depth = self.target("depth", 1, 1, DEPTH_FORMAT, U::RENDER_ATTACHMENT);
        let depth_view = view(&depth);
        for f in 0..n {
            self.opaque(&layer_view(&frames, f), None, &depth_view, f as usize);
        }
        let taps = TapBuffers::all(self.device, plan);
        let out = self.target("color", 1, 1, self.format, COLOR);
        let array = frames.create_view(&wgpu::TextureViewDescriptor {
            dimension: Some(wgpu::TextureViewDimension::D2Array),
            ..Default::default()
        });
        self.antialias(
            "resolve",
            &[
                texture(0, &array),
                entry(1, taps.taps.as_entire_binding()),
                entry(2, taps.ranges[0].as_entire_binding()),
            ],
            &out,
        );
        out
    }

    /// The accumulation buffer: each frame drawn, then added through its
    /// taps into an f32 sum, ping-ponged (the first reads wgpu's
    /// zero-initialised texture).
    fn accumulated(&mut self, plan: &Plan) -> wgpu::Texture {
        let n = plan.frames.len();
        let frame = self.target(
            "sample frame",
            1,
            1,
            self.format,
            U::RENDER_ATTACHMENT | U::TEXTURE_BINDING,
        );
        let depth = self.target("depth", 1, 1, DEPTH_FORMAT, U::RENDER_ATTACHMENT);
        let sums = [
            self.target("accumulation", 1, 1, self.format, COLOR),
            self.target("accumulation", 1, 1, self.format, COLOR),
        ];
        let taps = TapBuffers::per_frame(self.device, plan);
        let (frame_view, depth_view) = (view(&frame), view(&depth));
        for f in 0..n {
            self.opaque(&frame_view, None, &depth_view, f);
            let from = view(&sums[f % 2]);
            self.antialias(
                "accumulate",
                &[
                    texture(0, &frame_view),
                    entry(1, taps.taps.as_entire_binding()),
                    entry(2, taps.ranges[f].as_entire_binding()),
                    texture(3, &from),
                ],
                &sums[(f + 1) % 2],
            );
        }
        let [a, b] = sums;
        if n % 2 == 1 { b } else { a }
    }

    /// MSAA into glaze's f32 target, resolved by glaze's box pass.
    fn msaa(&mut self, samples: u32) -> wgpu::Texture {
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
        self.opaque(&view(&color), None, &view(&depth), 0);
        let out = self.target("color", 1, 1, self.format, COLOR);
        let count = uniform(self.device, &[samples.to_le_bytes()]);
        let source = view(&color);
        self.antialias(
            "msaa-resolve",
            &[texture(0, &source), entry(2, count.as_entire_binding())],
            &out,
        );
        out
    }

    /// MSAA where a multisampled texture cannot be bound (wgpu's GL,
    /// gfx-rs/wgpu#6084): a half-float renderbuffer resolved by the
    /// hardware, widened into the frame's texels.
    fn msaa_hardware(&mut self, samples: u32) -> wgpu::Texture {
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
        self.opaque(&view(&color), Some(&resolved_view), &view(&depth), 0);
        let out = self.target("color", 1, 1, self.format, COLOR);
        self.antialias("widen", &[texture(0, &resolved_view)], &out);
        out
    }
}
