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
use glaze_compile::{Manifest, Project};
use glaze_key::{Count, VariantKey};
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

fn lights_json(project: &Project, scene: &Scene) -> Vec<Value> {
    scene
        .lights
        .iter()
        .map(|l| json!({ "config": project.library.configs[l.slot].label, "fields": l.values }))
        .collect()
}

/// Material `m`'s preview scene for the page; `label` its first case;
/// `pool` the lights its light-count menus take the first n of, per
/// configuration.
pub fn material_json(
    project: &Project,
    m: &Material,
    scene: &Scene,
    label: &str,
    pool: &Scene,
) -> Value {
    let library = &project.library;
    let view_proj = scene.camera.projection(scene.aspect()) * scene.camera.view();
    let lights = lights_json(project, scene);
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
        // The orbit rebuilds view_proj from these as glam does
        // (look_at_rh, perspective_rh with depth in [0, 1]).
        "camera": {
            "position": scene.camera.position.to_array(),
            "target": scene.camera.target.to_array(),
            "up": scene.camera.up.to_array(),
            "fov_y_degrees": scene.camera.fov_y_degrees,
            "near": scene.camera.near,
            "far": scene.camera.far,
        },
        "background": scene.output.background.to_array(),
        "lights": lights,
        "pool": lights_json(project, pool),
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
    let lights = lights_json(project, scene);
    json!({ "label": label, "features": features, "lights": lights, "expected": expected })
}

/// The first `n` lights of each configuration of `pool`, in its order,
/// with `n` the most of that configuration any of `material`'s built
/// variants takes (none, for a material that takes no lights).
fn most_lights(pool: &Scene, project: &Project, manifest: &Manifest, material: &str) -> Scene {
    let most = |label: &str| {
        manifest
            .variants
            .iter()
            // The page draws exact and dynamic variants, not ubershaders.
            .filter(|v| v.material == material && v.key.output & VariantKey::ANY_FEATURES == 0)
            .filter_map(|v| match v.light_configs.get(label) {
                Some(Count::Exact(n)) => Some(*n),
                // A dynamic variant takes any count; the pool bounds it.
                Some(Count::Dynamic) => Some(u32::MAX),
                None => None,
            })
            .max()
            .unwrap_or(0)
    };
    let mut s = pool.clone();
    let mut taken = std::collections::BTreeMap::<usize, u32>::new();
    s.lights.retain(|l| {
        let n = taken.entry(l.slot).or_default();
        *n += 1;
        *n <= most(&project.library.configs[l.slot].label)
    });
    s
}

/// Whether any of `material`'s built variants takes lights.
fn takes_lights(manifest: &Manifest, material: &str) -> bool {
    manifest
        .variants
        .iter()
        .any(|v| v.material == material && !v.light_configs.is_empty())
}

/// What the live view reads for every concrete material of `project`:
/// `live/scenes.json` and glaze's render of each case (`live/*.png`) —
/// the default preview scene, one non-default feature value (the first
/// axis with another value the material allows), and for a material
/// that takes lights one light fewer and the most lights of the pool that
/// the build (`manifest`) covers — as (path under the gallery, bytes),
/// rendered with `gpu`.
pub fn files(
    project: &mut std::sync::Arc<Project>,
    manifest: &Manifest,
    gpu: glaze_runtime::Gpu,
) -> Result<(Files, glaze_runtime::Gpu), String> {
    let mut names: Vec<String> = project
        .materials
        .concrete()
        .map(|m| m.name.clone())
        .collect();
    names.sort();
    // Per material: its cases (label, scene) and its light pool.
    type Cases = Vec<(String, Scene)>;
    let mut cases: Vec<(String, Cases, Scene)> = Vec::new();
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
            let pool = crate::preview::parse(p, &m, crate::preview::pool_text(&m, LIVE_SIZE))?;
            if takes_lights(manifest, name) {
                if base.lights.len() > 1 {
                    let mut s = base.clone();
                    s.lights.truncate(1);
                    of.push(("one light".to_string(), s));
                }
                let most = most_lights(&pool, p, manifest, name);
                if most.lights.len() > base.lights.len() {
                    of.push((format!("{} lights", most.lights.len()), most));
                }
            }
            cases.push((name.clone(), of, pool));
        }
    }
    let mut renderer = glaze_render::Renderer::new(gpu, std::sync::Arc::clone(project));
    let mut files = Vec::new();
    let mut materials = Vec::new();
    let mut all: Vec<&Scene> = Vec::new();
    for (name, of, pool) in &cases {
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
        let mut mj = material_json(project, m, &of[0].1, &of[0].0, pool);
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
