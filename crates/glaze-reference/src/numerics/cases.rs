//! The hard cases of `glaze check --numerics`: what each changes from the
//! lit base, the light's keys by the library's field names, and each case
//! as a scene file's text.

use glam::DVec3;
use glaze_template::LightConfig;

/// A case: what it changes from the lit base.
#[derive(Clone, Debug)]
pub(super) struct Case {
    pub(super) name: String,
    /// The light's placement: where a point light is, relative to the
    /// shaded point at the origin (normal +y).
    pub(super) place: DVec3,
    /// Light keys to set (TOML values), replacing the base's.
    pub(super) light: Vec<(String, String)>,
    pub(super) eye: DVec3,
    pub(super) normal: DVec3,
    pub(super) params: Vec<(String, Vec<f64>)>,
}

const BASE_PLACE: DVec3 = DVec3::new(0.3, 1.0, 0.2);
const BASE_EYE: DVec3 = DVec3::new(0.5, 2.0, 1.0);
const UP: DVec3 = DVec3::Y;

fn base() -> Case {
    Case {
        name: "lit".into(),
        place: BASE_PLACE,
        light: Vec::new(),
        eye: BASE_EYE,
        normal: UP,
        params: Vec::new(),
    }
}

fn vec3(v: DVec3) -> String {
    format!("[{:?}, {:?}, {:?}]", v.x, v.y, v.z)
}

/// Two unit vectors perpendicular to `d` and to each other.
fn perpendiculars(d: DVec3) -> (DVec3, DVec3) {
    let a = if d.x.abs() < 0.9 { DVec3::X } else { DVec3::Z };
    let u = d.cross(a).normalize_or_zero();
    (u, d.cross(u).normalize_or_zero())
}

/// A light's keys for `case` under configuration `c` of `kind`'s struct
/// `fields`. Geometry by the library's field names: `direction` and
/// `normal` point from the light at the shaded point, `end` is a 0.5-long
/// segment from the placement, `half_u`/`half_v` are 0.2 half-edges
/// across the way to the point, every other vec3 is the placement.
pub(super) fn light_keys(
    c: &LightConfig,
    kind: &str,
    fields: &[(String, glaze_template::TypeRef)],
    options: &[(String, String)],
    case: &Case,
) -> Vec<(String, String)> {
    let mut keys: Vec<(String, String)> = vec![("type".into(), format!("{kind:?}"))];
    if let Some(f) = &c.falloff {
        keys.push(("falloff".into(), format!("{f:?}")));
    }
    for (o, v) in options {
        keys.push((o.clone(), format!("{v:?}")));
    }
    if let Some(e) = &c.evaluation {
        keys.push(("evaluation".into(), format!("{e:?}")));
    }
    let p = case.place;
    let towards = if p.length_squared() > 0.0 {
        -p.normalize()
    } else {
        -UP
    };
    let (u, w) = perpendiculars(towards);
    for (name, ty) in fields {
        let value = match (name.as_str(), ty) {
            ("color", _) => vec3(DVec3::new(0.9, 0.8, 0.7)),
            (_, glaze_template::TypeRef::VecF(3)) => match name.as_str() {
                "direction" | "normal" => vec3(towards),
                "end" => vec3(p + 0.5 * u),
                "half_u" => vec3(0.2 * u),
                "half_v" => vec3(0.2 * w),
                _ => vec3(p),
            },
            ("r0", _) => "1.0".into(),
            ("epsilon" | "r_min", _) => "0.01".into(),
            ("r_max", _) => "10.0".into(),
            ("radius", _) => "0.1".into(),
            ("cos_umbra", _) => {
                keys.push(("umbra_degrees".into(), "30.0".into()));
                continue;
            }
            ("cos_penumbra", _) => {
                keys.push(("penumbra_degrees".into(), "20.0".into()));
                continue;
            }
            (_, glaze_template::TypeRef::F32) => "0.5".into(),
            _ => continue,
        };
        keys.push((name.clone(), value));
    }
    for (k, v) in &case.light {
        match keys.iter_mut().find(|(n, _)| n == k) {
            Some(slot) => slot.1 = v.clone(),
            None => keys.push((k.clone(), v.clone())),
        }
    }
    keys
}

