//! A scene's draws: per object its buffers and bind groups, per sample
//! frame the camera (jittered where the frame samples off the pixel
//! centre), and the recording of one opaque pass over them.

use glam::{DMat4, DVec3};
use glaze_compile::{Project, VariantKey};
use glaze_scene::Scene;
use wgpu::util::DeviceExt;

use super::frame::LightBuffers;
use super::meshes::{MeshBuffers, MeshKey, Meshes};
use crate::RenderError;
use glaze_runtime::{
    FRAME_SIZE, FrameUniform, Materials, OBJECT_SIZE, ObjectUniform, RuntimeError,
};
use std::collections::HashMap;

/// The projection that makes pixel `k` of a frame hold the shade at image
/// position `k + offset` (from the pixel's top-left corner): the image
/// shifted by `(½ − offset)` pixels, in clip space so that it holds for
/// every depth.
pub(super) fn jittered(view_proj: DMat4, offset: (f64, f64), width: u32, height: u32) -> DMat4 {
    let dx = 2.0 * (0.5 - offset.0) / width as f64;
    let dy = -2.0 * (0.5 - offset.1) / height as f64;
    DMat4::from_translation(DVec3::new(dx, dy, 0.0)) * view_proj
}

struct Draw {
    /// Group 0 per sample frame: the frame's camera and the lights
    /// (shared by the objects of one variant).
    frames: Vec<wgpu::BindGroup>,
    /// Shared by the objects of one variant with equal parameters.
    material: Option<wgpu::BindGroup>,
    object: wgpu::BindGroup,
    mesh: MeshBuffers,
    /// Its mesh's uv and tangent (vertex slot 2), where its variant reads them.
    surface: Option<wgpu::Buffer>,
    /// Whether its fragments read nothing of its own `Object` (its seed):
    /// then a run of such draws with the same pipeline, mesh and groups is
    /// one instanced draw.
    instanceable: bool,
}

/// A variant's frame groups (group 0), one per sample frame: the frame
/// uniform, its light buffers, and the shadow data where it reads them.
fn frame_groups(
    device: &wgpu::Device,
    limits: &wgpu::Limits,
    i: &DrawInputs<'_>,
    v: &glaze_runtime::GpuVariant,
    layout: &glaze_runtime::Layouts,
    frame_bufs: &[wgpu::Buffer],
    lights: &mut LightBuffers,
) -> Result<Vec<wgpu::BindGroup>, RenderError> {
    let mut light_bufs: Vec<(u32, wgpu::Buffer)> = Vec::new();
    for b in &v.bindings {
        let kind = &i.project.library.lights[b.kind].name;
        let light_layout = v
            .light_layouts
            .iter()
            .find(|l| &l.kind == kind)
            .ok_or_else(|| RuntimeError::ForeignVariant {
                variant: v.description.clone(),
                problem: format!("has no layout for its {kind} lights"),
            })?;
        let buf = lights.buffer(device, limits, b, light_layout)?.clone();
        light_bufs.push((b.binding, buf));
    }
    Ok(frame_bufs
        .iter()
        .map(|frame_buf| {
            let mut entries = vec![wgpu::BindGroupEntry {
                binding: 0,
                resource: frame_buf.as_entire_binding(),
            }];
            entries.extend(
                light_bufs
                    .iter()
                    .map(|(binding, buf)| wgpu::BindGroupEntry {
                        binding: *binding,
                        resource: buf.as_entire_binding(),
                    }),
            );
            if let (true, Some(sh)) = (v.shape.shadows, i.shadows) {
                entries.push(wgpu::BindGroupEntry {
                    binding: glaze_graph::SHADOW_DATA_BINDING,
                    resource: sh.data.as_entire_binding(),
                });
                entries.push(wgpu::BindGroupEntry {
                    binding: glaze_graph::SHADOW_MAP_BINDING,
                    resource: sh.texels.as_entire_binding(),
                });
            }
            device.create_bind_group(&wgpu::BindGroupDescriptor {
                label: Some("frame"),
                layout: &layout.frame,
                entries: &entries,
            })
        })
        .collect())
}

