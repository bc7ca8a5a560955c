//! One `[[light]]` of a scene: its kind by `type`, then each key read as
//! what the kind makes of it — its falloff, evaluation, shadow method and
//! shadow parameters, an option, a cone angle in degrees, or a field of
//! the kind's struct (checked against the ranges that keep every light
//! term finite) — and then the defaults and the fields the choices need.

use std::collections::BTreeMap;

use glaze_diag::{Loc, suggestion};
use glaze_template::{Library, LightKind, Projection, TypeRef};
use toml::{Spanned, Value};

use crate::ctx::{Ctx, MAX_COORDINATE, SceneContext, num};
use crate::{Light, MAX_SHADOW_KERNEL, MAX_SHADOW_MAP, SceneError, Shadow};

/// Ranges of the light quantities, chosen so that no light's term can
/// overflow f32 even summed over the most lights a variant draws
/// (docs/numerics.md): a colour channel of at most 1e16 times a falloff of
/// at most (1e4 / 1e-4)² = 1e16 is 1e32, and 262,140 of those stay below
/// f32's 3.4e38.
pub const LIGHT_LIMITS: &[(&str, f64, f64)] = &[
    ("color", 0.0, 1e16),
    ("r0", 1e-8, 1e4),
    ("epsilon", 1e-8, 1e8),
    ("r_min", 1e-4, MAX_COORDINATE),
    ("r_max", 1e-8, MAX_COORDINATE),
];

type Table = BTreeMap<Spanned<String>, Spanned<Value>>;

/// A light's keys as they are read.
struct Reading<'a> {
    lib: &'a Library,
    kind: &'a LightKind,
    /// The light's `type`.
    name: &'a str,
    /// The kind's struct fields.
    fields: Vec<(String, TypeRef)>,
    values: BTreeMap<String, Vec<f64>>,
    falloff: Option<String>,
    falloff_at: Option<Loc>,
    options: Vec<(String, String)>,
    /// `NAME_degrees`: the angle and where it was given.
    angles: BTreeMap<String, (f64, Loc)>,
    evaluation: Option<String>,
    shadow: Option<Shadow>,
    shadow_params: BTreeMap<&'static str, (f64, Loc)>,
    ok: bool,
}

/// Parses one `[[light]]` table (errors into `c`).
pub(crate) fn light(c: &mut Ctx<'_>, l: &Spanned<Table>, cx: &SceneContext<'_>) -> Option<Light> {
    let table = l.get_ref();
    let lib = cx.library;
    let Some((_, ty)) = table.iter().find(|(k, _)| k.get_ref() == "type") else {
        let kinds: Vec<&str> = lib.lights.iter().map(|k| k.name.as_str()).collect();
        c.invalid(
            l,
            "a light needs a `type`",
            Some(&format!("one of {}", kinds.join(", "))),
        );
        return None;
    };
    let Value::String(name) = ty.get_ref() else {
        c.invalid(ty, "`type` is a string", None);
        return None;
    };
    let Some((kind_index, kind)) = lib.light(name) else {
        let loc = c.loc(ty);
        c.errors.push(SceneError::Unknown {
            what: "light type",
            name: name.clone(),
            loc,
            help: suggestion(name, lib.lights.iter().map(|k| k.name.as_str())),
        });
        return None;
    };
    let mut r = Reading {
        lib,
        kind,
        name,
        fields: lib
            .item(&kind.struct_name)
            .map(|i| i.fields.clone())
            .unwrap_or_default(),
        values: BTreeMap::new(),
        falloff: None,
        falloff_at: None,
        options: Vec::new(),
        angles: BTreeMap::new(),
        evaluation: None,
        shadow: None,
        shadow_params: BTreeMap::new(),
        ok: true,
    };
    for (k, v) in table {
        r.key(c, k, v);
    }
    let chosen = r.falloff_chosen(c);
    r.required(c, l, chosen.as_deref());
    r.shadow_parameters(c);
    // Options not given take their defaults, so a light says all it uses.
    for o in &kind.options {
        if !r.options.iter().any(|(n, _)| *n == o.name) {
            r.options.push((o.name.clone(), o.values[0].0.clone()));
        }
    }
    let opts: Vec<(&str, &str)> = r
        .options
        .iter()
        .map(|(a, b)| (a.as_str(), b.as_str()))
        .collect();
    let slot = lib.config_shadowed(
        kind_index,
        r.falloff.as_deref(),
        &opts,
        r.evaluation.as_deref(),
        r.shadow.as_ref().map(|s| s.method.as_str()),
    )?;
    let samples = r
        .evaluation
        .as_ref()
        .and_then(|e| kind.evaluations.iter().find(|x| &x.name == e))
        .map(|e| e.samples())
        .filter(|&n| n > 0);
    r.ok.then(|| Light {
        kind: kind_index,
        slot,
        kind_name: name.clone(),
        falloff: chosen,
        options: r.options,
        evaluation: r.evaluation,
        samples,
        shadow: r.shadow,
        values: r.values,
        loc: c.loc(l),
    })
}

