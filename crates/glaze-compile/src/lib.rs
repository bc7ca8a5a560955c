//! The variant compiler: loads a project (templates, `library.toml`,
//! materials), spans each material's variant space (feature values × light
//! counts), generates every variant through glaze-graph, validates it with
//! naga and writes content-hashed WGSL files and `manifest.json`.
//!
//! Use it from a `build.rs`:
//!
//! ```no_run
//! use glaze_compile::{BuildOptions, LightSpec, LoadOptions, Project, build};
//! let project = Project::load(&LoadOptions::new("materials", "templates"))
//!     .unwrap_or_else(|report| panic!("{}", report.render()));
//! let lights = LightSpec::parse("directional=0..2,point=0..4", &project.library).unwrap();
//! let out = build(&project, &BuildOptions::new(lights))
//!     .unwrap_or_else(|d| panic!("{}", project.sources.render(&d)));
//! out.write(std::path::Path::new("target/shaders")).unwrap();
//! ```

// Errors are cold and carry locations and help text; boxing them would only
// add noise at every construction site.
#![allow(clippy::result_large_err)]

mod atomic;
mod build;
mod cache;
mod check;
mod compile;
mod enumerate;
mod facts;
mod import;
mod inputs;
mod keys;
mod manifest;
mod merge;
pub mod meshes;
mod misses;
mod output;
pub mod paths;
mod project;
mod scene;
mod shape;
mod space;
mod targets;
pub mod textures;
mod validate;

pub use atomic::write_atomic;
pub use build::{
    BuildOptions, BuildOutput, BuildStats, Progress, assemble, build, build_record, build_variants,
    fingerprint, plan, plan_counts,
};
pub use cache::{CACHE_VERSION, Cache};
pub use check::check;
pub use compile::{
    CompileContext, CompiledVariant, HoistShaders, MAX_UNIFORM_LIGHT_BYTES, compile_one,
    compile_prepared, compile_variant, prepare,
};
pub use enumerate::{
    DEFAULT_MAX_VARIANTS, MAX_HELD_VARIANTS, SpaceCount, SpaceError, count, enumerate, thousands,
    ubershaders,
};
pub use glaze_graph::{FragmentOutput, Weight};
pub use glaze_key::{
    ANY_VALUE, Count, DEFAULT_SPECIALIZE_UP_TO, KeyError, LightKey, MAX_LIGHT_CONFIGS,
    MAX_SPECIALIZE_UP_TO, VariantKey, Workflow,
};
pub use inputs::{DepfileError, depfile, inputs, rerun_if_changed};
pub use keys::{KeyLightsError, KeySpace};
pub use manifest::{
    BuildRecord, EntryPoints, FeatureRecord, HoistRecord, KeyLightRecord, KeyRecord,
    LightBindingRecord, LightLayout, Manifest, MaterialRecord, ParamRecord, Shard,
    TextureBindingRecord, TextureRecord, VariantRecord, hash_wgsl,
};
pub use merge::{MergeError, merge};
pub use misses::{MissError, MissLog, MissRecord};
pub use output::up_to_date;
pub use project::{
    LoadOptions, MAX_SOURCE_BYTES, MAX_WALK_DEPTH, MAX_WALK_ENTRIES, Project, Report, read_bounded,
    read_source,
};
pub use scene::{SceneLoadError, load_scene, scene_inputs, scene_warnings};
pub use shape::Shapes;
pub use space::{
    ANY, DEFAULT_LIGHTS, Describe, LightSpec, LightSpecError, LightsError, Specialization,
    VariantSpec, specialize,
};
pub use targets::{Target, TargetFiles, translate};
pub use validate::{ValidationError, validate, validate_shaped, validate_source};
