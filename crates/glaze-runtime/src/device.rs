//! A headless wgpu device: Vulkan preferred, GL as the fallback.

use std::fmt;
use std::sync::{Arc, Mutex};

use crate::RuntimeError;

/// What a [`Gpu::scoped`] call caught, in wgpu's words.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum ScopeError {
    /// The device could not allocate something `f` made.
    #[error("{0}")]
    OutOfMemory(String),
    /// A validation error (or an uncaptured one reported meanwhile).
    #[error("{0}")]
    Validation(String),
}

impl ScopeError {
    pub fn is_out_of_memory(&self) -> bool {
        matches!(self, Self::OutOfMemory(_))
    }
}

impl From<ScopeError> for String {
    fn from(e: ScopeError) -> Self {
        e.to_string()
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Backend {
    Vulkan,
    Gl,
}

impl Backend {
    pub fn parse(s: &str) -> Result<Self, RuntimeError> {
        match s.to_ascii_lowercase().as_str() {
            "vulkan" | "vk" => Ok(Self::Vulkan),
            "gl" | "gles" | "opengl" => Ok(Self::Gl),
            other => Err(RuntimeError::UnknownBackend(other.into())),
        }
    }

    fn wgpu(self) -> wgpu::Backends {
        match self {
            Self::Vulkan => wgpu::Backends::VULKAN,
            Self::Gl => wgpu::Backends::GL,
        }
    }

    /// What to install when this backend has no adapter.
    fn help(self) -> &'static str {
        match self {
            Self::Vulkan => {
                "install a Vulkan driver; without a GPU, Mesa's lavapipe: `apt-get install -y mesa-vulkan-drivers libvulkan1`"
            }
            Self::Gl => {
                "install an OpenGL ES / EGL driver; without a GPU, Mesa's llvmpipe: `apt-get install -y libegl1 libgles2 libegl-mesa0`"
            }
        }
    }
}

impl fmt::Display for Backend {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Self::Vulkan => "vulkan",
            Self::Gl => "gl",
        })
    }
}

/// A device and its queue, with no window. A clone shares the device (the
/// fallback workers make variants on it).
#[derive(Clone)]
pub struct Gpu {
    pub device: wgpu::Device,
    pub queue: wgpu::Queue,
    pub backend: Backend,
    pub adapter: wgpu::AdapterInfo,
    pub limits: wgpu::Limits,
    /// Whether `Rgba32Float` can be rendered to (not on wgpu's GL backend).
    pub float_target: bool,
    /// Sample counts above 1 at which glaze's multisampled colour target
    /// (and its depth) can be made on this adapter (lavapipe: 4).
    pub msaa_counts: Vec<u32>,
    /// Where multisampled textures cannot be bound to a shader (wgpu's GL
    /// backend, gfx-rs/wgpu#6084): MSAA renders into an `Rgba16Float`
    /// renderbuffer that the hardware resolves, instead of glaze's f32
    /// target resolved by its own pass.
    pub msaa_hardware_resolve: bool,
    /// The float format blended surfaces are composited in: glaze's
    /// `Rgba32Float` where it blends (`FLOAT32_BLENDABLE`), else
    /// `Rgba16Float` (wgpu's GL).
    pub blend_format: wgpu::TextureFormat,
    /// Fragment shaders may write storage buffers (per-pixel lists).
    pub fragment_storage: bool,
    /// Float formats of transparency targets that render and blend here.
    renderable: Vec<wgpu::TextureFormat>,
    /// Set by the device-lost and uncaptured-error callbacks: errors that
    /// no scope caught are reported by the next call, never dropped.
    trouble: Arc<Mutex<Option<String>>>,
    /// The disk pipeline cache, once `use_pipeline_cache` found one.
    pub(crate) pipeline_cache: Option<crate::pipeline_cache::DiskCache>,
}

