//! The viewer in a real window: under a virtual X server (Debian's
//! `xvfb-run`, installed by `.ci/run`) on the software Vulkan driver, it
//! draws a few frames of a scene through the embedding API, writes the
//! last one as presented, and that picture matches what glaze's own
//! renderer makes of the scene for display (`glaze render`).

use std::path::{Path, PathBuf};
use std::process::Command;

use glaze_compile::{LoadOptions, Project};
use glaze_render::Renderer;
use glaze_runtime::{Backend, Gpu};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn read_png(path: &Path) -> (u32, u32, Vec<u8>) {
    let decoder = png::Decoder::new(std::io::BufReader::new(std::fs::File::open(path).unwrap()));
    let mut reader = decoder.read_info().unwrap();
    let mut buf = vec![0; reader.output_buffer_size().unwrap()];
    let info = reader.next_frame(&mut buf).unwrap();
    assert_eq!(info.color_type, png::ColorType::Rgb);
    buf.truncate(info.buffer_size());
    (info.width, info.height, buf)
}

fn check_xvfb() -> bool {
    if std::env::var_os("GLAZE_SKIP_WINDOW").is_some() {
        eprintln!("GLAZE_SKIP_WINDOW is set: not opening a window");
        return false;
    }
    let has_xvfb = Command::new("xvfb-run").arg("--help").output().is_ok();
    assert!(
        has_xvfb,
        "xvfb-run is missing: `apt-get install -y xvfb xauth` (or set GLAZE_SKIP_WINDOW=1)"
    );
    true
}

/// The viewer under a virtual X server, on a project in `dir`.
fn viewer(dir: &Path, scene: &Path, extra: &[&str], shot: &Path) -> Command {
    let mut c = Command::new("xvfb-run");
    c.args(["-a", "-s", "-screen 0 320x240x24"])
        .arg(env!("CARGO_BIN_EXE_glaze-viewer"))
        .arg(scene)
        .arg("--materials")
        .arg(dir.join("materials"))
        .arg("--templates")
        .arg(dir.join("templates"))
        .args(extra)
        .arg("--screenshot")
        .arg(shot);
    c
}

/// The screenshot against glaze's own renderer (display encoding, its
/// own device) of the same project and scene: every pixel within one
/// code. Returns how many pixels show an object.
fn matches_glaze_render(dir: &Path, scene_path: &Path, shot: &Path) -> usize {
    let (w, h, shown) = read_png(shot);
    let mut project = Project::load(&LoadOptions::new(
        dir.join("materials"),
        dir.join("templates"),
    ))
    .unwrap();
    let scene = glaze_compile::load_scene(&mut project, scene_path).unwrap();
    assert_eq!(
        (w, h),
        (scene.output.width, scene.output.height),
        "the window's size"
    );
    let mut renderer = Renderer::new(Gpu::new(Some(Backend::Vulkan)).unwrap(), project.clone());
    let (want, _) = renderer.render_display(&scene).unwrap();
    let background = shown[..3].to_vec();
    let mut compared = 0;
    let mut covered = 0;
    for (i, code) in want.codes.iter().enumerate() {
        let got = &shown[3 * i..3 * i + 3];
        for ch in 0..3 {
            assert!(
                got[ch].abs_diff(code[ch]) <= 1,
                "pixel ({}, {}) channel {ch}: window {} vs glaze render {}",
                i as u32 % w,
                i as u32 / w,
                got[ch],
                code[ch]
            );
        }
        compared += 1;
        covered += usize::from(got != background.as_slice());
    }
    assert_eq!(compared, (w * h) as usize);
    eprintln!("viewer: {compared} pixels within one code of glaze render, {covered} show objects");
    covered
}

#[test]
fn the_viewer_window_shows_what_glaze_render_draws() {
    if !check_xvfb() {
        return;
    }
    let r = root();
    let scene_path = r.join("tests/scenes/gpu/gooch-rim-sphere.toml");
    let shot = std::env::temp_dir().join(format!("glaze-viewer-{}.png", std::process::id()));
    let out = viewer(&r, &scene_path, &["--frames", "5"], &shot)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "the viewer failed: {stderr}");
    let covered = matches_glaze_render(&r, &scene_path, &shot);
    let _ = std::fs::remove_file(&shot);
    assert!(covered > 1000, "only {covered} pixels show an object");
}

