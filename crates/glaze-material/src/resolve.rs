//! Parsing material files and folding `extends` chains into [`Material`]s.

use std::collections::{BTreeMap, BTreeSet};

use glaze_diag::{FileId, Loc, Mistake, Sources, suggestion};
use toml::{Spanned, Value};

use crate::MaterialError;
use crate::model::*;
use crate::raw::*;
pub(crate) use crate::values::{loc, numbers};

/// Every material of a project, resolved.
#[derive(Clone, Debug, Default)]
pub struct MaterialSet {
    materials: BTreeMap<String, Material>,
}

impl MaterialSet {
    pub fn get(&self, name: &str) -> Option<&Material> {
        self.materials.get(name)
    }

    /// All materials, abstract ones included, sorted by name.
    pub fn iter(&self) -> impl Iterator<Item = &Material> {
        self.materials.values()
    }

    /// The materials that are built (not abstract), sorted by name.
    pub fn concrete(&self) -> impl Iterator<Item = &Material> {
        self.materials.values().filter(|m| !m.is_abstract)
    }

    /// A concrete material's index among the concrete ones (its
    /// `material` field in a variant key).
    pub fn concrete_index(&self, name: &str) -> Option<usize> {
        self.concrete().position(|m| m.name == name)
    }

    pub fn names(&self) -> impl Iterator<Item = &str> {
        self.materials.keys().map(String::as_str)
    }
}

/// The material name a file declares: its file stem.
pub fn material_name(path: &str) -> String {
    let file = path.rsplit(['/', '\\']).next().unwrap_or(path);
    file.strip_suffix(".toml").unwrap_or(file).to_string()
}

/// Material names appear in messages, manifests, scenes and logs.
fn name_problem(name: &str) -> Option<&'static str> {
    if name.is_empty() {
        Some("the name is empty")
    } else if !name
        .bytes()
        .all(|b| b.is_ascii_alphanumeric() || b == b'-' || b == b'_')
    {
        Some("it holds characters other than letters, digits, `-` and `_`")
    } else if name.len() > MAX_NAME {
        Some("it is longer than 128 characters")
    } else {
        None
    }
}

const MAX_NAME: usize = 128;

/// The longest `extends` chain: resolving copies the parent at each level,
/// so an unbounded chain costs quadratic memory.
pub const MAX_EXTENDS_DEPTH: usize = 64;

fn named(file: FileId, s: &Spanned<String>) -> Named {
    Named {
        name: s.get_ref().clone(),
        loc: loc(file, s),
    }
}

/// Parses and resolves the given material files. Returns every material
/// that resolved, and every error found (a material whose parent failed
/// is left out without a second error).
pub fn load_materials(sources: &Sources, files: &[FileId]) -> (MaterialSet, Vec<MaterialError>) {
    let mut errors = Vec::new();
    let mut raws: BTreeMap<String, (FileId, RawMaterial)> = BTreeMap::new();
    for &file in files {
        let name = material_name(sources.name(file));
        if let Some(why) = name_problem(&name) {
            errors.push(MaterialError::Common(Mistake::Invalid {
                loc: Loc::new(file, 0..0),
                message: format!("`{}` does not name a material: {why}", name.escape_debug()),
                help: Some(
                    "a material is named by its file: use letters, digits, `-` and `_`".into(),
                ),
            }));
            continue;
        }
        match toml::from_str::<RawMaterial>(sources.text(file)) {
            Ok(raw) => {
                if let Some((prev, _)) = raws.get(&name) {
                    errors.push(MaterialError::Common(Mistake::Duplicate {
                        what: "material",
                        name,
                        loc: Loc::new(file, 0..0),
                        previous: Loc::new(*prev, 0..0),
                    }));
                } else {
                    raws.insert(name, (file, raw));
                }
            }
            Err(e) => errors.push(MaterialError::Common(Mistake::Toml {
                loc: Loc::new(file, e.span().unwrap_or(0..0)),
                message: format!("invalid material file: {}", e.message().trim_end()),
            })),
        }
    }
    let mut r = Resolver {
        raws: &raws,
        done: BTreeMap::new(),
        errors: &mut errors,
    };
    let names: Vec<String> = raws.keys().cloned().collect();
    for name in &names {
        r.resolve(name, &mut Vec::new());
    }
    let mut materials = BTreeMap::new();
    for (name, m) in std::mem::take(&mut r.done) {
        if let Some(mut m) = m {
            let before = errors.len();
            validate(&mut m, &mut errors);
            if errors.len() == before {
                materials.insert(name, m);
            }
        }
    }
    (MaterialSet { materials }, errors)
}

