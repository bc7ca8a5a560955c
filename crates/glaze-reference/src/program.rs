//! The reference of any material: its variant's own code — the selected,
//! pruned nodes in their order, every template function they call, the
//! library's light and falloff functions — interpreted in f64 by
//! glaze-interp, at the points the tracer finds.
//!
//! Per hit, as the GPU does: `vs_main` at the triangle's three vertices
//! (world-space, so the instance transform is the identity), its outputs
//! interpolated by the hit's barycentrics, `fs_main` on them. The
//! variant is generated without hoisting (the hoisted values are the same
//! nodes, evaluated once) in the scene's workflow, writing the straight
//! output (colour and alpha); its uniforms are filled by name from the scene (camera, each
//! light's fields, the object's parameters and transform) and its
//! texture samples read the object's textures as the hand formulas do.
//!
//! What the interpreter cannot evaluate (a derivative — the `flat`
//! stage —, a shadow map) is a [`ReferenceError::NoFormula`] that names
//! it, with the template line.

use std::collections::BTreeMap;
use std::ops::Range;

use glam::{DMat4, DVec3};
use glaze_compile::{KeySpace, Project, Specialization, VariantSpec};
use glaze_graph::{FragmentOutput, LightBinding, Origin, TextureBinding};
use glaze_interp::{Interpreter, Outcome, Precision, Value, from_floats, struct_by_name};
use glaze_material::MaterialSet;
use glaze_scene::{Object, Scene};
use naga::{Handle, Module, TypeInner};

use crate::error::ReferenceError;
use crate::texture::Attributes;
pub use crate::trace::Tri;

/// One object's variant, parsed.
pub struct Program {
    pub wgsl: String,
    /// What produced each range of `wgsl` (a template declaration, a
    /// node, glaze's skeleton).
    pub origins: Vec<(Range<usize>, Origin)>,
    module: Module,
    /// Each bound uniform's value, filled from the scene once.
    uniforms: Vec<(Handle<naga::GlobalVariable>, Value)>,
    /// Texture globals → their parameter's name.
    texture_names: BTreeMap<Handle<naga::GlobalVariable>, String>,
    light_bindings: Vec<LightBinding>,
    texture_bindings: Vec<TextureBinding>,
}

/// Which objects are interpreted.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Which {
    /// Objects whose material has no hand formula.
    Unformulated,
    /// Every object (to hold the interpreter against the formulas).
    All,
}

/// The programs of a scene's objects (`None`: the hand formula).
pub struct Programs {
    pub(crate) by_object: Vec<Option<Program>>,
    pub precision: Precision,
}

impl Programs {
    /// The variants `scene`'s objects draw with, generated from `project`.
    pub fn of(
        project: &Project,
        scene: &Scene,
        which: Which,
        precision: Precision,
    ) -> Result<Self, ReferenceError> {
        Self::with_keys(project, &Self::keys(project), scene, which, precision)
    }

    /// The key space the reference generates variants in: every light
    /// count exact (it never needs a dynamic loop). Building it walks every
    /// material's graph: a caller interpreting many scenes builds it once.
    pub fn keys(project: &Project) -> KeySpace {
        KeySpace::new(project, Specialization::up_to(u32::MAX))
    }

    /// As [`Programs::of`], in `keys` (from [`Programs::keys`]).
    pub fn with_keys(
        project: &Project,
        keys: &KeySpace,
        scene: &Scene,
        which: Which,
        precision: Precision,
    ) -> Result<Self, ReferenceError> {
        let workflow = scene.workflow(&project.library).ok_or_else(|| {
            ReferenceError::NoFormula(format!("encoding {}", scene.output.encoding))
        })?;
        let mut by_object = Vec::with_capacity(scene.objects.len());
        for (oi, o) in scene.objects.iter().enumerate() {
            let formula = crate::formulas::formula(&o.material).is_some();
            if which == Which::Unformulated && formula {
                by_object.push(None);
                continue;
            }
            by_object.push(Some(Program::generate(project, keys, scene, oi, workflow)?));
        }
        Ok(Self {
            by_object,
            precision,
        })
    }

    pub fn get(&self, object: usize) -> Option<&Program> {
        self.by_object.get(object).and_then(Option::as_ref)
    }
}

