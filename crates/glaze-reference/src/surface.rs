//! A scene's surfaces shaded by the f64 formulas: the lights as each
//! point sees them, the material's model, its stage of evaluation.

use glam::DVec3;
use glaze_material::MaterialSet;
use glaze_scene::Scene;

use crate::area;
pub use crate::error::ReferenceError;
use crate::shading::{self, LightSample};
use crate::texture::Attributes;
use crate::trace::{Hit, Tracer, unit};

/// The materials the reference has a formula for (`formulas.rs`).
pub const KNOWN: [&str; crate::formulas::FORMULAS.len()] = {
    let mut names = [""; crate::formulas::FORMULAS.len()];
    let mut i = 0;
    while i < names.len() {
        names[i] = crate::formulas::FORMULAS[i].material;
        i += 1;
    }
    names
};

/// Samples the shipped capsule's `integrated` evaluation uses (the
/// library's other evaluations give theirs in `Light::samples`).
pub const CAPSULE_SAMPLES: u32 = 16;

/// One light as the shading sees it: one sample, or several for an
/// integrated capsule (as many as its evaluation declares).
pub fn light_samples(l: &glaze_scene::Light, p: DVec3) -> Result<Vec<LightSample>, ReferenceError> {
    if let Some(shape) = area_shape(l) {
        let (params, falloff) = falloff_of(l);
        let color = l.vec3("color");
        return Ok(match (l.evaluation.as_deref(), l.samples) {
            (Some(TRUTH), n) => {
                area::truth(&shape, color, falloff, &params, p, n.unwrap_or(TRUTH_GRID))
            }
            (_, Some(n)) => area::sampled(&shape, color, falloff, &params, p, n),
            (Some(_), None) => {
                vec![area::polygon(&shape, color, params.r0, p).ok_or_else(|| {
                    ReferenceError::NoFormula(format!("{} closed form", l.kind_name))
                })?]
            }
            (None, _) => vec![area::representative(&shape, color, falloff, &params, p)],
        });
    }
    if l.kind_name == "capsule" && l.evaluation.as_deref() == Some("segment") {
        let (params, _) = falloff_of(l);
        return Ok(vec![area::segment(
            l.vec3("start"),
            l.vec3("end"),
            l.vec3("color"),
            params.r0,
            p,
        )]);
    }
    if l.kind_name == "capsule"
        && let Some(n) = l.samples
    {
        let (params, falloff) = falloff_of(l);
        return Ok(shading::capsule_samples(
            l.vec3("start"),
            l.vec3("end"),
            l.vec3("color"),
            falloff,
            &params,
            p,
            n,
        ));
    }
    Ok(vec![light_sample(l, p)?])
}

/// The evaluation name [`truth_of`] gives area lights: their definition
/// integrated densely, which only the reference evaluates.
pub const TRUTH: &str = "glaze_reference_truth";

/// Elements per side of the truth's grid over an area light's surface
/// when [`truth_of`] is given none.
pub const TRUTH_GRID: u32 = 48;

/// The scene with every area light evaluated by its definition
/// ([`area::truth`]) on a `grid` × `grid` grid over its surface — what
/// the accuracy tables measure against.
pub fn truth_of(scene: &Scene, grid: u32) -> Scene {
    let mut s = scene.clone();
    for l in &mut s.lights {
        if matches!(l.kind_name.as_str(), "sphere" | "disk" | "rect") {
            l.evaluation = Some(TRUTH.into());
            l.samples = Some(grid);
            // A closed form has the inverse-square law built in and its
            // light names no falloff: its definition still falls off.
            l.falloff.get_or_insert_with(|| "inverse_square".into());
        }
    }
    s
}

/// The shape of an area light (kinds `sphere`, `disk`, `rect`).
pub fn area_shape(l: &glaze_scene::Light) -> Option<area::Shape> {
    let radius = || l.values.get("radius").map_or(0.0, |v| v[0]);
    Some(match l.kind_name.as_str() {
        "sphere" => area::Shape::Sphere {
            centre: l.vec3("position"),
            radius: radius(),
        },
        "disk" => area::Shape::Disk {
            centre: l.vec3("position"),
            normal: l.vec3("normal"),
            radius: radius(),
        },
        "rect" => area::Shape::Rect {
            centre: l.vec3("position"),
            half_u: l.vec3("half_u"),
            half_v: l.vec3("half_v"),
        },
        _ => return None,
    })
}

