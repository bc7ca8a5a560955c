//! The window's side of the viewer: what the window tells the loop
//! between frames (`Input`), the orbit camera, and the swapchain with its
//! depth buffer (`Surface`).

use std::sync::Arc;

use glaze_scene::Camera;
use glaze_viewer::engine;
use winit::application::ApplicationHandler;
use winit::dpi::PhysicalSize;
use winit::event::{ElementState, MouseButton, MouseScrollDelta, WindowEvent};
use winit::event_loop::ActiveEventLoop;
use winit::keyboard::{Key, NamedKey};
use winit::window::{Window, WindowId};

/// What the window tells us between frames.
pub struct Input {
    pub window: Option<Arc<Window>>,
    pub size: PhysicalSize<u32>,
    pub resized: bool,
    pub close: bool,
    pub dragging: bool,
    pub cursor: Option<(f64, f64)>,
    /// Accumulated turns (radians) and zoom steps since the last frame.
    pub turn: (f64, f64),
    pub zoom: f64,
}

impl ApplicationHandler for Input {
    fn resumed(&mut self, event_loop: &ActiveEventLoop) {
        if self.window.is_none() {
            let attrs = Window::default_attributes()
                .with_title("glaze-viewer")
                .with_inner_size(self.size)
                .with_resizable(true);
            match event_loop.create_window(attrs) {
                Ok(w) => self.window = Some(Arc::new(w)),
                Err(e) => {
                    eprintln!("error: cannot open a window: {e}");
                    self.close = true;
                }
            }
        }
    }

    fn window_event(&mut self, _: &ActiveEventLoop, _: WindowId, event: WindowEvent) {
        match event {
            WindowEvent::CloseRequested => self.close = true,
            WindowEvent::KeyboardInput { event, .. }
                if event.logical_key == Key::Named(NamedKey::Escape) =>
            {
                self.close = true
            }
            WindowEvent::Resized(size) if size.width > 0 && size.height > 0 => {
                self.size = size;
                self.resized = true;
            }
            WindowEvent::MouseInput {
                state,
                button: MouseButton::Left,
                ..
            } => self.dragging = state == ElementState::Pressed,
            WindowEvent::CursorMoved { position, .. } => {
                if let (true, Some((x, y))) = (self.dragging, self.cursor) {
                    self.turn.0 += (position.x - x) * 0.01;
                    self.turn.1 += (position.y - y) * 0.01;
                }
                self.cursor = Some((position.x, position.y));
            }
            WindowEvent::MouseWheel { delta, .. } => {
                self.zoom += match delta {
                    MouseScrollDelta::LineDelta(_, y) => f64::from(y),
                    MouseScrollDelta::PixelDelta(p) => p.y / 40.0,
                };
            }
            _ => {}
        }
    }
}

/// The camera turned about its target: yaw about the up axis, pitch
/// kept short of the poles, distance scaled by the zoom.
pub fn orbit(camera: &mut Camera, turn: (f64, f64), zoom: f64) {
    let up = camera.up.normalize();
    let offset = camera.position - camera.target;
    let r = offset.length() * 0.9f64.powf(zoom);
    let dir = offset.normalize();
    let yawed = glam::DQuat::from_axis_angle(up, -turn.0) * dir;
    let side = up.cross(yawed).normalize_or_zero();
    let pitched = glam::DQuat::from_axis_angle(side, -turn.1) * yawed;
    // Past ~85° from the horizon the view's up would flip.
    let dir = if pitched.dot(up).abs() < 0.996 {
        pitched
    } else {
        yawed
    };
    camera.position = camera.target + dir * r.max(1e-3);
}

pub struct Surface {
    pub surface: wgpu::Surface<'static>,
    pub config: wgpu::SurfaceConfiguration,
    pub depth: wgpu::Texture,
}

impl Surface {
    pub fn configure(&mut self, device: &wgpu::Device, size: PhysicalSize<u32>) {
        self.config.width = size.width;
        self.config.height = size.height;
        self.surface.configure(device, &self.config);
        self.depth = depth(device, size);
    }
}

pub fn depth(device: &wgpu::Device, size: PhysicalSize<u32>) -> wgpu::Texture {
    device.create_texture(&wgpu::TextureDescriptor {
        label: Some("viewer depth"),
        size: wgpu::Extent3d {
            width: size.width,
            height: size.height,
            depth_or_array_layers: 1,
        },
        mip_level_count: 1,
        sample_count: 1,
        dimension: wgpu::TextureDimension::D2,
        format: engine::DEPTH,
        usage: wgpu::TextureUsages::RENDER_ATTACHMENT,
        view_formats: &[],
    })
}
