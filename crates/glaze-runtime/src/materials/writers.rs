//! The bytes of what a variant reads, laid out as naga gave them: the
//! material parameters (`MaterialParams`), each light kind's buffer, and
//! glaze's fixed `Frame` and `Object` uniforms. The renderer fills its
//! buffers with these writers, and so can an engine.

use glaze_compile::LightLayout;
use glaze_diag::suggestion;
use glaze_material::Material;

use super::{EmbedError, GpuVariant, RuntimeBinding};

/// `Frame { view_proj, eye, encode, pass }`: every variant's `Frame` is a
/// prefix of these bytes (group 0, binding 0).
pub const FRAME_SIZE: usize = 112;
/// `Object { model, normal_matrix, seed }` (group 2, binding 0).
pub const OBJECT_SIZE: usize = 144;
/// Every variant's vertex buffer: position and normal, `vec3<f32>` each.
pub const VERTEX_STRIDE: u64 = 24;
pub const VERTEX_ATTRIBUTES: [wgpu::VertexAttribute; 2] =
    wgpu::vertex_attr_array![0 => Float32x3, 1 => Float32x3];
/// The surface attributes a variant reads (`GpuVariant::shape`), as
/// vertex buffer slot 2's attributes: `uv` (`Float32x2`, offset 0,
/// location 10) and `tangent` (`Float32x4`, offset 8, location 11) of a
/// 24-byte vertex. Empty: the variant binds no slot 2.
pub fn surface_attributes(a: glaze_graph::SurfaceAttributes) -> Vec<wgpu::VertexAttribute> {
    use glaze_graph::SurfaceAttributes as S;
    let mut v = Vec::new();
    if a.uv {
        v.push(wgpu::VertexAttribute {
            format: wgpu::VertexFormat::Float32x2,
            offset: 0,
            shader_location: S::UV_LOCATION,
        });
    }
    if a.tangent {
        v.push(wgpu::VertexAttribute {
            format: wgpu::VertexFormat::Float32x4,
            offset: S::TANGENT_OFFSET,
            shader_location: S::TANGENT_LOCATION,
        });
    }
    v
}

/// Every variant's instance buffer (vertex buffer slot 1, stepped per
/// instance): each object's `model` then `normal_matrix`, column major —
/// `ObjectUniform::instance_bytes`, the first 128 bytes of its `Object`.
pub const INSTANCE_STRIDE: u64 = 128;
pub const INSTANCE_ATTRIBUTES: [wgpu::VertexAttribute; 8] = wgpu::vertex_attr_array![
    2 => Float32x4, 3 => Float32x4, 4 => Float32x4, 5 => Float32x4,
    6 => Float32x4, 7 => Float32x4, 8 => Float32x4, 9 => Float32x4
];

/// Writes f64 values as the f32 components a shader reads.
fn put(buf: &mut [u8], offset: u32, values: &[f64]) {
    for (i, v) in values.iter().enumerate() {
        let at = offset as usize + 4 * i;
        buf[at..at + 4].copy_from_slice(&(*v as f32).to_le_bytes());
    }
}

fn put_f32(buf: &mut [u8], offset: usize, values: &[f32]) {
    buf[offset..offset + 4 * values.len()].copy_from_slice(bytemuck::cast_slice(values));
}

/// The frame uniform: the camera's clip-from-world matrix (column major,
/// WebGPU's clip space), the eye, the display encoding's parameters (read
/// by encoded-workflow variants only) and the sampling pass's values.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct FrameUniform {
    pub view_proj: [f32; 16],
    pub eye: [f32; 3],
    pub encode: [f32; 4],
    pub pass: [u32; 4],
}

impl FrameUniform {
    pub fn new(view_proj: [f32; 16], eye: [f32; 3]) -> Self {
        Self {
            view_proj,
            eye,
            ..Default::default()
        }
    }

