//! The `antialiasing` family: every method, pattern, sample count and
//! filter on the scenes of `tests/scenes/aa`, its error against the
//! box-filtered truth over the edge pixels of the edge scenes and over the
//! zone plate, the GPU time of its whole frame and the memory of its
//! targets — and enlarged crops of the same edge by every choice.

use std::collections::BTreeMap;

use glaze_compile::Project;
use glaze_reference::Truth;
use glaze_render::LinearImage;
use glaze_runtime::MaterialsOptions;
use glaze_scene::{Antialias, Scene};

use crate::{Crop, Entry, Options, Progress, Run};

/// The choices measured, as `[output.antialias]` fields (`""`: none, the
/// baseline).
const CHOICES: &[(&str, &str)] = &[
    ("none", ""),
    (
        "ssaa grid 4",
        "method = \"ssaa\"\npattern = \"grid\"\nsamples = 4",
    ),
    (
        "ssaa grid 16",
        "method = \"ssaa\"\npattern = \"grid\"\nsamples = 16",
    ),
    (
        "ssaa grid 64",
        "method = \"ssaa\"\npattern = \"grid\"\nsamples = 64",
    ),
    ("ssaa rgss", "method = \"ssaa\"\npattern = \"rgss\""),
    (
        "ssaa rgss tent",
        "method = \"ssaa\"\npattern = \"rgss\"\nfilter = \"tent\"",
    ),
    (
        "ssaa rgss gaussian",
        "method = \"ssaa\"\npattern = \"rgss\"\nfilter = \"gaussian\"",
    ),
    (
        "ssaa grid 16 lanczos",
        "method = \"ssaa\"\npattern = \"grid\"\nsamples = 16\nfilter = \"lanczos\"",
    ),
    (
        "ssaa jitter 16",
        "method = \"ssaa\"\npattern = \"jitter\"\nsamples = 16",
    ),
    (
        "ssaa halton 8",
        "method = \"ssaa\"\npattern = \"halton\"\nsamples = 8",
    ),
    (
        "ssaa halton 16",
        "method = \"ssaa\"\npattern = \"halton\"\nsamples = 16",
    ),
    ("ssaa quincunx", "method = \"ssaa\"\npattern = \"quincunx\""),
    ("ssaa flipquad", "method = \"ssaa\"\npattern = \"flipquad\""),
    (
        "accumulation rgss",
        "method = \"accumulation\"\npattern = \"rgss\"",
    ),
    (
        "accumulation grid 16",
        "method = \"accumulation\"\npattern = \"grid\"\nsamples = 16",
    ),
    (
        "accumulation halton 16 tent",
        "method = \"accumulation\"\npattern = \"halton\"\nsamples = 16\nfilter = \"tent\"",
    ),
    ("msaa 2", "method = \"msaa\"\nsamples = 2"),
    ("msaa 4", "method = \"msaa\"\nsamples = 4"),
    ("morphological", "method = \"morphological\""),
];

/// The edge scenes (error over their edge pixels) and the zone plate.
const EDGE_SCENES: [&str; 5] = ["edge-2deg", "edge-30deg", "edge-45deg", "sliver", "star"];

pub(crate) struct AaScenes {
    edges: Vec<(String, Scene)>,
    zone: Scene,
    /// The 30° edge at a size where the frame's work, not its passes'
    /// overhead, is timed.
    timing: Scene,
    /// The 2° edge, for the crops.
    crop: Scene,
    choices: Vec<(String, Option<Antialias>, BTreeMap<String, String>)>,
}

pub(crate) fn parse_aa(p: &mut Project, fields: &str) -> Result<Option<Antialias>, String> {
    if fields.is_empty() {
        return Ok(None);
    }
    let file = p
        .sources
        .add(format!("antialias {fields}"), fields.to_string());
    glaze_scene::parse_antialias(file, p.sources.text(file)).map_err(|e| {
        let d: Vec<_> = e
            .iter()
            .map(glaze_diag::ToDiagnostic::to_diagnostic)
            .collect();
        p.sources.render(&d)
    })
}

/// `fields` as parameters for the table: pattern, samples, filter.
pub(crate) fn params(fields: &str) -> BTreeMap<String, String> {
    fields
        .lines()
        .filter_map(|l| l.split_once(" = "))
        .filter(|(k, _)| *k != "method")
        .map(|(k, v)| (k.to_string(), v.trim_matches('"').to_string()))
        .collect()
}

impl AaScenes {
    pub fn new(p: &mut Project, opts: Options) -> Result<Self, String> {
        let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
        let load = |p: &mut Project, name: &str| -> Result<Scene, String> {
            let rel = format!("aa/{name}.toml");
            let text = std::fs::read_to_string(root.join("tests/scenes").join(&rel))
                .map_err(|e| format!("{rel}: {e}"))?;
            crate::families::parse(p, &rel, text)
        };
        let mut edges = Vec::new();
        for name in EDGE_SCENES {
            edges.push((name.to_string(), load(p, name)?));
        }
        let zone = load(p, "zone-plate")?;
        let mut timing = edges[1].1.clone();
        let side = if opts.quick { 64 } else { 512 };
        timing.output.width = side;
        timing.output.height = side;
        let crop = edges[0].1.clone();
        let mut choices = Vec::new();
        for (name, fields) in CHOICES {
            choices.push((name.to_string(), parse_aa(p, fields)?, params(fields)));
        }
        Ok(Self {
            edges,
            zone,
            timing,
            crop,
            choices,
        })
    }
}