/// An object's material group (group 1): its parameters and the
/// hoisted values they give, as its variant binds them.
fn material_group(
    device: &wgpu::Device,
    v: &glaze_runtime::GpuVariant,
    layout: &wgpu::BindGroupLayout,
    params: &wgpu::Buffer,
    hoisted: Option<&wgpu::Buffer>,
    textures: &[super::textures::Bound],
) -> wgpu::BindGroup {
    let mut entries = Vec::new();
    if v.shape.params() {
        entries.push(wgpu::BindGroupEntry {
            binding: 0,
            resource: params.as_entire_binding(),
        });
    }
    if let (true, Some(hb)) = (v.shape.hoisted(), hoisted) {
        entries.push(wgpu::BindGroupEntry {
            binding: 1,
            resource: hb.as_entire_binding(),
        });
    }
    for t in textures {
        entries.push(wgpu::BindGroupEntry {
            binding: t.texture_binding,
            resource: wgpu::BindingResource::TextureView(&t.texture.view),
        });
        entries.push(wgpu::BindGroupEntry {
            binding: t.sampler_binding,
            resource: wgpu::BindingResource::Sampler(&t.sampler),
        });
    }
    device.create_bind_group(&wgpu::BindGroupDescriptor {
        label: Some("material"),
        layout,
        entries: &entries,
    })
}

/// What every frame of a scene draws.
pub(super) struct Draws {
    draws: Vec<Draw>,
    /// Every object's transform and normal matrix (vertex slot 1).
    instances: wgpu::Buffer,
    /// Draw calls recorded since the frame began (`take_calls`).
    calls: std::sync::atomic::AtomicU32,
    /// Every buffer the draws read whose content comes from the scene,
    /// with the bytes it holds.
    uploads: Vec<Upload>,
    scratch: Vec<u8>,
}

struct Upload {
    buffer: wgpu::Buffer,
    bytes: Vec<u8>,
    what: Holds,
}

/// A uniform buffer holding `bytes`, listed in `uploads` so that a later
/// frame rewrites it when what it holds changes.
fn uniform_upload(
    device: &wgpu::Device,
    label: &str,
    bytes: Vec<u8>,
    what: Holds,
    uploads: &mut Vec<Upload>,
) -> wgpu::Buffer {
    let buffer = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
        label: Some(label),
        contents: &bytes,
        usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
    });
    uploads.push(Upload {
        buffer: buffer.clone(),
        bytes,
        what,
    });
    buffer
}

/// Where an upload's bytes come from.
enum Holds {
    /// The sample frame's camera and pass parameters.
    Frame(usize),
    Object(usize),
    /// The instance buffer: every object's transform.
    Instances,
    Material(usize),
    Lights(super::frame::LightRecipe),
}

/// What decides the buffers, bind groups and meshes of a scene's draws:
/// equal shapes can share them, rewriting only their contents.
#[derive(Clone, Debug, PartialEq)]
pub(super) struct DrawsShape {
    keys: Vec<VariantKey>,
    meshes: Vec<MeshKey>,
    hoisted: Vec<Option<wgpu::Buffer>>,
    frames: usize,
    /// Lights per configuration slot (a dynamic variant's storage size).
    lights: Vec<(usize, u32)>,
    /// The shadow data the frame bind groups point at.
    shadows: Option<wgpu::Buffer>,
    /// Per object, the first object whose material group it shares (same
    /// variant, parameter bytes, hoisted values and textures).
    material_groups: Vec<usize>,
    /// Per object, the images and samplers it binds.
    textures: Vec<Vec<TextureKey>>,
}

type TextureKey = (glaze_compile::textures::TextureId, glaze_material::Sampling);

fn texture_keys(i: &DrawInputs<'_>, oi: usize) -> Vec<TextureKey> {
    i.textures[oi].iter().map(|t| t.id.clone()).collect()
}

/// Per object, the first object with the same variant, material bytes and
/// hoisted buffer: they share one material bind group.
// wgpu::Buffer hashes and compares by its id, which never changes.
#[allow(clippy::mutable_key_type)]
fn material_groups(i: &DrawInputs<'_>) -> Vec<usize> {
    type Key<'a> = (
        &'a VariantKey,
        &'a [u8],
        Option<&'a wgpu::Buffer>,
        Vec<TextureKey>,
    );
    let mut first: HashMap<Key<'_>, usize> = HashMap::new();
    (0..i.keys.len())
        .map(|oi| {
            *first
                .entry((
                    &i.keys[oi],
                    i.material_bytes[oi].as_slice(),
                    i.hoisted[oi].as_ref(),
                    texture_keys(i, oi),
                ))
                .or_insert(oi)
        })
        .collect()
}

