//! Reading a frame back: the colour target copied to a buffer and mapped,
//! and the render pass's timestamps where the device offers them.

use crate::{Gpu, RenderError};

/// A query set of timestamps around the frame's passes (two per pass),
/// and where they land.
pub(super) struct Timestamps {
    set: wgpu::QuerySet,
    resolve: wgpu::Buffer,
    read: wgpu::Buffer,
}

impl Timestamps {
    /// Room for `passes` passes (at most 64 sample frames and their
    /// accumulation passes, the resolve and the encode pass: far inside
    /// wgpu's 4096 queries a set).
    pub fn new(device: &wgpu::Device, passes: u32) -> Option<Self> {
        device
            .features()
            .contains(wgpu::Features::TIMESTAMP_QUERY)
            .then(|| Self {
                set: device.create_query_set(&wgpu::QuerySetDescriptor {
                    label: Some("frame timestamps"),
                    ty: wgpu::QueryType::Timestamp,
                    count: 2 * passes,
                }),
                resolve: device.create_buffer(&wgpu::BufferDescriptor {
                    label: Some("timestamps"),
                    size: 16 * passes as u64,
                    usage: wgpu::BufferUsages::QUERY_RESOLVE | wgpu::BufferUsages::COPY_SRC,
                    mapped_at_creation: false,
                }),
                read: device.create_buffer(&wgpu::BufferDescriptor {
                    label: Some("timestamps readback"),
                    size: 16 * passes as u64,
                    usage: wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::MAP_READ,
                    mapped_at_creation: false,
                }),
            })
    }

    /// The writes around pass `i`, in recording order.
    pub fn writes(&self, i: u32) -> wgpu::RenderPassTimestampWrites<'_> {
        wgpu::RenderPassTimestampWrites {
            query_set: &self.set,
            beginning_of_pass_write_index: Some(2 * i),
            end_of_pass_write_index: Some(2 * i + 1),
        }
    }

    pub fn resolve(&self, encoder: &mut wgpu::CommandEncoder, passes: u32) {
        encoder.resolve_query_set(&self.set, 0..2 * passes, &self.resolve, 0);
        encoder.copy_buffer_to_buffer(&self.resolve, 0, &self.read, 0, 16 * passes as u64);
    }
}

/// A target's texels, on their way to the CPU.
pub(super) struct Readback {
    buffer: wgpu::Buffer,
    row: u32,
    texel: u32,
    width: u32,
    height: u32,
}

impl Readback {
    /// Records the copy of a target of `texel` bytes per texel.
    pub fn record(
        device: &wgpu::Device,
        encoder: &mut wgpu::CommandEncoder,
        texture: &wgpu::Texture,
        width: u32,
        height: u32,
        texel: u32,
    ) -> Self {
        let row = (width * texel).div_ceil(256) * 256;
        let buffer = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("readback"),
            size: (row * height) as u64,
            usage: wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::MAP_READ,
            mapped_at_creation: false,
        });
        encoder.copy_texture_to_buffer(
            wgpu::TexelCopyTextureInfo {
                texture,
                mip_level: 0,
                origin: wgpu::Origin3d::ZERO,
                aspect: wgpu::TextureAspect::All,
            },
            wgpu::TexelCopyBufferInfo {
                buffer: &buffer,
                layout: wgpu::TexelCopyBufferLayout {
                    offset: 0,
                    bytes_per_row: Some(row),
                    rows_per_image: Some(height),
                },
            },
            wgpu::Extent3d {
                width,
                height,
                depth_or_array_layers: 1,
            },
        );
        Self {
            buffer,
            row,
            texel,
            width,
            height,
        }
    }

    /// Waits for the GPU and returns the texels, rows packed tightly, and
    /// each timed pass's time in nanoseconds where timestamps were written.
    pub fn finish(
        self,
        gpu: &Gpu,
        stamps: Option<(&Timestamps, u32)>,
    ) -> Result<(Vec<u8>, Vec<f64>), RenderError> {
        let fail =
            |during: &'static str| move |e: String| RenderError::Frame { during, message: e };
        let slice = self.buffer.slice(..);
        let (tx, rx) = std::sync::mpsc::channel();
        slice.map_async(wgpu::MapMode::Read, move |r| {
            let _ = tx.send(r);
        });
        let (stx, srx) = std::sync::mpsc::channel();
        if let Some((t, _)) = stamps {
            t.read.slice(..).map_async(wgpu::MapMode::Read, move |r| {
                let _ = stx.send(r);
            });
        }
        gpu.device
            .poll(wgpu::PollType::Wait {
                submission_index: None,
                timeout: None,
            })
            .map_err(|e| fail("waiting for the GPU")(e.to_string()))?;
        rx.recv()
            .map_err(|e| fail("reading back")(e.to_string()))?
            .map_err(|e| fail("reading back")(e.to_string()))?;
        let data = slice
            .get_mapped_range()
            .map_err(|e| fail("reading back")(e.to_string()))?;
        let line = (self.width * self.texel) as usize;
        let mut texels = Vec::with_capacity(line * self.height as usize);
        for y in 0..self.height as usize {
            let start = y * self.row as usize;
            texels.extend_from_slice(&data[start..start + line]);
        }
        drop(data);
        self.buffer.unmap();
        let mut pass_ns = Vec::new();
        if let Some((t, passes)) = stamps
            && let Ok(Ok(())) = srx.recv()
            && let Ok(view) = t.read.slice(..).get_mapped_range()
        {
            let ts: &[u64] = bytemuck::cast_slice(&view);
            let period = gpu.queue.get_timestamp_period() as f64;
            for i in 0..passes as usize {
                pass_ns.push(ts[2 * i + 1].saturating_sub(ts[2 * i]) as f64 * period);
            }
        }
        Ok((texels, pass_ns))
    }
}

/// Reads the first u32 of a mappable buffer (after the frame's submit).
pub(super) fn read_u32(gpu: &Gpu, buffer: &wgpu::Buffer) -> Result<u32, RenderError> {
    let fail = |e: String| RenderError::Frame {
        during: "reading back a counter",
        message: e,
    };
    let slice = buffer.slice(..);
    let (tx, rx) = std::sync::mpsc::channel();
    slice.map_async(wgpu::MapMode::Read, move |r| {
        let _ = tx.send(r);
    });
    gpu.device
        .poll(wgpu::PollType::Wait {
            submission_index: None,
            timeout: None,
        })
        .map_err(|e| fail(e.to_string()))?;
    rx.recv()
        .map_err(|e| fail(e.to_string()))?
        .map_err(|e| fail(e.to_string()))?;
    let v = {
        let data = slice.get_mapped_range().map_err(|e| fail(e.to_string()))?;
        u32::from_le_bytes([data[0], data[1], data[2], data[3]])
    };
    buffer.unmap();
    Ok(v)
}
