//! Rendering a scene: the variants its objects need (and nothing else),
//! their uniforms filled from the layouts naga gave, one render pass into
//! an `Rgba32Float` target, read back as linear RGB.
//!
//! - `layouts`: bind group and pipeline layouts per variant interface;
//! - `pipeline`: a variant's render pipeline for the readback target;
//! - `frame`: the camera and light buffers of a frame;
//! - `readback`: the copy to the CPU and the pass's timestamps;
//! - `hoist`, `prewarm`: material-rate values and offline builds.

use std::collections::BTreeMap;
use std::time::{Duration, Instant};

use glaze_compile::{
    Count, Describe, KeySpace, LightBindingRecord, LightKey, LightLayout, Project, Specialization,
    VariantKey,
};
use glaze_scene::{Mesh, Scene};
use wgpu::util::DeviceExt;

use crate::{DisplayImage, Gpu, LinearImage, MissRecord, RuntimeError, VariantCache};

mod encode;
mod frame;
mod hoist;
mod layouts;
mod pipeline;
mod prewarm;
mod readback;

pub use frame::RuntimeBinding;
use frame::{LightBuffers, mat4_bytes, put};
use layouts::LayoutCache;
pub use layouts::Shape;
use pipeline::{BITS_FORMAT, DEPTH_FORMAT, FLOAT_FORMAT};
use readback::{Readback, Timestamps};

/// A variant ready to draw.
pub struct GpuVariant {
    pub material: String,
    pub description: String,
    pub pipeline: wgpu::RenderPipeline,
    /// `(name, offset, size)` per `MaterialParams` member, and its size.
    pub params: Vec<(String, u32, u32)>,
    pub params_size: u32,
    pub light_layouts: Vec<LightLayout>,
    /// How each light kind is bound.
    pub bindings: Vec<RuntimeBinding>,
    /// What the variant declares: the key of its layouts.
    pub shape: Shape,
    /// Light sums looping over the lights.
    pub light_sums: u32,
    pub compile_time: Duration,
    /// The compute pipeline of the material-rate nodes, and the size of
    /// the `Hoisted` struct it writes.
    pub hoist: Option<(wgpu::ComputePipeline, u32)>,
}

/// What a frame needed and did, for `glaze render -v`.
#[derive(Clone, Debug, Default)]
pub struct FrameReport {
    /// One line per distinct variant used: `material {features} [lights]`.
    pub variants: Vec<String>,
    /// Variants compiled for this frame.
    pub compiled: Vec<String>,
    pub passes: Vec<String>,
    /// GPU time of the render pass from timestamp queries, in
    /// nanoseconds, where the device offers them (lavapipe: CPU time of
    /// its execution).
    pub pass_ns: Option<f64>,
    /// GPU time of the encode pass (8-bit output), likewise.
    pub encode_ns: Option<f64>,
}

/// How a renderer builds the variants it misses.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct RendererOptions {
    /// Hoist material-rate nodes (`false`: `--no-hoist`).
    pub hoist: bool,
    /// Which light counts are compile-time constants.
    pub specialize: Specialization,
}

impl Default for RendererOptions {
    fn default() -> Self {
        Self {
            hoist: true,
            specialize: Specialization::default(),
        }
    }
}

/// What a compiled or loaded variant brings, before it has a pipeline.
struct VariantSource<'a> {
    material: &'a str,
    describe: String,
    wgsl: &'a str,
    hoist: Option<(&'a str, u32)>,
    params: Vec<(String, u32, u32)>,
    params_size: u32,
    light_layouts: Vec<LightLayout>,
    bindings: &'a [LightBindingRecord],
    light_sums: u32,
}

/// Draws scenes of one project, caching variants across frames.
pub struct Renderer<'p> {
    pub gpu: Gpu,
    project: &'p Project,
    keys: KeySpace,
    cache: VariantCache<GpuVariant>,
    layouts: LayoutCache,
    options: RendererOptions,
    /// Hoisted values by variant and parameter bytes: evaluated when the
    /// parameters change, reused on every other frame.
    hoisted: std::collections::HashMap<(VariantKey, Vec<u8>), wgpu::Buffer>,
    /// Encode passes by encoding, made for the scenes that use them.
    encoders: BTreeMap<String, encode::EncodePass>,
}

