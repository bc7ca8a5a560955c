//! The embedding API: an engine names a material, its feature values and
//! its lights once, gets typed handles back, and looks pipelines up by
//! handle and target every frame — one hash lookup, no allocation.
//!
//! ```no_run
//! # fn demo(adapter: &wgpu::Adapter, device: wgpu::Device, queue: wgpu::Queue,
//! #         project: std::sync::Arc<glaze_compile::Project>) -> Result<(), Box<dyn std::error::Error>> {
//! use glaze_runtime::{Depth, Gpu, Materials, TargetDesc};
//! let mut materials = Materials::new(Gpu::from_device(adapter, device, queue)?, project);
//! let gooch = materials.material("gooch")?;
//! let variant = materials.variant_handle(gooch, &[("rim", "true")], &[("directional", 1)])?;
//! let target = materials.target(TargetDesc::new(wgpu::TextureFormat::Bgra8UnormSrgb)
//!     .with_depth(Depth::less(wgpu::TextureFormat::Depth32Float)));
//! // Every frame:
//! let pipeline = materials.pipeline(variant, target)?;
//! # let _ = pipeline; Ok(()) }
//! ```

use glaze_compile::{Count, VariantKey};

use super::{EmbedError, GpuVariant, Materials, ParamsWriter, pipeline};
use crate::RuntimeError;
use crate::materials::LightBlock;

/// A material of the project, resolved by name: its index and the
/// materials that resolved it, so another's handle is refused (as
/// variant and target handles are), never taken for a different material.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct MaterialHandle {
    pub(super) owner: u32,
    pub(super) index: u32,
}

/// A variant — material, feature values, light counts — compiled when it
/// was resolved: an index into the materials that resolved it (and their
/// number, so another's handle is refused). The same variant resolved
/// twice is the same handle.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct VariantHandle {
    pub(super) owner: u32,
    pub(super) index: u32,
}

/// A target an engine draws into, interned by [`Materials::target`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct TargetHandle {
    owner: u32,
    index: u32,
}

/// The depth attachment of a target.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Depth {
    pub format: wgpu::TextureFormat,
    pub compare: wgpu::CompareFunction,
    pub write: bool,
}

impl Depth {
    /// Tested with `Less` and written: an opaque pass.
    pub fn less(format: wgpu::TextureFormat) -> Self {
        Self {
            format,
            compare: wgpu::CompareFunction::Less,
            write: true,
        }
    }
}

/// What a pipeline draws into: part of what it is cached by — the same
/// variant for two targets is two pipelines of one shader module.
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
pub struct TargetDesc {
    /// One per `@location` the fragment writes (glaze's opaque and
    /// blended variants write location 0).
    pub colors: Vec<wgpu::ColorTargetState>,
    pub depth: Option<Depth>,
    pub samples: u32,
    pub alpha_to_coverage: bool,
    /// Faces culled (glaze's meshes wind counter-clockwise).
    pub cull: Option<wgpu::Face>,
    /// What the fragment hands the colour target.
    pub fragment: FragmentTarget,
}

/// What a variant's fragment stage hands its colour target.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum FragmentTarget {
    /// The colour as the variant computes it (float and 8-bit targets).
    #[default]
    Float,
    /// Its f32 bits as `vec4<u32>`, for an `Rgba32Uint` target that holds
    /// exact linear values where float targets cannot be rendered to
    /// (wgpu's GL): the entry point the runtime adds on such a device.
    Bits,
}

impl TargetDesc {
    /// One colour target of `format`, no blending, no depth, one sample,
    /// back faces culled.
    pub fn new(format: wgpu::TextureFormat) -> Self {
        Self {
            colors: vec![wgpu::ColorTargetState {
                format,
                blend: None,
                write_mask: wgpu::ColorWrites::ALL,
            }],
            depth: None,
            samples: 1,
            alpha_to_coverage: false,
            cull: Some(wgpu::Face::Back),
            fragment: FragmentTarget::Float,
        }
    }

