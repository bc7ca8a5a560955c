//! `glaze`: the command-line front of the variant compiler. Without the
//! default `render` feature (`cargo build -p glaze-cli
//! --no-default-features`) it is the offline build step alone — `build`,
//! `merge`, `check`, `variants` — with no GPU stack linked.

/// `println!` that ends the program quietly when stdout is closed
/// (`glaze variants -v x | head`) instead of panicking on the broken pipe.
macro_rules! out {
    ($($arg:tt)*) => {{
        use std::io::Write as _;
        if writeln!(std::io::stdout(), $($arg)*).is_err() {
            std::process::exit(0);
        }
    }};
}

#[cfg(feature = "render")]
mod accuracy;
#[cfg(feature = "render")]
mod author;
mod build;
mod flags;
mod messages;
mod numerics;
#[cfg(feature = "render")]
mod render;
mod scene;
mod variants;

use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Parser, Subcommand};
use glaze_compile::{
    BuildOptions, DEFAULT_LIGHTS, LightSpec, LoadOptions, MAX_SPECIALIZE_UP_TO, Project,
    Specialization,
};

/// `--specialize-up-to N`: overrides every material's `specialize_up_to`.
#[derive(clap::Args, Clone, Copy)]
struct Specialize {
    /// Light kinds with at most N lights get variants with the counts as
    /// compile-time constants; more get the dynamic variant (counts read
    /// at run time). Overrides each material's `[lights]
    /// specialize_up_to` (default 8).
    #[arg(long = "specialize-up-to", value_name = "N",
          value_parser = clap::value_parser!(u32).range(0..=MAX_SPECIALIZE_UP_TO as i64))]
    up_to: Option<u32>,
}

impl Specialize {
    fn policy(self) -> Specialization {
        Specialization {
            override_up_to: self.up_to,
        }
    }
}

/// `--max-variants N`: the budget of a material without its own
/// `max_variants`.
#[derive(clap::Args, Clone, Copy)]
struct Budget {
    /// The most variants a material may span unless it sets
    /// `max_variants`: over it, nothing compiles and the axes that
    /// multiply the count are named.
    #[arg(long = "max-variants", value_name = "N", default_value_t = glaze_compile::DEFAULT_MAX_VARIANTS,
          value_parser = clap::value_parser!(u64).range(1..))]
    max_variants: u64,
}

#[derive(Parser)]
#[command(
    name = "glaze",
    version,
    about = "Shader material system and variant compiler"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(clap::Args)]
pub(crate) struct Dirs {
    /// Directory of material files (*.toml).
    #[arg(long, default_value = "materials")]
    pub(crate) materials: PathBuf,
    /// Directory of WGSL templates and library.toml.
    #[arg(long, default_value = "templates")]
    pub(crate) templates: PathBuf,
}

