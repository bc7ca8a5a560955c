//! Building a project's variants in parallel, deduplicating identical
//! WGSL by content hash, and writing the manifest.

use std::sync::Arc;
use std::sync::atomic::{AtomicUsize, Ordering};

use glaze_diag::{Diagnostic, ToDiagnostic};
use glaze_graph::MaterialGraph;
use glaze_key::VariantKey;
use glaze_material::Material;
use rayon::prelude::*;
use std::collections::BTreeMap;

use crate::cache::Cache;
use crate::compile::{CompileContext, CompiledVariant, compile_prepared, prepare};
use crate::enumerate::{MAX_HELD_VARIANTS, SpaceCount, SpaceError, count, enumerate};
use crate::manifest::{FeatureRecord, LightLayout, Manifest, MaterialRecord, ParamRecord, Shard};
use crate::project::Project;
use crate::space::{LightSpec, Specialization, VariantSpec};
use crate::targets::Target;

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
    /// Build each material's ubershaders (`enumerate::ubershaders`);
    /// `false` is `glaze build --no-ubershader`.
    pub ubershader: bool,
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

impl BuildOptions {
    /// Every concrete material at these light counts, hoisting, each
    /// material at its own specialisation threshold.
    pub fn new(lights: LightSpec) -> Self {
        Self {
            lights,
            only: None,
            hoist: true,
            specialize: Specialization::default(),
            max_variants: crate::enumerate::DEFAULT_MAX_VARIANTS,
            cache: None,
            targets: Vec::new(),
            shard: None,
            ubershader: true,
            progress: None,
        }
    }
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
    /// Cache entries that were there but did not check (damaged, or
    /// another key's): each was a miss, and was rebuilt.
    pub damaged: Vec<std::path::PathBuf>,
}

/// Every variant the options call for, per material: its graph and its
/// specs in key order. Counted first (`plan_counts`): past a budget, or
/// past what glaze holds at once in all, nothing is enumerated.
pub fn plan<'p>(
    project: &'p Project,
    opts: &BuildOptions,
) -> Result<Vec<(MaterialGraph<'p>, Vec<VariantSpec>)>, Vec<Diagnostic>> {
    let counted = plan_counts(project, opts)?;
    // One material past the ceiling is named; then the build's sum.
    let one: Vec<Diagnostic> = counted
        .iter()
        .filter(|(_, _, c)| c.total > MAX_HELD_VARIANTS as u128)
        .map(|(_, g, c)| {
            space_diagnostic(&SpaceError::Unholdable {
                material: g.material.name.clone(),
                product: c.product.clone(),
                total: c.total,
            })
        })
        .collect();
    if !one.is_empty() {
        return Err(one);
    }
    let total = counted
        .iter()
        .fold(0u128, |n, (_, _, c)| n.saturating_add(c.total));
    if total > MAX_HELD_VARIANTS as u128 {
        return Err(vec![space_diagnostic(&SpaceError::BuildUnholdable {
            total,
        })]);
    }
    let mut out = Vec::with_capacity(counted.len());
    let mut diags = Vec::new();
    for (index, g, _) in counted {
        match enumerate(
            index,
            g.material,
            &g,
            &project.library,
            &opts.lights,
            opts.specialize,
            opts.max_variants,
        ) {
            Ok(mut specs) => {
                if opts.ubershader && g.material.ubershader {
                    match crate::enumerate::ubershaders(
                        index,
                        g.material,
                        &g,
                        &project.library,
                        &opts.lights,
                    ) {
                        Ok(u) => specs.extend(u),
                        Err(e) => diags.push(space_diagnostic(&e)),
                    }
                    specs.sort_by_key(|s| s.key);
                    // A dynamic-lights variant the space had already.
                    specs.dedup_by_key(|s| s.key);
                }
                out.push((g, specs))
            }
            Err(e) => diags.push(space_diagnostic(&e)),
        }
    }
    if diags.is_empty() {
        Ok(out)
    } else {
        Err(diags)
    }
}

