//! The frame as a declared pass graph: the textures and buffers a frame
//! allocates and the passes that read and write them, in recording order,
//! built once per frame shape (`FrameShape`: the sampling, the
//! transparency method, the shadow views, the output). The recording
//! (`execute.rs`), the timestamp labels and their count, and the targets
//! the report lists all read the same graph, so they cannot disagree.
//!
//! The builder follows what each sampling and transparency method needs:
//! a sampling decides which sample frames are drawn and into what, and how
//! they become one colour per pixel; inside each sample frame the
//! transparency method decides the scene's passes (one pass, or the opaque
//! objects into a scratch image, then layers, peels, an accumulation or
//! fragment lists, then a composite). Scratch targets are declared once
//! and shared by every sample frame.

use glaze_pass::{AaPass, CompositePass, Source};
use wgpu::TextureUsages as U;

use super::fullscreen::{FullScreenKey, PassKind};
use super::pipeline::{BITS_FORMAT, BlendMode, DEPTH_FORMAT, FLOAT_FORMAT, HALF_FORMAT};
use super::transparency::Method;

/// A texture or buffer of the graph, by index.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub(crate) struct Res(pub usize);

/// What a frame allocates.
#[derive(Clone, Debug, PartialEq)]
pub(crate) enum Resource {
    Texture {
        name: &'static str,
        layers: u32,
        samples: u32,
        format: wgpu::TextureFormat,
        usage: U,
        /// Read before anything writes it: wgpu zero-initialises it (the
        /// accumulation's first sum).
        zeroed: bool,
    },
    /// A storage buffer (at least 16 bytes); `reported` ones are listed
    /// among the frame's targets with `bytes`.
    Buffer {
        name: &'static str,
        bytes: u64,
        usage: wgpu::BufferUsages,
        reported: bool,
        /// Read (and added to) before anything else writes it: wgpu
        /// zero-initialises it (the lists' overflow count, summed over
        /// the frame's sample frames).
        zeroed: bool,
    },
}

/// A texture as a pass attaches or reads it: whole, or one layer of an
/// array.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct View {
    pub res: Res,
    pub layer: Option<u32>,
}

impl View {
    pub fn whole(res: Res) -> Self {
        Self { res, layer: None }
    }
}

/// Which objects a scene pass draws, in this order.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Objects {
    Opaque,
    Blended,
    /// The opaque objects, then the blended ones in the method's order.
    OpaqueThenBlended,
}

/// How a colour attachment starts.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum Load {
    /// The scene's background, as floats or as f32 bits.
    Background {
        float: bool,
    },
    Clear(wgpu::Color),
}

#[derive(Clone, Debug, PartialEq)]
pub(crate) struct ColorOut {
    pub view: View,
    pub resolve: Option<Res>,
    pub load: Load,
    pub store: bool,
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct DepthOut {
    pub res: Res,
    /// `None`: tested against what an earlier pass left.
    pub clear: Option<f32>,
    pub store: bool,
}

/// What a transparency pass's variants bind at group 3.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Group3 {
    Peel {
        previous: Res,
        opaque: Res,
    },
    /// The lists and the opaque depth their fragments test against (the
    /// pass's depth attachment too, read-only).
    Lists {
        counts: Res,
        fragments: Res,
        opaque: Res,
    },
}

/// Objects of the scene drawn for one sample frame.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Draw {
    pub frame: usize,
    pub objects: Objects,
    pub samples: u32,
    pub colors: Vec<ColorOut>,
    pub depth: DepthOut,
    pub group: Option<Group3>,
    /// Buffers zeroed before the pass (the lists' counts).
    pub clear_buffers: Vec<Res>,
}

/// What a full-screen pass binds.
#[derive(Clone, Debug, PartialEq)]
pub(crate) enum Input {
    Texture(View),
    /// A layered texture as one `texture_2d_array`.
    Array(Res),
    Buffer(Res),
    /// The resolve's taps and the ranges of frame `i` (`ranges[0]` for
    /// SSAA, which resolves every frame at once).
    Taps,
    TapRanges(usize),
    /// A small uniform of 32-bit words.
    Uniform(Vec<[u8; 4]>),
}

#[derive(Clone, Debug, PartialEq)]
pub(crate) struct FullScreenStep {
    pub key: FullScreenKey,
    pub inputs: Vec<(u32, Input)>,
    pub out: View,
    /// Blend onto what the target holds (else clear it).
    pub load: bool,
}

#[derive(Clone, Debug, PartialEq)]
pub(crate) enum Step {
    /// Shadow view `view`'s depth pass into the kept maps.
    Shadow {
        view: usize,
    },
    /// The maps' layers copied into the buffer the variants read: a copy,
    /// not a pass (not timed).
    ShadowCopy,
    Draw(Draw),
    /// The first peel's "previous depth" cleared to 0 (nothing in front)
    /// and the peels' accumulation to transparent.
    PeelClear {
        accum: Res,
        depth: Res,
    },
    FullScreen(FullScreenStep),
    /// The display encoding into 8-bit texels.
    Encode {
        from: Res,
        to: Res,
    },
}

