//! The material file exactly as TOML gives it, with spans. Checked and
//! merged along `extends` by `resolve`.

use std::collections::BTreeMap;

use serde::Deserialize;
use toml::{Spanned, Value};

pub(crate) type Key = Spanned<String>;

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawMaterial {
    pub description: Option<Spanned<String>>,
    #[serde(rename = "abstract")]
    pub is_abstract: Option<Spanned<bool>>,
    pub extends: Option<Spanned<String>>,
    #[serde(default)]
    pub wgsl: Vec<Spanned<String>>,
    pub output: Option<Spanned<String>>,
    /// The f32 node or parameter that is the material's alpha.
    pub alpha: Option<Spanned<String>>,
    /// The most variants this material may span (its budget).
    pub max_variants: Option<Spanned<i64>>,
    /// `false`: `glaze build` makes no ubershader of this material.
    pub ubershader: Option<Spanned<bool>>,
    #[serde(default)]
    pub params: BTreeMap<Key, Spanned<RawParam>>,
    #[serde(default)]
    pub features: BTreeMap<Key, Spanned<RawFeature>>,
    #[serde(default)]
    pub pin: BTreeMap<Key, Spanned<Value>>,
    #[serde(default)]
    pub slots: BTreeMap<Key, Spanned<String>>,
    #[serde(default)]
    pub nodes: BTreeMap<Key, Spanned<RawNode>>,
    pub lights: Option<Spanned<RawLights>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawParam {
    #[serde(rename = "type")]
    pub ty: Option<Spanned<String>>,
    pub default: Option<Spanned<Value>>,
    pub min: Option<Spanned<f64>>,
    pub max: Option<Spanned<f64>>,
    pub doc: Option<String>,
    // `texture2d` only.
    pub color_space: Option<Spanned<String>>,
    pub filter: Option<Spanned<String>>,
    pub anisotropy: Option<Spanned<i64>>,
    pub address: Option<Spanned<String>>,
    /// A boolean feature a scene turns on by setting this texture.
    pub feature: Option<Spanned<String>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawFeature {
    pub values: Option<Spanned<Vec<Spanned<String>>>>,
    pub default: Option<Spanned<Value>>,
    pub doc: Option<String>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawNode {
    #[serde(rename = "fn")]
    pub func: Option<Spanned<String>>,
    pub interface: Option<Spanned<String>>,
    pub sum_lights: Option<Spanned<String>>,
    #[serde(rename = "in", default)]
    pub inputs: BTreeMap<Key, Spanned<Value>>,
    pub when: Option<Spanned<String>>,
    #[serde(rename = "else")]
    pub otherwise: Option<Spanned<Value>>,
    pub doc: Option<String>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawLights {
    pub kinds: Option<Vec<Spanned<String>>>,
    pub min: Option<Spanned<u32>>,
    pub max: Option<Spanned<u32>>,
    pub specialize_up_to: Option<Spanned<i64>>,
}