struct Resolver<'a> {
    raws: &'a BTreeMap<String, (FileId, RawMaterial)>,
    /// `None`: resolution failed (the error is already reported).
    done: BTreeMap<String, Option<Material>>,
    errors: &'a mut Vec<MaterialError>,
}

impl Resolver<'_> {
    fn resolve(&mut self, name: &str, stack: &mut Vec<String>) -> Option<Material> {
        if let Some(m) = self.done.get(name) {
            return m.clone();
        }
        let (file, raw) = self.raws.get(name)?;
        let file = *file;
        stack.push(name.to_string());
        let base = match &raw.extends {
            None => None,
            Some(parent) => {
                let pname = parent.get_ref();
                if stack.iter().any(|s| s == pname) {
                    let mut chain = stack.clone();
                    chain.push(pname.clone());
                    self.errors.push(MaterialError::ExtendsCycle {
                        loc: loc(file, parent),
                        chain: chain.join(" -> "),
                    });
                    stack.pop();
                    self.done.insert(name.to_string(), None);
                    return None;
                }
                if !self.raws.contains_key(pname) {
                    self.errors.push(MaterialError::Common(Mistake::Unknown {
                        what: "material",
                        name: pname.clone(),
                        loc: loc(file, parent),
                        help: suggestion(pname, self.raws.keys().map(String::as_str)),
                    }));
                    stack.pop();
                    self.done.insert(name.to_string(), None);
                    return None;
                }
                match self.resolve(pname, stack) {
                    Some(m) => Some(m),
                    None => {
                        stack.pop();
                        self.done.insert(name.to_string(), None);
                        return None;
                    }
                }
            }
        };
        stack.pop();
        // Checked on the resolved parent: parents resolve first, so the
        // recursion stays shallow, but each level copies the chain.
        if let Some(b) = &base
            && b.chain.len() >= MAX_EXTENDS_DEPTH
        {
            let at = raw
                .extends
                .as_ref()
                .map_or(Loc::new(file, 0..0), |e| loc(file, e));
            self.errors.push(MaterialError::Common(Mistake::Invalid {
                loc: at,
                message: format!("`extends` chains more than {MAX_EXTENDS_DEPTH} materials deep"),
                help: Some(format!(
                    "`{name}` extends {} ... ({} levels); flatten the chain",
                    b.chain
                        .iter()
                        .take(3)
                        .cloned()
                        .collect::<Vec<_>>()
                        .join(" -> "),
                    b.chain.len() + 1
                )),
            }));
            self.done.insert(name.to_string(), None);
            return None;
        }
        let m = apply(name, file, raw, base, self.errors);
        self.done.insert(name.to_string(), m.clone());
        m
    }
}