/// What a frame ends in.
enum Output {
    /// The linear colours, read back exactly.
    Linear,
    /// 8-bit codes from the encode pass with this encoding.
    Display(String),
}

impl<'p> Renderer<'p> {
    pub fn new(gpu: Gpu, project: &'p Project) -> Self {
        Self::with_options(gpu, project, RendererOptions::default())
    }

    /// A renderer whose variants hoist material-rate nodes or not.
    pub fn with_hoist(gpu: Gpu, project: &'p Project, hoist: bool) -> Self {
        Self::with_options(
            gpu,
            project,
            RendererOptions {
                hoist,
                ..Default::default()
            },
        )
    }

    pub fn with_options(gpu: Gpu, project: &'p Project, options: RendererOptions) -> Self {
        Self {
            gpu,
            project,
            keys: KeySpace::new(project, options.specialize),
            cache: VariantCache::default(),
            layouts: LayoutCache::default(),
            options,
            hoisted: std::collections::HashMap::new(),
            encoders: BTreeMap::new(),
        }
    }

    pub fn cache(&self) -> &VariantCache<GpuVariant> {
        &self.cache
    }

    /// The key space this renderer computes keys in.
    pub fn keys(&self) -> &KeySpace {
        &self.keys
    }

    /// The lights part of a material's keys for a frame's `(slot,
    /// count)` pairs.
    pub fn light_key(
        &self,
        material: u32,
        counts: &[(usize, u32)],
    ) -> Result<LightKey, RuntimeError> {
        self.keys
            .lights(&self.project.library, material, counts)
            .map_err(|e| RuntimeError::Scene(e.to_string()))
    }

    /// The key of a material's variant by name, for feature value indices
    /// and a frame's `(slot, count)` pairs.
    pub fn key(
        &self,
        material: &str,
        features: &[usize],
        counts: &[(usize, u32)],
    ) -> Result<VariantKey, RuntimeError> {
        let index = self.material_index(material)?;
        let lights = self.light_key(index, counts)?;
        Ok(self.keys.key(index, features, lights))
    }

    fn material_index(&self, material: &str) -> Result<u32, RuntimeError> {
        self.keys
            .index(material)
            .ok_or_else(|| RuntimeError::Scene(format!("unknown material `{material}`")))
    }

    fn describe(&self, material: &str, features: &[usize], lights: &[(usize, Count)]) -> String {
        match self.project.materials.get(material) {
            Some(m) => Describe {
                material: m,
                library: &self.project.library,
                features,
                lights,
            }
            .to_string(),
            None => material.to_string(),
        }
    }

    /// The variant of a material (by index) for feature value indices and
    /// the lights part of its key; on a miss it is compiled in-process
    /// and the miss is logged. Returns whether it was compiled now.
    pub fn variant(
        &mut self,
        material: u32,
        features: &[usize],
        lights: LightKey,
    ) -> Result<(VariantKey, bool), RuntimeError> {
        self.variant_in(material, features, lights, None)
    }

