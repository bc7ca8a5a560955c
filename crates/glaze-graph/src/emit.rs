//! WGSL generation for one variant: the template declarations it uses,
//! the bindings, and `vs_main`/`fs_main` with one `let` per node.
//!
//! The text depends only on the material's graph, the feature values and
//! the light counts, so identical variants give identical bytes (and
//! deduplicate by hash). No comment names the variant for that reason.

use std::collections::BTreeSet;
use std::fmt::Write;
use std::ops::Range;

use crate::build::{Arg, Builtin, MaterialGraph, Op, literal_wgsl};

pub const VERTEX_ENTRY: &str = "vs_main";
pub const FRAGMENT_ENTRY: &str = "fs_main";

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

/// The option functions a configuration multiplies into c_light.
fn option_functions<'a>(
    kind: &'a glaze_template::LightKind,
    config: &'a glaze_template::LightConfig,
) -> impl Iterator<Item = &'a str> {
    config.options.iter().filter_map(move |(name, value)| {
        let o = kind.options.iter().find(|o| &o.name == name)?;
        o.values
            .iter()
            .find(|(v, _)| v == value)
            .map(|(_, f)| f.as_str())
    })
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
    /// Light count per light configuration slot (zero where the material
    /// has no light sum).
    pub lights: Vec<u32>,
    /// The compute shader of the hoisted material-rate nodes, if any.
    pub hoist: Option<crate::hoist::HoistCode>,
}

impl VariantCode {
    /// The origin of a byte offset of `wgsl`.
    pub fn origin_at(&self, offset: usize) -> &Origin {
        self.origins
            .iter()
            .find(|(r, _)| r.contains(&offset))
            .map(|(_, o)| o)
            .unwrap_or(&Origin::Skeleton)
    }
}

struct Out {
    text: String,
    origins: Vec<(Range<usize>, Origin)>,
}

impl Out {
    fn push(&mut self, origin: Origin, text: &str) {
        let start = self.text.len();
        self.text.push_str(text);
        self.origins.push((start..self.text.len(), origin));
    }
}

const SKELETON_TYPES: &str = "\
struct Frame {
    view_proj: mat4x4<f32>,
    eye: vec3<f32>,
}

struct Object {
    model: mat4x4<f32>,
    // Inverse transpose of `model`: normals transform by it.
    normal_matrix: mat4x4<f32>,
}

struct VertexInput {
    @location(0) position: vec3<f32>,
    @location(1) normal: vec3<f32>,
}

struct VertexOutput {
    @builtin(position) clip: vec4<f32>,
    @location(0) world_pos: vec3<f32>,
    @location(1) normal: vec3<f32>,
}

// x / |x|, or zero for a zero x. Scaled by its largest component first, so
// huge, tiny and denormal vectors (a normal from a scale of 1e10 or
// 1e-30) keep their direction instead of overflowing or flushing to zero
// (docs/numerics.md).
fn glaze_unit(x: vec3<f32>) -> vec3<f32> {
    let a = abs(x);
    let m = max(a.x, max(a.y, a.z));
    let y = x / select(1.0, m, m > 0.0);
    let d = dot(y, y);
    return select(vec3<f32>(0.0), y * inverseSqrt(d), d > 0.0);
}
";

/// For sampled light evaluations: the unit vector from p to a sample
/// point q, zero when p is on it.
const TOWARDS: &str = "
fn glaze_towards(q: vec3<f32>, p: vec3<f32>) -> vec3<f32> {
    let d = q - p;
    let r2 = dot(d, d);
    return select(vec3<f32>(0.0), d * inverseSqrt(r2), r2 > 1e-30);
}
";

/// Flat shading: the triangle's own normal from screen-space derivatives
/// of the position, turned to the side of the interpolated normal.
const FACE_NORMAL: &str = "
fn glaze_face_normal(p: vec3<f32>, n: vec3<f32>) -> vec3<f32> {
    let f = glaze_unit(cross(dpdx(p), dpdy(p)));
    return select(f, -f, dot(f, n) < 0.0);
}
";

/// Vertex lighting: the vertex stage shades (`glaze_shade`) and the
/// fragment stage returns the interpolated colour.
const VERTEX_LIT_MAIN: &str = "\
@vertex
fn vs_main(in: VertexInput) -> VertexOutput {
    let world = object.model * vec4<f32>(in.position, 1.0);
    var out: VertexOutput;
    out.clip = frame.view_proj * world;
    out.world_pos = world.xyz;
    out.normal = glaze_unit((object.normal_matrix * vec4<f32>(in.normal, 0.0)).xyz);
    out.color = glaze_shade(out);
    return out;
}

