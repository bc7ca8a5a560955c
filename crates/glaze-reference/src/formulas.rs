//! The f64 formula of each shipped material, in one table: its shade from
//! the light samples a point sees, and its alpha. The one place the
//! reference knows a material by name — a new material needs a row here
//! (or the evaluator of any material's graph, a later issue); nothing
//! else in the reference matches names.

use glam::DVec3;
use glaze_material::MaterialSet;

use crate::error::ReferenceError;
use crate::shading::{self, LightSample};

/// What a formula sees of a shaded point.
pub(crate) struct Point<'a> {
    pub object: &'a glaze_scene::Object,
    pub materials: &'a MaterialSet,
    pub p: DVec3,
    pub n: DVec3,
    pub v: DVec3,
    pub uv: [f64; 2],
    /// The tangent frame's tangent (orthonormal to n; w the handedness).
    pub tangent: glam::DVec4,
}

impl Point<'_> {
    /// A parameter's value: the object's, else the material's default.
    pub fn param(&self, name: &str) -> Vec<f64> {
        param(self.object, self.materials, name)
    }

    pub fn vec3(&self, name: &str) -> DVec3 {
        let v = self.param(name);
        DVec3::new(v[0], v[1], v[2])
    }

    pub fn scalar(&self, name: &str) -> f64 {
        self.param(name)[0]
    }

    /// Texture `name`'s RGB at the point's uv.
    pub fn texture_rgb(&self, name: &str) -> Result<DVec3, ReferenceError> {
        let c = crate::texture::read(self.object, name, self.uv)?;
        Ok(DVec3::new(c[0], c[1], c[2]))
    }

    /// The value of a feature of the object's material, by name.
    fn feature_value(&self, name: &str) -> Option<&str> {
        let (i, f) = self.materials.get(&self.object.material)?.feature(name)?;
        f.values.get(self.object.features[i]).map(String::as_str)
    }

    /// Whether a boolean feature of the object's material is on.
    fn feature_on(&self, name: &str) -> bool {
        self.materials
            .get(&self.object.material)
            .and_then(|m| m.feature(name))
            .is_some_and(|(i, _)| self.object.features[i] == 1)
    }
}

pub(crate) fn param(o: &glaze_scene::Object, materials: &MaterialSet, name: &str) -> Vec<f64> {
    o.params
        .get(name)
        .cloned()
        .or_else(|| {
            materials
                .get(&o.material)
                .and_then(|m| m.params.get(name))
                .map(|p| p.default.clone())
        })
        .unwrap_or_default()
}

