//! Running a variant's hoist compute shader: the material-rate values,
//! evaluated once per distinct parameter values.

use wgpu::util::DeviceExt;

use super::Materials;
use crate::{RuntimeError, VariantKey};

impl Materials {
    /// The hoisted values of a variant for these parameter bytes: a
    /// uniform buffer, evaluated by the variant's compute shader on first
    /// use and reused until the parameters change.
    pub fn hoisted_buffer(
        &mut self,
        key: VariantKey,
        params: &[u8],
    ) -> Result<Option<wgpu::Buffer>, RuntimeError> {
        let Some(variant) = self.cache.peek(&key) else {
            return Ok(None);
        };
        let Some((pipeline, size)) = variant.hoist.as_ref() else {
            return Ok(None);
        };
        // Without parameters the hoist shader binds only its output.
        let has_params = variant.shape.params();
        if let Some(b) = self.hoisted.get(key, params) {
            return Ok(Some(b));
        }
        let device = &self.gpu.device;
        let size = (*size).max(16) as u64;
        let result = self.gpu.scoped(|| {
            let params_buf = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some("hoist params"),
                contents: params,
                usage: wgpu::BufferUsages::UNIFORM,
            });
            let storage = device.create_buffer(&wgpu::BufferDescriptor {
                label: Some("hoisted (storage)"),
                size,
                usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC,
                mapped_at_creation: false,
            });
            let uniform = device.create_buffer(&wgpu::BufferDescriptor {
                label: Some("hoisted"),
                size,
                usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
                mapped_at_creation: false,
            });
            let params = has_params.then_some(&params_buf);
            let bg = super::prime::hoist_group(device, pipeline, params, &storage);
            let mut encoder = device.create_command_encoder(&Default::default());
            {
                let mut pass = encoder.begin_compute_pass(&Default::default());
                pass.set_pipeline(pipeline);
                pass.set_bind_group(0, &bg, &[]);
                pass.dispatch_workgroups(1, 1, 1);
            }
            encoder.copy_buffer_to_buffer(&storage, 0, &uniform, 0, size);
            self.gpu.queue.submit([encoder.finish()]);
            uniform
        });
        let uniform = result.map_err(|message| RuntimeError::Wgpu {
            during: "evaluating hoisted material values",
            material: variant.material.clone(),
            variant: variant.description.clone(),
            message: message.to_string(),
        })?;
        self.cache.stats_mut().hoist_evaluations += 1;
        self.hoisted.insert(key, params, uniform.clone());
        Ok(Some(uniform))
    }
}
