//! Building a project's variants in parallel, deduplicating identical
//! WGSL by content hash, and writing the manifest.

use std::collections::BTreeMap;

use glaze_diag::{Diagnostic, ToDiagnostic};
use glaze_graph::{FRAGMENT_ENTRY, MaterialGraph, Origin, Prepared, VERTEX_ENTRY};
use glaze_key::{Count, VariantKey};
use glaze_material::Material;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use serde_json::Value;

use std::sync::Arc;
use std::sync::atomic::{AtomicUsize, Ordering};

use crate::cache::{Cache, Facts, HoistFacts};
use crate::project::Project;
use crate::space::{Describe, LightSpec, SpaceError, Specialization, VariantSpec, enumerate};
use crate::targets::{Target, TargetFiles, translate};
use crate::validate::validate_shaped;

/// The uniform binding size every WebGPU device offers
/// (`maxUniformBufferBindingSize`): an exact light array past it would
/// not bind anywhere.
pub const MAX_UNIFORM_LIGHT_BYTES: u32 = 65536;

/// What to build.
#[derive(Clone, Debug)]
pub struct BuildOptions {
    pub lights: LightSpec,
    /// Build only these materials (all concrete ones when `None`).
    pub only: Option<Vec<String>>,
    /// Evaluate material-rate nodes once per parameter change (a compute
    /// shader) instead of per pixel; `false` is `glaze build --no-hoist`.
    pub hoist: bool,
    /// Which light counts are compile-time constants (`--specialize-up-to`).
    pub specialize: Specialization,
    /// The most variants a material without its own `max_variants` may
    /// span (`--max-variants`).
    pub max_variants: u64,
    /// Keep what validation established here between builds
    /// (`--cache DIR`): a shader validated before is not validated again.
    pub cache: Option<std::path::PathBuf>,
    /// Languages to write besides WGSL (`--target`).
    pub targets: Vec<Target>,
    /// Build only the `index`-th (from 0) of `count` contiguous parts of
    /// the variant list (`--shard K/N`); `merge` joins the parts.
    pub shard: Option<Shard>,
    /// Told of each variant done (a progress bar); changes no output.
    pub progress: Option<Progress>,
}

/// A callback told `(done, total)` as variants finish, from the build's
/// threads.
#[derive(Clone)]
pub struct Progress(pub std::sync::Arc<dyn Fn(usize, usize) + Send + Sync>);

impl std::fmt::Debug for Progress {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("Progress")
    }
}

/// One of `count` parts of a build.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Shard {
    /// From 0.
    pub index: u32,
    pub count: u32,
}

impl Shard {
    /// `K/N` with 1 ≤ K ≤ N.
    pub fn parse(s: &str) -> Result<Self, String> {
        let (k, n) = s
            .split_once('/')
            .ok_or_else(|| format!("`{s}` is not K/N"))?;
        let (k, n): (u32, u32) = (
            k.trim()
                .parse()
                .map_err(|_| format!("`{k}` is not a whole number"))?,
            n.trim()
                .parse()
                .map_err(|_| format!("`{n}` is not a whole number"))?,
        );
        if n == 0 || k == 0 || k > n {
            return Err(format!("shard {k}/{n}: K must be 1 to N"));
        }
        Ok(Self {
            index: k - 1,
            count: n,
        })
    }

    /// The part of `0..len` this shard builds: contiguous, so that the
    /// parts in order are the whole list in order.
    pub fn range(self, len: usize) -> std::ops::Range<usize> {
        let at = |i: u32| (len as u128 * i as u128 / self.count as u128) as usize;
        at(self.index)..at(self.index + 1)
    }
}

impl BuildOptions {
    /// Every concrete material at these light counts, hoisting, each
    /// material at its own specialisation threshold.
    pub fn new(lights: LightSpec) -> Self {
        Self {
            lights,
            only: None,
            hoist: true,
            specialize: Specialization::default(),
            max_variants: crate::space::DEFAULT_MAX_VARIANTS,
            cache: None,
            targets: Vec::new(),
            shard: None,
            progress: None,
        }
    }
}

