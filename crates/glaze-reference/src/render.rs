//! The reference renderer: one f64 ray per pixel centre through the same
//! triangles the GPU draws (one-sided, nearest hit), with the position and
//! normal interpolated barycentrically, shaded by the f64 formulas.

use glam::{DMat3, DMat4, DVec3, DVec4};
use glaze_material::MaterialSet;
use glaze_scene::{Mesh, Scene};

use crate::shading::{self, LightSample};

#[derive(Debug, thiserror::Error)]
pub enum ReferenceError {
    #[error("glaze-reference has no formula for material `{0}`")]
    NoFormula(String),
}

/// A reference image: linear RGB per pixel, row 0 at the top, and which
/// pixels are safe to compare (not on a silhouette — or, for flat
/// shading, a triangle edge — where coverage by the rasteriser and by the
/// ray may differ).
#[derive(Clone, Debug)]
pub struct ReferenceImage {
    pub width: u32,
    pub height: u32,
    pub pixels: Vec<DVec3>,
    pub comparable: Vec<bool>,
    /// Index of the object seen at each pixel, if any.
    pub object: Vec<Option<usize>>,
}

struct Tri {
    p: [DVec3; 3],
    n: [DVec3; 3],
    object: usize,
}

struct Hit {
    t: f64,
    bary: DVec3,
    tri: usize,
}

/// The materials the reference knows, by name.
pub const KNOWN: [&str; 5] = [
    "gooch",
    "gooch-classic",
    "gooch-rim",
    "gooch-stages",
    "lambert",
];

fn world_triangles(scene: &Scene) -> Vec<Tri> {
    let mut tris = Vec::new();
    for (oi, o) in scene.objects.iter().enumerate() {
        let mesh = Mesh::build(o.mesh);
        // The GPU receives f32 matrices: round them as it does.
        let model = o.transform.as_mat4().as_dmat4();
        let normal_m = DMat3::from_mat4(o.transform.inverse().transpose())
            .as_mat3()
            .as_dmat3();
        for [a, b, c] in mesh.triangles() {
            let p = [a, b, c].map(|i| model.transform_point3(mesh.position(i)));
            let n = [a, b, c].map(|i| unit(normal_m * mesh.normal(i)));
            tris.push(Tri { p, n, object: oi });
        }
    }
    tris
}

/// x / |x|, or zero for a zero x, scaled by its largest component first
/// (as the shaders define it), so tiny and huge vectors keep their
/// direction.
pub fn unit(x: DVec3) -> DVec3 {
    let m = x.abs().max_element();
    if m > 0.0 {
        (x / m).normalize()
    } else {
        DVec3::ZERO
    }
}

/// Möller–Trumbore, front faces only (counter-clockwise seen by the ray).
fn intersect(orig: DVec3, dir: DVec3, t: &Tri) -> Option<(f64, DVec3)> {
    let e1 = t.p[1] - t.p[0];
    let e2 = t.p[2] - t.p[0];
    let pv = dir.cross(e2);
    let det = e1.dot(pv);
    // det = −dir·(e1 × e2): positive when the counter-clockwise face
    // looks back at the ray.
    if det <= 1e-300 {
        return None; // back face or edge-on: culled, as on the GPU
    }
    let inv = 1.0 / det;
    let tv = orig - t.p[0];
    let u = tv.dot(pv) * inv;
    let qv = tv.cross(e1);
    let v = dir.dot(qv) * inv;
    let dist = e2.dot(qv) * inv;
    if u < 0.0 || v < 0.0 || u + v > 1.0 || dist <= 0.0 {
        return None;
    }
    Some((dist, DVec3::new(1.0 - u - v, u, v)))
}

fn nearest(orig: DVec3, dir: DVec3, tris: &[Tri]) -> Option<Hit> {
    let mut best: Option<Hit> = None;
    for (i, t) in tris.iter().enumerate() {
        if let Some((d, bary)) = intersect(orig, dir, t)
            && best.as_ref().is_none_or(|b| d < b.t)
        {
            best = Some(Hit { t: d, bary, tri: i });
        }
    }
    best
}

fn param(scene_obj: &glaze_scene::Object, materials: &MaterialSet, name: &str) -> Vec<f64> {
    scene_obj
        .params
        .get(name)
        .cloned()
        .or_else(|| {
            materials
                .get(&scene_obj.material)
                .and_then(|m| m.params.get(name))
                .map(|p| p.default.clone())
        })
        .unwrap_or_default()
}

fn v3(v: &[f64]) -> DVec3 {
    DVec3::new(v[0], v[1], v[2])
}

/// Samples the shipped capsule's `integrated` evaluation uses (the
/// library's other evaluations give theirs in `Light::samples`).
pub const CAPSULE_SAMPLES: u32 = 16;

