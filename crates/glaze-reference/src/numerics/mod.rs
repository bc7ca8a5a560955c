//! `glaze check --numerics`: a material's own variant code run over the
//! hard cases — a light on the shaded point, grazing and behind it,
//! huge and tiny intensities and distances, every light field at the ends
//! of its range, degenerate cones and zero-size lights, the eye on the
//! point, unnormalised and zero normals, every parameter at its declared
//! min and max — in f32 as the GPU computes it and in f64, for every
//! feature combination and light configuration the material takes.
//!
//! A finding is a NaN or infinity in the f32 result (located at the
//! expression where the first one that reached the result was born), one
//! in the f64 result (the formula itself is undefined there), or an f32
//! result far from the f64 one. The cases are scenes (one object, one
//! light) read by the scene parser: what no scene can express — a
//! negative colour, a zero-length direction — is counted as unreachable,
//! never run.

use std::collections::BTreeMap;

use glam::{DVec3, DVec4};
use glaze_compile::{KeySpace, Project};
use glaze_diag::Loc;
use glaze_graph::Origin;
use glaze_interp::Precision;
use glaze_scene::{Scene, SceneContext, parse_scene};
use glaze_template::LightConfig;
use rayon::prelude::*;

use crate::error::ReferenceError;
use crate::program::{Program, Shaded};
use crate::texture::Attributes;
use crate::trace::Tri;

mod cases;

use cases::{Case, cases, light_keys, param_cases, scene_text};

/// An f32 result is far from the f64 one when a colour channel differs by
/// more than this fraction of the largest f64 colour channel (at least
/// `FAR_FLOOR`), or alpha by more than this:
/// f32's own rounding through a shading chain is ~1e-6, a highlight's
/// slope of 100 makes it 1e-4.
pub const FAR: f64 = 1e-3;
/// Colour differences below this are never far: a millionth is 300 times
/// below the smallest linear step that changes an 8-bit sRGB code.
pub const FAR_FLOOR: f64 = 1e-6;

/// What a case showed.
#[derive(Clone, Debug, PartialEq)]
pub enum Problem {
    /// The f32 result holds a NaN or an infinity.
    NonFinite { value: String },
    /// The f64 result does: the formula is undefined at the case.
    ReferenceNonFinite { value: String },
    /// The f32 result is finite but far from the f64 one.
    Far { f32: Vec<f64>, f64: Vec<f64> },
}

/// Where a finding's first non-finite value was computed.
#[derive(Clone, Debug, PartialEq)]
pub struct Site {
    pub origin: Origin,
    /// The WGSL function it is in.
    pub function: String,
    /// In the user's file: the expression in a template, the node's entry
    /// in a material; `None` for glaze's own skeleton.
    pub loc: Option<Loc>,
    /// The expression's text.
    pub text: String,
}

#[derive(Clone, Debug)]
pub struct Finding {
    pub problem: Problem,
    /// The first case that showed it: `point:inverse_square: light on the
    /// shaded point (r = 0)`.
    pub case: String,
    /// The feature values, `name=value` comma-separated (empty without
    /// features).
    pub features: String,
    pub site: Option<Site>,
    /// How many cases showed the same kind of problem at the same site.
    pub count: usize,
}

#[derive(Clone, Debug, Default)]
pub struct NumericsReport {
    pub material: String,
    pub combinations: usize,
    /// Light configurations run (`none` for a material without lights).
    pub configurations: Vec<String>,
    /// Cases evaluated in both precisions.
    pub cases: usize,
    /// Case scenes the scene format rejects: no scene reaches them.
    pub unreachable: usize,
    /// What could not be interpreted (a derivative, a shadow map), with how
    /// many variants it stopped.
    pub not_evaluated: BTreeMap<String, usize>,
    pub findings: Vec<Finding>,
    /// The largest f32-against-f64 difference of the cases without a
    /// finding, relative to their largest channel.
    pub worst: f64,
}

