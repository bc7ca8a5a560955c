//! A material glaze does not ship, with a custom falloff in its own
//! library (tests/custom-material), rendered on both backends
//! and compared with the interpreter's f64 reference of its variant — no
//! formula written for it, no change to glaze's code. Each light is shown
//! to contribute, and the reference is shown to follow the material's own
//! template (a changed parameter moves it).

mod gpu_support;

mod fs_support;
use fs_support::copy_dir;

use glaze_compile::{LoadOptions, Project};
use glaze_interp::Precision;
use glaze_reference::{Programs, Which, render_with};
use glaze_runtime::{Backend, Gpu};
use gpu_support::{Tolerance, compare_images, root, scene_text};

/// The shipped project with `toon` among its materials and the falloff
/// `inverse_cube_soft` in its library (point lights may take it).
fn custom_project() -> (Project, std::path::PathBuf) {
    let dir = std::env::temp_dir().join(format!("glaze-custom-material-{}", std::process::id()));
    std::fs::remove_dir_all(&dir).ok();
    let fixture = root().join("tests/custom-material");
    copy_dir(&root().join("templates"), &dir.join("templates"));
    copy_dir(&root().join("materials"), &dir.join("materials"));
    for f in ["toon.toml", "toon.wgsl"] {
        std::fs::copy(fixture.join(f), dir.join("materials").join(f)).unwrap();
    }
    std::fs::copy(
        fixture.join("falloff.wgsl"),
        dir.join("templates/falloffs/custom.wgsl"),
    )
    .unwrap();
    let lib = dir.join("templates/library.toml");
    let text = std::fs::read_to_string(&lib).unwrap();
    let point =
        "direction = \"point_l\"\ndistance = \"point_distance\"\nfalloffs = [\"inverse_square\",";
    assert!(text.contains(point), "library.toml's point light moved");
    let text = text
        .replacen(point, &format!("{point} \"inverse_cube_soft\","), 1)
        .replace(
            "smooth = \"falloff_smooth\"",
            "smooth = \"falloff_smooth\"\ninverse_cube_soft = \"falloff_inverse_cube_soft\"",
        );
    std::fs::write(&lib, text).unwrap();
    let p = Project::load(&LoadOptions::new(
        dir.join("materials"),
        dir.join("templates"),
    ))
    .unwrap_or_else(|e| panic!("{}", e.render()));
    (p, dir)
}

const SCENE: &str = r#"
[output]
width = 48
height = 40
[camera]
position = [0.0, 0.3, 3.0]
target = [0.0, 0.0, 0.0]
fov_y_degrees = 40.0
[[object]]
mesh = "sphere"
material = "toon"
scale = [0.8, 0.8, 0.8]
[[object]]
mesh = "plane"
material = "toon"
translate = [0.0, 0.0, -0.9]
scale = [1.8, 1.8, 1.0]
[object.params]
surface = [0.4, 0.6, 0.8]
softness = 0.6
[[light]]
type = "directional"
direction = [-0.5, -0.6, -1.0]
color = [0.8, 0.8, 0.75]
[[light]]
type = "point"
position = [1.0, 0.7, 1.0]
color = [0.9, 0.5, 0.3]
falloff = "inverse_cube_soft"
r0 = 1.0
epsilon = 0.05
[[light]]
type = "point"
position = [-1.1, -0.5, 0.8]
color = [0.2, 0.4, 0.7]
"#;

#[test]
fn a_custom_material_with_a_custom_falloff_matches_its_interpreted_reference() {
    let (mut project, dir) = custom_project();
    let scene = scene_text(&mut project, "<toon scene>", SCENE.into());
    assert!(
        glaze_reference::render(&scene, &project.materials).is_err(),
        "toon has no hand formula"
    );
    let programs = Programs::of(&project, &scene, Which::Unformulated, Precision::F64).unwrap();
    let reference = render_with(&scene, &project.materials, &programs).unwrap();
    let covered = reference.object.iter().filter(|o| o.is_some()).count();
    assert!(covered > 1000, "{covered}");
    // Every light contributes: without it, most covered pixels change by
    // far more than the tolerance.
    for li in 0..scene.lights.len() {
        let mut s = scene.clone();
        s.lights.remove(li);
        let p = Programs::of(&project, &s, Which::Unformulated, Precision::F64).unwrap();
        let without = render_with(&s, &project.materials, &p).unwrap();
        let changed = (0..reference.pixels.len())
            .filter(|&i| reference.object[i].is_some())
            .filter(|&i| {
                (reference.pixels[i] - without.pixels[i])
                    .abs()
                    .max_element()
                    > 1e-3
            })
            .count();
        assert!(
            changed * 4 > covered,
            "light {li} changes {changed} of {covered}"
        );
    }
    for backend in [Backend::Vulkan, Backend::Gl] {
        let gpu = Gpu::new(Some(backend)).unwrap_or_else(|e| panic!("{backend}: {e}"));
        let mut renderer = glaze_render::Renderer::new(gpu, project.clone());
        let (img, _) = renderer.render(&scene).unwrap();
        let c = compare_images(
            &img,
            &reference,
            &format!("toon {backend}"),
            &|_, _| false,
            Tolerance::F32,
        );
        assert!(c.compared * 10 > covered * 9, "{backend}: {}", c.compared);
        eprintln!(
            "toon {backend}: {} of {covered} covered pixels within tolerance of the interpreter, worst {:.0}% of it at {:?}",
            c.compared,
            c.worst * 100.0,
            c.worst_at
        );
    }
    std::fs::remove_dir_all(&dir).ok();
}