/// One light as the shading sees it: one sample, or several for an
/// integrated capsule (as many as its evaluation declares).
pub fn light_samples(l: &glaze_scene::Light, p: DVec3) -> Result<Vec<LightSample>, ReferenceError> {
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
    let get = |f: &str| l.values.get(f).map_or(0.0, |v| v[0]);
    let params = shading::FalloffParams {
        r0: get("r0"),
        epsilon: get("epsilon"),
        r_min: get("r_min"),
        r_max: get("r_max"),
    };
    let falloff = l.falloff.as_deref().unwrap_or("none");
    if shading::falloff(falloff, 1.0, &params).is_none() {
        return Err(ReferenceError::NoFormula(format!("falloff {falloff}")));
    }
    Ok(match l.kind_name.as_str() {
        "directional" => shading::directional(l.vec3("direction"), l.vec3("color")),
        "point" => shading::point(l.vec3("position"), l.vec3("color"), falloff, &params, p),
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

/// The shaded colour of one surface point of object `oi`.
pub fn shade(
    scene: &Scene,
    materials: &MaterialSet,
    oi: usize,
    p: DVec3,
    n: DVec3,
) -> Result<DVec3, ReferenceError> {
    let o = &scene.objects[oi];
    let v = (scene.camera.position - p).normalize();
    let mut samples: Vec<LightSample> = Vec::with_capacity(scene.lights.len());
    for l in &scene.lights {
        samples.extend(light_samples(l, p)?);
    }
    let surface = v3(&param(o, materials, "surface"));
    let model = |samples: &[LightSample]| -> Result<DVec3, ReferenceError> {
        Ok(match o.material.as_str() {
            "gooch" | "gooch-stages" => shading::gooch(n, v, surface, samples),
            "lambert" => shading::lambert(n, surface, samples),
            "gooch-classic" => match samples.first() {
                Some(s) => shading::gooch_classic(n, v, surface, s.l),
                None => {
                    return Err(ReferenceError::NoFormula(
                        "gooch-classic without its light".into(),
                    ));
                }
            },
            "gooch-rim" => {
                let m = materials.get("gooch-rim").expect("gooch-rim exists");
                let rim_on = m.feature("rim").is_some_and(|(i, _)| o.features[i] == 1);
                let mut c = shading::gooch(n, v, surface, samples);
                if rim_on {
                    c += shading::rim(
                        n,
                        v,
                        v3(&param(o, materials, "rim_color")),
                        param(o, materials, "rim_power")[0],
                    );
                }
                c
            }
            other => return Err(ReferenceError::NoFormula(other.to_string())),
        })
    };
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

/// An object's `stage` (pixel, vertex, flat) and `renormalize` feature
/// values; materials without them shade per pixel, renormalised.
fn stage_of<'a>(scene: &Scene, materials: &'a MaterialSet, oi: usize) -> (&'a str, bool) {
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

/// Renders `scene` at pixel centres.
pub fn render(scene: &Scene, materials: &MaterialSet) -> Result<ReferenceImage, ReferenceError> {
    for o in &scene.objects {
        if !KNOWN.contains(&o.material.as_str()) {
            return Err(ReferenceError::NoFormula(o.material.clone()));
        }
    }
    let (w, h) = (scene.output.width, scene.output.height);
    let view_proj: DMat4 = scene.camera.projection(scene.aspect()) * scene.camera.view();
    let inv = view_proj.inverse();
    let tris = world_triangles(scene);
    let ray = |x: f64, y: f64| {
        let ndc_x = 2.0 * x / w as f64 - 1.0;
        let ndc_y = 1.0 - 2.0 * y / h as f64;
        let a = inv * DVec4::new(ndc_x, ndc_y, 0.0, 1.0);
        let b = inv * DVec4::new(ndc_x, ndc_y, 1.0, 1.0);
        let (a, b) = (a.truncate() / a.w, b.truncate() / b.w);
        (a, (b - a).normalize())
    };
    let n_px = (w * h) as usize;
    let mut img = ReferenceImage {
        width: w,
        height: h,
        pixels: vec![scene.output.background; n_px],
        comparable: vec![true; n_px],
        object: vec![None; n_px],
    };
    for y in 0..h {
        for x in 0..w {
            let i = (y * w + x) as usize;
            let (cx, cy) = (x as f64 + 0.5, y as f64 + 0.5);
            let (o, d) = ray(cx, cy);
            let hit = nearest(o, d, &tris);
            let who = hit.as_ref().map(|h| tris[h.tri].object);
            // Flat shading gives each triangle its own colour, so for it
            // an edge between two triangles counts like a silhouette.
            let per_triangle = who.is_some_and(|o| stage_of(scene, materials, o).0 == "flat");
            let id = |h: Option<&Hit>| {
                h.map(|h| {
                    if per_triangle {
                        (tris[h.tri].object, h.tri)
                    } else {
                        (tris[h.tri].object, 0)
                    }
                })
            };
            let here = id(hit.as_ref());
            // A pixel whose neighbourhood (±0.01 px) sees something else is
            // on a silhouette: rasteriser and ray may disagree there.
            for (dx, dy) in [(-0.01, 0.0), (0.01, 0.0), (0.0, -0.01), (0.0, 0.01)] {
                let (o2, d2) = ray(cx + dx, cy + dy);
                if id(nearest(o2, d2, &tris).as_ref()) != here {
                    img.comparable[i] = false;
                }
            }
            if let Some(hit) = hit {
                let t = &tris[hit.tri];
                let b = hit.bary;
                let p = t.p[0] * b.x + t.p[1] * b.y + t.p[2] * b.z;
                let interp = t.n[0] * b.x + t.n[1] * b.y + t.n[2] * b.z;
                let (stage, renormalize) = stage_of(scene, materials, t.object);
                img.pixels[i] = match stage {
                    // Gouraud: shade the three vertices, interpolate.
                    "vertex" => {
                        let mut c = DVec3::ZERO;
                        for k in 0..3 {
                            c += b[k] * shade(scene, materials, t.object, t.p[k], t.n[k])?;
                        }
                        c
                    }
                    // Flat: the triangle's own normal, on the side of the
                    // interpolated one.
                    "flat" => {
                        let f = unit((t.p[1] - t.p[0]).cross(t.p[2] - t.p[0]));
                        let f = if f.dot(interp) < 0.0 { -f } else { f };
                        shade(scene, materials, t.object, p, f)?
                    }
                    _ if !renormalize => shade(scene, materials, t.object, p, interp)?,
                    _ => shade(scene, materials, t.object, p, unit(interp))?,
                };
                img.object[i] = Some(t.object);
            }
        }
    }
    Ok(img)
}
