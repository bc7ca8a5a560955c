//! Texture parameters on the device: an image uploaded in its colour
//! space's format (`Rgba8UnormSrgb` decodes on sampling, `Rgba8Unorm` is
//! data), with its mip chain where a filter reads one, and a sampler per
//! `Sampling`. A variant binds them where its `textures` say.

use glaze_material::{Address, ColorSpace, Filter, Sampling};
use glaze_texture::Texels;

use crate::{Gpu, Limit, RuntimeError};

/// One uploaded texture.
pub struct GpuTexture {
    pub texture: wgpu::Texture,
    pub view: wgpu::TextureView,
    /// Bytes of every level.
    pub bytes: u64,
}

/// The format of a texture in `space`.
pub fn texture_format(space: ColorSpace) -> wgpu::TextureFormat {
    match space {
        ColorSpace::Srgb => wgpu::TextureFormat::Rgba8UnormSrgb,
        ColorSpace::Linear => wgpu::TextureFormat::Rgba8Unorm,
    }
}

/// Uploads `texels` (and, with `mips`, its chain: `glaze_texture::mip_chain`,
/// a 2×2 box in linear space, made on the CPU so the f64 reference reads
/// the very levels the GPU does). The size is checked against the device.
pub fn upload_texture(
    gpu: &Gpu,
    texels: &Texels,
    space: ColorSpace,
    mips: bool,
    label: &str,
) -> Result<GpuTexture, RuntimeError> {
    let max = gpu.limits.max_texture_dimension_2d;
    let side = texels.width.max(texels.height);
    if side > max {
        return Err(RuntimeError::Limit(Limit {
            what: format!(
                "the texture `{label}` ({} × {})",
                texels.width, texels.height
            ),
            needed: u64::from(side),
            name: "max_texture_dimension_2d",
            limit: u64::from(max),
        }));
    }
    let levels = if mips {
        glaze_texture::mip_chain(texels, space)
    } else {
        vec![texels.clone()]
    };
    let texture = gpu.device.create_texture(&wgpu::TextureDescriptor {
        label: Some(label),
        size: wgpu::Extent3d {
            width: texels.width,
            height: texels.height,
            depth_or_array_layers: 1,
        },
        mip_level_count: levels.len() as u32,
        sample_count: 1,
        dimension: wgpu::TextureDimension::D2,
        format: texture_format(space),
        usage: wgpu::TextureUsages::TEXTURE_BINDING | wgpu::TextureUsages::COPY_DST,
        view_formats: &[],
    });
    let mut bytes = 0;
    for (i, level) in levels.iter().enumerate() {
        let data: &[u8] = bytemuck::cast_slice(&level.rgba);
        bytes += data.len() as u64;
        gpu.queue.write_texture(
            wgpu::TexelCopyTextureInfo {
                texture: &texture,
                mip_level: i as u32,
                origin: wgpu::Origin3d::ZERO,
                aspect: wgpu::TextureAspect::All,
            },
            data,
            wgpu::TexelCopyBufferLayout {
                offset: 0,
                bytes_per_row: Some(4 * level.width),
                rows_per_image: Some(level.height),
            },
            wgpu::Extent3d {
                width: level.width,
                height: level.height,
                depth_or_array_layers: 1,
            },
        );
    }
    let view = texture.create_view(&wgpu::TextureViewDescriptor::default());
    Ok(GpuTexture {
        texture,
        view,
        bytes,
    })
}

/// The sampler of `s`. `nearest` and `bilinear` read level 0 only (their
/// LOD is clamped to 0: no minification filter, the textbook's aliasing
/// case), `trilinear` blends two levels, `anisotropic` adds up to
/// `anisotropy` taps along the footprint (WebGPU requires linear filters
/// with it).
pub fn create_sampler(gpu: &Gpu, s: Sampling) -> wgpu::Sampler {
    let address = match s.address {
        Address::Repeat => wgpu::AddressMode::Repeat,
        Address::Clamp => wgpu::AddressMode::ClampToEdge,
        Address::Mirror => wgpu::AddressMode::MirrorRepeat,
    };
    let (texel, mip, lod_max) = match s.filter {
        Filter::Nearest => (
            wgpu::FilterMode::Nearest,
            wgpu::MipmapFilterMode::Nearest,
            0.0,
        ),
        Filter::Bilinear => (
            wgpu::FilterMode::Linear,
            wgpu::MipmapFilterMode::Nearest,
            0.0,
        ),
        Filter::Trilinear | Filter::Anisotropic => (
            wgpu::FilterMode::Linear,
            wgpu::MipmapFilterMode::Linear,
            32.0,
        ),
    };
    gpu.device.create_sampler(&wgpu::SamplerDescriptor {
        label: Some("glaze texture"),
        address_mode_u: address,
        address_mode_v: address,
        address_mode_w: address,
        mag_filter: texel,
        min_filter: texel,
        mipmap_filter: mip,
        lod_min_clamp: 0.0,
        lod_max_clamp: lod_max,
        compare: None,
        anisotropy_clamp: if s.filter == Filter::Anisotropic {
            u16::from(s.anisotropy.max(1))
        } else {
            1
        },
        border_color: None,
    })
}
