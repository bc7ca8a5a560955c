//! The authoring tools as an artist uses them: `glaze preview` sheets,
//! the gallery page loaded in a real browser (headless Chromium), and
//! `glaze watch` through a broken and a fixed save.

mod fs_support;
use fs_support::copy_dir;
use std::io::{BufRead, BufReader};
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::sync::mpsc;
use std::time::Duration;

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../..")
        .canonicalize()
        .unwrap()
}

fn glaze(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_glaze"))
        .args(args)
        .current_dir(root())
        .output()
        .expect("glaze runs")
}

fn text(b: &[u8]) -> String {
    String::from_utf8_lossy(b).into_owned()
}

fn temp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("glaze-author-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn png(path: &Path) -> (u32, u32, Vec<u8>) {
    let decoder = png::Decoder::new(std::io::BufReader::new(std::fs::File::open(path).unwrap()));
    let mut r = decoder.read_info().unwrap();
    let mut buf = vec![0; r.output_buffer_size().unwrap()];
    let info = r.next_frame(&mut buf).unwrap();
    buf.truncate(info.buffer_size());
    (info.width, info.height, buf)
}

#[test]
fn a_preview_sheet_has_one_labelled_tile_per_feature_combination() {
    let d = temp("sheet");
    let out = d.join("rim.png");
    let o = glaze(&[
        "preview",
        "gooch-rim",
        "-o",
        out.to_str().unwrap(),
        "--size",
        "64",
    ]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    let (w, h, px) = png(&out);
    // Two tiles (rim off, on) side by side over 22-pixel captions.
    assert_eq!((w, h), (128, 64 + 22));
    let half = |x0: u32| -> u64 {
        (0..64)
            .flat_map(|y| (x0..x0 + 64).map(move |x| (y, x)))
            .map(|(y, x)| {
                let i = ((y * w + x) * 3) as usize;
                px[i] as u64 + px[i + 1] as u64 + px[i + 2] as u64
            })
            .sum()
    };
    assert_ne!(half(0), half(64), "the rim tile differs from the plain one");
    // Holding the feature leaves one tile; a wrong name is told.
    let o = glaze(&[
        "preview",
        "gooch-rim",
        "-o",
        out.to_str().unwrap(),
        "--size",
        "64",
        "--features",
        "rim=true",
    ]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    assert_eq!(png(&out).0, 64);
    let o = glaze(&[
        "preview",
        "gooch-rim",
        "-o",
        out.to_str().unwrap(),
        "--features",
        "rym=true",
    ]);
    assert!(!o.status.success());
    assert!(
        text(&o.stderr).contains("no feature `rym`"),
        "{}",
        text(&o.stderr)
    );
    assert!(text(&o.stderr).contains("rim"));
    let o = glaze(&["preview", "gooch-rimm", "-o", out.to_str().unwrap()]);
    assert!(text(&o.stderr).contains("gooch-rim"), "{}", text(&o.stderr));
}

fn chromium() -> Option<&'static str> {
    ["chromium", "chromium-browser", "google-chrome"]
        .into_iter()
        .find(|c| {
            Command::new(c)
                .arg("--version")
                .output()
                .is_ok_and(|o| o.status.success())
        })
}

/// CI installs Chromium (`.ci/run`); elsewhere set GLAZE_SKIP_BROWSER=1 to
/// skip the browser half rather than fail.
fn browser() -> Option<&'static str> {
    let c = chromium();
    if c.is_none() && std::env::var_os("GLAZE_SKIP_BROWSER").is_none() {
        panic!("no chromium: install it (apt-get install chromium) or set GLAZE_SKIP_BROWSER=1");
    }
    c
}

