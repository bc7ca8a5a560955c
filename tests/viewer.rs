//! The viewer in a real window: under a virtual X server (Debian's
//! `xvfb-run`, installed by `.ci/run`) on the software Vulkan driver, it
//! draws a few frames of a scene through the embedding API, writes the
//! last one as presented, and that picture matches what glaze's own
//! renderer makes of the scene for display (`glaze render`).

use std::path::{Path, PathBuf};
use std::process::Command;

use glaze_compile::{LoadOptions, Project};
use glaze_runtime::{Backend, Gpu, Renderer};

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

#[test]
fn the_viewer_window_shows_what_glaze_render_draws() {
    if std::env::var_os("GLAZE_SKIP_WINDOW").is_some() {
        eprintln!("GLAZE_SKIP_WINDOW is set: not opening a window");
        return;
    }
    let has_xvfb = Command::new("xvfb-run").arg("--help").output().is_ok();
    assert!(
        has_xvfb,
        "xvfb-run is missing: `apt-get install -y xvfb xauth` (or set GLAZE_SKIP_WINDOW=1)"
    );
    let r = root();
    let scene_path = r.join("tests/scenes/gpu/gooch-rim-sphere.toml");
    let shot = std::env::temp_dir().join(format!("glaze-viewer-{}.png", std::process::id()));
    let out = Command::new("xvfb-run")
        .args(["-a", "-s", "-screen 0 320x240x24"])
        .arg(env!("CARGO_BIN_EXE_glaze-viewer"))
        .arg(&scene_path)
        .arg("--materials")
        .arg(r.join("materials"))
        .arg("--templates")
        .arg(r.join("templates"))
        .args(["--frames", "5", "--screenshot"])
        .arg(&shot)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "the viewer failed: {stderr}");
    let (w, h, shown) = read_png(&shot);
    let _ = std::fs::remove_file(&shot);

    // glaze's own renderer, display encoding, on its own device.
    let mut project =
        Project::load(&LoadOptions::new(r.join("materials"), r.join("templates"))).unwrap();
    let scene = glaze_author::watch::load_scene(&mut project, &scene_path).unwrap();
    assert_eq!(
        (w, h),
        (scene.output.width, scene.output.height),
        "the window's size"
    );
    let mut renderer = Renderer::new(Gpu::new(Some(Backend::Vulkan)).unwrap(), &project);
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
    assert!(covered > 1000, "only {covered} pixels show an object");
    eprintln!("viewer: {compared} pixels within one code of glaze render, {covered} show objects");
}
