//! Hostile projects that the per-file diagnostics corpus cannot hold —
//! directory links, long `extends` chains, huge files, links out of a
//! material's directory — each answered by a located or named error
//! (snapshotted), never a hang, a crash or a read outside the project.

mod common;

use std::path::{Path, PathBuf};

use glaze_compile::{LoadOptions, Project};

/// A fresh project directory under target/, relative to the workspace
/// root so that messages (and snapshots) name it the same everywhere.
fn case(name: &str) -> PathBuf {
    common::at_root();
    let d = PathBuf::from("target/reliability").join(name);
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(d.join("materials")).unwrap();
    copy_dir(Path::new("templates"), &d.join("templates"));
    d
}

fn copy_dir(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).unwrap();
    for e in std::fs::read_dir(from).unwrap() {
        let p = e.unwrap().path();
        let t = to.join(p.file_name().unwrap());
        if p.is_dir() {
            copy_dir(&p, &t);
        } else {
            std::fs::copy(&p, &t).unwrap();
        }
    }
}

fn load_error(dir: &Path) -> String {
    let opts = LoadOptions::new(dir.join("materials"), dir.join("templates"));
    match Project::load(&opts) {
        Ok(_) => panic!("{} loaded without error", dir.display()),
        Err(r) => r.render(),
    }
}

fn snapshot(name: &str, text: &str) {
    insta::with_settings!({ snapshot_suffix => name, prepend_module_to_snapshot => false }, {
        insta::assert_snapshot!("project", text);
    });
}

#[cfg(unix)]
#[test]
fn directory_links_back_into_the_walk_are_named_loops() {
    use std::os::unix::fs::symlink;
    for (name, link, target) in [
        ("link-to-itself", "materials/again", "."),
        ("link-to-parent", "materials/up", ".."),
        (
            "link-into-templates",
            "templates/lights/round",
            "../../templates",
        ),
    ] {
        let d = case(name);
        symlink(target, d.join(link)).unwrap();
        let text = load_error(&d);
        assert!(
            text.contains("a loop") && text.contains(link) && !text.contains("error: unknown"),
            "{text}"
        );
        snapshot(name, &text);
    }
}

#[cfg(unix)]
#[test]
fn a_directory_link_elsewhere_is_followed_once() {
    use std::os::unix::fs::symlink;
    let d = case("link-elsewhere");
    std::fs::create_dir_all(d.join("shared")).unwrap();
    std::fs::write(d.join("shared/red.toml"), "extends = \"lambert\"\n").unwrap();
    std::fs::write(
        d.join("materials/lambert.toml"),
        std::fs::read_to_string("materials/lambert.toml").unwrap(),
    )
    .unwrap();
    std::fs::write(
        d.join("materials/surface.toml"),
        std::fs::read_to_string("materials/surface.toml").unwrap(),
    )
    .unwrap();
    symlink("../shared", d.join("materials/shared")).unwrap();
    let p = Project::load(&LoadOptions::new(d.join("materials"), d.join("templates")))
        .unwrap_or_else(|r| panic!("{}", r.render()));
    assert!(p.materials.get("red").is_some());
}

#[test]
fn a_walk_of_the_whole_disk_stops_with_a_message() {
    // `--templates /` used to wander through /proc.
    common::at_root();
    let opts = LoadOptions::new("materials", "/");
    let start = std::time::Instant::now();
    let text = match Project::load(&opts) {
        Ok(_) => panic!("/ loaded as templates"),
        Err(r) => r.render(),
    };
    // Whichever bound it meets first: the entry cap, the depth cap, or a
    // real loop on the way (Debian's /usr/bin/X11 -> .).
    assert!(
        text.contains("more than 100000 entries")
            || text.contains("directories deep")
            || text.contains("a loop"),
        "{text}"
    );
    assert_eq!(text.matches("error:").count(), 1, "{text}");
    assert!(start.elapsed().as_secs() < 60, "{:?}", start.elapsed());
}

#[test]
fn an_extends_chain_past_64_is_an_error_at_its_extends() {
    let d = case("extends-chain");
    for i in 0..5000 {
        let parent = if i == 0 {
            "lambert".to_string()
        } else {
            format!("m{:04}", i - 1)
        };
        std::fs::write(
            d.join(format!("materials/m{i:04}.toml")),
            format!("extends = \"{parent}\"\n"),
        )
        .unwrap();
    }
    for f in ["lambert.toml", "surface.toml"] {
        std::fs::copy(Path::new("materials").join(f), d.join("materials").join(f)).unwrap();
    }
    let start = std::time::Instant::now();
    let text = load_error(&d);
    assert!(text.contains("more than 64 materials deep"), "{text}");
    assert!(start.elapsed().as_secs() < 30, "{:?}", start.elapsed());
    // One error per chain, not one per material above the break.
    assert!(text.matches("error:").count() <= 2, "{text}");
    snapshot("extends-chain", &text);
}

#[test]
fn a_file_past_16_mib_is_refused_unread() {
    let d = case("huge-file");
    let big = format!("output = \"c\"\n# {}\n", "x".repeat(17 << 20));
    std::fs::write(d.join("materials/huge.toml"), big).unwrap();
    let text = load_error(&d);
    assert!(text.contains("at most 16 MiB"), "{text}");
    snapshot("huge-file", &text);
}

#[cfg(unix)]
#[test]
fn a_link_out_of_the_material_directory_is_not_read() {
    use std::os::unix::fs::symlink;
    let d = case("link-out");
    symlink("/etc/passwd", d.join("materials/passwd.wgsl")).unwrap();
    std::fs::write(
        d.join("materials/m.toml"),
        "extends = \"lambert\"\nwgsl = [\"passwd.wgsl\"]\n",
    )
    .unwrap();
    for f in ["lambert.toml", "surface.toml"] {
        std::fs::copy(Path::new("materials").join(f), d.join("materials").join(f)).unwrap();
    }
    let text = load_error(&d);
    assert!(
        text.contains("leads out of the material's directory"),
        "{text}"
    );
    assert!(
        !text.contains("root:"),
        "a line of /etc/passwd was quoted:\n{text}"
    );
    snapshot("link-out", &text);
}

#[test]
fn fifos_and_devices_are_not_read_as_sources() {
    common::at_root();
    let err = glaze_compile::read_source(Path::new("/dev/zero")).unwrap_err();
    assert!(err.contains("not a regular file"), "{err}");
}
