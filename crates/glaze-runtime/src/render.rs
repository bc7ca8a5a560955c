//! Rendering a scene: the variants its objects need (and nothing else),
//! their uniforms filled from the layouts naga gave, one render pass into
//! an `Rgba32Float` target, read back as linear RGB.

use std::collections::BTreeMap;
use std::time::{Duration, Instant};

use glam::DMat4;
use glaze_compile::{LightLayout, Project, VariantKey, pack_features};
use glaze_scene::{Mesh, Scene};
use wgpu::util::DeviceExt;

use crate::{Gpu, LinearImage, MissRecord, RuntimeError, VariantCache};

mod hoist;
mod prewarm;

const FLOAT_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba32Float;
/// Where float targets cannot be rendered to, the f32 bits are written
/// into an integer target instead, so the readback stays exact.
const BITS_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba32Uint;
const BITS_ENTRY: &str = "fs_main_bits";

/// Turns a variant's fragment entry point into a plain function and adds
/// an entry point that bit-casts its result for an `Rgba32Uint` target.
fn with_bits_entry(wgsl: &str) -> Option<String> {
    let sig = glaze_graph::FRAGMENT_SIGNATURE;
    wgsl.contains(sig).then(|| {
        wgsl.replace(sig, "fn glaze_fragment(in: VertexOutput) -> vec4<f32> {\n")
            + "\n@fragment\nfn fs_main_bits(in: VertexOutput) -> @location(0) vec4<u32> {\n    return bitcast<vec4<u32>>(glaze_fragment(in));\n}\n"
    })
}
const DEPTH_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Depth32Float;

/// A variant ready to draw.
pub struct GpuVariant {
    pub material: String,
    pub description: String,
    pub pipeline: wgpu::RenderPipeline,
    /// `(name, offset, size)` per `MaterialParams` member, and its size.
    pub params: Vec<(String, u32, u32)>,
    pub params_size: u32,
    pub light_layouts: Vec<LightLayout>,
    pub compile_time: Duration,
    /// The compute pipeline of the material-rate nodes, and the size of
    /// the `Hoisted` struct it writes.
    pub hoist: Option<(wgpu::ComputePipeline, u32)>,
}

/// Per material: the layout all its variants share.
struct MaterialLayout {
    frame: wgpu::BindGroupLayout,
    material: Option<wgpu::BindGroupLayout>,
    object: wgpu::BindGroupLayout,
    pipeline: wgpu::PipelineLayout,
    /// Light kinds (library indices) with a binding in group 0.
    light_kinds: Vec<usize>,
    /// False when the material has no light sum: light counts do not
    /// change its code, so its key holds none.
    uses_lights: bool,
    index: u16,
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
}

/// Draws scenes of one project, caching variants across frames.
pub struct Renderer<'p> {
    pub gpu: Gpu,
    project: &'p Project,
    cache: VariantCache<GpuVariant>,
    layouts: BTreeMap<String, MaterialLayout>,
    /// Whether variants hoist material-rate nodes (`false`: `--no-hoist`).
    hoist: bool,
    /// Hoisted values by variant and parameter bytes: evaluated when the
    /// parameters change, reused on every other frame.
    hoisted: std::collections::HashMap<(VariantKey, Vec<u8>), wgpu::Buffer>,
}

fn uniform_entry(binding: u32) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry {
        binding,
        visibility: wgpu::ShaderStages::VERTEX_FRAGMENT,
        ty: wgpu::BindingType::Buffer {
            ty: wgpu::BufferBindingType::Uniform,
            has_dynamic_offset: false,
            min_binding_size: None,
        },
        count: None,
    }
}

fn mat4_bytes(m: DMat4) -> Vec<u8> {
    bytemuck::cast_slice(&m.as_mat4().to_cols_array()).to_vec()
}

fn put(buf: &mut [u8], offset: u32, values: &[f64]) {
    for (i, v) in values.iter().enumerate() {
        let at = offset as usize + 4 * i;
        buf[at..at + 4].copy_from_slice(&(*v as f32).to_le_bytes());
    }
}

impl<'p> Renderer<'p> {
    pub fn new(gpu: Gpu, project: &'p Project) -> Self {
        Self::with_hoist(gpu, project, true)
    }

    /// A renderer whose variants hoist material-rate nodes or not.
    pub fn with_hoist(gpu: Gpu, project: &'p Project, hoist: bool) -> Self {
        Self {
            gpu,
            project,
            cache: VariantCache::default(),
            layouts: BTreeMap::new(),
            hoist,
            hoisted: std::collections::HashMap::new(),
        }
    }

