//! Shadow maps: a frame's shadowed lights each get a layer of one
//! `R32Uint` array texture (copied into the storage buffer the variants
//! read) and an entry of the `glaze_shadows` storage buffer (laid out as
//! glaze-graph's `GlazeShadow`), rendered by glaze-pass's shadow pass
//! before the opaque pass. A scene without a shadowed light makes none of
//! this: no texture, no buffer, no pass, no pipeline.
//!
//! The maps are kept between frames while their size and layer count stay
//! (`ShadowMaps::fits`); each frame rewrites the data and the objects'
//! transforms.

use glam::DMat4;
use glaze_scene::{Scene, ShadowView};

use super::meshes::Meshes;
use crate::RenderError;

/// Bytes of one `GlazeShadow`: view, proj, params, extra, texels.
const ENTRY: usize = glaze_graph::SHADOW_ENTRY_SIZE as usize;
/// Bytes of `ShadowPass { view, proj, far }`.
const PASS: usize = 144;
/// The maps' format: the f32 bits of the depth over `far`, as a colour.
const FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::R32Uint;
/// The depth buffer that orders each pass's fragments.
const DEPTH: wgpu::TextureFormat = wgpu::TextureFormat::Depth32Float;

fn mat(m: &DMat4, out: &mut Vec<u8>) {
    for v in m.to_cols_array() {
        out.extend_from_slice(&(v as f32).to_le_bytes());
    }
}

fn vec4(v: [f64; 4], out: &mut Vec<u8>) {
    for x in v {
        out.extend_from_slice(&(x as f32).to_le_bytes());
    }
}

/// The shadow pass's pipeline and layouts, made once per renderer.
pub(super) struct ShadowPipeline {
    pipeline: wgpu::RenderPipeline,
    pass_layout: wgpu::BindGroupLayout,
    object_layout: wgpu::BindGroupLayout,
}

impl ShadowPipeline {
    pub fn new(gpu: &crate::Gpu) -> Self {
        let device = &gpu.device;
        let uniform = wgpu::BindGroupLayoutEntry {
            binding: 0,
            visibility: wgpu::ShaderStages::VERTEX_FRAGMENT,
            ty: wgpu::BindingType::Buffer {
                ty: wgpu::BufferBindingType::Uniform,
                has_dynamic_offset: false,
                min_binding_size: None,
            },
            count: None,
        };
        let pass_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("glaze shadow pass"),
            entries: &[uniform],
        });
        let object_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("glaze shadow object"),
            entries: &[uniform],
        });
        let layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("glaze shadow"),
            bind_group_layouts: &[Some(&pass_layout), Some(&object_layout)],
            immediate_size: 0,
        });
        let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("glaze shadow pass"),
            source: wgpu::ShaderSource::Wgsl(glaze_pass::SHADOW_PASS.into()),
        });
        let pipeline = device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
            label: Some("glaze shadow"),
            layout: Some(&layout),
            vertex: wgpu::VertexState {
                module: &module,
                entry_point: Some(glaze_pass::VERTEX_ENTRY),
                compilation_options: Default::default(),
                // The meshes' interleaved position and normal; the pass
                // reads the position.
                buffers: &[Some(wgpu::VertexBufferLayout {
                    array_stride: 24,
                    step_mode: wgpu::VertexStepMode::Vertex,
                    attributes: &[wgpu::VertexAttribute {
                        format: wgpu::VertexFormat::Float32x3,
                        offset: 0,
                        shader_location: 0,
                    }],
                })],
            },
            primitive: wgpu::PrimitiveState {
                // Both faces: a plane seen from below still casts.
                cull_mode: None,
                ..Default::default()
            },
            depth_stencil: Some(wgpu::DepthStencilState {
                format: DEPTH,
                depth_write_enabled: Some(true),
                depth_compare: Some(wgpu::CompareFunction::Less),
                stencil: Default::default(),
                bias: Default::default(),
            }),
            multisample: Default::default(),
            fragment: Some(wgpu::FragmentState {
                module: &module,
                entry_point: Some(glaze_pass::FRAGMENT_ENTRY),
                compilation_options: Default::default(),
                targets: &[Some(wgpu::ColorTargetState {
                    format: FORMAT,
                    blend: None,
                    write_mask: wgpu::ColorWrites::RED,
                })],
            }),
            multiview_mask: None,
            cache: gpu.pipeline_cache(),
        });
        Self {
            pipeline,
            pass_layout,
            object_layout,
        }
    }
}

