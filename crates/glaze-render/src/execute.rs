//! Recording a frame's pass graph (`graph.rs`): its textures and buffers
//! allocated in declaration order (each recorded in the frame's report),
//! then each pass in order with its timestamps under the pass's label.
//! What a frame records is the graph; nothing here chooses passes.

use std::sync::Arc;

use glam::DVec3;
use glaze_compile::VariantKey;
use glaze_scene::{Blend, Scene};

use super::antialias::{TapBuffers, uniform};
use super::draws::{ColorAttachment, DepthAttachment, Draws, clear_color};
use super::fullscreen::{FullScreen, FullScreenKey};
use super::graph::{
    Draw, FrameGraph, FrameShape, FullScreenStep, Group3, Input, Load, Objects, Res, Resource,
    Step, Taps, View,
};
use super::pipeline::{ColorTarget, PipelineState};
use super::readback::Timestamps;
use super::shadow::{ShadowMaps, ShadowPipeline};
use super::targets::{TargetDesc, Targets, layer_view};
use super::transparency::Compositing;
use super::{Renderer, encode};
use crate::RenderError;

/// Timestamp writes handed out pass by pass, with each pass's label.
pub(super) struct Timer {
    pub stamps: Option<Timestamps>,
    pub names: Vec<&'static str>,
}

impl Timer {
    /// For the timed passes of `graph`.
    pub fn new(device: &wgpu::Device, graph: &FrameGraph) -> Self {
        Self {
            stamps: Timestamps::new(device, graph.timed().count() as u32),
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

/// What a pass binds or draws into, made from the graph's resources.
enum Made {
    Texture(wgpu::Texture),
    Buffer(wgpu::Buffer),
}

/// What one frame records into.
pub(super) struct Recorder<'a> {
    pub r: &'a Renderer,
    pub scene: &'a Scene,
    pub encoder: wgpu::CommandEncoder,
    pub targets: Targets,
    pub timer: Timer,
    pub draws: &'a Draws,
    /// Each object's variant, in the form the frame draws it.
    pub keys: &'a [VariantKey],
    pub comp: &'a Compositing,
    pub shape: &'a FrameShape,
    pub background: DVec3,
    pub shadows: Option<(&'a ShadowMaps, &'a ShadowPipeline)>,
    pub encode: Option<&'a encode::EncodePass>,
    made: Vec<Made>,
    taps: Option<TapBuffers>,
}

impl<'a> Recorder<'a> {
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        r: &'a Renderer,
        scene: &'a Scene,
        graph: &FrameGraph,
        draws: &'a Draws,
        keys: &'a [VariantKey],
        comp: &'a Compositing,
        shape: &'a FrameShape,
        shadows: Option<(&'a ShadowMaps, &'a ShadowPipeline)>,
        encode: Option<&'a encode::EncodePass>,
    ) -> Self {
        let device = &r.gpu().device;
        Self {
            r,
            scene,
            encoder: device.create_command_encoder(&Default::default()),
            targets: Targets::default(),
            timer: Timer::new(device, graph),
            draws,
            keys,
            comp,
            shape,
            background: scene.output.background,
            shadows,
            encode,
            made: Vec::new(),
            taps: None,
        }
    }

    fn device(&self) -> &'a wgpu::Device {
        &self.r.gpu().device
    }

    pub fn texture(&self, r: Res) -> &wgpu::Texture {
        match &self.made[r.0] {
            Made::Texture(t) => t,
            Made::Buffer(_) => unreachable!("the graph names a texture"),
        }
    }

    pub fn buffer(&self, r: Res) -> &wgpu::Buffer {
        match &self.made[r.0] {
            Made::Buffer(b) => b,
            Made::Texture(_) => unreachable!("the graph names a buffer"),
        }
    }

    fn view(&self, v: View) -> wgpu::TextureView {
        let t = self.texture(v.res);
        match v.layer {
            Some(l) => layer_view(t, l),
            None => t.create_view(&Default::default()),
        }
    }