/// One built variant, as the manifest lists it.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct VariantRecord {
    pub material: String,
    /// `linear`, or `encoded:<encoding>` (the encoded workflow).
    #[serde(default = "linear")]
    pub workflow: String,
    /// What the fragment stage writes: `opaque`, `premultiplied`, ... (a
    /// `glaze_graph::FragmentOutput` name).
    #[serde(default = "opaque")]
    pub output: String,
    pub key: KeyRecord,
    /// Axis name → value (`true`/`false` for booleans, else the value name).
    pub features: BTreeMap<String, Value>,
    /// Light kind → count (`"dynamic"` where counts are read at run
    /// time), every kind of the library listed.
    pub lights: BTreeMap<String, Count>,
    /// Light configuration (label) → count, for configurations in use:
    /// which falloff and options the lights of each kind have.
    pub light_configs: BTreeMap<String, Count>,
    /// How each light kind with lights is bound (group 0).
    pub light_bindings: Vec<LightBindingRecord>,
    /// How many light sums loop over the lights.
    pub light_sums: u32,
    /// It binds the shadow data and map (group 0, bindings 30 and 31).
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub shadows: bool,
    /// xxh3-128 of the WGSL, 32 hex digits.
    pub hash: String,
    /// Path of the WGSL file, relative to the output directory.
    pub wgsl: String,
    pub entry_points: EntryPoints,
    /// Material nodes in the variant, in evaluation order.
    pub nodes: Vec<String>,
    /// The nodes evaluated once per light.
    pub per_light: Vec<String>,
    /// Each node's frequency of evaluation (`constant`, `material`,
    /// `frame`, `object`, `vertex`, `pixel`).
    pub rates: BTreeMap<String, String>,
    /// Template declarations the variant includes.
    pub templates: Vec<String>,
    /// The material-rate nodes evaluated once per parameter change by a
    /// compute shader, when there are any.
    pub hoist: Option<HoistRecord>,
    /// The variant in other languages (`--target`): per target, its files.
    #[serde(default, skip_serializing_if = "BTreeMap::is_empty")]
    pub targets: BTreeMap<String, Vec<String>>,
}

/// A variant's hoist compute shader: it reads `MaterialParams` (group 0,
/// binding 0) and writes the struct `Hoisted` (binding 1, storage), which
/// the render variant reads as a uniform at group 1, binding 1.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct HoistRecord {
    /// Size in bytes of the struct `Hoisted`.
    pub size: u32,
    pub hash: String,
    pub wgsl: String,
    pub entry_point: String,
    /// Members of `Hoisted`, in order: the node values the render variant reads.
    pub members: Vec<String>,
    /// Every hoisted node (rate `material`).
    pub nodes: Vec<String>,
    pub templates: Vec<String>,
    /// The hoist shader in other languages (`--target`).
    #[serde(default, skip_serializing_if = "BTreeMap::is_empty")]
    pub targets: BTreeMap<String, Vec<String>>,
}

fn linear() -> String {
    "linear".into()
}

fn opaque() -> String {
    "opaque".into()
}

/// How one variant is compiled, beyond its features and lights.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct VariantOptions {
    /// Hoist material-rate nodes (`false`: `--no-hoist`).
    pub hoist: bool,
    /// The encoded workflow with this encoding; `None`: linear.
    pub encoded: Option<String>,
    /// What the fragment stage writes.
    pub output: glaze_graph::FragmentOutput,
}

impl VariantOptions {
    pub fn hoisted() -> Self {
        Self {
            hoist: true,
            encoded: None,
            output: glaze_graph::FragmentOutput::Opaque,
        }
    }
}

/// A variant key as the manifest spells it.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq, Eq)]
pub struct KeyRecord {
    pub material: u32,
    pub features: u64,
    #[serde(default)]
    pub workflow: u16,
    #[serde(default)]
    pub output: u16,
    pub lights: Vec<KeyLightRecord>,
}

#[derive(Clone, Debug, Serialize, Deserialize, PartialEq, Eq)]
pub struct KeyLightRecord {
    /// The configuration's label (`point`, `spot:windowed:frostbite`).
    pub config: String,
    pub slot: usize,
    pub count: Count,
}

/// How one light kind reaches a variant.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq, Eq)]
pub struct LightBindingRecord {
    pub kind: String,
    /// Group 0 binding.
    pub binding: u32,
    /// `true`: a read-only storage buffer, `counts: array<u32, N>` (one
    /// per entry of `configs`, at offset 0) and then the lights from
    /// `lights_offset`; `false`: a uniform `array<Light, len>`.
    pub dynamic: bool,
    /// Exact bindings: the array length.
    pub len: u32,
    /// Labels of the kind's configurations, in the order of the lights
    /// (and of `counts`).
    pub configs: Vec<String>,
    /// Byte offset of the first light in the buffer.
    pub lights_offset: u32,
}

#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct EntryPoints {
    pub vertex: String,
    pub fragment: String,
}

/// A material parameter's place in the `MaterialParams` uniform, read off
/// naga's layout of the generated struct.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct ParamRecord {
    pub name: String,
    #[serde(rename = "type")]
    pub ty: String,
    pub default: Vec<f64>,
    pub offset: u32,
    pub size: u32,
}

