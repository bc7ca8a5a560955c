//! One sample frame of a scene: its opaque objects, and its blended ones
//! as the transparency method composites them — in the opaque pass
//! (sorted, unsorted, screen door, stochastic, alpha to coverage), or in
//! passes and targets of their own (under, depth peeling, weighted
//! blended, per-pixel lists) that end in a composite into the frame.

use glaze_pass::CompositePass;
use glaze_scene::Blend;

use super::DEPTH_FORMAT;
use super::draws::{ColorAttachment, DepthAttachment, clear_color};
use super::fullscreen::PassKind;
use super::pipeline::BlendMode;
use super::record::{COLOR, Recorder, entry, texture, view};
use super::transparency::Method;
use crate::RenderError;

use wgpu::TextureUsages as U;

/// Targets and buffers the transparency passes reuse across the frame's
/// sample frames, made when first needed.
#[derive(Default)]
pub(crate) struct Scratch {
    opaque: Option<wgpu::Texture>,
    layer: Option<wgpu::Texture>,
    accum: Option<wgpu::Texture>,
    second: Option<wgpu::Texture>,
    peel_depth: Option<[wgpu::Texture; 2]>,
    lists: Option<Lists>,
}

/// Per-pixel fragment lists.
pub(crate) struct Lists {
    pub counts: wgpu::Buffer,
    pub fragments: wgpu::Buffer,
    pub params: wgpu::Buffer,
    /// Pixels whose fragments overflowed, over every frame.
    pub overflow: wgpu::Buffer,
}

/// Bytes of one stored fragment (`GlazeFragment`: colour, depth, order).
const FRAGMENT_BYTES: u64 = 32;

impl Recorder<'_, '_> {
    fn scratch_target(
        &mut self,
        which: fn(&mut super::scene::Scratch) -> &mut Option<wgpu::Texture>,
        name: &'static str,
        format: wgpu::TextureFormat,
    ) -> wgpu::Texture {
        if let Some(t) = which(&mut self.scratch) {
            return t.clone();
        }
        let t = self.target(name, 1, 1, format, COLOR);
        *which(&mut self.scratch) = Some(t.clone());
        t
    }

    /// Draws sample frame `frame` of the scene into `color` (single
    /// sample), `depth` its depth target.
    pub fn scene_frame(
        &mut self,
        color: &wgpu::TextureView,
        depth: &wgpu::Texture,
        frame: usize,
    ) -> Result<(), RenderError> {
        let depth_view = view(depth);
        match self.comp.method {
            Method::None | Method::Blended | Method::Coverage(_) | Method::AlphaToCoverage => {
                self.one_pass(color, None, &depth_view, frame, 1)
            }
            Method::Under => {
                let opaque = self.opaque_into_scratch(&depth_view, frame)?;
                let format = self.r.gpu().blend_format;
                let layer = self.scratch_target(|s| &mut s.layer, "transparency layer", format);
                let layer_view = view(&layer);
                let draws = self.blended_draws(1)?;
                let stamps = self.timer.next("transparency");
                self.draws.record(
                    &mut self.encoder,
                    &[ColorAttachment {
                        view: &layer_view,
                        resolve: None,
                        clear: Some(wgpu::Color::TRANSPARENT),
                        store: true,
                    }],
                    &DepthAttachment {
                        view: &depth_view,
                        clear: None,
                        store: false,
                    },
                    frame,
                    &draws,
                    None,
                    stamps,
                );
                self.composite_layer(&opaque, &layer_view, color)
            }
            Method::Peel { layers } => self.peel(color, depth, frame, layers),
            Method::Weighted { .. } => self.weighted(color, &depth_view, frame),
            Method::List { capacity } => self.lists(color, &depth_view, frame, capacity),
        }
    }