    /// As `variant`, in the encoded workflow with `encoded`'s encoding
    /// when it is given.
    pub fn variant_in(
        &mut self,
        material: u32,
        features: &[usize],
        lights: LightKey,
        encoded: Option<&str>,
    ) -> Result<(VariantKey, bool), RuntimeError> {
        let workflow = match encoded {
            None => 0,
            Some(e) => {
                self.project
                    .library
                    .encoding(e)
                    .ok_or_else(|| RuntimeError::Scene(format!("unknown encoding `{e}`")))?
                    .0 as u32
                    + 1
            }
        };
        let key = self
            .keys
            .key(material, features, lights)
            .with_workflow(workflow);
        if self.cache.lookup(&key).is_some() {
            return Ok((key, false));
        }
        let name = self
            .keys
            .name(material)
            .ok_or_else(|| RuntimeError::Scene(format!("no material has index {material}")))?
            .to_string();
        let light_list: Vec<(usize, Count)> = lights.iter().collect();
        let describe = self.describe(&name, features, &light_list);
        let start = Instant::now();
        let compiled = glaze_compile::compile_variant(
            self.project,
            &name,
            features,
            &light_list,
            &glaze_compile::VariantOptions {
                hoist: self.options.hoist,
                encoded: encoded.map(str::to_string),
            },
        )
        .map_err(|d| RuntimeError::Compile {
            material: name.clone(),
            variant: describe.clone(),
            message: self.project.sources.render(&d),
        })?;
        let (params, params_size) = compiled.param_layout();
        let source = VariantSource {
            material: &name,
            describe,
            wgsl: &compiled.wgsl,
            hoist: match (&compiled.hoist_wgsl, &compiled.record.hoist) {
                (Some(w), Some(r)) => Some((w.as_str(), r.size)),
                _ => None,
            },
            params: params.to_vec(),
            params_size,
            light_layouts: compiled.light_layouts.clone(),
            bindings: &compiled.record.light_bindings,
            light_sums: compiled.record.light_sums,
        };
        let variant = self.make_variant(source, start)?;
        self.cache.record_miss(MissRecord {
            material: name,
            workflow: compiled.record.workflow.clone(),
            features: compiled.record.features.clone(),
            lights: compiled.record.light_configs.clone(),
        });
        let stats = self.cache.stats_mut();
        stats.compiled += 1;
        stats.compile_time += variant.compile_time;
        self.cache.insert(key, variant);
        Ok((key, true))
    }

    /// Pipelines for a variant's WGSL (compiled now or loaded).
    fn make_variant(
        &mut self,
        s: VariantSource<'_>,
        start: Instant,
    ) -> Result<GpuVariant, RuntimeError> {
        let lib = &self.project.library;
        let mut bindings = Vec::with_capacity(s.bindings.len());
        for b in s.bindings {
            let kind = lib.light(&b.kind).map(|(k, _)| k);
            let slots: Option<Vec<usize>> = b
                .configs
                .iter()
                .map(|c| lib.config(c).map(|(s, _)| s))
                .collect();
            let (Some(kind), Some(slots)) = (kind, slots) else {
                return Err(RuntimeError::Scene(format!(
                    "variant `{}` binds light kind `{}` with configurations {:?} that this project's library.toml does not have",
                    s.describe, b.kind, b.configs
                )));
            };
            bindings.push(RuntimeBinding {
                kind,
                binding: b.binding,
                dynamic: b.dynamic,
                slots,
                lights_offset: b.lights_offset,
            });
        }
        let shape = Shape::new(s.bindings, s.params_size > 0, s.hoist.is_some());
        if bindings.iter().any(|b| b.dynamic) {
            let l = &self.gpu.limits;
            if l.max_storage_buffers_per_shader_stage == 0 {
                return Err(RuntimeError::Limit {
                    what: format!(
                        "`{}` reads its lights from a storage buffer, and this device has none in the vertex and fragment stages",
                        s.describe
                    ),
                    needed: 1,
                    name: "max_storage_buffers_per_shader_stage",
                    limit: 0,
                });
            }
        }
        let layouts = self.layouts.get(&self.gpu.device, &shape);
        let pipeline = pipeline::create(&self.gpu, layouts, s.material, s.wgsl, &s.describe)?;
        let hoist = match s.hoist {
            Some((w, size)) => Some((
                self.create_hoist_pipeline(s.material, w, &s.describe)?,
                size,
            )),
            None => None,
        };
        Ok(GpuVariant {
            material: s.material.to_string(),
            description: s.describe,
            pipeline,
            params: s.params,
            params_size: s.params_size,
            light_layouts: s.light_layouts,
            bindings,
            shape,
            light_sums: s.light_sums,
            compile_time: start.elapsed(),
            hoist,
        })
    }

