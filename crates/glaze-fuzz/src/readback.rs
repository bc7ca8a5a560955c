//! Fuzz targets on what glaze reads back that another run (or machine)
//! wrote, and on the flags that stand for a scene's tables:
//!
//! - [`merge`]: a sharded part's `manifest.json`, merged with the other
//!   part of a real build. Whatever it says, a merge that succeeds names
//!   only `shaders/<hash><suffix>` files, each shader's text hashing to
//!   its name.
//! - [`cache`]: a build-cache entry's bytes at a real entry's name. An
//!   entry that is not byte for byte what glaze wrote is a miss.
//! - [`depfile`]: the paths a depfile lists (NUL-separated). Every depfile
//!   written reads back, as make reads prerequisites, to those paths.
//! - [`antialias`]: a `--antialias` value, over scenes of every
//!   transparency method: located errors, or an override the scene runs.

use std::path::PathBuf;
use std::sync::OnceLock;

use glaze_compile::{BuildOptions, Cache, LightSpec, Shard, Target};
use glaze_diag::{Loc, Sources, ToDiagnostic};

use crate::{root, shipped, text};

/// A private directory for one fuzzing process.
fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("glaze-fuzz-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// The two parts of a build of `lambert` with SPIR-V, written once.
fn parts() -> &'static [PathBuf; 2] {
    static P: OnceLock<[PathBuf; 2]> = OnceLock::new();
    P.get_or_init(|| {
        let s = shipped();
        let d = scratch("merge");
        let opts = BuildOptions {
            only: Some(vec!["lambert".into()]),
            targets: vec![Target::Spirv],
            ..BuildOptions::new(LightSpec::parse("directional=0..1", &s.project.library).unwrap())
        };
        [1, 2].map(|k| {
            let o = BuildOptions {
                shard: Some(Shard::parse(&format!("{k}/2")).unwrap()),
                ..opts.clone()
            };
            let p = d.join(format!("part{k}"));
            glaze_compile::build(&s.project, &o)
                .unwrap()
                .write(&p)
                .unwrap();
            p
        })
    })
}

/// A part's manifest, merged with the other part.
pub fn merge(data: &[u8]) {
    let [p1, p2] = parts();
    std::fs::write(p1.join("manifest.json"), data).unwrap();
    if let Ok(out) = glaze_compile::merge(&[p1.clone(), p2.clone()]) {
        for name in out.files.keys() {
            assert!(
                glaze_compile::paths::shader_file(name).is_ok(),
                "a merge names `{name}`"
            );
        }
        for (hash, wgsl) in &out.shaders {
            assert_eq!(
                &glaze_compile::hash_wgsl(wgsl),
                hash,
                "a merged shader's name"
            );
        }
    }
}

/// The seed of [`merge`]: the real part's manifest.
fn merge_seeds() -> Vec<Vec<u8>> {
    let [p1, _] = parts();
    let good = std::fs::read(p1.join("manifest.json")).unwrap();
    // Written back before each run: the seed is the part as built.
    vec![good]
}

/// A cache entry glaze wrote: its path and its bytes.
fn entry() -> &'static (Cache, PathBuf, Vec<u8>) {
    static E: OnceLock<(Cache, PathBuf, Vec<u8>)> = OnceLock::new();
    E.get_or_init(|| {
        let d = scratch("cache");
        let c = Cache::new(&d);
        c.put(
            "fuzz",
            "fn f() {}",
            &serde_json::json!({ "size": 16, "layout": [1, 2] }),
        );
        let sub = std::fs::read_dir(&d)
            .unwrap()
            .next()
            .unwrap()
            .unwrap()
            .path();
        let path = std::fs::read_dir(sub)
            .unwrap()
            .next()
            .unwrap()
            .unwrap()
            .path();
        let bytes = std::fs::read(&path).unwrap();
        (c, path, bytes)
    })
}

/// A cache entry's bytes at the real entry's name.
pub fn cache(data: &[u8]) {
    let (c, path, good) = entry();
    std::fs::write(path, data).unwrap();
    let got = c.get::<serde_json::Value>("fuzz", "fn f() {}");
    assert!(
        got.is_none() || data == good.as_slice(),
        "an entry glaze did not write was used: {:?}",
        String::from_utf8_lossy(data)
    );
}

/// Reads a depfile back as make reads it: `\` before a space, `#` or
/// `:` is that character, `\` before a newline continues the line, `$$`
/// is `$`, unescaped white space separates, the first unescaped `:` ends
/// the target.
fn read_depfile(text: &str) -> (String, Vec<String>) {
    let mut target = None;
    let mut words = Vec::new();
    let mut word = String::new();
    let mut chars = text.chars().peekable();
    let end = |word: &mut String, words: &mut Vec<String>| {
        if !word.is_empty() {
            words.push(std::mem::take(word));
        }
    };
    while let Some(c) = chars.next() {
        match c {
            '\\' => match chars.peek() {
                Some(&n @ (' ' | '#' | ':')) => {
                    word.push(n);
                    chars.next();
                }
                Some('\n') => {
                    chars.next();
                    end(&mut word, &mut words);
                }
                _ => word.push('\\'),
            },
            '$' if chars.peek() == Some(&'$') => {
                chars.next();
                word.push('$');
            }
            ':' if target.is_none() => {
                end(&mut word, &mut words);
                target = Some(std::mem::take(&mut words).join(" "));
            }
            ' ' | '\n' => end(&mut word, &mut words),
            c => word.push(c),
        }
    }
    end(&mut word, &mut words);
    (target.unwrap_or_default(), words)
}

