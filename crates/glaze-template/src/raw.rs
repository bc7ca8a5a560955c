//! The schema of library.toml as serde reads it (with spans), before any
//! check.

use std::collections::BTreeMap;

use glaze_diag::{FileId, Loc};
use serde::Deserialize;
use toml::Spanned;

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct ManifestToml {
    #[serde(default)]
    pub(crate) interfaces: Vec<Spanned<String>>,
    #[serde(default)]
    pub(crate) light: Vec<LightToml>,
    #[serde(default)]
    pub(crate) falloffs: BTreeMap<Spanned<String>, Spanned<String>>,
    /// `name = "function"` or `name = { function = "...", target = "srgb" }`.
    #[serde(default)]
    pub(crate) encodings: BTreeMap<Spanned<String>, Spanned<toml::Value>>,
    /// `name = "nearest" | "box" | "pcss"`.
    #[serde(default)]
    pub(crate) shadows: BTreeMap<Spanned<String>, Spanned<String>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct LightToml {
    pub(crate) name: Spanned<String>,
    #[serde(rename = "struct")]
    pub(crate) struct_name: Spanned<String>,
    pub(crate) direction: Spanned<String>,
    pub(crate) distance: Option<Spanned<String>>,
    #[serde(default)]
    pub(crate) falloffs: Vec<Spanned<String>>,
    #[serde(default)]
    pub(crate) option: Vec<OptionToml>,
    pub(crate) scale: Option<Spanned<String>>,
    #[serde(default)]
    pub(crate) evaluation: Vec<EvaluationToml>,
    pub(crate) shadow: Option<ShadowToml>,
}

/// `{ projection = "orthographic", axis = FIELD }`,
/// `{ projection = "perspective", origin = FIELD, axis = FIELD | axis_cross
/// = [FIELD, FIELD], cone = FIELD (optional) }` or `{ projection = "cube",
/// origin = FIELD }`.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct ShadowToml {
    pub(crate) projection: Spanned<String>,
    pub(crate) axis: Option<Spanned<String>>,
    pub(crate) axis_cross: Option<Vec<Spanned<String>>>,
    pub(crate) origin: Option<Spanned<String>>,
    pub(crate) cone: Option<Spanned<String>>,
}

/// Either `samples` + `sample` (+ `weight`) or `vector`.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct EvaluationToml {
    pub(crate) name: Spanned<String>,
    pub(crate) samples: Option<Spanned<u32>>,
    pub(crate) sample: Option<Spanned<String>>,
    pub(crate) weight: Option<Spanned<String>>,
    pub(crate) vector: Option<Spanned<String>>,
    /// A closed form's loop iterations per light.
    pub(crate) loops: Option<Spanned<u32>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct OptionToml {
    pub(crate) name: Spanned<String>,
    pub(crate) default: Spanned<String>,
    pub(crate) values: BTreeMap<Spanned<String>, Spanned<String>>,
}

pub(crate) fn sloc(file: FileId, s: &Spanned<String>) -> Loc {
    Loc::new(file, s.span())
}

pub(crate) fn sloc_u32(file: FileId, s: &Spanned<u32>) -> Loc {
    Loc::new(file, s.span())
}
