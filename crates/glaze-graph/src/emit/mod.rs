//! WGSL generation for one variant: the template declarations it uses,
//! the bindings, and `vs_main`/`fs_main` with one `let` per node.
//!
//! The text depends only on the material's graph, the feature values and
//! the light counts, so identical variants give identical bytes (and
//! deduplicate by hash). No comment names the variant for that reason.

mod lights;
mod loops;
mod output;
mod prepare;
mod shadow;
mod skeleton;
mod textures;

use std::collections::BTreeSet;
use std::ops::Range;

use glaze_key::Count;
use glaze_template::Method;

use crate::model::{Arg, Builtin, MaterialGraph, Op};
pub use lights::{CountConstant, LightBinding, count_declarations};
pub use loops::DYNAMIC_UNROLL;
pub use output::{FragmentOutput, PassGroup, Weight};
pub use prepare::Prepared;
pub use shadow::{MAX_SHADOWED, SHADOW_DATA_BINDING, SHADOW_ENTRY_SIZE, SHADOW_MAP_BINDING};
use skeleton::{FACE_NORMAL, TANGENT, TOWARDS};
pub use skeleton::{Stage, SurfaceAttributes};
pub use textures::{MAX_TEXTURES, TEXTURE_BINDING_BASE, TextureBinding};

pub use glaze_template::names::{
    FRAGMENT_ENTRY, HOISTED_STRUCT, PARAMS_STRUCT, SAMPLER_PREFIX, TEXTURE_PREFIX, VERTEX_ENTRY,
};

/// The first line of every variant's fragment entry point, exactly.
pub const FRAGMENT_SIGNATURE: &str =
    "@fragment\nfn fs_main(in: VertexOutput) -> @location(0) vec4<f32> {\n";

/// Bind groups of every variant: frame (camera and lights), material,
/// object. Documented in docs/ARCHITECTURE.md; the runtime relies on them.
pub const GROUP_FRAME: u32 = 0;
pub const GROUP_MATERIAL: u32 = 1;
pub const GROUP_OBJECT: u32 = 2;

/// What produced a range of the generated WGSL, for mapping a validation
/// error back to what the user wrote.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Origin {
    /// A template declaration, copied verbatim.
    Template(String),
    /// The code of a material node.
    Node(String),
    /// glaze's own skeleton: bindings and entry points.
    Skeleton,
}

/// One generated variant.
#[derive(Clone, Debug)]
pub struct VariantCode {
    pub wgsl: String,
    pub origins: Vec<(Range<usize>, Origin)>,
    /// Material nodes in the variant, in evaluation order.
    pub nodes: Vec<String>,
    /// The per-light ones among them.
    pub per_light: Vec<String>,
    /// Template declarations included, in output order.
    pub items: Vec<String>,
    /// The light counts that are compile-time constants, in declaration
    /// order, and where their declarations stand in `wgsl`.
    pub counts: Vec<CountConstant>,
    pub counts_at: Range<usize>,
    /// `(slot, count)` of each light configuration the variant loops
    /// over (none where the material has no light sum).
    pub lights: Vec<(usize, Count)>,
    /// What the variant binds.
    pub interface: Interface,
    /// The compute shader of the hoisted material-rate nodes, if any:
    /// the same for every light combination, so shared, not copied.
    pub hoist: Option<std::sync::Arc<crate::hoist::HoistCode>>,
}

/// How a variant is generated, beyond its features and lights.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct GenerateOptions {
    /// Hoist material-rate nodes into a compute shader.
    pub hoist: bool,
    /// The workflow: linear, or encoded with one of library.toml's
    /// `[encodings]` — every light term encoded before it is summed, the
    /// mistake the seed warns of, made so it can be measured.
    pub workflow: glaze_key::Workflow,
    /// What the fragment stage writes (opaque, blended alpha, a
    /// transparency method's form).
    pub output: FragmentOutput,
}