/// The paths of a depfile, NUL-separated.
pub fn depfile(data: &[u8]) {
    let Some(input) = text(data) else { return };
    let paths: Vec<String> = input.split('\0').map(String::from).collect();
    let Ok(d) = glaze_compile::depfile(std::path::Path::new("out/manifest.json"), &paths) else {
        return;
    };
    let (target, read) = read_depfile(&d);
    assert_eq!(target, "out/manifest.json", "{d}");
    let want: Vec<&String> = paths.iter().filter(|p| !p.is_empty()).collect();
    let read: Vec<&String> = read.iter().collect();
    assert_eq!(read, want, "the depfile reads back otherwise:\n{d}");
}

fn depfile_seeds() -> Vec<Vec<u8>> {
    [
        "materials/gooch.toml\0templates/library.toml",
        "with space.toml\0hash#tag.wgsl\0c:olon.wgsl\0do$llar.toml",
        "back\\slash.wgsl\0per%cent=equals.toml\0a\\ b\0end\\",
        "a;b\0lib(member)\0*.wgsl\0~user\0tab\there\0new\nline",
        "",
    ]
    .iter()
    .map(|s| s.as_bytes().to_vec())
    .collect()
}

/// Scenes of every transparency method, parsed once.
fn transparency_scenes() -> &'static Vec<glaze_scene::Scene> {
    static S: OnceLock<Vec<glaze_scene::Scene>> = OnceLock::new();
    S.get_or_init(|| {
        let s = shipped();
        let mut sources = Sources::default();
        let cx = glaze_scene::SceneContext {
            materials: &s.project.materials,
            library: &s.project.library,
        };
        let mut out = Vec::new();
        let mut files: Vec<PathBuf> = std::fs::read_dir(root().join("tests/scenes/forms"))
            .unwrap()
            .map(|e| e.unwrap().path())
            .collect();
        files.sort();
        for p in files {
            let f = sources.add(
                p.display().to_string(),
                std::fs::read_to_string(&p).unwrap(),
            );
            if let Ok(scene) = glaze_scene::parse_scene(f, sources.text(f), &cx) {
                out.push(scene);
            }
        }
        assert!(out.len() > 5, "the transparency scenes parse");
        out
    })
}

/// A `--antialias` value over every transparency scene.
pub fn antialias(data: &[u8]) {
    let Some(spec) = text(data) else { return };
    let Ok(fields) = glaze_scene::antialias_flag_fields(spec) else {
        return;
    };
    let mut sources = Sources::default();
    let len = fields.len();
    let file = sources.add(format!("--antialias {spec}"), fields);
    let render = |sources: &Sources, e: &[glaze_scene::SceneError]| {
        let d: Vec<_> = e.iter().map(ToDiagnostic::to_diagnostic).collect();
        let _ = sources.render(&d);
    };
    let aa = match glaze_scene::parse_antialias(file, sources.text(file)) {
        Ok(aa) => aa,
        Err(e) => return render(&sources, &e),
    };
    for scene in transparency_scenes() {
        let mut s = scene.clone();
        let at = Loc::new(file, 0..len.saturating_sub(1));
        match glaze_scene::override_antialias(&mut s, aa.clone(), at) {
            Ok(()) => assert_eq!(
                s.output.antialias.as_ref().map(|a| &a.method),
                aa.as_ref().map(|a| &a.method)
            ),
            Err(e) => {
                render(&sources, &e);
                assert_eq!(
                    s.output.antialias.as_ref().map(|a| &a.method),
                    scene.output.antialias.as_ref().map(|a| &a.method),
                    "a refused override leaves the scene as it was"
                );
            }
        }
    }
}

fn antialias_seeds() -> Vec<Vec<u8>> {
    [
        "msaa:4",
        "msaa:16",
        "ssaa:grid:16",
        "ssaa:rgss",
        "accumulation:halton:8",
        "morphological",
        "none",
        "ssaa:grid:7",
        "msaa:rgss",
        "fxaa",
    ]
    .iter()
    .map(|s| s.as_bytes().to_vec())
    .collect()
}

/// The seeds of the targets of this module, by name (`None`: not one).
pub(crate) fn seeds(target: &str) -> Option<Vec<Vec<u8>>> {
    Some(match target {
        "merge" => merge_seeds(),
        "cache" => vec![entry().2.clone()],
        "depfile" => depfile_seeds(),
        "antialias" => antialias_seeds(),
        _ => return None,
    })
}
