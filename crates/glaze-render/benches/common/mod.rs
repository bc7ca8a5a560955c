//! Shared by the runtime benches: the shipped project, scenes, and the
//! median of GPU timestamp queries.

#![allow(dead_code)]

use std::path::{Path, PathBuf};

use glaze_compile::{LoadOptions, Project};
use glaze_render::Renderer;
use glaze_scene::{Scene, SceneContext, parse_scene};

pub fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

pub fn project() -> Project {
    let r = root();
    Project::load(&LoadOptions::new(r.join("materials"), r.join("templates")))
        .unwrap_or_else(|e| panic!("{}", e.render()))
}

/// Parses scene text (named `name` in messages) against the project.
pub fn scene_from(project: &mut Project, name: &str, text: String) -> Scene {
    let file = project.sources.add(name, text);
    let cx = SceneContext {
        materials: &project.materials,
        library: &project.library,
    };
    parse_scene(file, project.sources.text(file), &cx).unwrap_or_else(|_| panic!("{name} parses"))
}

/// A scene of tests/scenes, at `width`×`height`.
pub fn scene_file(project: &mut Project, rel: &str, width: u32, height: u32) -> Scene {
    let path = root().join("tests/scenes").join(rel);
    let mut s = scene_from(project, rel, std::fs::read_to_string(&path).unwrap());
    s.output.width = width;
    s.output.height = height;
    s
}

/// Median render-pass time from GPU timestamp queries over 15 frames,
/// after 3 warm-up frames (the first draws include the JIT compile).
pub fn pass_median_ms(r: &mut Renderer, s: &Scene) -> Option<f64> {
    for _ in 0..3 {
        r.render(s).ok()?;
    }
    let mut t: Vec<f64> = (0..15)
        .filter_map(|_| r.render(s).ok()?.1.pass_ns)
        .collect();
    if t.is_empty() {
        return None;
    }
    t.sort_by(f64::total_cmp);
    Some(t[t.len() / 2] / 1e6)
}
