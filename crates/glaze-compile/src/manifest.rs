//! The manifest's schema: what `glaze build` writes beside the shaders
//! and what a runtime, a merge or a prewarm reads back. Plain serde
//! records, no logic but naming a shader by its hash.

use std::collections::BTreeMap;

use glaze_key::Count;
use serde::{Deserialize, Serialize};
use serde_json::Value;

/// One of `count` parts of a build.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Shard {
    /// From 0.
    pub index: u32,
    pub count: u32,
}

impl Shard {
    /// `K/N` with 1 ≤ K ≤ N.
    pub fn parse(s: &str) -> Result<Self, String> {
        let (k, n) = s
            .split_once('/')
            .ok_or_else(|| format!("`{s}` is not K/N"))?;
        let (k, n): (u32, u32) = (
            k.trim()
                .parse()
                .map_err(|_| format!("`{k}` is not a whole number"))?,
            n.trim()
                .parse()
                .map_err(|_| format!("`{n}` is not a whole number"))?,
        );
        if n == 0 || k == 0 || k > n {
            return Err(format!("shard {k}/{n}: K must be 1 to N"));
        }
        Ok(Self {
            index: k - 1,
            count: n,
        })
    }

    /// The part of `0..len` this shard builds: contiguous, so that the
    /// parts in order are the whole list in order.
    pub fn range(self, len: usize) -> std::ops::Range<usize> {
        let at = |i: u32| (len as u128 * i as u128 / self.count as u128) as usize;
        at(self.index)..at(self.index + 1)
    }
}

/// One built variant, as the manifest lists it.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct VariantRecord {
    pub material: String,
    /// `linear`, or `encoded:<encoding>` (the encoded workflow).
    #[serde(default = "linear")]
    pub workflow: String,
    /// What the fragment stage writes: `opaque`, `premultiplied`, ... (a
    /// `glaze_graph::FragmentOutput` name).
    #[serde(default = "opaque")]
    pub output: String,
    pub key: KeyRecord,
    /// Axis name → value (`true`/`false` for booleans, else the value name).
    pub features: BTreeMap<String, Value>,
    /// Light kind → count (`"dynamic"` where counts are read at run
    /// time), every kind of the library listed.
    pub lights: BTreeMap<String, Count>,
    /// Light configuration (label) → count, for configurations in use:
    /// which falloff and options the lights of each kind have.
    pub light_configs: BTreeMap<String, Count>,
    /// How each light kind with lights is bound (group 0).
    pub light_bindings: Vec<LightBindingRecord>,
    /// How many light sums loop over the lights.
    pub light_sums: u32,
    /// It binds the shadow data and map (group 0, bindings 30 and 31).
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub shadows: bool,
    /// Texture parameters bound at group 1 (none: the field is absent).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub textures: Vec<TextureBindingRecord>,
    /// Mesh attributes read from vertex buffer slot 2 (`uv` at location
    /// 10, `tangent` at 11; 24 bytes a vertex), absent when none.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub attributes: Vec<String>,
    /// An ubershader's own `MaterialParams` size: its material's
    /// parameters (at the offsets the material lists) and then, at
    /// `features_offset`, `glaze_features` — one `u32` value index per
    /// feature axis, four to a `vec4<u32>`. Absent for every other variant.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub params_size: Option<u32>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub features_offset: Option<u32>,
    /// xxh3-128 of the WGSL, 32 hex digits.
    pub hash: String,
    /// Path of the WGSL file, relative to the output directory.
    pub wgsl: String,
    pub entry_points: EntryPoints,
    /// Material nodes in the variant, in evaluation order.
    pub nodes: Vec<String>,
    /// The nodes evaluated once per light.
    pub per_light: Vec<String>,
    /// Each node's frequency of evaluation (`constant`, `material`,
    /// `frame`, `object`, `vertex`, `pixel`).
    pub rates: BTreeMap<String, String>,
    /// Template declarations the variant includes.
    pub templates: Vec<String>,
    /// The material-rate nodes evaluated once per parameter change by a
    /// compute shader, when there are any.
    pub hoist: Option<HoistRecord>,
    /// The variant in other languages (`--target`): per target, its files.
    #[serde(default, skip_serializing_if = "BTreeMap::is_empty")]
    pub targets: BTreeMap<String, Vec<String>>,
}