/// A material's formula.
pub(crate) struct Formula {
    pub material: &'static str,
    pub shade: fn(&Point<'_>, &[LightSample]) -> Result<DVec3, ReferenceError>,
    /// `None`: opaque (alpha 1).
    pub alpha: Option<fn(&Point<'_>) -> f64>,
}

fn gooch(x: &Point<'_>, s: &[LightSample]) -> Result<DVec3, ReferenceError> {
    Ok(shading::gooch(x.n, x.v, x.vec3("surface"), s))
}

fn lambert(x: &Point<'_>, s: &[LightSample]) -> Result<DVec3, ReferenceError> {
    Ok(shading::lambert(x.n, x.vec3("surface"), s))
}

fn gooch_classic(x: &Point<'_>, s: &[LightSample]) -> Result<DVec3, ReferenceError> {
    match s.first() {
        Some(l) => Ok(shading::gooch_classic(x.n, x.v, x.vec3("surface"), l.l)),
        None => Err(ReferenceError::NoFormula(
            "gooch-classic without its light".into(),
        )),
    }
}

fn gooch_rim(x: &Point<'_>, s: &[LightSample]) -> Result<DVec3, ReferenceError> {
    let mut c = shading::gooch(x.n, x.v, x.vec3("surface"), s);
    if x.feature_on("rim") {
        c += shading::rim(x.n, x.v, x.vec3("rim_color"), x.scalar("rim_power"));
    }
    Ok(c)
}

/// Unlit: c = surface (1/2 + 1/2 cos(k |p - centre|²)).
fn zone_plate(x: &Point<'_>, _: &[LightSample]) -> Result<DVec3, ReferenceError> {
    let d = x.p - x.vec3("centre");
    let k = x.scalar("frequency");
    Ok(x.vec3("surface") * (0.5 + 0.5 * (k * d.length_squared()).cos()))
}

fn smoothstep(e0: f64, e1: f64, x: f64) -> f64 {
    let t = ((x - e0) / (e1 - e0)).clamp(0.0, 1.0);
    t * t * (3.0 - 2.0 * t)
}

/// The chroma-key material's filmed colour: stripes across x.
fn chroma_film(x: &Point<'_>) -> DVec3 {
    let s = (x.scalar("stripes") * x.p.x).sin();
    let e = x.scalar("edge").max(1e-6);
    let t = smoothstep(-e, e, s);
    let (fg, bd) = (x.vec3("foreground"), x.vec3("backdrop"));
    bd + (fg - bd) * t
}

fn chroma_key(x: &Point<'_>, _: &[LightSample]) -> Result<DVec3, ReferenceError> {
    Ok(chroma_film(x))
}

/// alpha = smoothstep(threshold, threshold + softness, |c − key|).
fn chroma_alpha(x: &Point<'_>) -> f64 {
    let d = (chroma_film(x) - x.vec3("key")).length();
    let t0 = x.scalar("threshold");
    smoothstep(t0, t0 + x.scalar("softness").max(1e-6), d)
}

/// glTF's metallic-roughness BRDF with the object's feature values.
fn standard(x: &Point<'_>, s: &[LightSample]) -> Result<DVec3, ReferenceError> {
    let value = |axis| x.feature_value(axis).unwrap_or("");
    let (f, v, d, m) = (
        value("fresnel"),
        value("visibility"),
        value("diffuse"),
        value("multiscatter"),
    );
    let axes = crate::standard::Axes::from_names(f, v, d, m).ok_or_else(|| {
        ReferenceError::NoFormula(format!(
            "standard with fresnel = {f}, visibility = {v}, diffuse = {d}, multiscatter = {m}"
        ))
    })?;
    // glTF's textures multiply their factors (standard.toml's `textured`),
    // the normal map bends n (`normal_mapped`).
    let (mut base_color, mut metallic, mut roughness, mut emissive) = (
        x.vec3("base_color"),
        x.scalar("metallic"),
        x.scalar("roughness"),
        x.vec3("emissive"),
    );
    if x.feature_on("textured") {
        base_color *= x.texture_rgb("base_color_texture")?;
        let mr = x.texture_rgb("metallic_roughness_texture")?;
        metallic *= mr.z;
        roughness *= mr.y;
        emissive *= x.texture_rgb("emissive_texture")?;
    }
    let n = if x.feature_on("normal_mapped") {
        let texel = x.texture_rgb("normal_texture")?;
        crate::texture::normal_from_map(x.n, x.tangent, texel, x.scalar("normal_scale"))
    } else {
        x.n
    };
    let surface = crate::standard::Surface {
        base_color,
        metallic,
        roughness,
    };
    Ok(crate::standard::shade(axes, &surface, emissive, n, x.v, s))
}

/// `standard`'s coverage: alpha, times the base texture's A where textured.
fn standard_alpha(x: &Point<'_>) -> f64 {
    let a = x.scalar("alpha");
    if x.feature_on("textured") {
        crate::texture::read(x.object, "base_color_texture", x.uv).map_or(a, |c| a * c[3])
    } else {
        a
    }
}

/// Unlit: c = albedo(uv).rgb.
fn unlit_texture(x: &Point<'_>, _: &[LightSample]) -> Result<DVec3, ReferenceError> {
    x.texture_rgb("albedo")
}

/// Lambert with f_lit = surface × albedo(uv).
fn lambert_texture(x: &Point<'_>, s: &[LightSample]) -> Result<DVec3, ReferenceError> {
    Ok(shading::lambert(
        x.n,
        x.vec3("surface") * x.texture_rgb("albedo")?,
        s,
    ))
}

/// lambert-texture with every light term at the normal-mapped normal.
fn lambert_normal_map(x: &Point<'_>, s: &[LightSample]) -> Result<DVec3, ReferenceError> {
    let texel = x.texture_rgb("normal_map")?;
    let n = crate::texture::normal_from_map(x.n, x.tangent, texel, x.scalar("normal_strength"));
    Ok(shading::lambert(
        n,
        x.vec3("surface") * x.texture_rgb("albedo")?,
        s,
    ))
}

fn alpha_param(x: &Point<'_>) -> f64 {
    x.scalar("alpha")
}

/// Every shipped material with a formula.
pub(crate) const FORMULAS: [Formula; 13] = [
    Formula {
        material: "unlit-texture",
        shade: unlit_texture,
        alpha: None,
    },
    Formula {
        material: "lambert-texture",
        shade: lambert_texture,
        alpha: None,
    },
    Formula {
        material: "lambert-normal-map",
        shade: lambert_normal_map,
        alpha: None,
    },
    Formula {
        material: "chroma-key",
        shade: chroma_key,
        alpha: Some(chroma_alpha),
    },
    Formula {
        material: "gooch",
        shade: gooch,
        alpha: None,
    },
    Formula {
        material: "gooch-alpha",
        shade: gooch,
        alpha: Some(alpha_param),
    },
    Formula {
        material: "gooch-classic",
        shade: gooch_classic,
        alpha: None,
    },
    Formula {
        material: "gooch-rim",
        shade: gooch_rim,
        alpha: None,
    },
    Formula {
        material: "gooch-stages",
        shade: gooch,
        alpha: None,
    },
    Formula {
        material: "lambert",
        shade: lambert,
        alpha: None,
    },
    Formula {
        material: "lambert-alpha",
        shade: lambert,
        alpha: Some(alpha_param),
    },
    Formula {
        material: "standard",
        shade: standard,
        alpha: Some(standard_alpha),
    },
    Formula {
        material: "zone-plate",
        shade: zone_plate,
        alpha: None,
    },
];

/// The formula of a material, by name.
pub(crate) fn formula(material: &str) -> Option<&'static Formula> {
    FORMULAS.iter().find(|f| f.material == material)
}