/// Applies one file on top of what it extends.
fn apply(
    name: &str,
    file: FileId,
    raw: &RawMaterial,
    base: Option<Material>,
    errors: &mut Vec<MaterialError>,
) -> Option<Material> {
    let before = errors.len();
    let mut m = base.unwrap_or_else(|| Material {
        name: String::new(),
        file,
        loc: Loc::new(file, 0..0),
        description: String::new(),
        is_abstract: false,
        chain: Vec::new(),
        wgsl: Vec::new(),
        output: Named {
            name: String::new(),
            loc: Loc::new(file, 0..0),
        },
        alpha: None,
        max_variants: None,
        ubershader: true,
        params: BTreeMap::new(),
        textures: BTreeMap::new(),
        features: Vec::new(),
        pins: BTreeMap::new(),
        nodes: BTreeMap::new(),
        lights: Lights {
            kinds: None,
            min: 0,
            max: None,
            specialize_up_to: None,
            loc: None,
        },
        radices: glaze_key::FeatureRadices::new([]).expect("no axes fit"),
    });
    m.name = name.to_string();
    m.file = file;
    m.loc = [&raw.description, &raw.extends, &raw.output]
        .into_iter()
        .flatten()
        .next()
        .map_or(Loc::new(file, 0..0), |s| loc(file, s));
    m.chain.insert(0, name.to_string());
    // Abstractness is not inherited: extending an abstract material is how
    // a concrete one is made.
    m.is_abstract = raw.is_abstract.as_ref().is_some_and(|b| *b.get_ref());
    if let Some(d) = &raw.description {
        m.description = d.get_ref().clone();
    }
    if let Some(o) = &raw.output {
        m.output = named(file, o);
    }
    if let Some(a) = &raw.alpha {
        m.alpha = Some(named(file, a));
    }
    if let Some(b) = &raw.max_variants {
        match u64::try_from(*b.get_ref()) {
            Ok(v) if v >= 1 => m.max_variants = Some((v, loc(file, b))),
            _ => errors.push(MaterialError::Common(Mistake::Invalid {
                loc: loc(file, b),
                message: format!("`max_variants` = {} is not a positive count", b.get_ref()),
                help: Some("the most variants this material may span, at least 1".into()),
            })),
        }
    }
    if let Some(u) = &raw.ubershader {
        m.ubershader = *u.get_ref();
    }
    for w in &raw.wgsl {
        m.wgsl.push(WgslRef {
            path: w.get_ref().clone(),
            from: file,
            loc: loc(file, w),
        });
    }
    apply_params(file, raw, &mut m, errors);
    for (k, f) in &raw.features {
        apply_feature(file, k, f, &mut m.features, errors);
    }
    m.features.sort_by(|a, b| a.name.cmp(&b.name));
    for (k, n) in &raw.nodes {
        if let Some(node) = node_from_raw(file, k, n, errors) {
            m.nodes.insert(k.get_ref().clone(), node);
        }
    }
    for (k, v) in &raw.slots {
        apply_slot(file, k, v, &mut m.nodes, errors);
    }
    for (k, v) in &raw.pin {
        apply_pin(file, k, v, &m.features, &mut m.pins, errors);
    }
    if let Some(l) = &raw.lights {
        let lr = l.get_ref();
        if let Some(kinds) = &lr.kinds {
            m.lights.kinds = Some(kinds.iter().map(|k| named(file, k)).collect());
        }
        if let Some(min) = &lr.min {
            m.lights.min = *min.get_ref();
        }
        if let Some(max) = &lr.max {
            m.lights.max = Some(*max.get_ref());
        }
        if let Some(t) = &lr.specialize_up_to {
            let max = glaze_key::MAX_SPECIALIZE_UP_TO;
            match u32::try_from(*t.get_ref()) {
                Ok(v) if v <= max => m.lights.specialize_up_to = Some((v, loc(file, t))),
                _ => errors.push(MaterialError::Common(Mistake::Invalid {
                    loc: loc(file, t),
                    message: format!(
                        "`specialize_up_to` = {} is outside 0..={max}",
                        t.get_ref()
                    ),
                    help: Some(format!(
                        "exact lights live in a uniform array; above {max} use the dynamic variant (0 makes every count dynamic)"
                    )),
                })),
            }
        }
        m.lights.loc = Some(loc(file, l));
        if let Some(max) = m.lights.max
            && m.lights.min > max
        {
            errors.push(MaterialError::Common(Mistake::Invalid {
                loc: loc(file, l),
                message: format!("`[lights]` min = {} is above max = {max}", m.lights.min),
                help: None,
            }));
        }
    }
    (errors.len() == before).then_some(m)
}

/// Every `[params.NAME]` of a file: values and textures, each keeping the
/// type it was first declared with along `extends`.
fn apply_params(
    file: FileId,
    raw: &RawMaterial,
    m: &mut Material,
    errors: &mut Vec<MaterialError>,
) {
    for (k, p) in &raw.params {
        let texture = match &p.get_ref().ty {
            Some(t) => t.get_ref() == crate::TEXTURE2D,
            None => m.textures.contains_key(k.get_ref()),
        };
        if texture && m.params.contains_key(k.get_ref()) {
            errors.push(MaterialError::Common(Mistake::Invalid {
                loc: loc(file, k),
                message: format!(
                    "`{}` is a value parameter where it was first declared",
                    k.get_ref()
                ),
                help: Some("a parameter keeps its type along `extends`".into()),
            }));
        } else if texture {
            crate::texture_param::apply_texture(file, k, p, &mut m.textures, errors);
        } else {
            if let Some(t) = m.textures.get(k.get_ref()) {
                errors.push(MaterialError::Common(Mistake::Invalid {
                    loc: loc(file, k),
                    message: format!("`{}` is a texture2d where it was first declared", t.name),
                    help: Some("a parameter keeps its type along `extends`".into()),
                }));
                continue;
            }
            apply_param(file, k, p, &mut m.params, errors);
        }
    }
}