    /// The graph's textures and buffers, in declaration order, and the
    /// taps its resolve reads.
    fn allocate(&mut self, graph: &FrameGraph, plan: Option<&glaze_sampling::Plan>) {
        let device = self.device();
        let (width, height) = (self.shape.width, self.shape.height);
        for r in &graph.resources {
            self.made.push(match *r {
                Resource::Texture {
                    name,
                    layers,
                    samples,
                    format,
                    usage,
                    ..
                } => Made::Texture(self.targets.create(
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
                )),
                Resource::Buffer {
                    name,
                    bytes,
                    usage,
                    reported,
                    ..
                } => {
                    if reported {
                        self.targets.buffer(name, bytes);
                    }
                    Made::Buffer(device.create_buffer(&wgpu::BufferDescriptor {
                        label: Some(name),
                        size: bytes.max(16),
                        usage,
                        mapped_at_creation: false,
                    }))
                }
            });
        }
        self.taps = match (graph.taps, plan) {
            (Some(Taps::All), Some(p)) => Some(TapBuffers::all(device, p)),
            (Some(Taps::PerFrame), Some(p)) => Some(TapBuffers::per_frame(device, p)),
            _ => None,
        };
    }

    /// Records every pass of `graph`; returns the texture to read back.
    pub fn record(
        &mut self,
        graph: &FrameGraph,
        plan: Option<&glaze_sampling::Plan>,
    ) -> Result<wgpu::Texture, RenderError> {
        self.allocate(graph, plan);
        for p in &graph.passes {
            match &p.step {
                Step::Shadow { view } => {
                    let (maps, pipe) = self.shadows.expect("a frame with shadow views has maps");
                    let (device, meshes) = (self.device(), &self.r.meshes);
                    let stamps = self.timer.next(p.label);
                    maps.record_view(
                        *view,
                        &mut self.encoder,
                        pipe,
                        self.scene,
                        meshes,
                        device,
                        stamps,
                    );
                }
                Step::ShadowCopy => {
                    let (maps, _) = self.shadows.expect("a frame with shadow views has maps");
                    maps.copy_to_buffer(&mut self.encoder);
                }
                Step::Draw(d) => self.draw(p.label, d)?,
                Step::PeelClear { accum, depth } => self.peel_clear(p.label, *accum, *depth),
                Step::FullScreen(f) => self.full_screen(p.label, f)?,
                Step::Encode { from, to } => {
                    let pass = self.encode.expect("an encoded frame has its encode pass");
                    let (from, to) = (self.view(View::whole(*from)), self.view(View::whole(*to)));
                    let device = self.device();
                    let stamps = self.timer.next(p.label);
                    pass.record(
                        device,
                        &mut self.encoder,
                        &from,
                        &to,
                        &self.scene.output.encoding_params,
                        stamps,
                    );
                }
            }
        }
        Ok(self.texture(graph.output).clone())
    }

    /// The objects a scene pass draws, each with its pipeline.
    fn objects(
        &self,
        which: Objects,
        samples: u32,
    ) -> Result<Vec<(usize, wgpu::RenderPipeline)>, RenderError> {
        let target = if self.shape.frame_is_default() {
            ColorTarget::Frame
        } else {
            ColorTarget::Blend(self.shape.format)
        };
        let opaque = (0..self.scene.objects.len())
            .filter(|&i| self.scene.objects[i].blend == Blend::Opaque)
            .filter(|_| which != Objects::Blended);
        let blended = self
            .comp
            .order
            .iter()
            .copied()
            .filter(|_| which != Objects::Opaque);
        opaque
            .chain(blended)
            .map(|i| {
                let state: PipelineState =
                    self.comp
                        .state(self.scene, i, target, self.shape.blend_format, samples);
                Ok((i, self.r.pipeline_for(self.keys[i], state)?))
            })
            .collect()
    }

    fn draw(&mut self, label: &'static str, d: &Draw) -> Result<(), RenderError> {
        let objects = self.objects(d.objects, d.samples)?;
        for b in &d.clear_buffers {
            let buf = self.buffer(*b).clone();
            self.encoder.clear_buffer(&buf, 0, None);
        }
        let group = d.group.map(|g| self.group3(g));
        let views: Vec<(wgpu::TextureView, Option<wgpu::TextureView>)> = d
            .colors
            .iter()
            .map(|c| {
                (
                    self.view(c.view),
                    c.resolve.map(|r| self.view(View::whole(r))),
                )
            })
            .collect();
        let colors: Vec<ColorAttachment<'_>> = d
            .colors
            .iter()
            .zip(&views)
            .map(|(c, (view, resolve))| ColorAttachment {
                view,
                resolve: resolve.as_ref(),
                clear: Some(match c.load {
                    Load::Background { float } => clear_color(self.background, float),
                    Load::Clear(c) => c,
                }),
                store: c.store,
            })
            .collect();
        let depth_view = self.view(View::whole(d.depth.res));
        let stamps = self.timer.next(label);
        self.draws.record(
            &mut self.encoder,
            &colors,
            &DepthAttachment {
                view: &depth_view,
                clear: d.depth.clear,
                store: d.depth.store,
            },
            d.frame,
            &objects,
            group.as_ref(),
            stamps,
        );
        Ok(())
    }

