//! Scene TOML → [`Scene`], with every check the issue lists: names against
//! the project (with "did you mean"), types and lengths, finiteness, and
//! geometry that has no defined image (zero scale, degenerate camera).

use std::collections::BTreeMap;

use glam::{DMat4, DVec3};
use glaze_diag::{FileId, Loc, suggestion};
use glaze_material::MaterialSet;
use glaze_template::{Library, TypeRef};
use serde::Deserialize;
use toml::{Spanned, Value};

use crate::antialias::{AaDoc, AaTable, antialias};
use crate::{
    AlphaMode, Blend, Camera, Light, MAX_SHADOW_KERNEL, MAX_SHADOW_MAP, MAX_SHADOWED_LIGHTS,
    MeshKind, Object, Output, Scene, SceneError, Shadow, Transparency, TransparencyMethod,
    Workflow,
};

/// Largest image side a scene may ask for; the device may allow less,
/// which the runtime checks.
pub const MAX_IMAGE_SIDE: u32 = 16384;

/// The largest coordinate (camera, translation, light position) a scene
/// may use: f32 has 24 bits of mantissa, so at 1e8 neighbouring values
/// are 8 units apart and unit-sized geometry no longer has a shape.
pub const MAX_COORDINATE: f64 = 1e8;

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

/// A number as a message spells it: `0`, `0.25`, `1e16`, `1e-8`.
pub(crate) fn num(x: f64) -> String {
    if x == 0.0 || (1e-3..1e5).contains(&x.abs()) {
        format!("{x}")
    } else {
        format!("{x:e}")
    }
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawScene {
    /// Read field by field: an encoding brings fields of its own (`gamma`).
    output: Spanned<BTreeMap<Spanned<String>, Spanned<Value>>>,
    camera: Spanned<RawCamera>,
    #[serde(default)]
    object: Vec<Spanned<RawObject>>,
    #[serde(default)]
    light: Vec<Spanned<BTreeMap<Spanned<String>, Spanned<Value>>>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawCamera {
    position: Spanned<Value>,
    target: Spanned<Value>,
    up: Option<Spanned<Value>>,
    fov_y_degrees: Spanned<Value>,
    near: Option<Spanned<Value>>,
    far: Option<Spanned<Value>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawObject {
    mesh: Spanned<String>,
    material: Spanned<String>,
    translate: Option<Spanned<Value>>,
    rotate_degrees: Option<Spanned<Value>>,
    scale: Option<Spanned<Value>>,
    #[serde(default)]
    params: BTreeMap<Spanned<String>, Spanned<Value>>,
    #[serde(default)]
    features: BTreeMap<Spanned<String>, Spanned<Value>>,
    blend: Option<Spanned<String>>,
    alpha_mode: Option<Spanned<String>>,
}

pub(crate) struct Ctx<'a> {
    pub(crate) file: FileId,
    pub(crate) errors: &'a mut Vec<SceneError>,
    /// Bytes the parsed text has before the user's (an override wrapped
    /// in a table header).
    pub(crate) shift: usize,
}

impl Ctx<'_> {
    pub(crate) fn loc<T>(&self, s: &Spanned<T>) -> Loc {
        let r = s.span();
        Loc::new(
            self.file,
            r.start.saturating_sub(self.shift)..r.end.saturating_sub(self.shift),
        )
    }

    pub(crate) fn invalid<T>(
        &mut self,
        at: &Spanned<T>,
        message: impl Into<String>,
        help: Option<&str>,
    ) {
        let loc = self.loc(at);
        self.errors.push(SceneError::Invalid {
            loc,
            message: message.into(),
            help: help.map(str::to_string),
        });
    }

    /// `n` finite numbers (a number when n = 1, else an array of n).
    fn numbers(&mut self, v: &Spanned<Value>, n: usize, what: &str) -> Option<Vec<f64>> {
        let num = |x: &Value| match x {
            Value::Integer(i) => Some(*i as f64),
            Value::Float(f) => Some(*f),
            _ => None,
        };
        // A colour may be written in sRGB: decoded exactly, once.
        if let Some(srgb) = glaze_material::srgb::srgb_value(v.get_ref()) {
            return match glaze_material::srgb::parse(srgb) {
                Ok(vs) if vs.len() == n => Some(vs),
                Ok(vs) => {
                    self.invalid(
                        v,
                        format!(
                            "{what}: expected {n} components, the sRGB colour gives {}",
                            vs.len()
                        ),
                        None,
                    );
                    None
                }
                Err(message) => {
                    self.invalid(v, format!("{what}: {message}"), None);
                    None
                }
            };
        }
        let values: Option<Vec<f64>> = match (v.get_ref(), n) {
            (Value::Array(items), n) if n > 1 => items.iter().map(num).collect(),
            (x, 1) => num(x).map(|x| vec![x]),
            _ => None,
        };
        let expected = if n == 1 {
            "a number".to_string()
        } else {
            format!("an array of {n} numbers")
        };
        match values {
            Some(vs) if vs.len() == n => {
                if let Some(x) = vs
                    .iter()
                    .find(|x| x.is_finite() && !(**x as f32).is_finite())
                {
                    self.invalid(
                        v,
                        format!("{what}: {x:e} is outside f32's range (±{:e})", f32::MAX),
                        Some("the GPU computes in f32: this would be an infinity there"),
                    );
                    None
                } else if vs.iter().all(|x| x.is_finite()) {
                    Some(vs)
                } else {
                    self.invalid(
                        v,
                        format!("{what} must be finite"),
                        Some("NaN and infinities have no defined image"),
                    );
                    None
                }
            }
            Some(vs) => {
                self.invalid(
                    v,
                    format!("{what}: expected {expected}, found {} numbers", vs.len()),
                    None,
                );
                None
            }
            None => {
                self.invalid(
                    v,
                    format!(
                        "{what}: expected {expected}, found {}",
                        v.get_ref().type_str()
                    ),
                    None,
                );
                None
            }
        }
    }

    /// A string that must be one of `names`; otherwise an "unknown `what`"
    /// error with a suggestion (and `context` after it).
    fn choice(
        &mut self,
        v: &Spanned<Value>,
        what: &'static str,
        names: &[&str],
        context: Option<&str>,
    ) -> Option<String> {
        let shown = match v.get_ref() {
            Value::String(s) if names.contains(&s.as_str()) => return Some(s.clone()),
            Value::String(s) => s.clone(),
            x => x.type_str().to_string(),
        };
        let help = suggestion(&shown, names.iter().copied());
        let loc = self.loc(v);
        self.errors.push(SceneError::Unknown {
            what,
            name: shown,
            loc,
            help: match context {
                Some(ctx) => format!("{help} ({ctx})"),
                None => help,
            },
        });
        None
    }

    fn vec3(&mut self, v: &Spanned<Value>, what: &str) -> Option<DVec3> {
        self.numbers(v, 3, what)
            .map(|x| DVec3::new(x[0], x[1], x[2]))
    }

    /// A position: a vec3 within `MAX_COORDINATE` of the origin.
    fn point(&mut self, v: &Spanned<Value>, what: &str) -> Option<DVec3> {
        let p = self.vec3(v, what)?;
        if p.abs().max_element() > MAX_COORDINATE {
            self.invalid(
                v,
                format!("{what} is farther than {MAX_COORDINATE:e} from the origin"),
                Some("f32 cannot place geometry that far out; move the scene closer to the origin"),
            );
            return None;
        }
        Some(p)
    }

    fn scalar(&mut self, v: &Spanned<Value>, what: &str) -> Option<f64> {
        self.numbers(v, 1, what).map(|x| x[0])
    }
}

/// What a scene is checked against.
pub struct SceneContext<'a> {
    pub materials: &'a MaterialSet,
    pub library: &'a Library,
}