#[derive(Subcommand)]
enum Command {
    /// Compile every variant of every material; write manifest.json and WGSL.
    Build(build::BuildArgs),
    /// Join the outputs of `glaze build --shard K/N` (every K) into one
    /// output, byte-identical to an unsharded build.
    Merge {
        /// Output directory.
        #[arg(long)]
        out: PathBuf,
        /// The parts' output directories, in any order.
        #[arg(required = true)]
        parts: Vec<PathBuf>,
    },
    /// Render a scene headlessly to PNG (sRGB) or PFM (linear floats).
    #[cfg(feature = "render")]
    Render {
        #[command(flatten)]
        dirs: Dirs,
        scene: PathBuf,
        /// Output file: .png or .pfm.
        #[arg(short, long)]
        out: PathBuf,
        #[arg(long)]
        width: Option<u32>,
        #[arg(long)]
        height: Option<u32>,
        /// `vulkan` or `gl` (default: $GLAZE_BACKEND, else Vulkan, then GL).
        #[arg(long)]
        backend: Option<String>,
        /// Load the variants of an offline build before rendering.
        #[arg(long)]
        prewarm: Option<PathBuf>,
        /// Write the variants this run had to compile, for `glaze build --variants`.
        #[arg(long)]
        miss_log: Option<PathBuf>,
        /// Report the variants and passes built.
        #[arg(short, long)]
        verbose: bool,
        /// Evaluate every node per pixel: no material-rate hoisting.
        #[arg(long)]
        no_hoist: bool,
        /// Compile every missing variant before drawing, instead of
        /// drawing a missing exact variant's objects with the dynamic
        /// variant while the exact one compiles on a worker thread.
        #[arg(long)]
        no_fallback: bool,
        #[command(flatten)]
        specialize: Specialize,
        /// Antialiasing instead of the scene's `[output.antialias]`:
        /// METHOD[:PATTERN[:SAMPLES]] (`none`, `ssaa:rgss`, `ssaa:grid:16`,
        /// `accumulation:halton:8`, `msaa:4`, `morphological`); other
        /// fields take their defaults.
        #[arg(long, value_name = "METHOD[:PATTERN[:SAMPLES]]")]
        antialias: Option<String>,
        /// Keep the driver's compiled pipelines in DIR between runs, where
        /// the adapter offers a pipeline cache (Vulkan); a stale or
        /// corrupted file is ignored with a note.
        #[arg(long, value_name = "DIR")]
        pipeline_cache: Option<PathBuf>,
    },
    /// Check material and template files; exit 1 on any error.
    Check {
        #[command(flatten)]
        dirs: Dirs,
        /// Light counts to validate the materials' variants at.
        #[arg(long, default_value = DEFAULT_LIGHTS)]
        lights: String,
        /// Files to check (.toml materials, .wgsl templates, library.toml).
        #[arg(required_unless_present = "numerics")]
        files: Vec<PathBuf>,
        /// Instead: run MATERIAL's hard cases (a light on the shaded
        /// point, grazing and behind, huge and tiny intensities, every
        /// light field and parameter at its ends, degenerate cones,
        /// unnormalised normals) in f32 and f64; report each NaN, infinity
        /// or far value at the template line that produced it.
        #[arg(long, value_name = "MATERIAL", conflicts_with = "files")]
        numerics: Option<String>,
        /// With --numerics: hold these features (NAME=VALUE,...); the
        /// others take every value (a material with many axes, such as
        /// `standard`, checks faster one slice at a time).
        #[arg(long, value_name = "NAME=VALUE,...", requires = "numerics")]
        features: Option<String>,
        #[command(flatten)]
        budget: Budget,
    },
    /// Price every accuracy choice: error against the f64 reference beside
    /// GPU time; writes DIR/accuracy.json, accuracy.md and plots/.
    #[cfg(feature = "render")]
    Accuracy {
        #[command(flatten)]
        dirs: Dirs,
        /// Output directory.
        #[arg(long)]
        out: PathBuf,
        /// Write the Markdown here instead of DIR/accuracy.md (plots are
        /// linked relative to it).
        #[arg(long)]
        markdown: Option<PathBuf>,
        /// A fast, small subset (what the tests run).
        #[arg(long)]
        quick: bool,
        /// `vulkan` or `gl` (default: $GLAZE_BACKEND, else Vulkan, then GL).
        #[arg(long)]
        backend: Option<String>,
        /// Only these families (comma-separated: capsule, area, shadows,
        /// brdf, stage, hoisting, light_count, encoding, decoding,
        /// antialiasing, texture, transparency, fallback).
        #[arg(long, value_delimiter = ',')]
        only: Option<Vec<String>>,
        /// Instead of the suite: price this material of the project (any,
        /// the user's own included) against its own f64 reference — each
        /// feature combination, each evaluation of each area light it
        /// takes.
        #[arg(long, value_name = "NAME", conflicts_with = "only")]
        material: Option<String>,
    },
    /// A contact sheet of a material: one labelled tile per feature
    /// combination on the standard preview scene (a ball before a
    /// backdrop, a key and a fill light).
    #[cfg(feature = "render")]
    Preview {
        #[command(flatten)]
        dirs: Dirs,
        material: String,
        /// Output PNG.
        #[arg(short, long, default_value = "sheet.png")]
        out: PathBuf,
        /// Hold these features: NAME=VALUE,... (the others vary).
        #[arg(long, value_name = "NAME=VALUE,...")]
        features: Option<String>,
        /// Side of each tile in pixels.
        #[arg(long, default_value_t = 192, value_parser = clap::value_parser!(u32).range(16..=1024))]
        size: u32,
        #[arg(long)]
        backend: Option<String>,
    },
    /// A static web page of the project: every material, its parameters,
    /// features, previews and generated WGSL (DIR/index.html).
    #[cfg(feature = "render")]
    Gallery {
        #[command(flatten)]
        dirs: Dirs,
        #[arg(long)]
        out: PathBuf,
        /// Side of each preview tile in pixels.
        #[arg(long, default_value_t = 128, value_parser = clap::value_parser!(u32).range(16..=1024))]
        size: u32,
        #[arg(long)]
        backend: Option<String>,
    },
    /// Re-render a preview on every save: the materials, the templates
    /// and the scene are watched; mistakes are printed and the watch goes on.
    #[cfg(feature = "render")]
    Watch {
        #[command(flatten)]
        dirs: Dirs,
        /// Render this scene...
        #[arg(long)]
        scene: Option<PathBuf>,
        /// ...or this material on the standard preview scene (without
        /// either: the material whose file was saved last).
        #[arg(long)]
        material: Option<String>,
        /// Output PNG.
        #[arg(short, long, default_value = "preview.png")]
        out: PathBuf,
        /// Side of the standard preview in pixels.
        #[arg(long, default_value_t = 256, value_parser = clap::value_parser!(u32).range(16..=4096))]
        size: u32,
        /// Stop after N rounds (the first render counts).
        #[arg(long)]
        rounds: Option<u64>,
        /// Saves closer together than this many ms are one round.
        #[arg(long, default_value_t = 30)]
        debounce_ms: u64,
        #[arg(long)]
        backend: Option<String>,
    },
    /// Show a material's feature axes and how many variants they span.
    Variants {
        #[command(flatten)]
        dirs: Dirs,
        #[arg(long, default_value = DEFAULT_LIGHTS)]
        lights: String,
        /// List every variant too.
        #[arg(short, long)]
        verbose: bool,
        #[command(flatten)]
        specialize: Specialize,
        #[command(flatten)]
        budget: Budget,
        name: String,
    },
}