impl Reading<'_> {
    fn orthographic(&self) -> bool {
        matches!(self.kind.shadow, Some(Projection::Orthographic { .. }))
    }

    /// One key of the table, as the kind reads it.
    fn key(&mut self, c: &mut Ctx<'_>, k: &Spanned<String>, v: &Spanned<Value>) {
        let key = k.get_ref().as_str();
        let kind = self.kind;
        match key {
            "type" => {}
            "falloff" => self.falloff(c, k, v),
            "evaluation" if !kind.evaluations.is_empty() => self.evaluation(c, v),
            "shadows" => self.shadows(c, k, v),
            _ if self.shadow_key(key) => match c.scalar(v, &format!("`{key}`")) {
                Some(x) => {
                    let name = SHADOW_KEYS
                        .iter()
                        .find(|n| **n == key)
                        .expect("a shadow key");
                    self.shadow_params.insert(name, (x, c.loc(v)));
                }
                None => self.ok = false,
            },
            _ => {
                if let Some(o) = kind.options.iter().find(|o| o.name == key) {
                    let values: Vec<&str> = o.values.iter().map(|(x, _)| x.as_str()).collect();
                    match c.choice(v, "value", &values, Some(&format!("values of `{key}`"))) {
                        Some(s) => self.options.push((o.name.clone(), s)),
                        None => self.ok = false,
                    }
                } else if let Some(stem) = key.strip_suffix("_degrees")
                    && self.fields.iter().any(|(n, _)| *n == format!("cos_{stem}"))
                {
                    self.angle(c, key, stem, v);
                } else {
                    self.field(c, k, v);
                }
            }
        }
    }

    fn falloff(&mut self, c: &mut Ctx<'_>, k: &Spanned<String>, v: &Spanned<Value>) {
        let kind = self.kind;
        self.falloff_at = Some(c.loc(k));
        match v.get_ref() {
            Value::String(f) if kind.falloffs.contains(f) => self.falloff = Some(f.clone()),
            Value::String(f) if kind.falloffs.is_empty() => {
                c.invalid(
                    k,
                    format!("a {} light has no falloff (`{f}`)", self.name),
                    None,
                );
                self.ok = false;
            }
            Value::String(f) => {
                let loc = c.loc(v);
                c.errors.push(SceneError::Unknown {
                    what: "falloff",
                    name: f.clone(),
                    loc,
                    help: suggestion(f, kind.falloffs.iter().map(String::as_str)),
                });
                self.ok = false;
            }
            _ => {
                c.invalid(v, "`falloff` is a string", None);
                self.ok = false;
            }
        }
    }

    fn evaluation(&mut self, c: &mut Ctx<'_>, v: &Spanned<Value>) {
        let names: Vec<&str> = std::iter::once("representative")
            .chain(self.kind.evaluations.iter().map(|e| e.name.as_str()))
            .collect();
        match c.choice(v, "evaluation", &names, None) {
            Some(e) if e == "representative" => {}
            Some(e) => self.evaluation = Some(e),
            None => self.ok = false,
        }
    }

    /// `shadows = METHOD`: the method's filter and the kind's projection,
    /// with the default map size, bias, kernel and light size.
    fn shadows(&mut self, c: &mut Ctx<'_>, k: &Spanned<String>, v: &Spanned<Value>) {
        let (lib, kind) = (self.lib, self.kind);
        let Some(projection) = &kind.shadow else {
            let casting: Vec<&str> = lib
                .lights
                .iter()
                .filter(|k| k.shadow.is_some())
                .map(|k| k.name.as_str())
                .collect();
            let help = format!(
                "library.toml gives shadows to the kinds with a `shadow` projection ({})",
                casting.join(", ")
            );
            c.invalid(
                k,
                format!("a {} light casts no shadows", self.name),
                Some(&help),
            );
            self.ok = false;
            return;
        };
        let mut names: Vec<&str> = vec!["none"];
        names.extend(lib.shadows.keys().map(String::as_str));
        match c.choice(v, "shadow method", &names, None) {
            Some(m) if m == "none" => {}
            Some(m) => {
                self.shadow = Some(Shadow {
                    filter: lib.shadows[&m].filter,
                    projection: projection.clone(),
                    method: m,
                    map_size: 1024,
                    bias: 0.01,
                    kernel: 1,
                    light_size: if self.orthographic() { 2.0 } else { 0.1 },
                })
            }
            None => self.ok = false,
        }
    }

    /// Whether `key` is a shadow parameter of this kind: a directional
    /// (orthographic) light's size is an angle, the others' a length.
    fn shadow_key(&self, key: &str) -> bool {
        let casts = self.kind.shadow.is_some();
        match key {
            "shadow_map_size" | "shadow_bias" | "shadow_kernel" => casts,
            "light_size" => casts && !self.orthographic(),
            "light_size_degrees" => self.orthographic(),
            _ => false,
        }
    }

    /// `NAME_degrees`, in [0, 180): the struct field `cos_NAME`.
    fn angle(&mut self, c: &mut Ctx<'_>, key: &str, stem: &str, v: &Spanned<Value>) {
        match c.scalar(v, &format!("`{key}`")) {
            Some(x) if !(0.0..180.0).contains(&x) => {
                c.invalid(v, format!("`{key}` = {x} is outside [0, 180)"), None);
                self.ok = false;
            }
            Some(x) => {
                self.angles.insert(stem.to_string(), (x, c.loc(v)));
            }
            None => self.ok = false,
        }
    }

    /// A field of the kind's struct, checked: a direction of nonzero
    /// length, positive distances, a non-negative colour, the ranges of
    /// `LIGHT_LIMITS`, positions f32 can place.
    fn field(&mut self, c: &mut Ctx<'_>, k: &Spanned<String>, v: &Spanned<Value>) {
        let key = k.get_ref().as_str();
        let Some((_, fty)) = self
            .fields
            .iter()
            .find(|(n, _)| n == key && !n.starts_with("cos_"))
        else {
            self.unknown_field(c, k);
            return;
        };
        let n = fty.float_components().unwrap_or(1);
        let Some(x) = c.numbers(v, n, &format!("`{key}`")) else {
            self.ok = false;
            return;
        };
        let problem: Option<(String, Option<&str>)> = if key == "direction"
            && x.iter().map(|a| a * a).sum::<f64>() < 1e-24
        {
            Some((
                "the light's direction has zero length".into(),
                Some("a directional or spot light needs the way its light travels"),
            ))
        } else if matches!(key, "r0" | "epsilon" | "r_min" | "r_max") && x[0] <= 0.0 {
            Some((format!("`{key}` must be positive"), None))
        } else if key == "color" && x.iter().any(|a| *a < 0.0) {
            Some(("a light's colour is not negative".into(), None))
        } else if let Some((_, lo, hi)) = LIGHT_LIMITS
            .iter()
            .find(|(k, _, _)| *k == key)
            .filter(|(_, lo, hi)| x.iter().any(|a| *a < *lo || *a > *hi))
        {
            Some((
                format!("`{key}` is outside [{}, {}]", num(*lo), num(*hi)),
                Some("the range keeps every light term finite in f32 (docs/numerics.md)"),
            ))
        } else if n == 3
            && key != "color"
            && key != "direction"
            && x.iter().any(|a| a.abs() > MAX_COORDINATE)
        {
            Some((
                format!("`{key}` is farther than {MAX_COORDINATE:e} from the origin"),
                Some("f32 cannot place geometry that far out; move the scene closer to the origin"),
            ))
        } else {
            None
        };
        match problem {
            Some((message, help)) => {
                c.invalid(v, message, help);
                self.ok = false;
            }
            None => {
                self.values.insert(key.into(), x);
            }
        }
    }

    /// A key the kind has no use for, with every key it does have.
    fn unknown_field(&mut self, c: &mut Ctx<'_>, k: &Spanned<String>) {
        let kind = self.kind;
        let key = k.get_ref().as_str();
        let mut names: Vec<String> = self
            .fields
            .iter()
            .map(|(n, _)| match n.strip_prefix("cos_") {
                Some(stem) => format!("{stem}_degrees"),
                None => n.clone(),
            })
            .collect();
        names.push("type".into());
        if !kind.falloffs.is_empty() {
            names.push("falloff".into());
        }
        names.extend(kind.options.iter().map(|o| o.name.clone()));
        if !kind.evaluations.is_empty() {
            names.push("evaluation".into());
        }
        if kind.shadow.is_some() {
            for n in ["shadows", "shadow_map_size", "shadow_bias", "shadow_kernel"] {
                names.push(n.into());
            }
            let size = if self.orthographic() {
                "light_size_degrees"
            } else {
                "light_size"
            };
            names.push(size.into());
        }
        let loc = c.loc(k);
        c.errors.push(SceneError::Unknown {
            what: "light field",
            name: key.into(),
            loc,
            help: format!(
                "{} (fields of a {} light)",
                suggestion(key, names.iter().map(String::as_str)),
                self.name
            ),
        });
        self.ok = false;
    }

    /// The falloff the light uses: none for a closed-form evaluation
    /// (which integrates the inverse-square law itself, so a falloff given
    /// with one is an error), else the one given or the kind's first.
    fn falloff_chosen(&mut self, c: &mut Ctx<'_>) -> Option<String> {
        let kind = self.kind;
        let closed = self
            .evaluation
            .as_ref()
            .and_then(|e| kind.evaluations.iter().find(|x| &x.name == e))
            .is_some_and(|e| matches!(e.method, glaze_template::Method::Vector { .. }));
        if closed && let (Some(at), Some(f)) = (&self.falloff_at, &self.falloff) {
            c.errors.push(SceneError::Invalid {
                loc: at.clone(),
                message: format!(
                    "evaluation `{}` is a closed form of the inverse-square law; it takes no falloff (`{f}`)",
                    self.evaluation.as_deref().unwrap_or("")
                ),
                help: Some("remove `falloff`, or choose a sampled evaluation".into()),
            });
            self.ok = false;
        }
        if closed {
            None
        } else {
            self.falloff
                .clone()
                .or_else(|| kind.falloffs.first().cloned())
        }
    }

    /// Defaults (a white colour, r0 = 1, 0 for the parameters no falloff
    /// reads) and what the choices need: the chosen falloff's parameters,
    /// r_min ≤ r_max, a cone's umbra (the penumbra defaults to it, a hard
    /// edge, and may not exceed it), every other field of the struct.
    fn required(&mut self, c: &mut Ctx<'_>, l: &Spanned<Table>, chosen: Option<&str>) {
        let lib = self.lib;
        let name = self.name;
        let needs: Vec<String> = chosen
            .and_then(|f| lib.falloffs.get(f))
            .and_then(|f| lib.function(&f.function))
            .map(|(_, sig)| sig.params.iter().skip(1).map(|p| p.name.clone()).collect())
            .unwrap_or_default();
        // Defaults of the fields every kind may have (the same an engine's
        // light blocks start at); `color` even where a kind's struct has
        // none, as the reference reads it.
        for (field, value) in glaze_template::LIGHT_FIELD_DEFAULTS {
            let declared = self.fields.iter().any(|(n, _)| n == field);
            if *field == "color" || (declared && matches!(*field, "r0")) {
                self.values
                    .entry(field.to_string())
                    .or_insert(value.to_vec());
            }
        }
        for need in &needs {
            if self.ok && !self.values.contains_key(need) {
                c.invalid(
                    l,
                    format!("falloff `{}` needs `{need}`", chosen.unwrap_or("")),
                    None,
                );
                self.ok = false;
            }
        }
        if let (Some(lo), Some(hi)) = (self.values.get("r_min"), self.values.get("r_max"))
            && lo[0] > hi[0]
        {
            c.invalid(
                l,
                format!("r_min = {} is above r_max = {}", lo[0], hi[0]),
                None,
            );
            self.ok = false;
        }
        self.cone(c, l);
        for (f, _) in &self.fields {
            if self.ok && !self.values.contains_key(f) {
                if let Some((_, v)) = glaze_template::LIGHT_FIELD_DEFAULTS
                    .iter()
                    .find(|(d, _)| *d == f.as_str())
                {
                    self.values.insert(f.clone(), v.to_vec());
                } else {
                    c.invalid(l, format!("a {name} light needs `{f}`"), None);
                    self.ok = false;
                }
            }
        }
    }

    /// Cone angles: the umbra (outer) is required, the penumbra (inner)
    /// defaults to the umbra and may not exceed it; both become cosines.
    fn cone(&mut self, c: &mut Ctx<'_>, l: &Spanned<Table>) {
        if !self.fields.iter().any(|(n, _)| n == "cos_umbra") {
            return;
        }
        match self.angles.get("umbra").map(|(a, _)| *a) {
            None if self.ok => {
                c.invalid(
                    l,
                    format!("a {} light needs `umbra_degrees`", self.name),
                    None,
                );
                self.ok = false;
            }
            Some(u) => {
                let p = self.angles.get("penumbra").map_or(u, |(a, _)| *a);
                if p > u {
                    let at = self.angles["penumbra"].1.clone();
                    c.errors.push(SceneError::Invalid {
                        loc: at,
                        message: format!(
                            "penumbra_degrees = {p} is wider than umbra_degrees = {u}"
                        ),
                        help: Some(
                            "the penumbra (full light) lies inside the umbra (no light beyond)"
                                .into(),
                        ),
                    });
                    self.ok = false;
                }
                self.values
                    .insert("cos_umbra".into(), vec![u.to_radians().cos()]);
                self.values
                    .insert("cos_penumbra".into(), vec![p.to_radians().cos()]);
            }
            None => {}
        }
    }

    /// Shadow parameters: only with `shadows`, each within its range.
    fn shadow_parameters(&mut self, c: &mut Ctx<'_>) {
        for (name, (x, at)) in &self.shadow_params {
            let Some(sh) = self.shadow.as_mut() else {
                c.errors.push(SceneError::Invalid {
                    loc: at.clone(),
                    message: format!("`{name}` without `shadows`"),
                    help: Some(
                        "add `shadows = \"hard\"`, `\"pcf\"` or `\"pcss\"` to the light".into(),
                    ),
                });
                self.ok = false;
                continue;
            };
            let whole = x.fract() == 0.0;
            let problem = match *name {
                "shadow_map_size" if !(whole && (1.0..=MAX_SHADOW_MAP as f64).contains(x)) => {
                    Some(format!("a whole number of texels in 1..={MAX_SHADOW_MAP}"))
                }
                "shadow_kernel" if !(whole && (0.0..=MAX_SHADOW_KERNEL as f64).contains(x)) => {
                    Some(format!("a whole number in 0..={MAX_SHADOW_KERNEL}"))
                }
                "shadow_bias" if !(0.0..=1e3).contains(x) => {
                    Some("at least 0 (and at most 1000)".into())
                }
                "light_size" if !(0.0..=1e3).contains(x) => {
                    Some("at least 0 (and at most 1000)".into())
                }
                "light_size_degrees" if !(0.0..90.0).contains(x) => Some("in [0, 90)".into()),
                _ => None,
            };
            if let Some(p) = problem {
                c.errors.push(SceneError::Invalid {
                    loc: at.clone(),
                    message: format!("`{name}` = {x} is out of range: it is {p}"),
                    help: None,
                });
                self.ok = false;
                continue;
            }
            match *name {
                "shadow_map_size" => sh.map_size = *x as u32,
                "shadow_kernel" => sh.kernel = *x as u32,
                "shadow_bias" => sh.bias = *x,
                _ => sh.light_size = *x,
            }
        }
    }
}

/// The shadow parameters a light may set (`shadow_key` says which a kind
/// takes).
const SHADOW_KEYS: [&str; 5] = [
    "shadow_map_size",
    "shadow_bias",
    "shadow_kernel",
    "light_size",
    "light_size_degrees",
];