impl Program {
    /// The variant object `oi` of `scene` draws with (every light count
    /// exact under `keys`), with its uniforms filled from the scene.
    pub fn generate(
        project: &Project,
        keys: &KeySpace,
        scene: &Scene,
        oi: usize,
        workflow: glaze_key::Workflow,
    ) -> Result<Self, ReferenceError> {
        let o = &scene.objects[oi];
        let no = |what: String| ReferenceError::NoFormula(format!("{}: {what}", o.material));
        let m = project
            .materials
            .get(&o.material)
            .ok_or_else(|| no("not in the project".into()))?;
        let index = keys
            .index(&o.material)
            .ok_or_else(|| no("not a concrete material".into()))?;
        let lights = keys
            .lights(&project.library, index, &scene.light_counts())
            .map_err(|e| no(e.to_string()))?;
        let key = keys.key(index, &o.features, lights);
        // Straight: the colour and the material's alpha, unmultiplied.
        let spec = VariantSpec::new(key, o.features.clone(), FragmentOutput::Straight)
            .with_workflow(workflow);
        let graph = project
            .graph(m)
            .map_err(|_| no("its graph does not build".into()))?;
        let code = glaze_compile::prepare(&graph, &spec, false).generate(&spec.lights);
        if code.interface.shadows {
            return Err(no(
                "shadowed lights (the interpreter reads no shadow maps)".into()
            ));
        }
        let module = naga::front::wgsl::parse_str(&code.wgsl)
            .map_err(|e| no(format!("its variant does not parse: {e}")))?;
        let mut p = Program {
            wgsl: code.wgsl,
            origins: code.origins,
            module,
            uniforms: Vec::new(),
            texture_names: BTreeMap::new(),
            light_bindings: code.interface.lights,
            texture_bindings: code.interface.textures,
        };
        p.refill(scene, &project.materials, oi)?;
        Ok(p)
    }

    /// Fills the uniforms again from `scene` — another placement of the
    /// same lights, other parameters —, whose object `oi` draws with this
    /// variant (same material, features and light counts).
    pub fn refill(
        &mut self,
        scene: &Scene,
        materials: &MaterialSet,
        oi: usize,
    ) -> Result<(), ReferenceError> {
        let (u, t) = uniforms(
            &self.module,
            &self.light_bindings,
            &self.texture_bindings,
            scene,
            materials,
            oi,
        )
        .map_err(|e| ReferenceError::NoFormula(format!("{}: {e}", scene.objects[oi].material)))?;
        self.uniforms = u;
        self.texture_names = t;
        Ok(())
    }
}

/// Samples an object's textures by binding, as the hand formulas read them.
struct Textures<'a> {
    object: &'a Object,
    /// Global variable → texture parameter name.
    names: &'a BTreeMap<Handle<naga::GlobalVariable>, String>,
}

impl glaze_interp::Host for Textures<'_> {
    fn sample(
        &self,
        image: Handle<naga::GlobalVariable>,
        uv: &[f64],
        _level: Option<f64>,
    ) -> Result<[f64; 4], String> {
        let name = self
            .names
            .get(&image)
            .ok_or_else(|| "a sample of a texture that is no parameter".to_string())?;
        crate::texture::read(self.object, name, [uv[0], uv[1]]).map_err(|e| e.to_string())
    }
}

fn cols(m: DMat4) -> Vec<f64> {
    m.to_cols_array().to_vec()
}

/// Every float value a run computed, with where, in evaluation order.
pub type Trace = Vec<(naga::Span, Vec<f64>)>;

/// What a point of a triangle shows: colour and alpha (the fragment
/// stage's, clamped as the output does).
pub struct Shaded {
    pub color: DVec3,
    pub alpha: f64,
    /// The fragment stage's output as returned (unclamped).
    pub output: Vec<f64>,
    /// The first NaN or infinity that reached a result, in either stage.
    pub non_finite: Option<glaze_interp::NonFinite>,
}

impl Program {
    /// Where in the user's files `span` of the variant comes from: the
    /// template declaration or node, and the line within it.
    pub fn origin(&self, span: naga::Span) -> Option<(&Origin, usize)> {
        let (o, offset) = self.origin_offset(span)?;
        let start = span.to_range()?.start - offset;
        Some((o, self.wgsl[start..start + offset].matches('\n').count()))
    }

    /// Like [`Program::origin`], with the byte offset of `span` from the
    /// start of its declaration or node (a template is copied verbatim: the
    /// same offset in its file).
    pub fn origin_offset(&self, span: naga::Span) -> Option<(&Origin, usize)> {
        let at = span.to_range()?.start;
        self.origins
            .iter()
            .find(|(r, _)| r.contains(&at))
            .map(|(r, o)| (o, at - r.start))
    }
}

