//! Making a variant ready to draw from its WGSL — compiled on a miss or
//! loaded from a build: its layouts (shared by shape), shader module,
//! the eager target's pipeline and the hoist pipeline. The render thread
//! and the fallback workers make variants the same way, through `Make`.

use std::sync::Mutex;
use std::time::Instant;

use glaze_graph::FragmentOutput;
use glaze_template::Library;

use super::layouts::{LayoutCache, LightSlot, Shape};
use super::{GpuVariant, RuntimeBinding, TargetDesc, VariantSource, pipeline};
use crate::{Gpu, RuntimeError};

/// What making a variant reads: the device, the library its lights are
/// named in, the layouts made so far (shared with the workers, so one
/// shape has one set of layouts) and the target whose pipeline each
/// opaque variant gets at once.
pub(crate) struct Make<'a> {
    pub gpu: &'a Gpu,
    pub library: &'a Library,
    pub layouts: &'a Mutex<LayoutCache>,
    pub eager_target: Option<&'a TargetDesc>,
}

/// The compute pipeline of a variant's hoisted nodes.
pub(crate) fn hoist_pipeline(
    gpu: &Gpu,
    material: &str,
    wgsl: &str,
    describe: &str,
) -> Result<wgpu::ComputePipeline, RuntimeError> {
    let device = &gpu.device;
    gpu.scoped(|| {
        let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some(describe),
            source: wgpu::ShaderSource::Wgsl(wgsl.into()),
        });
        device.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
            label: Some(describe),
            layout: None,
            module: &module,
            entry_point: Some(glaze_graph::HOIST_ENTRY),
            compilation_options: Default::default(),
            cache: gpu.pipeline_cache(),
        })
    })
    .map_err(|message| RuntimeError::Wgpu {
        during: "creating the hoist pipeline",
        material: material.into(),
        variant: describe.into(),
        message: message.to_string(),
    })
}

impl Make<'_> {
    /// A variant ready to draw from its WGSL (compiled or loaded).
    pub(crate) fn make(
        &self,
        s: VariantSource<'_>,
        start: Instant,
    ) -> Result<GpuVariant, RuntimeError> {
        let lib = self.library;
        let mut bindings = Vec::with_capacity(s.bindings.len());
        for b in s.bindings {
            let kind = lib.light(&b.kind).map(|(k, _)| k);
            let slots: Option<Vec<usize>> = b
                .configs
                .iter()
                .map(|c| lib.config(c).map(|(s, _)| s))
                .collect();
            let (Some(kind), Some(slots)) = (kind, slots) else {
                return Err(RuntimeError::ForeignVariant {
                    variant: s.describe.clone(),
                    problem: format!(
                        "binds light kind `{}` with configurations {:?} that this project's library.toml does not have",
                        b.kind, b.configs
                    ),
                });
            };
            bindings.push(RuntimeBinding {
                kind,
                binding: b.binding,
                dynamic: b.dynamic,
                slots,
                lights_offset: b.lights_offset,
            });
        }
        let mut slots = Vec::with_capacity(s.bindings.len());
        for b in s.bindings {
            let Some(layout) = s.light_layouts.iter().find(|l| l.kind == b.kind) else {
                return Err(RuntimeError::ForeignVariant {
                    variant: s.describe.clone(),
                    problem: format!("binds light kind `{}` without its struct layout", b.kind),
                });
            };
            slots.push(LightSlot::new(b, layout.stride));
        }
        let mut shape = Shape::new(
            slots,
            s.params_size,
            s.hoist.map(|(_, size)| size),
            s.output,
            s.shadows,
        );
        shape.textures = s.textures.iter().map(|t| (t.texture, t.sampler)).collect();
        for a in s.attributes {
            match a.as_str() {
                "uv" => shape.attributes.uv = true,
                "tangent" => shape.attributes.tangent = true,
                other => {
                    return Err(RuntimeError::ForeignVariant {
                        variant: s.describe.clone(),
                        problem: format!(
                            "reads the mesh attribute `{other}`, which glaze does not have (uv, tangent)"
                        ),
                    });
                }
            }
        }
        if bindings.iter().any(|b| b.dynamic) {
            let l = &self.gpu.limits;
            if l.max_storage_buffers_per_shader_stage == 0 {
                return Err(RuntimeError::Limit(crate::Limit {
                    what: format!(
                        "`{}` reads its lights from a storage buffer, and this device has none in the vertex and fragment stages",
                        s.describe
                    ),
                    needed: 1,
                    name: "max_storage_buffers_per_shader_stage",
                    limit: 0,
                }));
            }
        }
        let layouts = self
            .layouts
            .lock()
            .expect("not poisoned")
            .get(&self.gpu.device, &shape);
        let (module, entries) = pipeline::module(self.gpu, s.material, s.wgsl, s.ir, &s.describe)?;
        // The one pipeline every opaque variant needs is made now (a
        // prewarm compiles it); the rest as frames ask for them.
        let pipeline = match (self.eager_target, s.output) {
            (Some(target), FragmentOutput::Opaque) => Some(pipeline::create(
                self.gpu,
                &layouts,
                &module,
                entries,
                target,
                s.material,
                &s.describe,
            )?),
            _ => None,
        };
        // Where the driver compiles at the first draw, that draw happens
        // here: on the worker, or in the warm-up.
        if let (Some(p), Some(target)) = (&pipeline, self.eager_target) {
            super::prime::prime(self.gpu, &layouts, &shape, p, target);
        }
        let hoist = match s.hoist {
            Some((w, size)) => Some((hoist_pipeline(self.gpu, s.material, w, &s.describe)?, size)),
            None => None,
        };
        if let Some((p, size)) = &hoist {
            super::prime::prime_hoist(self.gpu, p, shape.params_size, *size);
        }
        Ok(GpuVariant {
            material: s.material.to_string(),
            description: s.describe,
            pipeline,
            module,
            entries,
            params: s.params,
            params_size: s.params_size,
            light_layouts: s.light_layouts,
            bindings,
            shape,
            layouts,
            textures: s.textures.to_vec(),
            light_sums: s.light_sums,
            compile_time: start.elapsed(),
            hoist,
        })
    }
}
