//! The interpreter's reference against the hand-written formulas: every
//! shipped material, every feature combination it allows, under several
//! light configurations (directional and point lights, spots with each
//! spot falloff and other distance falloffs, area lights evaluated by
//! their representative point, sampled and closed forms, a capsule), at
//! every covered pixel of a small render. The formulas were written from
//! the book, not from the templates; the interpreter runs the templates'
//! own code: equal to f64 rounding means each shipped template computes
//! its formula, and that the interpreter is a reference for materials
//! that have no formula.

use glaze_compile::{LoadOptions, Project};
use glaze_diag::ToDiagnostic;
use glaze_interp::Precision;
use glaze_reference::{Programs, ReferenceError, Which, render, render_with};
use glaze_scene::{Scene, SceneContext, parse_scene};

fn root() -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn project() -> Project {
    let r = root();
    Project::load(&LoadOptions::new(r.join("materials"), r.join("templates")))
        .unwrap_or_else(|e| panic!("{}", e.render()))
}

const HEAD: &str = r#"
[output]
width = 14
height = 12
[camera]
position = [0.0, 0.3, 3.0]
target = [0.0, 0.0, 0.0]
fov_y_degrees = 40.0
[[object]]
mesh = "sphere"
material = "MATERIAL"
scale = [0.8, 0.8, 0.8]
[[object]]
mesh = "plane"
material = "MATERIAL"
translate = [0.0, 0.0, -0.9]
scale = [1.8, 1.8, 1.0]
"#;

/// Light configurations, each a scene's `[[light]]`s.
const LIGHTS: [&str; 4] = [
    r#"
[[light]]
type = "directional"
direction = [-0.5, -0.6, -1.0]
color = [0.9, 0.9, 0.85]
[[light]]
type = "point"
position = [1.2, 0.8, 1.2]
color = [0.5, 0.35, 0.2]
[[light]]
type = "point"
position = [-1.0, -0.4, 0.9]
color = [0.3, 0.4, 0.6]
falloff = "inverse_square_epsilon"
epsilon = 0.01
"#,
    r#"
[[light]]
type = "spot"
position = [-0.8, 0.2, 1.2]
direction = [0.5, -0.1, -1.0]
umbra_degrees = 30.0
penumbra_degrees = 15.0
spot_falloff = "smoothstep"
color = [0.8, 0.6, 0.3]
[[light]]
type = "spot"
position = [0.8, 0.0, 1.0]
direction = [-0.3, 0.1, -1.0]
umbra_degrees = 35.0
penumbra_degrees = 10.0
spot_falloff = "frostbite"
color = [0.4, 0.6, 0.9]
falloff = "smooth"
r_max = 3.0
"#,
    r#"
[[light]]
type = "sphere"
position = [-0.7, 0.45, 0.9]
radius = 0.25
color = [1.2, 0.9, 0.6]
[[light]]
type = "rect"
position = [0.6, 0.5, 1.0]
half_u = [0.3, 0.0, 0.0]
half_v = [0.0, 0.2, 0.1]
color = [0.6, 0.7, 0.9]
evaluation = "sampled16"
"#,
    r#"
[[light]]
type = "capsule"
start = [-0.8, 0.3, 0.8]
end = [0.6, -0.2, 0.9]
color = [1.5, 1.2, 0.9]
r0 = 0.5
evaluation = "segment"
[[light]]
type = "rect"
position = [0.2, 0.9, 1.0]
half_u = [0.3, 0.0, 0.0]
half_v = [0.0, 0.1, -0.15]
color = [0.7, 0.7, 0.5]
evaluation = "polygon"
"#,
];

fn scene(project: &mut Project, material: &str, lights: &str) -> Option<Scene> {
    let one = lights
        .match_indices("[[light]]")
        .nth(1)
        .map(|(i, _)| &lights[..i]);
    let takes_one = project
        .materials
        .get(material)
        .is_some_and(|m| m.lights.max == Some(1));
    let lights = if takes_one { one? } else { lights };
    let text = HEAD.replace("MATERIAL", material) + lights;
    let file = project
        .sources
        .add(format!("<{material} under lights>"), text);
    let cx = SceneContext {
        materials: &project.materials,
        library: &project.library,
    };
    // A material that takes one light (gooch-classic) is shown under the
    // configuration's first light alone.
    let mut s = match parse_scene(file, project.sources.text(file), &cx) {
        Ok(s) => s,
        Err(e) => {
            let d: Vec<_> = e.iter().map(ToDiagnostic::to_diagnostic).collect();
            let text = project.sources.render(&d);
            assert!(text.contains("light"), "{text}");
            return None;
        }
    };
    glaze_compile::textures::load_scene_textures(&project.sources, &mut s)
        .unwrap_or_else(|d| panic!("{}", project.sources.render(&d)));
    Some(s)
}

