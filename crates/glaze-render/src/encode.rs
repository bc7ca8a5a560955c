//! The final pass of 8-bit output: the frame's linear colours through the
//! scene's display encoding into an `Rgba8Unorm` target (or
//! `Rgba8UnormSrgb`, whose hardware encodes), one pipeline per encoding
//! the scenes use.

use glaze_pass::{Source, encode_pass};

use super::fullscreen::{FullScreen, UNIFORM, buffer_entry, pipeline, texture_entry};
use crate::{Gpu, RenderError};

/// A compiled encode pass.
pub struct EncodePass {
    pass: FullScreen,
    pub format: wgpu::TextureFormat,
}

impl EncodePass {
    pub fn new(
        gpu: &Gpu,
        library: &glaze_template::Library,
        encoding: &str,
    ) -> Result<Self, RenderError> {
        let source = if gpu.float_target {
            Source::Float
        } else {
            Source::Bits
        };
        let fail = |during, message: String| RenderError::Pass {
            during,
            pass: format!("the {encoding} encode pass"),
            message,
        };
        let code = encode_pass(library, encoding, source)
            .map_err(|e| fail("generating the encode pass", e.to_string()))?;
        let format = if code.srgb_target {
            wgpu::TextureFormat::Rgba8UnormSrgb
        } else {
            wgpu::TextureFormat::Rgba8Unorm
        };
        let entries = [
            texture_entry(0, source, wgpu::TextureViewDimension::D2, false),
            buffer_entry(1, UNIFORM),
        ];
        let (pipeline, layout) = pipeline(gpu, encoding, &code.wgsl, &entries, format, None)
            .map_err(|m| fail("creating the encode pipeline", m))?;
        Ok(Self {
            pass: FullScreen { pipeline, layout },
            format,
        })
    }

    /// Records the pass from `source` into `target` with the encoding's
    /// parameters.
    pub fn record(
        &self,
        device: &wgpu::Device,
        encoder: &mut wgpu::CommandEncoder,
        source: &wgpu::TextureView,
        target: &wgpu::TextureView,
        params: &[f64],
        timestamps: Option<wgpu::RenderPassTimestampWrites<'_>>,
    ) {
        use wgpu::util::DeviceExt;
        let mut bytes = [0u8; 16];
        for (i, p) in params.iter().take(4).enumerate() {
            bytes[4 * i..4 * i + 4].copy_from_slice(&(*p as f32).to_le_bytes());
        }
        let uniform = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("encode params"),
            contents: &bytes,
            usage: wgpu::BufferUsages::UNIFORM,
        });
        self.pass.record(
            device,
            encoder,
            &[
                wgpu::BindGroupEntry {
                    binding: 0,
                    resource: wgpu::BindingResource::TextureView(source),
                },
                wgpu::BindGroupEntry {
                    binding: 1,
                    resource: uniform.as_entire_binding(),
                },
            ],
            target,
            false,
            timestamps,
        );
    }
}

impl super::Renderer {
    /// The 8-bit codes the GPU's encode pass gives linear `values`
    /// (through the red channel of a source texture like the frame's): the
    /// exhaustive measurement of an encoding's code error.
    pub fn encode_values(
        &mut self,
        encoding: &str,
        params: &[f64],
        values: &[f32],
    ) -> Result<Vec<u8>, RenderError> {
        use wgpu::util::DeviceExt;
        if !self.encoders.contains_key(encoding) {
            let pass = EncodePass::new(self.gpu(), &self.project().library, encoding)?;
            self.encoders.insert(encoding.to_string(), pass);
        }
        let pass = &self.encoders[encoding];
        let w = 256u32;
        let h = (values.len() as u32).div_ceil(w).max(1);
        let mut texels = vec![0u8; (w * h * 16) as usize];
        for (i, v) in values.iter().enumerate() {
            texels[16 * i..16 * i + 4].copy_from_slice(&v.to_bits().to_le_bytes());
        }
        let device = &self.gpu().device;
        let size = wgpu::Extent3d {
            width: w,
            height: h,
            depth_or_array_layers: 1,
        };
        let result = self.gpu().scoped(|| {
            let source = device.create_texture_with_data(
                &self.gpu().queue,
                &wgpu::TextureDescriptor {
                    label: Some("values"),
                    size,
                    mip_level_count: 1,
                    sample_count: 1,
                    dimension: wgpu::TextureDimension::D2,
                    format: if self.gpu().float_target {
                        super::FLOAT_FORMAT
                    } else {
                        super::BITS_FORMAT
                    },
                    usage: wgpu::TextureUsages::TEXTURE_BINDING | wgpu::TextureUsages::COPY_DST,
                    view_formats: &[],
                },
                wgpu::util::TextureDataOrder::LayerMajor,
                &texels,
            );
            let target = device.create_texture(&wgpu::TextureDescriptor {
                label: Some("codes"),
                size,
                mip_level_count: 1,
                sample_count: 1,
                dimension: wgpu::TextureDimension::D2,
                format: pass.format,
                usage: wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::COPY_SRC,
                view_formats: &[],
            });
            let mut encoder = device.create_command_encoder(&Default::default());
            pass.record(
                device,
                &mut encoder,
                &source.create_view(&Default::default()),
                &target.create_view(&Default::default()),
                params,
                None,
            );
            let readback = super::Readback::record(device, &mut encoder, &target, w, h, 4);
            self.gpu().queue.submit([encoder.finish()]);
            readback
        });
        let readback = result.map_err(|message| RenderError::Frame {
            during: "encoding values",
            message: message.to_string(),
        })?;
        let (codes, _) = readback.finish(self.gpu(), None)?;
        Ok(codes
            .chunks_exact(4)
            .take(values.len())
            .map(|c| c[0])
            .collect())
    }
}
