//! A glaze scene in the engine's terms: objects with variant handles
//! resolved by feature and light names, lights by configuration name,
//! the camera's frame uniform.

use std::collections::HashMap;

use glaze_runtime::{FrameUniform, Materials};
use glaze_scene::{Camera, Scene};

use crate::engine::{Device, Frame, Light, Object, Targets};

fn cols(m: glam::DMat4) -> [f32; 16] {
    m.as_mat4().to_cols_array()
}

/// The scene's lights: configuration by name, the index among that
/// configuration's lights (file order), fields by name. `dark`: that
/// light's colour is zero.
pub fn lights(materials: &Materials, scene: &Scene, dark: Option<usize>) -> Vec<Light> {
    let library = &materials.project().library;
    let mut seen = HashMap::new();
    scene
        .lights
        .iter()
        .enumerate()
        .map(|(i, l)| {
            let n = seen.entry(l.slot).or_insert(0u32);
            let index = *n;
            *n += 1;
            let fields = l
                .values
                .iter()
                .map(|(f, v)| {
                    let off = dark == Some(i) && f == "color";
                    let v = v
                        .iter()
                        .map(|x| if off { 0.0 } else { *x as f32 })
                        .collect();
                    (f.clone(), v)
                })
                .collect();
            Light {
                config: library.configs[l.slot].id.clone(),
                index,
                fields,
            }
        })
        .collect()
}

/// The scene's objects, each variant resolved by name: its feature values
/// and the scene's light counts per configuration.
pub fn objects(
    materials: &mut Materials,
    scene: &Scene,
) -> Result<Vec<Object>, Box<dyn std::error::Error>> {
    let project = std::sync::Arc::clone(materials.project());
    let counts: Vec<(String, u32)> = scene
        .light_counts()
        .iter()
        .map(|&(slot, n)| (project.library.configs[slot].id.clone(), n))
        .collect();
    let counts: Vec<(&str, u32)> = counts.iter().map(|(c, n)| (c.as_str(), *n)).collect();
    let mut objects = Vec::new();
    for o in &scene.objects {
        let m = project
            .materials
            .get(&o.material)
            .ok_or_else(|| format!("no material `{}`", o.material))?;
        let features: Vec<(&str, &str)> = m
            .features
            .iter()
            .zip(&o.features)
            .map(|(f, &v)| (f.name.as_str(), f.values[v].as_str()))
            .collect();
        let handle = materials.material(&o.material)?;
        let variant = materials.variant_handle(handle, &features, &counts)?;
        let mut params = materials.params(variant)?;
        for (name, value) in &o.params {
            let v: Vec<f32> = value.iter().map(|x| *x as f32).collect();
            params.set(name, &v)?;
        }
        let mesh = o.mesh_data();
        objects.push(Object {
            vertices: mesh
                .positions
                .iter()
                .zip(&mesh.normals)
                .map(|(p, n)| [p[0], p[1], p[2], n[0], n[1], n[2]])
                .collect(),
            indices: mesh.indices.clone(),
            variant,
            model: cols(o.transform),
            params,
        });
    }
    Ok(objects)
}

/// The frame uniform of `camera` for an image of `aspect`.
pub fn frame_uniform(camera: &Camera, aspect: f64) -> FrameUniform {
    let view_proj = camera.projection(aspect) * camera.view();
    FrameUniform::new(cols(view_proj), camera.position.as_vec3().to_array())
}

/// The scene's background as the clear colour (linear: an sRGB target
/// encodes it on store).
pub fn clear(scene: &Scene) -> wgpu::Color {
    let bg = scene.output.background;
    wgpu::Color {
        r: bg.x,
        g: bg.y,
        b: bg.z,
        a: 1.0,
    }
}

/// Draws `scene` into the engine's own targets at the scene's size and
/// reads the colour back as RGBA8 codes.
pub fn draw_offscreen(
    materials: &mut Materials,
    device: &Device,
    scene: &Scene,
    dark: Option<usize>,
) -> Result<Vec<[u8; 4]>, Box<dyn std::error::Error>> {
    let format = device.color_format();
    let target = materials.target(crate::engine::target(format));
    let objects = objects(materials, scene)?;
    let frame = frame_uniform(&scene.camera, scene.aspect());
    let lights = lights(materials, scene, dark);
    let frame = Frame::new(materials, &objects, &frame, &lights)?;
    let targets = Targets::new(
        &device.device,
        format,
        scene.output.width,
        scene.output.height,
    );
    let color = targets.color.create_view(&Default::default());
    let depth = targets.depth.create_view(&Default::default());
    let mut encoder = device.device.create_command_encoder(&Default::default());
    frame.record(
        materials,
        target,
        &mut encoder,
        &color,
        &depth,
        clear(scene),
    )?;
    device.queue.submit([encoder.finish()]);
    Ok(targets.read(&device.device, &device.queue))
}
