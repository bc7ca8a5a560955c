//! `glaze accuracy`: a fixed suite over every accuracy choice glaze has,
//! each priced in error against the f64 reference and in GPU time, side
//! by side.
//!
//! Families (each a set of choices for the same job, measured on the same
//! scene in one run, the first choice — the baseline — timed again at the
//! end so that the run's noise is visible):
//!
//! - `capsule`: the representative point against the integration at 4, 8,
//!   16 and 32 samples and its closed form (`segment`), against a
//!   1,024-sample f64 integral;
//! - `area`: the sphere, disk and rectangle lights by representative
//!   point, by 4, 16 and 64 samples and (disk, rectangle) by their closed
//!   form, against their definition integrated on a dense grid in f64;
//! - `shadows` (`shadows-hard`, `-soft`, `-bias`): shadow maps by size,
//!   filter (hard, PCF, PCSS) and bias against shadow rays traced in f64,
//!   with the whole frame's time and the maps' memory;
//! - `brdf`: `standard`'s approximations (Schlick's Fresnel, the
//!   separable, Hammon and Kelemen visibilities) and options (Burley's
//!   diffuse, multiscatter) on spheres at four roughnesses, dielectric
//!   and metal, against the exact form in f64; `brdf-area`: a disk
//!   light's evaluations shading `standard` against the disk's integral;
//! - `stage`: per pixel (renormalised or not), per vertex, flat, against
//!   the per-pixel f64 shade;
//! - `hoisting`: material-rate nodes hoisted or per pixel — both exact;
//! - `light_count`: exact counts or the dynamic variant — both exact;
//! - `encoding`: every display encoding of the library, its 8-bit code
//!   against the exact sRGB code over 2¹⁶ evenly spaced inputs and the
//!   f32 neighbours of every code boundary, and the encode pass's time;
//! - `decoding`: c², c^2.2 and the exact inverse of 8-bit codes (CPU);
//! - `antialiasing`: every antialiasing method, pattern, sample count and
//!   filter on the scenes of `tests/scenes/aa` against the box-filtered
//!   truth, with the whole frame's time and its targets' memory, and
//!   crops of the same edge (`plots/antialiasing-crops.png`);
//! - `transparency`: every transparency method and its parameter on
//!   stacks of 1–64 crossing layers against the exact composite, the
//!   whole frame's time and the memory of its targets and buffers, a
//!   table per depth complexity (`transparency-<n>`), and the 8-layer
//!   stack by every method (`plots/transparency-8-crops.png`).
//!
//! Output ([`Report`]): `accuracy.json`, `accuracy.md` (a table per
//! family) and `plots/<family>.svg|png` (error against time, the Pareto
//! front marked).

mod antialias;
mod area;
mod brdf;
mod fallback;
mod families;
mod material;
mod plot;
mod shadows;
mod texture;
mod transparency;
mod write;

use std::collections::BTreeMap;

use glaze_compile::Project;
use glaze_render::Renderer;
use glaze_runtime::{Backend, Gpu, MaterialsOptions};
use glaze_scene::Scene;
use serde::{Deserialize, Serialize};

pub use plot::{plots_have_text, write_plots};

/// How thoroughly to measure.
#[derive(Clone, Copy, Debug)]
pub struct Options<'a> {
    /// Small images, few frames, fewer inputs: a smoke run (what the
    /// tests run).
    pub quick: bool,
    pub backend: Option<Backend>,
    /// Only these families (`None`: all of them).
    pub only: Option<&'a [String]>,
    /// Instead of the suite: this material's own families
    /// (`<name>-features`, `<name>-lights-<kind>`), priced against its
    /// interpreted f64 reference.
    pub material: Option<&'a str>,
}

/// Every family, in run order.
pub const FAMILIES: [&str; 13] = [
    "capsule",
    "area",
    "shadows",
    "brdf",
    "stage",
    "hoisting",
    "light_count",
    "encoding",
    "decoding",
    "antialiasing",
    "texture",
    "transparency",
    "fallback",
];