/// The bindings a variant declares, within the fixed scheme of
/// docs/ARCHITECTURE.md (group 0: frame and lights, 1: material, 2:
/// object). A runtime makes its bind group layouts from this.
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
pub struct Interface {
    /// One per light kind with lights, in library order.
    pub lights: Vec<LightBinding>,
    /// `MaterialParams` at group 1, binding 0.
    pub params: bool,
    /// `Hoisted` at group 1, binding 1.
    pub hoisted: bool,
    /// Light sums that loop over the lights (each loops over all of them).
    pub light_sums: u32,
    /// What the fragment stage writes; its group-3 bindings, its reads of
    /// `frame.pass` and `object.seed`, follow from it.
    pub output: FragmentOutput,
    /// The shadow data and the maps' texels at group 0, bindings 14 and 15 (storage).
    pub shadows: bool,
    /// Texture parameters at group 1, from binding 2 (`TextureBinding`).
    pub textures: Vec<TextureBinding>,
    /// The mesh's surface attributes the vertex stage reads (vertex
    /// buffer slot 2).
    pub attributes: SurfaceAttributes,
}

impl VariantCode {
    /// The variant's text with other values for its count constants
    /// (`values[i]` for `counts[i]`): what the same material, features
    /// and light configurations generate at those counts.
    pub fn with_counts(&self, values: &[u32]) -> String {
        debug_assert_eq!(values.len(), self.counts.len());
        let counts: Vec<CountConstant> = self
            .counts
            .iter()
            .zip(values)
            .map(|(c, &value)| CountConstant {
                name: c.name.clone(),
                value,
            })
            .collect();
        let mut s = String::with_capacity(self.wgsl.len() + 16);
        s.push_str(&self.wgsl[..self.counts_at.start]);
        s.push_str(&count_declarations(&counts));
        s.push_str(&self.wgsl[self.counts_at.end..]);
        s
    }

    /// The origin of a byte offset of `wgsl`.
    pub fn origin_at(&self, offset: usize) -> &Origin {
        self.origins
            .iter()
            .find(|(r, _)| r.contains(&offset))
            .map(|(_, o)| o)
            .unwrap_or(&Origin::Skeleton)
    }
}

pub(crate) struct Out {
    text: String,
    origins: Vec<(Range<usize>, Origin)>,
}

impl Out {
    pub(crate) fn push(&mut self, origin: Origin, text: &str) {
        let start = self.text.len();
        self.text.push_str(text);
        self.origins.push((start..self.text.len(), origin));
    }
}

impl MaterialGraph<'_> {
    pub(crate) fn arg_wgsl(&self, arg: &Arg, features: &[usize]) -> String {
        match self.effective(arg, features) {
            Arg::Builtin(b) => b.name().to_string(),
            Arg::Param(p) => format!("material.{p}"),
            Arg::Texture(t) => format!("{TEXTURE_PREFIX}{t}"),
            Arg::Sampler(t) => format!("{SAMPLER_PREFIX}{t}"),
            Arg::Node(n) => format!("node_{n}"),
            Arg::Literal(t) => t,
        }
    }

    pub(crate) fn node_line(&self, name: &str, features: &[usize], indent: &str) -> String {
        let node = &self.nodes[name];
        if self.switched_at_run_time(node, features) {
            return self.branch_line(name, features, indent);
        }
        match &node.op {
            Op::Call { func } => {
                let args: Vec<String> = node
                    .args
                    .iter()
                    .map(|(_, a)| self.arg_wgsl(a, features))
                    .collect();
                format!("{indent}let node_{name} = {func}({});\n", args.join(", "))
            }
            Op::SumLights { .. } => unreachable!("sums are emitted as loops"),
        }
    }

    /// Generates the WGSL of one variant. `features` has one value index
    /// per material feature; `lights` a `(slot, count)` per light
    /// configuration (`Library::configs`) with lights, exact or dynamic.
    /// Material-rate nodes are hoisted (see `hoist`).
    pub fn generate(&self, features: &[usize], lights: &[(usize, Count)]) -> VariantCode {
        self.generate_with(features, lights, true)
    }

    /// As `generate`; with `hoist` false every node is evaluated per pixel
    /// (`glaze build --no-hoist`, for comparison).
    pub fn generate_with(
        &self,
        features: &[usize],
        lights: &[(usize, Count)],
        hoist: bool,
    ) -> VariantCode {
        self.generate_options(
            features,
            lights,
            &GenerateOptions {
                hoist,
                workflow: glaze_key::Workflow::Linear,
                output: FragmentOutput::Opaque,
            },
        )
    }

    /// As `generate`, with every option.
    pub fn generate_options(
        &self,
        features: &[usize],
        lights: &[(usize, Count)],
        options: &GenerateOptions,
    ) -> VariantCode {
        self.prepare(features, options).generate(lights)
    }
}

