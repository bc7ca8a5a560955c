//! Compiling one variant: its code generated from the material's graph
//! (`prepare` once per feature values and options, then each light
//! combination), validated by naga — or known from this build or the
//! cache —, translated to the build's targets, and recorded as the
//! manifest lists it.

use std::collections::BTreeMap;
use std::sync::Arc;
use std::sync::atomic::{AtomicUsize, Ordering};

use glaze_diag::{Diagnostic, ToDiagnostic};
use glaze_graph::{FRAGMENT_ENTRY, MaterialGraph, Origin, Prepared, VERTEX_ENTRY};
use glaze_key::{Count, VariantKey};
use glaze_material::Material;
use serde_json::Value;

use crate::cache::Cache;
use crate::facts::{Facts, HoistFacts, facts_of, hoisted_size};
use crate::manifest::{
    EntryPoints, HoistRecord, KeyLightRecord, KeyRecord, LightBindingRecord, LightLayout,
    TextureBindingRecord, VariantRecord, hex,
};
use crate::project::Project;
use crate::space::{Describe, VariantSpec};
use crate::targets::{Target, TargetFiles, translate};
use crate::validate::validate_shaped;

/// The uniform binding size every WebGPU device offers
/// (`maxUniformBufferBindingSize`): an exact light array past it would
/// not bind anywhere.
pub const MAX_UNIFORM_LIGHT_BYTES: u32 = 65536;

fn feature_json(m: &Material, values: &[usize]) -> BTreeMap<String, Value> {
    m.features
        .iter()
        .zip(values)
        .map(|(f, v)| {
            let value = if *v == glaze_key::ANY_VALUE {
                Value::String(crate::space::ANY.into())
            } else if f.is_bool {
                Value::Bool(*v == 1)
            } else {
                Value::String(f.values[*v].clone())
            };
            (f.name.clone(), value)
        })
        .collect()
}

/// One compiled variant: its manifest record, its WGSL, and the uniform
/// layouts a runtime needs to fill its buffers.
#[derive(Clone, Debug)]
pub struct CompiledVariant {
    pub key: VariantKey,
    pub record: VariantRecord,
    pub wgsl: String,
    /// The hoist compute shader, when the variant hoists nodes: carried by
    /// the first variant of a build to record it (the output stores each
    /// shader once; `compile_variant` always carries it).
    pub hoist_wgsl: Option<String>,
    /// naga's IR of `wgsl`, as validated (`CompileContext::keep_modules`:
    /// a runtime's miss hands it to wgpu instead of text to parse again).
    pub module: Option<Arc<naga::Module>>,
    /// What naga's IR says of the shader, shared with every variant of
    /// equal facts (`CompileContext::facts`).
    pub(crate) facts: Arc<Facts>,
    /// Cross-compiled files, path → bytes (the variant's and its hoist
    /// shader's).
    pub files: BTreeMap<String, Vec<u8>>,
    /// Whether this build validated it (else it reused what an equal
    /// shader's validation established).
    pub validated: bool,
}

impl CompiledVariant {
    /// Offset and size of each `MaterialParams` member, and the struct's size.
    pub fn param_layout(&self) -> (&[(String, u32, u32)], u32) {
        match &self.facts.params {
            Some((m, s)) => (m, *s),
            None => (&[], 0),
        }
    }

    /// Layout of each light kind's struct in this variant (kinds with
    /// count > 0 and a light sum only).
    pub fn light_layouts(&self) -> &[LightLayout] {
        &self.facts.light_layouts
    }
}

/// Hoist compute shaders already validated in this build, by hash, with
/// the size of their `Hoisted` struct. Shared by the build's threads.
#[derive(Debug, Default)]
pub struct HoistShaders(std::sync::Mutex<std::collections::HashMap<String, u32>>);

