//! An engine with its own device and an 8-bit sRGB + `Depth24Plus` target
//! draws the shipped materials through the embedding API, and the
//! picture matches glaze's f64 reference encoded the same way.

mod gpu_support;

use glaze_compile::Project;
use glaze_diag::ToDiagnostic;
use glaze_runtime::{EmbedError, Materials, RuntimeError};
use glaze_scene::Scene;
use glaze_viewer::engine::{Device, target};
use glaze_viewer::scene::draw_offscreen;
use gpu_support::{project, scene};

fn draw(
    project: &Project,
    scene: &Scene,
    device: &Device,
    dark: Option<usize>,
) -> Result<Vec<[u8; 4]>, Box<dyn std::error::Error>> {
    let mut materials = Materials::new(device.gpu()?, project.clone());
    draw_offscreen(&mut materials, device, scene, dark)
}

fn backends() -> Vec<(&'static str, Device)> {
    let mut out = Vec::new();
    for (name, b) in [
        ("vulkan", wgpu::Backends::VULKAN),
        ("gl", wgpu::Backends::GL),
    ] {
        let d = Device::open(b).unwrap_or_else(|| panic!("no {name} adapter"));
        out.push((name, d));
    }
    out
}

/// Every comparable pixel within one 8-bit code of the reference's sRGB
/// code (the GPU's f32 shading and its own sRGB conversion round where
/// the f64 reference does not); every light changes the picture.
fn check(name: &str) {
    let mut p = project();
    let s = scene(&mut p, &format!("gpu/{name}"));
    let reference = glaze_reference::render(&s, &p.materials).unwrap();
    let lit = reference.object.iter().filter(|o| o.is_some()).count();
    for (backend, device) in backends() {
        let codes = draw(&p, &s, &device, None).unwrap_or_else(|e| panic!("{name} {backend}: {e}"));
        let mut compared = 0;
        let mut exact = 0;
        for (i, got) in codes.iter().enumerate() {
            if !reference.comparable[i] {
                continue;
            }
            let want = reference.pixels[i]
                .to_array()
                .map(glaze_reference::encoding::srgb_code);
            for ch in 0..3 {
                let d = (i32::from(got[ch]) - i32::from(want[ch])).abs();
                assert!(
                    d <= 1,
                    "{name} {backend}: pixel {i} channel {ch}: engine code {} vs reference {} ",
                    got[ch],
                    want[ch]
                );
            }
            exact += usize::from(got[..3] == want[..]);
            compared += 1;
        }
        assert!(
            compared > lit / 2 && lit > 100,
            "{name} {backend}: compared {compared} of {lit} lit pixels"
        );
        for l in 0..s.lights.len() {
            let dark = draw(&p, &s, &device, Some(l)).unwrap();
            let changed = codes
                .iter()
                .zip(&dark)
                .filter(|(a, b)| a[..3].iter().zip(&b[..3]).any(|(x, y)| x.abs_diff(*y) > 2))
                .count();
            assert!(
                changed >= 20,
                "{name} {backend}: light {l} changes only {changed} pixels"
            );
        }
        eprintln!(
            "{name} {backend} ({:?}): {compared} pixels within one code, {exact} exact",
            device.color_format()
        );
    }
}

#[test]
fn gooch_rim_sphere_matches_the_reference() {
    check("gooch-rim-sphere.toml");
}

#[test]
fn several_materials_and_parameters_match_the_reference() {
    check("lambert-several-objects.toml");
}

#[test]
fn spot_falloffs_match_the_reference() {
    check("spot-both-falloffs.toml");
}

#[test]
fn vertex_stage_matches_the_reference() {
    check("stage-vertex-true.toml");
}

/// The same variant for two targets: two pipelines, one module, one
/// compile; the same target description twice: one handle.
#[test]
fn two_targets_share_the_variant() {
    let p = project();
    let d = Device::open(wgpu::Backends::VULKAN).unwrap();
    let mut m = Materials::new(d.gpu().unwrap(), p.clone());
    let gooch = m.material("gooch").unwrap();
    let v = m.variant_handle(gooch, &[], &[("directional", 1)]).unwrap();
    let a = m.target(target(wgpu::TextureFormat::Bgra8UnormSrgb));
    let b = m.target(target(wgpu::TextureFormat::Rgba16Float));
    assert_eq!(a, m.target(target(wgpu::TextureFormat::Bgra8UnormSrgb)));
    assert_ne!(a, b);
    let pa = m.pipeline(v, a).unwrap().clone();
    let pb = m.pipeline(v, b).unwrap().clone();
    assert_ne!(pa, pb);
    assert_eq!(m.pipeline(v, a).unwrap(), &pa, "looked up, not made again");
    assert_eq!(m.cache().stats().compiled, 1);
    assert_eq!(m.cache().len(), 1);
    assert_eq!(m.pipelines_made(), 2);
    // Resolving the same variant again gives the same handle.
    let again = m.variant_handle(gooch, &[], &[("directional", 1)]).unwrap();
    assert_eq!(again, v);
    // Another instance's handle is refused, never taken for its own.
    let mut other = Materials::new(d.gpu().unwrap(), p.clone());
    let lambert = other.material("lambert").unwrap();
    let w = other
        .variant_handle(lambert, &[], &[("directional", 1)])
        .unwrap();
    let t = other.target(target(wgpu::TextureFormat::Bgra8UnormSrgb));
    assert!(matches!(
        m.pipeline(w, a),
        Err(RuntimeError::Embed(EmbedError::ForeignHandle))
    ));
    assert!(matches!(
        m.cached_pipeline(v, t),
        Err(EmbedError::ForeignHandle)
    ));
    assert!(matches!(m.cached_pipeline(v, a), Ok(Some(_))));
    assert!(other.pipeline(w, t).is_ok());
}

