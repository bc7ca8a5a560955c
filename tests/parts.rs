//! What glaze reads back that another run wrote — the parts of a sharded
//! build (`glaze merge`) and the entries of a shared build cache — is
//! trusted only as far as it checks: a part's names and paths stay inside
//! it, parts of different builds are refused naming what differs, and a
//! damaged cache entry is a noted miss that never changes the output.
//! Messages are snapshotted.

mod common;
mod fs_support;

use std::path::{Path, PathBuf};

use fs_support::copy_dir;

use glaze_compile::{BuildOptions, BuildOutput, Cache, LightSpec, Project, Shard, Target};

fn dir(name: &str) -> PathBuf {
    common::at_root();
    let d = PathBuf::from("target/parts").join(name);
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn opts(project: &Project, lights: &str) -> BuildOptions {
    BuildOptions {
        only: Some(vec!["lambert".into()]),
        targets: vec![Target::Spirv],
        ..BuildOptions::new(LightSpec::parse(lights, &project.library).unwrap())
    }
}

fn build(project: &Project, opts: &BuildOptions) -> BuildOutput {
    glaze_compile::build(project, opts).unwrap_or_else(|d| panic!("{}", project.sources.render(&d)))
}

/// The two parts of a build with these options, written under `d`.
fn parts(project: &Project, d: &Path, opts: &BuildOptions) -> [PathBuf; 2] {
    [1, 2].map(|k| {
        let o = BuildOptions {
            shard: Some(Shard::parse(&format!("{k}/2")).unwrap()),
            ..opts.clone()
        };
        let p = d.join(format!("part{k}"));
        build(project, &o).write(&p).unwrap();
        p
    })
}

fn merge_error(parts: &[PathBuf]) -> String {
    match glaze_compile::merge(parts) {
        Ok(_) => panic!("{parts:?} merged"),
        Err(e) => e.to_string(),
    }
}

fn snapshot(name: &str, text: &str) {
    insta::with_settings!({ snapshot_suffix => name, prepend_module_to_snapshot => false }, {
        insta::assert_snapshot!("parts", text);
    });
}

/// A change to a manifest's JSON.
type Edit = fn(&mut serde_json::Value);

/// Edits part 1's manifest as JSON.
fn edit(part: &Path, f: impl FnOnce(&mut serde_json::Value)) {
    let path = part.join("manifest.json");
    let mut m: serde_json::Value = serde_json::from_slice(&std::fs::read(&path).unwrap()).unwrap();
    f(&mut m);
    std::fs::write(&path, serde_json::to_vec_pretty(&m).unwrap()).unwrap();
}

#[test]
fn a_parts_names_and_paths_stay_inside_it() {
    let project = common::shipped();
    let d = dir("confined");
    std::fs::write(d.join("secret.wgsl"), "fn secret() {}").unwrap();
    let o = opts(&project, "directional=0..1");
    let cases: [(&str, Edit); 5] = [
        ("hash-escapes", |m| {
            m["variants"][0]["hash"] = "../../../escaped".into();
        }),
        ("wgsl-outside", |m| {
            m["variants"][0]["wgsl"] = "../../secret.wgsl".into();
        }),
        ("wgsl-absolute", |m| {
            m["variants"][0]["wgsl"] = "/etc/passwd".into();
        }),
        ("target-absolute", |m| {
            m["variants"][0]["targets"]["spirv"][0] = "/etc/passwd".into();
        }),
        ("target-overwrites-wgsl", |m| {
            let h = m["variants"][0]["hash"].as_str().unwrap().to_string();
            m["variants"][0]["targets"]["spirv"][0] = format!("shaders/{h}.wgsl").into();
        }),
    ];
    let [p1, p2] = parts(&project, &d, &o);
    let good = std::fs::read(p1.join("manifest.json")).unwrap();
    for (name, f) in cases {
        std::fs::write(p1.join("manifest.json"), &good).unwrap();
        edit(&p1, f);
        let out = d.join(format!("out-{name}"));
        let e = merge_error(&[p1.clone(), p2.clone()]);
        assert!(!out.exists());
        assert!(e.contains("part1") && e.contains("lambert"), "{e}");
        // The shader's name changes with the emitter: not the message's.
        let hash =
            serde_json::from_slice::<serde_json::Value>(&good).unwrap()["variants"][0]["hash"]
                .as_str()
                .unwrap()
                .to_string();
        snapshot(name, &e.replace(&hash, "<hash>"));
    }
    // A shader changed after its build no longer hashes to its name.
    std::fs::write(p1.join("manifest.json"), &good).unwrap();
    let m: serde_json::Value = serde_json::from_slice(&good).unwrap();
    let wgsl = p1.join(m["variants"][0]["wgsl"].as_str().unwrap());
    let text = std::fs::read_to_string(&wgsl).unwrap();
    std::fs::write(&wgsl, format!("{text}\n// changed\n")).unwrap();
    let e = merge_error(&[p1.clone(), p2.clone()]);
    assert!(e.contains("does not hash to"), "{e}");
    // A link out of the part, at a shader's name.
    #[cfg(unix)]
    {
        std::fs::remove_file(&wgsl).unwrap();
        std::os::unix::fs::symlink(std::fs::canonicalize(d.join("secret.wgsl")).unwrap(), &wgsl)
            .unwrap();
        let e = merge_error(&[p1, p2]);
        assert!(e.contains("through a link"), "{e}");
    }
    std::fs::remove_dir_all(&d).unwrap();
}

#[test]
fn parts_of_different_builds_are_refused_naming_what_differs() {
    let project = common::shipped();
    let d = dir("builds");
    let o = opts(&project, "directional=0..1");
    let [a1, a2] = parts(&project, &d.join("a"), &o);
    // The parts of one build merge into the whole build's output.
    let whole = build(&project, &o);
    let merged = glaze_compile::merge(&[a2.clone(), a1.clone()]).unwrap();
    assert_eq!(merged.manifest_json(), whole.manifest_json());
    assert_eq!(merged.shaders, whole.shaders);
    assert_eq!(merged.files, whole.files);
    let other = [
        ("other-lights", opts(&project, "directional=0..2")),
        (
            "other-targets",
            BuildOptions {
                targets: vec![Target::Spirv, Target::Glsl],
                ..o.clone()
            },
        ),
        (
            "no-hoist",
            BuildOptions {
                hoist: false,
                ..o.clone()
            },
        ),
    ];
    for (name, b) in other {
        let [_, b2] = parts(&project, &d.join(name), &b);
        let e = merge_error(&[a1.clone(), b2]);
        assert!(e.contains("another build"), "{e}");
        snapshot(name, &e);
    }
    // Other sources: a template changed between the builds.
    let changed = d.join("changed");
    for sub in ["materials", "templates"] {
        copy_dir(Path::new(sub), &changed.join(sub));
    }
    let lib = changed.join("templates/library.toml");
    let text = std::fs::read_to_string(&lib).unwrap();
    std::fs::write(&lib, format!("{text}\n# changed\n")).unwrap();
    let p = Project::load(&glaze_compile::LoadOptions::new(
        changed.join("materials"),
        changed.join("templates"),
    ))
    .unwrap_or_else(|r| panic!("{}", r.render()));
    let [_, c2] = parts(&p, &d.join("sources"), &opts(&p, "directional=0..1"));
    let e = merge_error(&[a1.clone(), c2]);
    assert!(e.contains("the hash of its sources"), "{e}");
    // A part without a build record (an older glaze's).
    edit(&a2, |m| {
        m.as_object_mut().unwrap().remove("build");
    });
    let e = merge_error(&[a1, a2]);
    assert!(e.contains("records no build"), "{e}");
    snapshot("no-build-record", &e.replace('\\', "/"));
    std::fs::remove_dir_all(&d).unwrap();
}

fn entries(dir: &Path) -> Vec<PathBuf> {
    let mut out = Vec::new();
    for sub in std::fs::read_dir(dir).unwrap() {
        for e in std::fs::read_dir(sub.unwrap().path()).unwrap() {
            out.push(e.unwrap().path());
        }
    }
    out.sort();
    out
}

/// Damage of every kind the issue found — a changed byte that still
/// parses, two entries swapped, a target entry naming `.wgsl` — is a miss
/// the build notes, and the output is the uncached build's, byte for byte.
#[test]
fn a_damaged_cache_entry_is_a_noted_miss_and_the_output_is_unchanged() {
    let project = common::shipped();
    let d = dir("cache");
    let cache = d.join("cache");
    let o = BuildOptions {
        cache: Some(cache.clone()),
        ..opts(&project, "directional=0..1")
    };
    let truth = build(&project, &opts(&project, "directional=0..1"));
    let first = build(&project, &o);
    assert!(first.stats.damaged.is_empty());
    let all = entries(&cache);
    assert!(all.len() >= 4, "{all:?}");
    let same = |out: &BuildOutput| {
        assert_eq!(out.manifest_json(), truth.manifest_json());
        assert_eq!(out.shaders, truth.shaders);
        assert_eq!(out.files, truth.files);
    };
    same(&first);
    let kept: Vec<Vec<u8>> = all.iter().map(|p| std::fs::read(p).unwrap()).collect();
    let restore = || {
        for (p, b) in all.iter().zip(&kept) {
            std::fs::write(p, b).unwrap();
        }
    };
    // 1. Each entry with a digit of its body changed (still JSON).
    for (p, b) in all.iter().zip(&kept) {
        let at = b.iter().position(|&c| c == b'\n').unwrap();
        let digit = b[at..].iter().position(u8::is_ascii_digit).unwrap() + at;
        let mut b = b.clone();
        b[digit] = if b[digit] == b'9' { b'8' } else { b[digit] + 1 };
        std::fs::write(p, b).unwrap();
    }
    let out = build(&project, &o);
    assert_eq!(out.stats.damaged.len(), all.len());
    same(&out);
    // 2. Two entries swapped.
    restore();
    std::fs::write(&all[0], &kept[1]).unwrap();
    std::fs::write(&all[1], &kept[0]).unwrap();
    let out = build(&project, &o);
    assert_eq!(out.stats.damaged, vec![all[0].clone(), all[1].clone()]);
    same(&out);
    // 3. A target entry, checksummed as glaze writes one, whose suffix
    // would overwrite the validated WGSL.
    restore();
    let c = Cache::new(&cache);
    for wgsl in truth.shaders.values() {
        let evil: Vec<(String, Vec<u8>)> = vec![(".wgsl".into(), b"fn evil() {}".to_vec())];
        c.put("target spirv", wgsl, &evil);
    }
    let out = build(&project, &o);
    same(&out);
    std::fs::remove_dir_all(&d).unwrap();
}
