//! The template library: every template's declarations in one namespace, and
//! `library.toml`, which names the interfaces, light kinds and falloffs.

use std::collections::{BTreeMap, BTreeSet};

use glaze_diag::Loc;

use crate::{Item, ItemKind, Signature};

/// An interface: a named signature that implementations satisfy. Its
/// prototype is a template function of the same name, whose body is the
/// default implementation.
#[derive(Clone, Debug)]
pub struct Interface {
    pub name: String,
    pub loc: Loc,
}

/// The value a light field takes when a scene leaves it out, for the
/// fields every kind may have: `color` white, the falloffs' `r0` (the
/// distance at which `color` is given) 1, their `epsilon`, `r_min` and
/// `r_max` 0. A scene reads them so, and an engine's light blocks start
/// at them. Angles are given as `*_degrees` in a scene and stored as
/// cosines (`cos_umbra`, ...), which have no default.
pub const LIGHT_FIELD_DEFAULTS: &[(&str, &[f64])] = &[
    ("color", &[1.0, 1.0, 1.0]),
    ("r0", &[1.0]),
    ("epsilon", &[0.0]),
    ("r_min", &[0.0]),
    ("r_max", &[0.0]),
];

/// A kind of light source: a uniform struct and the functions that give
/// the direction towards it and, for local lights, the distance to it.
#[derive(Clone, Debug)]
pub struct LightKind {
    pub name: String,
    /// Struct of one light as stored in the uniform array; has `color`.
    pub struct_name: String,
    /// `fn(light: S, p: vec3<f32>) -> vec3<f32>`: unit vector towards the light.
    pub direction: String,
    /// `fn(light: S, p: vec3<f32>) -> f32`; lights without one have no falloff.
    pub distance: Option<String>,
    /// The falloffs (names in `[falloffs]`) a light of this kind can use;
    /// the first is the default. Empty without a distance.
    pub falloffs: Vec<String>,
    /// Further choices, each value a `fn(light: S, p) -> f32` factor.
    pub options: Vec<LightOption>,
    /// `fn(light: S, p: vec3<f32>) -> f32`: a factor of the representative
    /// evaluation only (a one-sided emitter's cos θ towards p); sampled
    /// evaluations weigh each sample instead, closed forms include it.
    pub scale: Option<String>,
    /// Alternatives to evaluating the light at its direction and distance
    /// functions (the representative point): sampled integrations and
    /// closed forms.
    pub evaluations: Vec<Evaluation>,
    /// How a light of this kind sees the scene for a shadow map; `None`:
    /// it casts no shadows (its configurations have no shadow axis).
    pub shadow: Option<Projection>,
    pub loc: Loc,
}

/// A shadow map's view of the scene, from a light's fields by name.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Projection {
    /// Parallel rays along the vec3 field `axis` (the way light travels),
    /// fitted to the scene's bounds.
    Orthographic { axis: String },
    /// From the vec3 field `origin` along `axis`, over the cone whose
    /// half-angle's cosine is the f32 field `cone` (none: the widest map,
    /// an emitter's front hemisphere as far as one view reaches).
    Perspective {
        origin: String,
        axis: Axis,
        cone: Option<String>,
    },
    /// From the vec3 field `origin` in every direction: six perspective
    /// maps, the faces of a cube (+x, −x, +y, −y, +z, −z), a shaded point
    /// reading the face its direction from the origin falls in.
    Cube { origin: String },
}

impl Projection {
    /// The maps (and `glaze_shadows` entries) one light of this
    /// projection has.
    pub fn maps(&self) -> u32 {
        match self {
            Self::Cube { .. } => 6,
            _ => 1,
        }
    }
}

/// A perspective shadow's axis: a vec3 field, or the cross product of two
/// (a rectangle's half_u × half_v, its front).
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Axis {
    Field(String),
    Cross(String, String),
}

