//! The examples of docs/materials.md are real: each block marked
//! `<!-- file: PATH -->` is written out and the project built with them.

mod common;

use std::path::PathBuf;

use glaze_compile::{BuildOptions, DEFAULT_LIGHTS, LightSpec, LoadOptions, Project, build};

#[test]
fn docs_examples_build() {
    common::at_root();
    let doc = std::fs::read_to_string("docs/materials.md").unwrap();
    let dir = std::env::temp_dir().join(format!("glaze-docs-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(dir.join("materials")).unwrap();
    let mut files: Vec<PathBuf> = Vec::new();
    let mut lines = doc.lines();
    while let Some(line) = lines.next() {
        let Some(path) = line
            .strip_prefix("<!-- file: ")
            .and_then(|l| l.strip_suffix(" -->"))
        else {
            continue;
        };
        let fence = lines.next().unwrap();
        assert!(
            fence.starts_with("```"),
            "a code block follows the marker of {path}"
        );
        let body: Vec<&str> = lines
            .by_ref()
            .take_while(|l| !l.starts_with("```"))
            .collect();
        let target = dir.join(path);
        std::fs::write(&target, body.join("\n") + "\n").unwrap();
        files.push(target);
    }
    assert!(files.len() >= 5, "found {} example files", files.len());
    let mut opts = LoadOptions::new("materials", "templates");
    opts.extra_files = files
        .iter()
        .filter(|f| f.extension().unwrap() == "toml")
        .cloned()
        .collect();
    let project = Project::load(&opts).unwrap_or_else(|r| panic!("{}", r.render()));
    let names = [
        "warm-lambert",
        "my-gooch-rim",
        "gooch-rim-off",
        "gooch-tones",
    ];
    let out = build(
        &project,
        &BuildOptions {
            only: Some(names.iter().map(|s| s.to_string()).collect()),
            hoist: true,
            // The docs count the exact variants.
            ubershader: false,
            ..BuildOptions::new(LightSpec::parse(DEFAULT_LIGHTS, &project.library).unwrap())
        },
    )
    .unwrap_or_else(|d| panic!("{}", project.sources.render(&d)));
    let count = |m: &str| {
        out.manifest
            .variants
            .iter()
            .filter(|v| v.material == m)
            .count()
    };
    assert_eq!(count("warm-lambert"), 15);
    assert_eq!(count("my-gooch-rim"), 30);
    assert_eq!(count("gooch-rim-off"), 15);
    assert_eq!(count("gooch-tones"), 30);
    std::fs::remove_dir_all(&dir).unwrap();
}

/// docs/antialiasing.md shows the antialiasing table of the run that
/// wrote docs/accuracy.md: the two cannot drift apart.
#[test]
fn the_antialiasing_table_is_the_measured_one() {
    common::at_root();
    let doc = std::fs::read_to_string("docs/antialiasing.md").unwrap();
    let acc = std::fs::read_to_string("docs/accuracy.md").unwrap();
    let shown = table(&doc, "<!-- table: antialiasing");
    let measured = table(&acc, "## `antialiasing`");
    assert!(shown.lines().count() >= 15, "{shown}");
    assert_eq!(shown, measured, "copy the table from docs/accuracy.md");
}

/// docs/transparency.md shows the tables of the run that wrote
/// docs/accuracy-transparency.md, every depth complexity and the alpha
/// modes.
#[test]
fn the_transparency_tables_are_the_measured_ones() {
    common::at_root();
    let doc = std::fs::read_to_string("docs/transparency.md").unwrap();
    let acc = std::fs::read_to_string("docs/accuracy-transparency.md").unwrap();
    for family in [
        "transparency-1",
        "transparency-2",
        "transparency-4",
        "transparency-8",
        "transparency-16",
        "transparency-64",
        "alpha_mode",
    ] {
        let shown = table(&doc, &format!("<!-- table: {family} -->"));
        let measured = table(&acc, &format!("## `{family}`"));
        let rows = if family == "alpha_mode" { 4 } else { 17 };
        assert_eq!(shown.lines().count(), rows, "{family}:\n{shown}");
        assert_eq!(
            shown, measured,
            "{family}: copy the table from docs/accuracy-transparency.md"
        );
    }
}

/// docs/lights.md shows the tables of the run that wrote
/// docs/accuracy-lights.md.
#[test]
fn the_area_light_tables_are_the_measured_ones() {
    common::at_root();
    let doc = std::fs::read_to_string("docs/lights.md").unwrap();
    let acc = std::fs::read_to_string("docs/accuracy-lights.md").unwrap();
    for (family, rows) in [
        ("area-sphere", 6),
        ("area-disk", 7),
        ("area-rect", 7),
        ("capsule", 8),
    ] {
        let shown = table(&doc, &format!("<!-- table: {family} -->"));
        let measured = table(&acc, &format!("## `{family}`"));
        assert_eq!(shown.lines().count(), rows, "{family}:\n{shown}");
        assert_eq!(
            shown, measured,
            "{family}: copy the table from docs/accuracy-lights.md"
        );
    }
}

/// docs/shadows.md shows the tables of the run that wrote
/// docs/accuracy-shadows.md.
#[test]
fn the_shadow_tables_are_the_measured_ones() {
    common::at_root();
    let doc = std::fs::read_to_string("docs/shadows.md").unwrap();
    let acc = std::fs::read_to_string("docs/accuracy-shadows.md").unwrap();
    for (family, rows) in [
        ("shadows-hard", 7),
        ("shadows-soft", 8),
        ("shadows-bias", 8),
    ] {
        let shown = table(&doc, &format!("<!-- table: {family} -->"));
        let measured = table(&acc, &format!("## `{family}`"));
        assert_eq!(shown.lines().count(), rows, "{family}:\n{shown}");
        assert_eq!(
            shown, measured,
            "{family}: copy the table from docs/accuracy-shadows.md"
        );
    }
}

/// docs/pbr.md shows the tables of the run that wrote
/// docs/accuracy-brdf.md.
#[test]
fn the_brdf_tables_are_the_measured_ones() {
    common::at_root();
    let doc = std::fs::read_to_string("docs/pbr.md").unwrap();
    let acc = std::fs::read_to_string("docs/accuracy-brdf.md").unwrap();
    for (family, rows) in [("brdf", 9), ("brdf-area", 7)] {
        let shown = table(&doc, &format!("<!-- table: {family} -->"));
        let measured = table(&acc, &format!("## `{family}`"));
        assert_eq!(shown.lines().count(), rows, "{family}:\n{shown}");
        assert_eq!(
            shown, measured,
            "{family}: copy the table from docs/accuracy-brdf.md"
        );
    }
}

/// docs/textures.md shows the table of the run that wrote
/// docs/accuracy-texture.md.
#[test]
fn the_texture_table_is_the_measured_one() {
    common::at_root();
    let doc = std::fs::read_to_string("docs/textures.md").unwrap();
    let acc = std::fs::read_to_string("docs/accuracy-texture.md").unwrap();
    let shown = table(&doc, "<!-- table: texture -->");
    let measured = table(&acc, "## `texture`");
    assert_eq!(shown.lines().count(), 12, "{shown}");
    assert_eq!(
        shown, measured,
        "copy the table from docs/accuracy-texture.md"
    );
}

/// The first table after `after` in a Markdown text.
fn table(text: &str, after: &str) -> String {
    let start = text.find(after).unwrap_or_else(|| panic!("no `{after}`"));
    text[start..]
        .lines()
        .skip_while(|l| !l.starts_with("| choice |"))
        .take_while(|l| l.starts_with('|'))
        .collect::<Vec<_>>()
        .join("\n")
}

/// docs/embedding.md's complete loop is the code `tests/engine.rs` runs
/// (`the_documented_loop_lights_what_it_draws`): the text between the
/// test's markers, unindented, is in the document's first code block of
/// that section.
#[test]
fn the_embedding_loop_is_the_one_the_engine_test_runs() {
    common::at_root();
    let doc = std::fs::read_to_string("docs/embedding.md").unwrap();
    let test = std::fs::read_to_string("tests/engine.rs").unwrap();
    let (begin, end) = ("    // embedding.md: begin\n", "    // embedding.md: end\n");
    let a = test.find(begin).expect("the begin marker") + begin.len();
    let b = test.find(end).expect("the end marker");
    let region: String = test[a..b]
        .lines()
        .map(|l| l.strip_prefix("    ").unwrap_or(l))
        .collect::<Vec<_>>()
        .join("\n");
    let section = &doc[doc.find("## A complete loop").expect("the section")..];
    let block = section
        .split("```rust,ignore\n")
        .nth(1)
        .and_then(|s| s.split("\n```").next())
        .expect("a code block");
    assert!(
        block.contains(region.trim_end()),
        "copy the region between the markers of tests/engine.rs into docs/embedding.md"
    );
    assert!(region.lines().count() > 60, "the region is the whole setup");
}
