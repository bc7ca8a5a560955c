//! A material after `extends` is resolved: what glaze-graph builds from.
//! Every name keeps the location where the user wrote it.

use std::collections::BTreeMap;

use glaze_diag::{FileId, Loc};

/// A name and where it was written.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Named {
    pub name: String,
    pub loc: Loc,
}

/// The value types a parameter can have.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum ParamType {
    F32,
    Vec2,
    Vec3,
    Vec4,
}

impl ParamType {
    pub const NAMES: [&'static str; 4] = ["f32", "vec2", "vec3", "vec4"];

    pub fn parse(s: &str) -> Option<Self> {
        Some(match s {
            "f32" => Self::F32,
            "vec2" => Self::Vec2,
            "vec3" => Self::Vec3,
            "vec4" => Self::Vec4,
            _ => return None,
        })
    }

    pub fn components(self) -> usize {
        match self {
            Self::F32 => 1,
            Self::Vec2 => 2,
            Self::Vec3 => 3,
            Self::Vec4 => 4,
        }
    }

    pub fn wgsl(self) -> &'static str {
        match self {
            Self::F32 => "f32",
            Self::Vec2 => "vec2<f32>",
            Self::Vec3 => "vec3<f32>",
            Self::Vec4 => "vec4<f32>",
        }
    }
}

/// A typed, range-checked material parameter.
#[derive(Clone, Debug)]
pub struct Param {
    pub name: String,
    pub ty: ParamType,
    /// One value per component; finite and within `min..=max`.
    pub default: Vec<f64>,
    pub min: Option<f64>,
    pub max: Option<f64>,
    pub doc: String,
    pub loc: Loc,
}

/// A feature axis: a boolean (values `false`, `true`) or an enum.
#[derive(Clone, Debug)]
pub struct Feature {
    pub name: String,
    pub values: Vec<String>,
    pub is_bool: bool,
    /// Index into `values`.
    pub default: usize,
    pub doc: String,
    pub loc: Loc,
}

/// A feature condition: `rim`, `!rim`, `mode = a|b`, `mode != a`.
#[derive(Clone, Debug)]
pub struct Condition {
    pub axis: String,
    /// Indices of the axis values under which the condition holds.
    pub holds_for: Vec<usize>,
    pub text: String,
    pub loc: Loc,
}

impl Condition {
    pub fn holds(&self, value: usize) -> bool {
        self.holds_for.contains(&value)
    }
}

/// Where a port's value comes from.
#[derive(Clone, Debug, PartialEq)]
pub enum Source {
    /// A builtin, a parameter or a node: one namespace, bare names.
    Name(String),
    /// A number or an array of numbers, typed by the port it feeds.
    Literal(Vec<f64>),
}

#[derive(Clone, Debug)]
pub struct Input {
    pub source: Source,
    pub loc: Loc,
}

#[derive(Clone, Debug)]
pub enum NodeOp {
    /// Calls a template function.
    Call { func: Named },
    /// An interface slot: calls the slot's implementation, or the
    /// interface's default body when the material fills none.
    Interface {
        interface: Named,
        implementation: Option<Named>,
    },
    /// The sum over every light of the variant of the per-light node `term`.
    SumLights { term: Named },
}

#[derive(Clone, Debug)]
pub struct Node {
    pub name: String,
    pub loc: Loc,
    pub op: NodeOp,
    /// Explicit wiring; unlisted ports bind by name.
    pub inputs: BTreeMap<String, Input>,
    /// Present only under this condition.
    pub when: Option<Condition>,
    /// What replaces the node when `when` does not hold; zero if absent.
    pub otherwise: Option<Input>,
    pub doc: String,
}

/// Which light kinds a material accepts and how many lights in total.
#[derive(Clone, Debug)]
pub struct Lights {
    /// Light kinds by template name; `None` means every kind.
    pub kinds: Option<Vec<Named>>,
    pub min: u32,
    pub max: Option<u32>,
    /// `specialize_up_to`: up to this many lights of a kind, variants are
    /// compiled with the count as a constant; above it, the dynamic
    /// variant. `None`: the build's default.
    pub specialize_up_to: Option<(u32, Loc)>,
    pub loc: Option<Loc>,
}

/// A WGSL file a material brings with it, relative to the material's file.
#[derive(Clone, Debug)]
pub struct WgslRef {
    pub path: String,
    /// The material file that names it (paths are relative to it).
    pub from: FileId,
    pub loc: Loc,
}

/// A material with its `extends` chain folded in.
#[derive(Clone, Debug)]
pub struct Material {
    pub name: String,
    pub file: FileId,
    /// Where its own file declares it: its `description`, else its
    /// `extends`, else its `output` (what a message about the material as
    /// a whole points at, never a comment at the file's top).
    pub loc: Loc,
    pub description: String,
    pub is_abstract: bool,
    /// This material first, then what it extends, transitively.
    pub chain: Vec<String>,
    pub wgsl: Vec<WgslRef>,
    pub output: Named,
    /// The f32 node or parameter that is the material's coverage (alpha),
    /// next to `output`; `None`: opaque.
    pub alpha: Option<Named>,
    /// `max_variants`: the most variants this material may span (its own
    /// budget, inherited along `extends`); `None`: the project's.
    pub max_variants: Option<(u64, Loc)>,
    /// Whether `glaze build` makes its ubershaders (`ubershader = false`
    /// opts out; inherited through `extends`).
    pub ubershader: bool,
    pub params: BTreeMap<String, Param>,
    /// `texture2d` parameters: bound as a texture and a sampler, never in
    /// `MaterialParams`. One namespace with `params`.
    pub textures: BTreeMap<String, crate::TextureParam>,
    /// Sorted by name: a feature's index is its digit in a variant key.
    pub features: Vec<Feature>,
    /// Axes fixed to one value (index into the axis's values).
    pub pins: BTreeMap<String, (usize, Loc)>,
    pub nodes: BTreeMap<String, Node>,
    pub lights: Lights,
    /// Each feature axis's size, checked to give every combination its own
    /// number in a variant key.
    pub radices: glaze_key::FeatureRadices,
}

impl Material {
    pub fn feature(&self, name: &str) -> Option<(usize, &Feature)> {
        self.features
            .iter()
            .enumerate()
            .find(|(_, f)| f.name == name)
    }

    /// The feature values (one index per axis) as a variant key's number.
    pub fn pack_features(&self, values: &[usize]) -> u64 {
        self.radices.pack(values)
    }

    /// The values each axis can take in this material's variants: one for
    /// pinned axes, all of them otherwise.
    pub fn axis_values(&self, axis: usize) -> Vec<usize> {
        let f = &self.features[axis];
        match self.pins.get(&f.name) {
            Some((v, _)) => vec![*v],
            None => (0..f.values.len()).collect(),
        }
    }

    /// Every combination of feature values its variants take (one index
    /// per axis), the first axis slowest: the product of `axis_values`.
    pub fn combinations(&self) -> Vec<Vec<usize>> {
        let mut out = vec![Vec::new()];
        for i in 0..self.features.len() {
            out = out
                .into_iter()
                .flat_map(|c| {
                    self.axis_values(i).into_iter().map(move |v| {
                        let mut c = c.clone();
                        c.push(v);
                        c
                    })
                })
                .collect();
        }
        out
    }
}
