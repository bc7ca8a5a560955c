//! A variant's shader module, and its render pipeline for a target: the
//! one constructor both the renderer's states and an embedder's targets
//! go through.

use glaze_template::names::{BITS_ENTRY, FLOAT_ENTRY, FRAGMENT_ENTRY, VERTEX_ENTRY};

use super::layouts::Layouts;
use super::{FragmentTarget, TargetDesc};
use crate::{Gpu, RuntimeError};

/// A variant module's fragment entry points: the colour as it is, and
/// (on a device that cannot render float targets, for a variant writing
/// one `vec4<f32>` colour) its f32 bits for an `Rgba32Uint` target.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Entries {
    pub float: &'static str,
    pub bits: Option<&'static str>,
}

impl Entries {
    /// The variant's own fragment entry point, no bit-cast one.
    fn plain() -> Self {
        Self {
            float: FRAGMENT_ENTRY,
            bits: None,
        }
    }

    /// The entry point for a target, if the module has one.
    pub fn of(self, target: FragmentTarget) -> Option<&'static str> {
        match target {
            FragmentTarget::Float => Some(self.float),
            FragmentTarget::Bits => self.bits,
        }
    }
}

/// Turns a variant's fragment entry point into a plain function
/// (`glaze_fragment`) and adds, in naga's IR, an entry point that
/// bit-casts its colour for an `Rgba32Uint` target and one that returns it
/// as it is (for a half-float target); wgpu takes the edited IR as it is.
/// A variant whose fragment writes no single `vec4<f32>` colour at
/// location 0 (weighted accumulation, fragment lists) is left as it is
/// (`false`).
fn add_bits_entry(module: &mut naga::Module) -> bool {
    use naga::{
        Binding, EntryPoint, Expression, Function, FunctionResult, Scalar, ScalarKind, ShaderStage,
        Span, Statement, Type, TypeInner, VectorSize,
    };
    let Some(at) = module
        .entry_points
        .iter()
        .position(|e| e.stage == ShaderStage::Fragment && e.name == FRAGMENT_ENTRY)
    else {
        return false;
    };
    let colour = module.entry_points[at]
        .function
        .result
        .as_ref()
        .is_some_and(|r| {
            matches!(r.binding, Some(Binding::Location { location: 0, .. }))
                && module.types[r.ty].inner
                    == (TypeInner::Vector {
                        size: VectorSize::Quad,
                        scalar: Scalar::F32,
                    })
        });
    if !colour {
        return false;
    }
    let entry = module.entry_points.remove(at);
    let arguments = entry.function.arguments.clone();
    let result = entry.function.result.clone().expect("checked above");
    let mut plain = entry.function;
    plain.name = Some("glaze_fragment".into());
    for a in &mut plain.arguments {
        a.binding = None;
    }
    if let Some(r) = &mut plain.result {
        r.binding = None;
    }
    let fragment = module.functions.append(plain, Span::UNDEFINED);
    let uint4 = module.types.insert(
        Type {
            name: None,
            inner: TypeInner::Vector {
                size: VectorSize::Quad,
                scalar: Scalar::U32,
            },
        },
        Span::UNDEFINED,
    );
    for (name, bits) in [(BITS_ENTRY, true), (FLOAT_ENTRY, false)] {
        let mut f = Function {
            name: Some(name.into()),
            arguments: arguments.clone(),
            result: Some(FunctionResult {
                ty: if bits { uint4 } else { result.ty },
                binding: result.binding.clone(),
            }),
            ..Default::default()
        };
        let args = (0..arguments.len() as u32)
            .map(|i| {
                f.expressions
                    .append(Expression::FunctionArgument(i), Span::UNDEFINED)
            })
            .collect();
        let call = f
            .expressions
            .append(Expression::CallResult(fragment), Span::UNDEFINED);
        f.body.push(
            Statement::Call {
                function: fragment,
                arguments: args,
                result: Some(call),
            },
            Span::UNDEFINED,
        );
        let value = if bits {
            let start = f.expressions.len();
            let cast = f.expressions.append(
                Expression::As {
                    expr: call,
                    kind: ScalarKind::Uint,
                    convert: None,
                },
                Span::UNDEFINED,
            );
            f.body.push(
                Statement::Emit(f.expressions.range_from(start)),
                Span::UNDEFINED,
            );
            cast
        } else {
            call
        };
        f.body
            .push(Statement::Return { value: Some(value) }, Span::UNDEFINED);
        module.entry_points.push(EntryPoint {
            name: name.into(),
            stage: ShaderStage::Fragment,
            early_depth_test: entry.early_depth_test,
            workgroup_size: [0; 3],
            workgroup_size_overrides: None,
            function: f,
            mesh_info: None,
            task_payload: None,
            incoming_ray_payload: None,
        });
    }
    // wgpu validates the module fully when it makes the shader module.
    true
}