#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct FeatureRecord {
    pub name: String,
    pub values: Vec<String>,
    pub default: String,
    pub pinned: Option<String>,
}

#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct MaterialRecord {
    pub name: String,
    /// The `material` field of a variant key.
    pub index: u32,
    /// Light kinds with at most this many lights have exact variants;
    /// more use the dynamic ones.
    pub specialize_up_to: u32,
    pub description: String,
    pub features: Vec<FeatureRecord>,
    pub params: Vec<ParamRecord>,
    /// Size in bytes of the `MaterialParams` uniform (0: none).
    pub params_size: u32,
    pub variant_count: usize,
}

#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Manifest {
    pub generator: String,
    /// Light kinds in key order.
    pub light_kinds: Vec<String>,
    /// Light configuration labels in key-slot order: `key.lights[i]`
    /// counts lights of configuration `light_configs[i]`.
    pub light_configs: Vec<String>,
    /// The uniform layout of each light kind that some variant uses.
    pub light_layouts: Vec<LightLayout>,
    pub materials: Vec<MaterialRecord>,
    pub variants: Vec<VariantRecord>,
    /// Which part of a sharded build this is (absent in a whole build,
    /// and in the merge of all parts).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub shard: Option<Shard>,
}

/// The result of a build: the manifest and the distinct shaders.
#[derive(Clone, Debug)]
pub struct BuildOutput {
    pub manifest: Manifest,
    /// Hash → WGSL; identical variants share one entry.
    pub shaders: BTreeMap<String, String>,
    /// Cross-compiled files (`--target`), path under the output → bytes.
    pub files: BTreeMap<String, Vec<u8>>,
    /// What the build did (not part of the output).
    pub stats: BuildStats,
}

/// How many variant shaders a build validated, and how many it took from
/// the cache.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct BuildStats {
    pub validated: usize,
    /// Shader texts naga parsed: one per shape (`Shapes`), and each
    /// variant without count constants; the other validated shaders were
    /// made from a parsed shape's IR.
    pub parsed: usize,
    pub reused: usize,
    /// Per variant of the manifest, whether this build validated it.
    pub fresh: Vec<bool>,
}

pub fn hash_wgsl(wgsl: &str) -> String {
    hex(xxhash_rust::xxh3::xxh3_128(wgsl.as_bytes()))
}

/// A shader's name from its xxh3-128 hash (`hash_wgsl`).
fn hex(id: u128) -> String {
    format!("{id:032x}")
}

fn feature_json(m: &Material, values: &[usize]) -> BTreeMap<String, Value> {
    m.features
        .iter()
        .zip(values)
        .map(|(f, v)| {
            let value = if f.is_bool {
                Value::Bool(*v == 1)
            } else {
                Value::String(f.values[*v].clone())
            };
            (f.name.clone(), value)
        })
        .collect()
}

/// `(name, offset, size)` per member of `MaterialParams`, and its size.
pub(crate) type ParamLayout = (Vec<(String, u32, u32)>, u32);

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
    /// What naga's IR says of the shader, shared with every variant of
    /// equal facts (`CompileContext::facts`).
    facts: Arc<Facts>,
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

/// Where the fields of one light kind's struct lie in its array.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq, Eq, Hash)]
pub struct LightLayout {
    pub kind: String,
    #[serde(rename = "struct")]
    pub struct_name: String,
    /// Bytes between consecutive lights in the array.
    pub stride: u32,
    /// `(name, offset, f32 components)`.
    pub fields: Vec<(String, u32, u32)>,
}