/// The combinations whose axes in `hold` have the held value; an unknown
/// axis or value is an error naming what exists.
fn held(
    m: &glaze_material::Material,
    combos: Vec<Vec<usize>>,
    hold: &[(String, String)],
) -> Result<Vec<Vec<usize>>, ReferenceError> {
    let mut fixed = Vec::new();
    for (name, value) in hold {
        let Some((axis, f)) = m.feature(name) else {
            let axes: Vec<&str> = m.features.iter().map(|f| f.name.as_str()).collect();
            return Err(ReferenceError::UnknownFeature(format!(
                "material `{}` has no feature `{name}` (its features: {})",
                m.name,
                if axes.is_empty() {
                    "none".into()
                } else {
                    axes.join(", ")
                }
            )));
        };
        let Some(v) = f.values.iter().position(|x| x == value) else {
            return Err(ReferenceError::UnknownFeature(format!(
                "feature `{name}` of `{}` has no value `{value}` (its values: {})",
                m.name,
                f.values.join(", ")
            )));
        };
        fixed.push((axis, v));
    }
    Ok(combos
        .into_iter()
        .filter(|c| fixed.iter().all(|&(a, v)| c[a] == v))
        .collect())
}

/// The unshadowed light configurations `m` takes (`[None]`: it takes no
/// light).
fn light_configs<'a>(
    lib: &'a glaze_template::Library,
    m: &glaze_material::Material,
) -> Vec<Option<&'a LightConfig>> {
    let takes = |kind: &str| {
        m.lights
            .kinds
            .as_ref()
            .is_none_or(|ks| ks.iter().any(|k| k.name == kind))
    };
    let configs: Vec<Option<&LightConfig>> = lib
        .configs
        .iter()
        .filter(|c| c.shadow.is_none() && takes(&lib.lights[c.kind].name))
        .map(Some)
        .collect();
    if m.lights.max == Some(0) || configs.is_empty() {
        vec![None]
    } else {
        configs
    }
}

/// The struct fields and options of configuration `c`'s light kind.
type KindOf<'a> = (
    Option<&'a str>,
    Vec<(String, glaze_template::TypeRef)>,
    Vec<(String, String)>,
);

fn kind_of<'a>(lib: &'a glaze_template::Library, c: Option<&LightConfig>) -> KindOf<'a> {
    match c {
        Some(c) => {
            let k = &lib.lights[c.kind];
            let fields = lib
                .item(&k.struct_name)
                .map(|i| i.fields.clone())
                .unwrap_or_default();
            (Some(k.name.as_str()), fields, c.options.clone())
        }
        None => (None, Vec::new(), Vec::new()),
    }
}

/// A finding's identity: its kind, and its site (function and offset) or,
/// for a far value without one, its case.
type Key = (u8, String, usize);

/// One light configuration's cases, ready to run.
struct Prepared<'a> {
    config: Option<&'a LightConfig>,
    kind: Option<&'a str>,
    fields: Vec<(String, glaze_template::TypeRef)>,
    options: Vec<(String, String)>,
    all: Vec<Case>,
    /// The lit base case's scene, textures loaded.
    base: Option<Scene>,
}

impl Prepared<'_> {
    /// Case `i` as a scene, if the scene format can express it.
    fn parse(
        &self,
        sources: &mut glaze_diag::Sources,
        cx: &SceneContext<'_>,
        material: &str,
        i: usize,
    ) -> Option<Scene> {
        let case = &self.all[i];
        let light = self
            .config
            .zip(self.kind)
            .map(|(c, k)| light_keys(c, k, &self.fields, &self.options, case));
        let text = scene_text(material, case, light.as_deref());
        let file = sources.add(format!("<numerics: {}>", case.name), text);
        parse_scene(file, sources.text(file), cx).ok()
    }
}

/// What one (configuration, combination) showed.
#[derive(Default)]
struct JobOut {
    cases: usize,
    unreachable: usize,
    worst: f64,
    /// Why the variant could not be run (at most one).
    not_evaluated: Vec<String>,
    /// Every finding, in case order.
    findings: Vec<(Key, Finding)>,
}

/// What every job shares.
struct Ctx<'a> {
    project: &'a Project,
    m: &'a glaze_material::Material,
    keys: &'a KeySpace,
    cx: &'a SceneContext<'a>,
    material: &'a str,
    workflow: glaze_key::Workflow,
}

