//! `glaze build`: the options, the no-op check, the build, its output,
//! and what it tells a person (a summary line) or a build system (JSON
//! lines, a depfile).

use std::io::IsTerminal;
use std::path::PathBuf;
use std::process::ExitCode;

use glaze_compile::{BuildOptions, BuildOutput, DEFAULT_LIGHTS, LightSpec, LoadOptions, Project};
use serde_json::json;

use crate::messages::{Messages, emit};
use crate::{Budget, Dirs, Specialize, load, scene};

#[derive(clap::Args)]
pub struct BuildArgs {
    #[command(flatten)]
    dirs: Dirs,
    /// Output directory.
    #[arg(long)]
    out: PathBuf,
    /// Light counts to build per kind: `KIND=N` or `KIND=A..B`
    /// (inclusive), comma-separated; unlisted kinds get none.
    #[arg(long, default_value = DEFAULT_LIGHTS)]
    lights: String,
    /// Build only this material (repeatable).
    #[arg(long = "material")]
    only: Vec<String>,
    /// Build exactly the variants this scene needs: its lights, materials
    /// and forms decide them (so --lights, --material, --max-variants and
    /// --shard are refused beside it; --target, --cache and --no-hoist
    /// apply).
    #[arg(long, conflicts_with_all = ["variants_log", "lights", "only", "max_variants", "shard"])]
    scene: Option<PathBuf>,
    /// Build exactly the variants listed in a miss log written by
    /// `glaze render --miss-log` (record, then prewarm); as with --scene,
    /// the log decides them.
    #[arg(long = "variants", conflicts_with_all = ["lights", "only", "max_variants", "shard"])]
    variants_log: Option<PathBuf>,
    /// Evaluate every node per pixel: no material-rate hoisting (for
    /// comparison).
    #[arg(long)]
    no_hoist: bool,
    /// Build no ubershaders (by default each material gets one per
    /// combination of its static axes, drawn while an exact variant
    /// compiles; a material opts out with `ubershader = false`).
    #[arg(long)]
    no_ubershader: bool,
    #[command(flatten)]
    specialize: Specialize,
    #[command(flatten)]
    budget: Budget,
    /// Where validated results are kept between builds (default:
    /// OUT/.glaze-cache); content-addressed, safe to share between builds
    /// and machines.
    #[arg(long, value_name = "DIR")]
    cache: Option<PathBuf>,
    /// Validate every variant again, keeping nothing.
    #[arg(long, conflicts_with = "cache")]
    no_cache: bool,
    /// Languages to write, comma-separated: wgsl (always), spirv, glsl,
    /// msl, hlsl — each variant cross-compiled by naga's backends; the
    /// manifest lists each target's files.
    #[arg(long, value_name = "LIST", default_value = "wgsl")]
    target: String,
    /// Build the K-th of N parts of the variant list (1 ≤ K ≤ N), for N
    /// machines; `glaze merge` joins the parts into the output one build
    /// would write.
    #[arg(long, value_name = "K/N", value_parser = glaze_compile::Shard::parse)]
    shard: Option<glaze_compile::Shard>,
    /// `human` (default) or `json`: one JSON object per line on stdout —
    /// each variant compiled or reused, each error with its file, line
    /// and column, and the build's end — as cargo does.
    #[arg(long, value_name = "FORMAT", value_enum, default_value_t = Messages::Human)]
    message_format: Messages,
    /// Write a Makefile-syntax depfile (ninja reads it): the manifest
    /// depends on every input.
    #[arg(long, value_name = "FILE")]
    depfile: Option<PathBuf>,
}