/// What the variants of one build share: the hoist shaders validated so
/// far, the cache, and counts of what was validated and what reused.
#[derive(Debug, Default)]
pub struct CompileContext<'a> {
    pub hoists: HoistShaders,
    /// Variant shaders validated in this build, by the hash of their WGSL:
    /// equal variants (a feature that changes nothing) validate once.
    pub seen: std::sync::Mutex<std::collections::HashMap<u128, Arc<Facts>>>,
    /// Each distinct `Facts` of this build, once: most variants of a
    /// project share a handful (their parameter and light layouts), so a
    /// variant holds a reference, not a copy of some twenty strings.
    pub facts: std::sync::Mutex<std::collections::HashSet<Arc<Facts>>>,
    /// Shaders translated in this build, by WGSL hash and target: a hoist
    /// shader shared by a material's variants, or equal variants, are
    /// translated once even without a cache.
    pub translated: std::sync::Mutex<std::collections::HashMap<(u128, Target), TargetFiles>>,
    pub cache: Option<&'a Cache>,
    /// The shapes `compile_one` parses and reuses: each once for all its
    /// light counts. `build` does not use them: it gives each run of light
    /// combinations its own (`compile_prepared`'s `shapes`), freed with the
    /// run.
    pub shapes: crate::Shapes,
    /// Languages to write besides WGSL.
    pub targets: &'a [Target],
    /// Keep each compiled variant's validated IR (`CompiledVariant::module`):
    /// one variant's for a runtime, never a whole build's.
    pub keep_modules: bool,
    pub validated: AtomicUsize,
    pub reused: AtomicUsize,
}

impl CompileContext<'_> {
    /// `facts` as held by this build: an equal value seen before is shared.
    fn intern(&self, facts: Facts) -> Arc<Facts> {
        let Ok(mut set) = self.facts.lock() else {
            return Arc::new(facts);
        };
        if let Some(f) = set.get(&facts) {
            return f.clone();
        }
        let f = Arc::new(facts);
        set.insert(f.clone());
        f
    }
}

/// Generates and validates one variant.
pub fn compile_one(
    project: &Project,
    graph: &MaterialGraph<'_>,
    spec: &VariantSpec,
    hoist: bool,
    ctx: &CompileContext<'_>,
) -> Result<CompiledVariant, Diagnostic> {
    compile_prepared(
        project,
        &prepare(graph, spec, hoist),
        spec,
        &ctx.shapes,
        ctx,
    )
}

/// What `spec`'s code depends on besides its lights: shared by every
/// light combination of its material at its feature values and options.
pub fn prepare<'g>(graph: &'g MaterialGraph<'g>, spec: &VariantSpec, hoist: bool) -> Prepared<'g> {
    graph.prepare(
        &spec.features,
        &glaze_graph::GenerateOptions {
            hoist,
            workflow: spec.key.workflow(),
            output: spec.output,
        },
    )
}