/// A frame's shadow maps and data.
pub(super) struct ShadowMaps {
    /// Side of every layer (the largest map a light asks for); a light's
    /// map is its `size` × `size` corner.
    side: u32,
    layers: u32,
    texture: wgpu::Texture,
    layer_views: Vec<wgpu::TextureView>,
    /// What variants bind: every layer's texels, rows `pitch` apart.
    pub texels: wgpu::Buffer,
    /// Texels between rows (rows are copied 256-byte aligned).
    pitch: u32,
    depth: wgpu::TextureView,
    /// `glaze_shadows`, MAX_SHADOWED entries.
    pub data: wgpu::Buffer,
    passes: Vec<(wgpu::Buffer, wgpu::BindGroup)>,
    objects: Vec<(wgpu::Buffer, wgpu::BindGroup)>,
    views: Vec<ShadowView>,
}

/// Texels per row of a map `side` texels wide in the texel buffer: rows
/// are copied from the texture, padded to wgpu's copy alignment.
fn row_pitch(side: u32) -> u32 {
    (side * 4).div_ceil(wgpu::COPY_BYTES_PER_ROW_ALIGNMENT) * wgpu::COPY_BYTES_PER_ROW_ALIGNMENT / 4
}

/// Bytes of the texel buffer of `layers` maps `side` texels wide.
fn texel_bytes(side: u32, layers: u32) -> u64 {
    u64::from(row_pitch(side)) * u64::from(side) * u64::from(allocated_layers(layers)) * 4
}

impl ShadowMaps {
    /// The side and layers a scene's views need.
    pub fn need(views: &[ShadowView]) -> (u32, u32) {
        (
            views.iter().map(|v| v.size).max().unwrap_or(1),
            views.len() as u32,
        )
    }

    pub fn fits(&self, views: &[ShadowView]) -> bool {
        (self.side, self.layers) == Self::need(views)
    }

    /// Checks the maps against the device, then makes them.
    pub fn new(
        gpu: &crate::Gpu,
        pipe: &ShadowPipeline,
        scene: &Scene,
        views: &[ShadowView],
    ) -> Result<Self, RenderError> {
        let device = &gpu.device;
        let max = gpu.limits.max_texture_dimension_2d;
        for v in views {
            if v.size > max {
                return Err(RenderError::Unsupported {
                    loc: scene.lights[v.light].loc.clone(),
                    message: format!(
                        "this light's shadow map of {0}×{0} texels is larger than the device's largest texture ({max})",
                        v.size
                    ),
                    help: format!("set `shadow_map_size` to at most {max}"),
                });
            }
        }
        let (side, layers) = Self::need(views);
        // Every map's texels are one storage buffer, bound whole: its size
        // is checked against both limits, naming the light whose map sets
        // the side and the largest side that fits.
        let limit = gpu
            .limits
            .max_buffer_size
            .min(gpu.limits.max_storage_buffer_binding_size);
        let needed = texel_bytes(side, layers);
        if needed > limit {
            let name = if gpu.limits.max_buffer_size < gpu.limits.max_storage_buffer_binding_size {
                "max_buffer_size"
            } else {
                "max_storage_buffer_binding_size"
            };
            let fits = (1..side)
                .rev()
                .find(|&s| texel_bytes(s, layers) <= limit)
                .unwrap_or(0);
            let largest = views.iter().max_by_key(|v| v.size).expect("a view");
            return Err(RenderError::Unsupported {
                loc: scene.lights[largest.light].loc.clone(),
                message: format!(
                    "the scene's {layers} shadow map(s) of {side}×{side} texels need {needed} bytes of storage, more than the device's `{name}` ({limit})"
                ),
                help: format!(
                    "set `shadow_map_size` to at most {fits} (every map of a frame is as large as its largest), or shadow fewer lights"
                ),
            });
        }
        let texture = device.create_texture(&wgpu::TextureDescriptor {
            label: Some("shadow maps"),
            size: wgpu::Extent3d {
                width: side,
                height: side,
                // Not 1 nor a multiple of 6 (see `allocated_layers`).
                depth_or_array_layers: allocated_layers(layers),
            },
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format: FORMAT,
            usage: wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::COPY_SRC,
            view_formats: &[],
        });
        let pitch = row_pitch(side);
        let texels = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("shadow map texels"),
            size: texel_bytes(side, layers),
            usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let depth = device
            .create_texture(&wgpu::TextureDescriptor {
                label: Some("shadow depth"),
                size: wgpu::Extent3d {
                    width: side,
                    height: side,
                    depth_or_array_layers: 1,
                },
                mip_level_count: 1,
                sample_count: 1,
                dimension: wgpu::TextureDimension::D2,
                format: DEPTH,
                usage: wgpu::TextureUsages::RENDER_ATTACHMENT,
                view_formats: &[],
            })
            .create_view(&Default::default());
        let layer_views = (0..layers)
            .map(|l| {
                texture.create_view(&wgpu::TextureViewDescriptor {
                    dimension: Some(wgpu::TextureViewDimension::D2),
                    base_array_layer: l,
                    array_layer_count: Some(1),
                    ..Default::default()
                })
            })
            .collect();
        let data = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("glaze_shadows"),
            size: (ENTRY as u64) * glaze_graph::MAX_SHADOWED as u64,
            usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let passes = (0..layers)
            .map(|_| uniform(device, &pipe.pass_layout, PASS as u64, "shadow pass"))
            .collect();
        Ok(Self {
            side,
            layers,
            texture,
            layer_views,
            texels,
            pitch,
            depth,
            data,
            passes,
            objects: Vec::new(),
            views: views.to_vec(),
        })
    }