/// The scene's values of a variant's uniforms (by name: the camera, each
/// light's fields in the runtime's order, the object's parameters and
/// transform), and its texture globals' parameter names.
type Uniforms = (
    Vec<(Handle<naga::GlobalVariable>, Value)>,
    BTreeMap<Handle<naga::GlobalVariable>, String>,
);

fn uniforms(
    module: &Module,
    light_bindings: &[LightBinding],
    textures: &[TextureBinding],
    scene: &Scene,
    materials: &MaterialSet,
    oi: usize,
) -> Result<Uniforms, String> {
    let o = &scene.objects[oi];
    let mut out = Vec::new();
    let view_proj = scene.camera.projection(scene.aspect()) * scene.camera.view();
    let mut names = BTreeMap::new();
    for (h, g) in module.global_variables.iter() {
        let Some(b) = &g.binding else { continue };
        let value = match (b.group, b.binding) {
            (glaze_graph::GROUP_FRAME, 0) => struct_by_name(module, g.ty, |name, ty| match name {
                "view_proj" => from_floats(module, ty, &cols(view_proj)),
                "eye" => from_floats(module, ty, &scene.camera.position.to_array()),
                _ => None,
            }),
            (glaze_graph::GROUP_FRAME, binding) => {
                let Some(lb) = light_bindings.iter().find(|l| l.binding == binding) else {
                    return Err(format!(
                        "frame binding {binding} (shadow data: the interpreter reads no shadow maps)"
                    ));
                };
                if lb.dynamic {
                    return Err("a dynamic light binding".into());
                }
                let TypeInner::Array { base, .. } = module.types[g.ty].inner else {
                    return Err("a light binding that is no array".into());
                };
                // Each configuration's lights in slot order, each in
                // scene order: as the runtime writes them.
                let lights: Vec<Value> = lb
                    .configs
                    .iter()
                    .flat_map(|(slot, _)| scene.lights.iter().filter(move |l| l.slot == *slot))
                    .map(|l| {
                        struct_by_name(module, base, |name, ty| {
                            l.values.get(name).and_then(|v| from_floats(module, ty, v))
                        })
                    })
                    .collect::<Option<_>>()
                    .ok_or("a light struct that is not made of floats")?;
                Some(Value::Array(lights))
            }
            (glaze_graph::GROUP_MATERIAL, 0) => struct_by_name(module, g.ty, |name, ty| {
                from_floats(module, ty, &crate::formulas::param(o, materials, name))
            }),
            (glaze_graph::GROUP_MATERIAL, binding) => {
                if let Some(t) = textures.iter().find(|t| t.texture == binding) {
                    names.insert(h, t.name.clone());
                }
                continue;
            }
            (glaze_graph::GROUP_OBJECT, 0) => struct_by_name(module, g.ty, |name, ty| match name {
                "model" => from_floats(module, ty, &cols(o.transform)),
                "normal_matrix" => {
                    from_floats(module, ty, &cols(o.transform.inverse().transpose()))
                }
                _ => None,
            }),
            (group, binding) => {
                return Err(format!(
                    "group {group} binding {binding} (a transparency form's)"
                ));
            }
        };
        let value = value.ok_or_else(|| {
            format!(
                "uniform `{}` of a type it cannot fill",
                g.name.as_deref().unwrap_or("?")
            )
        })?;
        out.push((h, value));
    }
    Ok((out, names))
}

impl Program {
    /// The shade of a point of triangle `t` at barycentrics `b`.
    pub fn shade(
        &self,
        precision: Precision,
        scene: &Scene,
        t: &Tri,
        b: DVec3,
    ) -> Result<Shaded, ReferenceError> {
        self.shade_inner(precision, scene, t, b, false)
            .map(|(s, _)| s)
    }

    /// As [`Program::shade`], with every float value the stages computed
    /// and where (glaze-interp's trace).
    pub fn shade_traced(
        &self,
        precision: Precision,
        scene: &Scene,
        t: &Tri,
        b: DVec3,
    ) -> Result<(Shaded, Trace), ReferenceError> {
        self.shade_inner(precision, scene, t, b, true)
    }