fn load(dirs: &Dirs, extra: Vec<PathBuf>) -> Result<Project, ExitCode> {
    let mut opts = LoadOptions::new(&dirs.materials, &dirs.templates);
    opts.extra_files = extra;
    Project::load(&opts).map_err(|report| {
        eprint!("{}", report.render());
        ExitCode::FAILURE
    })
}

/// `glaze check FILE...`.
fn check_command(
    dirs: &Dirs,
    spec: &str,
    files: &[PathBuf],
    budget: Budget,
) -> Result<(), ExitCode> {
    let mut opts = LoadOptions::new(&dirs.materials, &dirs.templates);
    opts.extra_files = files.to_vec();
    let variants = glaze_compile::check(&opts, spec, budget.max_variants).map_err(|report| {
        eprint!("{}", report.render());
        ExitCode::FAILURE
    })?;
    out!(
        "{} file(s) checked, {variants} variant(s) validated: no errors",
        files.len()
    );
    Ok(())
}

fn lights(spec: &str, project: &Project) -> Result<LightSpec, ExitCode> {
    LightSpec::parse(spec, &project.library).map_err(|e| {
        eprintln!("error: --lights {e}");
        ExitCode::FAILURE
    })
}

fn run(cli: Cli) -> Result<(), ExitCode> {
    match cli.command {
        Command::Build(args) => build::run(args),
        Command::Merge { out, parts } => merge(&out, &parts),
        #[cfg(feature = "render")]
        Command::Render {
            dirs,
            scene,
            out,
            width,
            height,
            backend,
            prewarm,
            miss_log,
            verbose,
            no_hoist,
            no_fallback,
            specialize,
            antialias,
            pipeline_cache,
        } => {
            let mut project = load(&dirs, Vec::new())?;
            let mut parsed = scene::load(
                &mut project,
                &scene,
                width,
                height,
                messages::Messages::Human,
            )?;
            if let Some(spec) = &antialias {
                render::override_antialias(&mut project, &mut parsed, spec)?;
            }
            render::render(
                project,
                &parsed,
                render::RenderArgs {
                    out: &out,
                    backend: backend.as_deref(),
                    prewarm: prewarm.as_deref(),
                    miss_log: miss_log.as_deref(),
                    verbose,
                    options: glaze_runtime::MaterialsOptions {
                        hoist: !no_hoist,
                        specialize: specialize.policy(),
                        fallback: !no_fallback,
                        ..Default::default()
                    },
                    pipeline_cache: pipeline_cache.as_deref(),
                },
            )
        }
        #[cfg(feature = "render")]
        Command::Preview {
            dirs,
            material,
            out,
            features,
            size,
            backend,
        } => author::run_preview(
            &dirs,
            &material,
            &out,
            features.as_deref(),
            size,
            backend.as_deref(),
        ),
        #[cfg(feature = "render")]
        Command::Gallery {
            dirs,
            out,
            size,
            backend,
        } => author::run_gallery(&dirs, &out, size, backend.as_deref()),
        #[cfg(feature = "render")]
        Command::Watch {
            dirs,
            scene,
            material,
            out,
            size,
            rounds,
            debounce_ms,
            backend,
        } => author::run_watch(
            &dirs,
            author::WatchArgs {
                scene,
                material,
                out,
                size,
                rounds,
                debounce_ms,
                backend,
            },
        ),
        #[cfg(feature = "render")]
        Command::Accuracy {
            dirs,
            out,
            markdown,
            quick,
            backend,
            only,
            material,
        } => accuracy_command(
            &dirs,
            &out,
            markdown.as_deref(),
            quick,
            backend.as_deref(),
            (only, material),
        ),
        Command::Check {
            dirs,
            lights: spec,
            files,
            budget,
            numerics,
            features,
        } => match numerics {
            Some(material) => {
                let hold = flags::parse_features(features.as_deref().unwrap_or(""))?;
                numerics::run(&load(&dirs, Vec::new())?, &material, &hold)
            }
            None => check_command(&dirs, &spec, &files, budget),
        },
        Command::Variants {
            dirs,
            lights: spec,
            verbose,
            specialize,
            budget,
            name,
        } => {
            let project = load(&dirs, Vec::new())?;
            let opts = BuildOptions {
                only: Some(vec![name]),
                specialize: specialize.policy(),
                max_variants: budget.max_variants,
                ..BuildOptions::new(lights(&spec, &project)?)
            };
            variants::print(&project, &opts, verbose)
        }
    }
}

