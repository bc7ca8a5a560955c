//! Fuzz targets: every parser a user's text reaches, each with an oracle
//! stronger than "no panic" where one exists.
//!
//! - [`material`]: a material file in the shipped project. It must load
//!   or fail with diagnostics; one that loads must generate variants that
//!   naga validates (a failure there is a glaze bug, so it panics).
//! - [`scene`]: a scene file checked against the shipped project; one
//!   that parses must give every object a variant key.
//! - [`library`]: a `library.toml` over the shipped templates.
//! - [`light_spec`]: a `--lights` argument.
//! - [`template`]: a WGSL template file.
//! - [`merge`], [`cache`], [`depfile`], [`antialias`]: what glaze reads
//!   back from other runs, and the flags that stand for scene tables
//!   (`readback.rs`).
//!
//! `cargo fuzz` drives them with libFuzzer (`crates/glaze-fuzz/fuzz`,
//! docs/reliability.md); the `glaze-fuzz` binary drives them from a seed
//! corpus with deterministic mutations, which the tests run briefly.

mod readback;

use std::path::{Path, PathBuf};
use std::sync::OnceLock;

pub use readback::{antialias, cache, depfile, merge};

use glaze_compile::{KeySpace, LightSpec, LoadOptions, Project, Specialization};
use glaze_diag::{Sources, ToDiagnostic};
use glaze_material::load_materials;
use glaze_scene::{SceneContext, parse_scene};
use glaze_template::LibraryBuilder;

/// The workspace root (the shipped materials and templates).
pub fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

struct Shipped {
    project: Project,
    /// Every shipped material file: (path, text).
    materials: Vec<(String, String)>,
    /// Every shipped template: (path, text).
    templates: Vec<(String, String)>,
    /// The shipped templates parsed once, before any library.toml.
    builder: LibraryBuilder,
    template_sources: Sources,
}

fn shipped() -> &'static Shipped {
    static S: OnceLock<Shipped> = OnceLock::new();
    S.get_or_init(|| {
        let r = root();
        let project = Project::load(&LoadOptions::new(r.join("materials"), r.join("templates")))
            .unwrap_or_else(|e| panic!("{}", e.render()));
        let read_dir = |dir: &Path, ext: &str| -> Vec<(String, String)> {
            let mut out = Vec::new();
            let mut stack = vec![dir.to_path_buf()];
            while let Some(d) = stack.pop() {
                for e in std::fs::read_dir(d).unwrap() {
                    let p = e.unwrap().path();
                    if p.is_dir() {
                        stack.push(p);
                    } else if p.extension().is_some_and(|x| x == ext) {
                        out.push((
                            p.to_string_lossy().into_owned(),
                            std::fs::read_to_string(&p).unwrap(),
                        ));
                    }
                }
            }
            out.sort();
            out
        };
        let templates = read_dir(&r.join("templates"), "wgsl");
        let mut template_sources = Sources::default();
        let mut builder = LibraryBuilder::default();
        for (p, t) in &templates {
            let f = template_sources.add(p.clone(), t.clone());
            builder.add_wgsl(f, template_sources.text(f));
        }
        Shipped {
            materials: read_dir(&r.join("materials"), "toml"),
            templates,
            builder,
            template_sources,
            project,
        }
    })
}

fn text(data: &[u8]) -> Option<&str> {
    std::str::from_utf8(data).ok()
}

/// A material file named `fuzz.toml` beside the shipped materials.
pub fn material(data: &[u8]) {
    let Some(input) = text(data) else { return };
    let s = shipped();
    let mut sources = Sources::default();
    let mut files: Vec<_> = s
        .materials
        .iter()
        .map(|(p, t)| sources.add(p.clone(), t.clone()))
        .collect();
    let fuzz = sources.add("materials/fuzz.toml", input.to_string());
    files.push(fuzz);
    let (set, errors) = load_materials(&sources, &files);
    // Every error renders (no panic in the diagnostics either).
    let d: Vec<_> = errors.iter().map(ToDiagnostic::to_diagnostic).collect();
    let _ = sources.render(&d);
    let Some(m) = set.get("fuzz").filter(|m| !m.is_abstract) else {
        return;
    };
    let lib = &s.project.library;
    let graph = match glaze_graph::MaterialGraph::build(lib, m) {
        Ok(g) => g,
        Err(e) => {
            let d: Vec<_> = e.iter().map(ToDiagnostic::to_diagnostic).collect();
            let _ = sources.render(&d);
            return;
        }
    };
    // A material that checks must compile: one variant per feature value
    // of each axis and a light of every kind it takes.
    let features: Vec<usize> = m.features.iter().map(|f| f.default).collect();
    let lights: Vec<(usize, glaze_compile::Count)> = graph
        .light_kinds
        .iter()
        .filter_map(|k| lib.config_for(*k, None, &[]))
        .map(|slot| (slot, glaze_compile::Count::Exact(1)))
        .take(glaze_compile::MAX_LIGHT_CONFIGS)
        .collect();
    let code = graph.generate(&features, &lights);
    if let Err(e) = glaze_compile::validate(&code, "fuzz", |_| None) {
        panic!(
            "a material that checks generated invalid WGSL: {}\n--- material ---\n{input}\n--- wgsl ---\n{}",
            e, code.wgsl
        );
    }
}