impl Options<'_> {
    fn runs(&self, family: &str) -> bool {
        self.only.is_none_or(|o| o.iter().any(|f| f == family))
    }

    fn frames(&self) -> usize {
        if self.quick { 3 } else { 15 }
    }

    fn warmup(&self) -> usize {
        if self.quick { 1 } else { 3 }
    }

    /// Image size of the rendered families.
    fn size(&self) -> (u32, u32) {
        if self.quick { (48, 32) } else { (256, 192) }
    }
}

/// One choice, measured.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
pub struct Entry {
    pub family: String,
    pub choice: String,
    #[serde(default)]
    pub params: BTreeMap<String, String>,
    /// What the error measures.
    pub metric: String,
    pub mean_error: f64,
    pub max_error: f64,
    /// Further figures of the error (e.g. `wrong_codes`).
    #[serde(default)]
    pub extra: BTreeMap<String, f64>,
    /// Median GPU time of the measured pass in ms (timestamp queries:
    /// CPU time of execution on lavapipe); `None` where the adapter has no
    /// timestamps or the choice runs on the CPU.
    pub time_ms: Option<f64>,
    /// What `time_ms` times.
    pub timed: String,
    /// The family's baseline, timed again last, over its first timing:
    /// how far apart two runs of the same thing are.
    pub repeat_ratio: Option<f64>,
    pub baseline: bool,
}

/// A whole run.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
pub struct Report {
    pub date: String,
    pub adapter: String,
    pub backend: String,
    pub quick: bool,
    pub frames: usize,
    pub warmup: usize,
    pub entries: Vec<Entry>,
    /// The same picture by every choice of a family, for
    /// `plots/<family>-crops.png` (not in the JSON): the same edge by every
    /// antialiasing choice, the same layers by every transparency method.
    #[serde(skip)]
    pub crops: Vec<Crop>,
    /// Figures that are curves, not choices: `plots/<family>-<name>.png`
    /// (the white furnace of `standard` against roughness).
    #[serde(default)]
    pub curves: Vec<Curve>,
}

/// Lines of y against x, drawn in one plot.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
pub struct Curve {
    pub family: String,
    /// The plot's name: `plots/<family>-<name>.svg|png`.
    pub name: String,
    pub title: String,
    pub x: String,
    pub y: String,
    /// `(label, points)` per line.
    pub lines: Vec<(String, Vec<(f64, f64)>)>,
}

/// A picture of 8-bit display codes, row by row: one choice's rendering
/// of the same scene as the other crops of its family.
#[derive(Clone, Debug, PartialEq)]
pub struct Crop {
    /// The family whose table shows it (`plots/<family>-crops.png`).
    pub family: String,
    pub choice: String,
    pub width: u32,
    pub height: u32,
    pub codes: Vec<[u8; 3]>,
}

impl Report {
    /// The families, in run order.
    pub fn families(&self) -> Vec<&str> {
        let mut out: Vec<&str> = Vec::new();
        for e in &self.entries {
            if !out.contains(&e.family.as_str()) {
                out.push(&e.family);
            }
        }
        out
    }

    pub fn to_json(&self) -> String {
        let mut s = serde_json::to_string_pretty(self).expect("a report serialises");
        s.push('\n');
        s
    }

    /// The tables, with plots linked at `plots` (a path relative to the
    /// Markdown file).
    pub fn to_markdown(&self, command: &str, plots: &str) -> String {
        write::markdown(self, command, plots)
    }
}

/// What a family reports as it goes.
pub trait Progress {
    fn start(&mut self, family: &str, steps: usize);
    fn step(&mut self, what: &str);
}

/// No progress shown.
pub struct Quiet;

impl Progress for Quiet {
    fn start(&mut self, _: &str, _: usize) {}
    fn step(&mut self, _: &str) {}
}

