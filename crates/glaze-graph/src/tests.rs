//! The graph on small, made-up libraries and materials: binding,
//! switching and pruning, per-light and rate inference, folding, and the
//! located errors of a cycle and an unknown function.

use glaze_diag::Sources;
use glaze_material::{MaterialSet, load_materials};
use glaze_template::{Library, LibraryBuilder};

use crate::{Arg, GraphError, MaterialGraph, Rate};

const WGSL: &str = "
struct Sun { color: vec3<f32>, direction: vec3<f32> }
fn sun_l(light: Sun, p: vec3<f32>) -> vec3<f32> { return -light.direction; }
fn facing(n: vec3<f32>, l: vec3<f32>, c_light: vec3<f32>) -> vec3<f32> {
    return max(dot(n, l), 0.0) * c_light;
}
fn scaled(c: vec3<f32>, k: f32) -> vec3<f32> { return c * k; }
fn add(a: vec3<f32>, b: vec3<f32>) -> vec3<f32> { return a + b; }
fn normal_colour(n: vec3<f32>) -> vec3<f32> { return n * 0.5 + 0.5; }
fn tint(base: vec3<f32>, k: f32) -> vec3<f32> { return base * k; }
fn two() -> f32 { return 2.0; }
fn texel(uv: vec2<f32>, tex: texture_2d<f32>, tex_sampler: sampler) -> vec3<f32> {
    return textureSample(tex, tex_sampler, uv).rgb;
}
";

const MANIFEST: &str = "
[[light]]
name = \"sun\"
struct = \"Sun\"
direction = \"sun_l\"
";

struct Fixture {
    library: Library,
    materials: MaterialSet,
}

fn fixture(materials: &[(&str, &str)]) -> Fixture {
    let mut sources = Sources::default();
    let mut b = LibraryBuilder::default();
    let w = sources.add("t.wgsl", WGSL);
    b.add_wgsl(w, WGSL);
    let m = sources.add("library.toml", MANIFEST);
    b.set_manifest(m, MANIFEST);
    let library = b.finish().unwrap_or_else(|e| panic!("{e:?}"));
    let files: Vec<_> = materials
        .iter()
        .map(|(name, text)| sources.add(format!("{name}.toml"), *text))
        .collect();
    let (materials, errors) = load_materials(&sources, &files);
    assert!(errors.is_empty(), "{errors:?}");
    Fixture { library, materials }
}

fn graph<'a>(f: &'a Fixture, name: &str) -> Result<MaterialGraph<'a>, Vec<GraphError>> {
    MaterialGraph::build(&f.library, f.materials.get(name).expect("loaded"))
}

const LIT: &str = r#"
output = "shaded"
[params.base]
type = "vec3"
default = [0.5, 0.5, 0.5]
[params.k]
type = "f32"
default = 2.0
[features.tinted]
default = true
[nodes.tinted_base]
fn = "tint"
when = "tinted"
else = "base"
[nodes.term]
fn = "facing"
[nodes.lights]
sum_lights = "term"
[nodes.shaded]
fn = "add"
in = { a = "tinted_base", b = "lights" }
[nodes.unused]
fn = "normal_colour"
"#;

#[test]
fn ports_bind_by_name_and_per_light_follows_l_and_c_light() {
    let f = fixture(&[("lit", LIT)]);
    let g = graph(&f, "lit").unwrap();
    assert!(g.nodes["term"].per_light, "reads l and c_light");
    assert!(!g.nodes["lights"].per_light, "a sum is once per point");
    assert!(!g.nodes["shaded"].per_light);
    assert_eq!(
        g.nodes["tinted_base"].args,
        [
            ("base".to_string(), Arg::Param("base".into())),
            ("k".to_string(), Arg::Param("k".into())),
        ]
    );
    assert!(g.uses_lights());
}

#[test]
fn a_switched_off_node_is_its_else_and_what_no_output_reads_is_pruned() {
    let f = fixture(&[("lit", LIT)]);
    let g = graph(&f, "lit").unwrap();
    let m = f.materials.get("lit").unwrap();
    let (axis, _) = m.feature("tinted").unwrap();
    let mut on = vec![0; m.features.len()];
    on[axis] = 1;
    let mut off = on.clone();
    off[axis] = 0;
    let with = g.select(&on);
    assert_eq!(with.outer, ["lights", "tinted_base", "shaded"]);
    assert_eq!(with.loops["lights"], ["term"]);
    let without = g.select(&off);
    assert_eq!(without.outer, ["lights", "shaded"], "tinted_base is off");
    assert_eq!(
        g.effective(&Arg::Node("tinted_base".into()), &off),
        Arg::Param("base".into())
    );
    for s in [&with, &without] {
        assert!(!s.outer.contains(&"unused".to_string()), "nothing reads it");
    }
}