/// What a shadow lookup reads of a light's map, per shaded point
/// (ordered as a variant declares their functions).
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub enum ShadowFilter {
    /// The one texel the point falls in: a hard edge.
    Nearest,
    /// The mean of the depth tests of (2k + 1)² texels around it
    /// (percentage-closer filtering), k the light's `shadow_kernel`.
    Box,
    /// Percentage-closer soft shadows (Fernando 2005): the mean depth of
    /// the blockers near the point, a penumbra from the light's size and
    /// the blocker and receiver depths, then the box over that penumbra.
    Pcss,
}

/// A shadow method of `library.toml`'s `[shadows]`: a name a scene's
/// light writes (`shadows = "pcf"`) and its filter.
#[derive(Clone, Debug)]
pub struct ShadowMethod {
    pub name: String,
    pub filter: ShadowFilter,
    pub loc: Loc,
}

/// An evaluation of a light other than its representative point.
#[derive(Clone, Debug)]
pub struct Evaluation {
    pub name: String,
    pub method: Method,
}

/// How an [`Evaluation`] computes a light's share.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Method {
    /// `samples` point lights, each with 1/samples of the colour times
    /// `weight(light, p, q)` (1 without one), at
    /// `fn sample(light: S, [p: vec3<f32>,] j: u32, count: u32) -> vec3<f32>`;
    /// each takes the configuration's falloff at its own distance.
    Sampled {
        samples: u32,
        sample: String,
        /// The sample function reads the shaded point (its second parameter).
        sample_reads_p: bool,
        weight: Option<String>,
    },
    /// A closed form: `fn vector(light: S, p: vec3<f32>) -> vec3<f32>`, the
    /// light's vector irradiance per unit colour, whose direction is `l`
    /// and whose length scales the colour. It integrates the
    /// inverse-square law itself, so its configuration has no falloff.
    /// `loops`: the loop iterations the function runs per light (library
    /// .toml's `loops`), which count against llvmpipe's loop limit.
    Vector { vector: String, loops: u32 },
}

impl Evaluation {
    /// Sample points per light (0 for a closed form).
    pub fn samples(&self) -> u32 {
        match &self.method {
            Method::Sampled { samples, .. } => *samples,
            Method::Vector { .. } => 0,
        }
    }

    /// Loop iterations per light beyond the light loop's own: the samples,
    /// or the closed form's declared `loops`.
    pub fn loop_iterations(&self) -> u32 {
        match &self.method {
            Method::Sampled { samples, .. } => *samples,
            Method::Vector { loops, .. } => *loops,
        }
    }
}

/// A choice a light of some kind makes (a spot light's angular falloff).
#[derive(Clone, Debug)]
pub struct LightOption {
    pub name: String,
    /// `(value, function)`; the first is the default.
    pub values: Vec<(String, String)>,
}

/// One light configuration: a kind with its falloff and option values.
/// Each has its own light count in a variant key (its `slot`).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct LightConfig {
    pub kind: usize,
    pub falloff: Option<String>,
    /// `(option, value)` in the kind's option order.
    pub options: Vec<(String, String)>,
    /// A sampled evaluation (`None`: the direction and distance functions).
    pub evaluation: Option<String>,
    /// A shadow method (`None`: no shadows).
    pub shadow: Option<String>,
    /// `point:inverse_square`, `spot:windowed:frostbite`, `directional`.
    pub id: String,
    /// The kind's name for its default configuration, else `id`: what
    /// messages, manifests and `--lights` use.
    pub label: String,
}

/// A distance falloff: `fn(r: f32, <light fields>...) -> f32`. Arguments
/// after `r` are read from the light struct's fields of the same name.
#[derive(Clone, Debug)]
pub struct Falloff {
    pub name: String,
    pub function: String,
    pub loc: Loc,
}