/// As `compile_one`, from the variant's prepared code (`prepare` of a
/// spec with the same material, features, workflow and output), making
/// its module from `shapes` where it can (`ctx.shapes` is not used).
pub fn compile_prepared(
    project: &Project,
    prepared: &Prepared<'_>,
    spec: &VariantSpec,
    shapes: &crate::Shapes,
    ctx: &CompileContext<'_>,
) -> Result<CompiledVariant, Diagnostic> {
    debug_assert_eq!(prepared.features(), &spec.features[..]);
    debug_assert_eq!(prepared.output(), spec.output);
    let graph = prepared.graph();
    let m = graph.material;
    let code = prepared.generate(&spec.lights);
    let described = Describe::spec(m, &project.library, spec).to_string();
    let locate = |o: &Origin| match o {
        Origin::Node(n) => m.nodes.get(n).map(|n| n.loc.clone()),
        Origin::Template(t) => project.library.item(t).map(|i| i.loc.clone()),
        Origin::Skeleton => None,
    };
    let validate =
        || validate_shaped(shapes, &code, &described, locate).map_err(|e| e.to_diagnostic());
    let id = xxhash_rust::xxh3::xxh3_128(code.wgsl.as_bytes());
    let (facts, mut module) = variant_facts(project, ctx, id, &code.wgsl, validate)?;
    let fresh = module.is_some();
    let hash = hex(id);
    let mut files = BTreeMap::new();
    let variant_targets =
        target_files(ctx, id, &code.wgsl, &mut module, validate).map_err(|e| bug(&described, e))?;
    let variant_paths = file_paths(&hash, &variant_targets, &mut files);
    if let Ok(mut m) = ctx.seen.lock() {
        m.entry(id).or_insert_with(|| facts.clone());
    }
    let (hoist_record, carry_hoist) = match &code.hoist {
        None => (None, false),
        Some(h) => {
            let (record, carry) = hoist_record(ctx, h, &described, locate, &mut files)?;
            (Some(record), carry)
        }
    };
    check_uniform_lights(project, m, &code, &facts, &described)?;
    let lib = &project.library;
    let (lights, light_configs) = light_totals(lib, &spec.lights);
    // An ubershader records its own parameter layout (it ends in its
    // feature values).
    let uber_params = facts.params.as_ref().filter(|_| prepared.is_ubershader());
    Ok(CompiledVariant {
        key: spec.key,
        record: VariantRecord {
            material: m.name.clone(),
            workflow: lib.workflow_label(spec.key.workflow()),
            output: spec.output.name().into(),
            key: KeyRecord {
                material: spec.key.material,
                features: spec.key.features,
                workflow: spec.key.workflow,
                output: spec.key.output,
                lights: spec
                    .key
                    .lights
                    .iter()
                    .map(|(slot, count)| KeyLightRecord {
                        config: lib.configs[slot].label.clone(),
                        slot,
                        count,
                    })
                    .collect(),
            },
            features: feature_json(m, &spec.features),
            lights,
            light_configs,
            light_bindings: light_bindings(lib, &code, &facts),
            light_sums: code.interface.light_sums,
            shadows: code.interface.shadows,
            textures: code
                .interface
                .textures
                .iter()
                .map(|t| TextureBindingRecord {
                    name: t.name.clone(),
                    texture: t.texture,
                    sampler: t.sampler,
                })
                .collect(),
            attributes: {
                let a = code.interface.attributes;
                [(a.uv, "uv"), (a.tangent, "tangent")]
                    .into_iter()
                    .filter(|(on, _)| *on)
                    .map(|(_, n)| n.to_string())
                    .collect()
            },
            params_size: uber_params.map(|(_, size)| *size),
            features_offset: uber_params.and_then(|(members, _)| {
                members
                    .iter()
                    .find(|(n, ..)| n == glaze_graph::FEATURES_MEMBER)
                    .map(|(_, offset, _)| *offset)
            }),
            wgsl: format!("shaders/{hash}.wgsl"),
            hash,
            entry_points: EntryPoints {
                vertex: VERTEX_ENTRY.into(),
                fragment: FRAGMENT_ENTRY.into(),
            },
            nodes: code.nodes.clone(),
            per_light: code.per_light.clone(),
            rates: {
                // At the variant's features: what it folds and hoists by.
                let all = prepared.rates();
                code.nodes
                    .iter()
                    .filter_map(|n| all.get(n).map(|r| (n.clone(), r.name().to_string())))
                    .collect()
            },
            templates: code.items.clone(),
            hoist: hoist_record,
            targets: variant_paths,
        },
        hoist_wgsl: code
            .hoist
            .as_ref()
            .filter(|_| carry_hoist)
            .map(|h| h.wgsl.clone()),
        wgsl: code.wgsl,
        module: module
            .filter(|_| ctx.keep_modules)
            .map(|(m, _)| Arc::new(m)),
        facts,
        files,
        validated: fresh,
    })
}

type Validated = (naga::Module, naga::valid::ModuleInfo);

/// A shader that failed where only a bug can make it fail (a backend, a
/// second validation of a validated module).
fn bug(what: &str, e: String) -> Diagnostic {
    Diagnostic::error().with_message(format!(
        "{what}: {e} (a bug in glaze or naga, please report it)"
    ))
}

/// What naga's IR says of a variant's shader: from this build or the cache
/// when this exact WGSL was validated before (no module), else validated
/// now (and its module returned, for the targets).
fn variant_facts(
    project: &Project,
    ctx: &CompileContext<'_>,
    id: u128,
    wgsl: &str,
    validate: impl FnOnce() -> Result<Validated, Diagnostic>,
) -> Result<(Arc<Facts>, Option<Validated>), Diagnostic> {
    let seen = ctx.seen.lock().ok().and_then(|m| m.get(&id).cloned());
    let known = seen.or_else(|| {
        ctx.cache
            .and_then(|c| c.get::<Facts>("variant", wgsl))
            .map(|f| ctx.intern(f))
    });
    if let Some(f) = known {
        ctx.reused.fetch_add(1, Ordering::Relaxed);
        return Ok((f, None));
    }
    let m = validate()?;
    let f = facts_of(&project.library, &m.0);
    if let Some(c) = ctx.cache {
        c.put("variant", wgsl, &f);
    }
    ctx.validated.fetch_add(1, Ordering::Relaxed);
    Ok((ctx.intern(f), Some(m)))
}

