//! Every encoding the shipped library declares, and every antialiasing
//! pass, makes a shader that naga validates, for both sources.

use std::path::Path;

use glaze_compile::{LoadOptions, Project};
use glaze_pass::{Source, encode_pass, validate};

#[test]
fn every_shipped_encoding_makes_a_valid_pass() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let p = Project::load(&LoadOptions::new(
        root.join("materials"),
        root.join("templates"),
    ))
    .unwrap_or_else(|r| panic!("{}", r.render()));
    let names: Vec<&String> = p.library.encodings.keys().collect();
    assert_eq!(names, ["gamma", "linear", "sqrt", "srgb", "srgb_target"]);
    for name in names {
        for source in [Source::Float, Source::Bits] {
            let code = encode_pass(&p.library, name, source).unwrap();
            validate(&code).unwrap_or_else(|e| panic!("{name} {source:?}: {e}\n{}", code.wgsl));
            let f = &p.library.encodings[name].function;
            assert!(code.wgsl.contains(&format!("fn {f}(")), "{name}");
            // Only the chosen encoding's function is in the pass.
            for other in ["encode_srgb", "encode_gamma", "encode_sqrt"] {
                if other != f {
                    assert!(
                        !code.wgsl.contains(&format!("fn {other}(")),
                        "{name} holds {other}"
                    );
                }
            }
        }
    }
    assert_eq!(
        encode_pass(&p.library, "gamma", Source::Float)
            .unwrap()
            .params,
        ["gamma"]
    );
    assert!(
        encode_pass(&p.library, "srgb_target", Source::Float)
            .unwrap()
            .srgb_target
    );
}

#[test]
fn every_antialiasing_pass_validates_for_both_sources() {
    use glaze_pass::{AaPass, aa_pass};
    for pass in [
        AaPass::Resolve,
        AaPass::Accumulate,
        AaPass::MsaaResolve,
        AaPass::Morphological,
        AaPass::Widen,
    ] {
        for source in [Source::Float, Source::Bits] {
            let code = aa_pass(pass, source);
            validate(&code).unwrap_or_else(|e| panic!("{pass:?} {source:?}: {e}\n{}", code.wgsl));
        }
    }
}

#[test]
fn every_compositing_pass_validates_for_both_sources() {
    use glaze_pass::{CompositePass, WeightedComposite, composite_pass};
    for pass in [
        CompositePass::Layer,
        CompositePass::Copy,
        CompositePass::Weighted(WeightedComposite::McGuireBavoil),
        CompositePass::Weighted(WeightedComposite::Meshkin),
        CompositePass::Weighted(WeightedComposite::Average),
        CompositePass::List,
    ] {
        for source in [Source::Float, Source::Bits] {
            let code = composite_pass(pass, source);
            validate(&code).unwrap_or_else(|e| panic!("{pass:?} {source:?}: {e}\n{}", code.wgsl));
        }
    }
}

/// The constant a pass's file declares, from naga's IR.
fn constant(m: &naga::Module, name: &str) -> naga::Literal {
    let (_, c) = m
        .constants
        .iter()
        .find(|(_, c)| c.name.as_deref() == Some(name))
        .unwrap_or_else(|| panic!("no constant {name}"));
    match m.global_expressions[c.init] {
        naga::Expression::Literal(l) => l,
        ref e => panic!("{name} = {e:?}"),
    }
}

#[test]
fn the_limits_the_files_declare_are_the_ones_the_renderer_sizes_for() {
    use glaze_pass::{AaPass, CompositePass, LIST_CAPACITY, MORPHOLOGICAL_SEARCH};
    let m = validate(&glaze_pass::aa_pass(AaPass::Morphological, Source::Float)).unwrap();
    assert_eq!(
        constant(&m, "GLAZE_SEARCH"),
        naga::Literal::I32(MORPHOLOGICAL_SEARCH)
    );
    let m = validate(&glaze_pass::composite_pass(
        CompositePass::List,
        Source::Bits,
    ))
    .unwrap();
    assert_eq!(
        constant(&m, "GLAZE_LIST_CAPACITY"),
        naga::Literal::U32(LIST_CAPACITY)
    );
}

#[test]
fn every_pass_has_the_named_entry_points() {
    use glaze_pass::{AaPass, CompositePass, FRAGMENT_ENTRY, VERTEX_ENTRY};
    let codes = [
        glaze_pass::aa_pass(AaPass::Resolve, Source::Float),
        glaze_pass::composite_pass(CompositePass::Layer, Source::Bits),
    ];
    for c in &codes {
        let m = validate(c).unwrap();
        let names: Vec<&str> = m.entry_points.iter().map(|e| e.name.as_str()).collect();
        assert_eq!(names, [VERTEX_ENTRY, FRAGMENT_ENTRY]);
    }
    let shadow = naga::front::wgsl::parse_str(glaze_pass::SHADOW_PASS).unwrap();
    let names: Vec<&str> = shadow
        .entry_points
        .iter()
        .map(|e| e.name.as_str())
        .collect();
    assert_eq!(names, [VERTEX_ENTRY, FRAGMENT_ENTRY]);
}