/// Regression (#31, item 17): `Materials` borrowed its `Project`, so an
/// engine could not keep the two in one struct without a leak or
/// self-reference. It shares the project now: an engine struct holding
/// both is `'static + Send`, and the materials keep working after the
/// engine lets go of its own share.
#[test]
fn an_engine_keeps_its_project_and_materials_in_one_struct() {
    use std::sync::Arc;
    struct Engine {
        project: Arc<Project>,
        materials: Materials,
    }
    fn owned<T: 'static + Send>(_: &T) {}
    let d = Device::open(wgpu::Backends::VULKAN).unwrap();
    let project = Arc::new(project());
    let engine = Engine {
        materials: Materials::new(d.gpu().unwrap(), Arc::clone(&project)),
        project,
    };
    owned(&engine);
    assert_eq!(Arc::strong_count(&engine.project), 2, "shared, not copied");
    assert!(Arc::ptr_eq(&engine.project, engine.materials.project()));
    let Engine {
        project,
        mut materials,
    } = engine;
    drop(project);
    let gooch = materials.material("gooch").unwrap();
    let v = materials
        .variant_handle(gooch, &[], &[("directional", 1)])
        .unwrap();
    let t = materials.target(target(wgpu::TextureFormat::Bgra8UnormSrgb));
    assert!(materials.pipeline(v, t).is_ok());
    assert_eq!(Arc::strong_count(materials.project()), 1);
}

/// A name the material does not have is a typed error naming the nearest
/// one, and its diagnostic points at the material's file.
#[test]
fn misspelled_names_are_located_errors() {
    let p = project();
    let d = Device::open(wgpu::Backends::VULKAN).unwrap();
    let mut m = Materials::new(d.gpu().unwrap(), p.clone());
    let err = m.material("goch").unwrap_err();
    assert!(err.to_string().contains("did you mean `gooch`"), "{err}");
    let rim = m.material("gooch-rim").unwrap();
    let embed = |e: RuntimeError| match e {
        RuntimeError::Embed(e) => e,
        other => panic!("not an embedding error: {other}"),
    };
    let e = embed(m.variant_handle(rim, &[("rimm", "true")], &[]).unwrap_err());
    assert!(matches!(e, EmbedError::UnknownFeature { .. }), "{e}");
    assert!(e.to_string().contains("did you mean `rim`"), "{e}");
    let shown = p.sources.render(&[e.to_diagnostic()]);
    assert!(shown.contains("gooch-rim.toml"), "{shown}");
    let e = embed(m.variant_handle(rim, &[("rim", "yes")], &[]).unwrap_err());
    assert!(
        e.to_string().contains("`true`") && e.to_string().contains("`false`"),
        "{e}"
    );
    let shown = p.sources.render(&[e.to_diagnostic()]);
    assert!(
        shown.contains("gooch-rim.toml:"),
        "located at the feature: {shown}"
    );
    let e = embed(m.variant_handle(rim, &[], &[("pointt", 1)]).unwrap_err());
    assert!(e.to_string().contains("did you mean `point`"), "{e}");
    let v = m
        .variant_handle(rim, &[("rim", "true")], &[("point", 1)])
        .unwrap();
    let mut params = m.params(v).unwrap();
    assert!(matches!(
        params.set("rim_colr", &[1.0, 0.0, 0.0]),
        Err(EmbedError::UnknownParam { .. })
    ));
    assert!(matches!(
        params.set("rim_color", &[1.0]),
        Err(EmbedError::ParamValue { .. })
    ));
    assert!(matches!(
        params.set("rim_color", &[f32::NAN, 0.0, 0.0]),
        Err(EmbedError::ParamValue { .. })
    ));
    let e = params.set("rim_power", &[100.0]).unwrap_err();
    assert!(e.to_string().contains("outside its range 0.5..=16"), "{e}");
    assert!(params.set("rim_power", &[4.0]).is_ok());
    let mut blocks = m.lights(v).unwrap();
    assert_eq!(blocks.len(), 1);
    assert!(matches!(
        blocks[0].set(0, "positon", &[0.0; 3]),
        Err(EmbedError::UnknownLightField { .. })
    ));
    assert!(matches!(
        blocks[0].set(1, "position", &[0.0; 3]),
        Err(EmbedError::LightValue { .. })
    ));
    assert!(blocks[0].set(0, "position", &[1.0, 2.0, 3.0]).is_ok());
}

