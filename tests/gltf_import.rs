//! glTF materials read into `standard` by the scene loader
//! (glaze-compile's `import`): every field of `materials.gltf`
//! (tests/scenes/models/make_materials.py) where the scene set nothing,
//! the scene's own values where it did, another material shading the
//! whole file, and the file's mistakes located in its JSON.

use std::path::{Path, PathBuf};

use glaze_compile::{LoadOptions, Project};
use glaze_material::{Address, ColorSpace, Filter, TextureSource};
use glaze_scene::{Blend, Scene};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn project() -> Project {
    let r = root();
    Project::load(&LoadOptions::new(r.join("materials"), r.join("templates")))
        .unwrap_or_else(|e| panic!("{}", e.render()))
}

/// The scene `text` written beside materials.gltf, loaded.
fn load(project: &mut Project, name: &str, text: &str) -> Result<Scene, String> {
    let path = root().join("tests/scenes/models").join(name);
    std::fs::write(&path, text).unwrap();
    let out = glaze_compile::load_scene(project, &path).map_err(|e| project.sources.render(&e.0));
    std::fs::remove_file(&path).ok();
    out
}

const HEAD: &str = "[output]\nwidth = 40\nheight = 8\n[camera]\nposition = [0.0, 0.0, 20.0]\ntarget = [0.0, 0.0, 0.0]\nfov_y_degrees = 7.0\n[[light]]\ntype = \"directional\"\ndirection = [0.0, 0.0, -1.0]\ncolor = [1.0, 1.0, 1.0]\n";

fn feature(p: &Project, o: &glaze_scene::Object, axis: &str) -> usize {
    let (i, _) = p.materials.get("standard").unwrap().feature(axis).unwrap();
    o.features[i]
}

fn close(a: &[f64], b: &[f64]) -> bool {
    a.len() == b.len() && a.iter().zip(b).all(|(x, y)| (x - y).abs() < 1e-6)
}

#[test]
fn each_gltf_material_fills_standard_where_the_scene_set_nothing() {
    let mut p = project();
    let s = load(
        &mut p,
        "import-all.toml",
        &format!("{HEAD}[[object]]\nmesh = \"materials.gltf\"\n"),
    )
    .unwrap();
    // glTF's default material first, then materials 0..5 in order.
    assert_eq!(s.objects.len(), 6);
    assert!(s.objects.iter().all(|o| o.material == "standard"));
    let [default, textured, mask, blend, double, stripes] =
        [0, 1, 2, 3, 4, 5].map(|i| &s.objects[i]);
    assert!(
        close(&default.params["metallic"], &[1.0]) && close(&default.params["roughness"], &[1.0])
    );
    assert_eq!(
        feature(&p, default, "textured"),
        0,
        "no texture, no textured variant"
    );

    assert!(close(&textured.params["metallic"], &[0.0]));
    assert!(close(&textured.params["roughness"], &[0.5]));
    // emissiveFactor × KHR_materials_emissive_strength 2.
    assert!(
        close(&textured.params["emissive"], &[0.2, 0.1, 0.0]),
        "{:?}",
        textured.params["emissive"]
    );
    let t = &textured.textures["base_color_texture"];
    assert!(
        matches!(t.source, TextureSource::Embedded { image: 0, .. }),
        "{:?}",
        t.source
    );
    assert_eq!(
        (t.sampling.filter, t.sampling.address),
        (Filter::Nearest, Address::Repeat)
    );
    assert_eq!(t.color_space, ColorSpace::Srgb);
    assert_eq!(t.texels.as_ref().map(|x| (x.width, x.height)), Some((4, 4)));
    assert_eq!(feature(&p, textured, "textured"), 1);
    // KHR_texture_transform in the part's uvs: (0, 1) · 2 + (0.25, 0).
    let m = textured.mesh_data();
    assert!(m.uvs.contains(&[0.25, 2.0]), "{:?}", m.uvs);

    assert!(mask.alpha_cutoff.is_some_and(|c| (c - 0.4).abs() < 1e-6));
    assert_eq!(mask.blend, Blend::Opaque);
    assert_eq!(s.fragment_output(2).name(), "cutout");
    let t = &mask.textures["base_color_texture"];
    assert!(matches!(t.source, TextureSource::Embedded { image: 1, .. }));
    assert_eq!(t.sampling.address, Address::Clamp);

    assert_eq!(blend.blend, Blend::Over);
    assert!(close(&blend.params["alpha"], &[0.5]));
    assert!(close(&blend.params["base_color"], &[0.2, 0.4, 0.9]));

    // doubleSided: the back faces added, reversed.
    let d = double.mesh_data();
    assert_eq!(d.indices.len(), 12, "two triangles and their backs");
    assert_eq!(d.normals[0], [0.0, 0.0, -1.0]);
    assert_eq!(d.normals[d.normals.len() / 2], [0.0, 0.0, 1.0]);

    let t = &stripes.textures["base_color_texture"];
    assert!(matches!(&t.source, TextureSource::File { path, .. } if path == "stripes.png"));
    assert!(t.texels.is_some(), "read beside the model");
    let mr = &stripes.textures["metallic_roughness_texture"];
    assert_eq!(mr.color_space, ColorSpace::Linear, "data, as glTF says");
    assert!(mr.texels.is_some());

    // The optional extension glaze does not read: a warning at the JSON.
    let warnings = p.sources.render(&glaze_compile::scene_warnings(&s));
    assert!(
        warnings.contains("KHR_materials_clearcoat") && warnings.contains("materials.gltf:9:3"),
        "{warnings}"
    );
}