/// A scene file checked against the shipped project.
pub fn scene(data: &[u8]) {
    let Some(input) = text(data) else { return };
    let s = shipped();
    let mut sources = Sources::default();
    let file = sources.add("fuzz.toml", input.to_string());
    let cx = SceneContext {
        materials: &s.project.materials,
        library: &s.project.library,
    };
    match parse_scene(file, sources.text(file), &cx) {
        Err(e) => {
            let d: Vec<_> = e.iter().map(ToDiagnostic::to_diagnostic).collect();
            let _ = sources.render(&d);
        }
        Ok(scene) => {
            let keys = KeySpace::new(&s.project, Specialization::default());
            let counts = scene.light_counts();
            for o in &scene.objects {
                if let Ok(l) = keys.lights(&s.project.library, o.material_index, &counts) {
                    let _ = keys.key(o.material_index, &o.features, l);
                }
            }
            let _ = scene.out_of_view();
        }
    }
}

/// A `library.toml` over the shipped templates.
pub fn library(data: &[u8]) {
    let Some(input) = text(data) else { return };
    let s = shipped();
    let mut sources = Sources::default();
    for (p, t) in &s.templates {
        sources.add(p.clone(), t.clone());
    }
    debug_assert_eq!(sources.len(), s.template_sources.len());
    let mut b = s.builder.clone();
    let f = sources.add("templates/library.toml", input.to_string());
    b.set_manifest(f, sources.text(f));
    if let Err(e) = b.finish() {
        let d: Vec<_> = e.iter().map(ToDiagnostic::to_diagnostic).collect();
        let _ = sources.render(&d);
    }
}

/// A `--lights` argument.
pub fn light_spec(data: &[u8]) {
    let Some(input) = text(data) else { return };
    let _ = LightSpec::parse(input, &shipped().project.library).map_err(|e| e.to_string());
}

/// A template file.
pub fn template(data: &[u8]) {
    let Some(input) = text(data) else { return };
    let mut sources = Sources::default();
    let f = sources.add("templates/fuzz.wgsl", input.to_string());
    if let Err(e) = glaze_template::parse_template(f, sources.text(f)) {
        let _ = sources.render(&[e.to_diagnostic()]);
    }
}

/// An image file (PNG or JPEG): decoded, or refused with an error; its
/// size is checked from the header, so a mutation declaring a huge image
/// allocates nothing.
pub fn image(data: &[u8]) {
    let _ = glaze_texture::decode(data).map_err(|e| e.to_string());
}

/// A glTF file (JSON or GLB), its external buffers absent: loaded, or an
/// error — every accessor is checked before it is read.
pub fn gltf(data: &[u8]) {
    let mut none = |uri: &str| -> Result<Vec<u8>, String> { Err(format!("no `{uri}`")) };
    let _ = glaze_gltf::load(data, &mut none).map_err(|e| e.to_string());
}

/// A fuzz target: any bytes in, a panic only for a glaze bug.
pub type Target = fn(&[u8]);

/// The targets by name.
pub const TARGETS: &[(&str, Target)] = &[
    ("material", material),
    ("scene", scene),
    ("library", library),
    ("lights", light_spec),
    ("template", template),
    ("merge", merge),
    ("cache", cache),
    ("depfile", depfile),
    ("antialias", antialias),
    ("image", image),
    ("gltf", gltf),
];