/// What the runtime does besides drawing works through the embedding API
/// the same: a prewarm from an offline build leaves nothing to compile,
/// and a miss is logged for `glaze build --variants`.
#[test]
fn prewarm_and_miss_log_work_through_handles() {
    let p = project();
    let dir = std::env::temp_dir().join(format!("glaze-engine-prewarm-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let out = glaze_compile::build(
        &p,
        &glaze_compile::BuildOptions {
            only: Some(vec!["gooch-rim".into()]),
            ..glaze_compile::BuildOptions::new(
                glaze_compile::LightSpec::parse("directional=1,point=0..2", &p.library).unwrap(),
            )
        },
    )
    .unwrap_or_else(|d| panic!("{}", p.sources.render(&d)));
    out.write(&dir).unwrap();
    let d = Device::open(wgpu::Backends::VULKAN).unwrap();
    let mut m = Materials::new(d.gpu().unwrap(), p.clone());
    let loaded = m.prewarm(&dir).unwrap();
    assert_eq!(
        loaded, 7,
        "2 feature values x 3 point counts, and the ubershader (rim read at run time)"
    );
    let rim = m.material("gooch-rim").unwrap();
    let t = m.target(target(wgpu::TextureFormat::Bgra8UnormSrgb));
    for on in ["true", "false"] {
        let v = m
            .variant_handle(rim, &[("rim", on)], &[("directional", 1), ("point", 2)])
            .unwrap();
        m.pipeline(v, t).unwrap();
    }
    assert_eq!(m.cache().stats().compiled, 0, "all prewarmed");
    assert!(m.cache().miss_log().variants.is_empty());
    let lambert = m.material("lambert").unwrap();
    m.variant_handle(lambert, &[], &[("directional", 1)])
        .unwrap();
    assert_eq!(m.cache().stats().compiled, 1);
    let log = m.cache().miss_log();
    assert_eq!(log.variants.len(), 1);
    assert_eq!(log.variants[0].material, "lambert");
    let _ = std::fs::remove_dir_all(&dir);
}

/// What an engine gets wrong is said in the engine's words, at what the
/// project wrote: a material-wide mistake points at the material's
/// declaration (never the comment on line 1), a configuration given twice
/// is named (not its key slot), counts agree in number, a NaN is called
/// what it is. Each rendered diagnostic is snapshotted.
#[test]
fn embedding_mistakes_are_named_and_located_as_written() {
    let p = project();
    let d = Device::open(wgpu::Backends::VULKAN).unwrap();
    let mut m = Materials::new(d.gpu().unwrap(), p.clone());
    let embed = |e: RuntimeError| match e {
        RuntimeError::Embed(e) => e,
        other => panic!("not an embedding error: {other}"),
    };
    let rim = m.material("gooch-rim").unwrap();
    let classic = m.material("gooch-classic").unwrap();
    let gooch = m.material("gooch").unwrap();
    let cases: Vec<(&str, EmbedError)> = vec![
        (
            "unknown-feature",
            embed(m.variant_handle(rim, &[("rimm", "true")], &[]).unwrap_err()),
        ),
        (
            "shadowed",
            embed(
                m.variant_handle(gooch, &[], &[("directional:hard", 1)])
                    .unwrap_err(),
            ),
        ),
        (
            "light-given-twice",
            embed(
                m.variant_handle(gooch, &[], &[("point", 1), ("point", 2)])
                    .unwrap_err(),
            ),
        ),
        (
            "exactly-one-light",
            embed(
                m.variant_handle(classic, &[], &[("directional", 2)])
                    .unwrap_err(),
            ),
        ),
    ];
    // Paths as the repository names them, wherever it is checked out.
    let root = format!("{}/../../", env!("CARGO_MANIFEST_DIR"));
    for (name, e) in &cases {
        let shown = p.sources.render(&[e.to_diagnostic()]).replace(&root, "");
        // A located diagnostic points past the file's leading comment.
        if shown.contains("┌─") {
            assert!(!shown.contains(".toml:1:"), "{name}: {shown}");
        }
        insta::with_settings!({ snapshot_suffix => *name, prepend_module_to_snapshot => false }, {
            insta::assert_snapshot!("embed", shown);
        });
    }
    let twice = cases[2].1.to_string();
    assert!(
        twice.contains("`point`") && !twice.contains("slot"),
        "{twice}"
    );
    let one = cases[3].1.to_string();
    assert!(one.contains("takes exactly 1 light in total"), "{one}");
    // A parameter that is NaN, past a bound.
    let v = m
        .variant_handle(rim, &[("rim", "true")], &[("point", 1)])
        .unwrap();
    let mut params = m.params(v).unwrap();
    let e = params
        .set("rim_power", &[f32::NAN])
        .unwrap_err()
        .to_string();
    assert!(e.contains("NaN is not a finite number"), "{e}");
    assert!(!e.contains("..="), "{e}");
    let e = params
        .set("rim_power", &[f32::INFINITY])
        .unwrap_err()
        .to_string();
    assert!(e.contains("inf is not a finite number"), "{e}");
}

/// The picture's RGBA8 codes and how many pixels are not black.
type Picture = (Vec<[u8; 4]>, usize);

/// docs/embedding.md's complete loop, run: the block between the markers
/// is the document's, word for word (`tests/docs.rs` checks), on a
/// lavapipe device of the engine's own, into a target of its own. Every
/// light it sets lights the sphere — the document's lights used to be
/// black (their `r0` started at 0) — and each one changes the picture.
fn documented_loop(dark: Option<usize>) -> Result<Picture, Box<dyn std::error::Error>> {
    use glaze_compile::{LoadOptions, Project};
    use glaze_runtime::{Depth, FrameUniform, Gpu, Materials, ObjectUniform, TargetDesc};
    use std::sync::Arc;
    use wgpu::util::DeviceExt;
    std::env::set_current_dir(gpu_support::root())?;
    let engine = Device::open(wgpu::Backends::VULKAN).ok_or("no Vulkan adapter")?;
    let (adapter, device, queue) = (&engine.adapter, &engine.device, &engine.queue);
    let (view_proj, eye) = camera();
    let model_matrix = glam::Mat4::from_scale(glam::Vec3::splat(0.8)).to_cols_array();
    // embedding.md: begin
    // The materials share the project: an engine may keep both in one struct.
    let project = Arc::new(
        Project::load(&LoadOptions::new("materials", "templates"))
            .unwrap_or_else(|report| panic!("{}", report.render())),
    );
    let mut materials = Materials::new(
        Gpu::from_device(adapter, device.clone(), queue.clone())?,
        Arc::clone(&project),
    );

    // Once, outside the frame loop: handles by name. A misspelt name is an
    // `EmbedError` naming the nearest one; `e.render(&project)` shows it at
    // the material's file, line and column.
    let target = materials.target(
        TargetDesc::new(wgpu::TextureFormat::Rgba8UnormSrgb)
            .with_depth(Depth::less(wgpu::TextureFormat::Depth24Plus)),
    );
    let rim = materials.material("gooch-rim")?;
    let variant =
        materials.variant_handle(rim, &[("rim", "true")], &[("directional", 1), ("point", 2)])?;

    // What the variant reads, written by name and checked against the
    // material (components, range) and the light struct naga laid out.
    // Lights start at the scene format's defaults (white, r0 = 1).
    let mut params = materials.params(variant)?;
    params.set("rim_power", &[4.0])?;
    let material_group = materials.material_bind_group(variant, &params)?; // hoisted values evaluated here
    let mut lights = materials.lights(variant)?; // one block per light kind
    let library = &materials.project().library;
    let (directional, point) = (
        library.config("directional").unwrap().0,
        library.config("point").unwrap().0,
    );
    for block in &mut lights {
        if let Some(i) = block.index(directional, 0) {
            block.set(i, "direction", &[-0.5, -0.5, -1.0])?;
        }
        for k in 0..2 {
            if let Some(i) = block.index(point, k) {
                block.set(i, "position", &[1.5 - 3.0 * k as f32, 1.5, 2.0])?;
                block.set(i, "color", &[0.6, 0.6, 0.6])?;
            }
        }
    }
    let layouts = materials.bind_group_layouts(variant)?;
    let frame_buf = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
        label: Some("frame"),
        contents: &FrameUniform::new(view_proj, eye).bytes(),
        usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
    });
    let light_bufs: Vec<(u32, wgpu::Buffer)> = lights
        .iter()
        .map(|b| {
            (
                b.binding,
                device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                    label: Some(&b.kind),
                    contents: b.bytes(),
                    usage: b.usage() | wgpu::BufferUsages::COPY_DST,
                }),
            )
        })
        .collect();
    let mut entries = vec![wgpu::BindGroupEntry {
        binding: 0,
        resource: frame_buf.as_entire_binding(),
    }];
    entries.extend(light_bufs.iter().map(|(binding, b)| wgpu::BindGroupEntry {
        binding: *binding,
        resource: b.as_entire_binding(),
    }));
    let frame_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
        label: Some("frame"),
        layout: layouts.frame,
        entries: &entries,
    });
    let object_buf = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
        label: Some("object"),
        contents: &ObjectUniform::new(model_matrix).bytes(),
        usage: wgpu::BufferUsages::UNIFORM,
    });
    let object_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
        label: Some("object"),
        layout: layouts.object,
        entries: &[wgpu::BindGroupEntry {
            binding: 0,
            resource: object_buf.as_entire_binding(),
        }],
    });
    // embedding.md: end

    // The test's own: one light darkened, a sphere, one frame offscreen.
    if let Some(k) = dark {
        let order = [(directional, 0), (point, 0), (point, 1)];
        let (slot, n) = order[k];
        for (block, (_, buf)) in lights.iter_mut().zip(&light_bufs) {
            if let Some(i) = block.index(slot, n) {
                block.set(i, "color", &[0.0; 3])?;
                queue.write_buffer(buf, 0, block.bytes());
            }
        }
    }
    let pipeline = materials.pipeline(variant, target)?.clone();
    let groups = [
        Some(&frame_group),
        material_group.as_ref(),
        Some(&object_group),
    ];
    let codes = draw_sphere(&engine, &pipeline, &groups, model_matrix);
    let covered = codes.iter().filter(|c| c[..3] != [0, 0, 0]).count();
    Ok((codes, covered))
}