/// A variant's hoist shader as the manifest records it, validated once
/// per build (and once at all, with a cache): a material's hoist shader
/// is the same at every light count. Also whether this variant is the
/// first to record it, and so carries its text to the output (the others
/// of the material's run need not copy it).
fn hoist_record(
    ctx: &CompileContext<'_>,
    h: &glaze_graph::HoistCode,
    described: &str,
    locate: impl Fn(&Origin) -> Option<glaze_diag::Loc> + Copy,
    files: &mut BTreeMap<String, Vec<u8>>,
) -> Result<(HoistRecord, bool), Diagnostic> {
    let hoist_id = xxhash_rust::xxh3::xxh3_128(h.wgsl.as_bytes());
    let hash = hex(hoist_id);
    let name = format!("{described} (hoist)");
    let validate = || {
        crate::validate::validate_source(&h.wgsl, |_| Origin::Skeleton, &name, locate)
            .map_err(|e| e.to_diagnostic())
    };
    let known = ctx.hoists.0.lock().ok().and_then(|m| m.get(&hash).copied());
    let cached = || {
        ctx.cache
            .and_then(|c| c.get::<HoistFacts>("hoist", &h.wgsl))
            .map(|f| f.size)
    };
    let size = match known.or_else(cached) {
        Some(size) => size,
        None => {
            let size = hoisted_size(&validate()?.0);
            if let Some(c) = ctx.cache {
                c.put("hoist", &h.wgsl, &HoistFacts { size });
            }
            size
        }
    };
    let carry = ctx
        .hoists
        .0
        .lock()
        .map_or(true, |mut m| m.insert(hash.clone(), size).is_none());
    let targets =
        target_files(ctx, hoist_id, &h.wgsl, &mut None, validate).map_err(|e| bug(&name, e))?;
    Ok((
        HoistRecord {
            size,
            targets: file_paths(&hash, &targets, files),
            wgsl: format!("shaders/{hash}.wgsl"),
            hash,
            entry_point: glaze_graph::HOIST_ENTRY.into(),
            members: h.members.iter().map(|(n, _)| n.clone()).collect(),
            nodes: h.nodes.clone(),
            templates: h.items.clone(),
        },
        carry,
    ))
}

/// An exact light array is a uniform: it must fit the binding size every
/// device offers (located at the material's `specialize_up_to` when that
/// made it this large).
fn check_uniform_lights(
    project: &Project,
    m: &Material,
    code: &glaze_graph::VariantCode,
    facts: &Facts,
    described: &str,
) -> Result<(), Diagnostic> {
    let lib = &project.library;
    for b in code.interface.lights.iter().filter(|b| !b.dynamic) {
        let kind = &lib.lights[b.kind];
        let stride = facts
            .light_layouts
            .iter()
            .find(|l| l.kind == kind.name)
            .map_or(0, |l| l.stride);
        if b.len as u64 * stride as u64 > MAX_UNIFORM_LIGHT_BYTES as u64 {
            let mut d = Diagnostic::error().with_message(format!(
                "{described}: {} {} lights of {stride} bytes exceed the {MAX_UNIFORM_LIGHT_BYTES}-byte uniform binding every device offers",
                b.len, kind.name
            ));
            if let Some((n, loc)) = &m.lights.specialize_up_to {
                d = d.with_labels(vec![loc.primary(format!(
                    "`specialize_up_to = {n}` makes exact variants this large"
                ))]);
            }
            return Err(d.with_notes(vec![format!(
                "lower `specialize_up_to` to at most {}: above it the lights go to a storage buffer",
                MAX_UNIFORM_LIGHT_BYTES / stride.max(1)
            )]));
        }
    }
    Ok(())
}