/// Parses and checks a scene file. All problems are reported together.
pub fn parse_scene(
    file: FileId,
    text: &str,
    cx: &SceneContext<'_>,
) -> Result<Scene, Vec<SceneError>> {
    let raw: RawScene = toml::from_str(text).map_err(|e| {
        vec![SceneError::Toml {
            loc: Loc::new(file, e.span().unwrap_or(0..0)),
            message: format!("invalid scene file: {}", e.message().trim_end()),
        }]
    })?;
    let mut errors = Vec::new();
    let mut c = Ctx {
        file,
        errors: &mut errors,
        shift: 0,
    };
    // `[output]` is read as values, which keep no spans inside a table:
    // `[output.antialias]` and `[output.transparency]` are read again with
    // a span per field.
    let sub = toml::from_str::<AaDoc>(text).ok().and_then(|d| d.output);
    let (aa, tr) = match sub {
        Some(s) => (s.antialias, s.transparency),
        None => (None, None),
    };
    let output = output(&mut c, &raw.output, cx.library, aa.as_ref(), tr.as_ref());
    let camera = camera(&mut c, &raw.camera);
    let objects: Vec<Object> = raw
        .object
        .iter()
        .filter_map(|o| object(&mut c, o, cx))
        .collect();
    let lights: Vec<Light> = raw
        .light
        .iter()
        .filter_map(|l| light(&mut c, l, cx))
        .collect();
    for o in &objects {
        check_lights(&mut c, o, &lights, cx);
    }
    if let Some(out) = &output {
        crate::transparency::check(&mut c, out, &objects);
    }
    check_configs(&mut c, &lights, cx);
    check_shadowed(&mut c, &lights);
    if errors.is_empty() {
        Ok(Scene {
            output: output.expect("checked"),
            camera: camera.expect("checked"),
            objects,
            lights,
        })
    } else {
        Err(errors)
    }
}