    /// A transparency pass's group 3, made with the layout its variants
    /// were made with.
    fn group3(&self, g: Group3) -> wgpu::BindGroup {
        let i = self.comp.order[0];
        let layout = self
            .r
            .materials
            .layouts_of(&self.keys[i])
            .and_then(|l| l.pass.clone())
            .expect("a transparency pass's variant binds group 3");
        let device = self.device();
        match g {
            Group3::Peel { previous, opaque } => {
                let (prev, opaque) = (
                    self.view(View::whole(previous)),
                    self.view(View::whole(opaque)),
                );
                device.create_bind_group(&wgpu::BindGroupDescriptor {
                    label: Some("peel"),
                    layout: &layout,
                    entries: &[texture(0, &prev), texture(1, &opaque)],
                })
            }
            Group3::Lists {
                counts,
                fragments,
                opaque,
            } => {
                let opaque = self.view(View::whole(opaque));
                device.create_bind_group(&wgpu::BindGroupDescriptor {
                    label: Some("fragment lists"),
                    layout: &layout,
                    entries: &[
                        entry(0, self.buffer(counts).as_entire_binding()),
                        entry(1, self.buffer(fragments).as_entire_binding()),
                        texture(2, &opaque),
                    ],
                })
            }
        }
    }

    /// The first peel's "previous depth" is 0: nothing is in front.
    fn peel_clear(&mut self, label: &'static str, accum: Res, depth: Res) {
        let (accum, depth) = (self.view(View::whole(accum)), self.view(View::whole(depth)));
        let stamps = self.timer.next(label);
        let _ = self.encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("peel depth clear"),
            color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                view: &accum,
                depth_slice: None,
                resolve_target: None,
                ops: wgpu::Operations {
                    load: wgpu::LoadOp::Clear(wgpu::Color::TRANSPARENT),
                    store: wgpu::StoreOp::Store,
                },
            })],
            depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                view: &depth,
                depth_ops: Some(wgpu::Operations {
                    load: wgpu::LoadOp::Clear(0.0),
                    store: wgpu::StoreOp::Store,
                }),
                stencil_ops: None,
            }),
            timestamp_writes: stamps,
            occlusion_query_set: None,
            multiview_mask: None,
        });
    }

    fn full_screen(&mut self, label: &'static str, f: &FullScreenStep) -> Result<(), RenderError> {
        let pass = self.fullscreen(f.key)?;
        enum Bound {
            View(wgpu::TextureView),
            Buffer(wgpu::Buffer),
        }
        let device = self.device();
        let bound: Vec<(u32, Bound)> = f
            .inputs
            .iter()
            .map(|(b, i)| {
                let taps = || self.taps.as_ref().expect("a resolving frame has its taps");
                let x = match i {
                    Input::Texture(v) => Bound::View(self.view(*v)),
                    Input::Array(r) => {
                        Bound::View(self.texture(*r).create_view(&wgpu::TextureViewDescriptor {
                            dimension: Some(wgpu::TextureViewDimension::D2Array),
                            ..Default::default()
                        }))
                    }
                    Input::Buffer(r) => Bound::Buffer(self.buffer(*r).clone()),
                    Input::Taps => Bound::Buffer(taps().taps.clone()),
                    Input::TapRanges(i) => Bound::Buffer(taps().ranges[*i].clone()),
                    Input::Uniform(words) => Bound::Buffer(uniform(device, words)),
                };
                (*b, x)
            })
            .collect();
        let entries: Vec<wgpu::BindGroupEntry<'_>> = bound
            .iter()
            .map(|(b, x)| match x {
                Bound::View(v) => texture(*b, v),
                Bound::Buffer(buf) => entry(*b, buf.as_entire_binding()),
            })
            .collect();
        let out = self.view(f.out);
        let stamps = self.timer.next(label);
        pass.record(device, &mut self.encoder, &entries, &out, f.load, stamps);
        Ok(())
    }

    fn fullscreen(&self, key: FullScreenKey) -> Result<Arc<FullScreen>, RenderError> {
        self.r.fullscreen(key)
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
