//! The gallery's live view: what a static page needs to draw a material's
//! preview scene with the build's own variants on the browser's WebGPU
//! (`live.js`), and glaze's own render of the same scene, which the page
//! compares its picture against.
//!
//! Everything the page writes into buffers comes from here or from the
//! build's manifest — the scene's camera, lights (by configuration label,
//! fields by name), objects' transforms and meshes, each parameter's
//! declaration with its range, each texture's default as the 8-bit codes
//! glaze stores — so the page replicates the runtime's uniform layouts
//! (frame 112 bytes, object 144, lights by the manifest's struct layouts,
//! `MaterialParams` by the manifest's offsets) and nothing else.

use glam::DMat4;
use glaze_compile::Project;
use glaze_material::{Material, TextureSource};
use glaze_scene::{Mesh, MeshKind, Scene};
use serde_json::{Value, json};

fn cols(m: DMat4) -> Vec<f32> {
    m.as_mat4().to_cols_array().to_vec()
}

/// A built-in mesh as flat arrays (positions and normals interleaved by
/// the page into slot 0, uvs and tangents into slot 2).
pub fn mesh_json(m: &Mesh) -> Value {
    json!({
        "positions": m.positions.iter().flatten().collect::<Vec<_>>(),
        "normals": m.normals.iter().flatten().collect::<Vec<_>>(),
        "uvs": m.uvs.iter().flatten().collect::<Vec<_>>(),
        "tangents": m.tangents.iter().flatten().collect::<Vec<_>>(),
        "indices": m.indices,
    })
}

/// The built-in meshes the preview scenes draw, by name.
pub fn meshes_json(scenes: &[&Scene]) -> Value {
    let mut out = serde_json::Map::new();
    for s in scenes {
        for o in &s.objects {
            let name = MeshKind::NAMES[MeshKind::BUILT_IN
                .iter()
                .position(|k| *k == o.mesh)
                .expect("a preview draws built-in meshes")];
            out.entry(name)
                .or_insert_with(|| mesh_json(&Mesh::build(o.mesh)));
        }
    }
    Value::Object(out)
}

/// Material `m`'s preview scene for the page; `label` its first case.
pub fn material_json(project: &Project, m: &Material, scene: &Scene, label: &str) -> Value {
    let library = &project.library;
    let view_proj = scene.camera.projection(scene.aspect()) * scene.camera.view();
    let lights: Vec<Value> = scene
        .lights
        .iter()
        .map(|l| json!({ "config": library.configs[l.slot].label, "fields": l.values }))
        .collect();
    let counts: serde_json::Map<String, Value> = scene
        .light_counts()
        .into_iter()
        .map(|(slot, n)| (library.configs[slot].label.clone(), json!(n)))
        .collect();
    let objects: Vec<Value> = scene
        .objects
        .iter()
        .map(|o| {
            let mesh = MeshKind::NAMES[MeshKind::BUILT_IN
                .iter()
                .position(|k| *k == o.mesh)
                .expect("a preview draws built-in meshes")];
            json!({
                "mesh": mesh,
                "model": cols(o.transform),
                "normal": cols(o.transform.inverse().transpose()),
            })
        })
        .collect();
    let features: Vec<Value> = m
        .features
        .iter()
        .enumerate()
        .map(|(i, f)| {
            json!({
                "name": f.name,
                "values": f.values,
                "is_bool": f.is_bool,
                "default": f.values[f.default],
                "allowed": m.axis_values(i).iter().map(|&v| &f.values[v]).collect::<Vec<_>>(),
            })
        })
        .collect();
    let params: Vec<Value> = m
        .params
        .values()
        .map(|p| {
            json!({
                "name": p.name,
                "components": p.ty.components(),
                "default": p.default,
                "min": p.min,
                "max": p.max,
                "doc": p.doc,
            })
        })
        .collect();
    let textures: serde_json::Map<String, Value> = m
        .textures
        .values()
        .map(|t| {
            let codes = match &t.default {
                TextureSource::Constant(c) => {
                    Some(glaze_texture::Texels::constant(*c, t.color_space).rgba[0])
                }
                _ => None,
            };
            (
                t.name.clone(),
                json!({
                    "codes": codes,
                    "color_space": t.color_space.name(),
                    "filter": t.sampling.filter.name(),
                    "address": t.sampling.address.name(),
                }),
            )
        })
        .collect();
    json!({
        "name": m.name,
        "width": scene.output.width,
        "height": scene.output.height,
        "view_proj": cols(view_proj),
        "eye": scene.camera.position.as_vec3().to_array(),
        "background": scene.output.background.to_array(),
        "lights": lights,
        "counts": counts,
        "objects": objects,
        "features": features,
        "params": params,
        "textures": textures,
        "first": label,
    })
}