impl Ctx<'_> {
    /// The cases of configuration `p` under feature combination `combo`.
    fn run(&self, p: &Prepared<'_>, combo: &[usize]) -> JobOut {
        let mut out = JobOut::default();
        let Some(base) = &p.base else { return out };
        let (project, m) = (self.project, self.m);
        let mut scene = base.clone();
        scene.objects[0].features = combo.to_vec();
        let mut program = match Program::generate(project, self.keys, &scene, 0, self.workflow) {
            Ok(p) => p,
            Err(e) => {
                out.not_evaluated.push(reason(e));
                return out;
            }
        };
        let features: Vec<String> = m
            .features
            .iter()
            .zip(combo)
            .map(|(f, &v)| format!("{}={}", f.name, f.values[v]))
            .collect();
        let config_name = p.config.map_or("no light".to_string(), |c| c.id.clone());
        let mut sources = glaze_diag::Sources::default();
        for (i, case) in p.all.iter().enumerate() {
            let Some(mut s) = p.parse(&mut sources, self.cx, self.material, i) else {
                out.unreachable += 1;
                continue;
            };
            s.objects[0].features = combo.to_vec();
            s.objects[0].textures = base.objects[0].textures.clone();
            if program.refill(&s, &project.materials, 0).is_err() {
                out.unreachable += 1;
                continue;
            }
            let tri = Tri {
                p: [DVec3::ZERO; 3],
                n: [case.normal; 3],
                at: [Attributes {
                    uv: [0.5, 0.5],
                    tangent: DVec4::new(1.0, 0.0, 0.0, 1.0),
                }; 3],
                object: 0,
            };
            let b = DVec3::new(1.0, 0.0, 0.0);
            let (gpu, exact) = match (
                program.shade(Precision::F32, &s, &tri, b),
                program.shade(Precision::F64, &s, &tri, b),
            ) {
                (Ok(a), Ok(e)) => (a, e),
                (Err(e), _) | (_, Err(e)) => {
                    out.not_evaluated.push(reason(e));
                    return out;
                }
            };
            out.cases += 1;
            let Some((kind_of, problem, nf)) = judge(&gpu, &exact, &mut out.worst) else {
                continue;
            };
            let site = match nf {
                Some(nf) => Some(site(project, m, &program, &nf.function, nf.span)),
                // A far value: where f32 first strays from f64.
                None => first_stray(&program, &s, &tri, b)
                    .map(|span| site(project, m, &program, "", span)),
            };
            let key = match &site {
                Some(s) => (
                    kind_of,
                    s.function.clone(),
                    s.loc.as_ref().map_or(0, |l| l.range.start),
                ),
                None => (kind_of, case.name.clone(), usize::MAX),
            };
            out.findings.push((
                key,
                Finding {
                    problem,
                    case: format!("{config_name}: {}", case.name),
                    features: features.join(", "),
                    site,
                    count: 0,
                },
            ));
        }
        out
    }
}