fn falloff_of(l: &glaze_scene::Light) -> (shading::FalloffParams, &str) {
    let get = |f: &str| l.values.get(f).map_or(0.0, |v| v[0]);
    let params = shading::FalloffParams {
        r0: get("r0"),
        epsilon: get("epsilon"),
        r_min: get("r_min"),
        r_max: get("r_max"),
    };
    (params, l.falloff.as_deref().unwrap_or("none"))
}

/// One light as seen from p: direction and colour after falloffs.
pub fn light_sample(l: &glaze_scene::Light, p: DVec3) -> Result<LightSample, ReferenceError> {
    let (params, falloff) = falloff_of(l);
    let get = |f: &str| l.values.get(f).map_or(0.0, |v| v[0]);
    if shading::falloff(falloff, 1.0, &params).is_none() {
        return Err(ReferenceError::NoFormula(format!("falloff {falloff}")));
    }
    Ok(match l.kind_name.as_str() {
        "directional" => shading::directional(l.vec3("direction"), l.vec3("color")),
        "point" => shading::point(l.vec3("position"), l.vec3("color"), falloff, &params, p),
        "sphere" | "disk" | "rect" => match area_shape(l) {
            Some(shape) => area::representative(&shape, l.vec3("color"), falloff, &params, p),
            None => unreachable!("an area kind has a shape"),
        },
        "capsule" => shading::capsule_representative(
            l.vec3("start"),
            l.vec3("end"),
            l.vec3("color"),
            falloff,
            &params,
            p,
        ),
        "spot" => {
            let mut s = shading::point(l.vec3("position"), l.vec3("color"), falloff, &params, p);
            let t = shading::spot_t(
                l.vec3("direction"),
                s.l,
                get("cos_umbra"),
                get("cos_penumbra"),
            );
            let which = Scene::option_of(l, "spot_falloff").unwrap_or("smoothstep");
            let f = shading::spot_falloff(which, t)
                .ok_or_else(|| ReferenceError::NoFormula(format!("spot_falloff {which}")))?;
            s.c_light *= f;
            s
        }
        other => return Err(ReferenceError::NoFormula(format!("light type {other}"))),
    })
}

/// The shaded colour of one surface point of object `oi` (a scene with
/// shadowed lights has its maps traced on each call: renders trace them
/// once).
pub fn shade(
    scene: &Scene,
    materials: &MaterialSet,
    oi: usize,
    p: DVec3,
    n: DVec3,
) -> Result<DVec3, ReferenceError> {
    let sh = crate::shadow::Shadows::of(scene);
    shade_in(
        scene,
        materials,
        sh.as_ref(),
        oi,
        p,
        n,
        &Attributes::default(),
    )
}

/// As [`shade`], with the scene's shadows: each shadowed light's colour
/// scaled by its visibility from p.
pub(crate) fn shade_in(
    scene: &Scene,
    materials: &MaterialSet,
    shadows: Option<&crate::shadow::Shadows>,
    oi: usize,
    p: DVec3,
    n: DVec3,
    at: &Attributes,
) -> Result<DVec3, ReferenceError> {
    let o = &scene.objects[oi];
    let v = (scene.camera.position - p).normalize();
    let mut samples: Vec<LightSample> = Vec::with_capacity(scene.lights.len());
    for (li, l) in scene.lights.iter().enumerate() {
        let from = samples.len();
        samples.extend(light_samples(l, p)?);
        if let Some(sh) = shadows
            && l.shadow.is_some()
        {
            let vis = sh.visibility(scene, li, p, n);
            for s in &mut samples[from..] {
                s.c_light *= vis;
            }
        }
    }
    let f = crate::formulas::formula(&o.material)
        .ok_or_else(|| ReferenceError::NoFormula(o.material.clone()))?;
    let point = crate::formulas::Point {
        object: o,
        materials,
        p,
        n,
        v,
        uv: at.uv,
        tangent: crate::texture::tangent_frame(n, at.tangent),
    };
    let model = |samples: &[LightSample]| (f.shade)(&point, samples);
    match scene.output.workflow {
        glaze_scene::Workflow::Linear => model(&samples),
        // The encoded workflow: each light's term (what it adds to the
        // unlit shade) encoded before it is summed.
        glaze_scene::Workflow::Encoded => {
            let base = model(&[])?;
            let (name, params) = (&scene.output.encoding, &scene.output.encoding_params);
            let enc = |x: f64| {
                crate::encoding::encode(name, params, x)
                    .ok_or_else(|| ReferenceError::NoFormula(format!("encoding {name}")))
            };
            let mut c = base;
            for s in &samples {
                let t = model(std::slice::from_ref(s))? - base;
                c += DVec3::new(enc(t.x)?, enc(t.y)?, enc(t.z)?);
            }
            Ok(c)
        }
    }
}

