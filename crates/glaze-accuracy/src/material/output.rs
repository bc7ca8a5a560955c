//! The per-material families of what lies past the shading: the
//! antialiasing resolves, the transparency methods (for a material with
//! an alpha) and the display encodings, each against the material's
//! interpreted f64 reference.

use glaze_reference::encoding as enc;
use glaze_runtime::MaterialsOptions;
use glaze_scene::Scene;

use super::interpreted;
use crate::families::{entry, finish, header, parse};
use crate::{Entry, Progress, Run};

/// The antialiasing methods priced per material: the resolve families,
/// each at its usual setting.
const AA_CHOICES: &[(&str, &str)] = &[
    ("none", ""),
    ("ssaa rgss", "method = \"ssaa\"\npattern = \"rgss\""),
    (
        "ssaa grid 16",
        "method = \"ssaa\"\npattern = \"grid\"\nsamples = 16",
    ),
    (
        "accumulation rgss",
        "method = \"accumulation\"\npattern = \"rgss\"",
    ),
    ("msaa 4", "method = \"msaa\"\nsamples = 4"),
    ("morphological", "method = \"morphological\""),
];

/// Each antialiasing method on the material's scene — the sphere's
/// silhouette against the backdrop and the backdrop's edges, the material
/// shading every surface — against the box-filtered truth of its own
/// interpreted f64 reference (n × n stratified samples a pixel), over the
/// truth's edge pixels (where its samples see more than one surface), the
/// whole frame's time beside it.
pub(super) fn antialiasing(
    run: &Run<'_>,
    project: &mut glaze_compile::Project,
    name: &str,
    base: &Scene,
    progress: &mut dyn Progress,
) -> Result<Vec<Entry>, String> {
    use crate::antialias::{mean_max, method_name, params, parse_aa, pixel_errors};
    let family = format!("{name}-antialiasing");
    // The truth is the interpreter at n² samples a pixel: a smaller frame.
    let (n, (w, h)) = if run.opts.quick {
        (6, (48, 32))
    } else {
        (16, (96, 64))
    };
    progress.start(&family, AA_CHOICES.len() + 2);
    let mut s = base.clone();
    s.output.width = w;
    s.output.height = h;
    let programs = run.programs(&s)?;
    let truth = glaze_reference::truth_with(&s, &run.project.materials, n, Some(&programs))
        .map_err(|e| e.to_string())?;
    progress.step(&format!("the truth ({n}x{n} samples a pixel)"));
    let mut r = run.renderer(MaterialsOptions::default())?;
    let mut entries = Vec::new();
    for (choice, fields) in AA_CHOICES {
        let aa = parse_aa(project, fields)?;
        if let Some(glaze_scene::AaMethod::Msaa { samples }) = aa.as_ref().map(|a| &a.method)
            && !r.gpu().msaa_counts.contains(samples)
        {
            progress.step(&format!("{choice}: not offered"));
            continue;
        }
        let mut scene = s.clone();
        scene.output.antialias = aa.clone();
        let (img, _) = r.render(&scene).map_err(|e| e.to_string())?;
        let edges = pixel_errors(&img, &truth, &|i| truth.edge[i]);
        let all = mean_max(&pixel_errors(&img, &truth, &|_| true));
        let mut e = entry(
            &family,
            choice,
            &format!(
                "largest channel's absolute error over the edge pixels against the box-filtered truth of the material's f64 reference ({n}x{n} samples a pixel)"
            ),
            (mean_max(&edges).0, mean_max(&edges).1, edges.len()),
        );
        e.extra.insert("all pixels: mean".into(), all.0);
        let mut p = params(fields);
        if let Some(a) = &aa {
            p.insert("method".into(), method_name(a).into());
        }
        e.params = p;
        e.time_ms = run.median_frame_ms(&mut r, &scene)?;
        e.timed = format!("the whole frame (every pass), {w}x{h}");
        entries.push(e);
        progress.step(choice);
    }
    let repeat = run.median_frame_ms(&mut r, &s)?;
    progress.step("baseline again");
    Ok(finish(entries, repeat))
}

