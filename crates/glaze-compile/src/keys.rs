//! Variant keys from a scene's point of view: a material, its feature
//! values and the lights of a frame, under the specialisation policy.
//! What a runtime computes per object, so it allocates nothing.

use glaze_key::{FeatureRadices, LightKey, VariantKey};
use glaze_material::Material;
use glaze_template::Library;

use crate::project::Project;
use crate::space::{LightsError, Specialization, specialize};

/// What a key needs to know of one concrete material.
#[derive(Clone, Debug)]
struct MaterialKeys {
    name: String,
    /// No light sum: light counts do not change its code.
    uses_lights: bool,
    /// Light kinds it takes (library indices, sorted).
    kinds: Vec<usize>,
    threshold: u32,
    min: u32,
    max: Option<u32>,
    radices: FeatureRadices,
    /// Per axis, whether its ubershaders read it at run time.
    dynamic: Vec<bool>,
}

/// The keys of a project's variants.
#[derive(Clone, Debug)]
pub struct KeySpace {
    materials: Vec<MaterialKeys>,
    policy: Specialization,
}

/// Why a material cannot take a frame's lights.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum KeyLightsError {
    #[error("material `{material}`: {error}")]
    Lights {
        material: String,
        error: LightsError,
    },
    #[error("material `{material}` takes {range} in total, and there are {total}")]
    Total {
        material: String,
        range: String,
        total: u64,
    },
    #[error("no concrete material has index {0}")]
    UnknownMaterial(u32),
}

impl KeySpace {
    /// Every concrete material of a loaded project (whose graphs are
    /// known to build).
    pub fn new(project: &Project, policy: Specialization) -> Self {
        let materials = project
            .materials
            .concrete()
            .map(|m| {
                let (uses_lights, kinds, dynamic) = match project.graph(m) {
                    Ok(g) => (g.uses_lights(), g.light_kinds.clone(), g.dynamic_axes()),
                    Err(_) => (false, Vec::new(), vec![false; m.features.len()]),
                };
                Self::material_keys(m, uses_lights, kinds, dynamic, policy)
            })
            .collect();
        Self { materials, policy }
    }

    fn material_keys(
        m: &Material,
        uses_lights: bool,
        kinds: Vec<usize>,
        dynamic: Vec<bool>,
        policy: Specialization,
    ) -> MaterialKeys {
        MaterialKeys {
            name: m.name.clone(),
            uses_lights,
            kinds,
            threshold: policy.threshold(m),
            min: m.lights.min,
            max: m.lights.max,
            radices: m.radices.clone(),
            dynamic,
        }
    }

    pub fn policy(&self) -> Specialization {
        self.policy
    }

    /// A concrete material's index (its key's `material`).
    pub fn index(&self, name: &str) -> Option<u32> {
        // Concrete materials are sorted by name.
        self.materials
            .binary_search_by(|m| m.name.as_str().cmp(name))
            .ok()
            .map(|i| i as u32)
    }

    pub fn name(&self, index: u32) -> Option<&str> {
        self.materials.get(index as usize).map(|m| m.name.as_str())
    }

    /// The threshold a material's variants are specialised to.
    pub fn threshold(&self, index: u32) -> Option<u32> {
        self.materials.get(index as usize).map(|m| m.threshold)
    }

    /// The lights part of a material's key for a frame's `(slot, count)`
    /// pairs (once per material and frame).
    pub fn lights(
        &self,
        library: &Library,
        material: u32,
        counts: &[(usize, u32)],
    ) -> Result<LightKey, KeyLightsError> {
        let m = self
            .materials
            .get(material as usize)
            .ok_or(KeyLightsError::UnknownMaterial(material))?;
        if !m.uses_lights {
            return Ok(LightKey::NONE);
        }
        let total: u64 = counts.iter().map(|(_, c)| *c as u64).sum();
        if total < m.min as u64 || m.max.is_some_and(|x| total > x as u64) {
            let lights = |n: u32| if n == 1 { "light" } else { "lights" };
            let range = match m.max {
                Some(x) if x == m.min => format!("exactly {x} {}", lights(x)),
                Some(x) => format!("{}..={x} lights", m.min),
                None => format!("at least {} {}", m.min, lights(m.min)),
            };
            return Err(KeyLightsError::Total {
                material: m.name.clone(),
                range,
                total,
            });
        }
        specialize(library, &m.kinds, m.threshold, counts).map_err(|error| KeyLightsError::Lights {
            material: m.name.clone(),
            error,
        })
    }

    /// The ubershader family serving a material's feature values: the
    /// key of its ubershaders with no lights (each has the configurations
    /// a build gave it, all dynamic). For a material without dynamic axes
    /// the family is its dynamic-lights variants': an ordinary key.
    #[inline]
    pub fn ubershader_family(&self, material: u32, features: &[usize]) -> Option<VariantKey> {
        let m = self.materials.get(material as usize)?;
        let packed = m.radices.pack_static(features, &m.dynamic);
        let key = VariantKey::new(material, packed, LightKey::NONE);
        Some(if m.dynamic.contains(&true) {
            key.with_any_features()
        } else {
            key
        })
    }

    /// Per axis of a material, whether its ubershaders read it at run time.
    pub fn dynamic_axes(&self, material: u32) -> &[bool] {
        self.materials
            .get(material as usize)
            .map_or(&[], |m| m.dynamic.as_slice())
    }

    /// The key of a material's variant: feature value indices (one per
    /// axis, as the scene resolved them) and the lights part. No
    /// allocation: this is the per-object path.
    /// A value of [`glaze_key::ANY_VALUE`] (an axis read at run time)
    /// makes it an ubershader's key.
    #[inline]
    pub fn key(&self, material: u32, features: &[usize], lights: LightKey) -> VariantKey {
        let packed = self
            .materials
            .get(material as usize)
            .map_or(0, |m| m.radices.pack(features));
        let key = VariantKey::new(material, packed, lights);
        if features.contains(&glaze_key::ANY_VALUE) {
            key.with_any_features()
        } else {
            key
        }
    }
}