/// Context of a run: the project, a GPU and the options.
pub(crate) struct Run<'p> {
    /// Shared with every renderer the run makes.
    pub project: std::sync::Arc<Project>,
    pub opts: Options<'p>,
    pub backend: Backend,
    /// The interpreted reference's key space, built on first use (it
    /// walks every material's graph).
    keys: std::sync::OnceLock<glaze_compile::KeySpace>,
}

impl Run<'_> {
    /// The variants `s`'s objects draw with, for the interpreter (f64).
    pub fn programs(&self, s: &Scene) -> Result<glaze_reference::Programs, String> {
        let keys = self
            .keys
            .get_or_init(|| glaze_reference::Programs::keys(&self.project));
        glaze_reference::Programs::with_keys(
            &self.project,
            keys,
            s,
            glaze_reference::Which::All,
            glaze_interp::Precision::F64,
        )
        .map_err(|e| e.to_string())
    }

    pub fn renderer(&self, options: MaterialsOptions) -> Result<Renderer, String> {
        let gpu = Gpu::new(Some(self.backend)).map_err(|e| e.to_string())?;
        Ok(Renderer::with_options(gpu, self.project.clone(), options))
    }

    /// The median time of the material pass (or the encode pass, for
    /// `display`) over the run's frames, after its warm-up frames (the
    /// first draws include the JIT compile).
    pub fn median_ms(
        &self,
        r: &mut Renderer,
        s: &Scene,
        display: bool,
    ) -> Result<Option<f64>, String> {
        let frame = |r: &mut Renderer| -> Result<Option<f64>, String> {
            if display {
                r.render_display(s)
                    .map(|(_, f)| f.encode_ns)
                    .map_err(|e| e.to_string())
            } else {
                r.render(s)
                    .map(|(_, f)| f.pass_ns)
                    .map_err(|e| e.to_string())
            }
        };
        for _ in 0..self.opts.warmup() {
            frame(r)?;
        }
        let mut t = Vec::new();
        for _ in 0..self.opts.frames() {
            if let Some(ns) = frame(r)? {
                t.push(ns / 1e6);
            }
        }
        if t.is_empty() {
            return Ok(None);
        }
        t.sort_by(f64::total_cmp);
        Ok(Some(t[t.len() / 2]))
    }
}

impl Run<'_> {
    /// The median GPU time of a whole frame (every pass) over the run's
    /// frames, after its warm-up frames.
    pub fn median_frame_ms(&self, r: &mut Renderer, s: &Scene) -> Result<Option<f64>, String> {
        for _ in 0..self.opts.warmup() {
            r.render(s).map_err(|e| e.to_string())?;
        }
        let mut t = Vec::new();
        for _ in 0..self.opts.frames() {
            if let Some(ns) = r.render(s).map_err(|e| e.to_string())?.1.frame_ns {
                t.push(ns / 1e6);
            }
        }
        if t.is_empty() {
            return Ok(None);
        }
        t.sort_by(f64::total_cmp);
        Ok(Some(t[t.len() / 2]))
    }
}

/// Runs the suite (every family, or `opts.only`).
pub fn run(
    mut project: Project,
    opts: Options<'_>,
    date: &str,
    progress: &mut dyn Progress,
) -> Result<Report, String> {
    let gpu = Gpu::new(opts.backend).map_err(|e| e.to_string())?;
    let adapter = gpu.adapter.name.clone();
    let backend = gpu.backend;
    drop(gpu);
    if let Some(f) = opts
        .only
        .and_then(|o| o.iter().find(|f| !FAMILIES.contains(&f.as_str())))
    {
        return Err(format!(
            "no family `{f}`; the families are {}",
            FAMILIES.join(", ")
        ));
    }
    let (entries, crops, curves) = match opts.material {
        Some(name) => {
            let run = Run {
                project: std::sync::Arc::new(project.clone()),
                opts,
                backend,
                keys: Default::default(),
            };
            let entries = material::material(&run, &mut project, name, progress)?;
            (entries, Vec::new(), Vec::new())
        }
        None => suite(project, opts, backend, progress)?,
    };
    Ok(Report {
        date: date.to_string(),
        adapter,
        backend: backend.to_string(),
        quick: opts.quick,
        frames: opts.frames(),
        warmup: opts.warmup(),
        entries,
        crops,
        curves,
    })
}