#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Pass {
    /// The timestamp label; the report's times sum passes by it.
    pub label: &'static str,
    pub step: Step,
}

impl Pass {
    /// Whether it is a render pass with timestamps.
    pub fn timed(&self) -> bool {
        self.step != Step::ShadowCopy
    }

    /// The graph's textures and buffers it reads.
    pub fn reads(&self) -> Vec<Res> {
        match &self.step {
            Step::Shadow { .. } | Step::ShadowCopy | Step::PeelClear { .. } => Vec::new(),
            Step::Draw(d) => {
                let mut r = Vec::new();
                // A depth loaded, not cleared, is read.
                if d.depth.clear.is_none() {
                    r.push(d.depth.res);
                }
                match d.group {
                    Some(Group3::Peel { previous, opaque }) => r.extend([previous, opaque]),
                    // The counts are zeroed before the pass; the fragments
                    // are written where the counts say.
                    Some(Group3::Lists { opaque, .. }) => r.push(opaque),
                    None => {}
                }
                r
            }
            Step::FullScreen(f) => {
                let mut r: Vec<Res> = f
                    .inputs
                    .iter()
                    .filter_map(|(_, i)| match i {
                        Input::Texture(v) => Some(v.res),
                        Input::Array(r) | Input::Buffer(r) => Some(*r),
                        _ => None,
                    })
                    .collect();
                if f.load {
                    r.push(f.out.res);
                }
                r
            }
            Step::Encode { from, .. } => vec![*from],
        }
    }

    /// The graph's textures and buffers it writes.
    pub fn writes(&self) -> Vec<Res> {
        match &self.step {
            Step::Shadow { .. } | Step::ShadowCopy => Vec::new(),
            Step::Draw(d) => {
                let mut w: Vec<Res> = d.colors.iter().map(|c| c.view.res).collect();
                w.extend(d.colors.iter().filter_map(|c| c.resolve));
                if d.depth.store || d.depth.clear.is_some() {
                    w.push(d.depth.res);
                }
                if let Some(Group3::Lists {
                    counts, fragments, ..
                }) = d.group
                {
                    w.extend([counts, fragments]);
                }
                w.extend(&d.clear_buffers);
                w
            }
            Step::PeelClear { accum, depth } => vec![*accum, *depth],
            Step::FullScreen(f) => {
                let mut w = vec![f.out.res];
                // The list resolve counts overflowing pixels into its
                // buffer at binding 4.
                w.extend(f.inputs.iter().filter_map(|(b, i)| match (b, i) {
                    (4, Input::Buffer(r)) => Some(*r),
                    _ => None,
                }));
                w
            }
            Step::Encode { to, .. } => vec![*to],
        }
    }
}

/// How the frame's samples are taken (from `Sampling` and the device).
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum SamplingShape {
    Single,
    /// FXAA's threshold, relative threshold and subpixel amount.
    Morphological([f32; 3]),
    /// SSAA: every frame into a layer, resolved at once.
    Held {
        frames: usize,
    },
    /// The accumulation buffer.
    Accumulated {
        frames: usize,
    },
    /// Multisampled, resolved by glaze's box pass.
    Msaa {
        samples: u32,
    },
    /// Multisampled into half floats resolved by the hardware (GL).
    MsaaHardware {
        samples: u32,
    },
}

/// Everything the graph depends on; equal shapes give equal graphs.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct FrameShape {
    pub width: u32,
    pub height: u32,
    pub sampling: SamplingShape,
    pub method: Method,
    /// The frame's texel format: glaze's f32 target (its bits on GL), or
    /// the blend format where the frame blends in its own target and
    /// that cannot.
    pub format: wgpu::TextureFormat,
    /// glaze's own f32 (or f32-bits) target: the frame is widened into it
    /// at the end when `format` differs.
    pub default_format: wgpu::TextureFormat,
    /// The device's blendable float format (transparency layers).
    pub blend_format: wgpu::TextureFormat,
    pub shadow_views: usize,
    /// The encode pass's 8-bit format, when the frame is encoded for
    /// display.
    pub encode: Option<wgpu::TextureFormat>,
}

impl FrameShape {
    /// Whether the frame's texels are floats (else f32 bits in integers).
    pub fn float(&self) -> bool {
        self.format != BITS_FORMAT
    }

    /// How full-screen passes read the frame's texels.
    pub fn source(&self) -> Source {
        if self.float() {
            Source::Float
        } else {
            Source::Bits
        }
    }

    /// Whether pipelines draw into glaze's own target (else a blend
    /// target of `format`).
    pub fn frame_is_default(&self) -> bool {
        self.format == FLOAT_FORMAT || self.format == BITS_FORMAT
    }
}

/// Which tap buffers the frame's resolve reads.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Taps {
    /// Every tap at once (SSAA).
    All,
    /// Each frame's taps (the accumulation buffer).
    PerFrame,
}