/// One frame of a sphere at `model` into a 64 x 64 `Rgba8UnormSrgb`
/// target of the engine's own, with these bind groups; its codes.
fn draw_sphere(
    engine: &Device,
    pipeline: &wgpu::RenderPipeline,
    groups: &[Option<&wgpu::BindGroup>; 3],
    model_matrix: [f32; 16],
) -> Vec<[u8; 4]> {
    use glaze_runtime::ObjectUniform;
    use wgpu::util::DeviceExt;
    let (device, queue) = (&engine.device, &engine.queue);
    let mesh = glaze_scene::Mesh::build(glaze_scene::MeshKind::Sphere);
    let vertices: Vec<[f32; 6]> = mesh
        .positions
        .iter()
        .zip(&mesh.normals)
        .map(|(p, n)| [p[0], p[1], p[2], n[0], n[1], n[2]])
        .collect();
    let vertex_buf = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
        label: Some("vertices"),
        contents: bytemuck::cast_slice(&vertices),
        usage: wgpu::BufferUsages::VERTEX,
    });
    let instance_buf = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
        label: Some("instances"),
        contents: &ObjectUniform::new(model_matrix).instance_bytes(),
        usage: wgpu::BufferUsages::VERTEX,
    });
    let index_buf = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
        label: Some("indices"),
        contents: bytemuck::cast_slice(&mesh.indices),
        usage: wgpu::BufferUsages::INDEX,
    });
    let targets =
        glaze_viewer::engine::Targets::new(device, wgpu::TextureFormat::Rgba8UnormSrgb, 64, 64);
    let color = targets.color.create_view(&Default::default());
    let depth = targets.depth.create_view(&Default::default());
    let mut encoder = device.create_command_encoder(&Default::default());
    {
        let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("documented loop"),
            color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                view: &color,
                depth_slice: None,
                resolve_target: None,
                ops: wgpu::Operations {
                    load: wgpu::LoadOp::Clear(wgpu::Color::BLACK),
                    store: wgpu::StoreOp::Store,
                },
            })],
            depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                view: &depth,
                depth_ops: Some(wgpu::Operations {
                    load: wgpu::LoadOp::Clear(1.0),
                    store: wgpu::StoreOp::Store,
                }),
                stencil_ops: None,
            }),
            ..Default::default()
        });
        pass.set_pipeline(pipeline);
        for (i, g) in groups.iter().enumerate() {
            if let Some(g) = g {
                pass.set_bind_group(i as u32, *g, &[]);
            }
        }
        pass.set_vertex_buffer(0, vertex_buf.slice(..));
        pass.set_vertex_buffer(1, instance_buf.slice(..));
        pass.set_index_buffer(index_buf.slice(..), wgpu::IndexFormat::Uint32);
        pass.draw_indexed(0..mesh.indices.len() as u32, 0, 0..1);
    }
    queue.submit([encoder.finish()]);
    targets.read(device, queue)
}