    pub fn cache(&self) -> &VariantCache<GpuVariant> {
        &self.cache
    }

    fn layout(&mut self, material: &str) -> Result<&MaterialLayout, RuntimeError> {
        if !self.layouts.contains_key(material) {
            let project = self.project;
            let index = project
                .materials
                .concrete()
                .position(|m| m.name == material);
            let (Some(index), Some(m)) = (index, project.materials.get(material)) else {
                return Err(RuntimeError::Scene(format!(
                    "unknown material `{material}`"
                )));
            };
            let graph = project.graph(m).map_err(|e| RuntimeError::Compile {
                material: material.into(),
                variant: String::new(),
                message: project.sources.render(
                    &e.iter()
                        .map(glaze_diag::ToDiagnostic::to_diagnostic)
                        .collect::<Vec<_>>(),
                ),
            })?;
            let device = &self.gpu.device;
            let mut frame_entries = vec![uniform_entry(0)];
            frame_entries.extend(
                graph
                    .light_kinds
                    .iter()
                    .map(|k| uniform_entry(1 + *k as u32)),
            );
            let frame = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
                label: Some("glaze frame"),
                entries: &frame_entries,
            });
            let mat = (!m.params.is_empty()).then(|| {
                device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
                    label: Some("glaze material"),
                    // 1: the hoisted material-rate values (a placeholder
                    // for variants without them).
                    entries: &[uniform_entry(0), uniform_entry(1)],
                })
            });
            let object = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
                label: Some("glaze object"),
                entries: &[uniform_entry(0)],
            });
            let pipeline = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
                label: Some(material),
                bind_group_layouts: &[Some(&frame), mat.as_ref(), Some(&object)],
                immediate_size: 0,
            });
            self.layouts.insert(
                material.to_string(),
                MaterialLayout {
                    frame,
                    material: mat,
                    object,
                    pipeline,
                    light_kinds: graph.light_kinds.clone(),
                    uses_lights: graph.uses_lights(),
                    index: index as u16,
                },
            );
        }
        Ok(&self.layouts[material])
    }

    /// The key of a material's variant for these feature values and light
    /// counts (per library kind). Errors if the material does not take
    /// those lights.
    pub fn key(
        &mut self,
        material: &str,
        features: &[usize],
        lights: &[u32],
    ) -> Result<VariantKey, RuntimeError> {
        let project = self.project;
        let layout = self.layout(material)?;
        let m = project
            .materials
            .get(material)
            .expect("layout checked the material");
        let mut packed = [0u8; glaze_compile::MAX_LIGHT_SLOTS];
        if layout.uses_lights {
            for (slot, &c) in lights.iter().enumerate() {
                let kind = project.library.configs[slot].kind;
                if c > 0 && !layout.light_kinds.contains(&kind) {
                    return Err(RuntimeError::Scene(format!(
                        "material `{material}` does not take {} lights, and the scene has {c}",
                        project.library.lights[kind].name
                    )));
                }
                packed[slot] = c.min(255) as u8;
            }
            let total: u32 = lights.iter().sum();
            if total < m.lights.min || m.lights.max.is_some_and(|x| total > x) {
                return Err(RuntimeError::Scene(format!(
                    "material `{material}` takes {}..={} lights in total, and the scene has {total}",
                    m.lights.min,
                    m.lights.max.map_or("any".into(), |x| x.to_string())
                )));
            }
        }
        Ok(VariantKey {
            material: layout.index,
            features: pack_features(m, features),
            lights: packed,
        })
    }

    fn create_pipeline(
        &self,
        material: &str,
        wgsl: &str,
        describe: &str,
    ) -> Result<wgpu::RenderPipeline, RuntimeError> {
        let layout = &self.layouts[material];
        let device = &self.gpu.device;
        let float = self.gpu.float_target;
        let source = if float {
            wgsl.to_string()
        } else {
            with_bits_entry(wgsl).ok_or_else(|| RuntimeError::Wgpu {
                during: "adapting the fragment entry point",
                material: material.into(),
                variant: describe.into(),
                message: "the WGSL has no glaze fragment entry point".into(),
            })?
        };
        let (format, entry) = if float {
            (FLOAT_FORMAT, glaze_graph::FRAGMENT_ENTRY)
        } else {
            (BITS_FORMAT, BITS_ENTRY)
        };
        self.gpu
            .scoped(|| {
                let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
                    label: Some(describe),
                    source: wgpu::ShaderSource::Wgsl(source.as_str().into()),
                });
                let attrs = wgpu::vertex_attr_array![0 => Float32x3, 1 => Float32x3];
                device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
                    label: Some(describe),
                    layout: Some(&layout.pipeline),
                    vertex: wgpu::VertexState {
                        module: &module,
                        entry_point: Some(glaze_graph::VERTEX_ENTRY),
                        compilation_options: Default::default(),
                        buffers: &[Some(wgpu::VertexBufferLayout {
                            array_stride: 24,
                            step_mode: wgpu::VertexStepMode::Vertex,
                            attributes: &attrs,
                        })],
                    },
                    primitive: wgpu::PrimitiveState {
                        topology: wgpu::PrimitiveTopology::TriangleList,
                        front_face: wgpu::FrontFace::Ccw,
                        cull_mode: Some(wgpu::Face::Back),
                        ..Default::default()
                    },
                    depth_stencil: Some(wgpu::DepthStencilState {
                        format: DEPTH_FORMAT,
                        depth_write_enabled: Some(true),
                        depth_compare: Some(wgpu::CompareFunction::Less),
                        stencil: Default::default(),
                        bias: Default::default(),
                    }),
                    multisample: Default::default(),
                    fragment: Some(wgpu::FragmentState {
                        module: &module,
                        entry_point: Some(entry),
                        compilation_options: Default::default(),
                        targets: &[Some(wgpu::ColorTargetState {
                            format,
                            blend: None,
                            write_mask: wgpu::ColorWrites::ALL,
                        })],
                    }),
                    multiview_mask: None,
                    cache: None,
                })
            })
            .map_err(|message| RuntimeError::Wgpu {
                during: "creating the pipeline",
                material: material.into(),
                variant: describe.into(),
                message,
            })
    }

    fn describe(&self, material: &str, features: &[usize], lights: &[u32]) -> String {
        let m = self
            .project
            .materials
            .get(material)
            .expect("known material");
        let spec = glaze_compile::VariantSpec {
            key: VariantKey {
                material: 0,
                features: 0,
                lights: [0; glaze_compile::MAX_LIGHT_SLOTS],
            },
            features: features.to_vec(),
            lights: lights.to_vec(),
        };
        glaze_compile::Describe {
            material: m,
            library: &self.project.library,
            spec: &spec,
        }
        .to_string()
    }

    /// The variant for `key`; on a miss it is compiled in-process and the
    /// miss is logged. Returns whether it was compiled now.
    pub fn variant(
        &mut self,
        material: &str,
        features: &[usize],
        lights: &[u32],
    ) -> Result<(VariantKey, bool), RuntimeError> {
        let key = self.key(material, features, lights)?;
        if self.cache.lookup(&key).is_some() {
            return Ok((key, false));
        }
        let effective: Vec<u32> = key.lights[..self.project.library.configs.len()]
            .iter()
            .map(|&c| c as u32)
            .collect();
        let describe = self.describe(material, features, &effective);
        let start = Instant::now();
        let compiled = glaze_compile::compile_variant(
            self.project,
            material,
            features,
            &effective,
            self.hoist,
        )
        .map_err(|d| RuntimeError::Compile {
            material: material.into(),
            variant: describe.clone(),
            message: self.project.sources.render(&d),
        })?;
        let pipeline = self.create_pipeline(material, &compiled.wgsl, &describe)?;
        let hoist = match (&compiled.hoist_wgsl, &compiled.record.hoist) {
            (Some(w), Some(r)) => {
                Some((self.create_hoist_pipeline(material, w, &describe)?, r.size))
            }
            _ => None,
        };
        let compile_time = start.elapsed();
        let (params, params_size) = compiled.param_layout();
        self.cache.record_miss(MissRecord {
            material: material.into(),
            features: compiled.record.features.clone(),
            lights: compiled.record.light_configs.clone(),
        });
        let stats = self.cache.stats_mut();
        stats.compiled += 1;
        stats.compile_time += compile_time;
        self.cache.insert(
            key,
            GpuVariant {
                material: material.into(),
                description: describe,
                pipeline,
                params: params.to_vec(),
                params_size,
                light_layouts: compiled.light_layouts.clone(),
                compile_time,
                hoist,
            },
        );
        Ok((key, true))
    }

    /// Renders a scene and reads it back as linear RGB.
    pub fn render(&mut self, scene: &Scene) -> Result<(LinearImage, FrameReport), RuntimeError> {
        let (w, h) = (scene.output.width, scene.output.height);
        let max = self.gpu.limits.max_texture_dimension_2d;
        if w > max || h > max {
            return Err(RuntimeError::ImageTooLarge {
                width: w,
                height: h,
                max,
            });
        }
        let mut report = FrameReport::default();
        let counts = scene.light_counts(self.project.library.configs.len());
        // The variants this scene calls for, and only those.
        let mut keys = Vec::with_capacity(scene.objects.len());
        for o in &scene.objects {
            let (key, compiled) = self.variant(&o.material, &o.features, &counts)?;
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
        let mut frame_bytes = vec![0u8; 80];
        frame_bytes[..64].copy_from_slice(&mat4_bytes(view_proj));
        put(&mut frame_bytes, 64, &scene.camera.position.to_array());

        let result = self.gpu.scoped(|| {
            let frame_buf = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some("frame"),
                contents: &frame_bytes,
                usage: wgpu::BufferUsages::UNIFORM,
            });
            // One buffer per light kind present, filled by the layout naga
            // gave for its struct; a small placeholder for absent kinds.
            let placeholder = device.create_buffer(&wgpu::BufferDescriptor {
                label: Some("no lights"),
                size: 256,
                usage: wgpu::BufferUsages::UNIFORM,
                mapped_at_creation: false,
            });
            let mut light_bufs: BTreeMap<usize, wgpu::Buffer> = BTreeMap::new();
            // Within a kind's array the lights are ordered by configuration
            // slot, matching the loop ranges glaze-graph generates.
            for (k, kind) in self.project.library.lights.iter().enumerate() {
                let mut of_kind: Vec<&glaze_scene::Light> =
                    scene.lights.iter().filter(|l| l.kind == k).collect();
                if of_kind.is_empty() {
                    continue;
                }
                of_kind.sort_by_key(|l| l.slot);
                let count = of_kind.len() as u32;
                let layout = keys
                    .iter()
                    .filter_map(|key| self.cache.peek(key))
                    .flat_map(|v| v.light_layouts.iter())
                    .find(|l| l.kind == kind.name);
                let Some(layout) = layout else { continue };
                let mut bytes = vec![0u8; (layout.stride * count) as usize];
                for (i, light) in of_kind.iter().enumerate() {
                    for (field, offset, _) in &layout.fields {
                        if let Some(v) = light.values.get(field) {
                            put(&mut bytes, layout.stride * i as u32 + offset, v);
                        }
                    }
                }
                light_bufs.insert(
                    k,
                    device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                        label: Some(&kind.name),
                        contents: &bytes,
                        usage: wgpu::BufferUsages::UNIFORM,
                    }),
                );
            }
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
                format: if self.gpu.float_target {
                    FLOAT_FORMAT
                } else {
                    BITS_FORMAT
                },
                usage: wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::COPY_SRC,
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
                let layout = &self.layouts[&o.material];
                let mut frame_entries = vec![wgpu::BindGroupEntry {
                    binding: 0,
                    resource: frame_buf.as_entire_binding(),
                }];
                for k in &layout.light_kinds {
                    let buf = light_bufs.get(k).unwrap_or(&placeholder);
                    frame_entries.push(wgpu::BindGroupEntry {
                        binding: 1 + *k as u32,
                        resource: buf.as_entire_binding(),
                    });
                }
                let frame_bg = device.create_bind_group(&wgpu::BindGroupDescriptor {
                    label: Some("frame"),
                    layout: &layout.frame,
                    entries: &frame_entries,
                });
                let material_bg = layout.material.as_ref().map(|ml| {
                    let buf = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                        label: Some("material"),
                        contents: &material_bytes[oi],
                        usage: wgpu::BufferUsages::UNIFORM,
                    });
                    let h = hoisted[oi].as_ref().unwrap_or(&placeholder);
                    device.create_bind_group(&wgpu::BindGroupDescriptor {
                        label: Some("material"),
                        layout: ml,
                        entries: &[
                            wgpu::BindGroupEntry {
                                binding: 0,
                                resource: buf.as_entire_binding(),
                            },
                            wgpu::BindGroupEntry {
                                binding: 1,
                                resource: h.as_entire_binding(),
                            },
                        ],
                    })
                });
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

            let timestamps = device
                .features()
                .contains(wgpu::Features::TIMESTAMP_QUERY)
                .then(|| {
                    let set = device.create_query_set(&wgpu::QuerySetDescriptor {
                        label: Some("frame timestamps"),
                        ty: wgpu::QueryType::Timestamp,
                        count: 2,
                    });
                    let resolve = device.create_buffer(&wgpu::BufferDescriptor {
                        label: Some("timestamps"),
                        size: 16,
                        usage: wgpu::BufferUsages::QUERY_RESOLVE | wgpu::BufferUsages::COPY_SRC,
                        mapped_at_creation: false,
                    });
                    let read = device.create_buffer(&wgpu::BufferDescriptor {
                        label: Some("timestamps readback"),
                        size: 16,
                        usage: wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::MAP_READ,
                        mapped_at_creation: false,
                    });
                    (set, resolve, read)
                });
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
                            load: wgpu::LoadOp::Clear(clear_color(bg, self.gpu.float_target)),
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
                    timestamp_writes: timestamps.as_ref().map(|(set, _, _)| {
                        wgpu::RenderPassTimestampWrites {
                            query_set: set,
                            beginning_of_pass_write_index: Some(0),
                            end_of_pass_write_index: Some(1),
                        }
                    }),
                    occlusion_query_set: None,
                    multiview_mask: None,
                });
                for d in &draws {
                    let v = self.cache.peek(&d.key).expect("ensured");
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
            let row = (w * 16).div_ceil(256) * 256;
            let readback = device.create_buffer(&wgpu::BufferDescriptor {
                label: Some("readback"),
                size: (row * h) as u64,
                usage: wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::MAP_READ,
                mapped_at_creation: false,
            });
            encoder.copy_texture_to_buffer(
                wgpu::TexelCopyTextureInfo {
                    texture: &color,
                    mip_level: 0,
                    origin: wgpu::Origin3d::ZERO,
                    aspect: wgpu::TextureAspect::All,
                },
                wgpu::TexelCopyBufferInfo {
                    buffer: &readback,
                    layout: wgpu::TexelCopyBufferLayout {
                        offset: 0,
                        bytes_per_row: Some(row),
                        rows_per_image: Some(h),
                    },
                },
                wgpu::Extent3d {
                    width: w,
                    height: h,
                    depth_or_array_layers: 1,
                },
            );
            if let Some((set, resolve, read)) = &timestamps {
                encoder.resolve_query_set(set, 0..2, resolve, 0);
                encoder.copy_buffer_to_buffer(resolve, 0, read, 0, 16);
            }
            self.gpu.queue.submit([encoder.finish()]);
            (readback, row, timestamps.map(|(_, _, read)| read))
        });
        let (readback, row, stamps) = result.map_err(|message| RuntimeError::Frame {
            during: "recording the frame",
            message,
        })?;
        let target = if self.gpu.float_target {
            "Rgba32Float"
        } else {
            "Rgba32Uint (f32 bits)"
        };
        report.passes.push(format!(
            "opaque: {} draw(s) into {w}x{h} {target}",
            scene.objects.len()
        ));

        let slice = readback.slice(..);
        let (tx, rx) = std::sync::mpsc::channel();
        slice.map_async(wgpu::MapMode::Read, move |r| {
            let _ = tx.send(r);
        });
        let (stx, srx) = std::sync::mpsc::channel();
        if let Some(b) = &stamps {
            b.slice(..).map_async(wgpu::MapMode::Read, move |r| {
                let _ = stx.send(r);
            });
        }
        device
            .poll(wgpu::PollType::Wait {
                submission_index: None,
                timeout: None,
            })
            .map_err(|e| RuntimeError::Frame {
                during: "waiting for the GPU",
                message: e.to_string(),
            })?;
        rx.recv()
            .map_err(|e| RuntimeError::Frame {
                during: "reading back",
                message: e.to_string(),
            })?
            .map_err(|e| RuntimeError::Frame {
                during: "reading back",
                message: e.to_string(),
            })?;
        let data = slice.get_mapped_range().map_err(|e| RuntimeError::Frame {
            during: "reading back",
            message: e.to_string(),
        })?;
        let mut pixels = Vec::with_capacity((w * h) as usize);
        for y in 0..h {
            let line = &data[(y * row) as usize..(y * row + w * 16) as usize];
            for px in line.chunks_exact(16) {
                // Float and bit-cast targets hold the same bytes.
                let f: &[f32] = bytemuck::cast_slice(px);
                pixels.push([f[0], f[1], f[2]]);
            }
        }
        drop(data);
        readback.unmap();
        if let Some(b) = &stamps
            && let Ok(Ok(())) = srx.recv()
            && let Ok(view) = b.slice(..).get_mapped_range()
        {
            let t: &[u64] = bytemuck::cast_slice(&view);
            let period = self.gpu.queue.get_timestamp_period() as f64;
            report.pass_ns = Some(t[1].saturating_sub(t[0]) as f64 * period);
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