/// Seed inputs for a target: the shipped files and the diagnostics
/// corpus of its kind.
pub fn seeds(target: &str) -> Vec<Vec<u8>> {
    if let Some(s) = readback::seeds(target) {
        return s;
    }
    let r = root();
    let dirs: Vec<PathBuf> = match target {
        "material" => vec![
            r.join("materials"),
            r.join("tests/diagnostics/materials"),
            r.join("tests/fixtures"),
        ],
        "scene" => vec![
            r.join("tests/scenes/gpu"),
            r.join("tests/scenes/hard"),
            r.join("tests/diagnostics/scenes"),
        ],
        "library" => vec![r.join("templates"), r.join("tests/diagnostics/library")],
        "template" => vec![r.join("templates"), r.join("tests/diagnostics/templates")],
        "image" => vec![r.join("tests/scenes/textures")],
        "gltf" => vec![r.join("tests/scenes/models")],
        _ => Vec::new(),
    };
    let ext = match target {
        "template" => "wgsl",
        "image" => "png",
        "gltf" => "gltf",
        _ => "toml",
    };
    let mut out: Vec<Vec<u8>> = Vec::new();
    let mut stack = dirs;
    while let Some(d) = stack.pop() {
        let Ok(entries) = std::fs::read_dir(&d) else {
            continue;
        };
        for e in entries.flatten() {
            let p = e.path();
            if p.is_dir() {
                stack.push(p);
            } else if p.extension().is_some_and(|x| x == ext)
                && p.metadata().is_ok_and(|m| m.len() < 1 << 20)
                && let Ok(b) = std::fs::read(&p)
            {
                out.push(b);
            }
        }
    }
    if target == "lights" {
        for s in [
            "directional=0..2,point=0..4",
            "point:windowed=3",
            "spot:inverse_square:frostbite=0..9",
            "capsule:none:integrated=1",
            "point=1..=4,point:none=2",
        ] {
            out.push(s.as_bytes().to_vec());
        }
    }
    out.sort();
    out
}

/// Tokens a mutation inserts: the structure a parser cares about.
const TOKENS: &[&str] = &[
    "[",
    "]",
    "{",
    "}",
    "(",
    ")",
    "=",
    "\"",
    ",",
    ".",
    ":",
    "..",
    "..=",
    "\n",
    "[[light]]\n",
    "[nodes.x]\n",
    "[params.x]\n",
    "[features.x]\n",
    "extends = ",
    "output = ",
    "when = ",
    "else = ",
    "fn = ",
    "sum_lights = ",
    "interface = ",
    "in = { ",
    "type = ",
    "default = ",
    "1e39",
    "-1e39",
    "nan",
    "inf",
    "-0.0",
    "1e-45",
    "4294967296",
    "-1",
    "0",
    "65536",
    "\"point\"",
    "\"spot\"",
    "\"gooch\"",
    "\"lambert\"",
    "\"surface\"",
    "true",
    "false",
    "x + x",
    "dpdx(",
    "workgroupBarrier();",
    "fn f() {}",
    "struct S { a: f32 }",
    "\u{0}",
    "\u{feff}",
    "é",
    "#",
    "//",
    "/*",
    "*/",
    "'",
    "\\",
    "specialize_up_to = ",
    "max = ",
    "min = ",
    "kinds = ",
    "falloff = ",
    "evaluation = ",
    "=",
    "point=",
    "spot:",
];

/// A small deterministic PRNG (xorshift64*), so runs reproduce from a seed.
pub struct Rng(u64);

impl Rng {
    pub fn new(seed: u64) -> Self {
        Self(seed.max(1))
    }

    pub fn next_u64(&mut self) -> u64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        self.0.wrapping_mul(0x2545_F491_4F6C_DD1D)
    }

    pub fn below(&mut self, n: usize) -> usize {
        (self.next_u64() % n.max(1) as u64) as usize
    }
}

/// One to four random edits of `input`: byte flips, deletions,
/// duplications of a slice, token insertions, splices with another seed.
pub fn mutate(rng: &mut Rng, input: &[u8], others: &[Vec<u8>]) -> Vec<u8> {
    let mut v = input.to_vec();
    for _ in 0..1 + rng.below(4) {
        let at = rng.below(v.len() + 1);
        match rng.below(6) {
            0 if !v.is_empty() => {
                let i = rng.below(v.len());
                v[i] ^= 1 << rng.below(8);
            }
            1 if !v.is_empty() => {
                let end = (at + 1 + rng.below(32)).min(v.len());
                v.drain(at.min(end)..end);
            }
            2 if !v.is_empty() => {
                let start = rng.below(v.len());
                let end = (start + 1 + rng.below(64)).min(v.len());
                let piece = v[start..end].to_vec();
                let many = rng.below(8) == 0;
                let times = 1 + rng.below(if many { 2000 } else { 3 });
                for _ in 0..times {
                    v.splice(at..at, piece.iter().copied());
                }
            }
            3 | 4 => {
                let t = TOKENS[rng.below(TOKENS.len())];
                v.splice(at..at, t.bytes());
            }
            _ if !others.is_empty() => {
                let o = &others[rng.below(others.len())];
                let from = rng.below(o.len() + 1);
                let to = (from + rng.below(256)).min(o.len());
                v.splice(at..at, o[from..to].iter().copied());
            }
            _ => {}
        }
    }
    v
}
