//! End-to-end tests of the variant compiler on the shipped project and on
//! fixtures in tests/fixtures.

mod common;

use common::*;
use glaze_compile::{LoadOptions, Project, VariantKey, pack_features, unpack_features};
use serde_json::json;

fn with_fixtures() -> Project {
    at_root();
    let mut opts = LoadOptions::new("materials", "templates");
    let mut files: Vec<_> = std::fs::read_dir("tests/fixtures")
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    files.sort();
    opts.extra_files = files;
    Project::load(&opts).unwrap_or_else(|r| panic!("{}", r.render()))
}

#[test]
fn shipped_materials_build_and_every_variant_passes_naga_validation() {
    let p = shipped();
    let out = build_with(&p, glaze_compile::DEFAULT_LIGHTS, None);
    let count = |m: &str| {
        out.manifest
            .variants
            .iter()
            .filter(|v| v.material == m)
            .count()
    };
    // 3 directional counts x 5 point counts; gooch-rim doubles by `rim`;
    // gooch-classic takes exactly one light of either kind.
    assert_eq!(count("gooch"), 15);
    assert_eq!(count("lambert"), 15);
    assert_eq!(count("gooch-rim"), 30);
    assert_eq!(count("gooch-classic"), 2);
    assert_eq!(count("surface"), 0, "abstract materials are not built");
    for v in &out.manifest.variants {
        assert_eq!(v.wgsl, format!("shaders/{}.wgsl", v.hash));
        assert_eq!(glaze_compile::hash_wgsl(&out.shaders[&v.hash]), v.hash);
        assert_eq!(v.entry_points.vertex, "vs_main");
        assert_eq!(v.entry_points.fragment, "fs_main");
    }
}

#[test]
fn manifest_lists_material_features_lights_hash_and_entry_points() {
    let p = shipped();
    let out = build_with(&p, "directional=1", Some(&["gooch-rim"]));
    let json: serde_json::Value = serde_json::from_str(&out.manifest_json()).unwrap();
    let variants = json["variants"].as_array().unwrap();
    assert_eq!(variants.len(), 2);
    let v = &variants[0];
    assert_eq!(v["material"], "gooch-rim");
    assert_eq!(v["features"], json!({ "rim": false }));
    assert_eq!(
        v["lights"],
        json!({ "directional": 1, "point": 0, "spot": 0, "capsule": 0 })
    );
    assert_eq!(v["light_configs"], json!({ "directional": 1 }));
    assert_eq!(
        v["entry_points"],
        json!({ "vertex": "vs_main", "fragment": "fs_main" })
    );
    assert!(v["hash"].as_str().unwrap().len() == 32);
    let m = &json["materials"][0];
    assert_eq!(m["name"], "gooch-rim");
    // MaterialParams { rim_color: vec3, rim_power: f32, surface: vec3 }:
    // rim_power packs into rim_color's padding.
    let offsets: Vec<(String, u64)> = m["params"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| {
            (
                p["name"].as_str().unwrap().to_string(),
                p["offset"].as_u64().unwrap(),
            )
        })
        .collect();
    assert_eq!(
        offsets,
        [
            ("rim_color".into(), 0),
            ("rim_power".into(), 12),
            ("surface".into(), 16)
        ]
    );
    assert_eq!(m["params_size"], 32);
}

#[test]
fn same_inputs_give_byte_identical_output_on_any_thread_count() {
    let p = shipped();
    let a = build_with(&p, glaze_compile::DEFAULT_LIGHTS, None);
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap();
    let b = pool.install(|| build_with(&p, glaze_compile::DEFAULT_LIGHTS, None));
    let q = shipped();
    let c = build_with(&q, glaze_compile::DEFAULT_LIGHTS, None);
    assert_eq!(a.manifest_json(), b.manifest_json());
    assert_eq!(a.manifest_json(), c.manifest_json());
    assert_eq!(a.shaders, b.shaders);
    assert_eq!(a.shaders, c.shaders);
}