/// A run's entries, crops and curves.
type Measured = (Vec<Entry>, Vec<Crop>, Vec<Curve>);

/// The suite's families (or `opts.only`), in run order.
fn suite(
    mut project: Project,
    opts: Options<'_>,
    backend: Backend,
    progress: &mut dyn Progress,
) -> Result<Measured, String> {
    let mut scenes = families::Scenes::new(&mut project, opts)?;
    let mut aa_scenes = antialias::AaScenes::new(&mut project, opts)?;
    let area_scenes = if opts.runs("area") {
        Some(area::AreaScenes::new(&mut project, opts)?)
    } else {
        None
    };
    let shadow_scenes = if opts.runs("shadows") {
        Some(shadows::ShadowScenes::new(&mut project, opts)?)
    } else {
        None
    };
    let brdf_scene = if opts.runs("brdf") {
        Some(brdf::BrdfScene::new(&mut project, opts)?)
    } else {
        None
    };
    let texture_scenes = if opts.runs("texture") {
        Some(texture::TextureScenes::new(&mut project, opts)?)
    } else {
        None
    };
    let tr_scenes = if opts.runs("transparency") {
        Some(transparency::TrScenes::new(&mut project, opts)?)
    } else {
        None
    };
    // The fallback family's scenes join the project before it is shared.
    let fallback_scenes = if opts.runs("fallback") {
        let names = fallback::materials(&project, opts.quick);
        Some(fallback::scenes(opts.size().1, &mut project, &names)?)
    } else {
        None
    };
    let run = Run {
        project: project.into(),
        opts,
        backend,
        keys: Default::default(),
    };
    let mut entries = Vec::new();
    let mut crops = Vec::new();
    let mut curves = Vec::new();
    if opts.runs("capsule") {
        entries.extend(families::capsule(&run, &mut scenes, progress)?);
    }
    if let Some(scenes) = &area_scenes {
        entries.extend(area::area(&run, scenes, progress)?);
    }
    if let Some(scenes) = &shadow_scenes {
        entries.extend(shadows::shadows(&run, scenes, progress)?);
    }
    if let Some(scene) = &brdf_scene {
        entries.extend(brdf::brdf(&run, scene, progress)?);
        entries.extend(brdf::brdf_area(&run, scene, progress)?);
        curves.push(brdf::furnace(opts));
    }
    if opts.runs("stage") {
        entries.extend(families::stage(&run, &mut scenes, progress)?);
    }
    if opts.runs("hoisting") {
        entries.extend(families::hoisting(&run, &mut scenes, progress)?);
    }
    if opts.runs("light_count") {
        entries.extend(families::light_count(&run, &mut scenes, progress)?);
    }
    if opts.runs("encoding") {
        entries.extend(families::encoding(&run, &mut scenes, progress)?);
    }
    if opts.runs("decoding") {
        entries.extend(families::decoding(progress));
    }
    if opts.runs("antialiasing") {
        let (e, c) = antialias::antialiasing(&run, &mut aa_scenes, progress)?;
        entries.extend(e);
        crops = c;
    }
    if let Some(t) = &texture_scenes {
        let (e, c) = texture::texture(&run, t, progress)?;
        entries.extend(e);
        crops.extend(c);
    }
    if let Some(tr) = &tr_scenes {
        let (e, c) = transparency::transparency(&run, tr, progress)?;
        entries.extend(e);
        crops.extend(c);
    }
    if let Some(s) = &fallback_scenes {
        entries.extend(fallback::fallback(&run, s, progress)?);
    }
    Ok((entries, crops, curves))
}