/// At most MAX_SHADOWED_LIGHTS lights cast shadows: the one past it is
/// named.
fn check_shadowed(c: &mut Ctx<'_>, lights: &[Light]) {
    if let Some(l) = lights
        .iter()
        .filter(|l| l.shadow.is_some())
        .nth(MAX_SHADOWED_LIGHTS)
    {
        c.errors.push(SceneError::Invalid {
            loc: l.loc.clone(),
            message: format!(
                "this is shadowed light {}; a scene has at most {MAX_SHADOWED_LIGHTS}",
                MAX_SHADOWED_LIGHTS + 1
            ),
            help: Some("each shadowed light renders its own shadow map every frame; set `shadows = \"none\"` on the lights that matter least".into()),
        });
    }
}

/// A variant holds a bounded number of light configurations (a key's
/// capacity): the light that brings one too many is named.
fn check_configs(c: &mut Ctx<'_>, lights: &[Light], cx: &SceneContext<'_>) {
    let mut seen: Vec<usize> = Vec::new();
    for l in lights {
        if seen.contains(&l.slot) {
            continue;
        }
        seen.push(l.slot);
        if seen.len() > glaze_key::MAX_LIGHT_CONFIGS {
            let names: Vec<&str> = seen
                .iter()
                .map(|s| cx.library.configs[*s].label.as_str())
                .collect();
            c.errors.push(SceneError::Invalid {
                loc: l.loc.clone(),
                message: format!(
                    "this light makes {} different light configurations; a variant holds at most {}",
                    seen.len(),
                    glaze_key::MAX_LIGHT_CONFIGS
                ),
                help: Some(format!(
                    "configurations in use: {}; give more lights the same falloff and options",
                    names.join(", ")
                )),
            });
            return;
        }
    }
}

/// The scene's lights must be ones the material takes.
fn check_lights(c: &mut Ctx<'_>, o: &Object, lights: &[Light], cx: &SceneContext<'_>) {
    let Some(m) = cx.materials.get(&o.material) else {
        return;
    };
    if let Some(kinds) = &m.lights.kinds
        && let Some(l) = lights
            .iter()
            .find(|l| !kinds.iter().any(|k| k.name == l.kind_name))
    {
        let accepted: Vec<&str> = kinds.iter().map(|k| k.name.as_str()).collect();
        c.errors.push(SceneError::Invalid {
            loc: o.material_loc.clone(),
            message: format!("material `{}` does not take {} lights", m.name, l.kind_name),
            help: Some(format!("it takes {}", accepted.join(", "))),
        });
        return;
    }
    let total = lights.len() as u32;
    if total < m.lights.min || m.lights.max.is_some_and(|x| total > x) {
        let range = match m.lights.max {
            Some(x) if x == m.lights.min => format!("exactly {x}"),
            Some(x) => format!("{}..={x}", m.lights.min),
            None => format!("at least {}", m.lights.min),
        };
        c.errors.push(SceneError::Invalid {
            loc: o.material_loc.clone(),
            message: format!(
                "material `{}` takes {range} light(s); the scene has {total}",
                m.name
            ),
            help: None,
        });
    }
}