@fragment
fn fs_main(in: VertexOutput) -> @location(0) vec4<f32> {
    return in.color;
}
";

/// The shading stage a variant uses: the `stage` feature, when the
/// material declares it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Stage {
    /// Interpolated normal, shaded per pixel.
    Pixel,
    /// The whole shade per vertex, interpolated (Gouraud).
    Vertex,
    /// One normal per triangle, shaded per pixel.
    Flat,
}

impl Stage {
    pub const NAMES: [&'static str; 3] = ["pixel", "vertex", "flat"];

    pub fn parse(s: &str) -> Option<Self> {
        Some(match s {
            "pixel" => Self::Pixel,
            "vertex" => Self::Vertex,
            "flat" => Self::Flat,
            _ => return None,
        })
    }
}

const VERTEX_MAIN: &str = "\
@vertex
fn vs_main(in: VertexInput) -> VertexOutput {
    let world = object.model * vec4<f32>(in.position, 1.0);
    var out: VertexOutput;
    out.clip = frame.view_proj * world;
    out.world_pos = world.xyz;
    out.normal = glaze_unit((object.normal_matrix * vec4<f32>(in.normal, 0.0)).xyz);
    return out;
}
";

impl MaterialGraph<'_> {
    pub(crate) fn arg_wgsl(&self, arg: &Arg, features: &[usize]) -> String {
        match self.effective(arg, features) {
            Arg::Builtin(b) => b.name().to_string(),
            Arg::Param(p) => format!("material.{p}"),
            Arg::Node(n) => format!("node_{n}"),
            Arg::Literal(t) => t,
        }
    }