/// A display encoding: `fn(c: vec3<f32>, <output fields>...) -> vec3<f32>`
/// from linear [0, 1] to the value an 8-bit code stores, applied by the
/// pass that writes 8-bit output.
#[derive(Clone, Debug)]
pub struct Encoding {
    pub name: String,
    pub function: String,
    /// Names of the f32 arguments after `c`, read from the scene's
    /// `[output]` fields of the same names (`gamma`).
    pub params: Vec<String>,
    /// Written into an sRGB target: the hardware applies the sRGB curve
    /// to what the function returns.
    pub srgb_target: bool,
    pub loc: Loc,
}

/// The most f32 parameters an encoding takes (one vec4 uniform).
pub const MAX_ENCODING_PARAMS: usize = 4;

/// All templates, parsed and checked.
#[derive(Clone, Debug, Default)]
pub struct Library {
    pub(crate) items: BTreeMap<String, Item>,
    pub interfaces: BTreeMap<String, Interface>,
    /// In `library.toml` order; a light kind's index here is its slot in a
    /// variant key.
    pub lights: Vec<LightKind>,
    /// Every configuration of every kind, kinds in order, then falloffs,
    /// then option values; the index is the slot in a variant key.
    pub configs: Vec<LightConfig>,
    pub falloffs: BTreeMap<String, Falloff>,
    /// Display encodings by name (`[encodings]`).
    pub encodings: BTreeMap<String, Encoding>,
    /// Shadow methods by name (`[shadows]`).
    pub shadows: BTreeMap<String, ShadowMethod>,
}

impl Library {
    /// An encoding's index in name order (its id in a variant key), and
    /// the encoding.
    pub fn encoding(&self, name: &str) -> Option<(usize, &Encoding)> {
        self.encodings
            .values()
            .enumerate()
            .find(|(_, e)| e.name == name)
    }

    /// The workflow of a variant: linear, or encoded with the encoding
    /// named (`None` if the library has no such encoding).
    pub fn workflow(&self, encoding: Option<&str>) -> Option<glaze_key::Workflow> {
        match encoding {
            None => Some(glaze_key::Workflow::Linear),
            // The library holds fewer encodings than a key's workflows
            // (checked when it loads).
            Some(e) => self
                .encoding(e)
                .and_then(|(i, _)| glaze_key::Workflow::encoded(i).ok()),
        }
    }

    /// The encoding of the encoded workflow.
    pub fn workflow_encoding(&self, w: glaze_key::Workflow) -> Option<&Encoding> {
        self.encodings.values().nth(w.encoding()?)
    }

    /// A workflow as the manifest and miss logs spell it: `linear`, or
    /// `encoded:<encoding>`.
    pub fn workflow_label(&self, w: glaze_key::Workflow) -> String {
        match self.workflow_encoding(w) {
            None => "linear".into(),
            Some(e) => format!("encoded:{}", e.name),
        }
    }

    /// The workflow a label names (see `workflow_label`).
    pub fn parse_workflow(&self, label: &str) -> Result<glaze_key::Workflow, String> {
        let found = match label.strip_prefix("encoded:") {
            None if label == "linear" => Some(glaze_key::Workflow::Linear),
            None => None,
            Some(e) => self.workflow(Some(e)),
        };
        found.ok_or_else(|| {
            format!(
                "`{label}` is no workflow of this library; expected `linear` or `encoded:<encoding>` with one of {}",
                self.encodings
                    .keys()
                    .map(|k| format!("`{k}`"))
                    .collect::<Vec<_>>()
                    .join(", ")
            )
        })
    }

    pub fn item(&self, name: &str) -> Option<&Item> {
        self.items.get(name)
    }

    pub fn items(&self) -> impl Iterator<Item = &Item> {
        self.items.values()
    }

    /// A function's item and signature.
    pub fn function(&self, name: &str) -> Option<(&Item, &Signature)> {
        let item = self.items.get(name)?;
        Some((item, item.signature.as_ref()?))
    }

    pub fn function_names(&self) -> impl Iterator<Item = &str> {
        self.items
            .values()
            .filter(|i| i.kind == ItemKind::Function)
            .map(|i| i.name.as_str())
    }