impl Gpu {
    /// Opens a device: `backend` if given, else `GLAZE_BACKEND` if set,
    /// else Vulkan and then GL.
    pub fn new(backend: Option<Backend>) -> Result<Self, RuntimeError> {
        let chosen = match backend {
            Some(b) => Some(b),
            None => match std::env::var("GLAZE_BACKEND") {
                Ok(s) if !s.is_empty() => Some(Backend::parse(&s)?),
                _ => None,
            },
        };
        match chosen {
            Some(b) => Self::open(b),
            None => Self::open(Backend::Vulkan).or_else(|vk| {
                Self::open(Backend::Gl).map_err(|gl| RuntimeError::NoAdapter {
                    wanted: "Vulkan or GL".into(),
                    help: format!("tried Vulkan ({vk}) and GL ({gl})"),
                })
            }),
        }
    }

    fn open(backend: Backend) -> Result<Self, RuntimeError> {
        let mut desc = wgpu::InstanceDescriptor::new_without_display_handle();
        desc.backends = backend.wgpu();
        let instance = wgpu::Instance::new(desc);
        let adapter = pollster::block_on(instance.request_adapter(&wgpu::RequestAdapterOptions {
            power_preference: wgpu::PowerPreference::HighPerformance,
            force_fallback_adapter: false,
            compatible_surface: None,
            apply_limit_buckets: false,
        }))
        .map_err(|e| RuntimeError::NoAdapter {
            wanted: backend.to_string(),
            help: format!("{} ({e})", backend.help()),
        })?;
        let wanted = wgpu::Features::TIMESTAMP_QUERY
            | wgpu::Features::TEXTURE_ADAPTER_SPECIFIC_FORMAT_FEATURES
            | wgpu::Features::FLOAT32_BLENDABLE
            | wgpu::Features::PIPELINE_CACHE;
        let (device, queue) = pollster::block_on(adapter.request_device(&wgpu::DeviceDescriptor {
            label: Some("glaze"),
            // Timestamps, where offered, time each frame's passes.
            required_features: adapter.features() & wanted,
            required_limits: adapter.limits(),
            ..Default::default()
        }))
        .map_err(|e| RuntimeError::Device {
            adapter: adapter.get_info().name,
            message: e.to_string(),
        })?;
        let gpu = Self::from_device(&adapter, device, queue)?;
        // glaze's own device: errors no scope caught are reported by the
        // next call. (An engine's device keeps the engine's handlers.)
        let lost = gpu.trouble.clone();
        gpu.device.set_device_lost_callback(move |reason, message| {
            if let Ok(mut t) = lost.lock() {
                t.get_or_insert(format!("device lost ({reason:?}): {message}"));
            }
        });
        let uncaptured = gpu.trouble.clone();
        gpu.device
            .on_uncaptured_error(Arc::new(move |e: wgpu::Error| {
                if let Ok(mut t) = uncaptured.lock() {
                    t.get_or_insert(e.to_string());
                }
            }));
        Ok(gpu)
    }