    /// Renders a scene and reads it back as linear RGB.
    pub fn render(&mut self, scene: &Scene) -> Result<(LinearImage, FrameReport), RuntimeError> {
        let (w, h) = (scene.output.width, scene.output.height);
        let (texels, report) = self.draw(scene, Output::Linear)?;
        let pixels: Vec<[f32; 3]> = texels
            .chunks_exact(16)
            .map(|px| {
                // Float and bit-cast targets hold the same bytes.
                let f: &[f32] = bytemuck::cast_slice(px);
                [f[0], f[1], f[2]]
            })
            .collect();
        // Never hand back NaN or infinity as if it were an image.
        let bad: Vec<usize> = pixels
            .iter()
            .enumerate()
            .filter(|(_, p)| p.iter().any(|c| !c.is_finite()))
            .map(|(i, _)| i)
            .collect();
        if let Some(&first) = bad.first() {
            return Err(RuntimeError::NonFinite {
                count: bad.len(),
                x: first as u32 % w,
                y: first as u32 / w,
                value: pixels[first],
            });
        }
        Ok((
            LinearImage {
                width: w,
                height: h,
                pixels,
            },
            report,
        ))
    }

    /// Renders a scene for display: the frame's linear colours through the
    /// scene's encoding on the GPU (the final pass), read back as 8-bit
    /// codes. In the encoded workflow the light terms were encoded in the
    /// material already, and the final pass only clamps.
    pub fn render_display(
        &mut self,
        scene: &Scene,
    ) -> Result<(DisplayImage, FrameReport), RuntimeError> {
        let (w, h) = (scene.output.width, scene.output.height);
        let encoding = match scene.output.workflow {
            glaze_scene::Workflow::Linear => scene.output.encoding.clone(),
            glaze_scene::Workflow::Encoded => "linear".to_string(),
        };
        let (texels, report) = self.draw(scene, Output::Display(encoding))?;
        let codes = texels.chunks_exact(4).map(|c| [c[0], c[1], c[2]]).collect();
        Ok((
            DisplayImage {
                width: w,
                height: h,
                codes,
            },
            report,
        ))
    }

