//! The `area` family: every evaluation of the sphere, disk and rectangle
//! lights against their definition integrated densely in f64
//! (`glaze_reference::truth_of`), with GPU time.
//!
//! One scene per kind — a Lambert plane and a Lambert ball under one
//! light close enough that its size matters, the ball's far side seeing
//! the light cut by its horizon — so each error belongs to one kind.

use glaze_compile::Project;
use glaze_runtime::MaterialsOptions;
use glaze_scene::Scene;

use crate::families::{entry, finish, header, image_error, parse, reference};
use crate::{Entry, Options, Progress, Run};

/// The kinds, their light fields and their evaluations, in table order.
const KINDS: [(&str, &str, &[&str]); 3] = [
    (
        "sphere",
        "position = [-0.2, 0.1, 0.45]\nradius = 0.3\n",
        &["representative", "sampled4", "sampled16", "sampled64"],
    ),
    (
        "disk",
        "position = [-0.2, 0.1, 0.45]\nnormal = [0.3, 0.2, -1.0]\nradius = 0.35\n",
        &[
            "representative",
            "sampled4",
            "sampled16",
            "sampled64",
            "polygon",
        ],
    ),
    (
        "rect",
        "position = [-0.2, 0.1, 0.45]\nhalf_u = [0.4, 0.05, 0.0]\nhalf_v = [0.0, -0.25, 0.1]\n",
        &[
            "representative",
            "sampled4",
            "sampled16",
            "sampled64",
            "polygon",
        ],
    ),
];

/// Every scene of the family, parsed once: per kind, per evaluation.
pub(crate) struct AreaScenes {
    kinds: Vec<(&'static str, Vec<(String, Scene)>)>,
    /// Elements per side of the truth's grid.
    grid: u32,
}

impl AreaScenes {
    pub fn new(p: &mut Project, opts: Options<'_>) -> Result<Self, String> {
        let (w, h) = opts.size();
        let mut kinds = Vec::new();
        for (kind, fields, evaluations) in KINDS {
            let mut scenes = Vec::new();
            for ev in evaluations {
                let text = header(w, h, 2.6)
                    + "[[object]]\nmesh = \"plane\"\nmaterial = \"lambert\"\nscale = [1.6, 1.2, 1.0]\n\n\
                       [[object]]\nmesh = \"sphere\"\nmaterial = \"lambert\"\ntranslate = [0.45, -0.3, 0.22]\nscale = [0.22, 0.22, 0.22]\n\n"
                    + &format!(
                        "[[light]]\ntype = \"{kind}\"\ncolor = [1.0, 0.9, 0.8]\nr0 = 0.4\nevaluation = \"{ev}\"\n{fields}"
                    );
                scenes.push((
                    ev.to_string(),
                    parse(p, &format!("area-{kind}-{ev}.toml"), text)?,
                ));
            }
            kinds.push((kind, scenes));
        }
        Ok(Self {
            kinds,
            grid: if opts.quick { 16 } else { 96 },
        })
    }
}

/// One family per kind (`area-sphere`, `area-disk`, `area-rect`), so
/// that each table and Pareto front compares one light's evaluations.
pub(crate) fn area(
    run: &Run<'_>,
    scenes: &AreaScenes,
    progress: &mut dyn Progress,
) -> Result<Vec<Entry>, String> {
    let steps: usize = scenes.kinds.iter().map(|(_, s)| s.len() + 2).sum();
    progress.start("area", steps);
    let mut r = run.renderer(MaterialsOptions::default())?;
    let mut entries = Vec::new();
    for (kind, list) in &scenes.kinds {
        let family = format!("area-{kind}");
        let base = &list[0].1;
        let truth = reference(&glaze_reference::truth_of(base, scenes.grid), run)?;
        // How far the truth itself is from converged: the same integral on
        // a grid half as fine.
        let coarse = reference(&glaze_reference::truth_of(base, scenes.grid / 2), run)?;
        let (truth_change, _, _) = crate::families::reference_error(&coarse, &truth);
        progress.step(&format!("{kind}: the truth"));
        let mut kind_entries = Vec::new();
        for (ev, s) in list {
            let (img, _) = r.render(s).map_err(|e| e.to_string())?;
            let mut e = evaluation_entry(
                (&family, ev),
                "relative error of the lit plane and ball against the light's definition integrated in f64",
                (s, &img, &truth),
                scenes.grid,
                "closed form",
            );
            e.extra
                .insert("truth_change_half_grid".into(), truth_change);
            e.time_ms = run.median_ms(&mut r, s, false)?;
            kind_entries.push(e);
            progress.step(&format!("{kind} {ev}"));
        }
        let repeat = run.median_ms(&mut r, base, false)?;
        progress.step(&format!("{kind}: baseline again"));
        entries.extend(finish(kind_entries, repeat));
    }
    Ok(entries)
}

/// An area light evaluation's entry: its error against `truth`, its
/// sample count (`closed` names a closed form) and the truth's grid.
pub(crate) fn evaluation_entry(
    (family, ev): (&str, &str),
    metric: &str,
    (s, img, truth): (
        &Scene,
        &glaze_render::LinearImage,
        &glaze_reference::ReferenceImage,
    ),
    grid: u32,
    closed: &str,
) -> Entry {
    let mut e = entry(family, ev, metric, image_error(img, truth, true));
    e.params.insert(
        "samples".into(),
        match (s.lights[0].samples, ev) {
            (Some(n), _) => n.to_string(),
            (None, "representative") => "1 (centre)".into(),
            _ => closed.into(),
        },
    );
    e.extra.insert("truth_grid".into(), grid as f64);
    e
}