/// `glaze merge`: the parts of a sharded build joined.
fn merge(out: &std::path::Path, parts: &[PathBuf]) -> Result<(), ExitCode> {
    let merged = glaze_compile::merge(parts).map_err(|e| {
        eprintln!("error: {e}");
        ExitCode::FAILURE
    })?;
    merged.write(out).map_err(|e| {
        eprintln!("error: cannot write `{}`: {e}", out.display());
        ExitCode::FAILURE
    })?;
    out!(
        "{} variants of {} parts, {} distinct shaders, in {}",
        merged.manifest.variants.len(),
        parts.len(),
        merged.shaders.len(),
        out.display()
    );
    Ok(())
}

/// `glaze accuracy`: every accuracy choice priced, written out.
#[cfg(feature = "render")]
fn accuracy_command(
    dirs: &Dirs,
    out: &std::path::Path,
    markdown: Option<&std::path::Path>,
    quick: bool,
    backend: Option<&str>,
    (only, material): (Option<Vec<String>>, Option<String>),
) -> Result<(), ExitCode> {
    let project = load(dirs, Vec::new())?;
    let command = std::iter::once("glaze".to_string())
        .chain(std::env::args().skip(1))
        .collect::<Vec<_>>()
        .join(" ");
    accuracy::run(
        project,
        out,
        markdown,
        glaze_accuracy::Options {
            quick,
            backend: backend
                .map(glaze_runtime::Backend::parse)
                .transpose()
                .map_err(|e| {
                    eprintln!("error: {e}");
                    ExitCode::FAILURE
                })?,
            only: only.as_deref(),
            material: material.as_deref(),
        },
        &command,
    )
}

fn main() -> ExitCode {
    match run(Cli::parse()) {
        Ok(()) => ExitCode::SUCCESS,
        Err(code) => code,
    }
}