impl DrawsShape {
    pub fn of(i: &DrawInputs<'_>) -> Self {
        Self {
            keys: i.keys.to_vec(),
            meshes: i.scene.objects.iter().map(MeshKey::of).collect(),
            hoisted: i.hoisted.to_vec(),
            frames: i.frames.len(),
            lights: i.scene.light_counts(),
            shadows: i.shadows.map(|s| s.data.clone()),
            material_groups: material_groups(i),
            textures: (0..i.keys.len()).map(|oi| texture_keys(i, oi)).collect(),
        }
    }
}

/// The instance buffer's bytes: every object's transform, in order.
fn instance_bytes_into(scene: &Scene, out: &mut Vec<u8>) {
    out.clear();
    for (oi, o) in scene.objects.iter().enumerate() {
        out.extend_from_slice(
            &ObjectUniform::from_dmat4(o.transform, 0, draw_index(oi)).instance_bytes(),
        );
    }
}

/// The frame uniform of one sample frame.
fn frame_bytes(scene: &Scene, f: &FrameParams) -> [u8; FRAME_SIZE] {
    let (w, h) = (scene.output.width, scene.output.height);
    let view_proj = scene.camera.projection(scene.aspect()) * scene.camera.view();
    let m = if f.offset == (0.5, 0.5) {
        view_proj
    } else {
        jittered(view_proj, f.offset, w, h)
    };
    let mut encode = [0f32; 4];
    for (e, v) in encode.iter_mut().zip(&scene.output.encoding_params) {
        *e = *v as f32;
    }
    FrameUniform {
        view_proj: m.as_mat4().to_cols_array(),
        eye: scene.camera.position.as_vec3().to_array(),
        encode,
        pass: f.pass,
    }
    .bytes()
}

/// The object uniform of object `oi`.
fn object_bytes(o: &glaze_scene::Object, seed: u32, oi: usize) -> [u8; OBJECT_SIZE] {
    ObjectUniform::from_dmat4(o.transform, seed, draw_index(oi))
        .with_cutoff(o.alpha_cutoff.unwrap_or(0.0) as f32)
        .bytes()
}

/// Object `oi`'s index as the GPU sees it (its instance, its `draw`).
/// Converted checked, like the handles' indices: a scene's objects take
/// hundreds of bytes each, so memory runs out long before 2^32 of them.
fn draw_index(oi: usize) -> u32 {
    u32::try_from(oi).expect("fewer than 2^32 objects")
}

/// What `Draws::new` reads.
pub(super) struct DrawInputs<'a> {
    pub project: &'a Project,
    pub materials: &'a Materials,
    pub scene: &'a Scene,
    pub keys: &'a [VariantKey],
    pub material_bytes: &'a [Vec<u8>],
    pub hoisted: &'a [Option<wgpu::Buffer>],
    /// Per object, the textures its variant binds.
    pub textures: &'a [Vec<super::textures::Bound>],
    /// Each sample frame's position and pass parameters.
    pub frames: &'a [FrameParams],
    /// Each object's random seed (`object.seed.x`).
    pub seeds: &'a [u32],
    pub meshes: &'a Meshes,
    /// The frame's shadow maps, when a light casts shadows.
    pub shadows: Option<&'a super::shadow::ShadowMaps>,
}

/// One sample frame of a scene.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) struct FrameParams {
    /// The fractional sample position (from the pixel's corner).
    pub offset: (f64, f64),
    /// `frame.pass`: the stochastic frame; the image width and list
    /// capacity.
    pub pass: [u32; 4],
}

/// A colour attachment of a pass.
pub(super) struct ColorAttachment<'a> {
    pub view: &'a wgpu::TextureView,
    pub resolve: Option<&'a wgpu::TextureView>,
    /// `None`: load what is there.
    pub clear: Option<wgpu::Color>,
    pub store: bool,
}

/// The depth attachment of a pass.
pub(super) struct DepthAttachment<'a> {
    pub view: &'a wgpu::TextureView,
    /// `None`: load what is there (a later pass testing against the
    /// opaque depth).
    pub clear: Option<f32>,
    pub store: bool,
}