    pub fn with_depth(mut self, depth: Depth) -> Self {
        self.depth = Some(depth);
        self
    }

    pub fn with_samples(mut self, samples: u32) -> Self {
        self.samples = samples;
        self
    }

    pub fn with_blend(mut self, blend: wgpu::BlendState) -> Self {
        for c in &mut self.colors {
            c.blend = Some(blend);
        }
        self
    }
}

impl Materials {
    /// The handle of a target (the same description, the same handle).
    pub fn target(&mut self, desc: TargetDesc) -> TargetHandle {
        let index = match self.targets.iter().position(|t| *t == desc) {
            Some(i) => i,
            None => {
                self.targets.push(desc);
                self.targets.len() - 1
            }
        };
        TargetHandle {
            owner: self.id,
            // As with variant handles: memory runs out long before 2^32.
            index: u32::try_from(index).expect("fewer than 2^32 targets"),
        }
    }

    /// The cache key of a variant handle.
    pub fn variant_key(&self, variant: VariantHandle) -> Result<VariantKey, EmbedError> {
        self.own(variant).map(|i| self.handles[i])
    }

    fn own(&self, variant: VariantHandle) -> Result<usize, EmbedError> {
        let i = variant.index as usize;
        if variant.owner != self.id || i >= self.handles.len() {
            return Err(EmbedError::ForeignHandle);
        }
        Ok(i)
    }

    /// The render pipeline of `variant` for `target`: made on first use,
    /// then two indexings with no allocation.
    pub fn pipeline(
        &mut self,
        variant: VariantHandle,
        target: TargetHandle,
    ) -> Result<&wgpu::RenderPipeline, RuntimeError> {
        let (v, t) = (variant.index as usize, target.index as usize);
        let made = self
            .table
            .get(v)
            .and_then(|row| row.get(t))
            .is_some_and(Option::is_some);
        if !made || variant.owner != self.id || target.owner != self.id {
            let p = self.make_pipeline(variant, target)?;
            if self.table.len() <= v {
                self.table.resize_with(v + 1, Vec::new);
            }
            let row = &mut self.table[v];
            if row.len() <= t {
                row.resize_with(t + 1, || None);
            }
            row[t] = Some(p);
        }
        Ok(self.table[v][t].as_ref().expect("made above"))
    }

    /// How many pipelines were made for an embedder's targets.
    pub fn pipelines_made(&self) -> usize {
        self.table.iter().flatten().filter(|p| p.is_some()).count()
    }

    /// The pipeline of `variant` for `target` if it was made, `None` if
    /// not yet: a lookup through `&self`. Another's handle is an error, as
    /// everywhere in this API.
    pub fn cached_pipeline(
        &self,
        variant: VariantHandle,
        target: TargetHandle,
    ) -> Result<Option<&wgpu::RenderPipeline>, EmbedError> {
        if variant.owner != self.id || target.owner != self.id {
            return Err(EmbedError::ForeignHandle);
        }
        Ok(self
            .table
            .get(variant.index as usize)
            .and_then(|row| row.get(target.index as usize))
            .and_then(Option::as_ref))
    }

    fn make_pipeline(
        &self,
        variant: VariantHandle,
        target: TargetHandle,
    ) -> Result<wgpu::RenderPipeline, RuntimeError> {
        let foreign = || RuntimeError::Embed(EmbedError::ForeignHandle);
        let key = self.variant_key(variant)?;
        if target.owner != self.id {
            return Err(foreign());
        }
        let desc = self
            .targets
            .get(target.index as usize)
            .ok_or_else(foreign)?;
        // The eager target's pipeline was made with the variant (on a
        // worker, for one the fallback made): no second one here.
        if self.eager_target.as_ref() == Some(desc)
            && let Some(p) = self.cache.peek(&key).and_then(|v| v.pipeline.clone())
        {
            return Ok(p);
        }
        self.create_pipeline(&key, desc)
    }