    pub fn bytes(&self) -> [u8; FRAME_SIZE] {
        let mut out = [0u8; FRAME_SIZE];
        put_f32(&mut out, 0, &self.view_proj);
        put_f32(&mut out, 64, &self.eye);
        put_f32(&mut out, 80, &self.encode);
        out[96..112].copy_from_slice(bytemuck::cast_slice(&self.pass));
        out
    }
}

/// The object uniform: the world-from-object matrix, the matrix normals
/// are transformed by (the inverse transpose), and the object's seed and
/// draw index (read by stochastic transparency and fragment lists).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ObjectUniform {
    pub model: [f32; 16],
    pub normal_matrix: [f32; 16],
    pub seed: u32,
    pub draw: u32,
    /// The alpha test's threshold (the cutout form; 0 keeps everything).
    pub cutoff: f32,
}

impl ObjectUniform {
    /// An object at `model` (column major), its normal matrix computed.
    pub fn new(model: [f32; 16]) -> Self {
        let m = glam::DMat4::from_cols_array(&model.map(f64::from));
        Self::from_dmat4(m, 0, 0)
    }

    /// An object at `m`, with the stochastic form's seed and its draw
    /// index (read by fragments of the stochastic and list forms).
    pub fn from_dmat4(m: glam::DMat4, seed: u32, draw: u32) -> Self {
        Self {
            model: m.as_mat4().to_cols_array(),
            normal_matrix: m.inverse().transpose().as_mat4().to_cols_array(),
            seed,
            draw,
            cutoff: 0.0,
        }
    }

    /// The same with an alpha cutoff (read by the cutout form).
    pub fn with_cutoff(self, cutoff: f32) -> Self {
        Self { cutoff, ..self }
    }

    pub fn bytes(&self) -> [u8; OBJECT_SIZE] {
        let mut out = [0u8; OBJECT_SIZE];
        put_f32(&mut out, 0, &self.model);
        put_f32(&mut out, 64, &self.normal_matrix);
        out[128..144].copy_from_slice(bytemuck::cast_slice(&[
            self.seed,
            self.draw,
            self.cutoff.to_bits(),
            0,
        ]));
        out
    }

    /// The object's entry of the instance buffer.
    pub fn instance_bytes(&self) -> [u8; INSTANCE_STRIDE as usize] {
        let mut out = [0u8; INSTANCE_STRIDE as usize];
        out.copy_from_slice(&self.bytes()[..INSTANCE_STRIDE as usize]);
        out
    }
}

/// A variant's `MaterialParams` bytes (group 1, binding 0), starting at
/// the material's defaults; set by name, checked against the material's
/// declaration (its components and range).
#[derive(Clone, Debug)]
pub struct ParamsWriter {
    material: String,
    layout: Vec<(String, u32, u32)>,
    bytes: Vec<u8>,
    /// `(name, components, min, max)` of every parameter the material
    /// declares, in name order: a parameter this variant does not read is
    /// still the material's, and setting it is no mistake.
    declared: Vec<(String, usize, Option<f64>, Option<f64>)>,
}

/// A variant's `MaterialParams` bytes: each member's value from
/// `value(name)` where it gives one (unchecked: values a scene already
/// checked), else the material's default. One allocation (the renderer
/// calls it per object per frame); [`ParamsWriter`] checks each value.
pub fn param_bytes<'a>(
    v: &GpuVariant,
    m: &'a Material,
    value: impl Fn(&str) -> Option<&'a [f64]>,
) -> Vec<u8> {
    let mut bytes = vec![0u8; v.params_size.max(16) as usize];
    for (name, offset, _) in &v.params {
        let given = value(name).or_else(|| m.params.get(name).map(|p| p.default.as_slice()));
        if let Some(values) = given {
            put(&mut bytes, *offset, values);
        }
    }
    bytes
}

/// An ubershader's feature values (one value index per axis) into its
/// `MaterialParams` bytes, where its dynamic axes read them; nothing for
/// another variant.
pub fn put_features(v: &GpuVariant, bytes: &mut [u8], features: &[usize]) {
    let Some((_, offset, size)) = v
        .params
        .iter()
        .find(|(n, ..)| n == glaze_graph::FEATURES_MEMBER)
    else {
        return;
    };
    let values = glaze_graph::features_bytes(features);
    let (at, n) = (*offset as usize, (*size as usize).min(values.len()));
    if let Some(dst) = bytes.get_mut(at..at + n) {
        dst.copy_from_slice(&values[..n]);
    }
}