/// What the options call for, counted and checked against the budgets
/// but not enumerated (`glaze variants`): per material, its key index,
/// its graph and its count.
pub fn plan_counts<'p>(
    project: &'p Project,
    opts: &BuildOptions,
) -> Result<Vec<(u32, MaterialGraph<'p>, SpaceCount)>, Vec<Diagnostic>> {
    let mut diags = Vec::new();
    let concrete: Vec<&Material> = project.materials.concrete().collect();
    if let Some(only) = &opts.only {
        for name in only {
            if let Some(d) = unbuildable(&concrete, project, name) {
                diags.push(d);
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
            Ok(g) => match count(
                m,
                &g,
                &project.library,
                &opts.lights,
                opts.specialize,
                opts.max_variants,
            ) {
                Ok(c) => out.push((index, g, c)),
                Err(e) => diags.push(space_diagnostic(&e)),
            },
            Err(errors) => diags.extend(errors.iter().map(ToDiagnostic::to_diagnostic)),
        }
    }
    if diags.is_empty() {
        Ok(out)
    } else {
        Err(diags)
    }
}

/// Why `--material NAME` names nothing a build can make: an abstract
/// material (with the materials that build it), or an unknown one.
fn unbuildable(concrete: &[&Material], project: &Project, name: &str) -> Option<Diagnostic> {
    if project.materials.get(name).is_some_and(|m| m.is_abstract) {
        let users: Vec<&str> = concrete
            .iter()
            .filter(|m| m.chain.iter().any(|c| c == name))
            .map(|m| m.name.as_str())
            .collect();
        Some(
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
        )
    } else if !concrete.iter().any(|m| m.name == name) {
        Some(Diagnostic::error().with_message(format!(
            "unknown material `{name}`; {}",
            glaze_diag::suggestion(name, concrete.iter().map(|m| m.name.as_str()))
        )))
    } else {
        None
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
        "{:?}|{:?}|{}|{:?}|{}|{:?}|{:?}|{}",
        opts.lights,
        opts.only,
        opts.hoist,
        opts.specialize,
        opts.max_variants,
        opts.targets,
        opts.shard,
        opts.ubershader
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

/// What this build is asked, as a part records it (`Manifest::build`).
pub fn build_record(project: &Project, opts: &BuildOptions) -> crate::BuildRecord {
    let mut h = xxhash_rust::xxh3::Xxh3::new();
    for f in 0..project.sources.len() {
        let name = project.sources.name(f);
        let name = name.rsplit('/').next().unwrap_or(name);
        for part in [name, project.sources.text(f)] {
            h.update(&(part.len() as u64).to_le_bytes());
            h.update(part.as_bytes());
        }
    }
    let lights = opts
        .lights
        .ranges
        .iter()
        .zip(&project.library.configs)
        .filter(|((lo, hi), _)| *hi > 0 || *lo > 0)
        .map(|((lo, hi), c)| {
            if lo == hi {
                format!("{}={lo}", c.label)
            } else {
                format!("{}={lo}..{hi}", c.label)
            }
        })
        .collect::<Vec<_>>()
        .join(",");
    crate::BuildRecord {
        sources: format!("{:032x}", h.digest128()),
        lights,
        materials: opts.only.clone(),
        hoist: opts.hoist,
        specialize_up_to: opts.specialize.override_up_to,
        max_variants: opts.max_variants,
        targets: opts.targets.iter().map(|t| t.name().to_string()).collect(),
        ubershader: opts.ubershader,
    }
}

/// A space error as a diagnostic: over budget, at the material's
/// `max_variants` where it set one, with what to do.
fn space_diagnostic(e: &SpaceError) -> Diagnostic {
    let d = Diagnostic::error().with_message(e.to_string());
    let narrow = "pin axes (`[pin]`), narrow `--lights`, or build fewer materials (`--material`)";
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
        SpaceError::Unholdable { .. } | SpaceError::BuildUnholdable { .. } => d.with_notes(vec![
            "nothing was compiled or allocated: the count comes before any variant is made".into(),
            narrow.into(),
        ]),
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
                && a.key.workflow == b.key.workflow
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
    out.manifest.build = opts.shard.map(|_| build_record(project, opts));
    out.stats.validated = ctx.validated.into_inner();
    out.stats.reused = ctx.reused.into_inner();
    out.stats.damaged = cache.as_ref().map(Cache::damaged).unwrap_or_default();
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

/// Builds exactly the variants given (a scene's, a miss log's), each as
/// its spec says — exact counts or dynamic, workflow, output — and once
/// however often it is listed, in key order; in `targets` besides WGSL,
/// with `cache` as a build's.
pub fn build_variants(
    project: &Project,
    specs: &[VariantSpec],
    hoist: bool,
    specialize: Specialization,
    targets: &[Target],
    cache: Option<&std::path::Path>,
) -> Result<BuildOutput, Vec<Diagnostic>> {
    let mut unique: Vec<&VariantSpec> = Vec::with_capacity(specs.len());
    for s in specs {
        if !unique.iter().any(|u| u.key == s.key) {
            unique.push(s);
        }
    }
    unique.sort_by_key(|s| s.key);
    let cache = cache.map(Cache::new);
    let ctx = CompileContext {
        shapes: crate::Shapes::alone(),
        cache: cache.as_ref(),
        targets,
        ..Default::default()
    };
    let results: Vec<Result<CompiledVariant, Vec<Diagnostic>>> = unique
        .par_iter()
        .map(|s| crate::compile::compile_spec(project, s, hoist, &ctx))
        .collect();
    let mut compiled = Vec::with_capacity(results.len());
    let mut diags = Vec::new();
    for r in results {
        match r {
            Ok(c) => compiled.push(c),
            Err(d) => diags.extend(d),
        }
    }
    if !diags.is_empty() {
        return Err(diags);
    }
    let mut out = assemble(project, compiled, specialize);
    out.stats.validated = ctx.validated.into_inner();
    out.stats.reused = ctx.reused.into_inner();
    out.stats.damaged = cache.as_ref().map(Cache::damaged).unwrap_or_default();
    Ok(out)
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
        // An ubershader's parameters end in its feature values: the
        // material's are an exact variant's.
        let layout = compiled
            .iter()
            .filter(|c| c.record.material == m.name)
            .min_by_key(|c| c.key.any_features())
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
            textures: m
                .textures
                .values()
                .map(|t| crate::textures::texture_record(&project.sources, t))
                .collect(),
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
            build: None,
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