#[test]
fn a_node_of_parameters_alone_is_material_rate_one_of_the_normal_pixel_rate() {
    let f = fixture(&[("lit", LIT)]);
    let g = graph(&f, "lit").unwrap();
    let r = g.rates();
    assert_eq!(r["tinted_base"], Rate::Material);
    assert_eq!(r["unused"], Rate::Pixel);
    assert_eq!(r["term"], Rate::Pixel);
}

#[test]
fn a_node_of_literals_alone_is_folded_into_the_variant() {
    let text = r#"
output = "out"
[nodes.k]
fn = "two"
[nodes.out]
fn = "scaled"
in = { c = "n", k = "k" }
"#;
    let f = fixture(&[("folds", text)]);
    let g = graph(&f, "folds").unwrap();
    assert_eq!(g.rates()["k"], Rate::Constant);
    let code = g.generate(&[], &[]);
    assert!(code.wgsl.contains("let node_k = 2.0;"), "{}", code.wgsl);
    assert!(
        !code.wgsl.contains("fn two("),
        "a folded node's function is left out"
    );
}

#[test]
fn a_cycle_is_an_error_at_a_node_of_it() {
    let text = r#"
output = "a"
[nodes.a]
fn = "add"
in = { a = "b", b = "n" }
[nodes.b]
fn = "add"
in = { a = "a", b = "n" }
"#;
    let f = fixture(&[("cyclic", text)]);
    let errors = graph(&f, "cyclic").unwrap_err();
    assert!(
        matches!(&errors[..], [GraphError::Cycle { node, .. }] if node == "a" || node == "b"),
        "{errors:?}"
    );
}

#[test]
fn an_unknown_function_is_named_with_the_nearest_one() {
    let text = r#"
output = "a"
[nodes.a]
fn = "normal_color"
"#;
    let f = fixture(&[("typo", text)]);
    let errors = graph(&f, "typo").unwrap_err();
    match &errors[..] {
        [GraphError::Common(glaze_diag::Mistake::Unknown { name, help, .. })] => {
            assert_eq!(name, "normal_color");
            assert!(help.contains("normal_colour"), "{help}");
        }
        e => panic!("{e:?}"),
    }
}

/// A texture read switched by a feature: the variant with it on binds
/// the texture (at the material's fixed place for it) and reads `uv`;
/// with it off, neither — a texture's presence is in the key through the
/// feature, and a variant binds only what its selected nodes read.
#[test]
fn a_feature_switches_a_texture_and_its_bindings_on_and_off() {
    let f = fixture(&[(
        "detail",
        r#"
output = "c"
[features.detail]
default = true
[params.a_first]
type = "texture2d"
default = [1.0, 1.0, 1.0, 1.0]
[params.grain]
type = "texture2d"
default = [0.5, 0.5, 0.5, 1.0]
color_space = "linear"
[nodes.g]
fn = "texel"
in = { tex = "grain", tex_sampler = "grain" }
when = "detail"
[nodes.c]
fn = "add"
in = { a = "g", b = [0.1, 0.1, 0.1] }
"#,
    )]);
    let g = graph(&f, "detail").unwrap();
    assert_eq!(
        g.rates()["g"],
        Rate::Pixel,
        "a texture read is never folded or hoisted"
    );
    let on = g.generate(&[1], &[]);
    assert_eq!(
        on.interface.textures,
        [crate::TextureBinding {
            name: "grain".into(),
            texture: 4,
            sampler: 5
        }],
        "the second texture of the material, at 2 + 2k"
    );
    assert!(on.interface.attributes.uv && !on.interface.attributes.tangent);
    assert!(
        on.wgsl
            .contains("@group(1) @binding(4) var glaze_texture_grain: texture_2d<f32>;")
    );
    assert!(on.wgsl.contains("@location(10) uv: vec2<f32>"));
    let off = g.generate(&[0], &[]);
    assert!(off.interface.textures.is_empty());
    assert!(!off.interface.attributes.any());
    assert!(!off.wgsl.contains("glaze_texture") && !off.wgsl.contains("uv"));
}