    /// Opaque objects, then the blended ones where the method draws them
    /// in the same pass, into `color` (`samples` a pixel).
    pub fn one_pass(
        &mut self,
        color: &wgpu::TextureView,
        resolve: Option<&wgpu::TextureView>,
        depth: &wgpu::TextureView,
        frame: usize,
        samples: u32,
    ) -> Result<(), RenderError> {
        let mut draws = self.opaque_draws(samples)?;
        if matches!(
            self.comp.method,
            Method::Blended | Method::Coverage(_) | Method::AlphaToCoverage
        ) {
            draws.extend(self.blended_draws(samples)?);
        }
        let float =
            self.float || resolve.is_some() || samples > 1 && self.r.gpu().msaa_hardware_resolve;
        let stamps = self.timer.next("opaque");
        self.draws.record(
            &mut self.encoder,
            &[ColorAttachment {
                view: color,
                resolve,
                clear: Some(clear_color(self.background, float)),
                // A resolved multisampled target is not read again.
                store: resolve.is_none(),
            }],
            &DepthAttachment {
                view: depth,
                clear: Some(1.0),
                store: false,
            },
            frame,
            &draws,
            None,
            stamps,
        );
        Ok(())
    }

    fn opaque_draws(
        &self,
        samples: u32,
    ) -> Result<Vec<(usize, wgpu::RenderPipeline)>, RenderError> {
        let target = self.frame_target();
        let blend_format = self.r.gpu().blend_format;
        (0..self.scene.objects.len())
            .filter(|&i| self.scene.objects[i].blend == Blend::Opaque)
            .map(|i| {
                let state = self
                    .comp
                    .state(self.scene, i, target, blend_format, samples);
                Ok((i, self.pipeline(i, state)?))
            })
            .collect()
    }

    fn blended_draws(
        &self,
        samples: u32,
    ) -> Result<Vec<(usize, wgpu::RenderPipeline)>, RenderError> {
        let target = self.frame_target();
        let blend_format = self.r.gpu().blend_format;
        self.comp
            .order
            .iter()
            .map(|&i| {
                let state = self
                    .comp
                    .state(self.scene, i, target, blend_format, samples);
                Ok((i, self.pipeline(i, state)?))
            })
            .collect()
    }

    /// The opaque objects alone into the scratch opaque image, the depth
    /// kept for the passes after.
    fn opaque_into_scratch(
        &mut self,
        depth: &wgpu::TextureView,
        frame: usize,
    ) -> Result<wgpu::Texture, RenderError> {
        let format = self.format;
        let opaque = self.scratch_target(|s| &mut s.opaque, "opaque", format);
        let opaque_view = view(&opaque);
        let draws = self.opaque_draws(1)?;
        let float = self.float;
        let stamps = self.timer.next("opaque");
        self.draws.record(
            &mut self.encoder,
            &[ColorAttachment {
                view: &opaque_view,
                resolve: None,
                clear: Some(clear_color(self.background, float)),
                store: true,
            }],
            &DepthAttachment {
                view: depth,
                clear: Some(1.0),
                store: true,
            },
            frame,
            &draws,
            None,
            stamps,
        );
        Ok(opaque)
    }