/// Per-pixel error: the largest channel's absolute error.
pub(crate) fn pixel_errors(
    img: &LinearImage,
    truth: &Truth,
    pick: &dyn Fn(usize) -> bool,
) -> Vec<f64> {
    img.pixels
        .iter()
        .zip(&truth.pixels)
        .enumerate()
        .filter(|(i, _)| pick(*i))
        .map(|(_, (g, t))| {
            (0..3)
                .map(|k| (g[k] as f64 - t[k]).abs())
                .fold(0.0, f64::max)
        })
        .collect()
}

pub(crate) fn mean_max(e: &[f64]) -> (f64, f64) {
    (
        e.iter().sum::<f64>() / e.len().max(1) as f64,
        e.iter().copied().fold(0.0, f64::max),
    )
}

/// The crop of the 2° edge shown for each choice: a stretch of its top
/// edge, where one sample a pixel makes a long stair step.
const CROP: (u32, u32, u32) = (24, 2, 20);

pub(crate) fn antialiasing(
    run: &Run<'_>,
    scenes: &mut AaScenes,
    progress: &mut dyn Progress,
) -> Result<(Vec<Entry>, Vec<Crop>), String> {
    let n_truth = if run.opts.quick { 8 } else { 48 };
    progress.start(
        "antialiasing",
        scenes.edges.len() + 1 + scenes.choices.len() + 1,
    );
    let materials = &run.project.materials;
    let mut truths = Vec::new();
    for (name, s) in &scenes.edges {
        truths.push(glaze_reference::truth(s, materials, n_truth).map_err(|e| e.to_string())?);
        progress.step(&format!("the truth of {name}"));
    }
    let zone_truth =
        glaze_reference::truth(&scenes.zone, materials, n_truth).map_err(|e| e.to_string())?;
    progress.step("the truth of the zone plate");
    let mut r = run.renderer(MaterialsOptions::default())?;
    let mut entries = Vec::new();
    let mut crops = Vec::new();
    let with = |s: &Scene, aa: &Option<Antialias>| {
        let mut s = s.clone();
        s.output.antialias = aa.clone();
        s
    };
    for (choice, aa, params) in &scenes.choices {
        // A count the device lacks (MSAA 2 on lavapipe) is skipped, and
        // said so.
        if let Some(glaze_scene::AaMethod::Msaa { samples }) = aa.as_ref().map(|a| &a.method)
            && *samples > 1
            && !r.gpu().msaa_counts.contains(samples)
        {
            progress.step(&format!("{choice}: not offered"));
            continue;
        }
        let mut edge_errors = Vec::new();
        let mut shallow = 0.0;
        for ((name, s), truth) in scenes.edges.iter().zip(&truths) {
            let (img, _) = r.render(&with(s, aa)).map_err(|e| e.to_string())?;
            let e = pixel_errors(&img, truth, &|i| truth.edge[i]);
            if name == "edge-2deg" {
                shallow = mean_max(&e).0;
            }
            edge_errors.extend(e);
        }
        let (img, _) = r
            .render(&with(&scenes.zone, aa))
            .map_err(|e| e.to_string())?;
        let zone = mean_max(&pixel_errors(&img, &zone_truth, &|_| true));
        let (mean, max) = mean_max(&edge_errors);
        let timing = with(&scenes.timing, aa);
        let (_, report) = r.render(&timing).map_err(|e| e.to_string())?;
        let extra = BTreeMap::from([
            ("2° edge: mean".to_string(), shallow),
            ("zone plate: mean".to_string(), zone.0),
            ("zone plate: worst".to_string(), zone.1),
            (
                "targets (MiB)".to_string(),
                report.target_bytes() as f64 / (1024.0 * 1024.0),
            ),
        ]);
        let edge_pixels = edge_errors.len();
        let mut params = params.clone();
        if let Some(a) = aa {
            params.insert("method".into(), method_name(a).into());
        }
        entries.push(Entry {
            family: "antialiasing".into(),
            choice: choice.clone(),
            params,
            metric: format!(
                "largest channel's absolute error over the {edge_pixels} edge pixels (those whose truth samples see more than one surface) of the five edge scenes of tests/scenes/aa (64x64 each: 2°, 30° and 45° edges, a sliver, a star) against the box-filtered truth ({n}x{n} stratified samples a pixel); for the zone plate, over all its pixels",
                n = n_truth
            ),
            mean_error: mean,
            max_error: max,
            extra,
            time_ms: run.median_frame_ms(&mut r, &timing)?,
            timed: format!(
                "the whole frame (every pass), 30° edge at {}x{}",
                timing.output.width, timing.output.height
            ),
            repeat_ratio: None,
            baseline: false,
        });
        let (shown, _) = r
            .render_display(&with(&scenes.crop, aa))
            .map_err(|e| e.to_string())?;
        let (x0, y0, side) = CROP;
        let codes = shown.crop(x0, y0, side, side);
        crops.push(Crop {
            family: "antialiasing".into(),
            choice: choice.clone(),
            width: side,
            height: side,
            codes,
        });
        progress.step(choice);
    }
    let repeat = run.median_frame_ms(&mut r, &with(&scenes.timing, &scenes.choices[0].1))?;
    progress.step("baseline again");
    Ok((crate::families::finish(entries, repeat), crops))
}

pub(crate) fn method_name(a: &Antialias) -> &'static str {
    match a.method {
        glaze_scene::AaMethod::Ssaa(_) => "ssaa",
        glaze_scene::AaMethod::Accumulation(_) => "accumulation",
        glaze_scene::AaMethod::Msaa { .. } => "msaa",
        glaze_scene::AaMethod::Morphological(_) => "morphological",
    }
}