fn apply_param(
    file: FileId,
    key: &Key,
    p: &Spanned<RawParam>,
    params: &mut BTreeMap<String, Param>,
    errors: &mut Vec<MaterialError>,
) {
    let rp = p.get_ref();
    let name = key.get_ref().clone();
    let texture_only = [
        rp.color_space.as_ref().map(|v| loc(file, v)),
        rp.filter.as_ref().map(|v| loc(file, v)),
        rp.anisotropy.as_ref().map(|v| loc(file, v)),
        rp.address.as_ref().map(|v| loc(file, v)),
        rp.feature.as_ref().map(|v| loc(file, v)),
    ];
    if let Some(at) = texture_only.into_iter().flatten().next() {
        errors.push(MaterialError::Common(Mistake::Invalid {
            loc: at,
            message: format!(
                "parameter `{name}` is not a texture: it has no colour space or sampler"
            ),
            help: Some(format!(
                "`color_space`, `filter`, `anisotropy`, `address` and `feature` belong to `type = \"{}\"`",
                crate::TEXTURE2D
            )),
        }));
        return;
    }
    let inherited = params.get(&name).cloned();
    let ty = match (&rp.ty, &inherited) {
        (Some(t), _) => match ParamType::parse(t.get_ref()) {
            Some(ty) => ty,
            None => {
                errors.push(MaterialError::Common(Mistake::Unknown {
                    what: "parameter type",
                    name: t.get_ref().clone(),
                    loc: loc(file, t),
                    help: suggestion(
                        t.get_ref(),
                        ParamType::NAMES.iter().copied().chain([crate::TEXTURE2D]),
                    ),
                }));
                return;
            }
        },
        (None, Some(prev)) => prev.ty,
        (None, None) => {
            errors.push(MaterialError::Common(Mistake::Invalid {
                loc: loc(file, key),
                message: format!("parameter `{name}` has no `type`"),
                help: Some(format!(
                    "add `type = \"vec3\"` (one of {})",
                    ParamType::NAMES.join(", ")
                )),
            }));
            return;
        }
    };
    let default = match (&rp.default, &inherited) {
        (Some(d), _) => match numbers(file, d) {
            Ok(v) => (v, loc(file, d)),
            Err(e) => return errors.push(e),
        },
        (None, Some(prev)) if prev.ty == ty => (prev.default.clone(), prev.loc.clone()),
        _ => {
            errors.push(MaterialError::Common(Mistake::Invalid {
                loc: loc(file, key),
                message: format!("parameter `{name}` has no `default`"),
                help: Some("every parameter needs a default value".into()),
            }));
            return;
        }
    };
    let n = ty.components();
    if default.0.len() != n {
        let expected = if n == 1 {
            "one number".to_string()
        } else {
            format!("an array of {n} numbers")
        };
        errors.push(MaterialError::Type {
            loc: default.1,
            expected: format!("{expected} for a `{}`", ParamType::NAMES[n - 1]),
            found: format!("{} number(s)", default.0.len()),
        });
        return;
    }
    let min = rp
        .min
        .as_ref()
        .map(|v| *v.get_ref())
        .or(inherited.as_ref().and_then(|p| p.min));
    let max = rp
        .max
        .as_ref()
        .map(|v| *v.get_ref())
        .or(inherited.as_ref().and_then(|p| p.max));
    if let (Some(lo), Some(hi)) = (min, max)
        && lo > hi
    {
        errors.push(MaterialError::Common(Mistake::Invalid {
            loc: loc(file, p),
            message: format!("parameter `{name}`: min {lo} is above max {hi}"),
            help: None,
        }));
        return;
    }
    for x in &default.0 {
        let bound = match (min, max) {
            (Some(lo), _) if *x < lo => Some(format!("below its min {lo}")),
            (_, Some(hi)) if *x > hi => Some(format!("above its max {hi}")),
            _ => None,
        };
        if let Some(bound) = bound {
            errors.push(MaterialError::Common(Mistake::Invalid {
                loc: default.1.clone(),
                message: format!("default of `{name}` has {x}, {bound}"),
                help: None,
            }));
            return;
        }
    }
    let doc = rp
        .doc
        .clone()
        .or(inherited.map(|p| p.doc))
        .unwrap_or_default();
    params.insert(
        name.clone(),
        Param {
            name,
            ty,
            default: default.0,
            min,
            max,
            doc,
            loc: loc(file, key),
        },
    );
}