fn output(
    c: &mut Ctx<'_>,
    o: &Spanned<BTreeMap<Spanned<String>, Spanned<Value>>>,
    lib: &Library,
    aa: Option<&Spanned<AaTable>>,
    tr: Option<&Spanned<AaTable>>,
) -> Option<Output> {
    let table = o.get_ref();
    let get = |k: &str| table.iter().find(|(n, _)| n.get_ref() == k).map(|(_, v)| v);
    let mut ok = true;
    let side = |c: &mut Ctx<'_>, what: &str| -> Option<u32> {
        let Some(v) = get(what) else {
            c.invalid(o, format!("`[output]` needs `{what}`"), None);
            return None;
        };
        match v.get_ref() {
            Value::Integer(x) if (1..=MAX_IMAGE_SIDE as i64).contains(x) => Some(*x as u32),
            Value::Integer(x) => {
                c.invalid(
                    v,
                    format!("{what} {x} is outside 1..={MAX_IMAGE_SIDE}"),
                    None,
                );
                None
            }
            other => {
                c.invalid(
                    v,
                    format!("{what}: expected an integer, found {}", other.type_str()),
                    None,
                );
                None
            }
        }
    };
    let width = side(c, "width");
    let height = side(c, "height");
    let names: Vec<&str> = lib.encodings.keys().map(String::as_str).collect();
    let encoding = match get("encoding") {
        None if lib.encodings.contains_key("srgb") => Some("srgb".to_string()),
        None => {
            c.invalid(
                o,
                "`[output]` needs an `encoding`: library.toml declares no `srgb` to default to",
                None,
            );
            None
        }
        Some(e) => c.choice(e, "encoding", &names, Some("library.toml's [encodings]")),
    };
    let params_of: Vec<String> = encoding
        .as_ref()
        .and_then(|e| lib.encodings.get(e))
        .map(|e| e.params.clone())
        .unwrap_or_default();
    let mut encoding_params = Vec::new();
    for p in &params_of {
        match get(p) {
            Some(v) => match c.scalar(v, &format!("`{p}`")) {
                Some(x) if x > 0.0 && x.is_finite() => encoding_params.push(x),
                Some(x) => {
                    c.invalid(v, format!("`{p}` = {x} must be positive"), None);
                    ok = false;
                }
                None => ok = false,
            },
            None => {
                c.invalid(
                    o,
                    format!(
                        "encoding `{}` reads `{p}` from `[output]`",
                        encoding.as_deref().unwrap_or("")
                    ),
                    Some(&format!("add `{p} = ...` (e.g. `gamma = 2.2`)")),
                );
                ok = false;
            }
        }
    }
    let workflow = match get("workflow") {
        None => Some(Workflow::Linear),
        Some(w) => match c
            .choice(w, "workflow", &["linear", "encoded"], None)?
            .as_str()
        {
            "encoded" => Some(Workflow::Encoded),
            _ => Some(Workflow::Linear),
        },
    };
    let background = match get("background") {
        None => Some(DVec3::ZERO),
        Some(b) => c.vec3(b, "background"),
    };
    let antialias = match (get("antialias"), aa) {
        (None, _) => Some(None),
        (Some(_), Some(t)) => antialias(c, t),
        (Some(a), None) => {
            c.invalid(a, "`antialias` is a table: `[output.antialias]`", None);
            None
        }
    };
    let transparency = match (get("transparency"), tr) {
        (None, _) => Some(Transparency {
            method: TransparencyMethod::Sorted,
            loc: c.loc(o),
        }),
        (Some(_), Some(t)) => crate::transparency::transparency(c, t),
        (Some(a), None) => {
            c.invalid(
                a,
                "`transparency` is a table: `[output.transparency]`",
                None,
            );
            None
        }
    };
    let mut known: Vec<&str> = vec![
        "width",
        "height",
        "encoding",
        "workflow",
        "background",
        "antialias",
        "transparency",
    ];
    known.extend(params_of.iter().map(String::as_str));
    for k in table.keys() {
        if !known.contains(&k.get_ref().as_str()) {
            let loc = c.loc(k);
            let mut all: Vec<&str> = known.clone();
            for e in lib.encodings.values() {
                all.extend(e.params.iter().map(String::as_str));
            }
            c.errors.push(SceneError::Unknown {
                what: "output field",
                name: k.get_ref().clone(),
                loc,
                help: suggestion(k.get_ref(), all),
            });
            ok = false;
        }
    }
    if !ok {
        return None;
    }
    Some(Output {
        width: width?,
        height: height?,
        encoding: encoding?,
        encoding_params,
        workflow: workflow?,
        background: background?,
        antialias: antialias?,
        transparency: transparency?,
    })
}

fn camera(c: &mut Ctx<'_>, cam: &Spanned<RawCamera>) -> Option<Camera> {
    let r = cam.get_ref();
    let position = c.point(&r.position, "camera position");
    let target = c.point(&r.target, "camera target");
    let up = match &r.up {
        Some(u) => c.vec3(u, "camera up"),
        None => Some(DVec3::Y),
    };
    let fov = c.scalar(&r.fov_y_degrees, "fov_y_degrees");
    let near = match &r.near {
        Some(n) => c.scalar(n, "near"),
        None => Some(0.1),
    };
    let far = match &r.far {
        Some(f) => c.scalar(f, "far"),
        None => Some(100.0),
    };
    let (position, target, up, fov, near, far) = (position?, target?, up?, fov?, near?, far?);
    let mut ok = true;
    if (target - position).length() < 1e-12 {
        c.invalid(
            &r.target,
            "the camera's target equals its position",
            Some("the view direction is undefined; move the target"),
        );
        ok = false;
    } else if up.length() < 1e-12
        || (target - position)
            .normalize()
            .cross(up.normalize())
            .length()
            < 1e-9
    {
        let at = r.up.as_ref().unwrap_or(&r.target);
        c.invalid(
            at,
            "the camera's up vector is zero or parallel to the view direction",
            Some("choose an up vector across the view"),
        );
        ok = false;
    }
    if !(fov > 0.0 && fov < 180.0) {
        c.invalid(
            &r.fov_y_degrees,
            format!("fov_y_degrees {fov} is outside (0, 180)"),
            None,
        );
        ok = false;
    }
    if !(near > 0.0 && far > near) {
        let at = r
            .near
            .as_ref()
            .or(r.far.as_ref())
            .unwrap_or(cam_span_value(cam));
        c.invalid(
            at,
            format!("near = {near}, far = {far}: need 0 < near < far"),
            None,
        );
        ok = false;
    }
    ok.then_some(Camera {
        position,
        target,
        up,
        fov_y_degrees: fov,
        near,
        far,
    })
}

fn cam_span_value(cam: &Spanned<RawCamera>) -> &Spanned<Value> {
    &cam.get_ref().position
}