    /// Writes this frame's data: every light's entry and pass uniform,
    /// every object's transform (made on first need).
    pub fn write(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        pipe: &ShadowPipeline,
        scene: &Scene,
        views: &[ShadowView],
    ) {
        self.views = views.to_vec();
        let mut bytes = Vec::with_capacity(ENTRY * views.len());
        for v in views {
            let sh = scene.lights[v.light]
                .shadow
                .as_ref()
                .expect("a view is of a shadowed light");
            // PCSS's size: a spot's diameter; a directional light's
            // 2 tan(θ/2) from its angular diameter.
            let size = if v.lateral > 0.0 {
                sh.light_size
            } else {
                2.0 * (sh.light_size.to_radians() / 2.0).tan()
            };
            mat(&v.view, &mut bytes);
            mat(&v.proj, &mut bytes);
            vec4([sh.bias, sh.kernel as f64, size, v.size as f64], &mut bytes);
            vec4([v.layer as f64, v.far, v.lateral, v.extent], &mut bytes);
            let first = v.layer * self.side * self.pitch;
            for x in [first, self.pitch, v.size, 0] {
                bytes.extend_from_slice(&x.to_le_bytes());
            }
        }
        queue.write_buffer(&self.data, 0, &bytes);
        for (v, (buf, _)) in views.iter().zip(&self.passes) {
            let mut b = Vec::with_capacity(PASS);
            mat(&v.view, &mut b);
            mat(&v.proj, &mut b);
            vec4([v.far, 0.0, 0.0, 0.0], &mut b);
            queue.write_buffer(buf, 0, &b);
        }
        while self.objects.len() < scene.objects.len() {
            self.objects
                .push(uniform(device, &pipe.object_layout, 64, "shadow object"));
        }
        for (o, (buf, _)) in scene.objects.iter().zip(&self.objects) {
            let mut b = Vec::with_capacity(64);
            mat(&o.transform, &mut b);
            queue.write_buffer(buf, 0, &b);
        }
    }

    /// The textures and the buffer, as the frame reports its memory.
    pub fn records(&self) -> Vec<super::targets::TargetRecord> {
        let layers = allocated_layers(self.layers);
        let side = self.side as u64;
        vec![
            super::targets::TargetRecord {
                name: "shadow maps",
                width: self.side,
                height: self.side,
                layers,
                samples: 1,
                format: Some(FORMAT),
                bytes: side * side * 4 * layers as u64,
            },
            super::targets::TargetRecord {
                name: "shadow depth",
                width: self.side,
                height: self.side,
                layers: 1,
                samples: 1,
                format: Some(DEPTH),
                bytes: side * side * 4,
            },
            super::targets::TargetRecord {
                name: "shadow map texels",
                width: 0,
                height: 0,
                layers: 1,
                samples: 1,
                format: None,
                bytes: self.pitch as u64 * side * 4 * layers as u64,
            },
            super::targets::TargetRecord {
                name: "glaze_shadows",
                width: 0,
                height: 0,
                layers: 1,
                samples: 1,
                format: None,
                bytes: (ENTRY as u64) * glaze_graph::MAX_SHADOWED as u64,
            },
        ]
    }

    /// What each shadow pass draws, for the frame's report.
    pub fn describe(&self, scene: &Scene) -> Vec<String> {
        let casters = scene.objects.iter().filter(|o| o.casts_shadows()).count();
        self.views
            .iter()
            .map(|v| {
                format!(
                    "shadow: {casters} caster(s) seen from light {} into a {}x{} map (layer {})",
                    v.light, v.size, v.size, v.layer
                )
            })
            .collect()
    }