#[test]
fn the_interpreter_equals_every_shipped_material_s_hand_formula() {
    let mut project = project();
    let names: Vec<String> = project
        .materials
        .concrete()
        .map(|m| m.name.clone())
        .collect();
    let (mut compared, mut pixels, mut worst) = (0usize, 0usize, 0.0f64);
    let mut flat = 0;
    for name in &names {
        let m = project.materials.get(name).unwrap().clone();
        let mut of_material = 0;
        for (li, lights) in LIGHTS.iter().enumerate() {
            let Some(base) = scene(&mut project, name, lights) else {
                continue;
            };
            for combo in m.combinations() {
                let mut s = base.clone();
                for o in &mut s.objects {
                    o.features = combo.clone();
                }
                let Ok(hand) = render(&s, &project.materials) else {
                    // gooch-classic needs its light among the first.
                    continue;
                };
                let programs = Programs::of(&project, &s, Which::All, Precision::F64)
                    .unwrap_or_else(|e| panic!("{name} {combo:?}: {e}"));
                let interpreted = match render_with(&s, &project.materials, &programs) {
                    Ok(img) => img,
                    Err(ReferenceError::NoFormula(why)) if why.contains("dpdx") => {
                        // The flat stage's face normal is a derivative: the
                        // interpreter names it and the line it is on.
                        assert!(why.contains("glaze_face_normal"), "{why}");
                        flat += 1;
                        continue;
                    }
                    Err(e) => panic!("{name} {combo:?}: {e}"),
                };
                for (i, (a, b)) in hand.pixels.iter().zip(&interpreted.pixels).enumerate() {
                    if hand.object[i].is_none() {
                        continue;
                    }
                    let d = (*a - *b).abs().max_element();
                    let scale = a.abs().max_element().max(1.0);
                    assert!(
                        d <= 1e-9 * scale,
                        "{name} {combo:?} under lights {li}: pixel {i}: formula {a} vs interpreter {b}"
                    );
                    worst = worst.max(d / scale);
                    pixels += 1;
                }
                compared += 1;
                of_material += 1;
            }
        }
        assert!(of_material > 0, "{name}: nothing compared");
    }
    eprintln!(
        "{compared} renders of {} materials, {pixels} pixels, worst relative difference {worst:.2e}; {flat} flat-stage renders named their derivative",
        names.len()
    );
    assert!(compared >= 100, "{compared}");
    assert!(flat > 0, "the flat stage was never met");
}

#[test]
fn an_alpha_cutoff_cuts_the_interpreted_object_where_the_hand_formula_does() {
    // chroma-key's alpha falls to 0 near its key colour: cut at 0.5, part
    // of the plane is gone, and the interpreter — reading the variant's
    // own alpha — must cut the same pixels.
    let mut project = project();
    let text = HEAD.replace("MATERIAL", "chroma-key")
        + "alpha_cutoff = 0.5\n"
        + "[[light]]\ntype = \"directional\"\ndirection = [-0.5, -0.6, -1.0]\n";
    let file = project.sources.add("<chroma-key cut>", text);
    let cx = SceneContext {
        materials: &project.materials,
        library: &project.library,
    };
    let s = parse_scene(file, project.sources.text(file), &cx).unwrap_or_else(|e| {
        let d: Vec<_> = e.iter().map(ToDiagnostic::to_diagnostic).collect();
        panic!("{}", project.sources.render(&d))
    });
    assert!(
        s.objects[1].alpha_cutoff.is_some(),
        "the cutoff is the plane's"
    );
    let hand = render(&s, &project.materials).unwrap();
    let programs = Programs::of(&project, &s, Which::All, Precision::F64).unwrap();
    let interpreted = render_with(&s, &project.materials, &programs).unwrap();
    let cut = |img: &glaze_reference::ReferenceImage| {
        img.object.iter().filter(|o| **o != Some(1)).count()
    };
    let kept = hand.object.iter().filter(|o| **o == Some(1)).count();
    assert!(
        kept > 0 && cut(&hand) > 0,
        "the cutoff cuts part of the plane: kept {kept}"
    );
    assert_eq!(hand.object, interpreted.object, "the same pixels are cut");
    for (i, (a, b)) in hand.pixels.iter().zip(&interpreted.pixels).enumerate() {
        assert!(
            (*a - *b).abs().max_element() <= 1e-9,
            "pixel {i}: {a} vs {b}"
        );
    }
}