    /// Draws a scene and reads back its final target: 16-byte linear
    /// texels, or 4-byte codes after the encode pass.
    fn draw(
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
        let mut report = FrameReport::default();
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
        let device = &self.gpu.device;
        let view_proj = scene.camera.projection(scene.aspect()) * scene.camera.view();
        // Frame { view_proj, eye, encode }: every variant's Frame is a
        // prefix of this; `encode` holds the encoding's parameters for the
        // encoded workflow.
        let mut frame_bytes = vec![0u8; 96];
        frame_bytes[..64].copy_from_slice(&mat4_bytes(view_proj));
        put(&mut frame_bytes, 64, &scene.camera.position.to_array());
        put(&mut frame_bytes, 80, &scene.output.encoding_params);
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

        let limits = self.gpu.limits.clone();
        let cache = &self.cache;
        let layouts = &self.layouts;
        let float_target = self.gpu.float_target;
        let result = self.gpu.scoped(|| -> Result<_, RuntimeError> {
            let frame_buf = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some("frame"),
                contents: &frame_bytes,
                usage: wgpu::BufferUsages::UNIFORM,
            });
            let mut lights = LightBuffers::new(device, scene);
            let color = device.create_texture(&wgpu::TextureDescriptor {
                label: Some("color"),
                size: wgpu::Extent3d {
                    width: w,
                    height: h,
                    depth_or_array_layers: 1,
                },
                mip_level_count: 1,
                sample_count: 1,
                dimension: wgpu::TextureDimension::D2,
                format: if float_target {
                    FLOAT_FORMAT
                } else {
                    BITS_FORMAT
                },
                usage: wgpu::TextureUsages::RENDER_ATTACHMENT
                    | wgpu::TextureUsages::COPY_SRC
                    | wgpu::TextureUsages::TEXTURE_BINDING,
                view_formats: &[],
            });
            let depth = device.create_texture(&wgpu::TextureDescriptor {
                label: Some("depth"),
                size: wgpu::Extent3d {
                    width: w,
                    height: h,
                    depth_or_array_layers: 1,
                },
                mip_level_count: 1,
                sample_count: 1,
                dimension: wgpu::TextureDimension::D2,
                format: DEPTH_FORMAT,
                usage: wgpu::TextureUsages::RENDER_ATTACHMENT,
                view_formats: &[],
            });
            let color_view = color.create_view(&Default::default());
            let depth_view = depth.create_view(&Default::default());

            struct Draw {
                key: VariantKey,
                bind: [Option<wgpu::BindGroup>; 3],
                vertices: wgpu::Buffer,
                indices: wgpu::Buffer,
                count: u32,
            }
            let mut draws = Vec::new();
            for (oi, (o, key)) in scene.objects.iter().zip(&keys).enumerate() {
                let v = cache.peek(key).expect("ensured");
                let layout = layouts.peek(&v.shape).expect("made with the variant");
                let mut light_bufs: Vec<(u32, wgpu::Buffer)> = Vec::new();
                for b in &v.bindings {
                    let kind = &self.project.library.lights[b.kind].name;
                    let light_layout = v
                        .light_layouts
                        .iter()
                        .find(|l| &l.kind == kind)
                        .ok_or_else(|| {
                            RuntimeError::Scene(format!(
                                "variant `{}` has no layout for its {kind} lights",
                                v.description
                            ))
                        })?;
                    let buf = lights.buffer(device, &limits, b, light_layout)?.clone();
                    light_bufs.push((b.binding, buf));
                }
                let mut frame_entries = vec![wgpu::BindGroupEntry {
                    binding: 0,
                    resource: frame_buf.as_entire_binding(),
                }];
                frame_entries.extend(light_bufs.iter().map(|(binding, buf)| {
                    wgpu::BindGroupEntry {
                        binding: *binding,
                        resource: buf.as_entire_binding(),
                    }
                }));
                let frame_bg = device.create_bind_group(&wgpu::BindGroupDescriptor {
                    label: Some("frame"),
                    layout: &layout.frame,
                    entries: &frame_entries,
                });
                let material_bg = match &layout.material {
                    None => None,
                    Some(ml) => {
                        let params = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                            label: Some("material"),
                            contents: &material_bytes[oi],
                            usage: wgpu::BufferUsages::UNIFORM,
                        });
                        let mut entries = Vec::new();
                        if v.shape.params {
                            entries.push(wgpu::BindGroupEntry {
                                binding: 0,
                                resource: params.as_entire_binding(),
                            });
                        }
                        if let (true, Some(hb)) = (v.shape.hoisted, &hoisted[oi]) {
                            entries.push(wgpu::BindGroupEntry {
                                binding: 1,
                                resource: hb.as_entire_binding(),
                            });
                        }
                        Some(device.create_bind_group(&wgpu::BindGroupDescriptor {
                            label: Some("material"),
                            layout: ml,
                            entries: &entries,
                        }))
                    }
                };
                let mut object_bytes = mat4_bytes(o.transform);
                object_bytes.extend(mat4_bytes(o.transform.inverse().transpose()));
                let obuf = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                    label: Some("object"),
                    contents: &object_bytes,
                    usage: wgpu::BufferUsages::UNIFORM,
                });
                let object_bg = device.create_bind_group(&wgpu::BindGroupDescriptor {
                    label: Some("object"),
                    layout: &layout.object,
                    entries: &[wgpu::BindGroupEntry {
                        binding: 0,
                        resource: obuf.as_entire_binding(),
                    }],
                });
                let mesh = Mesh::build(o.mesh);
                let mut verts: Vec<f32> = Vec::with_capacity(mesh.positions.len() * 6);
                for (p, n) in mesh.positions.iter().zip(&mesh.normals) {
                    verts.extend_from_slice(p);
                    verts.extend_from_slice(n);
                }
                draws.push(Draw {
                    key: *key,
                    bind: [Some(frame_bg), material_bg, Some(object_bg)],
                    vertices: device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                        label: Some("vertices"),
                        contents: bytemuck::cast_slice(&verts),
                        usage: wgpu::BufferUsages::VERTEX,
                    }),
                    indices: device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                        label: Some("indices"),
                        contents: bytemuck::cast_slice(&mesh.indices),
                        usage: wgpu::BufferUsages::INDEX,
                    }),
                    count: mesh.indices.len() as u32,
                });
            }

            let timestamps = Timestamps::new(device);
            let mut encoder = device.create_command_encoder(&Default::default());
            {
                let bg = scene.output.background;
                let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
                    label: Some("opaque"),
                    color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                        view: &color_view,
                        depth_slice: None,
                        resolve_target: None,
                        ops: wgpu::Operations {
                            load: wgpu::LoadOp::Clear(clear_color(bg, float_target)),
                            store: wgpu::StoreOp::Store,
                        },
                    })],
                    depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                        view: &depth_view,
                        depth_ops: Some(wgpu::Operations {
                            load: wgpu::LoadOp::Clear(1.0),
                            store: wgpu::StoreOp::Discard,
                        }),
                        stencil_ops: None,
                    }),
                    timestamp_writes: timestamps.as_ref().map(|t| t.writes(0)),
                    occlusion_query_set: None,
                    multiview_mask: None,
                });
                for d in &draws {
                    let v = cache.peek(&d.key).expect("ensured");
                    pass.set_pipeline(&v.pipeline);
                    for (i, b) in d.bind.iter().enumerate() {
                        if let Some(b) = b {
                            pass.set_bind_group(i as u32, b, &[]);
                        }
                    }
                    pass.set_vertex_buffer(0, d.vertices.slice(..));
                    pass.set_index_buffer(d.indices.slice(..), wgpu::IndexFormat::Uint32);
                    pass.draw_indexed(0..d.count, 0, 0..1);
                }
            }
            let readback = match encoder_pass {
                None => Readback::record(device, &mut encoder, &color, w, h, 16),
                Some(pass) => {
                    let display = device.create_texture(&wgpu::TextureDescriptor {
                        label: Some("display"),
                        size: wgpu::Extent3d {
                            width: w,
                            height: h,
                            depth_or_array_layers: 1,
                        },
                        mip_level_count: 1,
                        sample_count: 1,
                        dimension: wgpu::TextureDimension::D2,
                        format: pass.format,
                        usage: wgpu::TextureUsages::RENDER_ATTACHMENT
                            | wgpu::TextureUsages::COPY_SRC,
                        view_formats: &[],
                    });
                    pass.record(
                        device,
                        &mut encoder,
                        &color_view,
                        &display.create_view(&Default::default()),
                        &scene.output.encoding_params,
                        timestamps.as_ref().map(|t| t.writes(1)),
                    );
                    Readback::record(device, &mut encoder, &display, w, h, 4)
                }
            };
            let timed = if encoder_pass.is_some() { 2 } else { 1 };
            if let Some(t) = &timestamps {
                t.resolve(&mut encoder, timed);
            }
            self.gpu.queue.submit([encoder.finish()]);
            Ok((readback, timestamps, timed))
        });
        let (readback, stamps, timed) = result.map_err(|message| RuntimeError::Frame {
            during: "recording the frame",
            message,
        })??;
        let target = if self.gpu.float_target {
            "Rgba32Float"
        } else {
            "Rgba32Uint (f32 bits)"
        };
        report.passes.push(format!(
            "opaque: {} draw(s) into {w}x{h} {target}",
            scene.objects.len()
        ));
        let (texels, pass_ns) = readback.finish(&self.gpu, stamps.as_ref().map(|t| (t, timed)))?;
        report.pass_ns = pass_ns.first().copied();
        report.encode_ns = pass_ns.get(1).copied();
        if let Output::Display(e) = &output {
            report
                .passes
                .push(format!("encode: {e} into {w}x{h} 8-bit"));
        }
        Ok((texels, report))
    }
}

/// Loop iterations one invocation of a variant runs over a frame's lights:
/// per light sum, each configuration's loop (a dynamic loop handles
/// `DYNAMIC_UNROLL` lights per iteration) and the sample loops of sampled
/// evaluations.
fn loop_iterations(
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

/// The clear colour; for the integer target, the bits of the f32 values
/// (an integer target's clear value is its integer content).
fn clear_color(bg: glam::DVec3, float: bool) -> wgpu::Color {
    if float {
        return wgpu::Color {
            r: bg.x,
            g: bg.y,
            b: bg.z,
            a: 1.0,
        };
    }
    let bits = |x: f64| (x as f32).to_bits() as f64;
    wgpu::Color {
        r: bits(bg.x),
        g: bits(bg.y),
        b: bits(bg.z),
        a: bits(1.0),
    }
}