impl Prepared<'_> {
    /// The surface attributes the variant's nodes read.
    fn attributes(&self) -> SurfaceAttributes {
        let b = &self.all_builtins;
        SurfaceAttributes {
            uv: b.contains(&Builtin::Uv),
            tangent: b.contains(&Builtin::Tangent) || b.contains(&Builtin::Bitangent),
        }
    }

    /// The variant of these features and options with these lights: a
    /// `(slot, count)` per light configuration (`Library::configs`) with
    /// lights, exact or dynamic.
    pub fn generate(&self, lights: &[(usize, Count)]) -> VariantCode {
        let g = self.graph;
        let lib = g.library;
        // Light configurations that get a loop: of a kind the material
        // accepts, with lights, and some light sum survives pruning.
        let any_sum = !self.sel.loops.is_empty();
        let used: Vec<(usize, Count)> = lights
            .iter()
            .copied()
            .filter(|(slot, c)| {
                any_sum && *c != Count::Exact(0) && g.light_kinds.contains(&lib.configs[*slot].kind)
            })
            .collect();
        // No light reaches a sum: the variant is generated from the unlit
        // selection, where the sums read nothing and what only they read is
        // pruned (no per-pixel work feeding an empty loop, no hoisting of
        // it, no functions).
        if self.lit && any_sum && used.is_empty() {
            return self.unlit().generate(lights);
        }
        let bindings = LightBinding::plan(lib, &used);
        let slots: Vec<usize> = bindings
            .iter()
            .flat_map(|b| b.configs.iter().map(|(s, _)| *s))
            .collect();
        let (roots, any_sampled) = self.roots(&slots);
        let items = lib.closure(roots.iter().map(String::as_str));
        let mut out = Out {
            text: String::new(),
            origins: Vec::new(),
        };
        let counts: Vec<CountConstant> = bindings
            .iter()
            .filter_map(|b| b.count_constant(lib))
            .collect();
        let counts_at = if counts.is_empty() {
            0..0
        } else {
            out.push(Origin::Skeleton, &count_declarations(&counts));
            0..out.text.len()
        };
        for item in &items {
            out.push(Origin::Template(item.name.clone()), &item.text);
            out.push(Origin::Skeleton, "\n\n");
        }
        let filters = self.declarations(&mut out, &bindings, &slots, any_sampled);
        self.entry_point(&mut out, &bindings);
        let per_light = self.nodes_and_sums(&mut out, &bindings);
        self.epilogue(&mut out);
        let light_sums = if bindings.is_empty() {
            0
        } else {
            self.sel.loops.len() as u32
        };
        VariantCode {
            wgsl: out.text,
            origins: out.origins,
            nodes: self.nodes.clone(),
            per_light,
            items: items.iter().map(|i| i.name.clone()).collect(),
            counts,
            counts_at,
            lights: used,
            interface: Interface {
                lights: bindings,
                params: !self.params_struct.is_empty(),
                hoisted: !self.plan.passed.is_empty(),
                light_sums,
                output: self.form,
                shadows: !filters.is_empty(),
                textures: self.textures.clone(),
                attributes: self.attributes(),
            },
            hoist: self.hoist.clone(),
        }
    }

    /// The template declarations a variant needs: what its nodes call,
    /// and per light configuration with a loop its struct and the
    /// functions its evaluation, falloff and options call. Also whether
    /// any configuration is sampled (it needs `glaze_towards`).
    fn roots(&self, slots: &[usize]) -> (BTreeSet<String>, bool) {
        let lib = self.graph.library;
        let mut roots = self.node_roots.clone();
        let mut any_sampled = false;
        for &slot in slots {
            let config = &lib.configs[slot];
            let kind = &lib.lights[config.kind];
            roots.insert(kind.struct_name.clone());
            match config
                .evaluation
                .as_ref()
                .and_then(|e| kind.evaluations.iter().find(|x| &x.name == e))
            {
                Some(e) => {
                    match &e.method {
                        Method::Sampled { sample, weight, .. } => {
                            roots.insert(sample.clone());
                            if self.needs_c_light
                                && let Some(w) = weight
                            {
                                roots.insert(w.clone());
                            }
                        }
                        Method::Vector { vector, .. } => {
                            roots.insert(vector.clone());
                        }
                    }
                    any_sampled = true;
                }
                None => {
                    if self.loop_builtins.contains(&Builtin::L) {
                        roots.insert(kind.direction.clone());
                    }
                    if self.needs_c_light
                        && let Some(sc) = &kind.scale
                    {
                        roots.insert(sc.clone());
                    }
                }
            }
        }
        if self.needs_c_light {
            for &slot in slots {
                let config = &lib.configs[slot];
                let kind = &lib.lights[config.kind];
                if let (Some(d), Some(f)) = (&kind.distance, &config.falloff) {
                    if config.evaluation.is_none() {
                        roots.insert(d.clone());
                    }
                    roots.insert(lib.falloffs[f].function.clone());
                }
                for f in loops::option_functions(kind, config) {
                    roots.insert(f.to_string());
                }
            }
        }
        (roots, any_sampled)
    }

    /// glaze's structs and helpers, the material's structs, the lights'
    /// storage types, every binding, and the shadow lookups of the
    /// shadowed configurations whose light sums read `c_light`. Returns
    /// the shadow filters declared.
    fn declarations(
        &self,
        out: &mut Out,
        bindings: &[LightBinding],
        slots: &[usize],
        any_sampled: bool,
    ) -> BTreeSet<glaze_template::ShadowFilter> {
        let lib = self.graph.library;
        let form = self.form;
        out.push(
            Origin::Skeleton,
            &skeleton::types(&skeleton::Shape {
                vertex_color: self.stage == Stage::Vertex,
                encode: self.encoded.is_some(),
                pass: form.reads_frame_pass(),
                seed: form.reads_object_seed(),
                attributes: self.attributes(),
            }),
        );
        if self.stage == Stage::Flat {
            out.push(Origin::Skeleton, FACE_NORMAL);
        }
        if any_sampled {
            out.push(Origin::Skeleton, TOWARDS);
        }
        if self.attributes().tangent {
            out.push(Origin::Skeleton, TANGENT);
        }
        if !self.params_struct.is_empty() {
            out.push(Origin::Skeleton, &self.params_struct);
        }
        if !self.hoisted_struct.is_empty() {
            out.push(Origin::Skeleton, &self.hoisted_struct);
        }
        let mut storage_types = String::new();
        for binding in bindings {
            binding.write_types(lib, &mut storage_types);
        }
        if !storage_types.is_empty() {
            out.push(Origin::Skeleton, &storage_types);
        }
        let mut b = String::from("\n@group(0) @binding(0) var<uniform> frame: Frame;\n");
        for binding in bindings {
            b.push_str(&binding.declaration(lib));
        }
        if !self.params_struct.is_empty() {
            b.push_str(&format!(
                "@group(1) @binding(0) var<uniform> material: {PARAMS_STRUCT};\n"
            ));
        }
        if !self.plan.passed.is_empty() {
            b.push_str(&format!(
                "@group(1) @binding(1) var<uniform> hoisted: {HOISTED_STRUCT};\n"
            ));
        }
        for t in &self.textures {
            b.push_str(&t.declaration());
        }
        b.push_str("@group(2) @binding(0) var<uniform> object: Object;\n");
        b.push_str(&form.declarations());
        b.push('\n');
        out.push(Origin::Skeleton, &b);
        let filters: BTreeSet<glaze_template::ShadowFilter> = if self.needs_c_light {
            slots
                .iter()
                .filter_map(|&slot| shadow::filter_of(lib, slot))
                .collect()
        } else {
            BTreeSet::new()
        };
        if !filters.is_empty() {
            out.push(Origin::Skeleton, &shadow::declarations(&filters));
        }
        filters
    }

    /// The vertex entry point, and the head of the function that shades —
    /// the fragment entry point, or `glaze_shade` where the vertex stage
    /// shades (its fragment stage then writes the interpolated shade in
    /// the variant's form) — with the builtins the nodes read.
    fn entry_point(&self, out: &mut Out, bindings: &[LightBinding]) {
        let form = self.form;
        let attributes = self.attributes();
        let mut f = match self.stage {
            Stage::Vertex => {
                out.push(Origin::Skeleton, &skeleton::vertex_main(attributes, true));
                out.push(
                    Origin::Skeleton,
                    &format!(
                        "\n{}    let glaze_shaded = in.color;\n{}",
                        form.signature(),
                        form.epilogue("glaze_shaded.rgb", "glaze_shaded.a")
                    ),
                );
                String::from("\nfn glaze_shade(in: VertexOutput) -> vec4<f32> {\n")
            }
            _ => {
                out.push(Origin::Skeleton, &skeleton::vertex_main(attributes, false));
                format!("\n{}", form.signature())
            }
        };
        let builtins = &self.all_builtins;
        if builtins.contains(&Builtin::N) {
            use crate::uber::Renormalize;
            match (self.stage, self.renormalize) {
                (Stage::Flat, _) => {
                    f.push_str("    let n = glaze_face_normal(in.world_pos, in.normal);\n")
                }
                // Interpolation shortens unit vectors: normalise again per pixel.
                (_, Renormalize::Fixed(true)) => f.push_str("    let n = glaze_unit(in.normal);\n"),
                (_, Renormalize::Fixed(false)) => f.push_str("    let n = in.normal;\n"),
                (_, Renormalize::AtRunTime { axis, yes }) => f.push_str(&format!(
                    "    let n = select(in.normal, glaze_unit(in.normal), {} == {yes}u);\n",
                    crate::uber::axis_value(axis)
                )),
            }
        }
        if builtins.contains(&Builtin::P) || builtins.contains(&Builtin::V) || !bindings.is_empty()
        {
            f.push_str("    let p = in.world_pos;\n");
        }
        if builtins.contains(&Builtin::V) {
            f.push_str("    let v = normalize(frame.eye - p);\n");
        }
        if builtins.contains(&Builtin::Uv) {
            f.push_str("    let uv = in.uv;\n");
        }
        if attributes.tangent {
            // Orthonormal to the shading normal, with a defined fallback
            // where the interpolated tangent is parallel to it or zero.
            let n = if builtins.contains(&Builtin::N) {
                "n"
            } else {
                "glaze_unit(in.normal)"
            };
            f.push_str(&format!(
                "    let tangent = glaze_tangent({n}, in.tangent);\n"
            ));
        }
        if builtins.contains(&Builtin::Bitangent) {
            f.push_str("    let bitangent = cross(n, tangent.xyz) * tangent.w;\n");
        }
        out.push(Origin::Skeleton, &f);
    }

    /// One `let node_<name>` per node outside the light sums (folded,
    /// hoisted or computed), and each light sum's loops. Returns the nodes
    /// evaluated per light.
    fn nodes_and_sums(&self, out: &mut Out, bindings: &[LightBinding]) -> Vec<String> {
        let g = self.graph;
        let (sel, folded, plan, features) = (&self.sel, &self.folded, &self.plan, &self.features);
        let mut per_light = Vec::new();
        for name in &sel.outer {
            let node = &g.nodes[name];
            match &node.op {
                Op::Call { .. } if folded.contains_key(name) => {
                    if self.render_reads.contains(name) {
                        let line = format!("    let node_{name} = {};\n", folded[name]);
                        out.push(Origin::Node(name.clone()), &line);
                    }
                }
                Op::Call { .. } if plan.hoisted.contains(name) => {
                    if plan.passed.contains(name) {
                        let line = format!("    let node_{name} = hoisted.{name};\n");
                        out.push(Origin::Node(name.clone()), &line);
                    }
                }
                Op::Call { .. } => {
                    let line = g.node_line(name, features, "    ");
                    out.push(Origin::Node(name.clone()), &line);
                }
                Op::SumLights { term } => {
                    self.light_sum(out, bindings, name, term);
                    // Without lights a sum is a zero: nothing runs per light.
                    if bindings.is_empty() {
                        continue;
                    }
                    for n in &sel.loops[name] {
                        if !per_light.contains(n) {
                            per_light.push(n.clone());
                        }
                    }
                }
            }
        }
        per_light
    }

    /// Light sum `name` of `term`: zero without lights, else one loop per
    /// configuration; in the encoded workflow each term encoded first.
    fn light_sum(&self, out: &mut Out, bindings: &[LightBinding], name: &str, term: &str) {
        let g = self.graph;
        let lib = g.library;
        let features = &self.features;
        let body = &self.sel.loops[name];
        let zero = g.nodes[name].ty.zero();
        if bindings.is_empty() {
            out.push(
                Origin::Node(name.to_string()),
                &format!("    let node_{name} = {zero};\n"),
            );
            return;
        }
        out.push(
            Origin::Node(name.to_string()),
            &format!("    var node_{name} = {zero};\n"),
        );
        let mut term_wgsl = g.arg_wgsl(&Arg::Node(term.to_string()), features);
        if let Some(e) = self.encoded {
            let args: String = ["x", "y", "z", "w"]
                .iter()
                .take(e.params.len())
                .map(|c| format!(", frame.encode.{c}"))
                .collect();
            term_wgsl = format!("{}({term_wgsl}{args})", e.function);
        }
        let uses = g.builtins_of(body, features);
        let configs = bindings
            .iter()
            .enumerate()
            .flat_map(|(bi, b)| (0..b.configs.len()).map(move |j| (bi, b, j)));
        for (bi, binding, j) in configs {
            let sum = loops::Sum {
                name,
                term: &term_wgsl,
                body,
                uses: &uses,
            };
            let base = (uses.contains(&Builtin::CLight)
                && shadow::filter_of(lib, binding.configs[j].0).is_some())
            .then(|| shadow::base(lib, bindings, bi, j));
            g.light_loop(out, binding, j, &sum, features, base.as_deref());
        }
    }

    /// The return: the straight colour and the alpha — the declared
    /// alpha, else an RGBA output's own, else 1 — clamped to [0, 1], so
    /// that no blend sees a negative weight or a coverage above one,
    /// written in the variant's form (an opaque RGBA output as it is).
    fn epilogue(&self, out: &mut Out) {
        let g = self.graph;
        let features = &self.features;
        let output = g.arg_wgsl(&Arg::Node(g.output.clone()), features);
        let rgba = matches!(g.nodes[&g.output].ty, glaze_template::TypeRef::VecF(4));
        let unit = |a: String| format!("clamp({a}, 0.0, 1.0)");
        let (rgb, alpha) = match (&self.sel.alpha, rgba) {
            (Some(a), true) => (format!("{output}.rgb"), unit(g.arg_wgsl(a, features))),
            (Some(a), false) => (output.clone(), unit(g.arg_wgsl(a, features))),
            (None, true) => (format!("{output}.rgb"), unit(format!("{output}.a"))),
            (None, false) => (output.clone(), "1.0".to_string()),
        };
        let ret = match (self.stage, self.form) {
            (Stage::Vertex, FragmentOutput::Opaque) | (_, FragmentOutput::Opaque) if rgba => {
                format!("    return {output};\n}}\n")
            }
            (Stage::Vertex, _) => format!("    return vec4<f32>({rgb}, {alpha});\n}}\n"),
            _ => self.form.epilogue(&rgb, &alpha),
        };
        out.push(Origin::Skeleton, &ret);
    }
}