    /// glaze on an engine's device: what it can do is read from the
    /// adapter and the features and limits the device was opened with
    /// (glaze asks for none; timestamps, MSAA of float targets, f32
    /// blending, fragment lists and the disk pipeline cache are used where
    /// the device has them). glaze's errors come back through error
    /// scopes; the device's lost and uncaptured-error callbacks stay the
    /// engine's.
    pub fn from_device(
        adapter: &wgpu::Adapter,
        device: wgpu::Device,
        queue: wgpu::Queue,
    ) -> Result<Self, RuntimeError> {
        let info = adapter.get_info();
        let backend = match info.backend {
            wgpu::Backend::Vulkan => Backend::Vulkan,
            wgpu::Backend::Gl => Backend::Gl,
            other => {
                return Err(RuntimeError::Device {
                    adapter: info.name.clone(),
                    message: format!("glaze's runtime is built for Vulkan and GL, not {other:?}"),
                });
            }
        };
        let features = device.features();
        let limits = device.limits();
        let float_target = adapter
            .get_texture_format_features(wgpu::TextureFormat::Rgba32Float)
            .allowed_usages
            .contains(wgpu::TextureUsages::RENDER_ATTACHMENT);
        // Multisampling f32 targets is beyond WebGPU's baseline: it needs
        // the adapter's own format features, where it offers them.
        let specific = features.contains(wgpu::Features::TEXTURE_ADAPTER_SPECIFIC_FORMAT_FEATURES);
        let msaa_hardware_resolve = backend == Backend::Gl;
        let blend_format = if float_target && features.contains(wgpu::Features::FLOAT32_BLENDABLE) {
            wgpu::TextureFormat::Rgba32Float
        } else {
            wgpu::TextureFormat::Rgba16Float
        };
        let renderable = [
            wgpu::TextureFormat::Rgba16Float,
            wgpu::TextureFormat::Rgba32Float,
            wgpu::TextureFormat::R16Float,
            wgpu::TextureFormat::R32Float,
        ]
        .into_iter()
        .filter(|&f| {
            let ff = adapter.get_texture_format_features(f);
            ff.allowed_usages
                .contains(wgpu::TextureUsages::RENDER_ATTACHMENT)
                && ff
                    .flags
                    .contains(wgpu::TextureFormatFeatureFlags::BLENDABLE)
        })
        .collect();
        let fragment_storage = adapter
            .get_downlevel_capabilities()
            .flags
            .contains(wgpu::DownlevelFlags::FRAGMENT_WRITABLE_STORAGE);
        let color = if msaa_hardware_resolve {
            wgpu::TextureFormat::Rgba16Float
        } else if float_target {
            wgpu::TextureFormat::Rgba32Float
        } else {
            wgpu::TextureFormat::Rgba32Uint
        };
        let msaa_counts = if specific {
            let (c, d) = (
                adapter.get_texture_format_features(color).flags,
                adapter
                    .get_texture_format_features(wgpu::TextureFormat::Depth32Float)
                    .flags,
            );
            // llvmpipe's GL reports 2x but rasterises 4 samples (a 2x
            // frame matches the 4x positions, not the 2x ones): it is not
            // offered. (lavapipe reports 4 only.)
            let promoted = |n: u32| n == 2 && info.name.contains("llvmpipe");
            [2, 4, 8, 16]
                .into_iter()
                .filter(|&n| c.sample_count_supported(n) && d.sample_count_supported(n))
                .filter(|&n| !promoted(n))
                .collect()
        } else {
            Vec::new()
        };
        let trouble = Arc::new(Mutex::new(None));
        Ok(Self {
            device,
            queue,
            backend,
            adapter: info,
            limits,
            float_target,
            msaa_counts,
            msaa_hardware_resolve,
            blend_format,
            fragment_storage,
            renderable,
            trouble,
            pipeline_cache: None,
        })
    }

    /// Whether `format` can be rendered to and blended on this device.
    pub fn adapter_format_renderable(&self, format: wgpu::TextureFormat) -> bool {
        self.renderable.contains(&format)
    }

    /// The most loop iterations one shader invocation may run, where the
    /// driver stops loops: Mesa's llvmpipe and lavapipe end every loop of
    /// an invocation after 65,535 iterations in all (gallivm's loop
    /// limiter), silently. `None`: no such limit is known.
    pub fn loop_limit(&self) -> Option<u64> {
        self.adapter.name.contains("llvmpipe").then_some(65_535)
    }

    /// Runs `f` inside a validation and an out-of-memory error scope and
    /// returns what either caught. Out of memory comes first: a resource
    /// the device could not allocate is invalid, so every later use of it
    /// is a validation error that only repeats the cause.
    pub fn scoped<T>(&self, f: impl FnOnce() -> T) -> Result<T, ScopeError> {
        let oom = self.device.push_error_scope(wgpu::ErrorFilter::OutOfMemory);
        let validation = self.device.push_error_scope(wgpu::ErrorFilter::Validation);
        let value = f();
        let v = pollster::block_on(validation.pop());
        let o = pollster::block_on(oom.pop());
        let earlier = self.trouble.lock().ok().and_then(|mut t| t.take());
        match (o, v, earlier) {
            (Some(e), _, _) => Err(ScopeError::OutOfMemory(e.to_string())),
            (None, Some(e), _) => Err(ScopeError::Validation(e.to_string())),
            (None, None, Some(e)) => Err(ScopeError::Validation(e)),
            (None, None, None) => Ok(value),
        }
    }
}