/// Runs `material`'s hard cases, for every feature combination with the
/// axes in `hold` held to their given value.
pub fn check(
    project: &Project,
    material: &str,
    hold: &[(String, String)],
) -> Result<NumericsReport, ReferenceError> {
    let m = project
        .materials
        .get(material)
        .filter(|m| !m.is_abstract)
        .ok_or_else(|| ReferenceError::UnknownMaterial(material.into()))?;
    let lib = &project.library;
    let keys = crate::program::Programs::keys(project);
    let configs = light_configs(lib, m);
    let mut report = NumericsReport {
        material: material.into(),
        configurations: configs
            .iter()
            .map(|c| c.map_or("none".into(), |c| c.id.clone()))
            .collect(),
        ..NumericsReport::default()
    };
    let combos = held(m, m.combinations(), hold)?;
    report.combinations = combos.len();
    let cx = SceneContext {
        materials: &project.materials,
        library: lib,
    };
    // Each configuration's cases and lit base scene, once.
    let mut sources = glaze_diag::Sources::default();
    let mut prepared = Vec::new();
    for config in &configs {
        let (kind, fields, options) = kind_of(lib, *config);
        let mut all = cases(&fields, config.is_some());
        all.extend(param_cases(m));
        let mut prep = Prepared {
            config: *config,
            kind,
            fields,
            options,
            all,
            base: None,
        };
        let Some(mut base) = prep.parse(&mut sources, &cx, material, 0) else {
            report.unreachable += prep.all.len();
            continue;
        };
        if glaze_compile::textures::load_scene_textures(&project.sources, &mut base).is_err() {
            *report
                .not_evaluated
                .entry("its texture files do not load".into())
                .or_default() += combos.len();
            continue;
        }
        prep.base = Some(base);
        prepared.push(prep);
    }
    let Some(workflow) = prepared
        .first()
        .and_then(|p| p.base.as_ref())
        .map(|b| b.workflow(lib))
    else {
        return Ok(report);
    };
    let workflow =
        workflow.ok_or_else(|| ReferenceError::NoFormula("the scene's encoding".into()))?;
    // Every (configuration, combination) on its own, in parallel; merged
    // in that order, so the report is the same on any number of threads.
    let jobs: Vec<(&Prepared, &Vec<usize>)> = prepared
        .iter()
        .flat_map(|p| combos.iter().map(move |c| (p, c)))
        .collect();
    let ctx = Ctx {
        project,
        m,
        keys: &keys,
        cx: &cx,
        material,
        workflow,
    };
    let outs: Vec<JobOut> = jobs.par_iter().map(|(p, c)| ctx.run(p, c)).collect();
    // Findings are told once per kind and site (a far value, which has no
    // site, once per case), with how many cases showed them.
    let mut seen: BTreeMap<Key, usize> = BTreeMap::new();
    let mut keys_of = Vec::new();
    for out in outs {
        report.cases += out.cases;
        report.unreachable += out.unreachable;
        report.worst = report.worst.max(out.worst);
        for why in out.not_evaluated {
            *report.not_evaluated.entry(why).or_default() += 1;
        }
        for (key, finding) in out.findings {
            let count = seen.entry(key.clone()).or_default();
            *count += 1;
            if *count == 1 {
                keys_of.push(key);
                report.findings.push(finding);
            }
        }
    }
    for (f, key) in report.findings.iter_mut().zip(&keys_of) {
        f.count = seen[key];
    }
    Ok(report)
}

/// What a case's f32 and f64 results show, if anything: the kind (0 f32
/// non-finite, 1 f64 non-finite, 2 far), the problem and where the
/// non-finite value was born. A case without a problem raises `worst`.
fn judge<'a>(
    gpu: &'a Shaded,
    exact: &'a Shaded,
    worst: &mut f64,
) -> Option<(u8, Problem, Option<&'a glaze_interp::NonFinite>)> {
    let show = |v: &[f64]| {
        let v: Vec<String> = v.iter().map(|x| format!("{x:e}")).collect();
        format!("({})", v.join(", "))
    };
    let finite = |v: &[f64]| v.iter().all(|x| x.is_finite());
    if !finite(&gpu.output) {
        let value = show(&gpu.output);
        return Some((0, Problem::NonFinite { value }, gpu.non_finite.as_ref()));
    }
    if !finite(&exact.output) {
        let value = show(&exact.output);
        return Some((
            1,
            Problem::ReferenceNonFinite { value },
            exact.non_finite.as_ref(),
        ));
    }
    // Colour relative to its largest channel; alpha (a fourth channel) on
    // its own, in [0, 1].
    let rgb = exact.output.len().min(3);
    let scale = exact.output[..rgb]
        .iter()
        .fold(0.0f64, |a, x| a.max(x.abs()))
        .max(FAR_FLOOR / FAR);
    let diff = |r: std::ops::Range<usize>| {
        gpu.output[r.clone()]
            .iter()
            .zip(&exact.output[r])
            .fold(0.0f64, |a, (x, y)| a.max((x - y).abs()))
    };
    let d = (diff(0..rgb) / scale).max(diff(rgb..exact.output.len()));
    if d <= FAR {
        *worst = worst.max(d);
        return None;
    }
    let problem = Problem::Far {
        f32: gpu.output.clone(),
        f64: exact.output.clone(),
    };
    Some((2, problem, None))
}