    /// Depth peeling (Everitt 2001): each peel draws the blended objects
    /// into a fresh depth buffer, keeping only fragments behind the last
    /// peel's depth and in front of the opaque depth — the nearest such
    /// fragment of every pixel — and adds it under the peels before it.
    fn peel(
        &mut self,
        color: &wgpu::TextureView,
        depth: &wgpu::Texture,
        frame: usize,
        layers: u32,
    ) -> Result<(), RenderError> {
        let depth_view = view(depth);
        let opaque = self.opaque_into_scratch(&depth_view, frame)?;
        let format = self.r.gpu().blend_format;
        let layer = self.scratch_target(|s| &mut s.layer, "peel", format);
        let accum = self.scratch_target(|s| &mut s.accum, "peeled layers", format);
        if self.scratch.peel_depth.is_none() {
            let usage = U::RENDER_ATTACHMENT | U::TEXTURE_BINDING;
            self.scratch.peel_depth = Some([
                self.target("peel depth", 1, 1, DEPTH_FORMAT, usage),
                self.target("peel depth", 1, 1, DEPTH_FORMAT, usage),
            ]);
        }
        let depths = self.scratch.peel_depth.clone().expect("made above");
        let (layer_view, accum_view) = (view(&layer), view(&accum));
        // The first peel's "previous depth" is 0: nothing is in front.
        let stamps = self.timer.next("peel clear");
        {
            let _ = self.encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some("peel depth clear"),
                color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                    view: &accum_view,
                    depth_slice: None,
                    resolve_target: None,
                    ops: wgpu::Operations {
                        load: wgpu::LoadOp::Clear(wgpu::Color::TRANSPARENT),
                        store: wgpu::StoreOp::Store,
                    },
                })],
                depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                    view: &view(&depths[0]),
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
        let draws = self.blended_draws(1)?;
        let group_layout = self.pass_group_layout();
        let copy = self.fullscreen(
            PassKind::Composite(CompositePass::Copy),
            glaze_pass::Source::Float,
            format,
            BlendMode::Under,
        )?;
        for k in 0..layers as usize {
            let (prev, next) = (&depths[k % 2], &depths[(k + 1) % 2]);
            let (prev_view, next_view, opaque_depth) = (view(prev), view(next), view(depth));
            let group = self.device().create_bind_group(&wgpu::BindGroupDescriptor {
                label: Some("peel"),
                layout: &group_layout,
                entries: &[texture(0, &prev_view), texture(1, &opaque_depth)],
            });
            let stamps = self.timer.next("peel");
            self.draws.record(
                &mut self.encoder,
                &[ColorAttachment {
                    view: &layer_view,
                    resolve: None,
                    clear: Some(wgpu::Color::TRANSPARENT),
                    store: true,
                }],
                &DepthAttachment {
                    view: &next_view,
                    clear: Some(1.0),
                    store: true,
                },
                frame,
                &draws,
                Some(&group),
                stamps,
            );
            let stamps = self.timer.next("peel under");
            copy.record(
                &self.r.gpu().device,
                &mut self.encoder,
                &[texture(1, &layer_view)],
                &accum_view,
                true,
                stamps,
            );
        }
        self.composite_layer(&opaque, &accum_view, color)
    }

    /// A premultiplied layer over the opaque image, into `color`.
    fn composite_layer(
        &mut self,
        opaque: &wgpu::Texture,
        layer: &wgpu::TextureView,
        color: &wgpu::TextureView,
    ) -> Result<(), RenderError> {
        let o = view(opaque);
        self.run(
            PassKind::Composite(CompositePass::Layer),
            "composite",
            &[texture(0, &o), texture(1, layer)],
            color,
        )
    }

    /// Weighted blended OIT: the blended objects accumulated (and their
    /// revealage or count) in one pass, then composited.
    fn weighted(
        &mut self,
        color: &wgpu::TextureView,
        depth: &wgpu::TextureView,
        frame: usize,
    ) -> Result<(), RenderError> {
        let Method::Weighted {
            weight,
            format,
            second,
        } = self.comp.method
        else {
            unreachable!("weighted frames only")
        };
        let opaque = self.opaque_into_scratch(depth, frame)?;
        let accum = self.scratch_target(|s| &mut s.accum, "weighted accumulation", format);
        let accum_view = view(&accum);
        let second_tex = second.map(|f| self.scratch_target(|s| &mut s.second, "revealage", f));
        let second_view = second_tex.as_ref().map(view);
        let reveal = weight == glaze_scene::WeightFn::McGuireBavoil;
        let mut colors = vec![ColorAttachment {
            view: &accum_view,
            resolve: None,
            clear: Some(wgpu::Color::TRANSPARENT),
            store: true,
        }];
        if let Some(v) = &second_view {
            // Revealage starts at 1 (all revealed), the count at 0.
            let c = if reveal { 1.0 } else { 0.0 };
            colors.push(ColorAttachment {
                view: v,
                resolve: None,
                clear: Some(wgpu::Color {
                    r: c,
                    g: c,
                    b: c,
                    a: c,
                }),
                store: true,
            });
        }
        let draws = self.blended_draws(1)?;
        let stamps = self.timer.next("transparency");
        self.draws.record(
            &mut self.encoder,
            &colors,
            &DepthAttachment {
                view: depth,
                clear: None,
                store: false,
            },
            frame,
            &draws,
            None,
            stamps,
        );
        // The largest finite value of the accumulation format.
        let limit = match format {
            wgpu::TextureFormat::Rgba16Float => 65504.0f32,
            _ => f32::MAX,
        };
        let limit_buf = super::antialias::uniform(self.device(), &[limit.to_le_bytes()]);
        let o = view(&opaque);
        let mut entries = vec![
            texture(0, &o),
            texture(1, &accum_view),
            entry(3, limit_buf.as_entire_binding()),
        ];
        if let Some(v) = &second_view {
            entries.push(texture(2, v));
        }
        let pass = self.comp.composite().expect("weighted composites");
        self.run(PassKind::Composite(pass), "composite", &entries, color)
    }

    /// Per-pixel lists: the blended fragments appended to storage (up to
    /// `capacity` a pixel, the rest counted), sorted and composited by the
    /// resolve.
    fn lists(
        &mut self,
        color: &wgpu::TextureView,
        depth: &wgpu::TextureView,
        frame: usize,
        capacity: u32,
    ) -> Result<(), RenderError> {
        let opaque = self.opaque_into_scratch(depth, frame)?;
        let (w, h) = self.size;
        if self.scratch.lists.is_none() {
            let device = self.device();
            let pixels = w as u64 * h as u64;
            let storage = |label, size: u64| {
                device.create_buffer(&wgpu::BufferDescriptor {
                    label: Some(label),
                    size: size.max(16),
                    usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_DST,
                    mapped_at_creation: false,
                })
            };
            let lists = Lists {
                counts: storage("fragment counts", 4 * pixels),
                fragments: storage("fragments", FRAGMENT_BYTES * capacity as u64 * pixels),
                params: super::antialias::uniform(
                    device,
                    &[w.to_le_bytes(), capacity.to_le_bytes()],
                ),
                overflow: device.create_buffer(&wgpu::BufferDescriptor {
                    label: Some("list overflow"),
                    size: 16,
                    usage: wgpu::BufferUsages::STORAGE
                        | wgpu::BufferUsages::COPY_SRC
                        | wgpu::BufferUsages::COPY_DST,
                    mapped_at_creation: false,
                }),
            };
            self.targets.buffer("fragment counts", 4 * pixels);
            self.targets
                .buffer("fragments", FRAGMENT_BYTES * capacity as u64 * pixels);
            self.scratch.lists = Some(lists);
        }
        let lists = self.scratch.lists.as_ref().expect("made above");
        let (counts, fragments, params, overflow) = (
            lists.counts.clone(),
            lists.fragments.clone(),
            lists.params.clone(),
            lists.overflow.clone(),
        );
        self.encoder.clear_buffer(&counts, 0, None);
        let layout = self.pass_group_layout();
        let group = self.device().create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("fragment lists"),
            layout: &layout,
            entries: &[
                entry(0, counts.as_entire_binding()),
                entry(1, fragments.as_entire_binding()),
            ],
        });
        let draws = self.blended_draws(1)?;
        let stamps = self.timer.next("transparency");
        self.draws.record(
            &mut self.encoder,
            &[],
            &DepthAttachment {
                view: depth,
                clear: None,
                store: false,
            },
            frame,
            &draws,
            Some(&group),
            stamps,
        );
        let o = view(&opaque);
        self.run(
            PassKind::Composite(CompositePass::List),
            "list resolve",
            &[
                texture(0, &o),
                entry(1, counts.as_entire_binding()),
                entry(2, fragments.as_entire_binding()),
                entry(3, params.as_entire_binding()),
                entry(4, overflow.as_entire_binding()),
            ],
            color,
        )
    }

    /// The group-3 layout the blended objects' variants were made with.
    fn pass_group_layout(&self) -> wgpu::BindGroupLayout {
        let i = self.comp.order[0];
        self.r
            .materials
            .layouts_of(&self.keys[i])
            .and_then(|l| l.pass.clone())
            .expect("a transparency pass's variant binds group 3")
    }

    /// The list overflow counter, if the frame used lists.
    pub fn list_overflow(&self) -> Option<wgpu::Buffer> {
        self.scratch.lists.as_ref().map(|l| l.overflow.clone())
    }
}