    /// Shadow view `i`'s depth pass, of every object that casts shadows.
    #[allow(clippy::too_many_arguments)]
    pub fn record_view(
        &self,
        i: usize,
        encoder: &mut wgpu::CommandEncoder,
        pipe: &ShadowPipeline,
        scene: &Scene,
        meshes: &Meshes,
        device: &wgpu::Device,
        timestamps: Option<wgpu::RenderPassTimestampWrites<'_>>,
    ) {
        let v = &self.views[i];
        let l = v.layer as usize;
        let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("shadow"),
            color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                view: &self.layer_views[l],
                depth_slice: None,
                resolve_target: None,
                ops: wgpu::Operations {
                    // Nothing in the way: the far end, 1.0f32's bits.
                    load: wgpu::LoadOp::Clear(wgpu::Color {
                        r: f32::to_bits(1.0) as f64,
                        g: 0.0,
                        b: 0.0,
                        a: 0.0,
                    }),
                    store: wgpu::StoreOp::Store,
                },
            })],
            depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                view: &self.depth,
                depth_ops: Some(wgpu::Operations {
                    load: wgpu::LoadOp::Clear(1.0),
                    store: wgpu::StoreOp::Discard,
                }),
                stencil_ops: None,
            }),
            timestamp_writes: timestamps,
            occlusion_query_set: None,
            multiview_mask: None,
        });
        pass.set_pipeline(&pipe.pipeline);
        pass.set_viewport(0.0, 0.0, v.size as f32, v.size as f32, 0.0, 1.0);
        pass.set_scissor_rect(0, 0, v.size, v.size);
        pass.set_bind_group(0, &self.passes[l].1, &[]);
        for (oi, o) in scene.objects.iter().enumerate() {
            if !o.casts_shadows() {
                continue;
            }
            let mesh = meshes.get(device, &super::meshes::MeshKey::of(o));
            pass.set_bind_group(1, &self.objects[oi].1, &[]);
            pass.set_vertex_buffer(0, mesh.vertices.slice(..));
            pass.set_index_buffer(mesh.indices.slice(..), wgpu::IndexFormat::Uint32);
            pass.draw_indexed(0..mesh.count, 0, 0..1);
        }
    }

    /// Every layer into the buffer the variants read, after the views'
    /// passes.
    pub fn copy_to_buffer(&self, encoder: &mut wgpu::CommandEncoder) {
        for layer in 0..self.layers {
            encoder.copy_texture_to_buffer(
                wgpu::TexelCopyTextureInfo {
                    texture: &self.texture,
                    mip_level: 0,
                    origin: wgpu::Origin3d {
                        x: 0,
                        y: 0,
                        z: layer,
                    },
                    aspect: wgpu::TextureAspect::All,
                },
                wgpu::TexelCopyBufferInfo {
                    buffer: &self.texels,
                    layout: wgpu::TexelCopyBufferLayout {
                        offset: u64::from(layer) * u64::from(self.side) * u64::from(self.pitch) * 4,
                        bytes_per_row: Some(self.pitch * 4),
                        rows_per_image: Some(self.side),
                    },
                },
                wgpu::Extent3d {
                    width: self.side,
                    height: self.side,
                    depth_or_array_layers: 1,
                },
            );
        }
    }
}

/// The layers the maps' texture is made with: wgpu's GL backend makes a
/// texture of one layer a plain 2D one (no array view), and a square one
/// whose layers are a multiple of six a cube map — into whose faces our
/// layer views then do not render (a point light's six maps came back
/// black) — so neither count is allocated.
fn allocated_layers(layers: u32) -> u32 {
    match layers.max(2) {
        n if n.is_multiple_of(6) => n + 1,
        n => n,
    }
}

fn uniform(
    device: &wgpu::Device,
    layout: &wgpu::BindGroupLayout,
    size: u64,
    label: &'static str,
) -> (wgpu::Buffer, wgpu::BindGroup) {
    let buf = device.create_buffer(&wgpu::BufferDescriptor {
        label: Some(label),
        size,
        usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
        mapped_at_creation: false,
    });
    let group = device.create_bind_group(&wgpu::BindGroupDescriptor {
        label: Some(label),
        layout,
        entries: &[wgpu::BindGroupEntry {
            binding: 0,
            resource: buf.as_entire_binding(),
        }],
    });
    (buf, group)
}
