//! The textures of a scene's objects on the device: each image read and
//! uploaded once per renderer (by file and colour space, with mips where
//! any sampler of it reads them), a sampler per setting, and per object
//! what its variant binds at group 1.

use std::collections::{BTreeMap, HashMap};
use std::sync::{Arc, Mutex};

use glaze_compile::textures::TextureId;
use glaze_material::Sampling;
use glaze_runtime::{GpuTexture, GpuVariant, create_sampler, upload_texture};
use glaze_scene::Scene;
use glaze_texture::Texels;

use crate::RenderError;

/// One texture an object's variant binds.
#[derive(Clone)]
pub(crate) struct Bound {
    pub texture_binding: u32,
    pub sampler_binding: u32,
    pub texture: Arc<GpuTexture>,
    pub sampler: wgpu::Sampler,
    /// What it is: objects bound alike share a material group.
    pub id: (TextureId, Sampling),
}

/// An upload and the texels it was made from.
type Uploaded = (Arc<Texels>, Arc<GpuTexture>);

#[derive(Default)]
pub(crate) struct Textures {
    /// By image and whether it holds its mip chain, with the texels it was
    /// made from: a scene loaded again (its file read again) uploads anew.
    uploaded: Mutex<BTreeMap<(TextureId, bool), Uploaded>>,
    samplers: Mutex<HashMap<Sampling, wgpu::Sampler>>,
}

impl Textures {
    /// Per object, the textures its variant reads; files are read and
    /// uploaded on first use only.
    pub fn bind(
        &self,
        gpu: &glaze_runtime::Gpu,
        sources: &glaze_diag::Sources,
        scene: &Scene,
        variants: &[&GpuVariant],
    ) -> Result<Vec<Vec<Bound>>, RenderError> {
        // What each object reads, and whether any reader of an image
        // samples its mips.
        let mut wanted: BTreeMap<TextureId, bool> = BTreeMap::new();
        let mut reads = Vec::with_capacity(scene.objects.len());
        for (o, v) in scene.objects.iter().zip(variants) {
            let mut of = Vec::new();
            for b in &v.textures {
                let Some(t) = o.textures.get(&b.name) else {
                    continue;
                };
                let id = TextureId::of(sources, t);
                *wanted.entry(id.clone()).or_default() |= t.sampling.filter.uses_mips();
                of.push((b.clone(), id, t.clone()));
            }
            reads.push(of);
        }
        let mut uploaded = self.uploaded.lock().unwrap_or_else(|e| e.into_inner());
        for (_, id, t) in reads.iter().flatten() {
            let mips = wanted[id];
            if let (Some((had, _)), Some(now)) = (uploaded.get(&(id.clone(), mips)), &t.texels)
                && Arc::ptr_eq(had, now)
            {
                continue;
            }
            let label = match id {
                TextureId::File(p, _) => p.display().to_string(),
                TextureId::Embedded(p, i, _) => format!("{} image {i}", p.display()),
                TextureId::Constant(c, _) => format!("constant {c:?}"),
            };
            let Some(texels) = &t.texels else {
                return Err(RenderError::Texture(vec![
                    glaze_diag::Diagnostic::error()
                        .with_message(format!(
                            "the texture `{label}` was never read: scenes with image files are loaded by glaze_compile::load_scene"
                        ))
                        .with_labels(vec![t.loc.primary("named here")]),
                ]));
            };
            let gpu_texture = upload_texture(gpu, texels, id.color_space(), mips, &label)?;
            uploaded.insert((id.clone(), mips), (texels.clone(), Arc::new(gpu_texture)));
        }
        let mut samplers = self.samplers.lock().unwrap_or_else(|e| e.into_inner());
        Ok(reads
            .into_iter()
            .map(|of| {
                of.into_iter()
                    .map(|(b, id, t)| Bound {
                        texture_binding: b.texture,
                        sampler_binding: b.sampler,
                        texture: uploaded[&(id.clone(), wanted[&id])].1.clone(),
                        sampler: samplers
                            .entry(t.sampling)
                            .or_insert_with(|| create_sampler(gpu, t.sampling))
                            .clone(),
                        id: (id, t.sampling),
                    })
                    .collect()
            })
            .collect())
    }

    /// Images on the device and their bytes.
    pub fn memory(&self) -> (usize, u64) {
        let u = self.uploaded.lock().unwrap_or_else(|e| e.into_inner());
        (u.len(), u.values().map(|(_, t)| t.bytes).sum())
    }
}
