//! Before a frame is recorded: the variants its objects need (compiled on
//! a miss) and their material values, what the device must offer for its
//! sampling, and the pipelines its sample count and antialiasing pass
//! need — made once, kept by the renderer.

use std::collections::BTreeMap;

use glaze_compile::{LightKey, VariantKey};
use glaze_scene::Scene;

use super::antialias::Sampling;
use super::transparency::{Compositing, Method};
use super::{FrameReport, Renderer};
use crate::RenderError;
use glaze_runtime::GpuVariant;
use glaze_runtime::{Served, param_bytes, put_features};

/// The variants of a scene's objects and their material values.
pub(super) struct Prepared {
    pub keys: Vec<VariantKey>,
    pub material_bytes: Vec<Vec<u8>>,
    pub hoisted: Vec<Option<wgpu::Buffer>>,
    /// Per object, the textures its variant binds.
    pub textures: Vec<Vec<super::textures::Bound>>,
}

impl Renderer {
    /// The variants of the scene's objects (compiled on a miss), the
    /// loop-limit check, and each object's parameter bytes and hoisted
    /// values.
    pub(super) fn prepare(
        &mut self,
        scene: &Scene,
        comp: &Compositing,
        report: &mut FrameReport,
    ) -> Result<Prepared, RenderError> {
        // Exact variants finished on the worker replace their fallbacks
        // from this frame on.
        report.swapped = self.materials.poll_compiled()?;
        let counts = scene.light_counts();
        // The variants this scene calls for, and only those. The lights
        // part of a key is the same for every object of a material.
        let mut light_keys: BTreeMap<u32, LightKey> = BTreeMap::new();
        let mut keys = Vec::with_capacity(scene.objects.len());
        let workflow = scene
            .workflow(&self.project().library)
            .ok_or_else(|| RenderError::UnknownEncoding(scene.output.encoding.clone()))?;
        for (i, o) in scene.objects.iter().enumerate() {
            if self.materials.keys().name(o.material_index) != Some(o.material.as_str()) {
                return Err(RenderError::ForeignScene {
                    material: o.material.clone(),
                    index: o.material_index,
                });
            }
            let lights = match light_keys.get(&o.material_index) {
                Some(l) => *l,
                None => {
                    let l = self.materials.light_key(o.material_index, &counts)?;
                    light_keys.insert(o.material_index, l);
                    l
                }
            };
            let (key, served) = self.materials.variant_served(
                o.material_index,
                &o.features,
                lights,
                workflow,
                comp.form(scene, i),
            )?;
            let compiled = served == Served::Compiled;
            match served {
                Served::Cached | Served::Compiled if key.any_features() => {
                    report.drawn.ubershader += 1
                }
                Served::Cached | Served::Compiled => report.drawn.exact += 1,
                Served::Fallback { exact } => {
                    report.drawn.dynamic += 1;
                    if !report.fallbacks.contains(&exact) {
                        report.fallbacks.push(exact);
                    }
                }
                Served::Ubershader { exact } => {
                    report.drawn.ubershader += 1;
                    if !report.fallbacks.contains(&exact) {
                        report.fallbacks.push(exact);
                    }
                }
            }
            let desc = self
                .materials
                .variant_by_key(&key)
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
        if let Some(limit) = self.gpu().loop_limit() {
            for key in &keys {
                let v = self.materials.cache().peek(key).expect("ensured above");
                let needed = loop_iterations(&self.project().library, v, &counts);
                if needed > limit {
                    return Err(RenderError::Limit(glaze_runtime::Limit {
                        what: format!(
                            "`{}` on {}, whose shaders stop after {limit} loop iterations, loops over the scene's lights",
                            v.description,
                            self.gpu().adapter.name
                        ),
                        needed,
                        name: "loop limiter (Mesa gallivm)",
                        limit,
                    }));
                }
            }
        }
        // Material parameters per object, and the hoisted values they give
        // (evaluated only when they are new).
        let mut material_bytes = Vec::with_capacity(scene.objects.len());
        let mut hoisted = Vec::with_capacity(scene.objects.len());
        for (o, key) in scene.objects.iter().zip(&keys) {
            let v = self.materials.cache().peek(key).expect("ensured above");
            let m = self.project().materials.get(&o.material).expect("known");
            // The object's values (checked when the scene was), else the
            // material's defaults.
            let mut bytes = param_bytes(v, m, |name| o.params.get(name).map(Vec::as_slice));
            put_features(v, &mut bytes, &o.features);
            hoisted.push(self.materials.hoisted_buffer(*key, &bytes)?);
            material_bytes.push(bytes);
        }
        let variants: Vec<&GpuVariant> = keys
            .iter()
            .map(|k| self.materials.cache().peek(k).expect("ensured above"))
            .collect();
        let textures = self
            .textures
            .bind(self.gpu(), &self.project().sources, scene, &variants)?;
        Ok(Prepared {
            keys,
            material_bytes,
            hoisted,
            textures,
        })
    }

    /// What the device must offer for the scene's sampling, checked before
    /// anything is drawn: an MSAA count the adapter lacks is the scene's
    /// error, at the line that asked for it.
    pub(super) fn check_sampling(
        &self,
        scene: &Scene,
        sampling: &Sampling,
    ) -> Result<(), RenderError> {
        let loc = scene.output.antialias.as_ref().map(|a| a.loc.clone());
        match sampling {
            Sampling::Msaa { samples } if *samples > 1 => {
                let offered = &self.gpu().msaa_counts;
                if !offered.contains(samples) {
                    let list: Vec<String> = std::iter::once(1)
                        .chain(offered.iter().copied())
                        .map(|n| n.to_string())
                        .collect();
                    return Err(RenderError::Unsupported {
                        loc: loc.expect("MSAA comes from [output.antialias]"),
                        message: format!(
                            "{} ({}) cannot multisample glaze's {} target with {samples} samples",
                            self.gpu().adapter.name,
                            self.gpu().backend,
                            if self.gpu().msaa_hardware_resolve {
                                "Rgba16Float"
                            } else {
                                self.target_name()
                            }
                        ),
                        help: format!("this device offers samples = {}", list.join(", ")),
                    });
                }
            }
            Sampling::Frames { plan, held, .. } => {
                let l = &self.gpu().limits;
                if l.max_storage_buffers_per_shader_stage == 0 {
                    return Err(RenderError::Limit(glaze_runtime::Limit {
                        what: "the resolve of supersampled frames reads its taps from a storage buffer".into(),
                        needed: 1,
                        name: "max_storage_buffers_per_shader_stage",
                        limit: 0,
                    }));
                }
                let layers = plan.frames.len() as u64;
                if *held && layers > l.max_texture_array_layers as u64 {
                    return Err(RenderError::Limit(glaze_runtime::Limit {
                        what: format!("holding {layers} sample frames in one texture array"),
                        needed: layers,
                        name: "max_texture_array_layers",
                        limit: l.max_texture_array_layers as u64,
                    }));
                }
            }
            _ => {}
        }
        Ok(())
    }

    pub(super) fn target_name(&self) -> &'static str {
        if self.gpu().float_target {
            "Rgba32Float"
        } else {
            "Rgba32Uint (f32 bits)"
        }
    }