/// A camera at (0, 0, 3) looking at the origin, WebGPU's clip space.
fn camera() -> ([f32; 16], [f32; 3]) {
    let eye = glam::Vec3::new(0.0, 0.0, 3.0);
    let view = glam::Mat4::look_at_rh(eye, glam::Vec3::ZERO, glam::Vec3::Y);
    let proj = glam::Mat4::perspective_rh(50f32.to_radians(), 1.0, 0.1, 100.0);
    ((proj * view).to_cols_array(), eye.to_array())
}

#[test]
fn the_documented_loop_lights_what_it_draws() {
    let (all, covered) = documented_loop(None).unwrap();
    // The sphere covers about a third of the 64 x 64 target.
    assert!(covered > 800, "only {covered} pixels lit");
    for k in 0..3 {
        let (dark, _) = documented_loop(Some(k)).unwrap();
        let changed = all
            .iter()
            .zip(&dark)
            .filter(|(a, b)| a[..3].iter().zip(&b[..3]).any(|(x, y)| x.abs_diff(*y) > 2))
            .count();
        assert!(
            changed >= 100,
            "light {k} changes only {changed} of {covered} pixels"
        );
    }
}

/// Each misuse the embedding API can see is a typed error before wgpu
/// sees it: another `Materials`' material handle, parameter bytes of one
/// material bound as another's, the light blocks of a variant whose
/// counts are dynamic, blocks sized for other counts than a variant's.
#[test]
fn misuse_is_a_typed_error_before_the_gpu_sees_it() {
    let p = project();
    let d = Device::open(wgpu::Backends::VULKAN).unwrap();
    let mut m = Materials::new(d.gpu().unwrap(), p.clone());
    let other = Materials::new(d.gpu().unwrap(), p.clone());
    let embed = |e: RuntimeError| match e {
        RuntimeError::Embed(e) => e,
        other => panic!("not an embedding error: {other}"),
    };
    // A material handle of another instance is refused, not taken for
    // whichever material has its index here.
    let theirs = other.material("lambert").unwrap();
    let e = embed(
        m.variant_handle(theirs, &[], &[("directional", 1)])
            .unwrap_err(),
    );
    assert!(matches!(e, EmbedError::ForeignHandle), "{e}");
    // Parameter bytes are bound only to a variant that reads their layout.
    let gooch = m.material("gooch").unwrap();
    let lambert = m.material("lambert").unwrap();
    let g = m.variant_handle(gooch, &[], &[("directional", 1)]).unwrap();
    let l = m
        .variant_handle(lambert, &[], &[("directional", 1)])
        .unwrap();
    let lambert_params = m.params(l).unwrap();
    let e = embed(m.material_bind_group(g, &lambert_params).unwrap_err());
    assert!(matches!(e, EmbedError::ParamsOfAnother { .. }), "{e}");
    assert!(m.material_bind_group(l, &lambert_params).is_ok());
    let g2 = m.variant_handle(gooch, &[], &[("directional", 2)]).unwrap();
    assert!(
        m.material_bind_group(g2, &m.params(g).unwrap()).is_ok(),
        "two variants of one material read the same parameters"
    );
    // Nine point lights: past gooch's exact threshold, counted at run time.
    let dynamic = m.variant_handle(gooch, &[], &[("point", 9)]).unwrap();
    let e = m.lights(dynamic).unwrap_err();
    assert!(matches!(e, EmbedError::DynamicLights { .. }), "{e}");
    assert!(e.to_string().contains("lights_for"), "{e}");
    let blocks = m.lights_for(dynamic, &[("point", 9)]).unwrap();
    assert_eq!(blocks.len(), 1);
    assert!(blocks[0].storage);
    assert_eq!(blocks[0].len(), 9);
    let blocks = m.lights_for(dynamic, &[("point", 12)]).unwrap();
    assert_eq!(
        blocks[0].len(),
        12,
        "a dynamic block holds the frame's lights"
    );
    // An exact variant's blocks hold exactly its counts.
    let e = m.lights_for(g, &[("directional", 3)]).unwrap_err();
    assert!(
        matches!(
            e,
            EmbedError::LightCount {
                exact: 1,
                given: 3,
                ..
            }
        ),
        "{e}"
    );
    // A block starts at the scene format's defaults: white, r0 = 1.
    let blocks = m.lights(g).unwrap();
    let info = m.info(g).unwrap();
    let layout = &info.light_layouts[0];
    let color = layout.fields.iter().find(|f| f.0 == "color").unwrap().1 as usize;
    let bytes = blocks[0].bytes();
    let read = |at: usize| f32::from_le_bytes(bytes[at..at + 4].try_into().unwrap());
    assert_eq!([read(color), read(color + 4), read(color + 8)], [1.0; 3]);
    // A rendered mistake names the material's file without glaze-diag.
    let e = m
        .variant_handle(gooch, &[("rimm", "true")], &[])
        .unwrap_err();
    let shown = e.render(&p);
    assert!(
        shown.contains("gooch.toml:") && shown.contains("no feature `rimm`"),
        "{shown}"
    );
}