    /// A new render pipeline of the cached variant `key` for `target`,
    /// cached by nobody: for a caller that keeps its own (glaze's
    /// renderer keeps its pipelines by variant and pipeline state).
    /// [`Materials::pipeline`] is the cached path by handle.
    pub fn create_pipeline(
        &self,
        key: &VariantKey,
        target: &TargetDesc,
    ) -> Result<wgpu::RenderPipeline, RuntimeError> {
        let v = self
            .cache
            .peek(key)
            .ok_or(RuntimeError::Embed(EmbedError::ForeignHandle))?;
        self.work.count_pipeline();
        pipeline::create(
            &self.gpu,
            &v.layouts,
            &v.module,
            v.entries,
            target,
            &v.material,
            &v.description,
        )
    }

    /// What a variant is: its description, module, parameter and light
    /// layouts, how it binds its lights.
    pub fn info(&self, variant: VariantHandle) -> Result<&GpuVariant, EmbedError> {
        self.cache
            .peek(&self.variant_key(variant)?)
            .ok_or(EmbedError::ForeignHandle)
    }

    /// The bind group layouts of a variant: group 0 (frame and lights),
    /// group 1 (material, if it has parameters or hoisted values), group 2
    /// (object).
    pub fn bind_group_layouts(
        &self,
        variant: VariantHandle,
    ) -> Result<BindGroupLayouts<'_>, EmbedError> {
        let v = self.info(variant)?;
        let l = &v.layouts;
        Ok(BindGroupLayouts {
            frame: &l.frame,
            material: l.material.as_ref(),
            object: &l.object,
        })
    }

    /// The variant's `MaterialParams` bytes at the material's defaults.
    pub fn params(&self, variant: VariantHandle) -> Result<ParamsWriter, EmbedError> {
        let v = self.info(variant)?;
        let m = self
            .project
            .materials
            .get(&v.material)
            .ok_or(EmbedError::ForeignHandle)?;
        Ok(ParamsWriter::new(v, m))
    }

    /// The variant's light buffers, one per light kind it binds, sized for
    /// the counts its handle was resolved with, every field at its scene
    /// default (see [`LightBlock::new`]). A variant whose counts are read
    /// at run time (more lights of a kind than its exact threshold) has no
    /// counts of its own: that is an error naming [`Materials::lights_for`].
    pub fn lights(&self, variant: VariantHandle) -> Result<Vec<LightBlock>, EmbedError> {
        let v = self.info(variant)?;
        let key = self.variant_key(variant)?.lights;
        let dynamic: Vec<&str> = v
            .bindings
            .iter()
            .zip(&v.light_layouts)
            .filter(|(b, _)| b.dynamic)
            .map(|(_, l)| l.kind.as_str())
            .collect();
        if !dynamic.is_empty() {
            return Err(EmbedError::DynamicLights {
                material: v.material.clone(),
                kinds: dynamic.join(", "),
            });
        }
        Ok(self.blocks(v, |slot| match key.get(slot) {
            Count::Exact(n) => n,
            _ => 0,
        }))
    }

    /// The variant's light buffers sized for these light counts by
    /// configuration (`point`, `spot:windowed`, ...; as the handle was
    /// resolved): exact bindings must hold exactly their key's counts, a
    /// dynamic binding holds as many lights as given (and its counts).
    pub fn lights_for(
        &self,
        variant: VariantHandle,
        lights: &[(&str, u32)],
    ) -> Result<Vec<LightBlock>, EmbedError> {
        let v = self.info(variant)?;
        let key = self.variant_key(variant)?.lights;
        let lib = &self.project.library;
        let mut counts: Vec<(usize, u32)> = Vec::with_capacity(lights.len());
        for &(config, n) in lights {
            let Some((slot, _)) = lib.config(config) else {
                return Err(EmbedError::UnknownLight {
                    name: config.to_string(),
                    help: glaze_diag::suggestion(
                        config,
                        lib.configs
                            .iter()
                            .flat_map(|c| [c.label.as_str(), c.id.as_str()]),
                    ),
                });
            };
            counts.push((slot, n));
        }
        let given = |slot: usize| {
            counts
                .iter()
                .filter(|(s, _)| *s == slot)
                .map(|(_, n)| *n)
                .sum::<u32>()
        };
        for b in &v.bindings {
            for &slot in &b.slots {
                if let Count::Exact(n) = key.get(slot)
                    && given(slot) != n
                {
                    return Err(EmbedError::LightCount {
                        config: lib.configs[slot].label.clone(),
                        exact: n,
                        given: given(slot),
                    });
                }
            }
        }
        Ok(self.blocks(v, given))
    }

    fn blocks(&self, v: &GpuVariant, count: impl Fn(usize) -> u32) -> Vec<LightBlock> {
        v.bindings
            .iter()
            .zip(&v.light_layouts)
            .map(|(b, layout)| LightBlock::new(b, layout, &count))
            .collect()
    }

    /// The material bind group (group 1) for these parameter bytes: the
    /// hoisted values evaluated first if they are new. Make it when the
    /// parameters change, and keep it. A variant that reads textures needs
    /// [`Materials::material_bind_group_textured`] (here it is the typed
    /// `MissingTexture` error, never a wgpu validation failure).
    pub fn material_bind_group(
        &mut self,
        variant: VariantHandle,
        params: &ParamsWriter,
    ) -> Result<Option<wgpu::BindGroup>, RuntimeError> {
        self.material_bind_group_textured(variant, params, &[])
    }

    /// As [`Materials::material_bind_group`], with the view and sampler of
    /// each texture parameter the variant reads, by parameter name
    /// (`GpuVariant::textures` lists them; extra ones are ignored).
    pub fn material_bind_group_textured(
        &mut self,
        variant: VariantHandle,
        params: &ParamsWriter,
        textures: &[(&str, &wgpu::TextureView, &wgpu::Sampler)],
    ) -> Result<Option<wgpu::BindGroup>, RuntimeError> {
        let key = self.variant_key(variant)?;
        let v = self.info(variant)?;
        if !params.fits(v) {
            return Err(RuntimeError::Embed(EmbedError::ParamsOfAnother {
                writer: params.material().to_string(),
                variant: v.material.clone(),
            }));
        }
        let hoisted = self.hoisted_buffer(key, params.bytes())?;
        let v = self
            .cache
            .peek(&key)
            .ok_or(RuntimeError::Embed(EmbedError::ForeignHandle))?;
        let Some(layout) = v.layouts.material.as_ref() else {
            return Ok(None);
        };
        use wgpu::util::DeviceExt;
        let device = &self.gpu.device;
        let buffer = v.shape.params().then(|| {
            device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some("material params"),
                contents: params.bytes(),
                usage: wgpu::BufferUsages::UNIFORM,
            })
        });
        let mut entries = Vec::new();
        if let Some(b) = &buffer {
            entries.push(wgpu::BindGroupEntry {
                binding: 0,
                resource: b.as_entire_binding(),
            });
        }
        if let Some(h) = &hoisted {
            entries.push(wgpu::BindGroupEntry {
                binding: 1,
                resource: h.as_entire_binding(),
            });
        }
        for t in &v.textures {
            let Some((_, view, sampler)) = textures.iter().find(|(n, _, _)| *n == t.name) else {
                return Err(RuntimeError::Embed(EmbedError::MissingTexture {
                    variant: v.description.clone(),
                    texture: t.name.clone(),
                }));
            };
            entries.push(wgpu::BindGroupEntry {
                binding: t.texture,
                resource: wgpu::BindingResource::TextureView(view),
            });
            entries.push(wgpu::BindGroupEntry {
                binding: t.sampler,
                resource: wgpu::BindingResource::Sampler(sampler),
            });
        }
        Ok(Some(device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("material"),
            layout,
            entries: &entries,
        })))
    }
}

/// A variant's bind group layouts, for the engine's bind groups.
#[derive(Clone, Copy, Debug)]
pub struct BindGroupLayouts<'a> {
    pub frame: &'a wgpu::BindGroupLayout,
    pub material: Option<&'a wgpu::BindGroupLayout>,
    pub object: &'a wgpu::BindGroupLayout,
}
