//! `glaze-viewer SCENE`: the scene in a window, drawn every frame through
//! glaze's embedding API by the engine of this crate — an orbit camera
//! (drag to turn, scroll to zoom), the frame time and the variant cache's
//! statistics in the title, and the materials, templates and scene
//! reloaded when a file under them is saved (a mistake is printed with
//! its location and the last good picture stays).
//!
//! `--frames N --screenshot FILE` draws N frames, writes the last one as
//! presented (copied from the swapchain's texture) and exits: how the
//! viewer is tested under a virtual X server.

use std::path::PathBuf;
use std::time::{Duration, Instant};

use clap::Parser;

mod window;
use glaze_compile::{LoadOptions, Project};
use glaze_runtime::{Materials, TargetHandle};
use glaze_scene::Scene;
use glaze_viewer::engine::{self, Device, Frame};
use glaze_viewer::scene;
use window::{Input, Surface, depth, orbit};
use winit::dpi::PhysicalSize;
use winit::event_loop::EventLoop;
use winit::platform::pump_events::{EventLoopExtPumpEvents, PumpStatus};

#[derive(Parser)]
#[command(
    name = "glaze-viewer",
    about = "A glaze scene in a window, reloaded on save"
)]
struct Args {
    /// The scene file.
    scene: PathBuf,
    #[arg(long, default_value = "materials")]
    materials: PathBuf,
    #[arg(long, default_value = "templates")]
    templates: PathBuf,
    /// The window's size in pixels (default: the scene's output size).
    #[arg(long)]
    width: Option<u32>,
    #[arg(long)]
    height: Option<u32>,
    /// Exit after this many frames.
    #[arg(long)]
    frames: Option<u64>,
    /// Write the last frame (as presented) to this PNG, then exit.
    #[arg(long)]
    screenshot: Option<PathBuf>,
    /// Exit after the first frame drawn once the files have been reloaded
    /// this many times (with `--screenshot`: how reloading is tested).
    #[arg(long)]
    reloads: Option<u64>,
}

/// One loaded project and scene: what a reload replaces.
struct Loaded {
    /// Shared with the `Materials` drawing it.
    project: std::sync::Arc<Project>,
    scene: Scene,
}

fn load(args: &Args) -> Result<Loaded, String> {
    let mut project = Project::load(&LoadOptions::new(&args.materials, &args.templates))
        .map_err(|e| e.render())?;
    let scene = glaze_compile::load_scene(&mut project, &args.scene)
        .map_err(|e| project.sources.render(&e.0))?;
    Ok(Loaded {
        project: project.into(),
        scene,
    })
}

fn main() {
    let args = Args::parse();
    if let Err(e) = run(&args) {
        eprintln!("error: {e}");
        std::process::exit(1);
    }
}