/// Reads each light array's element layout off naga's IR.
fn light_layouts(project: &Project, module: &naga::Module) -> Vec<LightLayout> {
    let mut out = Vec::new();
    for kind in &project.library.lights {
        for (_, t) in module.types.iter() {
            let naga::TypeInner::Array { base, stride, .. } = t.inner else {
                continue;
            };
            let b = &module.types[base];
            if b.name.as_deref() != Some(kind.struct_name.as_str()) {
                continue;
            }
            let naga::TypeInner::Struct { members, .. } = &b.inner else {
                continue;
            };
            let fields = members
                .iter()
                .map(|m| {
                    let comps = module.types[m.ty].inner.size(module.to_ctx()) / 4;
                    (m.name.clone().unwrap_or_default(), m.offset, comps)
                })
                .collect();
            out.push(LightLayout {
                kind: kind.name.clone(),
                struct_name: kind.struct_name.clone(),
                stride,
                fields,
            });
            break;
        }
    }
    out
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

/// What naga's IR says of a variant shader that the manifest needs.
fn facts_of(project: &Project, module: &naga::Module) -> Facts {
    let params = module.types.iter().find_map(|(_, t)| match &t.inner {
        naga::TypeInner::Struct { members, span }
            if t.name.as_deref() == Some("MaterialParams") =>
        {
            let layout = members
                .iter()
                .map(|mem| {
                    let size = module.types[mem.ty].inner.size(module.to_ctx());
                    (mem.name.clone().unwrap_or_default(), mem.offset, size)
                })
                .collect();
            Some((layout, *span))
        }
        _ => None,
    });
    Facts {
        params,
        light_layouts: light_layouts(project, module),
        storage_offsets: project
            .library
            .lights
            .iter()
            .map(|k| (k.name.clone(), storage_lights_offset(module, &k.name)))
            .filter(|(_, o)| *o > 0)
            .collect(),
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
            encoded: spec.encoded.clone(),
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
    // What naga's IR says of the shader: from this build or the cache
    // when this exact WGSL was validated before, else validated now.
    let id = xxhash_rust::xxh3::xxh3_128(code.wgsl.as_bytes());
    let seen = ctx.seen.lock().ok().and_then(|m| m.get(&id).cloned());
    let known = seen.or_else(|| {
        ctx.cache
            .and_then(|c| c.get::<Facts>("variant", &code.wgsl))
            .map(|f| ctx.intern(f))
    });
    let mut module = None;
    let fresh = known.is_none();
    let facts = match known {
        Some(f) => {
            ctx.reused.fetch_add(1, Ordering::Relaxed);
            f
        }
        None => {
            let m = validate_shaped(shapes, &code, &described, locate)
                .map_err(|e| e.to_diagnostic())?;
            let f = facts_of(project, &m.0);
            if let Some(c) = ctx.cache {
                c.put("variant", &code.wgsl, &f);
            }
            ctx.validated.fetch_add(1, Ordering::Relaxed);
            module = Some(m);
            ctx.intern(f)
        }
    };
    let hash = hex(id);
    let mut files = BTreeMap::new();
    let variant_targets = target_files(ctx, id, &code.wgsl, module, || {
        validate_shaped(shapes, &code, &described, locate).map_err(|e| e.to_diagnostic())
    })
    .map_err(|e| {
        Diagnostic::error().with_message(format!(
            "{described}: {e} (a bug in glaze or naga, please report it)"
        ))
    })?;
    let variant_paths = file_paths(&hash, &variant_targets, &mut files);
    if let Ok(mut m) = ctx.seen.lock() {
        m.entry(id).or_insert_with(|| facts.clone());
    }
    let mut carry_hoist = false;
    let hoist_record = match &code.hoist {
        None => None,
        Some(h) => {
            let hoist_id = xxhash_rust::xxh3::xxh3_128(h.wgsl.as_bytes());
            let hash = hex(hoist_id);
            // A material's hoist shader is the same at every light count:
            // validate each distinct one once per build (and once at all,
            // with a cache).
            let known = ctx.hoists.0.lock().ok().and_then(|m| m.get(&hash).copied());
            let cached = || {
                ctx.cache
                    .and_then(|c| c.get::<HoistFacts>("hoist", &h.wgsl))
            };
            let size = match known.or_else(|| cached().map(|f| f.size)) {
                Some(size) => size,
                None => {
                    let name = format!("{described} (hoist)");
                    let (hm, _) = crate::validate::validate_source(
                        &h.wgsl,
                        |_| Origin::Skeleton,
                        &name,
                        locate,
                    )
                    .map_err(|e| e.to_diagnostic())?;
                    let size = hm
                        .types
                        .iter()
                        .find_map(|(_, t)| match &t.inner {
                            naga::TypeInner::Struct { span, .. }
                                if t.name.as_deref() == Some("Hoisted") =>
                            {
                                Some(*span)
                            }
                            _ => None,
                        })
                        .unwrap_or(0);
                    if let Some(c) = ctx.cache {
                        c.put("hoist", &h.wgsl, &HoistFacts { size });
                    }
                    size
                }
            };
            // The first variant to record it carries its text to the
            // output: the others of the material's run need not copy it.
            carry_hoist = ctx
                .hoists
                .0
                .lock()
                .map_or(true, |mut m| m.insert(hash.clone(), size).is_none());
            let name = format!("{described} (hoist)");
            let hoist_targets = target_files(ctx, hoist_id, &h.wgsl, None, || {
                crate::validate::validate_source(&h.wgsl, |_| Origin::Skeleton, &name, locate)
                    .map_err(|e| e.to_diagnostic())
            })
            .map_err(|e| {
                Diagnostic::error().with_message(format!(
                    "{name}: {e} (a bug in glaze or naga, please report it)"
                ))
            })?;
            Some(HoistRecord {
                size,
                targets: file_paths(&hash, &hoist_targets, &mut files),
                wgsl: format!("shaders/{hash}.wgsl"),
                hash,
                entry_point: glaze_graph::HOIST_ENTRY.into(),
                members: h.members.iter().map(|(n, _)| n.clone()).collect(),
                nodes: h.nodes.clone(),
                templates: h.items.clone(),
            })
        }
    };
    let (layouts, storage_offsets) = (&facts.light_layouts, &facts.storage_offsets);
    let lib = &project.library;
    // An exact light array is a uniform: it must fit the binding size
    // every device offers.
    for b in code.interface.lights.iter().filter(|b| !b.dynamic) {
        let kind = &lib.lights[b.kind];
        let stride = layouts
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
    let mut lights: BTreeMap<String, Count> = lib
        .lights
        .iter()
        .map(|k| (k.name.clone(), Count::Exact(0)))
        .collect();
    // What the variant is looked up by: the key's lights (a variant
    // whose light sum was pruned still has them in its key).
    let mut light_configs = BTreeMap::new();
    for &(slot, c) in &spec.lights {
        let kind = &lib.lights[lib.configs[slot].kind].name;
        let total = lights.entry(kind.clone()).or_insert(Count::Exact(0));
        *total = match (*total, c) {
            (Count::Exact(a), Count::Exact(b)) => Count::Exact(a + b),
            _ => Count::Dynamic,
        };
        light_configs.insert(lib.configs[slot].label.clone(), c);
    }
    let light_bindings = code
        .interface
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
                    storage_offsets
                        .iter()
                        .find(|(k, _)| *k == kind.name)
                        .map_or(0, |(_, o)| *o)
                } else {
                    0
                },
            }
        })
        .collect();
    Ok(CompiledVariant {
        key: spec.key,
        record: VariantRecord {
            material: m.name.clone(),
            workflow: match &spec.encoded {
                None => "linear".into(),
                Some(e) => format!("encoded:{e}"),
            },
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
            light_bindings,
            light_sums: code.interface.light_sums,
            shadows: code.interface.shadows,
            wgsl: format!("shaders/{hash}.wgsl"),
            hash,
            entry_points: EntryPoints {
                vertex: VERTEX_ENTRY.into(),
                fragment: FRAGMENT_ENTRY.into(),
            },
            nodes: code.nodes.clone(),
            per_light: code.per_light.clone(),
            rates: {
                let all = graph.rates();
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
        facts,
        files,
        validated: fresh,
    })
}

/// A shader's files in each of the build's targets: from the cache, else
/// written by naga's backends from `module` (validated now if `None`).
/// `id` is `wgsl`'s xxh3-128 hash.
fn target_files(
    ctx: &CompileContext<'_>,
    id: u128,
    wgsl: &str,
    mut module: Option<(naga::Module, naga::valid::ModuleInfo)>,
    validate: impl FnOnce() -> Result<(naga::Module, naga::valid::ModuleInfo), Diagnostic>,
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
            .or_else(|| ctx.cache.and_then(|c| c.get::<TargetFiles>(&kind, wgsl)));
        if let Some(f) = known {
            out.insert(t.name().to_string(), f);
            continue;
        }
        if module.is_none() {
            let v = validate.take().expect("validated once");
            module = Some(v().map_err(|d| d.message)?);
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

/// Where the lights start in a dynamic binding's storage struct.
fn storage_lights_offset(module: &naga::Module, kind: &str) -> u32 {
    let name = glaze_graph::LightBinding::storage_struct(kind);
    module
        .types
        .iter()
        .find_map(|(_, t)| match &t.inner {
            naga::TypeInner::Struct { members, .. } if t.name.as_deref() == Some(&name) => {
                members.get(1).map(|m| m.offset)
            }
            _ => None,
        })
        .unwrap_or(0)
}

/// Compiles one variant in-process, as a runtime does on a cache miss.
/// `features` holds a value index per material feature, `lights` the
/// `(slot, count)` of each light configuration, exact or dynamic, as the
/// variant's key has them (see [`crate::KeySpace::lights`]).
pub fn compile_variant(
    project: &Project,
    material: &str,
    features: &[usize],
    lights: &[(usize, Count)],
    options: &VariantOptions,
) -> Result<CompiledVariant, Vec<Diagnostic>> {
    let hoist = options.hoist;
    let workflow = match &options.encoded {
        None => 0,
        Some(e) => match project.library.encoding(e) {
            // library.toml holds fewer than MAX_WORKFLOWS encodings.
            Some((i, _)) => i as u16 + 1,
            None => {
                return Err(vec![
                    Diagnostic::error().with_message(format!("library.toml has no encoding `{e}`")),
                ]);
            }
        },
    };
    let unknown = || {
        if project
            .materials
            .get(material)
            .is_some_and(|m| m.is_abstract)
        {
            return vec![Diagnostic::error().with_message(format!(
                "material `{material}` is abstract: it has no variants of its own"
            ))];
        }
        vec![Diagnostic::error().with_message(format!(
            "unknown material `{material}`; {}",
            glaze_diag::suggestion(
                material,
                project.materials.concrete().map(|m| m.name.as_str())
            )
        ))]
    };
    let index = project
        .materials
        .concrete_index(material)
        .ok_or_else(unknown)?;
    let m = project.materials.get(material).ok_or_else(unknown)?;
    let graph = project.graph(m).map_err(|e| {
        e.iter()
            .map(ToDiagnostic::to_diagnostic)
            .collect::<Vec<_>>()
    })?;
    let key_error = |e: glaze_key::KeyError| {
        vec![Diagnostic::error().with_message(format!("material `{material}`: {e}"))]
    };
    if features.len() != m.features.len()
        || features
            .iter()
            .zip(&m.features)
            .any(|(v, f)| *v >= f.values.len())
    {
        return Err(vec![Diagnostic::error().with_message(format!(
            "material `{material}` has {} feature axes; the feature values given do not fit them",
            m.features.len()
        ))]);
    }
    let light_key = glaze_key::LightKey::new(lights.iter().copied()).map_err(key_error)?;
    let spec = VariantSpec {
        key: VariantKey::new(
            VariantKey::material_index(index).map_err(key_error)?,
            m.pack_features(features),
            light_key,
        )
        .with_workflow(workflow)
        .with_output(options.output.index()),
        features: features.to_vec(),
        lights: light_key.iter().collect(),
        encoded: options.encoded.clone(),
        output: options.output,
    };
    let ctx = CompileContext {
        shapes: crate::Shapes::alone(),
        ..Default::default()
    };
    compile_one(project, &graph, &spec, hoist, &ctx).map_err(|d| vec![d])
}

/// Every variant the options call for, as `(material index, graph, spec)`.
pub fn plan<'p>(
    project: &'p Project,
    opts: &BuildOptions,
) -> Result<Vec<(MaterialGraph<'p>, Vec<VariantSpec>)>, Vec<Diagnostic>> {
    let mut diags = Vec::new();
    let concrete: Vec<&Material> = project.materials.concrete().collect();
    if let Some(only) = &opts.only {
        for name in only {
            if project.materials.get(name).is_some_and(|m| m.is_abstract) {
                let users: Vec<&str> = concrete
                    .iter()
                    .filter(|m| m.chain.iter().any(|c| c == name))
                    .map(|m| m.name.as_str())
                    .collect();
                diags.push(
                    Diagnostic::error()
                        .with_message(format!(
                            "material `{name}` is abstract: it has no variants of its own"
                        ))
                        .with_notes(vec![format!(
                            "it is built through the materials that extend it: {}",
                            if users.is_empty() {
                                "none".to_string()
                            } else {
                                users.join(", ")
                            }
                        )]),
                );
            } else if !concrete.iter().any(|m| &m.name == name) {
                diags.push(Diagnostic::error().with_message(format!(
                    "unknown material `{name}`; {}",
                    glaze_diag::suggestion(name, concrete.iter().map(|m| m.name.as_str()))
                )));
            }
        }
    }
    let mut out = Vec::new();
    for (index, m) in concrete.iter().enumerate() {
        if opts.only.as_ref().is_some_and(|o| !o.contains(&m.name)) {
            continue;
        }
        let index = match VariantKey::material_index(index) {
            Ok(i) => i,
            Err(e) => {
                diags.push(Diagnostic::error().with_message(e.to_string()));
                break;
            }
        };
        match project.graph(m) {
            Ok(g) => {
                match enumerate(
                    index,
                    m,
                    &g,
                    &project.library,
                    &opts.lights,
                    opts.specialize,
                    opts.max_variants,
                ) {
                    Ok(specs) => out.push((g, specs)),
                    Err(e) => diags.push(space_diagnostic(&e)),
                }
            }
            Err(errors) => diags.extend(errors.iter().map(ToDiagnostic::to_diagnostic)),
        }
    }
    if diags.is_empty() {
        Ok(out)
    } else {
        Err(diags)
    }
}

/// Everything a build's output depends on, hashed: glaze's and naga's
/// versions, the options, and every source file the project loaded (name
/// and text, in load order). Equal fingerprints give byte-identical
/// output, so a build whose output already carries its fingerprint has
/// nothing to do.
pub fn fingerprint(project: &Project, opts: &BuildOptions) -> String {
    let mut h = xxhash_rust::xxh3::Xxh3::new();
    h.update(crate::cache::CACHE_VERSION.as_bytes());
    // Every option that changes the output (the cache does not).
    let options = format!(
        "{:?}|{:?}|{}|{:?}|{}|{:?}|{:?}",
        opts.lights,
        opts.only,
        opts.hoist,
        opts.specialize,
        opts.max_variants,
        opts.targets,
        opts.shard
    );
    h.update(options.as_bytes());
    for f in 0..project.sources.len() {
        for part in [project.sources.name(f), project.sources.text(f)] {
            h.update(&(part.len() as u64).to_le_bytes());
            h.update(part.as_bytes());
        }
    }
    format!("{:032x}", h.digest128())
}

/// A space error as a diagnostic: over budget, at the material's
/// `max_variants` where it set one, with what to do.
fn space_diagnostic(e: &SpaceError) -> Diagnostic {
    let d = Diagnostic::error().with_message(e.to_string());
    match e {
        SpaceError::OverBudget { loc, .. } => {
            let d = match loc {
                Some(l) => d.with_labels(vec![l.primary("the budget")]),
                None => d,
            };
            d.with_notes(vec![
                "nothing was compiled: the count comes before any variant is made".into(),
                "pin axes (`[pin]`), narrow `--lights`, or raise the budget (`max_variants` in the material, `--max-variants` for the build)".into(),
            ])
        }
        SpaceError::Key { .. } => d,
    }
}

/// Builds every variant in parallel; the output does not depend on the
/// number of threads.
pub fn build(project: &Project, opts: &BuildOptions) -> Result<BuildOutput, Vec<Diagnostic>> {
    let planned = plan(project, opts)?;
    let mut jobs: Vec<Job<'_>> = planned
        .iter()
        .flat_map(|(g, specs)| specs.iter().map(move |s| (g, s)))
        .collect();
    if let Some(shard) = opts.shard {
        let r = shard.range(jobs.len());
        jobs = jobs[r].to_vec();
    }
    let cache = opts.cache.as_ref().map(Cache::new);
    let ctx = CompileContext {
        cache: cache.as_ref(),
        targets: &opts.targets,
        ..Default::default()
    };
    let done = AtomicUsize::new(0);
    let total = jobs.len();
    // Consecutive variants of one material at the same feature values and
    // options (its light combinations) share their prepared code and their
    // shapes — no other variant has those shapes. A thread takes up to RUN
    // of them at a time: few enough to spread one long run over the
    // threads, and each goes through its shapes in order, so two threads
    // seldom wait for the same shape's parse.
    const RUN: usize = 16;
    let parsed = AtomicUsize::new(0);
    let runs: Vec<(Arc<RunShapes<'_>>, &[Job<'_>])> = jobs
        .chunk_by(|(ga, a), (gb, b)| {
            std::ptr::eq(*ga, *gb)
                && a.features == b.features
                && a.encoded == b.encoded
                && a.output == b.output
        })
        .flat_map(|run| {
            let shapes = Arc::new(RunShapes {
                shapes: crate::Shapes::default(),
                parsed: &parsed,
            });
            run.chunks(RUN).map(move |c| (shapes.clone(), c))
        })
        .collect();
    let (ctx_ref, done) = (&ctx, &done);
    let results: Vec<Result<CompiledVariant, Diagnostic>> = runs
        .into_par_iter()
        .flat_map_iter(|(shapes, run)| {
            let prepared = prepare(run[0].0, run[0].1, opts.hoist);
            // `shapes` moves into the iterator: the chunk that finishes its
            // run last frees the run's shapes, while the build goes on.
            run.iter().map(move |(_, s)| {
                let r = compile_prepared(project, &prepared, s, &shapes.shapes, ctx_ref);
                if let Some(p) = &opts.progress {
                    (p.0)(done.fetch_add(1, Ordering::Relaxed) + 1, total);
                }
                r
            })
        })
        .collect();
    let mut diags = Vec::new();
    let mut compiled = Vec::with_capacity(results.len());
    for r in results {
        match r {
            Ok(c) => compiled.push(c),
            Err(d) => diags.push(d),
        }
    }
    if !diags.is_empty() {
        return Err(diags);
    }

    let materials: Vec<&Material> = planned.iter().map(|(g, _)| g.material).collect();
    let mut out = assemble_with(project, &materials, compiled, opts.specialize);
    out.manifest.shard = opts.shard;
    out.stats.validated = ctx.validated.into_inner();
    out.stats.reused = ctx.reused.into_inner();
    out.stats.parsed = parsed.into_inner();
    Ok(out)
}

/// One variant to build: its material's graph and its spec.
type Job<'p> = (&'p MaterialGraph<'p>, &'p VariantSpec);