/// The transparency methods priced per material with an alpha.
const TRANSPARENCY_CHOICES: &[(&str, &str)] = &[
    ("sorted", "method = \"sorted\""),
    ("unsorted", "method = \"unsorted\""),
    ("screen door", "method = \"screen_door\""),
    ("stochastic 8", "method = \"stochastic\"\nsamples = 8"),
    ("depth peeling 4", "method = \"depth_peeling\"\nlayers = 4"),
    (
        "weighted mcguire_bavoil f16",
        "method = \"weighted\"\nweight = \"mcguire_bavoil\"\nformat = \"rgba16float\"",
    ),
    (
        "per-pixel list 16",
        "method = \"per_pixel_list\"\nmax_fragments = 16",
    ),
];

/// For a material with an alpha: four crossing, tilted layers of it
/// (`blend = "over"`, its `alpha` parameter at 0.45 where it has one) over
/// an opaque backdrop of it, by each transparency method, against the
/// exact composite of its interpreted reference — colour *and* alpha from
/// its variant — over the pixels behind a layer, with the frame's time.
pub(super) fn transparency(
    run: &Run<'_>,
    project: &mut glaze_compile::Project,
    name: &str,
    m: &glaze_material::Material,
    lights: &str,
    progress: &mut dyn Progress,
) -> Result<Vec<Entry>, String> {
    let family = format!("{name}-transparency");
    let (w, h) = run.opts.size();
    let mut text = header(w, h, 3.0);
    let alpha_param = if m.params.contains_key("alpha") {
        "[object.params]\nalpha = 0.45\n"
    } else {
        ""
    };
    // Not in back-to-front order in the file, so drawing order matters.
    for (i, z) in [0.45f64, -0.15, 0.15, -0.45].iter().enumerate() {
        let sign = if i % 2 == 0 { 1.0 } else { -1.0 };
        text += &format!(
            "[[object]]\nmesh = \"plane\"\nmaterial = {name:?}\ntranslate = [{:.2}, 0.0, {z:.2}]\nrotate_degrees = [{:.1}, {:.1}, 0.0]\nscale = [0.9, 0.8, 1.0]\nblend = \"over\"\n{alpha_param}\n",
            0.15 * sign,
            sign * 8.0,
            sign * 12.0,
        );
    }
    text += &format!(
        "[[object]]\nmesh = \"plane\"\nmaterial = {name:?}\ntranslate = [0.0, 0.0, -0.9]\nscale = [1.8, 1.4, 1.0]\n\n{lights}"
    );
    progress.start(&family, TRANSPARENCY_CHOICES.len() + 2);
    let mut scenes = Vec::new();
    for (choice, fields) in TRANSPARENCY_CHOICES {
        let t = format!("{text}\n[output.transparency]\n{fields}\n");
        let mut s = parse(project, &format!("<{name}: transparency {choice}>"), t)?;
        glaze_compile::textures::load_scene_textures(&project.sources, &mut s)
            .map_err(|d| project.sources.render(&d))?;
        scenes.push((choice, fields, s));
    }
    let exact = {
        let s = &scenes[0].2;
        let programs = run.programs(s)?;
        glaze_reference::render_transparency_with(s, &run.project.materials, Some(&programs))
            .map_err(|e| e.to_string())?
    };
    let covered: Vec<usize> = (0..exact.exact.len())
        .filter(|&i| exact.depth_complexity[i] > 0 && exact.method.comparable[i])
        .collect();
    progress.step("the exact composite");
    let mut r = run.renderer(MaterialsOptions::default())?;
    let mut entries = Vec::new();
    for (choice, fields, s) in &scenes {
        let (img, report) = r.render(s).map_err(|e| e.to_string())?;
        let errors: Vec<f64> = covered
            .iter()
            .map(|&i| {
                let (g, t) = (img.pixels[i], exact.exact[i]);
                (0..3)
                    .map(|k| (f64::from(g[k]) - t[k]).abs())
                    .fold(0.0, f64::max)
            })
            .collect();
        let mean = errors.iter().sum::<f64>() / errors.len().max(1) as f64;
        let max = errors.iter().copied().fold(0.0, f64::max);
        let mut e = entry(
            &family,
            choice,
            "largest channel's absolute error over the pixels behind at least one of 4 layers of the material against the exact composite of its f64 reference (colour and alpha from its interpreted variant)",
            (mean, max, errors.len()),
        );
        e.extra
            .insert("memory (KiB)".into(), report.target_bytes() as f64 / 1024.0);
        e.params = fields
            .lines()
            .filter_map(|l| l.split_once(" = "))
            .map(|(k, v)| (k.to_string(), v.trim_matches('"').to_string()))
            .collect();
        e.time_ms = run.median_frame_ms(&mut r, s)?;
        e.timed = format!("the whole frame (every pass), {w}x{h}");
        entries.push(e);
        progress.step(choice);
    }
    let repeat = run.median_frame_ms(&mut r, &scenes[0].2)?;
    progress.step("baseline again");
    Ok(finish(entries, repeat))
}

