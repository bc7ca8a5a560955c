//! The stall-free policy's script, shared by its test (tests/
//! gpu_ubershader.rs) and its benchmark (glaze-render's `stutter`): a
//! scene of eight shipped materials, up to three feature combinations
//! each, whose run changes a feature value or adds a light at each step;
//! and a build of nothing but the materials' ubershaders, to prewarm.

#![allow(dead_code)]

use glaze_compile::{Project, Specialization};

/// The materials and, per material, the feature values (`name = value`
/// TOML lines) of each of its objects. Eight materials, up to three
/// combinations each (what the material has: gooch has one).
pub const OBJECTS: &[(&str, &[&str])] = &[
    (
        "standard",
        &[
            "",
            "visibility = \"hammon\"",
            "diffuse = \"burley\"\nfresnel = \"exact\"",
        ],
    ),
    ("gooch-rim", &["rim = true", "rim = false"]),
    (
        "gooch-stages",
        &[
            "renormalize = true",
            "renormalize = false",
            "stage = \"vertex\"",
        ],
    ),
    ("gooch", &[""]),
    ("lambert", &[""]),
    ("gooch-alpha", &[""]),
    ("lambert-alpha", &[""]),
    ("lambert-texture", &[""]),
];

/// What a step changes: the values of standard's dynamic axes cycle
/// (`fresnel` × `visibility` × `diffuse` × `multiscatter`, 32 values),
/// gooch-rim's `rim` flips and gooch-stages' `renormalize` flips, or a
/// point light is added.
#[derive(Clone, Debug, Default)]
pub struct State {
    /// Index into standard's 32 dynamic combinations of the first object.
    pub standard: usize,
    pub flipped: bool,
    pub points: usize,
}

impl State {
    /// The state after step `k` (from 1): even steps change features, odd
    /// ones add a light.
    pub fn after(steps: usize) -> Self {
        let mut s = Self::default();
        for k in 1..=steps {
            if k % 2 == 0 {
                s.standard = (s.standard + 7) % 32;
                s.flipped = !s.flipped;
            } else {
                s.points += 1;
            }
        }
        s
    }
}

/// The scene in `state`.
pub fn scene_text(state: &State, size: u32) -> String {
    let mut s = format!(
        "[output]\nwidth = {size}\nheight = {size}\n\n[camera]\nposition = [0.0, 0.0, 14.0]\ntarget = [0.0, 0.0, 0.0]\nfov_y_degrees = 40.0\n\n"
    );
    let mut i = 0;
    for (material, combos) in OBJECTS {
        for (j, features) in combos.iter().enumerate() {
            let (x, y) = ((i % 5) as f64 * 2.2 - 4.4, 2.2 - (i / 5) as f64 * 2.2);
            s += &format!(
                "[[object]]\nmesh = \"sphere\"\nmaterial = \"{material}\"\ntranslate = [{x}, {y}, 0.0]\n"
            );
            let mut features = features.to_string();
            if *material == "standard" && j == 0 {
                let c = state.standard;
                let v = [
                    "smith_height_correlated",
                    "smith_separable",
                    "hammon",
                    "kelemen",
                ];
                features = format!(
                    "fresnel = \"{}\"\nvisibility = \"{}\"\ndiffuse = \"{}\"\nmultiscatter = {}",
                    ["schlick", "exact"][c & 1],
                    v[(c >> 1) & 3],
                    ["lambert", "burley"][(c >> 3) & 1],
                    (c >> 4) & 1 == 1
                );
            }
            if state.flipped {
                features = features
                    .replace("rim = true", "rim = X")
                    .replace("rim = false", "rim = true")
                    .replace("rim = X", "rim = false")
                    .replace("renormalize = true", "renormalize = X")
                    .replace("renormalize = false", "renormalize = true")
                    .replace("renormalize = X", "renormalize = false");
            }
            if !features.is_empty() {
                s += &format!("[object.features]\n{features}\n");
            }
            s += "\n";
            i += 1;
        }
    }
    s += "[[light]]\ntype = \"directional\"\ndirection = [-0.4, -0.3, -1.0]\n\n";
    for k in 0..=state.points {
        s += &format!(
            "[[light]]\ntype = \"point\"\nposition = [{}, 2.0, 4.0]\ncolor = [0.6, 0.6, 0.6]\n\n",
            -3.0 + 0.5 * k as f64
        );
    }
    s
}

/// Builds only the ubershaders of `OBJECTS`' materials (directional and
/// point lights, dynamic) into `dir`: what a policy run prewarms.
pub fn ubershader_build(p: &Project, dir: &std::path::Path) -> usize {
    let lights =
        glaze_compile::LightSpec::parse("directional=0..2,point=0..4", &p.library).unwrap();
    let mut specs = Vec::new();
    for (name, _) in OBJECTS {
        let m = p.materials.get(name).unwrap();
        let g = p.graph(m).unwrap();
        let index = p
            .materials
            .concrete()
            .position(|c| c.name == *name)
            .unwrap() as u32;
        specs.extend(glaze_compile::ubershaders(index, m, &g, &p.library, &lights).unwrap());
    }
    let out = glaze_compile::build_variants(p, &specs, true, Specialization::default(), &[], None)
        .unwrap_or_else(|d| panic!("{}", p.sources.render(&d)));
    out.write(dir).unwrap();
    specs.len()
}