fn apply_feature(
    file: FileId,
    key: &Key,
    f: &Spanned<RawFeature>,
    features: &mut Vec<Feature>,
    errors: &mut Vec<MaterialError>,
) {
    let rf = f.get_ref();
    let name = key.get_ref().clone();
    let prev = features.iter().position(|x| x.name == name);
    let (values, is_bool) = match (&rf.values, prev.map(|i| &features[i])) {
        (Some(vals), _) => {
            let mut seen = BTreeSet::new();
            for v in vals.get_ref() {
                if !seen.insert(v.get_ref().as_str()) {
                    errors.push(MaterialError::Common(Mistake::Invalid {
                        loc: loc(file, v),
                        message: format!("value `{}` is listed twice", v.get_ref()),
                        help: None,
                    }));
                    return;
                }
            }
            if vals.get_ref().len() < 2 {
                errors.push(MaterialError::Common(Mistake::Invalid {
                    loc: loc(file, vals),
                    message: format!("feature `{name}` needs at least two values"),
                    help: Some("an axis with one value is a constant; drop the feature".into()),
                }));
                return;
            }
            let v: Vec<String> = vals.get_ref().iter().map(|v| v.get_ref().clone()).collect();
            (v, false)
        }
        (None, Some(p)) => (p.values.clone(), p.is_bool),
        (None, None) => (vec!["false".into(), "true".into()], true),
    };
    let default = match &rf.default {
        None => prev.map(|i| features[i].default).unwrap_or(0),
        Some(d) => match (d.get_ref(), is_bool) {
            (Value::Boolean(b), true) => *b as usize,
            (Value::String(s), false) if values.contains(s) => {
                values.iter().position(|v| v == s).unwrap_or(0)
            }
            (Value::String(s), false) => {
                errors.push(MaterialError::Common(Mistake::Unknown {
                    what: "feature value",
                    name: s.clone(),
                    loc: loc(file, d),
                    help: suggestion(s, values.iter().map(String::as_str)),
                }));
                return;
            }
            (other, _) => {
                errors.push(MaterialError::Type {
                    loc: loc(file, d),
                    expected: if is_bool {
                        "a boolean"
                    } else {
                        "one of the values, as a string"
                    }
                    .into(),
                    found: other.type_str().into(),
                });
                return;
            }
        },
    };
    let doc = rf
        .doc
        .clone()
        .or(prev.map(|i| features[i].doc.clone()))
        .unwrap_or_default();
    let feature = Feature {
        name,
        values,
        is_bool,
        default,
        doc,
        loc: loc(file, key),
    };
    match prev {
        Some(i) => features[i] = feature,
        None => features.push(feature),
    }
}

fn input(file: FileId, v: &Spanned<Value>) -> Result<Input, MaterialError> {
    let source = match v.get_ref() {
        Value::String(s) => Source::Name(s.clone()),
        _ => Source::Literal(numbers(file, v)?),
    };
    Ok(Input {
        source,
        loc: loc(file, v),
    })
}