pub fn run(a: BuildArgs) -> Result<(), ExitCode> {
    // Every mistake goes through `msg`: in JSON mode it is a message too.
    let msg = a.message_format;
    let json = msg == Messages::Json;
    let targets = glaze_compile::Target::parse_list(&a.target)
        .map_err(|e| msg.error(format_args!("--target: {e}")))?;
    let mut project = if json {
        Project::load(&LoadOptions::new(&a.dirs.materials, &a.dirs.templates))
            .map_err(|r| msg.diagnostics(&r.sources, &r.diagnostics))?
    } else {
        load(&a.dirs, Vec::new())?
    };
    let policy = a.specialize.policy();
    let cache = (!a.no_cache).then(|| {
        a.cache
            .clone()
            .unwrap_or_else(|| a.out.join(".glaze-cache"))
    });
    let mut stamp = None;
    let set = scene::SetOptions {
        hoist: !a.no_hoist,
        policy,
        targets: &targets,
        cache: cache.as_deref(),
        messages: msg,
    };
    let output = if let Some(scene_path) = &a.scene {
        let scene = scene::load(&mut project, scene_path, None, None, msg)?;
        scene::build_for(&project, &scene, &set)?
    } else if let Some(log) = &a.variants_log {
        scene::build_from_log(&project, log, &set)?
    } else {
        let opts = BuildOptions {
            only: (!a.only.is_empty()).then_some(a.only.clone()),
            hoist: !a.no_hoist,
            specialize: policy,
            max_variants: a.budget.max_variants,
            cache,
            targets,
            shard: a.shard,
            ubershader: !a.no_ubershader,
            ..BuildOptions::new(
                LightSpec::parse(&a.lights, &project.library)
                    .map_err(|e| msg.error(format_args!("--lights {e}")))?,
            )
        };
        let f = glaze_compile::fingerprint(&project, &opts);
        if glaze_compile::up_to_date(&a.out, &f) {
            write_depfile(&a, &project, msg)?;
            if json {
                emit(json!({"reason": "build-finished", "success": true, "up_to_date": true}));
            } else {
                out!("{} is up to date: nothing to build", a.out.display());
            }
            return Ok(());
        }
        stamp = Some(f);
        // A bar on a terminal (never in JSON mode, never into a pipe).
        let bar = (!json && std::io::stderr().is_terminal()).then(|| {
            let bar = indicatif::ProgressBar::new(0);
            if let Ok(style) =
                indicatif::ProgressStyle::with_template("{prefix:>8} [{bar:30}] {pos}/{len}")
            {
                bar.set_style(style);
            }
            bar.set_prefix("build");
            bar
        });
        let opts = BuildOptions {
            progress: bar.clone().map(|b| {
                glaze_compile::Progress(std::sync::Arc::new(move |done, total| {
                    b.set_length(total as u64);
                    b.set_position(done as u64);
                }))
            }),
            ..opts
        };
        let r = glaze_compile::build(&project, &opts);
        if let Some(b) = bar {
            b.finish_and_clear();
        }
        r.map_err(|d| msg.diagnostics(&project.sources, &d))?
    };
    output
        .write_stamped(&a.out, stamp.as_deref())
        .map_err(|e| msg.error(format_args!("cannot write `{}`: {e}", a.out.display())))?;
    write_depfile(&a, &project, msg)?;
    report(&a, &output);
    // The process ends after this: freeing a big build's output (each
    // variant record's names and maps; ~140 ms for 12,800 variants, on one
    // thread) is work the operating system does at exit anyway.
    std::mem::forget(output);
    Ok(())
}

fn write_depfile(a: &BuildArgs, project: &Project, msg: Messages) -> Result<(), ExitCode> {
    let Some(path) = &a.depfile else {
        return Ok(());
    };
    let opts = LoadOptions::new(&a.dirs.materials, &a.dirs.templates);
    let text = glaze_compile::depfile(
        &a.out.join("manifest.json"),
        &glaze_compile::inputs(project, &opts),
    )
    .map_err(|e| msg.error(format_args!("--depfile {}: {e}", path.display())))?;
    glaze_compile::write_atomic(path, text.as_bytes())
        .map_err(|e| msg.error(format_args!("cannot write `{}`: {e}", path.display())))
}

fn report(a: &BuildArgs, output: &BuildOutput) {
    let msg = a.message_format;
    let m = &output.manifest;
    // On stderr in either format: a damaged entry costs time, never output.
    let damaged = &output.stats.damaged;
    for p in damaged.iter().take(5) {
        eprintln!(
            "note: cache entry `{}` did not check (damaged, or another shader's) and was rebuilt",
            p.display()
        );
    }
    if damaged.len() > 5 {
        eprintln!(
            "note: {} more damaged cache entries were rebuilt",
            damaged.len() - 5
        );
    }
    // A part of a sharded build holds some materials' variants only.
    for mat in &m.materials {
        if mat.variant_count == 0 && a.shard.is_none() {
            msg.warning(format_args!(
                "material `{}` has no variants within --lights {}",
                mat.name, a.lights
            ));
        }
    }
    if msg == Messages::Json {
        for (i, v) in m.variants.iter().enumerate() {
            let fresh = output.stats.fresh.get(i).copied().unwrap_or(true);
            emit(json!({
                "reason": if fresh { "compiled" } else { "reused" },
                "material": v.material,
                "features": v.features,
                "lights": v.light_configs,
                "output": v.output,
                "hash": v.hash,
                "wgsl": v.wgsl,
                "targets": v.targets,
            }));
        }
        emit(json!({
            "reason": "build-finished",
            "success": true,
            "variants": m.variants.len(),
            "shaders": output.shaders.len(),
            "validated": output.stats.validated,
            "parsed": output.stats.parsed,
            "reused": output.stats.reused,
            "damaged_cache_entries": damaged.len(),
            // A path that is not UTF-8 is spelled lossily: serde_json
            // refuses such a PathBuf, and a message must never panic.
            "out": a.out.to_string_lossy(),
        }));
        return;
    }
    out!(
        "{} variants of {} materials, {} distinct shaders, in {} ({} shaders validated, {} of them parsed, {} variants reused a validated shader)",
        m.variants.len(),
        m.materials.len(),
        output.shaders.len(),
        a.out.display(),
        output.stats.validated,
        output.stats.parsed,
        output.stats.reused
    );
}