#[test]
fn the_gallery_loads_in_a_real_browser_with_every_image_and_no_errors() {
    let d = temp("gallery");
    let o = glaze(&["gallery", "--out", d.to_str().unwrap(), "--size", "64"]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    let html = std::fs::read_to_string(d.join("index.html")).unwrap();
    for m in ["gooch", "lambert", "gooch-rim", "surface", "zone-plate"] {
        assert!(html.contains(&format!("<section id=\"{m}\"")), "{m} listed");
    }
    assert!(
        html.contains("<a href=\"#gooch\">gooch</a>"),
        "extends chains link"
    );
    assert!(html.contains("node "), "WGSL lines name their node");
    let Some(chrome) = browser() else { return };
    let url = format!("file://{}", d.join("index.html").display());
    let run = Command::new(chrome)
        .args([
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--enable-logging=stderr",
            "--v=0",
            "--window-size=1280,20000",
            "--dump-dom",
            &url,
        ])
        .output()
        .unwrap();
    let dom = text(&run.stdout);
    let log = text(&run.stderr);
    let body = dom
        .split("<body")
        .nth(1)
        .and_then(|b| b.split('>').next())
        .unwrap_or_else(|| panic!("no body in the DOM:\n{dom}\n{log}"));
    assert!(body.contains("data-loaded=\"yes\""), "{body}\n{log}");
    // Every concrete material has a sheet; none failed to load.
    assert!(body.contains("data-images=\"13\""), "{body}");
    assert!(body.contains("data-broken=\"0\""), "{body}");
    assert!(
        !body.contains("data-errors"),
        "a script error: {body}\n{log}"
    );
    assert!(
        !log.lines()
            .any(|l| l.contains("CONSOLE") && l.contains("rror")),
        "console errors:\n{log}"
    );
    let shot = d.join("shot.png");
    let run = Command::new(chrome)
        .args([
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--window-size=1280,900",
            &format!("--screenshot={}", shot.display()),
            &url,
        ])
        .output()
        .unwrap();
    assert!(run.status.success(), "{}", text(&run.stderr));
    assert_eq!(png(&shot).0, 1280);
}

#[test]
fn the_gallery_of_a_broken_project_shows_its_located_diagnostics() {
    let d = temp("broken");
    std::fs::create_dir_all(d.join("materials")).unwrap();
    std::fs::write(
        d.join("materials/bad.toml"),
        "description = \"x\"\nextends = \"lambertt\"\n",
    )
    .unwrap();
    let out = d.join("site");
    let o = glaze(&[
        "gallery",
        "--materials",
        d.join("materials").to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(!o.status.success());
    let html = std::fs::read_to_string(out.join("index.html")).unwrap();
    assert!(html.contains("bad.toml:2:"), "{html}");
    assert!(html.contains("lambertt"));
}

/// Reads lines until one contains `what` (60 s at most).
fn wait_for(rx: &mpsc::Receiver<String>, seen: &mut Vec<String>, what: &str) {
    loop {
        match rx.recv_timeout(Duration::from_secs(60)) {
            Ok(l) => {
                let hit = l.contains(what);
                seen.push(l);
                if hit {
                    return;
                }
            }
            Err(_) => panic!("no `{what}` within 60 s; saw:\n{}", seen.join("\n")),
        }
    }
}

#[test]
fn watch_without_a_subject_previews_the_material_saved_last() {
    let (d, _out, mut child, rx) = watch_copy("edited", &["--size", "32", "--rounds", "3"]);
    let mut seen = Vec::new();
    // At first the first concrete material by name.
    wait_for(&rx, &mut seen, "round 1: wrote");
    assert!(seen.last().unwrap().contains("(chroma-key)"), "{seen:?}");
    let rim = d.join("materials/gooch-rim.toml");
    let text = std::fs::read_to_string(&rim).unwrap();
    std::fs::write(&rim, text.clone() + "# saved\n").unwrap();
    wait_for(&rx, &mut seen, "round 2: wrote");
    assert!(seen.last().unwrap().contains("(gooch-rim)"), "{seen:?}");
    // A template's save keeps the last material.
    let lights = d.join("templates/lights/point.wgsl");
    let t = std::fs::read_to_string(&lights).unwrap();
    std::fs::write(&lights, t + "// saved\n").unwrap();
    wait_for(&rx, &mut seen, "round 3: wrote");
    assert!(seen.last().unwrap().contains("(gooch-rim)"), "{seen:?}");
    assert!(child.wait().unwrap().success());
}

/// `glaze watch ARGS` on a fresh copy of the shipped project: its
/// directory, its preview's path, the child, and its stdout and stderr
/// lines (`out: `, `err: `) as they come.
fn watch_copy(
    name: &str,
    args: &[&str],
) -> (
    PathBuf,
    PathBuf,
    std::process::Child,
    mpsc::Receiver<String>,
) {
    let d = temp(name);
    copy_dir(&root().join("materials"), &d.join("materials"));
    copy_dir(&root().join("templates"), &d.join("templates"));
    let out = d.join("preview.png");
    let mut child = Command::new(env!("CARGO_BIN_EXE_glaze"))
        .arg("watch")
        .arg("--materials")
        .arg(d.join("materials"))
        .arg("--templates")
        .arg(d.join("templates"))
        .args(args)
        .arg("-o")
        .arg(&out)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let (tx, rx) = mpsc::channel::<String>();
    let pipes: [(Box<dyn std::io::Read + Send>, &str); 2] = [
        (Box::new(child.stdout.take().unwrap()), "out"),
        (Box::new(child.stderr.take().unwrap()), "err"),
    ];
    for (pipe, tag) in pipes {
        let tx = tx.clone();
        std::thread::spawn(move || {
            for l in BufReader::new(pipe).lines().map_while(Result::ok) {
                let _ = tx.send(format!("{tag}: {l}"));
            }
        });
    }
    (d, out, child, rx)
}

#[test]
fn watch_renders_on_save_survives_a_mistake_and_recovers() {
    let (d, out, mut child, rx) = watch_copy(
        "watch",
        &["--material", "lambert", "--size", "64", "--rounds", "3"],
    );
    let mut seen = Vec::new();
    wait_for(&rx, &mut seen, "round 1: wrote");
    let first = std::fs::read(&out).unwrap();
    let lambert = d.join("materials/lambert.toml");
    let good = std::fs::read_to_string(&lambert).unwrap();
    std::fs::write(
        &lambert,
        good.replace("output = \"lights\"", "output = \"lightz\""),
    )
    .unwrap();
    wait_for(&rx, &mut seen, "round 2: errors");
    // The located diagnostic, on stderr (read by its own thread, so it
    // may come before or after the round's line).
    if !seen.iter().any(|l| l.contains("lambert.toml:")) {
        wait_for(&rx, &mut seen, "lambert.toml:");
    }
    assert_eq!(
        std::fs::read(&out).unwrap(),
        first,
        "the last good preview stays"
    );
    std::fs::write(
        &lambert,
        good.replace("default = [0.8, 0.8, 0.8]", "default = [0.2, 0.8, 0.3]"),
    )
    .unwrap();
    wait_for(&rx, &mut seen, "round 3: wrote");
    assert_ne!(
        std::fs::read(&out).unwrap(),
        first,
        "the fixed material shows"
    );
    let status = child.wait().unwrap();
    assert!(status.success());
}

/// A scene's images and models are watched like the scene: saving a
/// texture the scene reads (in a directory of its own, not under the
/// scene's) re-renders it, and the picture changes.
#[test]
fn watch_re_renders_when_an_image_the_scene_reads_is_saved() {
    let d = temp("watch-texture");
    std::fs::create_dir_all(d.join("images")).unwrap();
    let checker = root().join("tests/scenes/textures/checker-8.png");
    std::fs::copy(&checker, d.join("images/albedo.png")).unwrap();
    std::fs::create_dir_all(d.join("scene")).unwrap();
    let scene = d.join("scene/textured.toml");
    std::fs::write(
        &scene,
        "[output]\nwidth = 32\nheight = 32\n[camera]\nposition = [0.0, 0.0, 3.0]\ntarget = [0.0, 0.0, 0.0]\nfov_y_degrees = 50.0\n[[object]]\nmesh = \"plane\"\nmaterial = \"unlit-texture\"\n[object.params]\nalbedo = { file = \"../images/albedo.png\", filter = \"nearest\" }\n",
    )
    .unwrap();
    let out = d.join("preview.png");
    let mut child = Command::new(env!("CARGO_BIN_EXE_glaze"))
        .current_dir(root())
        .args(["watch", "--rounds", "2", "--scene"])
        .arg(&scene)
        .arg("-o")
        .arg(&out)
        .stdout(Stdio::piped())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let (tx, rx) = mpsc::channel::<String>();
    let stdout = child.stdout.take().unwrap();
    std::thread::spawn(move || {
        for l in BufReader::new(stdout).lines().map_while(Result::ok) {
            let _ = tx.send(format!("out: {l}"));
        }
    });
    let mut seen = Vec::new();
    wait_for(&rx, &mut seen, "round 1: wrote");
    let first = std::fs::read(&out).unwrap();
    // Another image under the same name: the bumps.
    let bumps = std::fs::read(root().join("tests/scenes/textures/bumps-64.png")).unwrap();
    std::fs::write(d.join("images/albedo.png"), bumps).unwrap();
    wait_for(&rx, &mut seen, "round 2: wrote");
    assert_ne!(std::fs::read(&out).unwrap(), first, "the saved image shows");
    assert!(child.wait().unwrap().success());
    std::fs::remove_dir_all(&d).ok();
}

/// A static file server for `dir` on a free local port (the page fetches
/// its manifest and shaders, which a `file://` page may not): GET only,
/// paths kept inside `dir`.
fn serve(dir: PathBuf) -> u16 {
    use std::io::{Read, Write};
    let listener = std::net::TcpListener::bind("127.0.0.1:0").unwrap();
    let port = listener.local_addr().unwrap().port();
    std::thread::spawn(move || {
        for stream in listener.incoming().flatten() {
            let dir = dir.clone();
            std::thread::spawn(move || {
                let mut stream = stream;
                let mut buf = [0u8; 4096];
                let n = stream.read(&mut buf).unwrap_or(0);
                let req = String::from_utf8_lossy(&buf[..n]);
                let path = req.split_whitespace().nth(1).unwrap_or("/");
                let path = path
                    .split('?')
                    .next()
                    .unwrap_or("/")
                    .trim_start_matches('/');
                let file = dir.join(path);
                let inside = !path.split('/').any(|c| c == "..");
                let (status, body) = match std::fs::read(&file) {
                    Ok(b) if inside => ("200 OK", b),
                    _ => ("404 Not Found", b"not found".to_vec()),
                };
                let kind = match file.extension().and_then(|e| e.to_str()) {
                    Some("html") => "text/html",
                    Some("json") => "application/json",
                    _ => "text/plain",
                };
                let head = format!(
                    "HTTP/1.1 {status}\r\nContent-Type: {kind}\r\nContent-Length: {}\r\nConnection: close\r\n\r\n",
                    body.len()
                );
                let _ = stream.write_all(head.as_bytes());
                let _ = stream.write_all(&body);
            });
        }
    });
    port
}

/// What a page served at `url` says on the console (its `GLAZE ` lines,
/// without the prefix) until it says `done`: headless Chromium with its
/// software WebGPU (SwiftShader through Vulkan, which also presents to
/// a WebGPU canvas).
fn page_says(chrome: &str, url: &str) -> Vec<String> {
    let mut child = Command::new(chrome)
        .args([
            "--headless=new",
            "--no-sandbox",
            "--enable-unsafe-webgpu",
            "--enable-features=Vulkan",
            "--use-vulkan=swiftshader",
            "--use-angle=vulkan",
            "--use-webgpu-adapter=swiftshader",
            "--enable-unsafe-swiftshader",
            "--enable-logging=stderr",
            "--v=0",
            "--remote-debugging-port=0",
            url,
        ])
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let (tx, rx) = mpsc::channel();
    let stderr = child.stderr.take().unwrap();
    std::thread::spawn(move || {
        for line in BufReader::new(stderr).lines().map_while(Result::ok) {
            if let Some(at) = line.find("\"GLAZE ") {
                let said = line[at + 7..]
                    .split("\", source")
                    .next()
                    .unwrap_or("")
                    .to_string();
                if tx.send(said).is_err() {
                    break;
                }
            }
        }
    });
    let mut said = Vec::new();
    let deadline = std::time::Instant::now() + Duration::from_secs(900);
    while std::time::Instant::now() < deadline {
        match rx.recv_timeout(Duration::from_secs(5)) {
            Ok(l) if l == "done" => break,
            Ok(l) => said.push(l),
            Err(mpsc::RecvTimeoutError::Timeout) => continue,
            Err(_) => break,
        }
    }
    let _ = child.kill();
    let _ = child.wait();
    said
}

/// The gallery's live view (`live.js`) in headless Chromium: every
/// material's preview scene drawn with the build's own variants, looked up
/// by the runtime's key fields, for its default features and lights, one
/// non-default feature value and one light fewer — each compared with
/// glaze's render of the same case; then each material's sliders moved
/// until one changes the picture.
#[test]
fn the_live_gallery_draws_each_case_as_glaze_renders_it_and_its_sliders_change_it() {
    let d = temp("live");
    let o = glaze(&["gallery", "--out", d.to_str().unwrap(), "--size", "16"]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    let Some(chrome) = browser() else { return };
    let port = serve(d.clone());
    let said = page_says(
        chrome,
        &format!("http://127.0.0.1:{port}/index.html?drive=1"),
    );
    eprintln!("{}", said.join("\n"));
    assert!(said.iter().any(|l| l == "errors 0"), "{said:#?}");
    let cases: Vec<&String> = said.iter().filter(|l| l.starts_with("case ")).collect();
    let live: serde_json::Value =
        serde_json::from_slice(&std::fs::read(d.join("live/scenes.json")).unwrap()).unwrap();
    let written: usize = live["materials"]
        .as_array()
        .unwrap()
        .iter()
        .map(|m| m["cases"].as_array().unwrap().len())
        .sum();
    assert_eq!(
        cases.len(),
        written,
        "every case the gallery wrote: {said:#?}"
    );
    let mut non_default = 0;
    for c in &cases {
        let w: Vec<&str> = c.split_whitespace().collect();
        assert!(!c.contains("skipped"), "{c}");
        let at = |k: &str| -> usize {
            w[w.iter().position(|x| *x == k).unwrap() + 1]
                .parse()
                .unwrap()
        };
        let (pixels, within) = (at("pixels"), at("within2"));
        assert_eq!(pixels, 128 * 128, "{c}");
        if w[2] != "default" {
            non_default += 1;
        }
        // The zone plate is the one exception: its rings alias by design,
        // and f32 sin of a large argument differs between SwiftShader and
        // lavapipe (measured: 69% of its pixels within 2 codes).
        if w[1] == "zone-plate" {
            continue;
        }
        assert!(within * 100 >= pixels * 99, "{c}: under 99% within 2 codes");
    }
    assert!(non_default >= 14, "non-default cases: {non_default}");
    let drives: Vec<&String> = said
        .iter()
        .filter(|l| l.starts_with("drive ") && !l.ends_with("none changed"))
        .collect();
    assert!(drives.len() >= 8, "{drives:#?}");
    for dr in &drives {
        let changed: usize = dr.rsplit(' ').next().unwrap().parse().unwrap();
        assert!(changed > 100, "{dr}");
    }
    // The orbit starts at the scene's camera (the page's look-at and
    // perspective equal glam's to f32) and turning it moves the picture.
    let cameras: Vec<&String> = said.iter().filter(|l| l.starts_with("camera ")).collect();
    assert_eq!(
        cameras.len(),
        live["materials"].as_array().unwrap().len(),
        "{said:#?}"
    );
    for c in &cameras {
        let diff: f64 = c.rsplit(' ').next().unwrap().parse().unwrap();
        assert!(diff < 1e-5, "{c}");
    }
    let orbits: Vec<usize> = said
        .iter()
        .filter(|l| l.starts_with("orbit "))
        .map(|l| l.rsplit(' ').next().unwrap().parse().unwrap())
        .collect();
    assert_eq!(orbits.len(), cameras.len());
    assert!(orbits.iter().all(|&n| n > 1000), "{orbits:?}");
    // A light count past the build's is said, with what the build has.
    let beyond: Vec<&String> = said
        .iter()
        .filter(|l| l.starts_with("lights ") && l.contains("not-built"))
        .collect();
    // The materials with dynamic feature axes (gooch-rim, gooch-stages,
    // standard) have ubershaders, which the page does not draw; every other
    // lit material's ubershader is its dynamic-lights variant, which draws
    // any count of the build's configurations.
    assert!(beyond.len() >= 2 * 3, "{said:#?}");
    assert!(
        said.iter()
            .any(|l| l.starts_with("lights gooch point=") && l.contains(" changed ")),
        "{said:#?}"
    );
    assert!(
        beyond.iter().all(|l| l.contains("the build has")),
        "{beyond:#?}"
    );
    std::fs::remove_dir_all(&d).ok();
}

/// Every variant the gallery writes — the default build — and those of
/// scenes covering every other fragment output form (each transparency
/// method, the cutout), textures with slot-2 attributes and shadow
/// bindings, compiled by Chromium's WebGPU (Dawn and Tint on SwiftShader:
/// a second implementation beside naga and wgpu): each shader module's
/// `getCompilationInfo()` without an error, each render and hoist compute
/// pipeline created, no uncaptured error.
#[test]
fn every_variant_compiles_and_makes_its_pipelines_on_chromium_s_webgpu() {
    let d = temp("webgpu");
    let o = glaze(&["gallery", "--out", d.to_str().unwrap(), "--size", "16"]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    assert!(d.join("webgpu.html").is_file() && d.join("variants/manifest.json").is_file());
    let overlap =
        std::fs::read_to_string(root().join("tests/scenes/transparency/overlap.toml")).unwrap();
    let methods = [
        "method = \"screen_door\"",
        "method = \"stochastic\"\nsamples = 4",
        "method = \"depth_peeling\"\nlayers = 2",
        "method = \"weighted\"",
        "method = \"weighted\"\nweight = \"meshkin\"",
        "method = \"weighted\"\nweight = \"average\"",
        "method = \"per_pixel_list\"",
        "method = \"sorted\"",
    ];
    let mut dirs = vec!["variants".to_string()];
    let mut build = |scene: &Path, name: &str| {
        let o = glaze(&[
            "build",
            "--scene",
            scene.to_str().unwrap(),
            "--out",
            d.join(name).to_str().unwrap(),
        ]);
        assert!(o.status.success(), "{name}: {}", text(&o.stderr));
        dirs.push(name.to_string());
    };
    for (i, m) in methods.iter().enumerate() {
        let s = d.join(format!("method-{i}.toml"));
        std::fs::write(&s, overlap.replace("method = \"sorted\"", m)).unwrap();
        build(&s, &format!("method-{i}"));
    }
    for (i, scene) in [
        "tests/scenes/models/materials.toml",
        "tests/scenes/shadows/spot-pcss.toml",
        "tests/scenes/shadows/point-hard.toml",
        "tests/scenes/pbr/textured-spheres.toml",
        "tests/scenes/transparency/straight-fringe.toml",
    ]
    .iter()
    .enumerate()
    {
        build(&root().join(scene), &format!("scene-{i}"));
    }
    let manifests: Vec<serde_json::Value> = dirs
        .iter()
        .map(|m| {
            serde_json::from_slice(&std::fs::read(d.join(m).join("manifest.json")).unwrap())
                .unwrap()
        })
        .collect();
    let variants: usize = manifests
        .iter()
        .map(|m| m["variants"].as_array().unwrap().len())
        .sum();
    let forms: std::collections::BTreeSet<&str> = manifests
        .iter()
        .flat_map(|m| m["variants"].as_array().unwrap())
        .map(|v| v["output"].as_str().unwrap())
        .collect();
    assert_eq!(forms.len(), 11, "every fragment output form: {forms:?}");
    let Some(chrome) = browser() else { return };
    let port = serve(d.clone());
    let said = page_says(
        chrome,
        &format!("http://127.0.0.1:{port}/webgpu.html?m={}", dirs.join(",")),
    );
    let summary = said
        .iter()
        .find(|l| l.starts_with("variants "))
        .unwrap_or_else(|| panic!("no result from the page: {said:?}"));
    eprintln!("webgpu: {summary}");
    let number = |key: &str| -> usize {
        let mut w = summary.split_whitespace();
        w.position(|x| x == key).expect(key);
        w.next().unwrap().parse().unwrap()
    };
    assert_eq!(number("errors"), 0, "{said:#?}");
    assert_eq!(number("variants"), variants);
    let hoists: usize = manifests
        .iter()
        .flat_map(|m| m["variants"].as_array().unwrap())
        .filter(|v| !v["hoist"].is_null())
        .count();
    assert_eq!(number("pipelines"), variants + hoists, "{summary}");
    assert!(number("modules") > 1900, "{summary}");
    std::fs::remove_dir_all(&d).ok();
}