fn object(c: &mut Ctx<'_>, o: &Spanned<RawObject>, cx: &SceneContext<'_>) -> Option<Object> {
    let r = o.get_ref();
    let mesh = match MeshKind::parse(r.mesh.get_ref()) {
        Some(m) => Some(m),
        None => {
            let loc = c.loc(&r.mesh);
            c.errors.push(SceneError::Unknown {
                what: "mesh",
                name: r.mesh.get_ref().clone(),
                loc,
                help: suggestion(r.mesh.get_ref(), MeshKind::NAMES),
            });
            None
        }
    };
    let material = match cx.materials.get(r.material.get_ref()) {
        Some(m) if !m.is_abstract => Some(m),
        Some(_) => {
            c.invalid(
                &r.material,
                format!("material `{}` is abstract", r.material.get_ref()),
                Some("use a material that extends it"),
            );
            None
        }
        None => {
            let loc = c.loc(&r.material);
            c.errors.push(SceneError::Unknown {
                what: "material",
                name: r.material.get_ref().clone(),
                loc,
                help: suggestion(
                    r.material.get_ref(),
                    cx.materials.concrete().map(|m| m.name.as_str()),
                ),
            });
            None
        }
    };
    let translate = r
        .translate
        .as_ref()
        .map_or(Some(DVec3::ZERO), |v| c.point(v, "translate"));
    let rotate = r
        .rotate_degrees
        .as_ref()
        .map_or(Some(DVec3::ZERO), |v| c.vec3(v, "rotate_degrees"));
    let scale = r
        .scale
        .as_ref()
        .map_or(Some(DVec3::ONE), |v| c.vec3(v, "scale"));
    if let (Some(s), Some(at)) = (scale, &r.scale)
        && s.abs().min_element() < 1e-12
    {
        c.invalid(
            at,
            "a scale component is zero",
            Some("a flattened object has no defined normal"),
        );
        return None;
    }

    let material = material?;
    let mut params = BTreeMap::new();
    for (k, v) in &r.params {
        match material.params.get(k.get_ref()) {
            None => {
                let loc = c.loc(k);
                c.errors.push(SceneError::Unknown {
                    what: "parameter",
                    name: k.get_ref().clone(),
                    loc,
                    help: format!(
                        "{} (parameters of `{}`)",
                        suggestion(k.get_ref(), material.params.keys().map(String::as_str)),
                        material.name
                    ),
                });
            }
            Some(p) => {
                if let Some(vals) =
                    c.numbers(v, p.ty.components(), &format!("parameter `{}`", p.name))
                {
                    let bound = vals.iter().find_map(|x| match (p.min, p.max) {
                        (Some(lo), _) if *x < lo => Some(format!("{x} is below its min {lo}")),
                        (_, Some(hi)) if *x > hi => Some(format!("{x} is above its max {hi}")),
                        _ => None,
                    });
                    if let Some(bound) = bound {
                        c.invalid(v, format!("parameter `{}`: {bound}", p.name), None);
                    } else {
                        params.insert(p.name.clone(), vals);
                    }
                }
            }
        }
    }
    let mut features: Vec<usize> = material.features.iter().map(|f| f.default).collect();
    for (i, f) in material.features.iter().enumerate() {
        if let Some((v, _)) = material.pins.get(&f.name) {
            features[i] = *v;
        }
    }
    for (k, v) in &r.features {
        let Some((i, f)) = material.feature(k.get_ref()) else {
            let loc = c.loc(k);
            c.errors.push(SceneError::Unknown {
                what: "feature",
                name: k.get_ref().clone(),
                loc,
                help: suggestion(
                    k.get_ref(),
                    material.features.iter().map(|f| f.name.as_str()),
                ),
            });
            continue;
        };
        let value = match (v.get_ref(), f.is_bool) {
            (Value::Boolean(b), true) => Some(*b as usize),
            (Value::String(s), false) => f.values.iter().position(|x| x == s),
            _ => None,
        };
        match value {
            Some(x) if material.axis_values(i).contains(&x) => features[i] = x,
            Some(_) => c.invalid(
                v,
                format!(
                    "feature `{}` is pinned by material `{}`",
                    f.name, material.name
                ),
                None,
            ),
            None => c.invalid(
                v,
                format!(
                    "feature `{}` takes {}",
                    f.name,
                    if f.is_bool {
                        "true or false".to_string()
                    } else {
                        f.values.join(", ")
                    }
                ),
                None,
            ),
        }
    }
    let choice =
        |c: &mut Ctx<'_>, field: &Option<Spanned<String>>, names: &[&str], what: &'static str| {
            match field {
                None => Some(0),
                Some(f) => match names.iter().position(|n| n == f.get_ref()) {
                    Some(i) => Some(i),
                    None => {
                        let loc = c.loc(f);
                        c.errors.push(SceneError::Unknown {
                            what,
                            name: f.get_ref().clone(),
                            loc,
                            help: suggestion(f.get_ref(), names.iter().copied()),
                        });
                        None
                    }
                },
            }
        };
    let blend = choice(c, &r.blend, &Blend::NAMES, "blend operator").map(|i| Blend::ALL[i]);
    let alpha_mode =
        choice(c, &r.alpha_mode, &AlphaMode::NAMES, "alpha mode").map(|i| AlphaMode::ALL[i]);
    let (mesh, translate, rotate, scale) = (mesh?, translate?, rotate?, scale?);
    let (blend, alpha_mode) = (blend?, alpha_mode?);
    let r = rotate * (std::f64::consts::PI / 180.0);
    // world = translate · Rz · Ry · Rx · scale
    let transform = DMat4::from_translation(translate)
        * DMat4::from_rotation_z(r.z)
        * DMat4::from_rotation_y(r.y)
        * DMat4::from_rotation_x(r.x)
        * DMat4::from_scale(scale);
    // The object's geometry, not its scale alone, must stay where f32 can
    // place it: a flat plane may be scaled by 1e30 across its thickness.
    let far = crate::Mesh::build(mesh)
        .positions
        .iter()
        .map(|p| {
            transform
                .transform_point3(DVec3::new(p[0] as f64, p[1] as f64, p[2] as f64))
                .abs()
                .max_element()
        })
        .fold(0.0f64, f64::max);
    if far.is_nan() || far > MAX_COORDINATE {
        let raw = o.get_ref();
        let at = raw.scale.as_ref().or(raw.translate.as_ref());
        let loc = at.map_or(c.loc(o), |a| c.loc(a));
        c.errors.push(SceneError::Invalid {
            loc,
            message: format!(
                "this object reaches {far:e} from the origin, farther than {MAX_COORDINATE:e}"
            ),
            help: Some(
                "f32 cannot place geometry that far out; scale it down or move it closer".into(),
            ),
        });
        return None;
    }
    Some(Object {
        mesh,
        material: material.name.clone(),
        material_index: cx
            .materials
            .concrete_index(&material.name)
            .and_then(|i| u32::try_from(i).ok())
            .unwrap_or(u32::MAX),
        material_loc: c.loc(&o.get_ref().material),
        transform,
        params,
        features,
        blend,
        blend_loc: o.get_ref().blend.as_ref().map(|b| c.loc(b)),
        alpha_mode,
        alpha_mode_loc: o.get_ref().alpha_mode.as_ref().map(|b| c.loc(b)),
        loc: c.loc(o),
    })
}