#[derive(Clone, Debug, PartialEq)]
pub(crate) struct FrameGraph {
    pub resources: Vec<Resource>,
    pub passes: Vec<Pass>,
    /// What is read back: the linear frame, or the encoded one.
    pub output: Res,
    /// The linear frame (the encode pass's input, where there is one): a
    /// display frame is checked for NaN and infinity in it, as 8-bit codes
    /// cannot tell.
    pub linear: Res,
    /// Bytes a texel of `output`.
    pub output_texel: u32,
    /// The lists' overflow counter, read back with the frame.
    pub overflow: Option<Res>,
    pub taps: Option<Taps>,
}

/// Colour targets: drawn into, copied from, read by a later pass.
pub(crate) const COLOR: U = U::RENDER_ATTACHMENT
    .union(U::COPY_SRC)
    .union(U::TEXTURE_BINDING);

/// Bytes of one stored fragment (`GlazeFragment`: colour, depth, order).
pub(crate) const FRAGMENT_BYTES: u64 = 32;

impl FrameGraph {
    /// What a frame of `width` × `height` allocates, resource by
    /// resource: `(name, bytes)` (texels × layers × samples, wgpu's
    /// theoretical footprint; a driver may pad more).
    pub fn bytes(&self, width: u32, height: u32) -> Vec<(&'static str, u64)> {
        self.resources
            .iter()
            .map(|r| match r {
                Resource::Texture {
                    name,
                    layers,
                    samples,
                    format,
                    ..
                } => {
                    let layer = format.theoretical_memory_footprint(wgpu::Extent3d {
                        width,
                        height,
                        depth_or_array_layers: 1,
                    });
                    (*name, layer * u64::from(*layers) * u64::from(*samples))
                }
                Resource::Buffer { name, bytes, .. } => (*name, *bytes),
            })
            .collect()
    }

    /// The graph of a frame of this shape.
    pub fn build(shape: &FrameShape) -> Self {
        let mut b = Builder {
            s: shape,
            g: FrameGraph {
                resources: Vec::new(),
                passes: Vec::new(),
                output: Res(0),
                linear: Res(0),
                output_texel: 16,
                overflow: None,
                taps: None,
            },
            scratch: Scratch::default(),
        };
        for view in 0..shape.shadow_views {
            b.pass("shadow", Step::Shadow { view });
        }
        if shape.shadow_views > 0 {
            b.pass("shadow copy", Step::ShadowCopy);
        }
        let mut out = match shape.sampling {
            SamplingShape::Single => b.single(),
            SamplingShape::Morphological(params) => b.morphological(params),
            SamplingShape::Held { frames } => b.held(frames),
            SamplingShape::Accumulated { frames } => b.accumulated(frames),
            SamplingShape::Msaa { samples } => b.msaa(samples),
            SamplingShape::MsaaHardware { samples } => b.msaa_hardware(samples),
        };
        if shape.format != shape.default_format {
            // Blended in half floats (GL): widened into glaze's f32 bits.
            let wide = b.texture("color", 1, 1, shape.default_format, COLOR);
            b.pass(
                "widen",
                Step::FullScreen(FullScreenStep {
                    key: FullScreenKey {
                        kind: PassKind::Aa(AaPass::Widen),
                        source: Source::Bits,
                        format: shape.default_format,
                        blend: BlendMode::Replace,
                    },
                    inputs: vec![(0, Input::Texture(View::whole(out)))],
                    out: View::whole(wide),
                    load: false,
                }),
            );
            out = wide;
        }
        b.g.linear = out;
        if let Some(format) = shape.encode {
            let display = b.texture("display", 1, 1, format, U::RENDER_ATTACHMENT | U::COPY_SRC);
            b.pass(
                "encode",
                Step::Encode {
                    from: out,
                    to: display,
                },
            );
            out = display;
            b.g.output_texel = 4;
        }
        b.g.output = out;
        debug_assert_eq!(b.g.unwritten_read(), None, "{shape:?}");
        b.g
    }

    /// The passes that write timestamps, in order: their count sizes the
    /// query set, their labels name the times.
    pub fn timed(&self) -> impl Iterator<Item = &Pass> {
        self.passes.iter().filter(|p| p.timed())
    }

    /// A pass that reads what no earlier pass wrote (nor wgpu zeroed), if
    /// any: the graph's own consistency, checked by the tests for every
    /// shape.
    pub fn unwritten_read(&self) -> Option<(usize, Res)> {
        let mut written: Vec<bool> = self
            .resources
            .iter()
            .map(|r| {
                matches!(
                    r,
                    Resource::Texture { zeroed: true, .. } | Resource::Buffer { zeroed: true, .. }
                )
            })
            .collect();
        for (i, p) in self.passes.iter().enumerate() {
            if let Some(r) = p.reads().into_iter().find(|r| !written[r.0]) {
                return Some((i, r));
            }
            for w in p.writes() {
                written[w.0] = true;
            }
        }
        (!written[self.output.0]).then_some((self.passes.len(), self.output))
    }
}

