//! Scene TOML → [`Scene`], with every check the issue lists: names against
//! the project (with "did you mean"), types and lengths, finiteness, and
//! geometry that has no defined image (zero scale, degenerate camera).

use std::collections::BTreeMap;

use glam::DVec3;
use glaze_diag::{FileId, Loc, suggestion};
use glaze_template::Library;
use serde::Deserialize;
use toml::{Spanned, Value};

use crate::antialias::{AaDoc, AaTable, antialias};
use crate::ctx::{Ctx, SceneContext};
use crate::light::light;
use crate::object::{RawObject, object};
use crate::{
    Camera, Light, MAX_SHADOWED_LIGHTS, Object, Output, Scene, SceneError, Transparency,
    TransparencyMethod, Workflow,
};

/// Largest image side a scene may ask for; the device may allow less,
/// which the runtime checks.
pub const MAX_IMAGE_SIDE: u32 = 16384;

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
            warnings: Vec::new(),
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
    let width = side(c, o, get("width"), "width");
    let height = side(c, o, get("height"), "height");
    let (encoding, encoding_params, params_of) = encoding(c, o, lib, &get, &mut ok);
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

type OutputTable = BTreeMap<Spanned<String>, Spanned<Value>>;

/// An image side: a whole number of pixels in 1..=MAX_IMAGE_SIDE.
fn side(
    c: &mut Ctx<'_>,
    o: &Spanned<OutputTable>,
    v: Option<&Spanned<Value>>,
    what: &str,
) -> Option<u32> {
    let Some(v) = v else {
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
}

/// The display encoding (`srgb` by default) and the `[output]` fields it
/// reads, each positive; also the names of those fields.
fn encoding<'t>(
    c: &mut Ctx<'_>,
    o: &Spanned<OutputTable>,
    lib: &Library,
    get: &impl Fn(&str) -> Option<&'t Spanned<Value>>,
    ok: &mut bool,
) -> (Option<String>, Vec<f64>, Vec<String>) {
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
                    *ok = false;
                }
                None => *ok = false,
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
                *ok = false;
            }
        }
    }
    (encoding, encoding_params, params_of)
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
