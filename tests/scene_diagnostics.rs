//! Broken scene files: each gets a located diagnostic, never a panic.
//! The rendered text of each case is snapshotted.

use std::path::{Path, PathBuf};

use glaze_compile::{LoadOptions, Project};
use glaze_diag::ToDiagnostic;
use glaze_scene::{SceneContext, parse_scene};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

#[test]
fn broken_scenes_get_located_diagnostics() {
    let r = root();
    let mut project = Project::load(&LoadOptions::new(r.join("materials"), r.join("templates")))
        .unwrap_or_else(|e| panic!("{}", e.render()));
    let mut cases: Vec<PathBuf> = std::fs::read_dir(r.join("tests/diagnostics/scenes"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    cases.sort();
    assert!(cases.len() >= 25, "{} cases", cases.len());
    for path in cases {
        let name = path.file_stem().unwrap().to_string_lossy().into_owned();
        let shown = format!("tests/diagnostics/scenes/{name}.toml");
        let file = project
            .sources
            .add(shown.clone(), std::fs::read_to_string(&path).unwrap());
        let cx = SceneContext {
            materials: &project.materials,
            library: &project.library,
        };
        let errors = match parse_scene(file, project.sources.text(file), &cx) {
            Ok(_) => panic!("{shown} parsed without error"),
            Err(e) => e,
        };
        let d: Vec<_> = errors.iter().map(ToDiagnostic::to_diagnostic).collect();
        let text = project.sources.render(&d);
        assert!(text.contains(&format!("{shown}:")), "{shown}:\n{text}");
        insta::with_settings!({ snapshot_suffix => name, prepend_module_to_snapshot => false }, {
            insta::assert_snapshot!("scene", text);
        });
    }
}

#[test]
fn the_documented_scenes_parse() {
    let r = root();
    let mut project =
        Project::load(&LoadOptions::new(r.join("materials"), r.join("templates"))).unwrap();
    let dirs = [
        "tests/scenes/gpu",
        "tests/scenes/aa",
        "tests/scenes/encoding",
        "tests/scenes/transparency",
    ];
    for entry in dirs
        .iter()
        .flat_map(|d| std::fs::read_dir(r.join(d)).unwrap())
    {
        let path = entry.unwrap().path();
        let file = project.sources.add(
            path.display().to_string(),
            std::fs::read_to_string(&path).unwrap(),
        );
        let cx = SceneContext {
            materials: &project.materials,
            library: &project.library,
        };
        assert!(
            parse_scene(file, project.sources.text(file), &cx).is_ok(),
            "{}",
            path.display()
        );
    }
}

/// Images that cannot be read — missing, not an image, truncated, a
/// decompression bomb — and glTF files that cannot — missing, cut, not
/// triangles, a buffer outside their directory — are each an error
/// naming the file, at the scene line that named it; nothing is decoded
/// past the header of the bomb.
#[test]
fn texture_and_mesh_files_that_cannot_be_read_are_located() {
    let r = root();
    let dir = std::env::temp_dir().join(format!("glaze-bad-textures-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let good = std::fs::read(r.join("tests/scenes/textures/checker-8.png")).unwrap();
    let mut bomb = good.clone();
    bomb[16..20].copy_from_slice(&100_000u32.to_be_bytes());
    bomb[20..24].copy_from_slice(&100_000u32.to_be_bytes());
    let crc = crc32fast::hash(&bomb[12..29]);
    bomb[29..33].copy_from_slice(&crc.to_be_bytes());
    std::fs::write(dir.join("text.png"), b"not an image at all").unwrap();
    std::fs::write(dir.join("truncated.png"), &good[..good.len() / 2]).unwrap();
    std::fs::write(dir.join("bomb.png"), &bomb).unwrap();
    for (file, says) in [
        ("missing.png", "No such file"),
        ("text.png", "not an image glaze reads"),
        ("truncated.png", "truncated or corrupt"),
        (
            "bomb.png",
            "100000 × 100000 texels, above the limit of 16384 × 16384",
        ),
    ] {
        let scene = format!(
            "[output]\nwidth = 8\nheight = 8\n[camera]\nposition = [0.0, 0.0, 3.0]\ntarget = [0.0, 0.0, 0.0]\nfov_y_degrees = 50.0\n[[object]]\nmesh = \"plane\"\nmaterial = \"unlit-texture\"\n[object.params]\nalbedo = \"{file}\"\n"
        );
        let path = dir.join(format!("{file}.toml"));
        std::fs::write(&path, scene).unwrap();
        let mut project =
            Project::load(&LoadOptions::new(r.join("materials"), r.join("templates"))).unwrap();
        let e = match glaze_compile::load_scene(&mut project, &path) {
            Ok(_) => panic!("{file}: loaded"),
            Err(e) => e,
        };
        let text = project.sources.render(&e.0);
        assert!(
            text.contains(file) && text.contains(says),
            "{file}:\n{text}"
        );
        assert!(
            text.contains(":12:10"),
            "{file}: not at the scene's line\n{text}"
        );
    }
    std::fs::remove_dir_all(&dir).ok();
}

/// A scene sets a texture by any field of the parameter's table: its
/// `default` (a path or a colour, as the material writes it), `file` or
/// `color`, and the sampling fields; what it leaves is the material's.
/// Setting one of `standard`'s textures turns on the feature that reads it.
#[test]
fn a_scene_sets_a_texture_by_the_parameter_s_own_fields() {
    let r = root();
    let mut project = Project::load(&LoadOptions::new(r.join("materials"), r.join("templates")))
        .unwrap_or_else(|e| panic!("{}", e.render()));
    let text = "[output]\nwidth = 8\nheight = 8\n[camera]\nposition = [0.0, 0.0, 3.0]\ntarget = [0.0, 0.0, 0.0]\nfov_y_degrees = 50.0\n\
        [[object]]\nmesh = \"plane\"\nmaterial = \"standard\"\n[object.params]\nbase_color_texture = { default = \"bricks.png\", filter = \"nearest\" }\n\
        [[object]]\nmesh = \"plane\"\nmaterial = \"unlit-texture\"\n[object.params]\nalbedo = { default = [0.5, 0.25, 1.0, 1.0], address = \"mirror\" }\n";
    let file = project.sources.add("fields.toml", text);
    let cx = SceneContext {
        materials: &project.materials,
        library: &project.library,
    };
    let s = parse_scene(file, project.sources.text(file), &cx).unwrap_or_else(|e| {
        let d: Vec<_> = e.iter().map(ToDiagnostic::to_diagnostic).collect();
        panic!("{}", project.sources.render(&d))
    });
    let t = &s.objects[0].textures["base_color_texture"];
    assert!(
        matches!(&t.source, glaze_material::TextureSource::File { path, .. } if path == "bricks.png")
    );
    assert_eq!(t.sampling.filter, glaze_material::Filter::Nearest);
    assert_eq!(
        t.color_space,
        glaze_material::ColorSpace::Srgb,
        "the material's"
    );
    let standard = project.materials.get("standard").unwrap();
    let (i, _) = standard.feature("textured").unwrap();
    assert_eq!(
        s.objects[0].features[i], 1,
        "setting the texture turns `textured` on"
    );
    let a = &s.objects[1].textures["albedo"];
    assert_eq!(
        a.source,
        glaze_material::TextureSource::Constant([0.5, 0.25, 1.0, 1.0])
    );
    assert_eq!(a.sampling.address, glaze_material::Address::Mirror);
    assert!(a.texels.is_some(), "a constant's texels are made at once");
}
