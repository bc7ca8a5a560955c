//! Texture parameters in a variant: each bound at group 1 as a texture and
//! its sampler, at bindings fixed per material (the texture's place among
//! the material's textures, in name order), so every variant of a
//! material binds a texture at the same place and a variant that reads
//! fewer declares fewer.

use std::collections::BTreeSet;

use glaze_template::names::{SAMPLER_PREFIX, TEXTURE_PREFIX};

use crate::model::{Arg, MaterialGraph};

/// The first texture's binding in group 1 (0 is `MaterialParams`, 1
/// `Hoisted`); its sampler is the next.
pub const TEXTURE_BINDING_BASE: u32 = 2;

/// The most textures a material may declare: WebGPU's default limit of
/// sampled textures (and of samplers) per shader stage.
pub const MAX_TEXTURES: usize = 16;

/// Where one texture parameter of a variant is bound (group 1).
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
pub struct TextureBinding {
    /// The parameter's name.
    pub name: String,
    pub texture: u32,
    pub sampler: u32,
}

impl TextureBinding {
    /// The binding of the `index`th texture of a material (name order).
    pub fn at(name: &str, index: usize) -> Self {
        let texture = TEXTURE_BINDING_BASE + 2 * index as u32;
        Self {
            name: name.to_string(),
            texture,
            sampler: texture + 1,
        }
    }

    pub(super) fn declaration(&self) -> String {
        format!(
            "@group(1) @binding({}) var {TEXTURE_PREFIX}{}: texture_2d<f32>;\n@group(1) @binding({}) var {SAMPLER_PREFIX}{}: sampler;\n",
            self.texture, self.name, self.sampler, self.name
        )
    }
}

impl MaterialGraph<'_> {
    /// The bindings of the textures that `nodes` read, in binding order.
    pub(crate) fn textures_of(&self, nodes: &[&String], features: &[usize]) -> Vec<TextureBinding> {
        let mut read = BTreeSet::new();
        for n in nodes {
            for (_, a) in &self.nodes[*n].args {
                if let Arg::Texture(t) | Arg::Sampler(t) = self.effective(a, features) {
                    read.insert(t);
                }
            }
        }
        self.material
            .textures
            .keys()
            .enumerate()
            .filter(|(_, t)| read.contains(*t))
            .map(|(i, t)| TextureBinding::at(t, i))
            .collect()
    }
}
