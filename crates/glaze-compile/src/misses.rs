//! The miss log: the variants a run needed and did not find, as a runtime
//! writes them (`glaze render --miss-log`), and each decoded back into
//! the spec of the variant it names (`glaze build --variants FILE`),
//! checked against the project: anything it names that the project does
//! not have is an error naming the record and the field.

use std::collections::BTreeMap;

use glaze_key::{Count, LightKey, VariantKey};
use serde::{Deserialize, Serialize};

use crate::project::Project;
use crate::space::VariantSpec;

/// A variant a run needed and did not find: enough to build it offline.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct MissRecord {
    pub material: String,
    /// `linear`, or `encoded:<encoding>`.
    #[serde(default = "linear", skip_serializing_if = "is_linear")]
    pub workflow: String,
    /// What the fragment writes (`opaque`, `premultiplied`, ...).
    #[serde(default = "opaque", skip_serializing_if = "is_opaque")]
    pub output: String,
    /// Axis → value, as in the manifest.
    pub features: BTreeMap<String, serde_json::Value>,
    /// Light configuration label (`point`, `point:windowed`) → count, or
    /// `"dynamic"` where the variant reads its counts at run time.
    pub lights: BTreeMap<String, Count>,
}

fn opaque() -> String {
    "opaque".into()
}

fn is_opaque(s: &String) -> bool {
    s == "opaque"
}

fn linear() -> String {
    "linear".into()
}

fn is_linear(w: &String) -> bool {
    w == "linear"
}

/// The miss log `glaze build --variants FILE` reads back.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct MissLog {
    pub variants: Vec<MissRecord>,
}

impl MissLog {
    pub fn to_json(&self) -> String {
        let mut s = serde_json::to_string_pretty(self).expect("miss log serialises");
        s.push('\n');
        s
    }

    pub fn from_json(text: &str) -> Result<Self, serde_json::Error> {
        serde_json::from_str(text)
    }
}

/// A miss record that does not name a variant of this project.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum MissError {
    #[error(
        "names material `{material}`, which is not a concrete material of this project; {help}"
    )]
    Material { material: String, help: String },
    #[error("gives material `{material}` a feature `{feature}` it does not have")]
    Feature { material: String, feature: String },
    #[error(
        "gives feature `{feature}` of material `{material}` the value {value}, which it does not take ({values})"
    )]
    Value {
        material: String,
        feature: String,
        value: String,
        values: String,
    },
    #[error("names light configuration `{label}`, which library.toml does not declare; {help}")]
    Light { label: String, help: String },
    #[error("names workflow {0}")]
    Workflow(String),
    #[error("names fragment output `{output}`; expected one of {expected}")]
    Output { output: String, expected: String },
    #[error("{0}")]
    Key(#[from] glaze_key::KeyError),
}

impl MissRecord {
    /// The variant this record names in `project`: exact counts or
    /// dynamic as the run that recorded it used them.
    pub fn spec(&self, project: &Project) -> Result<VariantSpec, MissError> {
        let materials = &project.materials;
        let (index, m) = materials
            .concrete()
            .enumerate()
            .find(|(_, m)| m.name == self.material)
            .ok_or_else(|| MissError::Material {
                material: self.material.clone(),
                help: glaze_diag::suggestion(
                    &self.material,
                    materials.concrete().map(|m| m.name.as_str()),
                ),
            })?;
        if let Some(k) = self.features.keys().find(|k| m.feature(k).is_none()) {
            return Err(MissError::Feature {
                material: m.name.clone(),
                feature: k.clone(),
            });
        }
        let mut features = Vec::with_capacity(m.features.len());
        for f in &m.features {
            let value = match self.features.get(&f.name) {
                None => Some(f.default),
                Some(serde_json::Value::Bool(b)) if f.is_bool => Some(*b as usize),
                // An ubershader's axis read at run time (checked to be a
                // dynamic one when it is compiled).
                Some(serde_json::Value::String(s)) if s == crate::space::ANY => {
                    Some(glaze_key::ANY_VALUE)
                }
                Some(serde_json::Value::String(s)) => f.values.iter().position(|x| x == s),
                Some(_) => None,
            };
            let Some(value) = value else {
                return Err(MissError::Value {
                    material: m.name.clone(),
                    feature: f.name.clone(),
                    value: self.features[&f.name].to_string(),
                    values: f.values.join(", "),
                });
            };
            features.push(value);
        }
        let lib = &project.library;
        let mut lights: Vec<(usize, Count)> = Vec::with_capacity(self.lights.len());
        for (label, count) in &self.lights {
            let Some((slot, _)) = lib.config(label) else {
                return Err(MissError::Light {
                    label: label.clone(),
                    help: glaze_diag::suggestion(
                        label,
                        lib.configs.iter().map(|c| c.label.as_str()),
                    ),
                });
            };
            lights.push((slot, *count));
        }
        let workflow = lib
            .parse_workflow(&self.workflow)
            .map_err(MissError::Workflow)?;
        let output =
            glaze_graph::FragmentOutput::parse(&self.output).ok_or_else(|| MissError::Output {
                output: self.output.clone(),
                expected: glaze_graph::FragmentOutput::ALL
                    .iter()
                    .map(|f| f.name())
                    .collect::<Vec<_>>()
                    .join(", "),
            })?;
        let key = VariantKey::new(
            VariantKey::material_index(index)?,
            m.pack_features(&features),
            LightKey::new(lights)?,
        )
        .with_workflow(workflow);
        let key = if features.contains(&glaze_key::ANY_VALUE) {
            key.with_any_features()
        } else {
            key
        };
        Ok(VariantSpec::new(key, features, output))
    }
}