/// The hard cases of a light whose struct has `fields`.
pub(super) fn cases(fields: &[(String, glaze_template::TypeRef)], has_light: bool) -> Vec<Case> {
    let has = |n: &str| fields.iter().any(|(f, _)| f == n);
    let mut out = vec![base()];
    let mut with = |name: &str, f: &dyn Fn(&mut Case)| {
        let mut c = base();
        c.name = name.into();
        f(&mut c);
        out.push(c);
    };
    if has_light {
        with("light on the shaded point (r = 0)", &|c| {
            c.place = DVec3::ZERO
        });
        with("light 1e-6 from the point", &|c| {
            c.place = 1e-6 * BASE_PLACE.normalize()
        });
        with("light 1e6 away", &|c| {
            c.place = 1e6 * BASE_PLACE.normalize()
        });
        with("grazing light (in the tangent plane)", &|c| {
            c.place = DVec3::X
        });
        with("light behind the surface", &|c| {
            c.place = DVec3::new(0.3, -1.0, 0.2)
        });
        for (what, v) in [("huge", 1e16), ("tiny", 1e-30), ("zero", 0.0)] {
            with(&format!("{what} intensity (color {v:e})"), &|c| {
                c.light.push(("color".into(), vec3(DVec3::splat(v))))
            });
        }
        with("huge intensity at r = 1e-6", &|c| {
            c.place = 1e-6 * BASE_PLACE.normalize();
            c.light.push(("color".into(), vec3(DVec3::splat(1e16))));
        });
        for (field, lo, hi) in glaze_scene::LIGHT_LIMITS {
            if *field == "color" || !has(field) {
                continue;
            }
            for v in [*lo, *hi] {
                with(&format!("{field} = {v:e}"), &|c| {
                    c.light.push((field.to_string(), format!("{v:?}")));
                    // Keep r_min ≤ r_max, which the scene requires.
                    if *field == "r_min" {
                        c.light.push(("r_max".into(), format!("{:?}", v.max(10.0))));
                    }
                    if *field == "r_max" {
                        c.light.push(("r_min".into(), format!("{:?}", v.min(0.01))));
                    }
                });
            }
        }
        if has("radius") {
            for v in [0.0, 1e-6, 100.0] {
                with(&format!("radius = {v:e}"), &|c| {
                    c.light.push(("radius".into(), format!("{v:?}")))
                });
            }
        }
        if has("end") {
            with("zero-length segment (end = start)", &|c| {
                c.light.push(("end".into(), vec3(c.place)))
            });
        }
        if has("half_u") {
            with("zero-size rectangle", &|c| {
                c.light.push(("half_u".into(), vec3(DVec3::ZERO)));
                c.light.push(("half_v".into(), vec3(DVec3::ZERO)));
            });
        }
        if has("cos_umbra") {
            for (what, u, p) in [
                ("degenerate cone (penumbra = umbra)", 30.0, 30.0),
                ("thin band (penumbra = umbra − 1e-5°)", 30.0, 30.0 - 1e-5),
                ("tiny cone (umbra 1e-3°)", 1e-3, 1e-3),
                ("wide cone (umbra 179.9°)", 179.9, 179.9),
            ] {
                with(what, &|c| {
                    c.light.push(("umbra_degrees".into(), format!("{u:?}")));
                    c.light.push(("penumbra_degrees".into(), format!("{p:?}")));
                });
            }
        }
    }
    with("eye on the shaded point", &|c| c.eye = DVec3::ZERO);
    with("grazing view", &|c| c.eye = DVec3::new(2.0, 0.0, 0.0));
    with("eye behind the surface", &|c| {
        c.eye = DVec3::new(0.5, -2.0, 1.0)
    });
    for (what, s) in [
        ("normal of length 1e-3", 1e-3),
        ("normal of length 1e3", 1e3),
        ("normal of length 1e-30", 1e-30),
        ("zero normal", 0.0),
    ] {
        with(what, &|c| c.normal = s * UP);
    }
    out
}

/// Each declared bound of each numeric parameter, as a case.
pub(super) fn param_cases(m: &glaze_material::Material) -> Vec<Case> {
    let mut out = Vec::new();
    for (name, p) in &m.params {
        for (end, v) in [("min", p.min), ("max", p.max)] {
            let Some(v) = v else { continue };
            let mut c = base();
            c.name = format!("{name} at its {end} ({v})");
            c.params.push((name.clone(), vec![v; p.default.len()]));
            out.push(c);
        }
    }
    out
}

pub(super) fn scene_text(
    material: &str,
    case: &Case,
    light: Option<&[(String, String)]>,
) -> String {
    // The eye looks at the point, or along +x when it is the point.
    let target = if case.eye == DVec3::ZERO {
        DVec3::X
    } else {
        DVec3::ZERO
    };
    let mut t = format!(
        "[output]\nwidth = 1\nheight = 1\n[camera]\nposition = {}\ntarget = {}\nfov_y_degrees = 40.0\n[[object]]\nmesh = \"plane\"\nmaterial = {material:?}\n",
        vec3(case.eye),
        vec3(target)
    );
    if !case.params.is_empty() {
        t.push_str("[object.params]\n");
        for (n, v) in &case.params {
            let v: Vec<String> = v.iter().map(|x| format!("{x:?}")).collect();
            if v.len() == 1 {
                t.push_str(&format!("{n} = {}\n", v[0]));
            } else {
                t.push_str(&format!("{n} = [{}]\n", v.join(", ")));
            }
        }
    }
    if let Some(keys) = light {
        t.push_str("[[light]]\n");
        for (k, v) in keys {
            t.push_str(&format!("{k} = {v}\n"));
        }
    }
    t
}