    fn shade_inner(
        &self,
        precision: Precision,
        scene: &Scene,
        t: &Tri,
        b: DVec3,
        trace: bool,
    ) -> Result<(Shaded, Trace), ReferenceError> {
        let o = &scene.objects[t.object];
        let fail = |e: String| ReferenceError::NoFormula(format!("{}: {e}", o.material));
        let located = |e: glaze_interp::Error| {
            let at = match self.origin(e.span) {
                Some((Origin::Template(n), line)) => {
                    format!(" at template `{n}`, line {}", line + 1)
                }
                Some((Origin::Node(n), _)) => format!(" at node `{n}`"),
                _ => String::new(),
            };
            fail(format!("the interpreter cannot evaluate {e}{at}"))
        };
        let host = Textures {
            object: o,
            names: &self.texture_names,
        };
        let mut it = Interpreter::new(&self.module, precision)
            .with_source(&self.wgsl)
            .with_host(&host);
        if trace {
            it = it.with_trace();
        }
        for (h, v) in &self.uniforms {
            it.set_global(*h, v.clone());
        }
        let it = &mut it;
        let vs = self
            .module
            .entry_points
            .iter()
            .find(|e| e.stage == naga::ShaderStage::Vertex)
            .ok_or_else(|| fail("no vertex entry point".into()))?;
        let fs = self
            .module
            .entry_points
            .iter()
            .find(|e| e.stage == naga::ShaderStage::Fragment)
            .ok_or_else(|| fail("no fragment entry point".into()))?;
        let identity = cols(DMat4::IDENTITY);
        let mut outs = Vec::with_capacity(3);
        for k in 0..3 {
            let at: &Attributes = &t.at[k];
            let args: Vec<Value> = vs
                .function
                .arguments
                .iter()
                .map(|a| {
                    struct_by_name(&self.module, a.ty, |name, ty| {
                        let v: Vec<f64> = match name {
                            "position" => t.p[k].to_array().to_vec(),
                            "normal" => t.n[k].to_array().to_vec(),
                            "uv" => at.uv.to_vec(),
                            "tangent" => at.tangent.to_array().to_vec(),
                            _ => match name.split_once('_') {
                                // The instance's matrices, column by column.
                                Some(("model" | "normal", c)) => {
                                    let c: usize = c.parse().ok()?;
                                    identity[4 * c..4 * c + 4].to_vec()
                                }
                                _ => return None,
                            },
                        };
                        from_floats(&self.module, ty, &v)
                    })
                    .unwrap_or(Value::U(0))
                })
                .collect();
            match it.run(&vs.name, args).map_err(located)? {
                Outcome::Returned(Some(v)) => outs.push(v),
                _ => return Err(fail("the vertex stage returned nothing".into())),
            }
        }
        let varyings = interpolate(&outs, b);
        let color = match it.run(&fs.name, vec![varyings]).map_err(located)? {
            Outcome::Returned(Some(v)) => v
                .as_floats()
                .ok_or_else(|| fail("a colour that is no vec4".into()))?,
            Outcome::Returned(None) => {
                return Err(fail("the fragment stage returned nothing".into()));
            }
            Outcome::Discarded => return Err(fail("the fragment stage discarded".into())),
        };
        Ok((
            Shaded {
                color: DVec3::new(color[0], color[1], color[2]),
                alpha: color.get(3).copied().unwrap_or(1.0).clamp(0.0, 1.0),
                non_finite: it.first_non_finite().cloned(),
                output: color,
            },
            it.take_trace(),
        ))
    }
}

/// The vertex outputs at barycentrics `b`: floats interpolated, anything
/// else (flat integers) the first vertex's.
fn interpolate(v: &[Value], b: DVec3) -> Value {
    match &v[0] {
        Value::F(_) => Value::F(
            v.iter()
                .zip(b.to_array())
                .map(|(x, w)| match x {
                    Value::F(x) => x * w,
                    _ => 0.0,
                })
                .sum(),
        ),
        Value::Vector(c) | Value::Struct(c) => {
            let parts: Vec<Value> = (0..c.len())
                .map(|i| {
                    let column: Vec<Value> = v
                        .iter()
                        .map(|x| x.element_at(i).cloned().unwrap_or(Value::F(0.0)))
                        .collect();
                    interpolate(&column, b)
                })
                .collect();
            match &v[0] {
                Value::Vector(_) => Value::Vector(parts),
                _ => Value::Struct(parts),
            }
        }
        other => other.clone(),
    }
}