/// Each display encoding of the library on the material's own pixels: the
/// 8-bit codes the GPU's encoding writes for the f64 reference's values
/// (rounded to f32, as the linear target holds them) against their exact
/// sRGB codes, and the encode pass's time on the material's scene.
pub(super) fn encoding(
    run: &Run<'_>,
    name: &str,
    base: &Scene,
    progress: &mut dyn Progress,
) -> Result<Vec<Entry>, String> {
    let family = format!("{name}-encoding");
    let names: Vec<String> = run.project.library.encodings.keys().cloned().collect();
    let mut order: Vec<String> = names.iter().filter(|n| *n == "srgb").cloned().collect();
    order.extend(names.iter().filter(|n| *n != "srgb").cloned());
    progress.start(&family, order.len() + 2);
    let truth = interpreted(run, base)?;
    progress.step("the f64 reference");
    let values: Vec<f64> = truth
        .pixels
        .iter()
        .zip(&truth.object)
        .filter(|(_, o)| o.is_some())
        .flat_map(|(p, _)| p.to_array())
        .collect();
    let inputs: Vec<f32> = values.iter().map(|v| *v as f32).collect();
    let exact: Vec<u8> = values.iter().map(|v| enc::srgb_code(*v)).collect();
    let mut r = run.renderer(MaterialsOptions::default())?;
    let pixels = f64::from(base.output.width * base.output.height);
    let mut entries = Vec::new();
    let with_encoding = |e: &str, params: &[f64]| {
        let mut s = base.clone();
        s.output.encoding = e.to_string();
        s.output.encoding_params = params.to_vec();
        s
    };
    for e_name in &order {
        let params: Vec<f64> = run.project.library.encodings[e_name]
            .params
            .iter()
            .map(|p| if p == "gamma" { 2.2 } else { 1.0 })
            .collect();
        let codes = r
            .encode_values(e_name, &params, &inputs)
            .map_err(|e| e.to_string())?;
        let errs: Vec<u32> = codes
            .iter()
            .zip(&exact)
            .map(|(a, b)| (i32::from(*a) - i32::from(*b)).unsigned_abs())
            .collect();
        let mut e = entry(
            &family,
            e_name,
            "8-bit code against the exact sRGB code of the material's f64 reference, per channel of each covered pixel",
            (
                errs.iter().map(|e| f64::from(*e)).sum::<f64>() / errs.len().max(1) as f64,
                f64::from(errs.iter().copied().max().unwrap_or(0)),
                errs.len(),
            ),
        );
        e.extra.remove("pixels");
        e.extra.insert("channels".into(), errs.len() as f64);
        e.extra.insert(
            "wrong_codes".into(),
            errs.iter().filter(|e| **e > 0).count() as f64,
        );
        let s = with_encoding(e_name, &params);
        e.time_ms = run.median_ms(&mut r, &s, true)?.map(|t| t * 1e6 / pixels);
        e.timed = "encode pass, per megapixel".into();
        entries.push(e);
        progress.step(e_name);
    }
    let s = with_encoding(&order[0], &[]);
    let repeat = run.median_ms(&mut r, &s, true)?.map(|t| t * 1e6 / pixels);
    progress.step("baseline again");
    Ok(finish(entries, repeat))
}
