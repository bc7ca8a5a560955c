//! End-to-end tests of the variant compiler on the shipped project and on
//! fixtures in tests/fixtures.

mod common;

use common::*;
use glaze_compile::{Count, LoadOptions, Project, VariantKey};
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
        json!({ "directional": 1, "point": 0, "spot": 0, "capsule": 0, "sphere": 0, "disk": 0, "rect": 0 })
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
fn written_build_removes_only_shaders_its_previous_manifest_listed() {
    // The regression: `build` deleted every `.wgsl` in OUT/shaders it did
    // not write, the user's own files included.
    let p = shipped();
    let wide = build_with(&p, "directional=0..1", None);
    let narrow = build_with(&p, "directional=1", Some(&["lambert"]));
    let dir = std::env::temp_dir().join(format!("glaze-write-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(dir.join("shaders")).unwrap();
    std::fs::write(dir.join("shaders/mine.wgsl"), "// not glaze's").unwrap();
    wide.write(&dir).unwrap();
    assert_eq!(
        std::fs::read_to_string(dir.join("manifest.json")).unwrap(),
        wide.manifest_json()
    );
    narrow.write(&dir).unwrap();
    assert_eq!(
        std::fs::read_to_string(dir.join("manifest.json")).unwrap(),
        narrow.manifest_json()
    );
    assert!(
        dir.join("shaders/mine.wgsl").exists(),
        "a file glaze did not write was removed"
    );
    let mut left: Vec<String> = std::fs::read_dir(dir.join("shaders"))
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n != "mine.wgsl")
        .collect();
    left.sort();
    let want: Vec<String> = narrow.shaders.keys().map(|h| format!("{h}.wgsl")).collect();
    assert_eq!(
        left, want,
        "the previous build's shaders that this one lacks are gone"
    );
    let temps = std::fs::read_dir(&dir)
        .unwrap()
        .filter(|e| {
            e.as_ref()
                .unwrap()
                .file_name()
                .to_string_lossy()
                .contains(".tmp-")
        })
        .count();
    assert_eq!(temps, 0, "no temporary files are left");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn concurrent_builds_into_one_output_never_tear_it() {
    // The regression: two builds into one output deleted each other's
    // shaders, leaving a manifest that named missing files.
    let p = shipped();
    let a = build_with(&p, "directional=0..1", None);
    let b = build_with(&p, "point=0..2", Some(&["lambert", "gooch"]));
    let dir = std::env::temp_dir().join(format!("glaze-concurrent-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::thread::scope(|s| {
        for out in [&a, &b, &a, &b] {
            let dir = &dir;
            s.spawn(move || {
                for _ in 0..5 {
                    out.write(dir).unwrap();
                }
            });
        }
    });
    let text = std::fs::read_to_string(dir.join("manifest.json")).unwrap();
    assert!(text == a.manifest_json() || text == b.manifest_json());
    let m: serde_json::Value = serde_json::from_str(&text).unwrap();
    for v in m["variants"].as_array().unwrap() {
        let f = dir.join(v["wgsl"].as_str().unwrap());
        assert!(f.exists(), "{} is listed and missing", f.display());
    }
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

/// Regression: a variant without lights kept every node and function its
/// light sums read — standard's 32 (BRDF) feature combinations without
/// lights were 32 shaders, each evaluating the multiscatter table per pixel for
/// an empty loop, and gooch's hoisted `warm` for nothing. The sums are
/// zero there and read nothing: what only they read is pruned.
#[test]
fn a_variant_without_lights_prunes_what_only_its_sums_read() {
    let p = shipped();
    let out = build_with(&p, "directional=0..1", Some(&["gooch", "standard"]));
    let gooch = wgsl_of(&out, "gooch", &[], &[]);
    assert!(
        !gooch.contains("gooch_warm") && !gooch.contains("gooch_lit"),
        "{gooch}"
    );
    assert!(gooch.contains("let node_lights = vec3<f32>(0.0);"));
    let unlit = out
        .manifest
        .variants
        .iter()
        .find(|v| v.material == "gooch" && v.light_configs.is_empty())
        .unwrap();
    let hoist = unlit.hoist.as_ref().expect("cool and unlit are hoisted");
    assert!(
        !hoist.nodes.contains(&"warm".to_string()),
        "{:?}",
        hoist.nodes
    );
    // With a light, warm is hoisted and the lit term called.
    let lit = wgsl_of(&out, "gooch", &[("directional", 1)], &[]);
    assert!(lit.contains("gooch_lit"));
    // standard without lights: emissive alone, one shader for every
    // feature combination of the BRDF and the normal map (whose bent
    // normal only the sums read); `textured` reads the emissive texture.
    let shaders_of = |textured: bool| -> std::collections::BTreeSet<&str> {
        out.manifest
            .variants
            .iter()
            .filter(|v| v.material == "standard" && v.light_configs.is_empty())
            .filter(|v| v.features["textured"] == textured)
            .map(|v| v.hash.as_str())
            .collect()
    };
    assert_eq!(shaders_of(true).len(), 1, "{:?}", shaders_of(true));
    let shaders = shaders_of(false);
    assert_eq!(shaders.len(), 1, "{shaders:?}");
    let text = &out.shaders[*shaders.first().unwrap()];
    assert!(
        !text.contains("STANDARD_ENERGY") && !text.contains("ggx_d"),
        "{text}"
    );
    assert!(
        text.contains("add_vec3(node_lights, material.emissive)"),
        "{text}"
    );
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
        let total: u32 = v.lights.values().filter_map(|c| c.exact()).sum();
        assert_eq!(total, 1, "{:?}", v.lights);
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
    assert!(none.contains("let node_lights = vec3<f32>(0.0);"));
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
        hoist.contains("let node_unlit = gooch_unlit(vec3<f32>(0.0), vec3<f32>(0.0), node_cool);"),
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
    assert!(dir.iter().all(|v| v.lights["point"] == Count::Exact(0)));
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
fn variant_keys_are_unique_and_one_cache_line() {
    assert_eq!(std::mem::size_of::<VariantKey>(), 64);
    let p = shipped();
    let out = build_with(&p, glaze_compile::DEFAULT_LIGHTS, None);
    let mut keys: Vec<glaze_compile::KeyRecord> = out
        .manifest
        .variants
        .iter()
        .map(|v| v.key.clone())
        .collect();
    let n = keys.len();
    keys.sort_by_key(|k| serde_json::to_string(k).unwrap());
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
        proptest::prop_assert_eq!(m.radices.unpack(m.pack_features(&values)), values);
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
        only: Some(vec!["gooch".into()]),
        hoist: false,
        ..glaze_compile::BuildOptions::new(
            glaze_compile::LightSpec::parse("directional=1,point=1", &p.library).unwrap(),
        )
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
                only: Some(vec!["gooch".into()]),
                hoist,
                ..glaze_compile::BuildOptions::new(
                    glaze_compile::LightSpec::parse(&spec, &p.library).unwrap(),
                )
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
            only: Some(vec!["fx-const".into()]),
            hoist,
            ..glaze_compile::BuildOptions::new(
                glaze_compile::LightSpec::parse("directional=1", &p.library).unwrap(),
            )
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

#[test]
fn a_material_without_parameters_hoists_an_unfoldable_constant() {
    // The regression: the hoist shader named an undeclared
    // `MaterialParams` and the build failed as "a bug in glaze".
    let p = with_fixtures();
    let out = build_with(&p, "directional=1", Some(&["fx-no-params"]));
    let v = &out.manifest.variants[0];
    let h = v.hoist.as_ref().expect("the constant is hoisted");
    assert_eq!(h.nodes, ["c"]);
    let hoist = &out.shaders[&h.hash];
    assert!(!hoist.contains("MaterialParams"), "{hoist}");
    assert!(!out.shaders[&v.hash].contains("MaterialParams"));
}

#[test]
fn keys_are_unique_across_a_project_at_the_edges_of_exact_and_dynamic() {
    // Ranges that cross the specialisation threshold in several
    // configurations at once, at two thresholds: every variant of every
    // material has its own key, and equal keys only ever mean equal
    // variants.
    let p = shipped();
    for up_to in [0, 2, 8] {
        let spec = glaze_compile::LightSpec::parse(
            "directional=0..3,point=0..12,point:windowed=0..3,spot=0..2,capsule:none:integrated=0..1",
            &p.library,
        )
        .unwrap();
        let mut all = std::collections::BTreeMap::new();
        for (i, m) in p.materials.concrete().enumerate() {
            let g = p.graph(m).unwrap();
            let specs = glaze_compile::enumerate(
                i as u32,
                m,
                &g,
                &p.library,
                &spec,
                glaze_compile::Specialization::up_to(up_to),
                // standard's 128 feature combinations × 768 light
                // combinations pass the default budget: this test is of
                // keys, not budgets.
                1 << 20,
            )
            .unwrap();
            assert!(!specs.is_empty());
            for s in specs {
                let what = (m.name.clone(), s.features.clone(), s.lights.clone());
                if let Some(prev) = all.insert(s.key, what.clone()) {
                    panic!("{prev:?} and {what:?} share a key");
                }
            }
        }
        let dynamic = all.keys().filter(|k| k.lights.has_dynamic()).count();
        assert!(dynamic > 0, "up to {up_to}: no dynamic variant");
        eprintln!("up to {up_to}: {} variants, {dynamic} dynamic", all.len());
    }
}

#[test]
fn counts_past_the_threshold_build_one_dynamic_variant_per_presence() {
    let p = shipped();
    let out = build_with(&p, "point=0..300", Some(&["lambert"]));
    // 0..=8 exactly, and one dynamic variant for 9..=300.
    assert_eq!(out.manifest.variants.len(), 10);
    let last = out.manifest.variants.last().unwrap();
    assert_eq!(last.light_configs["point"], Count::Dynamic);
    assert!(last.light_bindings[0].dynamic);
    assert_eq!(last.light_bindings[0].lights_offset, 16);
    let wgsl = &out.shaders[&last.hash];
    assert!(!wgsl.contains("LIGHT_COUNT_POINT"), "{wgsl}");
    assert!(wgsl.contains("var<storage, read> lights_point: glaze_lights_point"));
}

#[test]
fn a_library_past_32_light_configurations_still_builds() {
    // The regression: a key held 32 slots and the library used 31, so one
    // more kind broke every build. Add a second point kind (six more
    // configurations) and build an unrelated material.
    at_root();
    let dir = std::env::temp_dir().join(format!("glaze-wide-library-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    for entry in walk("templates") {
        let to = dir.join(entry.strip_prefix("templates").unwrap());
        std::fs::create_dir_all(to.parent().unwrap()).unwrap();
        std::fs::copy(&entry, to).unwrap();
    }
    let lib = dir.join("library.toml");
    let text = std::fs::read_to_string(&lib).unwrap().replace(
        "# Distance falloffs:",
        "[[light]]\nname = \"bulb\"\nstruct = \"PointLight\"\ndirection = \"point_l\"\ndistance = \"point_distance\"\nfalloffs = [\"inverse_square\", \"none\", \"inverse_square_epsilon\", \"inverse_square_clamped\", \"windowed\", \"smooth\"]\n\n# Distance falloffs:",
    );
    std::fs::write(&lib, text).unwrap();
    let p = Project::load(&LoadOptions::new("materials", &dir))
        .unwrap_or_else(|r| panic!("{}", r.render()));
    assert!(p.library.configs.len() > 32, "{}", p.library.configs.len());
    let out = build_with(&p, "directional=1,bulb=2", Some(&["lambert"]));
    assert_eq!(
        out.manifest.variants[0].light_configs["bulb"],
        Count::Exact(2)
    );
    std::fs::remove_dir_all(dir).unwrap();
}

fn walk(dir: &str) -> Vec<std::path::PathBuf> {
    let mut out = Vec::new();
    let mut stack = vec![std::path::PathBuf::from(dir)];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(d).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                stack.push(p);
            } else {
                out.push(p);
            }
        }
    }
    out
}

#[test]
fn material_indices_past_u16_have_their_own_keys() {
    // The regression: the 65,537th material wrapped a u16 index onto the
    // first one's.
    let mut sources = glaze_diag::Sources::default();
    let files: Vec<_> = (0..65_537)
        .map(|i| {
            sources.add(
                format!("m/m{i:05}.toml"),
                "output = \"c\"\n[nodes.c]\nfn = \"f\"\n".to_string(),
            )
        })
        .collect();
    let (set, errors) = glaze_material::load_materials(&sources, &files);
    assert!(errors.is_empty());
    let last = set.concrete_index("m65536").unwrap();
    assert_eq!(last, 65_536);
    let a = VariantKey::new(0, 0, glaze_compile::LightKey::NONE);
    let b = VariantKey::new(
        VariantKey::material_index(last).unwrap(),
        0,
        glaze_compile::LightKey::NONE,
    );
    assert_ne!(a, b);
}

#[test]
fn a_derivative_node_stays_per_pixel_even_when_it_reads_only_parameters() {
    // The regression: `dpdx` in a material-rate node was hoisted into the
    // compute shader, which has no derivatives.
    at_root();
    let dir = std::env::temp_dir().join(format!("glaze-dpdx-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(
        dir.join("d.wgsl"),
        "fn wobble(c: vec3<f32>) -> vec3<f32> {\n    return c + abs(dpdx(c));\n}\n",
    )
    .unwrap();
    std::fs::write(
        dir.join("wobbly.toml"),
        "extends = \"lambert\"\nwgsl = [\"d.wgsl\"]\noutput = \"out\"\n\n[nodes.w]\nfn = \"wobble\"\nin = { c = \"surface\" }\n\n[nodes.out]\nfn = \"add_vec3\"\nin = { a = \"lights\", b = \"w\" }\n",
    )
    .unwrap();
    let mut opts = LoadOptions::new("materials", "templates");
    opts.extra_files = vec![dir.join("wobbly.toml")];
    let p = Project::load(&opts).unwrap_or_else(|r| panic!("{}", r.render()));
    let g = p.graph(p.materials.get("wobbly").unwrap()).unwrap();
    assert_eq!(g.rates()["w"], glaze_graph::Rate::Pixel);
    let out = build_with(&p, "directional=1", Some(&["wobbly"]));
    let v = &out.manifest.variants[0];
    let wgsl = &out.shaders[&v.hash];
    assert!(
        wgsl.contains("let node_w = wobble(material.surface);"),
        "{wgsl}"
    );
    if let Some(h) = &v.hoist {
        assert!(!h.nodes.contains(&"w".to_string()));
    }
    std::fs::remove_dir_all(dir).unwrap();
}

/// The same variant cross-compiled: naga's MSL and HLSL of lambert with two
/// point lights, snapshotted (SPIR-V and GLSL are checked by spirv-val and
/// glslangValidator in `cross_compiled_targets_validate`).
#[test]
fn lambert_variant_msl_and_hlsl_snapshots() {
    let p = shipped();
    let opts = glaze_compile::BuildOptions {
        only: Some(vec!["lambert".into()]),
        targets: vec![glaze_compile::Target::Msl, glaze_compile::Target::Hlsl],
        ..glaze_compile::BuildOptions::new(
            glaze_compile::LightSpec::parse("point=2", &p.library).unwrap(),
        )
    };
    let out =
        glaze_compile::build(&p, &opts).unwrap_or_else(|d| panic!("{}", p.sources.render(&d)));
    let v = out
        .manifest
        .variants
        .iter()
        .find(|v| v.lights.get("point") == Some(&glaze_compile::Count::Exact(2)))
        .unwrap();
    for (target, name) in [
        ("msl", "lambert_point2_msl"),
        ("hlsl", "lambert_point2_hlsl"),
    ] {
        let files = &v.targets[target];
        assert_eq!(files.len(), 1, "{files:?}");
        let text = String::from_utf8(out.files[&files[0]].clone()).unwrap();
        insta::assert_snapshot!(name, text);
    }
}

/// Every option that changes a build's output changes its fingerprint (a
/// no-op build trusts it); the cache directory does not.
#[test]
fn every_output_option_is_in_the_fingerprint() {
    let p = shipped();
    let base = glaze_compile::BuildOptions::new(
        glaze_compile::LightSpec::parse("point=1", &p.library).unwrap(),
    );
    let f0 = glaze_compile::fingerprint(&p, &base);
    let changed = [
        glaze_compile::BuildOptions {
            lights: glaze_compile::LightSpec::parse("point=2", &p.library).unwrap(),
            ..base.clone()
        },
        glaze_compile::BuildOptions {
            only: Some(vec!["lambert".into()]),
            ..base.clone()
        },
        glaze_compile::BuildOptions {
            hoist: false,
            ..base.clone()
        },
        glaze_compile::BuildOptions {
            specialize: glaze_compile::Specialization::up_to(0),
            ..base.clone()
        },
        glaze_compile::BuildOptions {
            max_variants: 10,
            ..base.clone()
        },
        glaze_compile::BuildOptions {
            targets: vec![glaze_compile::Target::Spirv],
            ..base.clone()
        },
    ];
    for (i, o) in changed.iter().enumerate() {
        assert_ne!(glaze_compile::fingerprint(&p, o), f0, "option {i}");
    }
    let cached = glaze_compile::BuildOptions {
        cache: Some("elsewhere".into()),
        ..base.clone()
    };
    assert_eq!(glaze_compile::fingerprint(&p, &cached), f0);
}

#[test]
fn concurrent_builds_sharing_a_cache_never_tear_it() {
    // Four builds at once write and read one cache directory; then a
    // build from the cache alone must equal a build without it.
    let p = shipped();
    let dir = std::env::temp_dir().join(format!("glaze-shared-cache-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let opts = |lights: &str, cache: bool| glaze_compile::BuildOptions {
        cache: cache.then(|| dir.clone()),
        ..glaze_compile::BuildOptions::new(
            glaze_compile::LightSpec::parse(lights, &p.library).unwrap(),
        )
    };
    std::thread::scope(|s| {
        for lights in [
            "directional=0..1",
            "point=0..2",
            "directional=0..1",
            "point=0..2",
        ] {
            let o = opts(lights, true);
            let p = &p;
            s.spawn(move || {
                for _ in 0..3 {
                    glaze_compile::build(p, &o).unwrap();
                }
            });
        }
    });
    for lights in ["directional=0..1", "point=0..2"] {
        let cached = glaze_compile::build(&p, &opts(lights, true)).unwrap();
        assert_eq!(cached.stats.validated, 0, "{lights}: all from the cache");
        let fresh = glaze_compile::build(&p, &opts(lights, false)).unwrap();
        assert_eq!(cached.manifest_json(), fresh.manifest_json(), "{lights}");
        assert_eq!(cached.shaders, fresh.shaders);
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn progress_is_told_of_every_variant_and_changes_nothing() {
    let p = shipped();
    let calls = std::sync::Arc::new(std::sync::Mutex::new(Vec::new()));
    let seen = calls.clone();
    let base = glaze_compile::BuildOptions::new(
        glaze_compile::LightSpec::parse(glaze_compile::DEFAULT_LIGHTS, &p.library).unwrap(),
    );
    let with = glaze_compile::BuildOptions {
        progress: Some(glaze_compile::Progress(std::sync::Arc::new(move |d, t| {
            seen.lock().unwrap().push((d, t))
        }))),
        ..base.clone()
    };
    let a = glaze_compile::build(&p, &with).unwrap();
    let b = glaze_compile::build(&p, &base).unwrap();
    assert_eq!(a.manifest_json(), b.manifest_json());
    let n = a.manifest.variants.len();
    let mut c = calls.lock().unwrap().clone();
    assert_eq!(c.len(), n);
    c.sort();
    assert_eq!(c, (1..=n).map(|d| (d, n)).collect::<Vec<_>>());
    assert_eq!(
        glaze_compile::fingerprint(&p, &with),
        glaze_compile::fingerprint(&p, &base)
    );
}

/// naga's WGSL of a module, for comparing two modules' content.
fn written(m: &naga::Module) -> String {
    let info = naga::valid::Validator::new(
        naga::valid::ValidationFlags::all(),
        naga::valid::Capabilities::default() | naga::valid::Capabilities::EARLY_DEPTH_TEST,
    )
    .validate(m)
    .unwrap_or_else(|e| panic!("{e:?}"));
    naga::back::wgsl::write_string(m, &info, naga::back::wgsl::WriterFlags::empty()).unwrap()
}

/// Guards `glaze_compile::Shapes`: a variant's module made from its
/// shape's IR with its light counts set must be exactly what parsing the
/// variant's own text gives — for every shipped material, every light
/// configuration alone at several counts and dynamic, and pairs of
/// configurations (several of one kind share one array).
#[test]
fn modules_made_from_a_shape_equal_the_parsed_variant() {
    let p = shipped();
    let shapes = glaze_compile::Shapes::default();
    let configs = p.library.configs.len();
    let mut lists: Vec<Vec<(usize, Count)>> = Vec::new();
    for s in 0..configs {
        for c in [
            Count::Exact(1),
            Count::Exact(3),
            Count::Exact(2),
            Count::Dynamic,
        ] {
            lists.push(vec![(s, c)]);
        }
    }
    for s in 0..configs.min(10) {
        for t in s + 1..configs.min(10) {
            for (a, b) in [(1, 2), (2, 1), (4, 4)] {
                lists.push(vec![(s, Count::Exact(a)), (t, Count::Exact(b))]);
            }
        }
    }
    let (mut compared, mut shaped) = (0, 0);
    for m in p.materials.concrete() {
        let g = p.graph(m).unwrap();
        let features: Vec<usize> = m.features.iter().map(|f| f.default).collect();
        for lights in &lists {
            let code = g.generate(&features, lights);
            let parsed = naga::front::wgsl::parse_str(&code.wgsl)
                .unwrap_or_else(|e| panic!("{}", e.emit_to_string(&code.wgsl)));
            if code.counts.is_empty() {
                // Its own shape: parsed from its text (see `Shapes::module`).
                assert!(shapes.module(&code).is_none());
                continue;
            }
            compared += 1;
            if let Some(made) = shapes.module(&code) {
                shaped += 1;
                assert_eq!(
                    written(&made),
                    written(&parsed),
                    "{} at {lights:?}: the shape's module differs from the parsed text",
                    m.name
                );
            }
        }
    }
    // Every variant with count constants is made from a shape (also where
    // several configurations of one kind loop over literal sub-ranges:
    // those have a shape per count), and far fewer shapes than variants
    // were parsed.
    assert!(compared > 1000, "{compared} variants compared");
    assert_eq!(shaped, compared, "{shaped} of {compared} made from a shape");
    assert!(
        shapes.parsed() * 2 < compared,
        "{} shapes parsed for {compared} variants",
        shapes.parsed()
    );
}

/// A build parses one text per shape: the variants that differ only in
/// their light counts are made from its IR (`BuildStats::parsed`).
#[test]
fn a_build_parses_each_shape_once() {
    let p = shipped();
    let out = build_with(&p, "directional=0..3,point=0..4", None);
    let s = &out.stats;
    // 4 × 5 light counts per material and feature values, in 4 shapes
    // (each kind with lights or without).
    assert!(s.validated >= 100, "{s:?}");
    assert!(s.parsed > 0 && s.parsed * 4 <= s.validated, "{s:?}");
}

/// A variant whose text fails is located at the node that made it, also
/// when the build would make it from a shape: the shape of the broken text
/// does not parse, and the variant's own text names the node.
#[test]
fn a_failing_variant_is_located_at_its_node_through_the_shape_path() {
    let p = shipped();
    let m = p.materials.get("gooch").unwrap();
    let g = p.graph(m).unwrap();
    let features: Vec<usize> = m.features.iter().map(|f| f.default).collect();
    let point = p
        .library
        .configs
        .iter()
        .position(|c| c.label == "point")
        .unwrap();
    let mut code = g.generate(&features, &[(point, Count::Exact(2))]);
    let shapes = glaze_compile::Shapes::default();
    glaze_compile::validate_shaped(&shapes, &code, "good", |_| None).unwrap();
    assert_eq!(
        shapes.parsed(),
        1,
        "the good variant went through its shape"
    );
    // Break one node's line, keeping its length (so every recorded range
    // still holds).
    let broken = |node: &str| format!("    let node_{node} = 1u + vec3<f32>(0.0); //");
    let (range, origin, mut bad) = code
        .origins
        .iter()
        .find_map(|(r, o)| match o {
            glaze_graph::Origin::Node(n) if r.len() > broken(n).len() => {
                Some((r.clone(), o.clone(), broken(n)))
            }
            _ => None,
        })
        .expect("a node line");
    bad.push_str(&"-".repeat(range.len() - bad.len() - 1));
    bad.push('\n');
    code.wgsl.replace_range(range.clone(), &bad);
    let e = glaze_compile::validate_shaped(&shapes, &code, "broken", |_| None).unwrap_err();
    assert_eq!(e.origin, origin, "{}", e.report);
}

#[test]
fn a_build_makes_one_ubershader_per_combination_of_static_axes() {
    let p = shipped();
    let only = ["standard", "gooch-rim", "lambert"];
    let out = build_with_ubershaders(&p, glaze_compile::DEFAULT_LIGHTS, Some(&only));
    let exact = build_with(&p, glaze_compile::DEFAULT_LIGHTS, Some(&only));
    let uber = |m: &str| -> Vec<&glaze_compile::VariantRecord> {
        out.manifest
            .variants
            .iter()
            .filter(|v| v.material == m && v.key.output & VariantKey::ANY_FEATURES != 0)
            .collect()
    };
    // standard's textures decide its bindings: textured × normal_mapped
    // stay static; its four BRDF axes are read at run time.
    let standard = uber("standard");
    assert_eq!(standard.len(), 4);
    for v in &standard {
        for axis in ["fresnel", "visibility", "diffuse", "multiscatter"] {
            assert_eq!(v.features[axis], json!("any"), "{:?}", v.features);
        }
        assert!(v.features["textured"].is_boolean() && v.features["normal_mapped"].is_boolean());
        assert_eq!(
            v.light_configs,
            [
                ("directional".to_string(), Count::Dynamic),
                ("point".to_string(), Count::Dynamic)
            ]
            .into()
        );
        let (size, at) = (v.params_size.unwrap(), v.features_offset.unwrap());
        assert_eq!(size - at, 32, "six axes: two vec4<u32>");
        assert!(out.shaders[&v.hash].contains("glaze_features: array<vec4<u32>, 2>"));
    }
    assert_eq!(uber("gooch-rim").len(), 1);
    assert_eq!(uber("gooch-rim")[0].features["rim"], json!("any"));
    // Without a dynamic axis the dynamic-lights variant is the ubershader.
    assert!(uber("lambert").is_empty());
    assert!(out.manifest.variants.iter().any(|v| v.material == "lambert"
        && v.light_configs.values().all(|c| *c == Count::Dynamic)
        && v.light_configs.len() == 2));
    // The exact variants are the same with or without ubershaders.
    assert_eq!(
        out.manifest.variants.len(),
        exact.manifest.variants.len() + 4 + 1 + 1
    );
    // No two share a key.
    let mut keys: Vec<String> = out
        .manifest
        .variants
        .iter()
        .map(|v| format!("{:?}", v.key))
        .collect();
    keys.sort();
    keys.dedup();
    assert_eq!(keys.len(), out.manifest.variants.len());
}