/// A variant's hoist compute shader: it reads `MaterialParams` (group 0,
/// binding 0) and writes the struct `Hoisted` (binding 1, storage), which
/// the render variant reads as a uniform at group 1, binding 1.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct HoistRecord {
    /// Size in bytes of the struct `Hoisted`.
    pub size: u32,
    pub hash: String,
    pub wgsl: String,
    pub entry_point: String,
    /// Members of `Hoisted`, in order: the node values the render variant reads.
    pub members: Vec<String>,
    /// Every hoisted node (rate `material`).
    pub nodes: Vec<String>,
    pub templates: Vec<String>,
    /// The hoist shader in other languages (`--target`).
    #[serde(default, skip_serializing_if = "BTreeMap::is_empty")]
    pub targets: BTreeMap<String, Vec<String>>,
}

fn linear() -> String {
    "linear".into()
}

fn opaque() -> String {
    "opaque".into()
}

/// A variant key as the manifest spells it.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq, Eq)]
pub struct KeyRecord {
    pub material: u32,
    pub features: u64,
    #[serde(default)]
    pub workflow: u16,
    #[serde(default)]
    pub output: u16,
    pub lights: Vec<KeyLightRecord>,
}

#[derive(Clone, Debug, Serialize, Deserialize, PartialEq, Eq)]
pub struct KeyLightRecord {
    /// The configuration's label (`point`, `spot:windowed:frostbite`).
    pub config: String,
    pub slot: usize,
    pub count: Count,
}

/// How one light kind reaches a variant.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq, Eq)]
pub struct LightBindingRecord {
    pub kind: String,
    /// Group 0 binding.
    pub binding: u32,
    /// `true`: a read-only storage buffer, `counts: array<u32, N>` (one
    /// per entry of `configs`, at offset 0) and then the lights from
    /// `lights_offset`; `false`: a uniform `array<Light, len>`.
    pub dynamic: bool,
    /// Exact bindings: the array length.
    pub len: u32,
    /// Labels of the kind's configurations, in the order of the lights
    /// (and of `counts`).
    pub configs: Vec<String>,
    /// Byte offset of the first light in the buffer.
    pub lights_offset: u32,
}

#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct EntryPoints {
    pub vertex: String,
    pub fragment: String,
}

/// Where a variant binds one texture parameter (group 1).
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq, Eq)]
pub struct TextureBindingRecord {
    pub name: String,
    pub texture: u32,
    pub sampler: u32,
}

/// A material's `texture2d` parameter.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
pub struct TextureRecord {
    pub name: String,
    /// A constant linear RGBA, or `{ "file": PATH }` relative to the
    /// project's root.
    pub default: Value,
    pub color_space: String,
    pub filter: String,
    pub anisotropy: u8,
    pub address: String,
}

/// A material parameter's place in the `MaterialParams` uniform, read off
/// naga's layout of the generated struct.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct ParamRecord {
    pub name: String,
    #[serde(rename = "type")]
    pub ty: String,
    pub default: Vec<f64>,
    pub offset: u32,
    pub size: u32,
}

#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct FeatureRecord {
    pub name: String,
    pub values: Vec<String>,
    pub default: String,
    pub pinned: Option<String>,
}

#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct MaterialRecord {
    pub name: String,
    /// The `material` field of a variant key.
    pub index: u32,
    /// Light kinds with at most this many lights have exact variants;
    /// more use the dynamic ones.
    pub specialize_up_to: u32,
    pub description: String,
    pub features: Vec<FeatureRecord>,
    pub params: Vec<ParamRecord>,
    /// Size in bytes of the `MaterialParams` uniform (0: none).
    pub params_size: u32,
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub textures: Vec<TextureRecord>,
    pub variant_count: usize,
}