    /// What the device must offer for the scene's transparency: storage
    /// writes from fragments (lists), a renderable accumulation format.
    pub(super) fn check_transparency(
        &self,
        scene: &Scene,
        comp: &Compositing,
    ) -> Result<(), RenderError> {
        let loc = scene.output.transparency.loc.clone();
        match comp.method {
            Method::List { capacity } => {
                if !self.gpu().fragment_storage {
                    return Err(RenderError::Unsupported {
                        loc,
                        message: format!(
                            "{} ({}) cannot write storage buffers from fragment shaders, which per-pixel lists need",
                            self.gpu().adapter.name,
                            self.gpu().backend
                        ),
                        help: "use `weighted` or `depth_peeling`, which need none".into(),
                    });
                }
                let (w, h) = (scene.output.width as u64, scene.output.height as u64);
                let bytes = 32 * capacity as u64 * w * h;
                let limit = self.gpu().limits.max_storage_buffer_binding_size;
                if bytes > limit {
                    return Err(RenderError::Limit(glaze_runtime::Limit {
                        what: format!(
                            "{capacity} fragments of 32 bytes for each of {w}x{h} pixels"
                        ),
                        needed: bytes,
                        name: "max_storage_buffer_binding_size",
                        limit,
                    }));
                }
            }
            Method::Weighted { format, .. } => {
                let ok = self.gpu().adapter_format_renderable(format);
                if !ok {
                    return Err(RenderError::Unsupported {
                        loc,
                        message: format!(
                            "{} ({}) cannot render to {format:?}, the accumulation format asked for",
                            self.gpu().adapter.name,
                            self.gpu().backend
                        ),
                        help: "use `format = \"rgba16float\"`".into(),
                    });
                }
            }
            _ => {}
        }
        Ok(())
    }
}

/// Loop iterations one invocation of a variant runs over a frame's lights:
/// per light sum, each configuration's loop (a dynamic loop handles
/// `DYNAMIC_UNROLL` lights per iteration), the sample loops of sampled
/// evaluations and closed forms' own loops, and the shadow lookups' loops
/// (at their widest kernel).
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
                per_sum += n * e.loop_iterations() as u64;
            }
            if config.shadow.is_some() {
                // PCSS: a blocker search and a box, each (2k + 1)².
                let side = 2 * glaze_scene::MAX_SHADOW_KERNEL as u64 + 1;
                per_sum += n * 2 * side * side;
            }
        }
    }
    per_sum * v.light_sums as u64
}