/// Targets the transparency passes share across a frame's sample frames,
/// declared when first needed.
#[derive(Default)]
struct Scratch {
    opaque: Option<Res>,
    layer: Option<Res>,
    accum: Option<Res>,
    second: Option<Res>,
    peel_depth: Option<[Res; 2]>,
    /// The list pass's own depth attachment.
    list_depth: Option<Res>,
    lists: Option<[Res; 3]>,
}

struct Builder<'s> {
    s: &'s FrameShape,
    g: FrameGraph,
    scratch: Scratch,
}

impl Builder<'_> {
    fn texture(
        &mut self,
        name: &'static str,
        layers: u32,
        samples: u32,
        format: wgpu::TextureFormat,
        usage: U,
    ) -> Res {
        self.g.resources.push(Resource::Texture {
            name,
            layers,
            samples,
            format,
            usage,
            zeroed: false,
        });
        Res(self.g.resources.len() - 1)
    }

    fn buffer(
        &mut self,
        name: &'static str,
        bytes: u64,
        usage: wgpu::BufferUsages,
        reported: bool,
    ) -> Res {
        self.g.resources.push(Resource::Buffer {
            name,
            bytes,
            usage,
            reported,
            zeroed: false,
        });
        Res(self.g.resources.len() - 1)
    }

    fn pass(&mut self, label: &'static str, step: Step) {
        self.g.passes.push(Pass { label, step });
    }

    /// A full-screen pass over the frame's texels into `out`.
    fn run(&mut self, kind: PassKind, label: &'static str, inputs: Vec<(u32, Input)>, out: View) {
        let key = FullScreenKey {
            kind,
            source: self.s.source(),
            format: self.s.format,
            blend: BlendMode::Replace,
        };
        self.pass(
            label,
            Step::FullScreen(FullScreenStep {
                key,
                inputs,
                out,
                load: false,
            }),
        );
    }

    fn depth_target(&mut self) -> Res {
        // Depth peeling and the lists' fragments read the opaque depth.
        let usage = if matches!(self.s.method, Method::Peel { .. } | Method::List { .. }) {
            U::RENDER_ATTACHMENT | U::TEXTURE_BINDING
        } else {
            U::RENDER_ATTACHMENT
        };
        self.texture("depth", 1, 1, DEPTH_FORMAT, usage)
    }

    /// One sample at each pixel centre: the frame as it always was.
    fn single(&mut self) -> Res {
        let color = self.texture("color", 1, 1, self.s.format, COLOR);
        let depth = self.depth_target();
        self.scene_frame(View::whole(color), depth, 0);
        color
    }

    fn morphological(&mut self, params: [f32; 3]) -> Res {
        let color = self.single();
        let out = self.texture("antialiased", 1, 1, self.s.format, COLOR);
        self.run(
            PassKind::Aa(AaPass::Morphological),
            "morphological",
            vec![
                (0, Input::Texture(View::whole(color))),
                (2, Input::Uniform(params.map(f32::to_le_bytes).to_vec())),
            ],
            View::whole(out),
        );
        out
    }

    /// SSAA: every frame into a layer of one array, resolved at once.
    fn held(&mut self, n: usize) -> Res {
        let frames = self.texture(
            "sample frames",
            n as u32,
            1,
            self.s.format,
            U::RENDER_ATTACHMENT | U::TEXTURE_BINDING,
        );
        let depth = self.depth_target();
        for f in 0..n {
            let layer = View {
                res: frames,
                layer: Some(f as u32),
            };
            self.scene_frame(layer, depth, f);
        }
        self.g.taps = Some(Taps::All);
        let out = self.texture("color", 1, 1, self.s.format, COLOR);
        self.run(
            PassKind::Aa(AaPass::Resolve),
            "resolve",
            vec![
                (0, Input::Array(frames)),
                (1, Input::Taps),
                (2, Input::TapRanges(0)),
            ],
            View::whole(out),
        );
        out
    }

    /// The accumulation buffer: each frame drawn, then added through its
    /// taps into an f32 sum, ping-ponged (the first reads wgpu's
    /// zero-initialised texture).
    fn accumulated(&mut self, n: usize) -> Res {
        let frame = self.texture(
            "sample frame",
            1,
            1,
            self.s.format,
            U::RENDER_ATTACHMENT | U::TEXTURE_BINDING,
        );
        let depth = self.depth_target();
        let sums = [
            self.texture("accumulation", 1, 1, self.s.format, COLOR),
            self.texture("accumulation", 1, 1, self.s.format, COLOR),
        ];
        if let Resource::Texture { zeroed, .. } = &mut self.g.resources[sums[0].0] {
            *zeroed = true;
        }
        self.g.taps = Some(Taps::PerFrame);
        for f in 0..n {
            self.scene_frame(View::whole(frame), depth, f);
            self.run(
                PassKind::Aa(AaPass::Accumulate),
                "accumulate",
                vec![
                    (0, Input::Texture(View::whole(frame))),
                    (1, Input::Taps),
                    (2, Input::TapRanges(f)),
                    (3, Input::Texture(View::whole(sums[f % 2]))),
                ],
                View::whole(sums[(f + 1) % 2]),
            );
        }
        sums[n % 2]
    }

    /// MSAA into glaze's f32 target, resolved by glaze's box pass.
    fn msaa(&mut self, samples: u32) -> Res {
        let color = self.texture(
            "color (multisampled)",
            1,
            samples,
            self.s.format,
            U::RENDER_ATTACHMENT | U::TEXTURE_BINDING,
        );
        let depth = self.texture(
            "depth (multisampled)",
            1,
            samples,
            DEPTH_FORMAT,
            U::RENDER_ATTACHMENT,
        );
        self.one_pass(View::whole(color), None, depth, 0, samples);
        let out = self.texture("color", 1, 1, self.s.format, COLOR);
        self.run(
            PassKind::Aa(AaPass::MsaaResolve),
            "msaa-resolve",
            vec![
                (0, Input::Texture(View::whole(color))),
                (2, Input::Uniform(vec![samples.to_le_bytes()])),
            ],
            View::whole(out),
        );
        out
    }

    /// MSAA where a multisampled texture cannot be bound (wgpu's GL,
    /// gfx-rs/wgpu#6084): a half-float renderbuffer resolved by the
    /// hardware, widened into the frame's texels.
    fn msaa_hardware(&mut self, samples: u32) -> Res {
        let color = self.texture(
            "color (multisampled)",
            1,
            samples,
            HALF_FORMAT,
            U::RENDER_ATTACHMENT,
        );
        let depth = self.texture(
            "depth (multisampled)",
            1,
            samples,
            DEPTH_FORMAT,
            U::RENDER_ATTACHMENT,
        );
        let resolved = self.texture(
            "resolved",
            1,
            1,
            HALF_FORMAT,
            U::RENDER_ATTACHMENT | U::TEXTURE_BINDING,
        );
        self.one_pass(View::whole(color), Some(resolved), depth, 0, samples);
        let out = self.texture("color", 1, 1, self.s.format, COLOR);
        self.run(
            PassKind::Aa(AaPass::Widen),
            "widen",
            vec![(0, Input::Texture(View::whole(resolved)))],
            View::whole(out),
        );
        out
    }

    /// Sample frame `frame` of the scene into `color` (single sample),
    /// `depth` its depth target, as the transparency method draws it.
    fn scene_frame(&mut self, color: View, depth: Res, frame: usize) {
        match self.s.method {
            Method::None | Method::Blended | Method::Coverage(_) | Method::AlphaToCoverage => {
                self.one_pass(color, None, depth, frame, 1)
            }
            Method::Under => {
                let opaque = self.opaque_into_scratch(depth, frame);
                let layer = self.scratch_layer("transparency layer", self.s.blend_format);
                self.pass(
                    "transparency",
                    Step::Draw(Draw {
                        frame,
                        objects: Objects::Blended,
                        samples: 1,
                        colors: vec![ColorOut {
                            view: View::whole(layer),
                            resolve: None,
                            load: Load::Clear(wgpu::Color::TRANSPARENT),
                            store: true,
                        }],
                        depth: DepthOut {
                            res: depth,
                            clear: None,
                            store: false,
                        },
                        group: None,
                        clear_buffers: Vec::new(),
                    }),
                );
                self.composite_layer(opaque, layer, color);
            }
            Method::Peel { layers } => self.peel(color, depth, frame, layers),
            Method::Weighted { .. } => self.weighted(color, depth, frame),
            Method::List { capacity } => self.lists(color, depth, frame, capacity),
        }
    }

    /// Opaque objects, then the blended ones where the method draws them
    /// in the same pass, into `color` (`samples` a pixel).
    fn one_pass(
        &mut self,
        color: View,
        resolve: Option<Res>,
        depth: Res,
        frame: usize,
        samples: u32,
    ) {
        let objects = match self.s.method {
            Method::Blended | Method::Coverage(_) | Method::AlphaToCoverage => {
                Objects::OpaqueThenBlended
            }
            _ => Objects::Opaque,
        };
        let float = self.s.float()
            || resolve.is_some()
            || samples > 1 && matches!(self.s.sampling, SamplingShape::MsaaHardware { .. });
        self.pass(
            "opaque",
            Step::Draw(Draw {
                frame,
                objects,
                samples,
                colors: vec![ColorOut {
                    view: color,
                    resolve,
                    load: Load::Background { float },
                    // A resolved multisampled target is not read again.
                    store: resolve.is_none(),
                }],
                depth: DepthOut {
                    res: depth,
                    clear: Some(1.0),
                    store: false,
                },
                group: None,
                clear_buffers: Vec::new(),
            }),
        );
    }

    fn scratch(
        &mut self,
        which: fn(&mut Scratch) -> &mut Option<Res>,
        name: &'static str,
        format: wgpu::TextureFormat,
    ) -> Res {
        if let Some(r) = *which(&mut self.scratch) {
            return r;
        }
        let r = self.texture(name, 1, 1, format, COLOR);
        *which(&mut self.scratch) = Some(r);
        r
    }

    fn scratch_layer(&mut self, name: &'static str, format: wgpu::TextureFormat) -> Res {
        self.scratch(|s| &mut s.layer, name, format)
    }

    /// The opaque objects alone into the scratch opaque image, the depth
    /// kept for the passes after.
    fn opaque_into_scratch(&mut self, depth: Res, frame: usize) -> Res {
        let opaque = self.scratch(|s| &mut s.opaque, "opaque", self.s.format);
        let float = self.s.float();
        self.pass(
            "opaque",
            Step::Draw(Draw {
                frame,
                objects: Objects::Opaque,
                samples: 1,
                colors: vec![ColorOut {
                    view: View::whole(opaque),
                    resolve: None,
                    load: Load::Background { float },
                    store: true,
                }],
                depth: DepthOut {
                    res: depth,
                    clear: Some(1.0),
                    store: true,
                },
                group: None,
                clear_buffers: Vec::new(),
            }),
        );
        opaque
    }

    /// A premultiplied layer over the opaque image, into `color`.
    fn composite_layer(&mut self, opaque: Res, layer: Res, color: View) {
        self.run(
            PassKind::Composite(CompositePass::Layer),
            "composite",
            vec![
                (0, Input::Texture(View::whole(opaque))),
                (1, Input::Texture(View::whole(layer))),
            ],
            color,
        );
    }

    /// Depth peeling (Everitt 2001): each peel draws the blended objects
    /// into a fresh depth buffer, keeping only fragments behind the last
    /// peel's depth and in front of the opaque depth — the nearest such
    /// fragment of every pixel — and adds it under the peels before it.
    fn peel(&mut self, color: View, depth: Res, frame: usize, layers: u32) {
        let opaque = self.opaque_into_scratch(depth, frame);
        let format = self.s.blend_format;
        let layer = self.scratch_layer("peel", format);
        let accum = self.scratch(|s| &mut s.accum, "peeled layers", format);
        let depths = match self.scratch.peel_depth {
            Some(d) => d,
            None => {
                let usage = U::RENDER_ATTACHMENT | U::TEXTURE_BINDING;
                let d = [
                    self.texture("peel depth", 1, 1, DEPTH_FORMAT, usage),
                    self.texture("peel depth", 1, 1, DEPTH_FORMAT, usage),
                ];
                self.scratch.peel_depth = Some(d);
                d
            }
        };
        self.pass(
            "peel clear",
            Step::PeelClear {
                accum,
                depth: depths[0],
            },
        );
        for k in 0..layers as usize {
            self.pass(
                "peel",
                Step::Draw(Draw {
                    frame,
                    objects: Objects::Blended,
                    samples: 1,
                    colors: vec![ColorOut {
                        view: View::whole(layer),
                        resolve: None,
                        load: Load::Clear(wgpu::Color::TRANSPARENT),
                        store: true,
                    }],
                    depth: DepthOut {
                        res: depths[(k + 1) % 2],
                        clear: Some(1.0),
                        store: true,
                    },
                    group: Some(Group3::Peel {
                        previous: depths[k % 2],
                        opaque: depth,
                    }),
                    clear_buffers: Vec::new(),
                }),
            );
            self.pass(
                "peel under",
                Step::FullScreen(FullScreenStep {
                    key: FullScreenKey {
                        kind: PassKind::Composite(CompositePass::Copy),
                        source: Source::Float,
                        format,
                        blend: BlendMode::Under,
                    },
                    inputs: vec![(1, Input::Texture(View::whole(layer)))],
                    out: View::whole(accum),
                    load: true,
                }),
            );
        }
        self.composite_layer(opaque, accum, color);
    }

    /// Weighted blended OIT: the blended objects accumulated (and their
    /// revealage or count) in one pass, then composited.
    fn weighted(&mut self, color: View, depth: Res, frame: usize) {
        let Method::Weighted {
            weight,
            format,
            second,
        } = self.s.method
        else {
            unreachable!("weighted frames only")
        };
        let opaque = self.opaque_into_scratch(depth, frame);
        let accum = self.scratch(|s| &mut s.accum, "weighted accumulation", format);
        let second = second.map(|f| self.scratch(|s| &mut s.second, "revealage", f));
        let reveal = weight == glaze_scene::WeightFn::McGuireBavoil;
        let mut colors = vec![ColorOut {
            view: View::whole(accum),
            resolve: None,
            load: Load::Clear(wgpu::Color::TRANSPARENT),
            store: true,
        }];
        if let Some(r) = second {
            // Revealage starts at 1 (all revealed), the count at 0.
            let c = if reveal { 1.0 } else { 0.0 };
            colors.push(ColorOut {
                view: View::whole(r),
                resolve: None,
                load: Load::Clear(wgpu::Color {
                    r: c,
                    g: c,
                    b: c,
                    a: c,
                }),
                store: true,
            });
        }
        self.pass(
            "transparency",
            Step::Draw(Draw {
                frame,
                objects: Objects::Blended,
                samples: 1,
                colors,
                depth: DepthOut {
                    res: depth,
                    clear: None,
                    store: false,
                },
                group: None,
                clear_buffers: Vec::new(),
            }),
        );
        // The largest finite value of the accumulation format.
        let limit = match format {
            wgpu::TextureFormat::Rgba16Float => 65504.0f32,
            _ => f32::MAX,
        };
        let mut inputs = vec![
            (0, Input::Texture(View::whole(opaque))),
            (1, Input::Texture(View::whole(accum))),
            (3, Input::Uniform(vec![limit.to_le_bytes()])),
        ];
        if let Some(r) = second {
            inputs.push((2, Input::Texture(View::whole(r))));
        }
        let pass = super::transparency::weighted_composite(weight);
        self.run(PassKind::Composite(pass), "composite", inputs, color);
    }

    /// Per-pixel lists: the blended fragments appended to storage (up to
    /// `capacity` a pixel, the rest counted), sorted and composited by the
    /// resolve.
    fn lists(&mut self, color: View, depth: Res, frame: usize, capacity: u32) {
        let opaque = self.opaque_into_scratch(depth, frame);
        let list_depth = match self.scratch.list_depth {
            Some(d) => d,
            None => {
                let d = self.texture("list depth", 1, 1, DEPTH_FORMAT, U::RENDER_ATTACHMENT);
                self.scratch.list_depth = Some(d);
                d
            }
        };
        let pixels = self.s.width as u64 * self.s.height as u64;
        let [counts, fragments, overflow] = match self.scratch.lists {
            Some(l) => l,
            None => {
                use wgpu::BufferUsages as B;
                let l = [
                    self.buffer(
                        "fragment counts",
                        4 * pixels,
                        B::STORAGE | B::COPY_DST,
                        true,
                    ),
                    self.buffer(
                        "fragments",
                        FRAGMENT_BYTES * capacity as u64 * pixels,
                        B::STORAGE | B::COPY_DST,
                        true,
                    ),
                    self.buffer(
                        "list overflow",
                        16,
                        B::STORAGE | B::COPY_SRC | B::COPY_DST,
                        false,
                    ),
                ];
                if let Resource::Buffer { zeroed, .. } = &mut self.g.resources[l[2].0] {
                    *zeroed = true;
                }
                self.scratch.lists = Some(l);
                self.g.overflow = Some(l[2]);
                l
            }
        };
        self.pass(
            "transparency",
            Step::Draw(Draw {
                frame,
                objects: Objects::Blended,
                samples: 1,
                colors: Vec::new(),
                // Its own depth attachment, which tests nothing: each
                // fragment tests itself against the opaque depth, bound as
                // a texture (GL cannot also attach it, even read-only).
                depth: DepthOut {
                    res: list_depth,
                    clear: Some(1.0),
                    store: false,
                },
                group: Some(Group3::Lists {
                    counts,
                    fragments,
                    opaque: depth,
                }),
                clear_buffers: vec![counts],
            }),
        );
        self.run(
            PassKind::Composite(CompositePass::List),
            "list resolve",
            vec![
                (0, Input::Texture(View::whole(opaque))),
                (1, Input::Buffer(counts)),
                (2, Input::Buffer(fragments)),
                (
                    3,
                    Input::Uniform(vec![self.s.width.to_le_bytes(), capacity.to_le_bytes()]),
                ),
                (4, Input::Buffer(overflow)),
            ],
            color,
        );
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use glaze_graph::FragmentOutput;
    use glaze_scene::WeightFn;

    const F16: wgpu::TextureFormat = wgpu::TextureFormat::Rgba16Float;

    fn shape(sampling: SamplingShape, method: Method) -> FrameShape {
        FrameShape {
            width: 8,
            height: 4,
            sampling,
            method,
            format: FLOAT_FORMAT,
            default_format: FLOAT_FORMAT,
            blend_format: FLOAT_FORMAT,
            shadow_views: 0,
            encode: None,
        }
    }

    fn methods() -> Vec<Method> {
        vec![
            Method::None,
            Method::Blended,
            Method::Under,
            Method::Coverage(FragmentOutput::ScreenDoor),
            Method::Coverage(FragmentOutput::Stochastic),
            Method::AlphaToCoverage,
            Method::Peel { layers: 3 },
            Method::Weighted {
                weight: WeightFn::McGuireBavoil,
                format: F16,
                second: Some(wgpu::TextureFormat::R16Float),
            },
            Method::Weighted {
                weight: WeightFn::Meshkin,
                format: FLOAT_FORMAT,
                second: None,
            },
            Method::List { capacity: 4 },
        ]
    }

    fn samplings() -> Vec<SamplingShape> {
        vec![
            SamplingShape::Single,
            SamplingShape::Morphological([0.1, 0.05, 0.75]),
            SamplingShape::Held { frames: 4 },
            SamplingShape::Accumulated { frames: 3 },
            SamplingShape::Msaa { samples: 4 },
            SamplingShape::MsaaHardware { samples: 4 },
        ]
    }

    #[test]
    fn an_opaque_single_sample_frame_is_one_pass_into_a_colour_and_a_depth_target() {
        let g = FrameGraph::build(&shape(SamplingShape::Single, Method::None));
        let labels: Vec<_> = g.passes.iter().map(|p| p.label).collect();
        assert_eq!(labels, ["opaque"]);
        let names: Vec<_> = g
            .resources
            .iter()
            .map(|r| match r {
                Resource::Texture { name, .. } | Resource::Buffer { name, .. } => *name,
            })
            .collect();
        assert_eq!(names, ["color", "depth"]);
        assert_eq!(g.output, Res(0));
        assert_eq!((g.taps, g.overflow), (None, None));
    }

    #[test]
    fn every_shape_reads_only_what_an_earlier_pass_wrote() {
        for s in samplings() {
            for m in methods() {
                for (shadows, encode) in [(0, None), (2, Some(wgpu::TextureFormat::Rgba8Unorm))] {
                    let shape = FrameShape {
                        shadow_views: shadows,
                        encode,
                        ..shape(s, m)
                    };
                    let g = FrameGraph::build(&shape);
                    assert_eq!(g.unwritten_read(), None, "{s:?} {m:?}: {:#?}", g.passes);
                    let timed = g.timed().count();
                    assert_eq!(
                        timed + usize::from(shadows > 0),
                        g.passes.len(),
                        "only the shadow copy is untimed"
                    );
                }
            }
        }
    }

    /// The per-frame pass counts docs/transparency.md and
    /// docs/antialiasing.md price: one opaque pass, or the opaque pass,
    /// the method's own and a composite.
    #[test]
    fn pass_counts_per_sample_frame_follow_the_method() {
        let per_frame = |m: Method| match m {
            Method::None | Method::Blended | Method::Coverage(_) | Method::AlphaToCoverage => 1,
            Method::Under | Method::Weighted { .. } | Method::List { .. } => 3,
            Method::Peel { layers } => 3 + 2 * layers as usize,
        };
        for m in methods() {
            let n = |s| FrameGraph::build(&shape(s, m)).timed().count();
            assert_eq!(n(SamplingShape::Single), per_frame(m), "{m:?}");
            assert_eq!(
                n(SamplingShape::Held { frames: 4 }),
                4 * per_frame(m) + 1,
                "{m:?}"
            );
            assert_eq!(
                n(SamplingShape::Accumulated { frames: 3 }),
                3 * (per_frame(m) + 1),
                "{m:?}"
            );
        }
    }

    #[test]
    fn a_frame_blended_in_half_floats_is_widened_then_encoded_and_read_back_as_bytes() {
        let s = FrameShape {
            format: F16,
            default_format: BITS_FORMAT,
            blend_format: F16,
            encode: Some(wgpu::TextureFormat::Rgba8Unorm),
            ..shape(SamplingShape::Single, Method::Blended)
        };
        let g = FrameGraph::build(&s);
        let labels: Vec<_> = g.passes.iter().map(|p| p.label).collect();
        assert_eq!(labels, ["opaque", "widen", "encode"]);
        assert_eq!(g.output_texel, 4);
        assert!(matches!(
            &g.passes[1].step,
            Step::FullScreen(f) if f.key.source == Source::Bits && f.key.format == BITS_FORMAT
        ));
    }

    /// What an out-of-memory error reports: each resource's texels ×
    /// layers × samples at its format's size — the SSAA array of 64
    /// sample frames of 16-byte texels is 64 × 8 × 4 × 16 bytes.
    #[test]
    fn a_frame_s_bytes_are_its_resources_texels_layers_and_samples() {
        let g = FrameGraph::build(&shape(SamplingShape::Held { frames: 64 }, Method::None));
        let bytes = g.bytes(8, 4);
        assert_eq!(bytes.len(), g.resources.len());
        let frames = bytes.iter().find(|(n, _)| *n == "sample frames").unwrap();
        assert_eq!(frames.1, 64 * 8 * 4 * 16);
        let largest = bytes.iter().max_by_key(|(_, b)| *b).unwrap();
        assert_eq!(largest.0, "sample frames");
        // A depth texture counts 4 bytes a texel; the 1000×1000 frame of
        // the same graph is 1000²/32 times as large.
        let big: u64 = g.bytes(1000, 1000).iter().map(|(_, b)| b).sum();
        let small: u64 = bytes.iter().map(|(_, b)| b).sum();
        assert_eq!(big * 32, small * 1_000_000);
    }

    #[test]
    fn scratch_targets_are_declared_once_for_every_sample_frame() {
        let g = FrameGraph::build(&shape(
            SamplingShape::Accumulated { frames: 5 },
            Method::Peel { layers: 2 },
        ));
        let count = |n: &str| {
            g.resources
                .iter()
                .filter(|r| matches!(r, Resource::Texture { name, .. } if *name == n))
                .count()
        };
        assert_eq!(
            (count("opaque"), count("peel"), count("peel depth")),
            (1, 1, 2)
        );
    }
}