fn node_from_raw(
    file: FileId,
    key: &Key,
    n: &Spanned<RawNode>,
    errors: &mut Vec<MaterialError>,
) -> Option<Node> {
    let rn = n.get_ref();
    let name = key.get_ref().clone();
    let op = match (&rn.func, &rn.interface, &rn.sum_lights) {
        (Some(f), None, None) => NodeOp::Call {
            func: named(file, f),
        },
        (None, Some(i), None) => NodeOp::Interface {
            interface: named(file, i),
            implementation: None,
        },
        (None, None, Some(t)) => {
            if let Some((k, _)) = rn.inputs.iter().next() {
                errors.push(MaterialError::Common(Mistake::Invalid {
                    loc: loc(file, k),
                    message: format!("`sum_lights` node `{name}` takes no inputs"),
                    help: Some("wire the per-light node it sums instead".into()),
                }));
                return None;
            }
            NodeOp::SumLights {
                term: named(file, t),
            }
        }
        _ => {
            errors.push(MaterialError::Common(Mistake::Invalid {
                loc: loc(file, key),
                message: format!(
                    "node `{name}` needs exactly one of `fn`, `interface` or `sum_lights`"
                ),
                help: Some("`fn` calls a template function, `interface` declares a slot, `sum_lights` sums a per-light node".into()),
            }));
            return None;
        }
    };
    let mut inputs = BTreeMap::new();
    for (k, v) in &rn.inputs {
        match input(file, v) {
            Ok(i) => {
                inputs.insert(k.get_ref().clone(), i);
            }
            Err(e) => {
                errors.push(e);
                return None;
            }
        }
    }
    let otherwise = match &rn.otherwise {
        None => None,
        Some(v) => match input(file, v) {
            Ok(i) => Some(i),
            Err(e) => {
                errors.push(e);
                return None;
            }
        },
    };
    if otherwise.is_some() && rn.when.is_none() {
        errors.push(MaterialError::Common(Mistake::Invalid {
            loc: otherwise
                .as_ref()
                .map(|o| o.loc.clone())
                .unwrap_or(loc(file, key)),
            message: format!("node `{name}` has `else` but no `when`"),
            help: Some(
                "`else` says what replaces the node when its `when` condition is false".into(),
            ),
        }));
        return None;
    }
    let when = rn.when.as_ref().map(|w| Condition {
        axis: String::new(),
        holds_for: Vec::new(),
        text: w.get_ref().clone(),
        loc: loc(file, w),
    });
    Some(Node {
        name,
        loc: loc(file, key),
        op,
        inputs,
        when,
        otherwise,
        doc: rn.doc.clone().unwrap_or_default(),
    })
}

fn apply_slot(
    file: FileId,
    key: &Key,
    v: &Spanned<String>,
    nodes: &mut BTreeMap<String, Node>,
    errors: &mut Vec<MaterialError>,
) {
    let slots: Vec<&str> = nodes
        .values()
        .filter(|n| matches!(n.op, NodeOp::Interface { .. }))
        .map(|n| n.name.as_str())
        .collect();
    let help = suggestion(key.get_ref(), slots.iter().copied());
    match nodes.get_mut(key.get_ref()).map(|n| &mut n.op) {
        Some(NodeOp::Interface { implementation, .. }) => *implementation = Some(named(file, v)),
        _ => errors.push(MaterialError::Common(Mistake::Unknown {
            what: "slot",
            name: key.get_ref().clone(),
            loc: loc(file, key),
            help,
        })),
    }
}

fn apply_pin(
    file: FileId,
    key: &Key,
    v: &Spanned<Value>,
    features: &[Feature],
    pins: &mut BTreeMap<String, (usize, Loc)>,
    errors: &mut Vec<MaterialError>,
) {
    let Some(f) = features.iter().find(|f| &f.name == key.get_ref()) else {
        errors.push(MaterialError::Common(Mistake::Unknown {
            what: "feature",
            name: key.get_ref().clone(),
            loc: loc(file, key),
            help: suggestion(key.get_ref(), features.iter().map(|f| f.name.as_str())),
        }));
        return;
    };
    let value = match (v.get_ref(), f.is_bool) {
        (Value::Boolean(b), true) => Some(*b as usize),
        (Value::String(s), false) => f.values.iter().position(|x| x == s),
        _ => None,
    };
    match value {
        Some(i) => {
            pins.insert(f.name.clone(), (i, loc(file, v)));
        }
        None => errors.push(MaterialError::Type {
            loc: loc(file, v),
            expected: if f.is_bool {
                "`true` or `false`".to_string()
            } else {
                format!("one of {}", f.values.join(", "))
            },
            found: v.get_ref().type_str().to_string(),
        }),
    }
}