    fn node_line(&self, name: &str, features: &[usize], indent: &str) -> String {
        let node = &self.nodes[name];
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
    /// per material feature; `lights` one count per light configuration
    /// slot (`Library::configs`).
    /// Material-rate nodes are hoisted (see `hoist`).
    pub fn generate(&self, features: &[usize], lights: &[u32]) -> VariantCode {
        self.generate_with(features, lights, true)
    }

    /// As `generate`; with `hoist` false every node is evaluated per pixel
    /// (`glaze build --no-hoist`, for comparison).
    pub fn generate_with(&self, features: &[usize], lights: &[u32], hoist: bool) -> VariantCode {
        let sel = self.select(features);
        // Constant folding happens in both modes: it moves no work between
        // stages, it removes it.
        let folded = self.fold(&sel, features);
        let plan = if hoist {
            self.hoist_plan(&sel, features, &folded)
        } else {
            crate::hoist::HoistPlan::default()
        };
        let is_hoisted = |n: &String| plan.hoisted.contains(n);
        let evaluated: Vec<String> = sel
            .outer
            .iter()
            .filter(|n| !is_hoisted(n) && !folded.contains_key(*n))
            .cloned()
            .collect();
        // Folded nodes the render variant itself reads (the others live
        // only in the hoist shader).
        let render_reads: BTreeSet<String> = {
            let mut r = BTreeSet::new();
            for n in evaluated.iter().chain(sel.loops.values().flatten()) {
                for (_, a) in &self.nodes[n].args {
                    if let Arg::Node(m) = self.effective(a, features) {
                        r.insert(m);
                    }
                }
            }
            if let Arg::Node(o) = self.effective(&Arg::Node(self.output.clone()), features) {
                r.insert(o);
            }
            r
        };
        let lib = self.library;
        // Light configurations that get a loop: of a kind the material
        // accepts, count > 0, and some light sum survives pruning.
        let any_sum = !sel.loops.is_empty();
        let counts: Vec<u32> = (0..lib.configs.len())
            .map(|slot| {
                let c = lights.get(slot).copied().unwrap_or(0);
                let accepted = self.light_kinds.contains(&lib.configs[slot].kind);
                if any_sum && accepted { c } else { 0 }
            })
            .collect();
        let slots: Vec<usize> = (0..counts.len()).filter(|s| counts[*s] > 0).collect();
        // Per kind: the total (the array length) and each slot's range.
        let mut kind_total = vec![0u32; lib.lights.len()];
        let mut ranges = vec![(0u32, 0u32); counts.len()];
        for &slot in &slots {
            let k = lib.configs[slot].kind;
            ranges[slot] = (kind_total[k], kind_total[k] + counts[slot]);
            kind_total[k] += counts[slot];
        }
        let kinds: Vec<usize> = (0..lib.lights.len())
            .filter(|k| kind_total[*k] > 0)
            .collect();

        let outer_builtins = self.builtins_of(&evaluated, features);
        let mut needs_c_light = false;
        let mut loop_builtins = BTreeSet::new();
        for body in sel.loops.values() {
            loop_builtins.extend(self.builtins_of(body, features));
        }
        needs_c_light |= loop_builtins.contains(&Builtin::CLight);
        let all_builtins: BTreeSet<Builtin> =
            outer_builtins.union(&loop_builtins).copied().collect();

        // Template declarations: what the nodes call, and the light kinds.
        let mut roots: BTreeSet<String> = BTreeSet::new();
        for n in evaluated.iter().chain(sel.loops.values().flatten()) {
            if let Op::Call { func } = &self.nodes[n].op {
                roots.insert(func.clone());
            }
        }
        let mut any_sampled = false;
        for &slot in &slots {
            let config = &lib.configs[slot];
            let kind = &lib.lights[config.kind];
            roots.insert(kind.struct_name.clone());
            match config
                .evaluation
                .as_ref()
                .and_then(|e| kind.evaluations.iter().find(|x| &x.name == e))
            {
                Some(e) => {
                    roots.insert(e.sample.clone());
                    any_sampled = true;
                }
                None if loop_builtins.contains(&Builtin::L) => {
                    roots.insert(kind.direction.clone());
                }
                None => {}
            }
        }
        if needs_c_light {
            for &slot in &slots {
                let config = &lib.configs[slot];
                let kind = &lib.lights[config.kind];
                if let (Some(d), Some(f)) = (&kind.distance, &config.falloff) {
                    if config.evaluation.is_none() {
                        roots.insert(d.clone());
                    }
                    roots.insert(lib.falloffs[f].function.clone());
                }
                for f in option_functions(kind, config) {
                    roots.insert(f.to_string());
                }
            }
        }
        let items = lib.closure(roots.iter().map(String::as_str));

        let mut out = Out {
            text: String::new(),
            origins: Vec::new(),
        };
        for &k in &kinds {
            let name = lib.lights[k].name.to_uppercase();
            out.push(
                Origin::Skeleton,
                &format!("const LIGHT_COUNT_{name}: u32 = {}u;\n", kind_total[k]),
            );
        }
        if !kinds.is_empty() {
            out.push(Origin::Skeleton, "\n");
        }
        for item in &items {
            out.push(Origin::Template(item.name.clone()), &item.text);
            out.push(Origin::Skeleton, "\n\n");
        }
        // Stage features: `stage` (pixel | vertex | flat) and `renormalize`
        // (normalise the interpolated normal again per pixel).
        let value_of = |name: &str| {
            self.material
                .feature(name)
                .map(|(i, f)| f.values[features.get(i).copied().unwrap_or(f.default)].as_str())
        };
        let stage = value_of("stage")
            .and_then(Stage::parse)
            .unwrap_or(Stage::Pixel);
        let renormalize = value_of("renormalize") != Some("false");
        if stage == Stage::Vertex {
            // VertexOutput (not VertexInput) carries the shaded colour.
            let at = SKELETON_TYPES.find("struct VertexOutput").unwrap_or(0);
            let (head, tail) = SKELETON_TYPES.split_at(at);
            let tail = tail.replacen(
                "    @location(1) normal: vec3<f32>,\n}",
                "    @location(1) normal: vec3<f32>,\n    @location(2) color: vec4<f32>,\n}",
                1,
            );
            out.push(Origin::Skeleton, &format!("{head}{tail}"));
        } else {
            out.push(Origin::Skeleton, SKELETON_TYPES);
        }
        if stage == Stage::Flat {
            out.push(Origin::Skeleton, FACE_NORMAL);
        }
        if any_sampled {
            out.push(Origin::Skeleton, TOWARDS);
        }
        let params = &self.material.params;
        let mut params_struct = String::new();
        if !params.is_empty() {
            params_struct.push_str("\nstruct MaterialParams {\n");
            for p in params.values() {
                let _ = writeln!(params_struct, "    {}: {},", p.name, p.ty.wgsl());
            }
            params_struct.push_str("}\n");
            out.push(Origin::Skeleton, &params_struct);
        }
        let mut hoisted_struct = String::new();
        if !plan.passed.is_empty() {
            hoisted_struct.push_str("\n// Material-rate values, evaluated once per parameter change.\nstruct Hoisted {\n");
            for n in &plan.passed {
                let _ = writeln!(hoisted_struct, "    {n}: {},", self.nodes[n].ty.wgsl());
            }
            hoisted_struct.push_str("}\n");
            out.push(Origin::Skeleton, &hoisted_struct);
        }
        let mut b = String::from("\n@group(0) @binding(0) var<uniform> frame: Frame;\n");
        for &k in &kinds {
            let kind = &lib.lights[k];
            let _ = writeln!(
                b,
                "@group(0) @binding({}) var<uniform> lights_{}: array<{}, LIGHT_COUNT_{}>;",
                1 + k,
                kind.name,
                kind.struct_name,
                kind.name.to_uppercase()
            );
        }
        if !params.is_empty() {
            b.push_str("@group(1) @binding(0) var<uniform> material: MaterialParams;\n");
        }
        if !plan.passed.is_empty() {
            b.push_str("@group(1) @binding(1) var<uniform> hoisted: Hoisted;\n");
        }
        b.push_str("@group(2) @binding(0) var<uniform> object: Object;\n\n");
        out.push(Origin::Skeleton, &b);
        let mut f = match stage {
            Stage::Vertex => {
                out.push(Origin::Skeleton, VERTEX_LIT_MAIN);
                String::from("\nfn glaze_shade(in: VertexOutput) -> vec4<f32> {\n")
            }
            _ => {
                out.push(Origin::Skeleton, VERTEX_MAIN);
                format!("\n{FRAGMENT_SIGNATURE}")
            }
        };
        if all_builtins.contains(&Builtin::N) {
            match (stage, renormalize) {
                (Stage::Flat, _) => {
                    f.push_str("    let n = glaze_face_normal(in.world_pos, in.normal);\n")
                }
                // Interpolation shortens unit vectors: normalise again per pixel.
                (_, true) => f.push_str("    let n = glaze_unit(in.normal);\n"),
                (_, false) => f.push_str("    let n = in.normal;\n"),
            }
        }
        if all_builtins.contains(&Builtin::P)
            || all_builtins.contains(&Builtin::V)
            || !kinds.is_empty()
        {
            f.push_str("    let p = in.world_pos;\n");
        }
        if all_builtins.contains(&Builtin::V) {
            f.push_str("    let v = normalize(frame.eye - p);\n");
        }
        out.push(Origin::Skeleton, &f);
        let mut per_light = Vec::new();
        for name in &sel.outer {
            let node = &self.nodes[name];
            match &node.op {
                Op::Call { .. } if folded.contains_key(name) => {
                    if render_reads.contains(name) {
                        let line = format!("    let node_{name} = {};\n", folded[name]);
                        out.push(Origin::Node(name.clone()), &line);
                    }
                }
                Op::Call { .. } if is_hoisted(name) => {
                    if plan.passed.contains(name) {
                        let line = format!("    let node_{name} = hoisted.{name};\n");
                        out.push(Origin::Node(name.clone()), &line);
                    }
                }
                Op::Call { .. } => {
                    let line = self.node_line(name, features, "    ");
                    out.push(Origin::Node(name.clone()), &line);
                }
                Op::SumLights { term } => {
                    let body = &sel.loops[name];
                    let zero = node.ty.zero();
                    if kinds.is_empty() {
                        out.push(
                            Origin::Node(name.clone()),
                            &format!("    let node_{name} = {zero};\n"),
                        );
                        continue;
                    }
                    out.push(
                        Origin::Node(name.clone()),
                        &format!("    var node_{name} = {zero};\n"),
                    );
                    let term_wgsl = self.arg_wgsl(&Arg::Node(term.clone()), features);
                    let uses = self.builtins_of(body, features);
                    for &slot in &slots {
                        let config = &lib.configs[slot];
                        let kind = &lib.lights[config.kind];
                        let upper = kind.name.to_uppercase();
                        let (start, end) = ranges[slot];
                        // A configuration that fills its kind's array loops
                        // to the count constant, as the seed's MAXLIGHTS.
                        let bounds = if start == 0 && end == kind_total[config.kind] {
                            format!("var i = 0u; i < LIGHT_COUNT_{upper}; i += 1u")
                        } else {
                            format!("var i = {start}u; i < {end}u; i += 1u")
                        };
                        let sampled = config
                            .evaluation
                            .as_ref()
                            .and_then(|e| kind.evaluations.iter().find(|x| &x.name == e));
                        let mut s = format!(
                            "    for ({bounds}) {{\n        let light = lights_{}[i];\n",
                            kind.name
                        );
                        // A sampled evaluation runs the body once per sample
                        // point, each a point light with 1/N of the colour.
                        let ind = if sampled.is_some() {
                            "            "
                        } else {
                            "        "
                        };
                        let (to_light, dist) = match sampled {
                            Some(e) => {
                                let n = e.samples;
                                let _ = writeln!(
                                    s,
                                    "        for (var j = 0u; j < {n}u; j += 1u) {{\n            let q = {}(light, j, {n}u);",
                                    e.sample
                                );
                                (
                                    "glaze_towards(q, p)".to_string(),
                                    "length(q - p)".to_string(),
                                )
                            }
                            None => (
                                format!("{}(light, p)", kind.direction),
                                kind.distance
                                    .as_ref()
                                    .map(|d| format!("{d}(light, p)"))
                                    .unwrap_or_default(),
                            ),
                        };
                        if uses.contains(&Builtin::L) {
                            let _ = writeln!(s, "{ind}let l = {to_light};");
                        }
                        if uses.contains(&Builtin::CLight) {
                            let mut factors = vec!["light.color".to_string()];
                            if let Some(e) = sampled {
                                factors.push(
                                    literal_wgsl(
                                        &[1.0 / e.samples as f64],
                                        &glaze_template::TypeRef::F32,
                                    )
                                    .unwrap_or_default(),
                                );
                            }
                            if let (Some(_), Some(fo)) = (&kind.distance, &config.falloff) {
                                let fo = &lib.falloffs[fo];
                                let mut args = vec![dist.clone()];
                                if let Some((_, sig)) = lib.function(&fo.function) {
                                    args.extend(
                                        sig.params
                                            .iter()
                                            .skip(1)
                                            .map(|p| format!("light.{}", p.name)),
                                    );
                                }
                                factors.push(format!("{}({})", fo.function, args.join(", ")));
                            }
                            for f in option_functions(kind, config) {
                                factors.push(format!("{f}(light, p)"));
                            }
                            let _ = writeln!(s, "{ind}let c_light = {};", factors.join(" * "));
                        }
                        out.push(Origin::Skeleton, &s);
                        for n in body {
                            let line = self.node_line(n, features, ind);
                            out.push(Origin::Node(n.clone()), &line);
                        }
                        let close = if sampled.is_some() {
                            "        }\n    }\n"
                        } else {
                            "    }\n"
                        };
                        out.push(
                            Origin::Node(name.clone()),
                            &format!("{ind}node_{name} += {term_wgsl};\n{close}"),
                        );
                    }
                    for n in body {
                        if !per_light.contains(n) {
                            per_light.push(n.clone());
                        }
                    }
                }
            }
        }
        let output = self.arg_wgsl(&Arg::Node(self.output.clone()), features);
        let ret = match &self.nodes[&self.output].ty {
            glaze_template::TypeRef::VecF(4) => format!("    return {output};\n}}\n"),
            _ => format!("    return vec4<f32>({output}, 1.0);\n}}\n"),
        };
        out.push(Origin::Skeleton, &ret);

        let mut nodes: Vec<String> = Vec::new();
        for n in &sel.outer {
            if let Some(body) = sel.loops.get(n) {
                for b in body {
                    if !nodes.contains(b) {
                        nodes.push(b.clone());
                    }
                }
            }
            nodes.push(n.clone());
        }
        let hoist = (!plan.passed.is_empty())
            .then(|| self.hoist_code(&plan, features, &params_struct, &hoisted_struct, &folded));
        VariantCode {
            wgsl: out.text,
            origins: out.origins,
            nodes,
            per_light,
            items: items.iter().map(|i| i.name.clone()).collect(),
            lights: counts,
            hoist,
        }
    }
}
