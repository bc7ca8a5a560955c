//! Shared by the end-to-end tests: run from the workspace root, so that
//! paths in diagnostics and manifests read as a user would type them.

#![allow(dead_code)]

use std::sync::Once;

use glaze_compile::{BuildOptions, BuildOutput, LightSpec, LoadOptions, Project};

pub fn at_root() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
        std::env::set_current_dir(root).expect("workspace root exists");
    });
}

pub fn project_with(materials: &str) -> Project {
    at_root();
    Project::load(&LoadOptions::new(materials, "templates"))
        .unwrap_or_else(|r| panic!("{}", r.render()))
}

pub fn shipped() -> Project {
    project_with("materials")
}

/// The exact variant space of a build (no ubershaders: the tests of
/// the space count its variants; `build_with_ubershaders` has them).
pub fn build_with(project: &Project, lights: &str, only: Option<&[&str]>) -> BuildOutput {
    let opts = BuildOptions {
        only: only.map(|o| o.iter().map(|s| s.to_string()).collect()),
        ubershader: false,
        ..BuildOptions::new(LightSpec::parse(lights, &project.library).expect("light spec"))
    };
    glaze_compile::build(project, &opts)
        .unwrap_or_else(|d| panic!("{}", project.sources.render(&d)))
}

/// A build as `glaze build` makes it: the exact space and the ubershaders.
pub fn build_with_ubershaders(
    project: &Project,
    lights: &str,
    only: Option<&[&str]>,
) -> BuildOutput {
    let opts = BuildOptions {
        only: only.map(|o| o.iter().map(|s| s.to_string()).collect()),
        ..BuildOptions::new(LightSpec::parse(lights, &project.library).expect("light spec"))
    };
    glaze_compile::build(project, &opts)
        .unwrap_or_else(|d| panic!("{}", project.sources.render(&d)))
}

/// The WGSL of the one variant of `material` with these light counts and
/// feature values (JSON values, as in the manifest).
pub fn wgsl_of<'a>(
    out: &'a BuildOutput,
    material: &str,
    lights: &[(&str, u32)],
    features: &[(&str, serde_json::Value)],
) -> &'a str {
    let v = out
        .manifest
        .variants
        .iter()
        .find(|v| {
            v.material == material
                && v.lights.iter().all(|(k, c)| {
                    let want = lights.iter().find(|(n, _)| n == k).map_or(0, |(_, x)| *x);
                    *c == glaze_compile::Count::Exact(want)
                })
                && features.iter().all(|(k, x)| v.features.get(*k) == Some(x))
        })
        .unwrap_or_else(|| panic!("no variant of {material} with {lights:?} {features:?}"));
    &out.shaders[&v.hash]
}