impl ParamsWriter {
    /// An ubershader's feature values into the bytes (`put_features`).
    pub(crate) fn put_features(&mut self, v: &GpuVariant, features: &[usize]) {
        put_features(v, &mut self.bytes, features);
    }

    pub(crate) fn new(v: &GpuVariant, m: &Material) -> Self {
        Self {
            material: m.name.clone(),
            layout: v.params.clone(),
            bytes: param_bytes(v, m, |_| None),
            declared: m
                .params
                .values()
                .map(|p| (p.name.clone(), p.default.len(), p.min, p.max))
                .collect(),
        }
    }

    /// Sets parameter `name` (every component), checked against the
    /// material's declaration.
    pub fn set(&mut self, name: &str, values: &[f32]) -> Result<(), EmbedError> {
        let Some((_, n, min, max)) = self.declared.iter().find(|(d, ..)| d == name) else {
            return Err(EmbedError::UnknownParam {
                material: self.material.clone(),
                name: name.to_string(),
                help: suggestion(name, self.declared.iter().map(|d| d.0.as_str())),
            });
        };
        let bad = values.iter().copied().find(|v| {
            !v.is_finite()
                || min.is_some_and(|m| f64::from(*v) < m)
                || max.is_some_and(|m| f64::from(*v) > m)
        });
        if values.len() != *n || bad.is_some() {
            return Err(EmbedError::ParamValue {
                material: self.material.clone(),
                name: name.to_string(),
                message: match bad {
                    _ if values.len() != *n => {
                        format!("it has {n} components, {} given", values.len())
                    }
                    Some(v) if !v.is_finite() => format!("{v} is not a finite number"),
                    Some(v) => match (min, max) {
                        (Some(lo), Some(hi)) => format!("{v} is outside its range {lo}..={hi}"),
                        (Some(lo), None) => format!("{v} is below its minimum {lo}"),
                        (None, Some(hi)) => format!("{v} is above its maximum {hi}"),
                        (None, None) => unreachable!("a finite value without bounds passes"),
                    },
                    None => unreachable!("checked above"),
                },
            });
        }
        if let Some((_, offset, _)) = self.layout.iter().find(|(d, _, _)| d == name) {
            put_f32(&mut self.bytes, *offset as usize, values);
        }
        Ok(())
    }

    pub fn bytes(&self) -> &[u8] {
        &self.bytes
    }

    /// Whether these bytes are laid out as `v` reads them: the same
    /// material, the same members at the same offsets (any variant of the
    /// material that reads the same parameters).
    pub fn fits(&self, v: &GpuVariant) -> bool {
        self.material == v.material && self.layout == v.params
    }

    /// The material these bytes are for.
    pub fn material(&self) -> &str {
        &self.material
    }
}

/// One light kind's buffer of a variant (group 0, at `binding`): the
/// lights of each configuration it binds, in the binding's order, laid
/// out by the struct layout naga gave; a dynamic variant's buffer starts
/// with one count per configuration.
#[derive(Clone, Debug, PartialEq)]
pub struct LightBlock {
    pub binding: u32,
    /// A storage buffer (dynamic counts), else a uniform.
    pub storage: bool,
    pub kind: String,
    layout: LightLayout,
    /// Configuration slots, and the lights of each.
    slots: Vec<usize>,
    counts: Vec<u32>,
    lights_offset: u32,
    bytes: Vec<u8>,
}