/// Regression (#31, item 14): the layouts declared no
/// `min_binding_size`, so a light buffer too small for its variant was
/// accepted when its bind group was made and failed, uncaptured, at
/// draw. Each buffer binding now declares the least size its variant's
/// type needs: a short buffer is refused at `create_bind_group`, while
/// blocks from the writers — a dynamic one included, even with no lights
/// — are accepted.
#[test]
fn layouts_declare_each_buffer_s_least_size() {
    use glaze_runtime::{FRAME_SIZE, LightBlock};
    use wgpu::util::DeviceExt;
    let p = project();
    let d = Device::open(wgpu::Backends::VULKAN).unwrap();
    let mut m = Materials::new(d.gpu().unwrap(), p);
    let gooch = m.material("gooch").unwrap();
    let buffer = |bytes: &[u8], usage| {
        d.device
            .create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: None,
                contents: bytes,
                usage,
            })
    };
    let frame = buffer(&[0u8; FRAME_SIZE], wgpu::BufferUsages::UNIFORM);
    // The frame group with these light blocks: the error wgpu gives when
    // the group is made, if any.
    let group = |m: &Materials, v, blocks: &[LightBlock], short: bool| {
        let buffers: Vec<wgpu::Buffer> = blocks
            .iter()
            .map(|b| {
                let bytes = b.bytes();
                buffer(if short { &bytes[..16] } else { bytes }, b.usage())
            })
            .collect();
        let mut entries = vec![wgpu::BindGroupEntry {
            binding: 0,
            resource: frame.as_entire_binding(),
        }];
        for (b, buf) in blocks.iter().zip(&buffers) {
            entries.push(wgpu::BindGroupEntry {
                binding: b.binding,
                resource: buf.as_entire_binding(),
            });
        }
        let layouts = m.bind_group_layouts(v).unwrap();
        m.gpu
            .scoped(|| {
                d.device.create_bind_group(&wgpu::BindGroupDescriptor {
                    label: None,
                    layout: layouts.frame,
                    entries: &entries,
                })
            })
            .err()
    };
    // Two point lights: a 2-light uniform array, more than 16 bytes.
    let exact = m.variant_handle(gooch, &[], &[("point", 2)]).unwrap();
    let blocks = m.lights(exact).unwrap();
    assert!(blocks[0].bytes().len() > 16);
    assert_eq!(group(&m, exact, &blocks, false), None);
    let e = group(&m, exact, &blocks, true).expect("a short light buffer refused");
    assert!(e.to_string().contains("less than minimum"), "{e}");
    // A dynamic variant's block for a frame with no lights of the kind
    // still holds one light's room, so it binds.
    let dynamic = m.variant_handle(gooch, &[], &[("point", 9)]).unwrap();
    for n in [0, 1, 9] {
        let blocks = m.lights_for(dynamic, &[("point", n)]).unwrap();
        assert_eq!(blocks[0].len(), n);
        assert_eq!(group(&m, dynamic, &blocks, false), None, "{n} lights");
    }
    let blocks = m.lights_for(dynamic, &[("point", 4)]).unwrap();
    assert!(group(&m, dynamic, &blocks, true).is_some(), "short storage");
}