/// The shapes of one run of light combinations (one material at one
/// feature values and options), counting its parses into the build's
/// total when the run's last chunk drops it.
struct RunShapes<'a> {
    shapes: crate::Shapes,
    parsed: &'a AtomicUsize,
}

impl Drop for RunShapes<'_> {
    fn drop(&mut self) {
        self.parsed
            .fetch_add(self.shapes.parsed(), Ordering::Relaxed);
    }
}

/// The build output of a given set of compiled variants (as
/// `glaze build --scene` makes them), listing their materials.
pub fn assemble(
    project: &Project,
    compiled: Vec<CompiledVariant>,
    specialize: Specialization,
) -> BuildOutput {
    let materials: Vec<&Material> = project
        .materials
        .concrete()
        .filter(|m| compiled.iter().any(|c| c.record.material == m.name))
        .collect();
    assemble_with(project, &materials, compiled, specialize)
}

fn assemble_with(
    project: &Project,
    planned: &[&Material],
    compiled: Vec<CompiledVariant>,
    specialize: Specialization,
) -> BuildOutput {
    let mut materials = Vec::new();
    for m in planned {
        let m = *m;
        let layout = compiled
            .iter()
            .find(|c| c.record.material == m.name)
            .and_then(|c| c.facts.params.clone());
        let (offsets, params_size) = layout.unwrap_or_default();
        let params = m
            .params
            .values()
            .map(|p| {
                let (offset, size) = offsets
                    .iter()
                    .find(|(n, _, _)| n == &p.name)
                    .map_or((0, 0), |(_, o, s)| (*o, *s));
                ParamRecord {
                    name: p.name.clone(),
                    ty: glaze_material::ParamType::NAMES[p.ty.components() - 1].into(),
                    default: p.default.clone(),
                    offset,
                    size,
                }
            })
            .collect();
        materials.push(MaterialRecord {
            name: m.name.clone(),
            index: project.materials.concrete_index(&m.name).unwrap_or(0) as u32,
            specialize_up_to: specialize.threshold(m),
            description: m.description.clone(),
            features: m
                .features
                .iter()
                .map(|f| FeatureRecord {
                    name: f.name.clone(),
                    values: f.values.clone(),
                    default: f.values[f.default].clone(),
                    pinned: m.pins.get(&f.name).map(|(v, _)| f.values[*v].clone()),
                })
                .collect(),
            params,
            params_size,
            variant_count: compiled
                .iter()
                .filter(|c| c.record.material == m.name)
                .count(),
        });
    }
    let mut layouts: Vec<LightLayout> = Vec::new();
    for c in &compiled {
        for l in c.light_layouts() {
            if !layouts.iter().any(|x| x.kind == l.kind) {
                layouts.push(l.clone());
            }
        }
    }
    let kinds: Vec<&str> = project
        .library
        .lights
        .iter()
        .map(|l| l.name.as_str())
        .collect();
    layouts.sort_by_key(|l| kinds.iter().position(|k| *k == l.kind));
    let mut shaders = BTreeMap::new();
    let mut files = BTreeMap::new();
    let mut variants = Vec::with_capacity(compiled.len());
    let mut fresh = Vec::with_capacity(compiled.len());
    for c in compiled {
        fresh.push(c.validated);
        shaders.entry(c.record.hash.clone()).or_insert(c.wgsl);
        files.extend(c.files);
        if let (Some(h), Some(w)) = (&c.record.hoist, c.hoist_wgsl) {
            shaders.entry(h.hash.clone()).or_insert(w);
        }
        variants.push(c.record);
    }
    BuildOutput {
        manifest: Manifest {
            generator: format!("glaze {}", env!("CARGO_PKG_VERSION")),
            light_kinds: project
                .library
                .lights
                .iter()
                .map(|l| l.name.clone())
                .collect(),
            light_configs: project
                .library
                .configs
                .iter()
                .map(|c| c.label.clone())
                .collect(),
            light_layouts: layouts,
            materials,
            variants,
            shard: None,
        },
        shaders,
        files,
        stats: BuildStats {
            fresh,
            ..Default::default()
        },
    }
}

impl BuildOutput {
    pub fn manifest_json(&self) -> String {
        let mut s = serde_json::to_string_pretty(&self.manifest).expect("manifest serialises");
        s.push('\n');
        s
    }
}