/// The first expression whose f32 value is more than [`FAR`] (relative)
/// from its f64 value, running both precisions with a trace; `None` where
/// the two runs part ways (a branch taken differently) before any does.
fn first_stray(program: &Program, s: &Scene, tri: &Tri, b: DVec3) -> Option<naga::Span> {
    let (_, a) = program.shade_traced(Precision::F32, s, tri, b).ok()?;
    let (_, e) = program.shade_traced(Precision::F64, s, tri, b).ok()?;
    // A value a millionth of the largest its declaration has computed so
    // far is a rounding-level zero (cos(π/2) is 6e-17 in f64, -4e-8 in
    // f32): its relative error says nothing.
    let mut largest: BTreeMap<usize, f64> = BTreeMap::new();
    a.iter()
        .zip(&e)
        .take_while(|((sa, _), (se, _))| sa == se)
        .find(|((span, x), (_, y))| {
            let decl = span
                .to_range()
                .zip(program.origin_offset(*span))
                .map_or(0, |(r, (_, off))| r.start - off);
            let l = largest.entry(decl).or_default();
            let strays = x
                .iter()
                .zip(y.iter())
                .any(|(x, y)| y.abs() > 1e-6 * *l && (x - y).abs() > FAR * y.abs().max(1e-30));
            *l = y.iter().fold(*l, |m, v| m.max(v.abs()));
            strays
        })
        .map(|((span, _), _)| *span)
}

/// naga spans a built-in call (`dot(a, b)`) by its name alone: the range
/// grown to the call's closing parenthesis, so a message shows the call.
fn call_extent(src: &str, r: std::ops::Range<usize>) -> std::ops::Range<usize> {
    let name = src.get(r.clone()).unwrap_or("");
    let ident = !name.is_empty() && name.chars().all(|c| c.is_alphanumeric() || c == '_');
    if !ident || src.as_bytes().get(r.end) != Some(&b'(') {
        return r;
    }
    let mut depth = 0usize;
    for (i, c) in src[r.end..].char_indices() {
        match c {
            '(' => depth += 1,
            ')' => {
                depth -= 1;
                if depth == 0 {
                    return r.start..r.end + i + 1;
                }
            }
            ';' | '{' | '}' => break,
            _ => {}
        }
    }
    r
}

/// Why a variant was not run, without the "no formula" framing.
fn reason(e: ReferenceError) -> String {
    match e {
        ReferenceError::NoFormula(why) => why,
        other => other.to_string(),
    }
}

/// Where `nf` was computed, in the user's files.
fn site(
    project: &Project,
    m: &glaze_material::Material,
    program: &Program,
    function: &str,
    span: naga::Span,
) -> Site {
    let text = span
        .to_range()
        .map(|r| call_extent(&program.wgsl, r))
        .and_then(|r| program.wgsl.get(r))
        .unwrap_or("")
        .to_string();
    let (origin, loc) = match program.origin_offset(span) {
        Some((o @ Origin::Template(name), offset)) => {
            let loc = project.library.item(name).map(|item| {
                let file = project.sources.text(item.loc.file);
                // Verbatim copies map offset for offset; else the
                // declaration as a whole.
                let verbatim = file.get(item.loc.range.clone()) == Some(item.text.as_str());
                let start = item.loc.range.start + offset;
                if verbatim && start + text.len() <= item.loc.range.end {
                    Loc::new(item.loc.file, start..start + text.len().max(1))
                } else {
                    item.loc.clone()
                }
            });
            (o.clone(), loc)
        }
        Some((o @ Origin::Node(name), _)) => {
            let loc = m.nodes.get(name).map(|n| n.loc.clone());
            (o.clone(), loc)
        }
        Some((o, _)) => (o.clone(), None),
        None => (Origin::Skeleton, None),
    };
    Site {
        origin,
        function: function.to_string(),
        loc,
        text,
    }
}