#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Manifest {
    pub generator: String,
    /// Light kinds in key order.
    pub light_kinds: Vec<String>,
    /// Light configuration labels in key-slot order: `key.lights[i]`
    /// counts lights of configuration `light_configs[i]`.
    pub light_configs: Vec<String>,
    /// The uniform layout of each light kind that some variant uses.
    pub light_layouts: Vec<LightLayout>,
    pub materials: Vec<MaterialRecord>,
    pub variants: Vec<VariantRecord>,
    /// Which part of a sharded build this is (absent in a whole build,
    /// and in the merge of all parts).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub shard: Option<Shard>,
    /// What the build a part belongs to was asked (a part only): `glaze
    /// merge` joins parts of one build, and names what differs.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub build: Option<BuildRecord>,
}

/// What one build was asked, field by field: the same in every part of
/// one sharded build, and different where two builds would write
/// different output.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct BuildRecord {
    /// xxh3-128 of every source the project loaded, in load order: its
    /// file name and its text (the directories they were read from, which
    /// differ between machines, are left out).
    pub sources: String,
    /// `--lights`, as configuration ranges (`point=0..4`).
    pub lights: String,
    /// `--material` (all concrete materials when absent).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub materials: Option<Vec<String>>,
    /// `false` for `--no-hoist`.
    pub hoist: bool,
    /// `--specialize-up-to` (each material's own when absent).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub specialize_up_to: Option<u32>,
    /// `--max-variants`.
    pub max_variants: u64,
    /// `--target`, besides WGSL.
    pub targets: Vec<String>,
    /// `false` for `--no-ubershader`.
    #[serde(default = "yes")]
    pub ubershader: bool,
}

fn yes() -> bool {
    true
}

fn hoisting(on: bool) -> String {
    if on { "on" } else { "off (--no-hoist)" }.into()
}

fn ubershaders(on: bool) -> String {
    if on {
        "built"
    } else {
        "not built (--no-ubershader)"
    }
    .into()
}

impl BuildRecord {
    /// The first field in which two records differ, with both values.
    pub fn difference(&self, other: &Self) -> Option<(&'static str, String, String)> {
        let fields: [(&'static str, String, String); 8] = [
            (
                "the hash of its sources",
                self.sources.clone(),
                other.sources.clone(),
            ),
            ("--lights", self.lights.clone(), other.lights.clone()),
            (
                "--material",
                format!("{:?}", self.materials),
                format!("{:?}", other.materials),
            ),
            ("hoisting", hoisting(self.hoist), hoisting(other.hoist)),
            (
                "--specialize-up-to",
                format!("{:?}", self.specialize_up_to),
                format!("{:?}", other.specialize_up_to),
            ),
            (
                "--max-variants",
                self.max_variants.to_string(),
                other.max_variants.to_string(),
            ),
            ("--target", self.targets.join(","), other.targets.join(",")),
            (
                "ubershaders",
                ubershaders(self.ubershader),
                ubershaders(other.ubershader),
            ),
        ];
        fields.into_iter().find(|(_, a, b)| a != b)
    }
}

/// Where the fields of one light kind's struct lie in its array.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq, Eq, Hash)]
pub struct LightLayout {
    pub kind: String,
    #[serde(rename = "struct")]
    pub struct_name: String,
    /// Bytes between consecutive lights in the array.
    pub stride: u32,
    /// `(name, offset, f32 components)`.
    pub fields: Vec<(String, u32, u32)>,
}

/// A shader's name: the xxh3-128 hash of its text, 32 hex digits.
pub fn hash_wgsl(wgsl: &str) -> String {
    hex(xxhash_rust::xxh3::xxh3_128(wgsl.as_bytes()))
}

/// A shader's name from its xxh3-128 hash (`hash_wgsl`).
pub(crate) fn hex(id: u128) -> String {
    format!("{id:032x}")
}