    /// Evaluates a template function on the CPU (f32, naga IR); `None`
    /// when it uses something the evaluator does not cover.
    pub fn evaluate(&self, function: &str, args: Vec<crate::Value>) -> Option<crate::Value> {
        let (module, h) = self.items.get(function)?.ir.as_ref()?;
        crate::evaluate(module, *h, args)
    }

    pub fn light(&self, name: &str) -> Option<(usize, &LightKind)> {
        self.lights.iter().enumerate().find(|(_, l)| l.name == name)
    }

    /// A configuration's slot by id; a bare kind name is its default.
    pub fn config(&self, id: &str) -> Option<(usize, &LightConfig)> {
        if let Some((k, _)) = self.light(id) {
            let slot = self.config_for(k, None, &[])?;
            return Some((slot, &self.configs[slot]));
        }
        self.configs
            .iter()
            .enumerate()
            .find(|(_, c)| c.id == id || c.label == id)
    }

    /// The slot of a kind with these choices (`None`: the defaults).
    pub fn config_for(
        &self,
        kind: usize,
        falloff: Option<&str>,
        options: &[(&str, &str)],
    ) -> Option<usize> {
        self.config_with(kind, falloff, options, None)
    }

    /// As `config_for`, with a sampled evaluation (`None`: the
    /// representative point).
    pub fn config_with(
        &self,
        kind: usize,
        falloff: Option<&str>,
        options: &[(&str, &str)],
        evaluation: Option<&str>,
    ) -> Option<usize> {
        self.config_shadowed(kind, falloff, options, evaluation, None)
    }

    /// As `config_with`, with a shadow method (`None`: no shadows).
    pub fn config_shadowed(
        &self,
        kind: usize,
        falloff: Option<&str>,
        options: &[(&str, &str)],
        evaluation: Option<&str>,
        shadow: Option<&str>,
    ) -> Option<usize> {
        let k = self.lights.get(kind)?;
        let closed = evaluation.is_some_and(|e| {
            k.evaluations
                .iter()
                .any(|x| x.name == e && matches!(x.method, Method::Vector { .. }))
        });
        let falloff = if closed {
            None
        } else {
            falloff.or(k.falloffs.first().map(String::as_str))
        };
        let wanted: Vec<(String, String)> = k
            .options
            .iter()
            .map(|o| {
                let v = options
                    .iter()
                    .find(|(n, _)| *n == o.name)
                    .map(|(_, v)| v.to_string())
                    .unwrap_or_else(|| o.values[0].0.clone());
                (o.name.clone(), v)
            })
            .collect();
        self.configs.iter().position(|c| {
            c.kind == kind
                && c.falloff.as_deref() == falloff
                && c.options == wanted
                && c.evaluation.as_deref() == evaluation
                && c.shadow.as_deref() == shadow
        })
    }

    /// Every declaration that `roots` need, roots included, ordered by
    /// kind (constants, structs, functions) and then by name, so that the
    /// same roots always give the same text.
    pub fn closure<'a>(&self, roots: impl IntoIterator<Item = &'a str>) -> Vec<&Item> {
        let mut seen = BTreeSet::new();
        let mut stack: Vec<&str> = roots.into_iter().collect();
        while let Some(name) = stack.pop() {
            if let Some(item) = self.items.get(name)
                && seen.insert(item.name.as_str())
            {
                stack.extend(item.deps.iter().map(String::as_str));
            }
        }
        let mut out: Vec<&Item> = seen.iter().filter_map(|n| self.items.get(*n)).collect();
        out.sort_by_key(|i| {
            let rank = match i.kind {
                ItemKind::Const => 0,
                ItemKind::Struct => 1,
                ItemKind::Function => 2,
            };
            (rank, i.name.as_str())
        });
        out
    }
}

/// How many configurations a kind makes, saturating: a kind that casts
/// shadows has each again per shadow method.
pub(crate) fn config_count(kind: &LightKind, shadows: usize) -> u64 {
    let unshadowed = unshadowed_count(kind);
    if kind.shadow.is_some() {
        unshadowed.saturating_mul(1 + shadows as u64)
    } else {
        unshadowed
    }
}

