//! The template library: every template's declarations in one namespace, and
//! `library.toml`, which names the interfaces, light kinds and falloffs.

use std::collections::{BTreeMap, BTreeSet};

use glaze_diag::{FileId, Loc, suggestion};
use serde::Deserialize;
use toml::Spanned;

use crate::{Item, ItemKind, Signature, TemplateError, TypeRef, parse_template};

/// An interface: a named signature that implementations satisfy. Its
/// prototype is a template function of the same name, whose body is the
/// default implementation.
#[derive(Clone, Debug)]
pub struct Interface {
    pub name: String,
    pub loc: Loc,
}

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
    items: BTreeMap<String, Item>,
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
fn config_count(kind: &LightKind, shadows: usize) -> u64 {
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
fn configs(kinds: &[LightKind], shadows: &BTreeMap<String, ShadowMethod>) -> Vec<LightConfig> {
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

/// Collects template files and the manifest, then checks them together.
#[derive(Clone, Default)]
pub struct LibraryBuilder {
    items: BTreeMap<String, Item>,
    errors: Vec<TemplateError>,
    manifest: Option<(FileId, String)>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct ManifestToml {
    #[serde(default)]
    interfaces: Vec<Spanned<String>>,
    #[serde(default)]
    light: Vec<LightToml>,
    #[serde(default)]
    falloffs: BTreeMap<Spanned<String>, Spanned<String>>,
    /// `name = "function"` or `name = { function = "...", target = "srgb" }`.
    #[serde(default)]
    encodings: BTreeMap<Spanned<String>, Spanned<toml::Value>>,
    /// `name = "nearest" | "box" | "pcss"`.
    #[serde(default)]
    shadows: BTreeMap<Spanned<String>, Spanned<String>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct LightToml {
    name: Spanned<String>,
    #[serde(rename = "struct")]
    struct_name: Spanned<String>,
    direction: Spanned<String>,
    distance: Option<Spanned<String>>,
    #[serde(default)]
    falloffs: Vec<Spanned<String>>,
    #[serde(default)]
    option: Vec<OptionToml>,
    scale: Option<Spanned<String>>,
    #[serde(default)]
    evaluation: Vec<EvaluationToml>,
    shadow: Option<ShadowToml>,
}

/// `{ projection = "orthographic", axis = FIELD }`,
/// `{ projection = "perspective", origin = FIELD, axis = FIELD | axis_cross
/// = [FIELD, FIELD], cone = FIELD (optional) }` or `{ projection = "cube",
/// origin = FIELD }`.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct ShadowToml {
    projection: Spanned<String>,
    axis: Option<Spanned<String>>,
    axis_cross: Option<Vec<Spanned<String>>>,
    origin: Option<Spanned<String>>,
    cone: Option<Spanned<String>>,
}

/// Either `samples` + `sample` (+ `weight`) or `vector`.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct EvaluationToml {
    name: Spanned<String>,
    samples: Option<Spanned<u32>>,
    sample: Option<Spanned<String>>,
    weight: Option<Spanned<String>>,
    vector: Option<Spanned<String>>,
    /// A closed form's loop iterations per light.
    loops: Option<Spanned<u32>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct OptionToml {
    name: Spanned<String>,
    default: Spanned<String>,
    values: BTreeMap<Spanned<String>, Spanned<String>>,
}

fn sloc(file: FileId, s: &Spanned<String>) -> Loc {
    Loc::new(file, s.span())
}

fn sloc_u32(file: FileId, s: &Spanned<u32>) -> Loc {
    Loc::new(file, s.span())
}

impl LibraryBuilder {
    /// Adds one WGSL file's declarations. Errors are kept for `finish`.
    pub fn add_wgsl(&mut self, file: FileId, text: &str) {
        match parse_template(file, text) {
            Ok(items) => {
                for item in items {
                    if let Some(prev) = self.items.get(&item.name) {
                        self.errors.push(TemplateError::Duplicate {
                            name: item.name.clone(),
                            loc: item.loc.clone(),
                            previous: prev.loc.clone(),
                        });
                    } else {
                        self.items.insert(item.name.clone(), item);
                    }
                }
            }
            Err(e) => self.errors.push(e),
        }
    }

    /// Sets `library.toml`.
    pub fn set_manifest(&mut self, file: FileId, text: &str) {
        self.manifest = Some((file, text.to_string()));
    }

    pub fn finish(mut self) -> Result<Library, Vec<TemplateError>> {
        let mut lib = Library::default();
        if let Some((file, text)) = self.manifest.take() {
            match toml::from_str::<ManifestToml>(&text) {
                Ok(m) => self.check_manifest(file, m, &mut lib),
                Err(e) => self.errors.push(TemplateError::Manifest {
                    loc: Loc::new(file, e.span().unwrap_or(0..0)),
                    message: format!("invalid library.toml: {}", e.message()),
                }),
            }
        }
        lib.items = std::mem::take(&mut self.items);
        // Count before materialising: options multiply, and a variant key
        // stores a slot in 16 bits.
        let mut total: u64 = 0;
        for kind in &lib.lights {
            total = total.saturating_add(config_count(kind, lib.shadows.len()));
            if total > glaze_key::MAX_SLOTS as u64 {
                self.errors.push(TemplateError::Manifest {
                    loc: kind.loc.clone(),
                    message: format!(
                        "the light kinds up to `{}` make {total} light configurations (kind × falloff × option values × evaluation); a variant key has {} slots",
                        kind.name,
                        glaze_key::MAX_SLOTS
                    ),
                });
                break;
            }
        }
        if self.errors.is_empty() {
            lib.configs = configs(&lib.lights, &lib.shadows);
            // Ids name configurations in scenes, logs and `--lights`.
            let mut ids = BTreeSet::new();
            for c in &lib.configs {
                if !ids.insert(c.id.as_str()) {
                    self.errors.push(TemplateError::Manifest {
                        loc: lib.lights[c.kind].loc.clone(),
                        message: format!(
                            "two light configurations of `{}` would both be called `{}`",
                            lib.lights[c.kind].name, c.id
                        ),
                    });
                    break;
                }
            }
        }
        if self.errors.is_empty() {
            Ok(lib)
        } else {
            Err(self.errors)
        }
    }

    fn unknown(&self, what: &'static str, file: FileId, s: &Spanned<String>) -> TemplateError {
        TemplateError::Unknown {
            what,
            name: s.get_ref().clone(),
            loc: sloc(file, s),
            help: suggestion(s.get_ref(), self.items.keys().map(String::as_str)),
        }
    }

    /// Looks a function up and checks its parameter types and result.
    fn expect_fn(
        &mut self,
        file: FileId,
        name: &Spanned<String>,
        role: &str,
        params: &[TypeRef],
        result: &TypeRef,
    ) -> bool {
        let Some(item) = self.items.get(name.get_ref()) else {
            let e = self.unknown("function", file, name);
            self.errors.push(e);
            return false;
        };
        let Some(sig) = &item.signature else {
            let e = self.unknown("function", file, name);
            self.errors.push(e);
            return false;
        };
        let ok = sig.params.len() >= params.len()
            && sig.params.iter().zip(params).all(|(p, t)| &p.ty == t)
            && sig.result.as_ref() == Some(result);
        if !ok {
            let expected: Vec<String> = params.iter().map(|t| format!("_: {t}")).collect();
            self.errors.push(TemplateError::Signature {
                name: name.get_ref().clone(),
                role: role.to_string(),
                loc: sloc(file, name),
                defined: item.loc.clone(),
                expected: format!("fn {}({}) -> {result}", name.get_ref(), expected.join(", ")),
                found: sig.describe(name.get_ref()),
            });
        }
        ok
    }

    fn check_manifest(&mut self, file: FileId, m: ManifestToml, lib: &mut Library) {
        for i in &m.interfaces {
            if self
                .items
                .get(i.get_ref())
                .and_then(|it| it.signature.as_ref())
                .is_none()
            {
                let e = self.unknown("interface prototype", file, i);
                self.errors.push(e);
                continue;
            }
            lib.interfaces.insert(
                i.get_ref().clone(),
                Interface {
                    name: i.get_ref().clone(),
                    loc: sloc(file, i),
                },
            );
        }
        for (name, filter) in &m.shadows {
            if let Some(why) = crate::names::library_name_problem(name.get_ref()) {
                self.errors.push(TemplateError::Manifest {
                    loc: sloc(file, name),
                    message: format!("shadow method name: {why}"),
                });
                continue;
            }
            let f = match filter.get_ref().as_str() {
                "nearest" => ShadowFilter::Nearest,
                "box" => ShadowFilter::Box,
                "pcss" => ShadowFilter::Pcss,
                other => {
                    self.errors.push(TemplateError::Manifest {
                        loc: sloc(file, filter),
                        message: format!(
                            "no shadow filter `{other}`; the filters are `nearest`, `box` and `pcss`"
                        ),
                    });
                    continue;
                }
            };
            lib.shadows.insert(
                name.get_ref().clone(),
                ShadowMethod {
                    name: name.get_ref().clone(),
                    filter: f,
                    loc: sloc(file, name),
                },
            );
        }
        for (name, function) in &m.falloffs {
            if let Some(why) = crate::names::library_name_problem(name.get_ref()) {
                self.errors.push(TemplateError::Manifest {
                    loc: sloc(file, name),
                    message: format!("falloff name: {why}"),
                });
                continue;
            }
            if self.expect_fn(file, function, "a falloff", &[TypeRef::F32], &TypeRef::F32) {
                lib.falloffs.insert(
                    name.get_ref().clone(),
                    Falloff {
                        name: name.get_ref().clone(),
                        function: function.get_ref().clone(),
                        loc: sloc(file, name),
                    },
                );
            }
        }
        // A variant key names the workflow in 16 bits: linear, and one per
        // encoding.
        if m.encodings.len() >= glaze_key::MAX_WORKFLOWS
            && let Some((name, _)) = m.encodings.iter().nth(glaze_key::MAX_WORKFLOWS - 1)
        {
            self.errors.push(TemplateError::Manifest {
                loc: sloc(file, name),
                message: format!(
                    "library.toml declares {} encodings; a variant key holds at most {}",
                    m.encodings.len(),
                    glaze_key::MAX_WORKFLOWS - 1
                ),
            });
        }
        for (name, e) in &m.encodings {
            self.check_encoding(file, name, e, lib);
        }
        for l in &m.light {
            if let Some(why) = crate::names::library_name_problem(l.name.get_ref()) {
                self.errors.push(TemplateError::Manifest {
                    loc: sloc(file, &l.name),
                    message: format!("light kind name: {why}"),
                });
                continue;
            }
            // `LIGHT_COUNT_POINT` is the upper-cased name: `Point` and
            // `point` would share it.
            if let Some(k) = lib
                .lights
                .iter()
                .find(|k| k.name.eq_ignore_ascii_case(l.name.get_ref()))
            {
                let message = if &k.name == l.name.get_ref() {
                    format!("light kind `{}` is declared twice", l.name.get_ref())
                } else {
                    format!(
                        "light kinds `{}` and `{}` differ only in case; their generated names would be the same",
                        k.name,
                        l.name.get_ref()
                    )
                };
                self.errors.push(TemplateError::Manifest {
                    loc: sloc(file, &l.name),
                    message,
                });
                continue;
            }
            let sname = l.struct_name.get_ref();
            let fields = match self.items.get(sname) {
                Some(it) if it.kind == ItemKind::Struct => it.fields.clone(),
                _ => {
                    let structs = self.items.values().filter(|i| i.kind == ItemKind::Struct);
                    let e = TemplateError::Unknown {
                        what: "struct",
                        name: sname.clone(),
                        loc: sloc(file, &l.struct_name),
                        help: suggestion(sname, structs.map(|i| i.name.as_str())),
                    };
                    self.errors.push(e);
                    continue;
                }
            };
            if !fields
                .iter()
                .any(|(n, t)| n == "color" && *t == TypeRef::VecF(3))
            {
                self.errors.push(TemplateError::Manifest {
                    loc: sloc(file, &l.struct_name),
                    message: format!("light struct `{sname}` needs a field `color: vec3<f32>`"),
                });
            }
            let s = TypeRef::Struct(sname.clone());
            let args = [s, TypeRef::VecF(3)];
            self.expect_fn(
                file,
                &l.direction,
                "a light direction",
                &args,
                &TypeRef::VecF(3),
            );
            if let Some(d) = &l.distance {
                self.expect_fn(file, d, "a light distance", &args, &TypeRef::F32);
            }
            if !l.falloffs.is_empty() && l.distance.is_none() {
                self.errors.push(TemplateError::Manifest {
                    loc: sloc(file, &l.falloffs[0]),
                    message: "falloffs need a `distance` function".into(),
                });
            }
            if l.falloffs.is_empty()
                && let Some(d) = &l.distance
            {
                self.errors.push(TemplateError::Manifest {
                    loc: sloc(file, d),
                    message: format!(
                        "light kind `{}` has a distance function but no falloffs",
                        l.name.get_ref()
                    ),
                });
            }
            for (i, f) in l.falloffs.iter().enumerate() {
                if l.falloffs[..i].iter().any(|g| g.get_ref() == f.get_ref()) {
                    self.errors.push(TemplateError::Manifest {
                        loc: sloc(file, f),
                        message: format!(
                            "falloff `{}` is listed twice for light kind `{}`",
                            f.get_ref(),
                            l.name.get_ref()
                        ),
                    });
                }
            }
            for f in &l.falloffs {
                match lib.falloffs.get(f.get_ref()).cloned() {
                    // A falloff whose function was rejected is already reported.
                    None if m.falloffs.keys().any(|k| k.get_ref() == f.get_ref()) => {}
                    None => self.errors.push(TemplateError::Unknown {
                        what: "falloff",
                        name: f.get_ref().clone(),
                        loc: sloc(file, f),
                        help: suggestion(f.get_ref(), lib.falloffs.keys().map(String::as_str)),
                    }),
                    Some(fo) => self.check_falloff_fields(file, f, &fo, &fields),
                }
            }
            let mut options = Vec::new();
            for o in &l.option {
                if let Some(why) = crate::names::library_name_problem(o.name.get_ref()) {
                    self.errors.push(TemplateError::Manifest {
                        loc: sloc(file, &o.name),
                        message: format!("option name: {why}"),
                    });
                }
                let mut values: Vec<(String, String)> = Vec::new();
                for (v, func) in &o.values {
                    if let Some(why) = crate::names::library_name_problem(v.get_ref()) {
                        self.errors.push(TemplateError::Manifest {
                            loc: sloc(file, v),
                            message: format!("option value: {why}"),
                        });
                    }
                    self.expect_fn(file, func, "a light option", &args, &TypeRef::F32);
                    values.push((v.get_ref().clone(), func.get_ref().clone()));
                }
                match values.iter().position(|(v, _)| v == o.default.get_ref()) {
                    Some(i) => {
                        let d = values.remove(i);
                        values.insert(0, d);
                    }
                    None => self.errors.push(TemplateError::Unknown {
                        what: "option value",
                        name: o.default.get_ref().clone(),
                        loc: sloc(file, &o.default),
                        help: suggestion(
                            o.default.get_ref(),
                            values.iter().map(|(v, _)| v.as_str()),
                        ),
                    }),
                }
                options.push(LightOption {
                    name: o.name.get_ref().clone(),
                    values,
                });
            }
            let mut evaluations = Vec::new();
            for e in &l.evaluation {
                if let Some(why) = crate::names::library_name_problem(e.name.get_ref()) {
                    self.errors.push(TemplateError::Manifest {
                        loc: sloc(file, &e.name),
                        message: format!("evaluation name: {why}"),
                    });
                }
                if e.name.get_ref() == "representative" {
                    self.errors.push(TemplateError::Manifest {
                        loc: sloc(file, &e.name),
                        message: "`representative` is the evaluation every light kind has (its direction and distance functions)".into(),
                    });
                }
                let s = TypeRef::Struct(sname.clone());
                let v3 = TypeRef::VecF(3);
                let method = match (&e.samples, &e.sample, &e.weight, &e.vector) {
                    (Some(samples), Some(sample), weight, None) => {
                        // The shaded point is an optional second parameter.
                        let reads_p = self
                            .items
                            .get(sample.get_ref())
                            .and_then(|i| i.signature.as_ref())
                            .is_some_and(|sig| {
                                sig.params.get(1).is_some_and(|p| p.ty == TypeRef::VecF(3))
                            });
                        let params: Vec<TypeRef> = if reads_p {
                            vec![s.clone(), v3.clone(), TypeRef::U32, TypeRef::U32]
                        } else {
                            vec![s.clone(), TypeRef::U32, TypeRef::U32]
                        };
                        self.expect_fn(file, sample, "a light sample", &params, &v3);
                        if let Some(w) = weight {
                            self.expect_fn(
                                file,
                                w,
                                "a light sample's weight",
                                &[s.clone(), v3.clone(), v3.clone()],
                                &TypeRef::F32,
                            );
                        }
                        if *samples.get_ref() == 0 || *samples.get_ref() > 1024 {
                            self.errors.push(TemplateError::Manifest {
                                loc: sloc_u32(file, samples),
                                message: "`samples` must be 1..=1024".into(),
                            });
                        }
                        Method::Sampled {
                            samples: *samples.get_ref(),
                            sample: sample.get_ref().clone(),
                            sample_reads_p: reads_p,
                            weight: weight.as_ref().map(|w| w.get_ref().clone()),
                        }
                    }
                    (None, None, None, Some(vector)) => {
                        self.expect_fn(
                            file,
                            vector,
                            "a light's vector irradiance",
                            &[s.clone(), v3.clone()],
                            &v3,
                        );
                        Method::Vector {
                            vector: vector.get_ref().clone(),
                            loops: e.loops.as_ref().map_or(0, |l| *l.get_ref()),
                        }
                    }
                    _ => {
                        self.errors.push(TemplateError::Manifest {
                            loc: sloc(file, &e.name),
                            message: "an evaluation is either sampled (`samples`, `sample` and an optional `weight`) or a closed form (`vector`)".into(),
                        });
                        continue;
                    }
                };
                if let (Method::Sampled { .. }, Some(l)) = (&method, &e.loops) {
                    self.errors.push(TemplateError::Manifest {
                        loc: sloc_u32(file, l),
                        message: "`loops` belongs to a closed form (`vector`); a sampled evaluation's loop is its `samples`".into(),
                    });
                }
                evaluations.push(Evaluation {
                    name: e.name.get_ref().clone(),
                    method,
                });
            }
            let s = TypeRef::Struct(sname.clone());
            if let Some(sc) = &l.scale {
                self.expect_fn(
                    file,
                    sc,
                    "a light's representative scale",
                    &[s, TypeRef::VecF(3)],
                    &TypeRef::F32,
                );
            }
            lib.lights.push(LightKind {
                name: l.name.get_ref().clone(),
                struct_name: sname.clone(),
                direction: l.direction.get_ref().clone(),
                distance: l.distance.as_ref().map(|d| d.get_ref().clone()),
                falloffs: l.falloffs.iter().map(|f| f.get_ref().clone()).collect(),
                options,
                scale: l.scale.as_ref().map(|x| x.get_ref().clone()),
                evaluations,
                shadow: l
                    .shadow
                    .as_ref()
                    .and_then(|sh| self.projection(file, sh, &fields)),
                loc: sloc(file, &l.name),
            });
        }
    }

    /// A kind's shadow projection, its fields checked against the struct's.
    fn projection(
        &mut self,
        file: FileId,
        sh: &ShadowToml,
        fields: &[(String, TypeRef)],
    ) -> Option<Projection> {
        let mut field = |f: &Spanned<String>, ty: TypeRef| -> bool {
            let ok = fields.iter().any(|(n, t)| n == f.get_ref() && *t == ty);
            if !ok {
                self.errors.push(TemplateError::Manifest {
                    loc: sloc(file, f),
                    message: format!("the light struct has no field `{}: {ty}`", f.get_ref()),
                });
            }
            ok
        };
        let axis = match (&sh.axis, sh.axis_cross.as_deref()) {
            (Some(a), None) => field(a, TypeRef::VecF(3)).then(|| Axis::Field(a.get_ref().clone())),
            (None, Some([a, b])) => (field(a, TypeRef::VecF(3)) & field(b, TypeRef::VecF(3)))
                .then(|| Axis::Cross(a.get_ref().clone(), b.get_ref().clone())),
            _ => None,
        };
        match (sh.projection.get_ref().as_str(), axis, &sh.origin, &sh.cone) {
            ("orthographic", Some(Axis::Field(axis)), None, None) => {
                Some(Projection::Orthographic { axis })
            }
            ("perspective", Some(axis), Some(o), cone) => {
                let ok = field(o, TypeRef::VecF(3))
                    & cone.as_ref().is_none_or(|c| field(c, TypeRef::F32));
                ok.then(|| Projection::Perspective {
                    origin: o.get_ref().clone(),
                    axis,
                    cone: cone.as_ref().map(|c| c.get_ref().clone()),
                })
            }
            ("cube", None, Some(o), None) if sh.axis.is_none() && sh.axis_cross.is_none() => {
                field(o, TypeRef::VecF(3)).then(|| Projection::Cube {
                    origin: o.get_ref().clone(),
                })
            }
            _ => {
                self.errors.push(TemplateError::Manifest {
                    loc: sloc(file, &sh.projection),
                    message: "a shadow is `{ projection = \"orthographic\", axis = FIELD }`, `{ projection = \"perspective\", origin = FIELD, axis = FIELD (or axis_cross = [FIELD, FIELD]), cone = FIELD (optional) }` or `{ projection = \"cube\", origin = FIELD }`".into(),
                });
                None
            }
        }
    }

    fn check_encoding(
        &mut self,
        file: FileId,
        name: &Spanned<String>,
        e: &Spanned<toml::Value>,
        lib: &mut Library,
    ) {
        if let Some(why) = crate::names::library_name_problem(name.get_ref()) {
            self.errors.push(TemplateError::Manifest {
                loc: sloc(file, name),
                message: format!("encoding name: {why}"),
            });
            return;
        }
        let at = Loc::new(file, e.span());
        let bad = |message: String| TemplateError::Manifest {
            loc: at.clone(),
            message,
        };
        let (function, srgb_target) = match e.get_ref() {
            toml::Value::String(f) => (f.clone(), false),
            toml::Value::Table(t) => {
                if let Some(k) = t.keys().find(|k| *k != "function" && *k != "target") {
                    return self.errors.push(bad(format!(
                        "unknown field `{k}` of encoding `{}`; expected `function` or `target`",
                        name.get_ref()
                    )));
                }
                let Some(toml::Value::String(f)) = t.get("function") else {
                    return self.errors.push(bad(format!(
                        "encoding `{}` needs `function = \"...\"`",
                        name.get_ref()
                    )));
                };
                match t.get("target") {
                    None => (f.clone(), false),
                    Some(toml::Value::String(s)) if s == "srgb" => (f.clone(), true),
                    Some(other) => {
                        return self.errors.push(bad(format!(
                            "encoding target {other:?}: the only target an encoding can name is \"srgb\""
                        )));
                    }
                }
            }
            other => {
                return self.errors.push(bad(format!(
                    "encoding `{}` is a function name or a table, not {}",
                    name.get_ref(),
                    other.type_str()
                )));
            }
        };
        let function = Spanned::new(e.span(), function);
        let function = &function;
        let Some(sig) = self
            .items
            .get(function.get_ref())
            .and_then(|i| i.signature.clone())
        else {
            let err = self.unknown("function", file, function);
            self.errors.push(err);
            return;
        };
        let v3 = TypeRef::VecF(3);
        let ok = sig.params.first().is_some_and(|p| p.ty == v3)
            && sig.params.iter().skip(1).all(|p| p.ty == TypeRef::F32)
            && sig.result.as_ref() == Some(&v3);
        if !ok || sig.params.len() > 1 + MAX_ENCODING_PARAMS {
            let item = &self.items[function.get_ref()];
            self.errors.push(TemplateError::Signature {
                name: function.get_ref().clone(),
                role: "an encoding".into(),
                loc: sloc(file, function),
                defined: item.loc.clone(),
                expected: format!(
                    "fn {}(c: vec3<f32>, <up to {MAX_ENCODING_PARAMS} f32 output fields>) -> vec3<f32>",
                    function.get_ref()
                ),
                found: sig.describe(function.get_ref()),
            });
            return;
        }
        lib.encodings.insert(
            name.get_ref().clone(),
            Encoding {
                name: name.get_ref().clone(),
                function: function.get_ref().clone(),
                params: sig.params.iter().skip(1).map(|p| p.name.clone()).collect(),
                srgb_target,
                loc: sloc(file, name),
            },
        );
    }

    /// A falloff's arguments after `r` must be f32 fields of the light.
    fn check_falloff_fields(
        &mut self,
        file: FileId,
        at: &Spanned<String>,
        fo: &Falloff,
        fields: &[(String, TypeRef)],
    ) {
        let Some(sig) = self
            .items
            .get(&fo.function)
            .and_then(|i| i.signature.clone())
        else {
            return;
        };
        for p in sig.params.iter().skip(1) {
            if !fields.iter().any(|(n, t)| n == &p.name && t == &p.ty) {
                self.errors.push(TemplateError::Manifest {
                    loc: sloc(file, at),
                    message: format!(
                        "falloff `{}` reads `{}: {}`, which the light struct does not have",
                        fo.name, p.name, p.ty
                    ),
                });
            }
        }
    }
}