fn copy_dir(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).unwrap();
    for e in std::fs::read_dir(from).unwrap() {
        let e = e.unwrap();
        let path = e.path();
        if path.is_dir() {
            copy_dir(&path, &to.join(e.file_name()));
        } else {
            std::fs::copy(&path, to.join(e.file_name())).unwrap();
        }
    }
}

/// Saves while the window is open: a broken material is reported with
/// its location and the window stays; the scene's edit and the fix
/// reload, and the next frame is the edited scene.
#[test]
fn the_viewer_reloads_what_is_saved() {
    if !check_xvfb() {
        return;
    }
    let r = root();
    let dir = std::env::temp_dir().join(format!("glaze-viewer-reload-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    copy_dir(&r.join("materials"), &dir.join("materials"));
    copy_dir(&r.join("templates"), &dir.join("templates"));
    let scene_path = dir.join("scene.toml");
    let scene_text =
        std::fs::read_to_string(r.join("tests/scenes/gpu/gooch-rim-sphere.toml")).unwrap();
    std::fs::write(&scene_path, &scene_text).unwrap();
    let shot = dir.join("shot.png");
    let mut child = viewer(&dir, &scene_path, &["--reloads", "1"], &shot)
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let stderr = child.stderr.take().unwrap();
    let (tx, rx) = std::sync::mpsc::channel();
    std::thread::spawn(move || {
        use std::io::BufRead;
        for line in std::io::BufReader::new(stderr)
            .lines()
            .map_while(Result::ok)
        {
            let _ = tx.send(line);
        }
    });
    let mut said = String::new();
    let mut wait_for = |what: &str| {
        let until = std::time::Instant::now() + std::time::Duration::from_secs(60);
        while !said.contains(what) {
            let left = until.saturating_duration_since(std::time::Instant::now());
            match rx.recv_timeout(left) {
                Ok(line) => {
                    said += &line;
                    said.push('\n');
                }
                Err(_) => panic!("the viewer never said `{what}`; it said:\n{said}"),
            }
        }
    };
    wait_for("glaze-viewer: drawing");
    let rim = dir.join("materials/gooch-rim.toml");
    let good = std::fs::read_to_string(&rim).unwrap();
    std::fs::write(&rim, good.replace("default = 3.0", "default = 3.0x")).unwrap();
    wait_for("gooch-rim.toml:17");
    // The scene's edit while the material is still broken; then the fix:
    // one reload sees both.
    let edited = scene_text.replace("color = [2.0, 2.0, 2.0]", "color = [0.2, 0.4, 2.5]");
    assert_ne!(edited, scene_text);
    std::fs::write(&scene_path, &edited).unwrap();
    std::thread::sleep(std::time::Duration::from_millis(300));
    std::fs::write(&rim, &good).unwrap();
    let status = child.wait().unwrap();
    wait_for("reloading");
    assert!(status.success(), "the viewer failed:\n{said}");
    let covered = matches_glaze_render(&dir, &scene_path, &shot);
    assert!(covered > 1000, "only {covered} pixels show an object");
    // And it is not the scene as it was before the save.
    std::fs::write(&scene_path, &scene_text).unwrap();
    let mut project = Project::load(&LoadOptions::new(
        dir.join("materials"),
        dir.join("templates"),
    ))
    .unwrap();
    let before = glaze_compile::load_scene(&mut project, &scene_path).unwrap();
    let mut renderer = Renderer::new(Gpu::new(Some(Backend::Vulkan)).unwrap(), project.clone());
    let (old, _) = renderer.render_display(&before).unwrap();
    let (_, _, shown) = read_png(&shot);
    let differ = old
        .codes
        .iter()
        .enumerate()
        .filter(|(i, c)| (0..3).any(|ch| c[ch].abs_diff(shown[3 * i + ch]) > 8))
        .count();
    assert!(differ > 200, "the edit changed only {differ} pixels");
    let _ = std::fs::remove_dir_all(&dir);
}