#[test]
fn written_build_is_deterministic_and_removes_stale_shaders() {
    let p = shipped();
    let out = build_with(&p, "directional=0..1", None);
    let dir = std::env::temp_dir().join(format!("glaze-write-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(dir.join("shaders")).unwrap();
    std::fs::write(dir.join("shaders/stale.wgsl"), "old").unwrap();
    out.write(&dir).unwrap();
    let manifest = std::fs::read_to_string(dir.join("manifest.json")).unwrap();
    assert_eq!(manifest, out.manifest_json());
    assert!(!dir.join("shaders/stale.wgsl").exists());
    let files = std::fs::read_dir(dir.join("shaders")).unwrap().count();
    assert_eq!(files, out.shaders.len());
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn gooch_variant_wgsl_snapshot() {
    let p = shipped();
    let out = build_with(&p, "directional=1,point=1", Some(&["gooch"]));
    let wgsl = wgsl_of(&out, "gooch", &[("directional", 1), ("point", 1)], &[]);
    insta::assert_snapshot!("gooch_directional1_point1", wgsl);
}

#[test]
fn gooch_classic_variant_wgsl_snapshot() {
    let p = shipped();
    let out = build_with(&p, "directional=1", Some(&["gooch-classic"]));
    let wgsl = wgsl_of(&out, "gooch-classic", &[("directional", 1)], &[]);
    insta::assert_snapshot!("gooch_classic_directional1", wgsl);
}

#[test]
fn lambert_variant_wgsl_snapshot() {
    let p = shipped();
    let out = build_with(&p, "point=2", Some(&["lambert"]));
    let wgsl = wgsl_of(&out, "lambert", &[("point", 2)], &[]);
    insta::assert_snapshot!("lambert_point2", wgsl);
}

#[test]
fn gooch_rim_variant_wgsl_snapshots() {
    let p = shipped();
    let out = build_with(&p, "directional=1", Some(&["gooch-rim"]));
    let on = wgsl_of(
        &out,
        "gooch-rim",
        &[("directional", 1)],
        &[("rim", json!(true))],
    );
    let off = wgsl_of(
        &out,
        "gooch-rim",
        &[("directional", 1)],
        &[("rim", json!(false))],
    );
    insta::assert_snapshot!("gooch_rim_on_directional1", on);
    insta::assert_snapshot!("gooch_rim_off_directional1", off);
}

#[test]
fn switched_off_feature_leaves_no_code_behind() {
    let p = shipped();
    let out = build_with(&p, "directional=1", Some(&["gooch-rim", "gooch"]));
    let off = wgsl_of(
        &out,
        "gooch-rim",
        &[("directional", 1)],
        &[("rim", json!(false))],
    );
    let on = wgsl_of(
        &out,
        "gooch-rim",
        &[("directional", 1)],
        &[("rim", json!(true))],
    );
    assert!(on.contains("fn rim_light") && on.contains("node_rim"));
    assert!(!off.contains("rim_light"), "the rim function is pruned");
    assert!(!off.contains("node_rim") && !off.contains("node_with_rim"));
    // Apart from the parameter block (shared by all variants of a
    // material, for one pipeline layout), rim off is exactly gooch.
    let gooch = wgsl_of(&out, "gooch", &[("directional", 1)], &[]);
    let strip = |s: &str| s.replace("    rim_color: vec3<f32>,\n    rim_power: f32,\n", "");
    assert_eq!(strip(off), gooch);
}

#[test]
fn lambert_prunes_the_unlit_term_and_the_final_addition() {
    let p = shipped();
    let out = build_with(&p, "directional=1", Some(&["lambert"]));
    let wgsl = wgsl_of(&out, "lambert", &[("directional", 1)], &[]);
    assert!(!wgsl.contains("f_unlit") && !wgsl.contains("add_vec3"));
    assert!(wgsl.contains("return vec4<f32>(node_lights, 1.0);"));
}

#[test]
fn gooch_classic_uses_the_light_direction_but_not_its_colour_or_falloff() {
    let p = shipped();
    let out = build_with(&p, "point=1", Some(&["gooch-classic"]));
    let wgsl = wgsl_of(&out, "gooch-classic", &[("point", 1)], &[]);
    assert!(wgsl.contains("let l = point_l(light, p);"));
    assert!(!wgsl.contains("let c_light") && !wgsl.contains("falloff_inverse_square"));
    assert!(!wgsl.contains("point_distance"));
}

#[test]
fn gooch_classic_takes_exactly_one_light() {
    let p = shipped();
    let out = build_with(&p, "directional=0..2,point=0..4", Some(&["gooch-classic"]));
    for v in &out.manifest.variants {
        assert_eq!(v.lights.values().sum::<u32>(), 1, "{:?}", v.lights);
    }
}

#[test]
fn light_counts_are_compile_time_constants_and_absent_kinds_leave_no_binding() {
    let p = shipped();
    let out = build_with(&p, "point=3", Some(&["gooch"]));
    let wgsl = wgsl_of(&out, "gooch", &[("point", 3)], &[]);
    assert!(wgsl.contains("const LIGHT_COUNT_POINT: u32 = 3u;"));
    assert!(wgsl.contains("array<PointLight, LIGHT_COUNT_POINT>"));
    assert!(!wgsl.contains("DirectionalLight") && !wgsl.contains("LIGHT_COUNT_DIRECTIONAL"));
    let out = build_with(&p, "point=0", Some(&["gooch"]));
    let none = wgsl_of(&out, "gooch", &[], &[]);
    assert!(!none.contains("lights_") && !none.contains("for ("));
    assert!(none.contains("let node_lights = vec3<f32>();"));
}

#[test]
fn slot_implementation_replaces_the_interface_default() {
    let p = shipped();
    let out = build_with(&p, "directional=1", Some(&["gooch"]));
    let wgsl = wgsl_of(&out, "gooch", &[("directional", 1)], &[]);
    assert!(wgsl.contains("let node_lit = gooch_lit(l, n, v, node_warm);"));
    // The unlit slot is material-rate: hoisted, evaluated by the compute
    // shader with the ports gooch_unlit never reads given zero.
    assert!(wgsl.contains("let node_unlit = hoisted.unlit;"));
    let hoist = &out.shaders[&out.manifest.variants[0].hoist.as_ref().unwrap().hash];
    assert!(
        hoist.contains("let node_unlit = gooch_unlit(vec3<f32>(), vec3<f32>(), node_cool);"),
        "{hoist}"
    );
    assert!(!wgsl.contains("fn f_lit") && !wgsl.contains("fn f_unlit"));
}

#[test]
fn extends_overrides_parameters_and_keeps_the_parent_graph() {
    let p = shipped();
    let rim = p.materials.get("gooch-rim").unwrap();
    assert_eq!(rim.chain, ["gooch-rim", "gooch", "surface"]);
    assert!(rim.nodes.contains_key("cool") && rim.nodes.contains_key("lights"));
    let lambert = p.materials.get("lambert").unwrap();
    assert_eq!(lambert.params["surface"].default, [0.8, 0.8, 0.8]);
}

#[test]
fn enum_feature_switches_nodes_and_pruned_nodes_vanish() {
    let p = with_fixtures();
    let out = build_with(&p, "directional=1", Some(&["fx-enum"]));
    assert_eq!(out.manifest.variants.len(), 3);
    let full = wgsl_of(
        &out,
        "fx-enum",
        &[("directional", 1)],
        &[("tone", json!("full"))],
    );
    let cool = wgsl_of(
        &out,
        "fx-enum",
        &[("directional", 1)],
        &[("tone", json!("cool_only"))],
    );
    let warm = wgsl_of(
        &out,
        "fx-enum",
        &[("directional", 1)],
        &[("tone", json!("warm_only"))],
    );
    assert!(full.contains("return vec4<f32>(node_shaded, 1.0);"));
    assert!(!full.contains("node_toned"));
    // cool_only and warm_only take the same branch: same code, one file.
    assert_eq!(cool, warm);
    assert!(cool.contains("let node_toned = hoisted.toned;"));
    let v = out
        .manifest
        .variants
        .iter()
        .find(|v| v.features["tone"] == json!("cool_only"))
        .unwrap();
    let hoist = &out.shaders[&v.hoist.as_ref().unwrap().hash];
    assert!(
        hoist.contains("let node_toned = add_vec3(node_cool, node_warm);"),
        "{hoist}"
    );
    assert!(
        !cool.contains("for ("),
        "the light sum is pruned with `shaded`"
    );
    assert!(
        !full.contains("pick_cool") && !cool.contains("scale_vec3"),
        "unused nodes are pruned"
    );
}

#[test]
fn identical_wgsl_is_stored_once() {
    let p = with_fixtures();
    let out = build_with(&p, "directional=1", Some(&["fx-dead-feature"]));
    assert_eq!(out.manifest.variants.len(), 2);
    assert_eq!(out.manifest.variants[0].hash, out.manifest.variants[1].hash);
    assert_eq!(out.shaders.len(), 1);
}

#[test]
fn a_material_limits_its_light_kinds_and_unlit_materials_ignore_lights() {
    let p = with_fixtures();
    let out = build_with(
        &p,
        "directional=0..2,point=0..4",
        Some(&["fx-directional-only", "fx-unlit"]),
    );
    let dir: Vec<_> = out
        .manifest
        .variants
        .iter()
        .filter(|v| v.material == "fx-directional-only")
        .collect();
    assert_eq!(dir.len(), 3);
    assert!(dir.iter().all(|v| v.lights["point"] == 0));
    let unlit: Vec<_> = out
        .manifest
        .variants
        .iter()
        .filter(|v| v.material == "fx-unlit")
        .collect();
    assert_eq!(
        unlit.len(),
        1,
        "no light sum: one variant, not one per light count"
    );
}

#[test]
fn pinned_feature_halves_the_variant_space() {
    let p = with_fixtures();
    let out = build_with(&p, "directional=0..2,point=0..4", Some(&["fx-pinned"]));
    assert_eq!(out.manifest.variants.len(), 15);
    assert!(
        out.manifest
            .variants
            .iter()
            .all(|v| v.features["rim"] == json!(false))
    );
}

#[test]
fn variant_keys_are_unique_and_small() {
    // u16 + u32 + one u8 count per light configuration slot.
    assert!(std::mem::size_of::<VariantKey>() <= 40);
    let p = shipped();
    let out = build_with(&p, glaze_compile::DEFAULT_LIGHTS, None);
    let mut keys: Vec<VariantKey> = out.manifest.variants.iter().map(|v| v.key).collect();
    let n = keys.len();
    keys.sort();
    keys.dedup();
    assert_eq!(keys.len(), n);
}

proptest::proptest! {
    #[test]
    fn feature_packing_round_trips(radices in proptest::collection::vec(2usize..5, 0..6), seed in 0u64..u64::MAX) {
        let mut sources = glaze_diag::Sources::default();
        let mut text = String::from("output = \"c\"\n[nodes.c]\nfn = \"f\"\n");
        for (i, r) in radices.iter().enumerate() {
            let values: Vec<String> = (0..*r).map(|v| format!("\"v{v}\"")).collect();
            text.push_str(&format!("[features.a{i}]\nvalues = [{}]\n", values.join(", ")));
        }
        let file = sources.add("m.toml", text);
        let (set, errors) = glaze_material::load_materials(&sources, &[file]);
        proptest::prop_assert!(errors.is_empty());
        let m = set.get("m").unwrap();
        let mut s = seed;
        let values: Vec<usize> = m.features.iter().map(|f| {
            let v = (s % f.values.len() as u64) as usize;
            s /= f.values.len() as u64;
            v
        }).collect();
        proptest::prop_assert_eq!(unpack_features(m, pack_features(m, &values)), values);
    }
}

#[test]
fn rates_follow_the_inputs_their_functions_read() {
    use glaze_graph::Rate;
    let p = shipped();
    let g = p.graph(p.materials.get("gooch").unwrap()).unwrap();
    let r = g.rates();
    // c_cool, c_warm depend on the parameter only; gooch_unlit takes n and
    // v for the interface but reads only `cool`: ½·c_cool is material-rate,
    // as the seed's uFUnlit.
    assert_eq!(r["cool"], Rate::Material);
    assert_eq!(r["warm"], Rate::Material);
    assert_eq!(r["unlit"], Rate::Material);
    assert_eq!(r["lit"], Rate::Pixel);
    assert_eq!(r["term"], Rate::Pixel);
    assert_eq!(r["shaded"], Rate::Pixel);
    let fx = with_fixtures();
    let unlit = fx.graph(fx.materials.get("fx-unlit").unwrap()).unwrap();
    assert_eq!(unlit.rates()["c"], Rate::Material);
    let out = build_with(&p, "directional=1", Some(&["gooch"]));
    assert_eq!(out.manifest.variants[0].rates["unlit"], "material");
}

#[test]
fn gooch_fragment_shader_computes_no_material_rate_terms() {
    let p = shipped();
    let out = build_with(&p, "directional=1,point=1", Some(&["gooch"]));
    let v = &out.manifest.variants[0];
    let wgsl = &out.shaders[&v.hash];
    let fs = &wgsl[wgsl.find("@fragment").unwrap()..];
    // c_cool, c_warm and ½·c_cool are neither computed per pixel nor even
    // present in the render variant: they arrive as uniforms.
    for absent in [
        "gooch_cool",
        "gooch_warm",
        "gooch_unlit",
        "0.55",
        "0.3, 0.3",
    ] {
        assert!(!wgsl.contains(absent), "`{absent}` in the render variant");
    }
    assert!(
        fs.contains("let node_unlit = hoisted.unlit;")
            && fs.contains("let node_warm = hoisted.warm;")
    );
    let h = v.hoist.as_ref().unwrap();
    assert_eq!(h.members, ["unlit", "warm"]);
    assert_eq!(h.nodes, ["cool", "unlit", "warm"]);
    assert_eq!(h.entry_point, "hoist_main");
    // --no-hoist keeps everything in the fragment shader.
    let opts = glaze_compile::BuildOptions {
        lights: glaze_compile::LightSpec::parse("directional=1,point=1", &p.library).unwrap(),
        only: Some(vec!["gooch".into()]),
        hoist: false,
    };
    let flat = glaze_compile::build(&p, &opts).unwrap();
    let v = &flat.manifest.variants[0];
    assert!(v.hoist.is_none());
    assert!(flat.shaders[&v.hash].contains("let node_cool = gooch_cool(material.surface);"));
}

/// Expressions of the fragment stage in naga's IR: the entry point's and
/// those of every function it calls (each function once).
fn fragment_expressions(wgsl: &str) -> usize {
    fn calls(block: &naga::Block, out: &mut Vec<naga::Handle<naga::Function>>) {
        for s in block.iter() {
            match s {
                naga::Statement::Call { function, .. } => out.push(*function),
                naga::Statement::Block(b) => calls(b, out),
                naga::Statement::If { accept, reject, .. } => {
                    calls(accept, out);
                    calls(reject, out);
                }
                naga::Statement::Loop {
                    body, continuing, ..
                } => {
                    calls(body, out);
                    calls(continuing, out);
                }
                naga::Statement::Switch { cases, .. } => {
                    cases.iter().for_each(|c| calls(&c.body, out))
                }
                _ => {}
            }
        }
    }
    let m = naga::front::wgsl::parse_str(wgsl).unwrap();
    let ep = m.entry_points.iter().find(|e| e.name == "fs_main").unwrap();
    let mut total = ep.function.expressions.len();
    let mut stack = Vec::new();
    calls(&ep.function.body, &mut stack);
    let mut seen = std::collections::BTreeSet::new();
    while let Some(f) = stack.pop() {
        if seen.insert(f) {
            total += m.functions[f].expressions.len();
            calls(&m.functions[f].body, &mut stack);
        }
    }
    total
}

#[test]
fn hoisting_shrinks_the_fragment_stage_of_gooch() {
    let p = shipped();
    for n in [1, 4, 16] {
        let spec = format!("point={n}");
        let mut counts = Vec::new();
        for hoist in [true, false] {
            let opts = glaze_compile::BuildOptions {
                lights: glaze_compile::LightSpec::parse(&spec, &p.library).unwrap(),
                only: Some(vec!["gooch".into()]),
                hoist,
            };
            let out = glaze_compile::build(&p, &opts).unwrap();
            counts.push(fragment_expressions(
                &out.shaders[&out.manifest.variants[0].hash],
            ));
        }
        eprintln!(
            "gooch, {n} point light(s): fragment expressions hoisted {} vs per pixel {}",
            counts[0], counts[1]
        );
        assert!(counts[0] < counts[1]);
    }
}

#[test]
fn constant_nodes_are_folded_at_generation_time() {
    let p = with_fixtures();
    assert_eq!(
        p.graph(p.materials.get("fx-const").unwrap())
            .unwrap()
            .rates()["tint"],
        glaze_graph::Rate::Constant
    );
    for hoist in [true, false] {
        let opts = glaze_compile::BuildOptions {
            lights: glaze_compile::LightSpec::parse("directional=1", &p.library).unwrap(),
            only: Some(vec!["fx-const".into()]),
            hoist,
        };
        let out = glaze_compile::build(&p, &opts).unwrap();
        let v = &out.manifest.variants[0];
        let render = &out.shaders[&v.hash];
        assert!(
            !render.contains("scale_vec3"),
            "the folded call is gone (hoist {hoist})"
        );
        let shader_with_tint = match &v.hoist {
            Some(h) => out.shaders[&h.hash].clone(),
            None => render.clone(),
        };
        assert!(
            shader_with_tint.contains("let node_tint = vec3<f32>(2.0, 1.0, 0.5);"),
            "hoist {hoist}:\n{shader_with_tint}"
        );
        assert!(!shader_with_tint.contains("fn scale_vec3"));
    }
}