fn run(args: &Args) -> Result<(), String> {
    let mut loaded = load(args)?;
    let out = &loaded.scene.output;
    let mut input = Input {
        window: None,
        size: PhysicalSize::new(
            args.width.unwrap_or(out.width).max(1),
            args.height.unwrap_or(out.height).max(1),
        ),
        resized: false,
        close: false,
        dragging: false,
        cursor: None,
        turn: (0.0, 0.0),
        zoom: 0.0,
    };
    let mut event_loop = EventLoop::new().map_err(|e| format!("no display: {e}"))?;
    while input.window.is_none() && !input.close {
        if let PumpStatus::Exit(_) =
            event_loop.pump_app_events(Some(Duration::from_millis(10)), &mut input)
        {
            return Ok(());
        }
    }
    let Some(window) = input.window.clone() else {
        return Err("no window was opened".into());
    };
    let (engine, mut surface, format) = open(args, &event_loop, &window)?;
    let size = window.inner_size();
    surface.configure(&engine.device, size);
    let mut watched = vec![
        args.materials.clone(),
        args.templates.clone(),
        args.scene.clone(),
    ];
    watched.dedup();
    let changes = glaze_watch::Changes::new(&watched)?;
    let mut camera = loaded.scene.camera.clone();
    let mut frames = 0u64;
    let mut reloads = 0u64;
    loop {
        // One project and scene until a file changes.
        let Loaded { project, scene } = &loaded;
        let mut materials = Materials::new(
            engine.gpu().map_err(|e| e.to_string())?,
            std::sync::Arc::clone(project),
        );
        let target = materials.target(engine::target(format));
        let built = scene::objects(&mut materials, scene).and_then(|objects| {
            let lights = scene::lights(&materials, scene, None);
            let frame = scene::frame_uniform(&camera, scene.aspect());
            Frame::new(&mut materials, &objects, &frame, &lights)
        });
        let frame = match built {
            Ok(f) => f,
            // A scene the project cannot draw (a material it no longer
            // has, a light count it refuses): said, and the next save is
            // waited for.
            Err(e) => {
                eprintln!("error: {e}");
                drop(materials);
                match wait_for_fix(args, &mut event_loop, &mut input, &changes) {
                    Some(l) => {
                        loaded = l;
                        reloads += 1;
                    }
                    None => return Ok(()),
                }
                continue;
            }
        };
        let mut title_at = Instant::now();
        let mut drawn = false;
        let mut frame_time = Duration::ZERO;
        loop {
            if let PumpStatus::Exit(_) =
                event_loop.pump_app_events(Some(Duration::ZERO), &mut input)
            {
                return Ok(());
            }
            if input.close {
                return Ok(());
            }
            if input.resized {
                input.resized = false;
                surface.configure(&engine.device, input.size);
            }
            orbit(&mut camera, input.turn, input.zoom);
            input.turn = (0.0, 0.0);
            input.zoom = 0.0;
            let start = Instant::now();
            let aspect = f64::from(surface.config.width) / f64::from(surface.config.height);
            frame.write_frame(&engine.queue, &scene::frame_uniform(&camera, aspect));
            let last = args.frames.is_some_and(|n| frames + 1 >= n)
                || args.reloads.is_some_and(|n| reloads >= n);
            present(
                &engine,
                &mut materials,
                &mut surface,
                &frame,
                target,
                scene::clear(scene),
                if last { args.screenshot.as_ref() } else { None },
            )?;
            frame_time = frame_time.mul_f64(0.9) + start.elapsed().mul_f64(0.1);
            frames += 1;
            if !drawn {
                // Said once per load: a test waits for it before it saves.
                drawn = true;
                eprintln!("glaze-viewer: drawing {}", args.scene.display());
            }
            if last {
                return Ok(());
            }
            if title_at.elapsed() > Duration::from_millis(250) {
                title_at = Instant::now();
                let stats = materials.cache().stats();
                window.set_title(&format!(
                    "glaze-viewer — {} — {:.2} ms/frame — {} variants ({} compiled), {} pipelines",
                    args.scene.display(),
                    frame_time.as_secs_f64() * 1e3,
                    materials.cache().len(),
                    stats.compiled,
                    materials.pipelines_made(),
                ));
            }
            if let Some(paths) = changes.poll(Duration::from_millis(30)) {
                eprintln!("{} file(s) changed: reloading", paths.len());
                match load(args) {
                    Ok(l) => {
                        drop(materials);
                        loaded = l;
                        reloads += 1;
                        break;
                    }
                    // The last good scene stays on screen.
                    Err(diagnostics) => eprintln!("{diagnostics}"),
                }
            }
        }
    }
}