/// The alpha of object `oi` at p: its material's `alpha` (1 for a
/// material without one), clamped to [0, 1] as the generated shader does.
pub fn alpha(scene: &Scene, materials: &MaterialSet, oi: usize, p: DVec3) -> f64 {
    alpha_at(scene, materials, oi, p, [0.0; 2])
}

/// As [`alpha`], at texture coordinates `uv` (a textured coverage).
pub fn alpha_at(scene: &Scene, materials: &MaterialSet, oi: usize, p: DVec3, uv: [f64; 2]) -> f64 {
    let o = &scene.objects[oi];
    let a = match crate::formulas::formula(&o.material).and_then(|f| f.alpha) {
        Some(alpha) => alpha(&crate::formulas::Point {
            object: o,
            materials,
            p,
            n: DVec3::ZERO,
            v: DVec3::ZERO,
            uv,
            tangent: glam::DVec4::ZERO,
        }),
        None => 1.0,
    };
    a.clamp(0.0, 1.0)
}

/// An object's `stage` (pixel, vertex, flat) and `renormalize` feature
/// values; materials without them shade per pixel, renormalised.
pub(crate) fn stage_of<'a>(
    scene: &Scene,
    materials: &'a MaterialSet,
    oi: usize,
) -> (&'a str, bool) {
    let o = &scene.objects[oi];
    let Some(m) = materials.get(&o.material) else {
        return ("pixel", true);
    };
    let value = |name: &str| {
        m.feature(name)
            .map(|(i, f)| f.values[o.features[i]].as_str())
    };
    (
        value("stage").unwrap_or("pixel"),
        value("renormalize") != Some("false"),
    )
}

/// The shade of a hit: interpolated position and normal, by the object's
/// stage (Gouraud for `vertex`, the face normal for `flat`).
pub(crate) fn shade_hit(
    scene: &Scene,
    materials: &MaterialSet,
    tracer: &Tracer,
    hit: &Hit,
) -> Result<DVec3, ReferenceError> {
    let t = &tracer.tris[hit.tri];
    let sh = tracer.shadows.as_ref();
    let b = hit.bary;
    let p = t.p[0] * b.x + t.p[1] * b.y + t.p[2] * b.z;
    let interp = t.n[0] * b.x + t.n[1] * b.y + t.n[2] * b.z;
    let at = Attributes::interpolate(&t.at, b);
    let (stage, renormalize) = stage_of(scene, materials, t.object);
    match stage {
        // Gouraud: shade the three vertices, interpolate.
        "vertex" => {
            let mut c = DVec3::ZERO;
            for k in 0..3 {
                c += b[k] * shade_in(scene, materials, sh, t.object, t.p[k], t.n[k], &t.at[k])?;
            }
            Ok(c)
        }
        // Flat: the triangle's own normal, on the side of the
        // interpolated one.
        "flat" => {
            let f = unit((t.p[1] - t.p[0]).cross(t.p[2] - t.p[0]));
            let f = if f.dot(interp) < 0.0 { -f } else { f };
            shade_in(scene, materials, sh, t.object, p, f, &at)
        }
        _ if !renormalize => shade_in(scene, materials, sh, t.object, p, interp, &at),
        _ => shade_in(scene, materials, sh, t.object, p, unit(interp), &at),
    }
}