/// A variant's shader module, adapted to the device's target (a bits
/// entry point where float targets cannot be rendered to), and its
/// fragment entry points. With the IR the compiler validated (a miss),
/// wgpu gets the IR; a variant loaded from a build has only its text,
/// which naga parses here once where it must be adapted, and wgpu
/// otherwise.
pub(crate) fn module(
    gpu: &Gpu,
    material: &str,
    wgsl: &str,
    ir: Option<std::sync::Arc<naga::Module>>,
    describe: &str,
) -> Result<(wgpu::ShaderModule, Entries), RuntimeError> {
    let fail = |during, message| RuntimeError::Wgpu {
        during,
        material: material.into(),
        variant: describe.into(),
        message,
    };
    let (source, entries) = if gpu.float_target {
        let source = match ir {
            Some(m) => wgpu::ShaderSource::Naga(std::borrow::Cow::Owned(
                std::sync::Arc::unwrap_or_clone(m),
            )),
            None => wgpu::ShaderSource::Wgsl(wgsl.into()),
        };
        (source, Entries::plain())
    } else {
        let mut module = match ir {
            Some(m) => std::sync::Arc::unwrap_or_clone(m),
            None => naga::front::wgsl::parse_str(wgsl)
                .map_err(|e| fail("parsing the variant", e.emit_to_string(wgsl)))?,
        };
        let entries = if add_bits_entry(&mut module) {
            Entries {
                float: FLOAT_ENTRY,
                bits: Some(BITS_ENTRY),
            }
        } else {
            Entries::plain()
        };
        (
            wgpu::ShaderSource::Naga(std::borrow::Cow::Owned(module)),
            entries,
        )
    };
    let module = gpu
        .scoped(|| {
            gpu.device
                .create_shader_module(wgpu::ShaderModuleDescriptor {
                    label: Some(describe),
                    source,
                })
        })
        .map_err(|message| fail("creating the shader module", message.to_string()))?;
    Ok((module, entries))
}

/// The render pipeline of a variant's module for `target`, its fragment
/// stage entering where the target's `fragment` says.
pub(crate) fn create(
    gpu: &Gpu,
    layouts: &Layouts,
    module: &wgpu::ShaderModule,
    entries: Entries,
    target: &TargetDesc,
    material: &str,
    describe: &str,
) -> Result<wgpu::RenderPipeline, RuntimeError> {
    let entry = entries
        .of(target.fragment)
        .ok_or_else(|| RuntimeError::Wgpu {
            during: "choosing the fragment entry point",
            material: material.into(),
            variant: describe.into(),
            message: "the target takes the colour's f32 bits, and this variant's module has no bit-cast entry point (it does on a device without float render targets, for a variant writing one colour)".into(),
        })?;
    let device = &gpu.device;
    let surface = super::surface_attributes(layouts.attributes);
    let mut buffers = vec![
        Some(wgpu::VertexBufferLayout {
            array_stride: super::VERTEX_STRIDE,
            step_mode: wgpu::VertexStepMode::Vertex,
            attributes: &super::VERTEX_ATTRIBUTES,
        }),
        Some(wgpu::VertexBufferLayout {
            array_stride: super::INSTANCE_STRIDE,
            step_mode: wgpu::VertexStepMode::Instance,
            attributes: &super::INSTANCE_ATTRIBUTES,
        }),
    ];
    if !surface.is_empty() {
        buffers.push(Some(wgpu::VertexBufferLayout {
            array_stride: glaze_graph::SurfaceAttributes::STRIDE,
            step_mode: wgpu::VertexStepMode::Vertex,
            attributes: &surface,
        }));
    }
    let targets: Vec<Option<wgpu::ColorTargetState>> =
        target.colors.iter().cloned().map(Some).collect();
    gpu.scoped(|| {
        device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
            label: Some(describe),
            layout: Some(&layouts.pipeline),
            vertex: wgpu::VertexState {
                module,
                entry_point: Some(VERTEX_ENTRY),
                compilation_options: Default::default(),
                buffers: &buffers,
            },
            primitive: wgpu::PrimitiveState {
                topology: wgpu::PrimitiveTopology::TriangleList,
                front_face: wgpu::FrontFace::Ccw,
                cull_mode: target.cull,
                ..Default::default()
            },
            depth_stencil: target.depth.map(|d| wgpu::DepthStencilState {
                format: d.format,
                depth_write_enabled: Some(d.write),
                depth_compare: Some(d.compare),
                stencil: Default::default(),
                bias: Default::default(),
            }),
            multisample: wgpu::MultisampleState {
                count: target.samples,
                alpha_to_coverage_enabled: target.alpha_to_coverage,
                ..Default::default()
            },
            fragment: Some(wgpu::FragmentState {
                module,
                entry_point: Some(entry),
                compilation_options: Default::default(),
                targets: &targets,
            }),
            multiview_mask: None,
            cache: gpu.pipeline_cache(),
        })
    })
    .map_err(|message| RuntimeError::Wgpu {
        during: "creating the pipeline",
        material: material.into(),
        variant: describe.into(),
        message: message.to_string(),
    })
}