/// The window's device (Vulkan) and its surface in an 8-bit sRGB format,
/// copyable where `--screenshot` needs it.
fn open(
    args: &Args,
    event_loop: &EventLoop<()>,
    window: &std::sync::Arc<winit::window::Window>,
) -> Result<(Device, Surface, wgpu::TextureFormat), String> {
    let mut desc = wgpu::InstanceDescriptor::new_with_display_handle(Box::new(
        event_loop.owned_display_handle(),
    ));
    desc.backends = wgpu::Backends::VULKAN;
    let instance = wgpu::Instance::new(desc);
    let surface = instance
        .create_surface(window.clone())
        .map_err(|e| format!("cannot make a surface: {e}"))?;
    let adapter = pollster::block_on(instance.request_adapter(&wgpu::RequestAdapterOptions {
        compatible_surface: Some(&surface),
        ..Default::default()
    }))
    .map_err(|e| format!("no Vulkan adapter for the window: {e}"))?;
    let (device, queue) = pollster::block_on(adapter.request_device(&Default::default()))
        .map_err(|e| format!("cannot open the device: {e}"))?;
    let engine = Device {
        adapter,
        device,
        queue,
    };
    let caps = surface.get_capabilities(&engine.adapter);
    let format = [
        wgpu::TextureFormat::Bgra8UnormSrgb,
        wgpu::TextureFormat::Rgba8UnormSrgb,
    ]
    .into_iter()
    .find(|f| caps.formats.contains(f))
    .ok_or_else(|| {
        format!(
            "the surface offers no 8-bit sRGB format: {:?}",
            caps.formats
        )
    })?;
    let copyable = caps.usages.contains(wgpu::TextureUsages::COPY_SRC);
    if args.screenshot.is_some() && !copyable {
        return Err("this surface's textures cannot be copied from, so --screenshot cannot read what was presented".into());
    }
    let size = window.inner_size();
    let surface = Surface {
        surface,
        config: wgpu::SurfaceConfiguration {
            usage: wgpu::TextureUsages::RENDER_ATTACHMENT
                | if copyable {
                    wgpu::TextureUsages::COPY_SRC
                } else {
                    wgpu::TextureUsages::empty()
                },
            format,
            color_space: wgpu::SurfaceColorSpace::Auto,
            width: size.width,
            height: size.height,
            present_mode: wgpu::PresentMode::AutoVsync,
            desired_maximum_frame_latency: 2,
            alpha_mode: caps.alpha_modes[0],
            view_formats: vec![],
        },
        depth: depth(&engine.device, size),
    };
    Ok((engine, surface, format))
}

/// Keeps the window responsive until a save gives a project and scene
/// that load; `None`: the window was closed.
fn wait_for_fix(
    args: &Args,
    event_loop: &mut EventLoop<()>,
    input: &mut Input,
    changes: &glaze_watch::Changes,
) -> Option<Loaded> {
    loop {
        let status = event_loop.pump_app_events(Some(Duration::from_millis(50)), input);
        if matches!(status, PumpStatus::Exit(_)) || input.close {
            return None;
        }
        if changes.poll(Duration::from_millis(30)).is_some() {
            match load(args) {
                Ok(l) => return Some(l),
                Err(diagnostics) => eprintln!("{diagnostics}"),
            }
        }
    }
}

/// Draws one frame into the swapchain's next texture and presents it;
/// `screenshot`: writes what is presented to that PNG first.
fn present(
    engine: &Device,
    materials: &mut Materials,
    surface: &mut Surface,
    frame: &Frame,
    target: TargetHandle,
    clear: wgpu::Color,
    screenshot: Option<&PathBuf>,
) -> Result<(), String> {
    let texture = match surface.surface.get_current_texture() {
        wgpu::CurrentSurfaceTexture::Success(t) | wgpu::CurrentSurfaceTexture::Suboptimal(t) => t,
        other => {
            // Outdated or lost: configure again and skip this frame.
            let size = PhysicalSize::new(surface.config.width, surface.config.height);
            surface.configure(&engine.device, size);
            eprintln!("note: the surface was {other:?}; configured again");
            return Ok(());
        }
    };
    let color = texture.texture.create_view(&Default::default());
    let depth = surface.depth.create_view(&Default::default());
    let mut encoder = engine.device.create_command_encoder(&Default::default());
    frame
        .record(materials, target, &mut encoder, &color, &depth, clear)
        .map_err(|e| e.to_string())?;
    engine.queue.submit([encoder.finish()]);
    if let Some(path) = screenshot {
        let codes = engine::read_rgba8(&engine.device, &engine.queue, &texture.texture);
        write_png(
            path,
            texture.texture.width(),
            texture.texture.height(),
            &codes,
        )?;
    }
    engine.queue.present(texture);
    Ok(())
}

fn write_png(
    path: &std::path::Path,
    width: u32,
    height: u32,
    codes: &[[u8; 4]],
) -> Result<(), String> {
    let image = glaze_image::DisplayImage {
        width,
        height,
        codes: codes.iter().map(|c| [c[0], c[1], c[2]]).collect(),
    };
    glaze_compile::write_atomic(path, &image.png()).map_err(|e| format!("{}: {e}", path.display()))
}
