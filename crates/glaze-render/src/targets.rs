//! A frame's render targets, each recorded with its size, so that a frame
//! reports exactly the memory it allocated (docs/antialiasing.md prices
//! it) and a scene without antialiasing can be shown to allocate what it
//! always did.

/// One texture a frame allocated.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct TargetRecord {
    pub name: &'static str,
    pub width: u32,
    pub height: u32,
    pub layers: u32,
    pub samples: u32,
    /// `None` for a buffer (per-pixel fragment lists).
    pub format: Option<wgpu::TextureFormat>,
    pub bytes: u64,
}

impl std::fmt::Display for TargetRecord {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let Some(format) = self.format else {
            return write!(
                f,
                "{} buffer ({} KiB)",
                self.name,
                self.bytes.div_ceil(1024)
            );
        };
        write!(f, "{} {}x{}", self.name, self.width, self.height)?;
        if self.layers > 1 {
            write!(f, "x{} layers", self.layers)?;
        }
        if self.samples > 1 {
            write!(f, " {}x MSAA", self.samples)?;
        }
        write!(f, " {format:?} ({} KiB)", self.bytes.div_ceil(1024))
    }
}

fn texel_bytes(format: wgpu::TextureFormat) -> u64 {
    format.block_copy_size(None).map_or(4, u64::from)
}

/// The textures of one frame.
#[derive(Default)]
pub(super) struct Targets {
    pub records: Vec<TargetRecord>,
}

/// What a target is for.
pub(super) struct TargetDesc {
    pub name: &'static str,
    pub width: u32,
    pub height: u32,
    pub layers: u32,
    pub samples: u32,
    pub format: wgpu::TextureFormat,
    pub usage: wgpu::TextureUsages,
}

impl Targets {
    pub fn create(&mut self, device: &wgpu::Device, d: TargetDesc) -> wgpu::Texture {
        let bytes = d.width as u64
            * d.height as u64
            * d.layers as u64
            * d.samples as u64
            * texel_bytes(d.format);
        self.records.push(TargetRecord {
            name: d.name,
            width: d.width,
            height: d.height,
            layers: d.layers,
            samples: d.samples,
            format: Some(d.format),
            bytes,
        });
        device.create_texture(&wgpu::TextureDescriptor {
            label: Some(d.name),
            size: wgpu::Extent3d {
                width: d.width,
                height: d.height,
                depth_or_array_layers: d.layers,
            },
            mip_level_count: 1,
            sample_count: d.samples,
            dimension: wgpu::TextureDimension::D2,
            format: d.format,
            usage: d.usage,
            view_formats: &[],
        })
    }
}

impl Targets {
    /// Records a buffer a frame allocated.
    pub fn buffer(&mut self, name: &'static str, bytes: u64) {
        self.records.push(TargetRecord {
            name,
            width: 0,
            height: 0,
            layers: 0,
            samples: 0,
            format: None,
            bytes,
        });
    }
}

/// A view of one layer of an array texture, as a plain 2D target.
pub(super) fn layer_view(texture: &wgpu::Texture, layer: u32) -> wgpu::TextureView {
    texture.create_view(&wgpu::TextureViewDescriptor {
        label: Some("frame layer"),
        dimension: Some(wgpu::TextureViewDimension::D2),
        base_array_layer: layer,
        array_layer_count: Some(1),
        ..Default::default()
    })
}
