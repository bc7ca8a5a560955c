//! A material on the standard preview scene, and contact sheets: one
//! labelled tile per feature combination.
//!
//! The standard scene is ordinary scene text, parsed and checked like any
//! scene, so a preview is exactly what `glaze render` would draw: a ball
//! in front of a backdrop under a key directional light and a warm fill
//! point light (the key alone for a material that takes one light).

use glaze_compile::Project;
use glaze_diag::ToDiagnostic;
use glaze_material::Material;
use glaze_render::{DisplayImage, Renderer};
use glaze_scene::{Scene, SceneContext, parse_scene};
use plotters::prelude::*;

/// The most tiles a sheet draws; past it the combinations must be named.
pub const MAX_TILES: usize = 64;

/// Feature values by name, in the material's axis order.
pub type Features = Vec<(String, String)>;

/// Every combination of the material's feature values (pinned axes keep
/// their pin), with the axes named in `fixed` held to their given value;
/// an unknown axis or value is an error naming what exists.
pub fn combinations(m: &Material, fixed: &[(String, String)]) -> Result<Vec<Features>, String> {
    for (name, value) in fixed {
        let Some((_, f)) = m.feature(name) else {
            let axes: Vec<&str> = m.features.iter().map(|f| f.name.as_str()).collect();
            return Err(format!(
                "material `{}` has no feature `{name}` (its features: {})",
                m.name,
                if axes.is_empty() {
                    "none".into()
                } else {
                    axes.join(", ")
                }
            ));
        };
        if !f.values.contains(value) {
            return Err(format!(
                "feature `{name}` of `{}` has no value `{value}` (its values: {})",
                m.name,
                f.values.join(", ")
            ));
        }
    }
    let mut out: Vec<Features> = vec![Vec::new()];
    for (i, f) in m.features.iter().enumerate() {
        let values: Vec<String> = match fixed.iter().find(|(n, _)| *n == f.name) {
            Some((_, v)) => vec![v.clone()],
            None => m
                .axis_values(i)
                .into_iter()
                .map(|v| f.values[v].clone())
                .collect(),
        };
        out = out
            .into_iter()
            .flat_map(|c| {
                values.iter().map(move |v| {
                    let mut c = c.clone();
                    c.push((f.name.clone(), v.clone()));
                    c
                })
            })
            .collect();
        if out.len() > MAX_TILES {
            return Err(format!(
                "`{}` has more than {MAX_TILES} feature combinations; fix some with --features",
                m.name
            ));
        }
    }
    Ok(out)
}

/// The text of the standard preview scene for `material` with these
/// feature values, `size` × `size` pixels.
pub fn scene_text(m: &Material, features: &[(String, String)], size: u32) -> String {
    let mut s = format!(
        "# glaze preview of `{}`\n[output]\nwidth = {size}\nheight = {size}\n\n\
         [camera]\nposition = [0.0, 0.4, 3.0]\ntarget = [0.0, 0.0, 0.0]\nfov_y_degrees = 40.0\n\n\
         [[object]]\nmesh = \"plane\"\nmaterial = \"{0}\"\ntranslate = [0.0, 0.0, -0.7]\nscale = [1.6, 1.6, 1.0]\n",
        m.name
    );
    let feature_table = |s: &mut String| {
        if !features.is_empty() {
            s.push_str("[object.features]\n");
            for (n, v) in features {
                let f = m.feature(n).map(|(_, f)| f.is_bool).unwrap_or(false);
                if f {
                    s.push_str(&format!("{n} = {v}\n"));
                } else {
                    s.push_str(&format!("{n} = \"{v}\"\n"));
                }
            }
        }
    };
    feature_table(&mut s);
    s.push_str(&format!(
        "\n[[object]]\nmesh = \"sphere\"\nmaterial = \"{}\"\nscale = [0.6, 0.6, 0.6]\n",
        m.name
    ));
    feature_table(&mut s);
    s.push_str(
        "\n[[light]]\ntype = \"directional\"\ndirection = [-0.5, -0.6, -1.0]\ncolor = [0.9, 0.9, 0.85]\n",
    );
    if m.lights.max.is_none_or(|max| max >= 2) {
        s.push_str(
            "\n[[light]]\ntype = \"point\"\nposition = [1.2, 0.8, 1.2]\ncolor = [0.5, 0.35, 0.2]\n",
        );
    }
    s
}

/// Lights the live view may add to the preview's two (its light-count
/// menus), in the order it adds them: three more directional and four
/// more point lights, spread around the ball so each one shows.
const MORE_LIGHTS: [&str; 7] = [
    "type = \"directional\"\ndirection = [0.6, -0.4, -1.0]\ncolor = [0.3, 0.35, 0.5]",
    "type = \"directional\"\ndirection = [0.0, -1.0, -0.3]\ncolor = [0.35, 0.3, 0.25]",
    "type = \"directional\"\ndirection = [-0.2, 0.3, -1.0]\ncolor = [0.2, 0.25, 0.2]",
    "type = \"point\"\nposition = [-1.2, 0.6, 1.0]\ncolor = [0.2, 0.4, 0.5]",
    "type = \"point\"\nposition = [0.0, 1.4, 0.8]\ncolor = [0.4, 0.3, 0.4]",
    "type = \"point\"\nposition = [1.0, -0.8, 1.0]\ncolor = [0.3, 0.4, 0.2]",
    "type = \"point\"\nposition = [-0.9, -0.5, 1.3]\ncolor = [0.4, 0.25, 0.25]",
];