/// Regression (#31, item 16): the fallback answered only a `VariantKey`,
/// with no way to a handle or a pipeline, so an engine could not use it.
/// `variant_handle_served` answers the dynamic variant's handle while the
/// exact one compiles on the worker, and the exact handle once it is
/// ready; both draw through the same pipeline lookup.
#[test]
fn an_engine_draws_with_the_fallback_while_the_exact_variant_compiles() {
    use glaze_runtime::{MaterialsOptions, Served};
    let p = project();
    let d = Device::open(wgpu::Backends::VULKAN).unwrap();
    let options = MaterialsOptions {
        fallback: true,
        ..Default::default()
    };
    let mut m = Materials::with_options(d.gpu().unwrap(), p, options);
    let gooch = m.material("gooch").unwrap();
    let t = m.target(target(wgpu::TextureFormat::Bgra8UnormSrgb));
    // Nine point lights: the dynamic variant, compiled before the loop.
    let dynamic = m.variant_handle(gooch, &[], &[("point", 9)]).unwrap();
    let (served, how) = m
        .variant_handle_served(gooch, &[], &[("point", 2)])
        .unwrap();
    let Served::Fallback { exact } = how else {
        panic!("not a fallback: {how:?}");
    };
    assert!(exact.contains("point"), "{exact}");
    assert_eq!(served, dynamic, "the dynamic variant's own handle");
    assert!(m.pipeline(served, t).is_ok());
    assert_eq!(m.lights_for(served, &[("point", 2)]).unwrap()[0].len(), 2);
    m.wait_compiled().unwrap();
    let (ready, how) = m
        .variant_handle_served(gooch, &[], &[("point", 2)])
        .unwrap();
    assert_eq!(how, Served::Cached);
    assert_ne!(ready, dynamic);
    assert_eq!(m.lights(ready).unwrap()[0].len(), 2, "exact counts");
    assert!(m.pipeline(ready, t).is_ok());
    // Without the fallback the same call compiles the exact variant now.
    let mut plain = Materials::new(d.gpu().unwrap(), project());
    let gooch = plain.material("gooch").unwrap();
    let (_, how) = plain
        .variant_handle_served(gooch, &[], &[("point", 2)])
        .unwrap();
    assert_eq!(how, Served::Compiled);
}

