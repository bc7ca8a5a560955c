//! One `[[object]]` of a scene: its mesh and material, its parameters
//! (checked against the material's declarations and ranges), its feature
//! values (pins respected), its blending, and its transform (whose
//! geometry must stay where f32 can place it).

use std::collections::BTreeMap;

use glam::{DMat4, DVec3};
use glaze_diag::suggestion;
use glaze_material::Material;
use serde::Deserialize;
use toml::{Spanned, Value};

use crate::ctx::{Ctx, MAX_COORDINATE, SceneContext};
use crate::{AlphaMode, Blend, MeshKind, Object, SceneError};

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawObject {
    pub(crate) mesh: Spanned<String>,
    /// Optional for a glTF mesh: [`crate::GLTF_MATERIAL`] with the file's
    /// materials.
    pub(crate) material: Option<Spanned<String>>,
    pub(crate) translate: Option<Spanned<Value>>,
    pub(crate) rotate_degrees: Option<Spanned<Value>>,
    pub(crate) scale: Option<Spanned<Value>>,
    #[serde(default)]
    pub(crate) params: BTreeMap<Spanned<String>, Spanned<Value>>,
    #[serde(default)]
    pub(crate) features: BTreeMap<Spanned<String>, Spanned<Value>>,
    pub(crate) blend: Option<Spanned<String>>,
    pub(crate) alpha_mode: Option<Spanned<String>>,
    pub(crate) alpha_cutoff: Option<Spanned<Value>>,
}

/// Parses one `[[object]]` (errors into `c`).
pub(crate) fn object(
    c: &mut Ctx<'_>,
    o: &Spanned<RawObject>,
    cx: &SceneContext<'_>,
) -> Option<Object> {
    let r = o.get_ref();
    let file_mesh = MeshKind::is_file(r.mesh.get_ref()).then(|| crate::FileMesh {
        path: r.mesh.get_ref().clone(),
        from: c.file,
        loc: c.loc(&r.mesh),
        mesh: None,
    });
    let mesh = match MeshKind::parse(r.mesh.get_ref()) {
        _ if file_mesh.is_some() => Some(MeshKind::File),
        Some(m) => Some(m),
        None => {
            let loc = c.loc(&r.mesh);
            c.errors.push(SceneError::Unknown {
                what: "mesh",
                name: r.mesh.get_ref().clone(),
                loc,
                help: format!(
                    "{} (or a glTF file: a path ending in .gltf or .glb)",
                    suggestion(r.mesh.get_ref(), MeshKind::NAMES)
                ),
            });
            None
        }
    };
    let material = material(c, r, cx, file_mesh.is_some());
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
    let (params, textures) = params(c, r, material);
    let features = features(c, r, material);
    let blend = choice(c, &r.blend, &Blend::NAMES, "blend operator").map(|i| Blend::ALL[i]);
    let alpha_mode =
        choice(c, &r.alpha_mode, &AlphaMode::NAMES, "alpha mode").map(|i| AlphaMode::ALL[i]);
    let alpha_cutoff = alpha_cutoff(c, r, blend);
    let (mesh, translate, rotate, scale) = (mesh?, translate?, rotate?, scale?);
    let (blend, alpha_mode, alpha_cutoff) = (blend?, alpha_mode?, alpha_cutoff?);
    let set_in_scene = r
        .params
        .keys()
        .chain(r.features.keys())
        .map(|k| k.get_ref().clone())
        .collect();
    let transform = transform(c, o, mesh, translate, rotate, scale)?;
    let mut object = Object {
        mesh,
        file_mesh,
        material: material.name.clone(),
        material_index: cx
            .materials
            .concrete_index(&material.name)
            .and_then(|i| u32::try_from(i).ok())
            .unwrap_or(u32::MAX),
        material_loc: c.loc(r.material.as_ref().unwrap_or(&r.mesh)),
        transform,
        params,
        textures,
        features,
        blend,
        blend_loc: r.blend.as_ref().map(|b| c.loc(b)),
        alpha_mode,
        alpha_mode_loc: r.alpha_mode.as_ref().map(|b| c.loc(b)),
        alpha_cutoff,
        set_in_scene,
        loc: c.loc(o),
    };
    for name in r.params.keys().map(|k| k.get_ref()) {
        if let Some(t) = object.textures.get(name).cloned() {
            object.set_texture(material, name, t);
        }
    }
    Some(object)
}

/// `alpha_cutoff`: in [0, 1], for an opaque object only (glTF's MASK: a
/// blended object already has its alpha). `Some(None)`: not given.
fn alpha_cutoff(c: &mut Ctx<'_>, r: &RawObject, blend: Option<Blend>) -> Option<Option<f64>> {
    let Some(v) = &r.alpha_cutoff else {
        return Some(None);
    };
    let x = c.scalar(v, "alpha_cutoff")?;
    if !(0.0..=1.0).contains(&x) {
        c.invalid(v, format!("alpha_cutoff {x} is outside [0, 1]"), None);
        return None;
    }
    if blend.is_some_and(|b| b != Blend::Opaque) {
        c.invalid(
            v,
            "`alpha_cutoff` with a blended object",
            Some("a cutoff makes an opaque object's low-alpha fragments absent (glTF's MASK); drop `blend` or the cutoff"),
        );
        return None;
    }
    Some(Some(x))
}