impl LightBlock {
    /// The buffer of binding `b` with `count(slot)` lights per
    /// configuration: for a dynamic binding, as many lights as the frame
    /// has (`Materials::lights` sizes a handle's blocks by its key's exact
    /// counts). Every light starts at the scene format's defaults
    /// (`glaze_template::LIGHT_FIELD_DEFAULTS`: white, r0 = 1), every
    /// other field zero — set the position, direction, ... it needs.
    pub fn new(b: &RuntimeBinding, layout: &LightLayout, count: impl Fn(usize) -> u32) -> Self {
        let counts: Vec<u32> = b.slots.iter().map(|&s| count(s)).collect();
        let lights: u64 = counts.iter().map(|&c| u64::from(c)).sum();
        let start = if b.dynamic { b.lights_offset } else { 0 };
        // A dynamic block holds room for one light even with none: the
        // shader's runtime array needs one element's bytes
        // (`LightSlot::min_size`, the layout's `min_binding_size`).
        let room = if b.dynamic { lights.max(1) } else { lights };
        let size = (u64::from(start) + u64::from(layout.stride) * room).max(16);
        let mut bytes = vec![0u8; size as usize];
        if b.dynamic {
            for (j, n) in counts.iter().enumerate() {
                bytes[4 * j..4 * j + 4].copy_from_slice(&n.to_le_bytes());
            }
        }
        let mut block = Self {
            binding: b.binding,
            storage: b.dynamic,
            kind: layout.kind.clone(),
            layout: layout.clone(),
            slots: b.slots.clone(),
            counts,
            lights_offset: start,
            bytes,
        };
        for i in 0..block.len() {
            for (field, value) in glaze_template::LIGHT_FIELD_DEFAULTS {
                block.put(i, field, value);
            }
        }
        block
    }

    /// How its buffer is bound: `STORAGE` for a dynamic block, else
    /// `UNIFORM` (add `COPY_DST` to rewrite it).
    pub fn usage(&self) -> wgpu::BufferUsages {
        if self.storage {
            wgpu::BufferUsages::STORAGE
        } else {
            wgpu::BufferUsages::UNIFORM
        }
    }

    /// The configuration slots this buffer holds lights of.
    pub fn slots(&self) -> &[usize] {
        &self.slots
    }

    /// How many lights the buffer holds in all.
    pub fn len(&self) -> u32 {
        self.counts.iter().sum()
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The index in the array of light `i` of configuration `slot`.
    pub fn index(&self, slot: usize, i: u32) -> Option<u32> {
        let j = self.slots.iter().position(|&s| s == slot)?;
        (i < self.counts[j]).then(|| self.counts[..j].iter().sum::<u32>() + i)
    }

    /// Writes field `field` of the light at array index `index` (f64 in,
    /// as a scene's checked values are); a field the struct lacks is
    /// ignored — a scene sets every field of its light kind, and a variant
    /// keeps only those it reads. [`LightBlock::set`] checks instead.
    pub fn put(&mut self, index: u32, field: &str, values: &[f64]) {
        if let Some((_, offset, _)) = self.layout.fields.iter().find(|(f, _, _)| f == field) {
            let at = self.lights_offset + self.layout.stride * index + offset;
            put(&mut self.bytes, at, values);
        }
    }

    /// Sets field `field` of the light at array index `index` (see
    /// [`LightBlock::index`]), checked against the struct naga laid out.
    pub fn set(&mut self, index: u32, field: &str, values: &[f32]) -> Result<(), EmbedError> {
        let Some((_, offset, n)) = self.layout.fields.iter().find(|(f, _, _)| f == field) else {
            return Err(EmbedError::UnknownLightField {
                kind: self.kind.clone(),
                field: field.to_string(),
                help: suggestion(field, self.layout.fields.iter().map(|f| f.0.as_str())),
            });
        };
        if index >= self.len() || values.len() != *n as usize {
            return Err(EmbedError::LightValue {
                kind: self.kind.clone(),
                field: field.to_string(),
                message: if index >= self.len() {
                    format!("light {index} of {} lights", self.len())
                } else {
                    format!("it has {n} components, {} given", values.len())
                },
            });
        }
        let at = self.lights_offset + self.layout.stride * index + offset;
        put_f32(&mut self.bytes, at as usize, values);
        Ok(())
    }

    pub fn bytes(&self) -> &[u8] {
        &self.bytes
    }
}