/// The page's script: per material section, a WebGPU canvas drawing the
/// preview scene with the variant its controls select, found by the
/// runtime's key fields (material, feature values, light counts per
/// configuration) in the build's manifest; sliders per numeric parameter,
/// a colour picker per colour, a toggle or menu per feature axis. Beside
/// it, how its picture compares with glaze's render (codes within 2).
pub const SCRIPT: &str = include_str!("live.js");

/// The side of the live view's canvases and of glaze's renders they are
/// compared with.
pub const LIVE_SIZE: u32 = 128;

/// Files to write: (path under the gallery, bytes).
pub type Files = Vec<(String, Vec<u8>)>;

/// A case of a material's live view: its scene and name.
fn case_json(m: &Material, label: &str, scene: &Scene, expected: &str, project: &Project) -> Value {
    let o = &scene.objects[0];
    let features: serde_json::Map<String, Value> = m
        .features
        .iter()
        .zip(&o.features)
        .map(|(f, &v)| (f.name.clone(), json!(f.values[v])))
        .collect();
    let lights: Vec<Value> = scene
        .lights
        .iter()
        .map(|l| json!({ "config": project.library.configs[l.slot].label, "fields": l.values }))
        .collect();
    json!({ "label": label, "features": features, "lights": lights, "expected": expected })
}

/// What the live view reads for every concrete material of `project`:
/// `live/scenes.json` and glaze's render of each case (`live/*.png`) —
/// the default preview scene, one non-default feature value (the first
/// axis with another value the material allows), and one light fewer —
/// as (path under the gallery, bytes), rendered with `gpu`.
pub fn files(
    project: &mut std::sync::Arc<Project>,
    gpu: glaze_runtime::Gpu,
) -> Result<(Files, glaze_runtime::Gpu), String> {
    let mut names: Vec<String> = project
        .materials
        .concrete()
        .map(|m| m.name.clone())
        .collect();
    names.sort();
    let mut cases: Vec<(String, Vec<(String, Scene)>)> = Vec::new();
    {
        let p = std::sync::Arc::make_mut(project);
        for name in &names {
            let m = p.materials.get(name).expect("listed").clone();
            let base = crate::preview::scene(p, &m, &[], LIVE_SIZE)?;
            let mut of = vec![("default".to_string(), base.clone())];
            let other = m.features.iter().enumerate().find_map(|(i, f)| {
                m.axis_values(i)
                    .into_iter()
                    .find(|&v| v != base.objects[0].features[i])
                    .map(|v| (f.name.clone(), f.values[v].clone()))
            });
            if let Some((axis, value)) = other {
                let s = crate::preview::scene(p, &m, &[(axis.clone(), value.clone())], LIVE_SIZE)?;
                of.push((format!("{axis}={value}"), s));
            }
            if base.lights.len() > 1 {
                let mut s = base.clone();
                s.lights.truncate(1);
                of.push(("one light".to_string(), s));
            }
            cases.push((name.clone(), of));
        }
    }
    let mut renderer = glaze_render::Renderer::new(gpu, std::sync::Arc::clone(project));
    let mut files = Vec::new();
    let mut materials = Vec::new();
    let mut all: Vec<&Scene> = Vec::new();
    for (name, of) in &cases {
        let m = project.materials.get(name).expect("listed");
        let mut cj = Vec::new();
        for (k, (label, s)) in of.iter().enumerate() {
            let (img, _) = renderer
                .render_display(s)
                .map_err(|e| format!("{name} {label}: {e}"))?;
            let rel = format!("live/{name}-{k}.png");
            files.push((rel.clone(), img.png()));
            cj.push(case_json(m, label, s, &rel, project));
            all.push(s);
        }
        let mut mj = material_json(project, m, &of[0].1, &of[0].0);
        mj["cases"] = Value::Array(cj);
        materials.push(mj);
    }
    let data = json!({ "materials": materials, "meshes": meshes_json(&all) });
    files.push((
        "live/scenes.json".into(),
        serde_json::to_vec(&data).map_err(|e| e.to_string())?,
    ));
    Ok((files, renderer.into_gpu()))
}
