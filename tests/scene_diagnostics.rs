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