/// The preview scene with the live view's further lights, as many as the
/// material takes: the pool its light-count menus draw from (the first n
/// lights of each configuration, in scene order).
pub fn pool_text(m: &Material, size: u32) -> String {
    let mut s = scene_text(m, &[], size);
    let have = if m.lights.max.is_none_or(|max| max >= 2) {
        2
    } else {
        1
    };
    let room = m
        .lights
        .max
        .map_or(MORE_LIGHTS.len(), |max| (max as usize).saturating_sub(have));
    for l in MORE_LIGHTS.iter().take(room) {
        s.push_str(&format!("\n[[light]]\n{l}\n"));
    }
    s
}

/// The preview scene parsed against the project (its diagnostics
/// rendered on failure).
pub fn scene(
    project: &mut Project,
    m: &Material,
    features: &[(String, String)],
    size: u32,
) -> Result<Scene, String> {
    parse(project, m, scene_text(m, features, size))
}

/// Scene text for `m`'s preview parsed against the project.
pub fn parse(project: &mut Project, m: &Material, text: String) -> Result<Scene, String> {
    let file = project
        .sources
        .add(format!("<preview of {}>", m.name), text);
    let cx = SceneContext {
        materials: &project.materials,
        library: &project.library,
    };
    parse_scene(file, project.sources.text(file), &cx).map_err(|e| {
        let d: Vec<_> = e.iter().map(ToDiagnostic::to_diagnostic).collect();
        project.sources.render(&d)
    })
}

/// One tile's caption: its feature values (`default` without features).
pub fn label(features: &[(String, String)]) -> String {
    if features.is_empty() {
        return "default".into();
    }
    features
        .iter()
        .map(|(n, v)| match v.as_str() {
            "true" => n.clone(),
            "false" => format!("!{n}"),
            _ => format!("{n}={v}"),
        })
        .collect::<Vec<_>>()
        .join(" ")
}

/// Height of the caption strip under each tile.
const CAPTION: u32 = 22;

/// Renders every tile with `renderer` and lays them out in a grid with
/// their captions; an RGB image (sRGB codes, as the scene encodes).
pub fn sheet(renderer: &mut Renderer, scenes: &[(String, Scene)]) -> Result<DisplayImage, String> {
    let mut tiles = Vec::new();
    for (label, s) in scenes {
        let (img, _) = renderer.render_display(s).map_err(|e| e.to_string())?;
        tiles.push((label.clone(), img));
    }
    Ok(compose(&tiles))
}

/// The label, cut with an ellipsis to fit `width` pixels.
fn fit<DB: DrawingBackend>(
    area: &DrawingArea<DB, plotters::coord::Shift>,
    label: &str,
    style: &TextStyle<'_>,
    width: u32,
) -> String {
    let wide = |s: &str| area.estimate_text_size(s, style).map_or(0, |(w, _)| w);
    if wide(label) <= width {
        return label.to_string();
    }
    let mut chars: Vec<char> = label.chars().collect();
    while !chars.is_empty() {
        chars.pop();
        let s: String = chars.iter().collect::<String>() + "…";
        if wide(&s) <= width {
            return s;
        }
    }
    String::new()
}

/// Tiles of equal size in ⌈√n⌉ columns, each over its caption.
pub fn compose(tiles: &[(String, DisplayImage)]) -> DisplayImage {
    let n = tiles.len().max(1);
    let cols = (n as f64).sqrt().ceil() as u32;
    let rows = (n as u32).div_ceil(cols);
    let (tw, th) = tiles.first().map_or((1, 1), |(_, t)| (t.width, t.height));
    let (w, h) = (cols * tw, rows * (th + CAPTION));
    let mut buf = vec![32u8; (w * h * 3) as usize];
    for (i, (_, t)) in tiles.iter().enumerate() {
        let (cx, cy) = ((i as u32 % cols) * tw, (i as u32 / cols) * (th + CAPTION));
        for y in 0..t.height.min(th) {
            for x in 0..t.width.min(tw) {
                let o = (((cy + y) * w + cx + x) * 3) as usize;
                buf[o..o + 3].copy_from_slice(&t.get(x, y));
            }
        }
    }
    // Captions, where the system has a font (else the strips stay blank).
    if glaze_fonts::system_font() {
        let root = BitMapBackend::with_buffer(&mut buf, (w, h)).into_drawing_area();
        let style = ("sans-serif", 12)
            .into_font()
            .color(&RGBColor(230, 230, 230));
        for (i, (label, _)) in tiles.iter().enumerate() {
            let (cx, cy) = (
                (i as u32 % cols) * tw,
                (i as u32 / cols) * (th + CAPTION) + th,
            );
            let shown = fit(&root, label, &style, tw.saturating_sub(8));
            let _ = root.draw_text(&shown, &style, (cx as i32 + 4, cy as i32 + 5));
        }
        let _ = root.present();
    }
    DisplayImage {
        width: w,
        height: h,
        codes: buf.chunks_exact(3).map(|c| [c[0], c[1], c[2]]).collect(),
    }
}