fn unshadowed_count(kind: &LightKind) -> u64 {
    let falloffs = kind.falloffs.len().max(1) as u64;
    let options = kind.options.iter().fold(1u64, |acc, o| {
        acc.saturating_mul(o.values.len().max(1) as u64)
    });
    // A closed form has no falloff: one configuration per option values.
    let closed = kind
        .evaluations
        .iter()
        .filter(|e| matches!(e.method, Method::Vector { .. }))
        .count() as u64;
    let per_falloff = 1 + kind.evaluations.len() as u64 - closed;
    falloffs
        .saturating_mul(per_falloff)
        .saturating_add(closed)
        .saturating_mul(options)
}

/// Every configuration: kinds in order, then falloffs, then option values
/// (the last option fastest).
pub(crate) fn configs(
    kinds: &[LightKind],
    shadows: &BTreeMap<String, ShadowMethod>,
) -> Vec<LightConfig> {
    let mut out = Vec::new();
    for (k, kind) in kinds.iter().enumerate() {
        let falloffs: Vec<Option<String>> = if kind.falloffs.is_empty() {
            vec![None]
        } else {
            kind.falloffs.iter().cloned().map(Some).collect()
        };
        let mut choices: Vec<Vec<(String, String)>> = vec![Vec::new()];
        for o in &kind.options {
            choices = choices
                .into_iter()
                .flat_map(|c| {
                    o.values.iter().map(move |(v, _)| {
                        let mut c = c.clone();
                        c.push((o.name.clone(), v.clone()));
                        c
                    })
                })
                .collect();
        }
        // Closed forms take no falloff: they come once per option values,
        // after the kind's falloff × option × sampled configurations.
        let per_falloff: Vec<Option<String>> = std::iter::once(None)
            .chain(
                kind.evaluations
                    .iter()
                    .filter(|e| !matches!(e.method, Method::Vector { .. }))
                    .map(|e| Some(e.name.clone())),
            )
            .collect();
        let closed: Vec<String> = kind
            .evaluations
            .iter()
            .filter(|e| matches!(e.method, Method::Vector { .. }))
            .map(|e| e.name.clone())
            .collect();
        let mut push = |f: &Option<String>, c: &Vec<(String, String)>, e: &Option<String>| {
            let mut id = kind.name.clone();
            for part in f.iter().chain(c.iter().map(|(_, v)| v)).chain(e.iter()) {
                id.push(':');
                id.push_str(part);
            }
            let label = if out.iter().any(|x: &LightConfig| x.kind == k) {
                id.clone()
            } else {
                kind.name.clone()
            };
            out.push(LightConfig {
                kind: k,
                falloff: f.clone(),
                options: c.clone(),
                evaluation: e.clone(),
                shadow: None,
                id,
                label,
            });
        };
        for f in &falloffs {
            for c in &choices {
                for e in &per_falloff {
                    push(f, c, e);
                }
            }
        }
        for c in &choices {
            for e in &closed {
                push(&None, c, &Some(e.clone()));
            }
        }
        // Each of the kind's configurations again per shadow method, after
        // all of them, so that unshadowed slots keep their order.
        if kind.shadow.is_some() {
            let first = out.iter().position(|x| x.kind == k).unwrap_or(out.len());
            let base: Vec<LightConfig> = out[first..].to_vec();
            for method in shadows.keys() {
                for b in &base {
                    let id = format!("{}:{method}", b.id);
                    // The kind's default configuration shadowed is
                    // `spot:pcf`.
                    let label = if b.label == kind.name {
                        format!("{}:{method}", kind.name)
                    } else {
                        id.clone()
                    };
                    out.push(LightConfig {
                        shadow: Some(method.clone()),
                        label,
                        id,
                        ..b.clone()
                    });
                }
            }
        }
    }
    out
}