/// Per light kind the variant's total count (every kind listed), and per
/// configuration in use its count: what the variant is looked up by — the
/// key's lights (a variant whose light sum was pruned still has them).
fn light_totals(
    lib: &glaze_template::Library,
    lights: &[(usize, Count)],
) -> (BTreeMap<String, Count>, BTreeMap<String, Count>) {
    let mut totals: BTreeMap<String, Count> = lib
        .lights
        .iter()
        .map(|k| (k.name.clone(), Count::Exact(0)))
        .collect();
    let mut configs = BTreeMap::new();
    for &(slot, c) in lights {
        let kind = &lib.lights[lib.configs[slot].kind].name;
        let total = totals.entry(kind.clone()).or_insert(Count::Exact(0));
        *total = match (*total, c) {
            (Count::Exact(a), Count::Exact(b)) => Count::Exact(a + b),
            _ => Count::Dynamic,
        };
        configs.insert(lib.configs[slot].label.clone(), c);
    }
    (totals, configs)
}

/// How each light kind with lights is bound, as the manifest records it.
fn light_bindings(
    lib: &glaze_template::Library,
    code: &glaze_graph::VariantCode,
    facts: &Facts,
) -> Vec<LightBindingRecord> {
    code.interface
        .lights
        .iter()
        .map(|b| {
            let kind = &lib.lights[b.kind];
            LightBindingRecord {
                kind: kind.name.clone(),
                binding: b.binding,
                dynamic: b.dynamic,
                len: b.len,
                configs: b
                    .configs
                    .iter()
                    .map(|(s, _)| lib.configs[*s].label.clone())
                    .collect(),
                lights_offset: if b.dynamic {
                    facts
                        .storage_offsets
                        .iter()
                        .find(|(k, _)| *k == kind.name)
                        .map_or(0, |(_, o)| *o)
                } else {
                    0
                },
            }
        })
        .collect()
}

/// A shader's files in each of the build's targets: from the cache, else
/// written by naga's backends from `module` (validated now if `None`).
/// `id` is `wgsl`'s xxh3-128 hash.
fn target_files(
    ctx: &CompileContext<'_>,
    id: u128,
    wgsl: &str,
    module: &mut Option<Validated>,
    validate: impl FnOnce() -> Result<Validated, Diagnostic>,
) -> Result<BTreeMap<String, TargetFiles>, String> {
    let mut out = BTreeMap::new();
    let mut validate = Some(validate);
    for &t in ctx.targets {
        let kind = format!("target {}", t.name());
        let known = ctx
            .translated
            .lock()
            .ok()
            .and_then(|m| m.get(&(id, t)).cloned())
            .or_else(|| {
                // Only files of this target's suffixes: an entry never
                // names what is written (a `.wgsl` would overwrite the
                // validated shader).
                ctx.cache
                    .and_then(|c| c.get::<TargetFiles>(&kind, wgsl))
                    .filter(|f| {
                        !f.is_empty() && f.iter().all(|(s, _)| t.suffixes().contains(&s.as_str()))
                    })
            });
        if let Some(f) = known {
            out.insert(t.name().to_string(), f);
            continue;
        }
        if module.is_none() {
            let v = validate.take().expect("validated once");
            *module = Some(v().map_err(|d| d.message)?);
        }
        let (m, info) = module.as_ref().expect("validated above");
        let f = translate(m, info, t).map_err(|e| format!("naga's {} backend: {e}", t.name()))?;
        if let Some(c) = ctx.cache {
            c.put(&kind, wgsl, &f);
        }
        if let Ok(mut m) = ctx.translated.lock() {
            m.insert((id, t), f.clone());
        }
        out.insert(t.name().to_string(), f);
    }
    Ok(out)
}

/// The manifest's paths of a shader's target files (`shaders/<hash><suffix>`),
/// their bytes added to `files`.
fn file_paths(
    hash: &str,
    targets: &BTreeMap<String, TargetFiles>,
    files: &mut BTreeMap<String, Vec<u8>>,
) -> BTreeMap<String, Vec<String>> {
    targets
        .iter()
        .map(|(t, fs)| {
            let paths = fs
                .iter()
                .map(|(suffix, bytes)| {
                    let p = format!("shaders/{hash}{suffix}");
                    files.insert(p.clone(), bytes.clone());
                    p
                })
                .collect();
            (t.clone(), paths)
        })
        .collect()
}