/// An engine binds a textured variant's textures through the embedding
/// API: without them `material_bind_group` is the typed `MissingTexture`
/// error naming the parameter (never a wgpu validation failure); with a
/// view and sampler made by the runtime's `upload_texture` and
/// `create_sampler`, the group is made and the pipeline reads slot 2.
#[test]
fn an_engine_binds_a_textured_variant_s_textures() {
    let d = Device::open(wgpu::Backends::VULKAN).unwrap();
    let mut m = Materials::new(d.gpu().unwrap(), project());
    let lt = m.material("lambert-texture").unwrap();
    let v = m.variant_handle(lt, &[], &[("directional", 1)]).unwrap();
    let params = m.params(v).unwrap();
    match m.material_bind_group(v, &params).unwrap_err() {
        RuntimeError::Embed(EmbedError::MissingTexture { texture, .. }) => {
            assert_eq!(texture, "albedo")
        }
        other => panic!("{other}"),
    }
    let texels =
        glaze_texture::Texels::constant([0.5, 0.25, 1.0, 1.0], glaze_material::ColorSpace::Srgb);
    let gpu = d.gpu().unwrap();
    let t = glaze_runtime::upload_texture(
        &gpu,
        &texels,
        glaze_material::ColorSpace::Srgb,
        false,
        "albedo",
    )
    .unwrap();
    let sampler = glaze_runtime::create_sampler(&gpu, glaze_material::Sampling::default());
    let group = m
        .material_bind_group_textured(v, &params, &[("albedo", &t.view, &sampler)])
        .unwrap();
    assert!(group.is_some());
    let info = m.info(v).unwrap();
    assert!(info.shape.attributes.uv && !info.shape.attributes.tangent);
    let target = m.target(target(wgpu::TextureFormat::Bgra8UnormSrgb));
    assert!(m.pipeline(v, target).is_ok());
}

/// A feature combination with no variant yet: the engine is handed the
/// material's ubershader at once (`Served::Ubershader`), its parameter
/// bytes carry the object's feature values (`params_served`), its
/// pipeline for the eager target is the one made with it, and the exact
/// variant arrives from the workers.
#[test]
fn an_engine_draws_a_new_feature_combination_with_the_ubershader() {
    use glaze_runtime::{MaterialsOptions, Served};
    let p = project();
    let dir = std::env::temp_dir().join(format!("glaze-engine-uber-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let lights = glaze_compile::LightSpec::parse("point=0..4", &p.library).unwrap();
    let rim_material = p.materials.get("gooch-rim").unwrap();
    let index = p
        .materials
        .concrete()
        .position(|m| m.name == "gooch-rim")
        .unwrap() as u32;
    let graph = p.graph(rim_material).unwrap();
    let specs =
        glaze_compile::ubershaders(index, rim_material, &graph, &p.library, &lights).unwrap();
    assert_eq!(specs.len(), 1);
    glaze_compile::build_variants(&p, &specs, true, Default::default(), &[], None)
        .unwrap()
        .write(&dir)
        .unwrap();
    let d = Device::open(wgpu::Backends::VULKAN).unwrap();
    let desc = target(wgpu::TextureFormat::Bgra8UnormSrgb);
    let options = MaterialsOptions {
        fallback: true,
        ..Default::default()
    };
    let mut m = Materials::with_options(d.gpu().unwrap(), p.clone(), options)
        .with_eager_target(desc.clone());
    assert_eq!(m.prewarm(&dir).unwrap(), 1);
    let rim = m.material("gooch-rim").unwrap();
    let t = m.target(desc);
    let warm = m.thread_work();
    for (value, index) in [("false", 0u32), ("true", 1)] {
        let features = [("rim", value)];
        let (handle, how) = m
            .variant_handle_served(rim, &features, &[("point", 2)])
            .unwrap();
        let Served::Ubershader { exact } = how else {
            panic!("not the ubershader: {how:?}");
        };
        assert!(exact.contains(&format!("rim={value}")), "{exact}");
        let params = m.params_served(handle, rim, &features).unwrap();
        let at = m
            .info(handle)
            .unwrap()
            .params
            .iter()
            .find(|(n, ..)| n == "glaze_features")
            .unwrap()
            .1;
        let bytes = &params.bytes()[at as usize..at as usize + 4];
        assert_eq!(u32::from_le_bytes(bytes.try_into().unwrap()), index);
        assert!(m.pipeline(handle, t).is_ok());
        assert_eq!(m.lights_for(handle, &[("point", 2)]).unwrap()[0].len(), 2);
    }
    assert_eq!(
        m.thread_work(),
        warm,
        "nothing validated or made on this thread"
    );
    m.wait_compiled().unwrap();
    let (_, how) = m
        .variant_handle_served(rim, &[("rim", "true")], &[("point", 2)])
        .unwrap();
    assert_eq!(how, Served::Cached);
    // Without a build: the ubershaders made at load.
    let mut fresh = Materials::with_options(d.gpu().unwrap(), p.clone(), options);
    let rim = fresh.material("gooch-rim").unwrap();
    assert_eq!(fresh.prewarm_ubershaders(rim, &["point"]).unwrap(), 1);
    assert_eq!(
        fresh.prewarm_ubershaders(rim, &["point"]).unwrap(),
        0,
        "cached"
    );
    let (_, how) = fresh
        .variant_handle_served(rim, &[("rim", "false")], &[("point", 3)])
        .unwrap();
    assert!(matches!(how, Served::Ubershader { .. }), "{how:?}");
    assert!(matches!(
        fresh.prewarm_ubershaders(rim, &["piont"]),
        Err(RuntimeError::Embed(EmbedError::UnknownLight { .. }))
    ));
    let _ = std::fs::remove_dir_all(&dir);
}