/// Checks that need the whole merged material: the output, conditions.
fn validate(m: &mut Material, errors: &mut Vec<MaterialError>) {
    if m.output.name.is_empty() {
        if !m.is_abstract {
            errors.push(MaterialError::Common(Mistake::Invalid {
                loc: Loc::new(m.file, 0..0),
                message: format!("material `{}` has no `output`", m.name),
                help: Some(
                    "name the node whose value is the shaded colour: `output = \"shaded\"`".into(),
                ),
            }));
        }
    } else if !m.nodes.contains_key(&m.output.name) {
        errors.push(MaterialError::Common(Mistake::Unknown {
            what: "output node",
            name: m.output.name.clone(),
            loc: m.output.loc.clone(),
            help: suggestion(&m.output.name, m.nodes.keys().map(String::as_str)),
        }));
    }
    // Every combination of feature values needs its own number in a key.
    let mut radices = Vec::with_capacity(m.features.len());
    for f in &m.features {
        radices.push(f.values.len() as u64);
        if glaze_key::FeatureRadices::space(&radices).is_none() {
            errors.push(MaterialError::Common(Mistake::Invalid {
                loc: f.loc.clone(),
                message: format!(
                    "material `{}`'s feature axes span {} combinations, past a variant key's 2^64 - 1",
                    m.name,
                    glaze_key::FeatureRadices::describe_space(
                        &m.features.iter().map(|f| f.values.len() as u64).collect::<Vec<_>>()
                    )
                ),
                help: Some(format!(
                    "{} axes fit; pin some with `[pin]` or split the material",
                    radices.len() - 1
                )),
            }));
            break;
        }
    }
    if let Ok(r) = glaze_key::FeatureRadices::new(m.features.iter().map(|f| f.values.len())) {
        m.radices = r;
    }
    let features = m.features.clone();
    for node in m.nodes.values_mut() {
        if let Some(c) = &mut node.when
            && let Err(e) = parse_condition(c, &features)
        {
            errors.push(e);
        }
    }
}

/// `rim`, `!rim`, `mode = a|b`, `mode != a`.
fn parse_condition(c: &mut Condition, features: &[Feature]) -> Result<(), MaterialError> {
    let text = c.text.trim().to_string();
    let (axis, negate, values): (&str, bool, Option<&str>) =
        if let Some((a, v)) = text.split_once("!=") {
            (a.trim(), true, Some(v.trim()))
        } else if let Some((a, v)) = text.split_once('=') {
            (a.trim(), false, Some(v.trim()))
        } else if let Some(a) = text.strip_prefix('!') {
            (a.trim(), true, None)
        } else {
            (text.as_str(), false, None)
        };
    let Some(f) = features.iter().find(|f| f.name == axis) else {
        return Err(MaterialError::Common(Mistake::Unknown {
            what: "feature",
            name: axis.to_string(),
            loc: c.loc.clone(),
            help: suggestion(axis, features.iter().map(|f| f.name.as_str())),
        }));
    };
    let mut set: Vec<usize> = match values {
        None if f.is_bool => vec![1],
        None => {
            return Err(MaterialError::Common(Mistake::Invalid {
                loc: c.loc.clone(),
                message: format!("feature `{axis}` is not a boolean"),
                help: Some(format!(
                    "compare it with a value: `{axis} = {}`",
                    f.values.join("|")
                )),
            }));
        }
        Some(vs) => {
            let mut set = Vec::new();
            for v in vs.split('|').map(str::trim) {
                match f.values.iter().position(|x| x == v) {
                    Some(i) => set.push(i),
                    None => {
                        return Err(MaterialError::Common(Mistake::Unknown {
                            what: "feature value",
                            name: v.to_string(),
                            loc: c.loc.clone(),
                            help: suggestion(v, f.values.iter().map(String::as_str)),
                        }));
                    }
                }
            }
            set
        }
    };
    if negate {
        set = (0..f.values.len()).filter(|i| !set.contains(i)).collect();
    }
    set.sort_unstable();
    set.dedup();
    c.axis = axis.to_string();
    c.holds_for = set;
    Ok(())
}