/// The object's material: a concrete one of the project; a glTF mesh's
/// is [`crate::GLTF_MATERIAL`] unless the scene names one.
fn material<'m>(
    c: &mut Ctx<'_>,
    r: &RawObject,
    cx: &SceneContext<'m>,
    file: bool,
) -> Option<&'m Material> {
    let material = match &r.material {
        Some(m) => m.clone(),
        None if file => match cx.materials.get(crate::GLTF_MATERIAL) {
            Some(m) if !m.is_abstract => return Some(m),
            _ => {
                c.invalid(
                    &r.mesh,
                    format!("this glTF mesh names no `material`, and the project has no `{}` to shade it with its file's materials", crate::GLTF_MATERIAL),
                    Some("name the object's material"),
                );
                return None;
            }
        },
        None => {
            c.invalid(
                &r.mesh,
                "this object names no `material`",
                Some("add `material = \"NAME\"` (only a glTF mesh may leave it out: it is then shaded by its file's materials)"),
            );
            return None;
        }
    };
    match cx.materials.get(material.get_ref()) {
        Some(m) if !m.is_abstract => Some(m),
        Some(_) => {
            c.invalid(
                &material,
                format!("material `{}` is abstract", material.get_ref()),
                Some("use a material that extends it"),
            );
            None
        }
        None => {
            let loc = c.loc(&material);
            c.errors.push(SceneError::Unknown {
                what: "material",
                name: material.get_ref().clone(),
                loc,
                help: suggestion(
                    material.get_ref(),
                    cx.materials.concrete().map(|m| m.name.as_str()),
                ),
            });
            None
        }
    }
}

/// The parameters the object sets: each the material's, of its
/// components, within its range.
fn params(
    c: &mut Ctx<'_>,
    r: &RawObject,
    material: &Material,
) -> (
    BTreeMap<String, Vec<f64>>,
    BTreeMap<String, crate::ObjectTexture>,
) {
    let mut params = BTreeMap::new();
    let mut textures: BTreeMap<String, crate::ObjectTexture> = material
        .textures
        .values()
        .map(|t| (t.name.clone(), crate::ObjectTexture::default_of(t)))
        .collect();
    for (k, v) in &r.params {
        if let Some(t) = material.textures.get(k.get_ref()) {
            if let Some(set) = crate::texture::texture(c, v, t) {
                textures.insert(t.name.clone(), set);
            }
            continue;
        }
        let Some(p) = material.params.get(k.get_ref()) else {
            let loc = c.loc(k);
            c.errors.push(SceneError::Unknown {
                what: "parameter",
                name: k.get_ref().clone(),
                loc,
                help: format!(
                    "{} (parameters of `{}`)",
                    suggestion(
                        k.get_ref(),
                        material
                            .params
                            .keys()
                            .chain(material.textures.keys())
                            .map(String::as_str)
                    ),
                    material.name
                ),
            });
            continue;
        };
        let Some(vals) = c.numbers(v, p.ty.components(), &format!("parameter `{}`", p.name)) else {
            continue;
        };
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
    (params, textures)
}

impl Object {
    /// Sets texture `name` of `material` (the object's), turning on the
    /// boolean feature the material declared for it (`feature = "NAME"`)
    /// unless the scene set that feature or the material pins it: how a
    /// scene's texture and an imported glTF texture are set alike.
    pub fn set_texture(&mut self, material: &Material, name: &str, t: crate::ObjectTexture) {
        self.textures.insert(name.to_string(), t);
        let Some(f) = material.textures.get(name).and_then(|t| t.feature.as_ref()) else {
            return;
        };
        let Some((i, axis)) = material.feature(&f.name) else {
            return; // glaze-graph reports it
        };
        if axis.is_bool
            && !self.set_in_scene.contains(&f.name)
            && material.axis_values(i).contains(&1)
        {
            self.features[i] = 1;
        }
    }
}

/// A value index per feature of the material: its default or pin, or what
/// the object sets (a pinned axis takes only its pin).
fn features(c: &mut Ctx<'_>, r: &RawObject, material: &Material) -> Vec<usize> {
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
    features
}

/// A name among `names` (the first when absent).
fn choice(
    c: &mut Ctx<'_>,
    field: &Option<Spanned<String>>,
    names: &[&str],
    what: &'static str,
) -> Option<usize> {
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
}

/// world = translate · Rz · Ry · Rx · scale; the object's geometry, not
/// its scale alone, must stay where f32 can place it (a flat plane may be
/// scaled by 1e30 across its thickness).
fn transform(
    c: &mut Ctx<'_>,
    o: &Spanned<RawObject>,
    mesh: MeshKind,
    translate: DVec3,
    rotate: DVec3,
    scale: DVec3,
) -> Option<DMat4> {
    let r = rotate * (std::f64::consts::PI / 180.0);
    let transform = DMat4::from_translation(translate)
        * DMat4::from_rotation_z(r.z)
        * DMat4::from_rotation_y(r.y)
        * DMat4::from_rotation_x(r.x)
        * DMat4::from_scale(scale);
    // A file's geometry is checked once the loader read it.
    let raw = o.get_ref();
    let at = raw.scale.as_ref().or(raw.translate.as_ref());
    let loc = at.map_or(c.loc(o), |a| c.loc(a));
    if let Err(e) = check_reach(&crate::Mesh::build(mesh), transform, loc) {
        c.errors.push(e);
        return None;
    }
    Some(transform)
}

/// An object's geometry must stay where f32 can place it: every vertex
/// within `MAX_COORDINATE` of the origin after `transform`; else the
/// error at `loc` (its scale or translate).
pub fn check_reach(
    mesh: &crate::Mesh,
    transform: DMat4,
    loc: glaze_diag::Loc,
) -> Result<(), SceneError> {
    let far = mesh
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
        return Err(SceneError::Invalid {
            loc,
            message: format!(
                "this object reaches {far:e} from the origin, farther than {MAX_COORDINATE:e}"
            ),
            help: Some(
                "f32 cannot place geometry that far out; scale it down or move it closer".into(),
            ),
        });
    }
    Ok(())
}