fn light(
    c: &mut Ctx<'_>,
    l: &Spanned<BTreeMap<Spanned<String>, Spanned<Value>>>,
    cx: &SceneContext<'_>,
) -> Option<Light> {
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
    let fields: Vec<(String, TypeRef)> = lib
        .item(&kind.struct_name)
        .map(|i| i.fields.clone())
        .unwrap_or_default();
    let mut values: BTreeMap<String, Vec<f64>> = BTreeMap::new();
    let mut falloff: Option<String> = None;
    let mut options: Vec<(String, String)> = Vec::new();
    let mut angles: BTreeMap<String, (f64, Loc)> = BTreeMap::new();
    let mut evaluation: Option<String> = None;
    let mut falloff_at: Option<Loc> = None;
    let mut shadow: Option<Shadow> = None;
    let mut shadow_params: BTreeMap<&str, (f64, Loc)> = BTreeMap::new();
    let mut ok = true;
    for (k, v) in table {
        let key = k.get_ref().as_str();
        if key == "type" {
            continue;
        }
        if key == "falloff" {
            falloff_at = Some(c.loc(k));
            match v.get_ref() {
                Value::String(f) if kind.falloffs.contains(f) => falloff = Some(f.clone()),
                Value::String(f) if kind.falloffs.is_empty() => {
                    c.invalid(k, format!("a {name} light has no falloff (`{f}`)"), None);
                    ok = false;
                }
                Value::String(f) => {
                    let loc = c.loc(v);
                    c.errors.push(SceneError::Unknown {
                        what: "falloff",
                        name: f.clone(),
                        loc,
                        help: suggestion(f, kind.falloffs.iter().map(String::as_str)),
                    });
                    ok = false;
                }
                _ => {
                    c.invalid(v, "`falloff` is a string", None);
                    ok = false;
                }
            }
            continue;
        }
        if key == "evaluation" && !kind.evaluations.is_empty() {
            let names: Vec<&str> = std::iter::once("representative")
                .chain(kind.evaluations.iter().map(|e| e.name.as_str()))
                .collect();
            match c.choice(v, "evaluation", &names, None) {
                Some(e) if e == "representative" => {}
                Some(e) => evaluation = Some(e),
                None => ok = false,
            }
            continue;
        }
        if key == "shadows" && kind.shadow.is_none() {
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
            c.invalid(k, format!("a {name} light casts no shadows"), Some(&help));
            ok = false;
            continue;
        }
        if key == "shadows" && kind.shadow.is_some() {
            let mut names: Vec<&str> = vec!["none"];
            names.extend(lib.shadows.keys().map(String::as_str));
            match c.choice(v, "shadow method", &names, None) {
                Some(m) if m == "none" => {}
                Some(m) => {
                    shadow = Some(Shadow {
                        filter: lib.shadows[&m].filter,
                        projection: kind
                            .shadow
                            .clone()
                            .expect("checked: the kind casts shadows"),
                        method: m,
                        map_size: 1024,
                        bias: 0.01,
                        kernel: 1,
                        light_size: match kind.shadow {
                            Some(glaze_template::Projection::Orthographic { .. }) => 2.0,
                            _ => 0.1,
                        },
                    })
                }
                None => ok = false,
            }
            continue;
        }
        let ortho = matches!(
            kind.shadow,
            Some(glaze_template::Projection::Orthographic { .. })
        );
        let shadow_key = match key {
            "shadow_map_size" | "shadow_bias" | "shadow_kernel" => kind.shadow.is_some(),
            "light_size" => kind.shadow.is_some() && !ortho,
            "light_size_degrees" => ortho,
            _ => false,
        };
        if shadow_key {
            match c.scalar(v, &format!("`{key}`")) {
                Some(x) => {
                    shadow_params.insert(
                        match key {
                            "shadow_map_size" => "shadow_map_size",
                            "shadow_bias" => "shadow_bias",
                            "shadow_kernel" => "shadow_kernel",
                            "light_size" => "light_size",
                            _ => "light_size_degrees",
                        },
                        (x, c.loc(v)),
                    );
                }
                None => ok = false,
            }
            continue;
        }
        if let Some(o) = kind.options.iter().find(|o| o.name == key) {
            let values: Vec<&str> = o.values.iter().map(|(x, _)| x.as_str()).collect();
            match c.choice(v, "value", &values, Some(&format!("values of `{key}`"))) {
                Some(s) => options.push((o.name.clone(), s)),
                None => ok = false,
            }
            continue;
        }
        // `NAME_degrees` gives the struct field `cos_NAME`.
        if let Some(stem) = key.strip_suffix("_degrees")
            && fields.iter().any(|(n, _)| *n == format!("cos_{stem}"))
        {
            if let Some(x) = c.scalar(v, &format!("`{key}`")) {
                if !(0.0..180.0).contains(&x) {
                    c.invalid(v, format!("`{key}` = {x} is outside [0, 180)"), None);
                    ok = false;
                } else {
                    angles.insert(stem.to_string(), (x, c.loc(v)));
                }
            } else {
                ok = false;
            }
            continue;
        }
        let Some((_, fty)) = fields
            .iter()
            .find(|(n, _)| n == key && !n.starts_with("cos_"))
        else {
            let loc = c.loc(k);
            let mut names: Vec<String> = fields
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
                names.push(
                    if ortho {
                        "light_size_degrees"
                    } else {
                        "light_size"
                    }
                    .into(),
                );
            }
            c.errors.push(SceneError::Unknown {
                what: "light field",
                name: key.into(),
                loc,
                help: format!(
                    "{} (fields of a {name} light)",
                    suggestion(key, names.iter().map(String::as_str))
                ),
            });
            ok = false;
            continue;
        };
        let n = fty.float_components().unwrap_or(1);
        match c.numbers(v, n, &format!("`{key}`")) {
            Some(x) => {
                let is_dir = key == "direction";
                if is_dir && x.iter().map(|a| a * a).sum::<f64>() < 1e-24 {
                    c.invalid(
                        v,
                        "the light's direction has zero length",
                        Some("a directional or spot light needs the way its light travels"),
                    );
                    ok = false;
                } else if matches!(key, "r0" | "epsilon" | "r_min" | "r_max") && x[0] <= 0.0 {
                    c.invalid(v, format!("`{key}` must be positive"), None);
                    ok = false;
                } else if key == "color" && x.iter().any(|a| *a < 0.0) {
                    c.invalid(v, "a light's colour is not negative", None);
                    ok = false;
                } else if let Some((_, lo, hi)) = LIGHT_LIMITS
                    .iter()
                    .find(|(k, _, _)| *k == key)
                    .filter(|(_, lo, hi)| x.iter().any(|a| *a < *lo || *a > *hi))
                {
                    c.invalid(
                        v,
                        format!("`{key}` is outside [{}, {}]", num(*lo), num(*hi)),
                        Some("the range keeps every light term finite in f32 (docs/numerics.md)"),
                    );
                    ok = false;
                } else if n == 3
                    && key != "color"
                    && key != "direction"
                    && x.iter().any(|a| a.abs() > MAX_COORDINATE)
                {
                    c.invalid(
                        v,
                        format!("`{key}` is farther than {MAX_COORDINATE:e} from the origin"),
                        Some("f32 cannot place geometry that far out; move the scene closer to the origin"),
                    );
                    ok = false;
                } else {
                    values.insert(key.into(), x);
                }
            }
            None => ok = false,
        }
    }
    // The falloff's parameters (after r) must be given; r0 defaults to 1,
    // the colour to white; parameters no falloff reads stay 0.
    // A closed-form evaluation integrates the inverse-square law itself.
    let closed = evaluation
        .as_ref()
        .and_then(|e| kind.evaluations.iter().find(|x| &x.name == e))
        .is_some_and(|e| matches!(e.method, glaze_template::Method::Vector { .. }));
    if closed && let (Some(at), Some(f)) = (&falloff_at, &falloff) {
        c.errors.push(SceneError::Invalid {
            loc: at.clone(),
            message: format!(
                "evaluation `{}` is a closed form of the inverse-square law; it takes no falloff (`{f}`)",
                evaluation.as_deref().unwrap_or("")
            ),
            help: Some("remove `falloff`, or choose a sampled evaluation".into()),
        });
        ok = false;
    }
    let chosen = if closed {
        None
    } else {
        falloff.clone().or_else(|| kind.falloffs.first().cloned())
    };
    let needs: Vec<String> = chosen
        .as_ref()
        .and_then(|f| lib.falloffs.get(f))
        .and_then(|f| lib.function(&f.function))
        .map(|(_, sig)| sig.params.iter().skip(1).map(|p| p.name.clone()).collect())
        .unwrap_or_default();
    values.entry("color".into()).or_insert(vec![1.0, 1.0, 1.0]);
    if fields.iter().any(|(n, _)| n == "r0") {
        values.entry("r0".into()).or_insert(vec![1.0]);
    }
    for need in &needs {
        if ok && !values.contains_key(need) {
            c.invalid(
                l,
                format!(
                    "falloff `{}` needs `{need}`",
                    chosen.as_deref().unwrap_or("")
                ),
                None,
            );
            ok = false;
        }
    }
    if let (Some(lo), Some(hi)) = (values.get("r_min"), values.get("r_max"))
        && lo[0] > hi[0]
    {
        c.invalid(
            l,
            format!("r_min = {} is above r_max = {}", lo[0], hi[0]),
            None,
        );
        ok = false;
    }
    // Cone angles: umbra (outer) required, penumbra (inner) defaults to
    // the umbra (a hard edge) and may not exceed it.
    let umbra = angles.get("umbra").map(|(a, _)| *a);
    if fields.iter().any(|(n, _)| n == "cos_umbra") {
        match umbra {
            None if ok => {
                c.invalid(l, format!("a {name} light needs `umbra_degrees`"), None);
                ok = false;
            }
            Some(u) => {
                let p = angles.get("penumbra").map_or(u, |(a, _)| *a);
                if p > u {
                    let at = angles["penumbra"].1.clone();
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
                    ok = false;
                }
                values.insert("cos_umbra".into(), vec![u.to_radians().cos()]);
                values.insert("cos_penumbra".into(), vec![p.to_radians().cos()]);
            }
            None => {}
        }
    }
    for (f, _) in &fields {
        if ok && !values.contains_key(f) {
            let optional = matches!(f.as_str(), "epsilon" | "r_min" | "r_max");
            if optional {
                values.insert(f.clone(), vec![0.0]);
            } else {
                c.invalid(l, format!("a {name} light needs `{f}`"), None);
                ok = false;
            }
        }
    }
    // Options not given take their defaults, so a light says all it uses.
    for o in &kind.options {
        if !options.iter().any(|(n, _)| *n == o.name) {
            options.push((o.name.clone(), o.values[0].0.clone()));
        }
    }
    let opts: Vec<(&str, &str)> = options
        .iter()
        .map(|(a, b)| (a.as_str(), b.as_str()))
        .collect();
    // Shadow parameters: only with `shadows`, each within its range.
    for (name, (x, at)) in &shadow_params {
        let Some(sh) = shadow.as_mut() else {
            c.errors.push(SceneError::Invalid {
                loc: at.clone(),
                message: format!("`{name}` without `shadows`"),
                help: Some("add `shadows = \"hard\"`, `\"pcf\"` or `\"pcss\"` to the light".into()),
            });
            ok = false;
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
            ok = false;
            continue;
        }
        match *name {
            "shadow_map_size" => sh.map_size = *x as u32,
            "shadow_kernel" => sh.kernel = *x as u32,
            "shadow_bias" => sh.bias = *x,
            _ => sh.light_size = *x,
        }
    }
    let slot = lib.config_shadowed(
        kind_index,
        falloff.as_deref(),
        &opts,
        evaluation.as_deref(),
        shadow.as_ref().map(|s| s.method.as_str()),
    )?;
    let samples = evaluation
        .as_ref()
        .and_then(|e| kind.evaluations.iter().find(|x| &x.name == e))
        .map(|e| e.samples())
        .filter(|&n| n > 0);
    ok.then(|| Light {
        kind: kind_index,
        slot,
        kind_name: name.clone(),
        falloff: chosen,
        options,
        evaluation,
        samples,
        shadow,
        values,
        loc: c.loc(l),
    })
}