#[test]
fn the_scene_s_own_values_and_blending_win_over_the_file_s() {
    let mut p = project();
    let s = load(
        &mut p,
        "import-overrides.toml",
        &format!("{HEAD}[[object]]\nmesh = \"materials.gltf\"\nmaterial = \"standard\"\nblend = \"opaque\"\n[object.params]\nroughness = 0.9\n[object.features]\ntextured = false\n"),
    )
    .unwrap();
    assert_eq!(s.objects.len(), 6);
    for o in &s.objects {
        assert!(
            close(&o.params["roughness"], &[0.9]),
            "the scene's roughness"
        );
        assert_eq!(o.blend, Blend::Opaque, "the scene's blending");
        assert_eq!(o.alpha_cutoff, None, "the scene's blending leaves no mask");
        assert_eq!(feature(&p, o, "textured"), 0, "the scene's feature value");
    }
    // What the scene left is the file's.
    assert!(close(&s.objects[1].params["metallic"], &[0.0]));
}

#[test]
fn another_material_shades_the_whole_file_as_one_mesh() {
    let mut p = project();
    let s = load(
        &mut p,
        "import-lambert.toml",
        &format!("{HEAD}[[object]]\nmesh = \"materials.gltf\"\nmaterial = \"lambert\"\n"),
    )
    .unwrap();
    assert_eq!(s.objects.len(), 1);
    // Six quads, the double-sided one's backs too.
    assert_eq!(s.objects[0].mesh_data().indices.len(), 3 * 14);
    assert!(s.objects[0].params.is_empty());
}

#[test]
fn a_model_s_mistakes_are_located_in_its_json() {
    let dir = std::env::temp_dir().join(format!("glaze-gltf-import-{}", std::process::id()));
    std::fs::create_dir_all(dir.join("model")).unwrap();
    let base: serde_json::Value = serde_json::from_slice(
        &std::fs::read(root().join("tests/scenes/models/materials.gltf")).unwrap(),
    )
    .unwrap();
    let mut required = base.clone();
    required["extensionsUsed"] = serde_json::json!(["KHR_draco_mesh_compression"]);
    required["extensionsRequired"] = serde_json::json!(["KHR_draco_mesh_compression"]);
    let mut outside = base.clone();
    outside["images"][2]["uri"] = "../secret.png".into();
    std::fs::write(dir.join("secret.png"), b"x").unwrap();
    for (name, v, says, at) in [
        (
            "required",
            required,
            "requires the extension `KHR_draco_mesh_compression`",
            Some("required.gltf:"),
        ),
        (
            "outside",
            outside,
            "is not a path inside the file's directory",
            None,
        ),
    ] {
        let model = dir.join(format!("model/{name}.gltf"));
        std::fs::write(&model, serde_json::to_string_pretty(&v).unwrap()).unwrap();
        let scene = dir.join(format!("{name}.toml"));
        std::fs::write(
            &scene,
            format!("{HEAD}[[object]]\nmesh = \"model/{name}.gltf\"\n"),
        )
        .unwrap();
        let mut p = project();
        let e = match glaze_compile::load_scene(&mut p, &scene) {
            Ok(_) => panic!("{name}: loaded"),
            Err(e) => p.sources.render(&e.0),
        };
        assert!(e.contains(says), "{name}:\n{e}");
        assert!(
            e.contains(&format!("{name}.toml:13:8")),
            "{name}: at the scene's line\n{e}"
        );
        if let Some(at) = at {
            assert!(e.contains(at), "{name}: in the model's JSON\n{e}");
        }
    }
    std::fs::remove_dir_all(&dir).ok();
}