impl Draws {
    /// The draws of `shape` (`DrawsShape::of(&i)`, whose material groups
    /// they share).
    pub fn new(
        device: &wgpu::Device,
        limits: &wgpu::Limits,
        i: DrawInputs<'_>,
        shape: &DrawsShape,
    ) -> Result<Self, RenderError> {
        let scene = i.scene;
        let mut uploads = Vec::new();
        let frame_bufs: Vec<wgpu::Buffer> = i
            .frames
            .iter()
            .enumerate()
            .map(|(k, f)| {
                let bytes = frame_bytes(scene, f).to_vec();
                uniform_upload(device, "frame", bytes, Holds::Frame(k), &mut uploads)
            })
            .collect();
        let mut lights = LightBuffers::new(device, scene);
        let mut draws: Vec<Draw> = Vec::with_capacity(scene.objects.len());
        let groups = &shape.material_groups;
        let mut frames_of: HashMap<VariantKey, Vec<wgpu::BindGroup>> = HashMap::new();
        for (oi, (o, key)) in scene.objects.iter().zip(i.keys).enumerate() {
            let v = i.materials.variant_by_key(key).expect("ensured");
            let layout = i.materials.layouts_of(key).expect("made with the variant");
            let instanceable = v.shape.pass_group.is_none() && !v.shape.object_in_fragment;
            let obuf = uniform_upload(
                device,
                "object",
                object_bytes(o, i.seeds[oi], oi).to_vec(),
                Holds::Object(oi),
                &mut uploads,
            );
            let object_entries = vec![wgpu::BindGroupEntry {
                binding: 0,
                resource: obuf.as_entire_binding(),
            }];
            let object = device.create_bind_group(&wgpu::BindGroupDescriptor {
                label: Some("object"),
                layout: &layout.object,
                entries: &object_entries,
            });
            let mesh_key = MeshKey::of(o);
            let mesh = i.meshes.get(device, &mesh_key);
            let surface = v
                .shape
                .attributes
                .any()
                .then(|| i.meshes.surface(device, &mesh_key));
            // The objects of one variant share its frame groups, and those
            // with equal parameters its material group.
            if let Some(frames) = frames_of.get(key)
                && groups[oi] != oi
            {
                let material = draws[groups[oi]].material.clone();
                draws.push(Draw {
                    frames: frames.clone(),
                    material,
                    object,
                    mesh,
                    surface,
                    instanceable,
                });
                continue;
            }
            let frames = match frames_of.get(key) {
                Some(f) => f.clone(),
                None => frame_groups(device, limits, &i, v, layout, &frame_bufs, &mut lights)?,
            };
            frames_of.entry(*key).or_insert_with(|| frames.clone());
            let material = layout.material.as_ref().map(|ml| {
                let bytes = i.material_bytes[oi].clone();
                let params =
                    uniform_upload(device, "material", bytes, Holds::Material(oi), &mut uploads);
                material_group(
                    device,
                    v,
                    ml,
                    &params,
                    i.hoisted[oi].as_ref(),
                    &i.textures[oi],
                )
            });
            draws.push(Draw {
                frames,
                material,
                object,
                mesh,
                surface,
                instanceable,
            });
        }
        let mut bytes = Vec::new();
        instance_bytes_into(scene, &mut bytes);
        let instances = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("instances"),
            // A scene without objects still binds a buffer.
            contents: if bytes.is_empty() {
                &[0u8; 128]
            } else {
                &bytes
            },
            usage: wgpu::BufferUsages::VERTEX | wgpu::BufferUsages::COPY_DST,
        });
        uploads.push(Upload {
            buffer: instances.clone(),
            bytes,
            what: Holds::Instances,
        });
        for (buffer, recipe) in std::mem::take(&mut lights.made) {
            let bytes = lights.bytes(&recipe);
            uploads.push(Upload {
                buffer,
                bytes,
                what: Holds::Lights(recipe),
            });
        }
        Ok(Self {
            draws,
            instances,
            calls: std::sync::atomic::AtomicU32::new(0),
            uploads,
            scratch: Vec::new(),
        })
    }

    /// A later frame of the same shape (`DrawsShape`): every buffer's
    /// bytes computed from its scene, and written where they changed —
    /// no buffer, bind group or mesh made. Returns how many were written.
    pub fn update(&mut self, queue: &wgpu::Queue, i: &DrawInputs<'_>) -> usize {
        let lights = LightBuffers::bytes_only(i.scene);
        let mut written = 0;
        // Each upload's bytes are computed into one scratch vector and
        // copied into the kept ones only where they differ: no allocation
        // per object.
        let scratch = &mut self.scratch;
        for u in &mut self.uploads {
            let bytes: &[u8] = match &u.what {
                Holds::Frame(k) => {
                    scratch.clear();
                    scratch.extend_from_slice(&frame_bytes(i.scene, &i.frames[*k]));
                    scratch
                }
                Holds::Object(oi) => {
                    scratch.clear();
                    scratch.extend_from_slice(&object_bytes(
                        &i.scene.objects[*oi],
                        i.seeds[*oi],
                        *oi,
                    ));
                    scratch
                }
                Holds::Instances => {
                    instance_bytes_into(i.scene, scratch);
                    scratch
                }
                Holds::Material(oi) => &i.material_bytes[*oi],
                Holds::Lights(r) => {
                    *scratch = lights.bytes(r);
                    scratch
                }
            };
            if bytes != u.bytes.as_slice() {
                queue.write_buffer(&u.buffer, 0, bytes);
                u.bytes.clear();
                u.bytes.extend_from_slice(bytes);
                written += 1;
            }
        }
        written
    }

    /// Records one pass of sample frame `frame`: the given attachments,
    /// and `objects` drawn in order, each with its pipeline (and
    /// `group3`, a transparency pass's bindings, where given).
    #[allow(clippy::too_many_arguments)]
    pub fn record(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        colors: &[ColorAttachment<'_>],
        depth: &DepthAttachment<'_>,
        frame: usize,
        objects: &[(usize, wgpu::RenderPipeline)],
        group3: Option<&wgpu::BindGroup>,
        timestamps: Option<wgpu::RenderPassTimestampWrites<'_>>,
    ) {
        let store = |s: bool| {
            if s {
                wgpu::StoreOp::Store
            } else {
                wgpu::StoreOp::Discard
            }
        };
        let color_attachments: Vec<Option<wgpu::RenderPassColorAttachment<'_>>> = colors
            .iter()
            .map(|c| {
                Some(wgpu::RenderPassColorAttachment {
                    view: c.view,
                    depth_slice: None,
                    resolve_target: c.resolve,
                    ops: wgpu::Operations {
                        load: c.clear.map_or(wgpu::LoadOp::Load, wgpu::LoadOp::Clear),
                        store: store(c.store),
                    },
                })
            })
            .collect();
        let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("scene"),
            color_attachments: &color_attachments,
            depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                view: depth.view,
                depth_ops: Some(wgpu::Operations {
                    load: depth.clear.map_or(wgpu::LoadOp::Load, wgpu::LoadOp::Clear),
                    store: store(depth.store),
                }),
                stencil_ops: None,
            }),
            timestamp_writes: timestamps,
            occlusion_query_set: None,
            multiview_mask: None,
        });
        pass.set_vertex_buffer(1, self.instances.slice(..));
        let mut k = 0;
        let mut calls = 0;
        while k < objects.len() {
            let (oi, pipeline) = &objects[k];
            let d = &self.draws[*oi];
            // A run of consecutive objects drawn alike: one instanced draw.
            let mut n = 1;
            while d.instanceable && k + n < objects.len() {
                let (oj, pj) = &objects[k + n];
                let e = &self.draws[*oj];
                let alike = *oj == *oi + n
                    && pj == pipeline
                    && e.instanceable
                    && e.mesh.vertices == d.mesh.vertices
                    && e.frames[frame] == d.frames[frame]
                    && e.material == d.material;
                if !alike {
                    break;
                }
                n += 1;
            }
            pass.set_pipeline(pipeline);
            pass.set_bind_group(0, &d.frames[frame], &[]);
            if let Some(m) = &d.material {
                pass.set_bind_group(1, m, &[]);
            }
            pass.set_bind_group(2, &d.object, &[]);
            if let Some(g) = group3 {
                pass.set_bind_group(3, g, &[]);
            }
            pass.set_vertex_buffer(0, d.mesh.vertices.slice(..));
            if let Some(s) = &d.surface {
                pass.set_vertex_buffer(2, s.slice(..));
            }
            pass.set_index_buffer(d.mesh.indices.slice(..), wgpu::IndexFormat::Uint32);
            let first = draw_index(*oi);
            pass.draw_indexed(0..d.mesh.count, 0, first..draw_index(*oi + n));
            calls += 1;
            k += n;
        }
        self.calls
            .fetch_add(calls, std::sync::atomic::Ordering::Relaxed);
    }

    /// The draw calls recorded since the last call.
    pub fn take_calls(&self) -> u32 {
        self.calls.swap(0, std::sync::atomic::Ordering::Relaxed)
    }
}

/// The clear colour of a target: for the frame's integer target, the bits
/// of the f32 values (an integer target's clear value is its integer
/// content).
pub(super) fn clear_color(bg: DVec3, float: bool) -> wgpu::Color {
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