impl VariantSpec {
    /// The opaque, linear variant of a concrete material by name, for
    /// feature value indices and `(slot, count)` lights (tools and tests;
    /// a runtime computes its keys with `KeySpace`). `None` if the project
    /// has no such concrete material or the lights do not fit a key.
    pub fn named(
        project: &Project,
        material: &str,
        features: Vec<usize>,
        lights: &[(usize, Count)],
    ) -> Option<Self> {
        let index = project.materials.concrete_index(material)?;
        let m = project.materials.get(material)?;
        let key = VariantKey::new(
            VariantKey::material_index(index).ok()?,
            m.pack_features(&features),
            glaze_key::LightKey::new(lights.iter().copied()).ok()?,
        );
        Some(Self::new(
            key,
            features,
            glaze_graph::FragmentOutput::Opaque,
        ))
    }
}

/// Compiles one variant in-process, as a runtime does on a cache miss.
/// The spec is the runtime's request with the key it computed once
/// (`KeySpace::spec`): the key's material is the concrete material's
/// index, its lights exact or dynamic as the key has them, its workflow
/// and output the variant's; `features` a value index per feature. A spec
/// whose parts disagree with its key, or with this project, is refused.
pub fn compile_variant(
    project: &Project,
    spec: &VariantSpec,
    hoist: bool,
) -> Result<CompiledVariant, Vec<Diagnostic>> {
    let ctx = CompileContext {
        shapes: crate::Shapes::alone(),
        keep_modules: true,
        ..Default::default()
    };
    compile_spec(project, spec, hoist, &ctx)
}

/// As `compile_variant`, in a context of the caller's (its targets, its
/// cache, what it keeps).
pub(crate) fn compile_spec(
    project: &Project,
    spec: &VariantSpec,
    hoist: bool,
    ctx: &CompileContext<'_>,
) -> Result<CompiledVariant, Vec<Diagnostic>> {
    let error = |message: String| vec![Diagnostic::error().with_message(message)];
    let index = spec.key.material;
    let m = project
        .materials
        .concrete()
        .nth(index as usize)
        .ok_or_else(|| error(format!("no concrete material has index {index}")))?;
    let name = &m.name;
    if spec.features.len() != m.features.len()
        || spec
            .features
            .iter()
            .zip(&m.features)
            .any(|(v, f)| *v >= f.values.len() && *v != glaze_key::ANY_VALUE)
    {
        return Err(error(format!(
            "material `{name}` has {} feature axes; the feature values given do not fit them",
            m.features.len()
        )));
    }
    let lights: Vec<(usize, Count)> = spec.key.lights.iter().collect();
    if m.pack_features(&spec.features) != spec.key.features
        || lights != spec.lights
        || spec.output.index() != spec.key.form()
        || spec.features.contains(&glaze_key::ANY_VALUE) != spec.key.any_features()
    {
        return Err(error(format!(
            "a request for material `{name}` whose features, lights or output differ from its key"
        )));
    }
    let workflow = spec.key.workflow();
    if workflow != glaze_key::Workflow::Linear
        && project.library.workflow_encoding(workflow).is_none()
    {
        return Err(error(format!(
            "library.toml has no encoding {} (the key's workflow {})",
            workflow.encoding().unwrap_or(0),
            spec.key.workflow
        )));
    }
    let graph = project.graph(m).map_err(|e| {
        e.iter()
            .map(ToDiagnostic::to_diagnostic)
            .collect::<Vec<_>>()
    })?;
    if let Some((axis, _)) = graph
        .dynamic_axes()
        .iter()
        .zip(&spec.features)
        .enumerate()
        .find(|(_, (d, v))| !**d && **v == glaze_key::ANY_VALUE)
    {
        return Err(error(format!(
            "feature `{}` of material `{name}` changes bindings or outputs, so an ubershader cannot read it at run time",
            m.features[axis].name
        )));
    }
    compile_one(project, &graph, spec, hoist, ctx).map_err(|d| vec![d])
}
