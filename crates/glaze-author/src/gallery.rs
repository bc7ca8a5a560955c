//! `glaze gallery`: one static page of the project — every material with
//! its description, `extends` chain (linked), parameters, feature axes and
//! variant count, its preview sheet, and its default variant's WGSL with
//! the node or template each line came from. No server: `index.html` and
//! `images/` open from disk. A project that does not load shows its
//! diagnostics instead.

use std::fmt::Write;

use glaze_compile::{BuildOptions, DEFAULT_LIGHTS, LightSpec, Project, plan};
use glaze_graph::{MaterialGraph, Origin};
use glaze_material::Material;

/// `&`, `<`, `>` and `"` as entities.
pub fn escape(s: &str) -> String {
    let mut o = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => o.push_str("&amp;"),
            '<' => o.push_str("&lt;"),
            '>' => o.push_str("&gt;"),
            '"' => o.push_str("&quot;"),
            _ => o.push(c),
        }
    }
    o
}

/// Variants listed per material; the rest are counted.
const MAX_LISTED: usize = 64;

/// One material's entry, with the preview image's path relative to the
/// page (or why it has none).
pub struct Entry<'a> {
    pub material: &'a Material,
    pub preview: Result<String, String>,
}

const STYLE: &str = "body{font-family:sans-serif;margin:0;background:#1e1f22;color:#ddd}\
header{position:sticky;top:0;background:#2b2d31;padding:10px 20px;display:flex;gap:16px;align-items:center}\
header input{font-size:15px;padding:4px 8px;width:280px}\
main{padding:10px 20px}section{border-top:1px solid #444;padding:8px 0}\
h2{margin:6px 0}a{color:#8ab4f8}table{border-collapse:collapse;margin:6px 0}\
td,th{border:1px solid #444;padding:2px 8px;text-align:left;vertical-align:top}\
.wgsl td{border:none;padding:0 8px;font-family:monospace;white-space:pre;font-size:12px}\
.wgsl td.o{color:#888}.err{white-space:pre;font-family:monospace;color:#f28b82}\
details{margin:6px 0}img{max-width:100%;image-rendering:pixelated}.hidden{display:none}\
.live-panel{margin:6px 0}.live-panel canvas{vertical-align:top;border:1px solid #444}.live-panel label{margin-right:10px;font-size:13px}.live-note{color:#aaa;font-size:13px}";

/// Filters materials by name, description and parameters as one types;
/// records on `body` once every image has loaded (or failed), for tests.
const SCRIPT: &str = "window.addEventListener('error',()=>{document.body.dataset.errors=(+(document.body.dataset.errors||0))+1;});\
const q=document.getElementById('q');\
q.addEventListener('input',()=>{const t=q.value.toLowerCase();\
for(const s of document.querySelectorAll('section[data-search]')){\
s.classList.toggle('hidden',!s.dataset.search.includes(t));}\
document.getElementById('shown').textContent=document.querySelectorAll('section[data-search]:not(.hidden)').length;});\
window.addEventListener('load',()=>{const imgs=[...document.images];\
document.body.dataset.images=imgs.length;\
document.body.dataset.broken=imgs.filter(i=>!(i.complete&&i.naturalWidth>0)).length;\
document.body.dataset.loaded='yes';});";

/// The page of a project that loaded: every concrete and abstract
/// material, sorted by name.
pub fn page(project: &Project, entries: &[Entry<'_>]) -> String {
    let mut h = String::new();
    let _ = write!(
        h,
        "<!doctype html><html lang=\"en\"><head><meta charset=\"utf-8\"><title>glaze gallery</title><style>{STYLE}</style></head><body>\
         <header><strong>glaze gallery</strong><input id=\"q\" type=\"search\" placeholder=\"filter materials, parameters, features\" aria-label=\"filter\">\
         <span><span id=\"shown\">{}</span> of {} materials</span><a href=\"webgpu.html\">WebGPU check</a></header><main>",
        entries.len(),
        entries.len()
    );
    let lights = LightSpec::parse(DEFAULT_LIGHTS, &project.library).ok();
    for e in entries {
        material(&mut h, project, lights.as_ref(), e);
    }
    // The live view (live.js, over layouts.js) draws on WebGPU where the
    // page is served and the browser has it; the stills stay either way.
    let _ = writeln!(
        h,
        "</main><script>{SCRIPT}</script><script src=\"layouts.js\"></script><script src=\"live.js\"></script></body></html>"
    );
    h
}

/// The page of a project that did not load: its diagnostics.
pub fn broken_page(diagnostics: &str) -> String {
    format!(
        "<!doctype html><html lang=\"en\"><head><meta charset=\"utf-8\"><title>glaze gallery: errors</title><style>{STYLE}</style></head><body>\
         <header><strong>glaze gallery</strong><input id=\"q\" type=\"search\" aria-label=\"filter\"><span><span id=\"shown\">0</span> materials</span></header>\
         <main><h2>The project does not load</h2><div class=\"err\">{}</div></main><script>{SCRIPT}</script></body></html>\n",
        escape(diagnostics)
    )
}

fn material(h: &mut String, project: &Project, lights: Option<&LightSpec>, e: &Entry<'_>) {
    let m = e.material;
    let mut search = format!("{} {}", m.name, m.description);
    for p in m.params.values() {
        let _ = write!(search, " {} {}", p.name, p.doc);
    }
    for f in &m.features {
        let _ = write!(search, " {}", f.name);
    }
    let _ = write!(
        h,
        "<section id=\"{0}\" data-search=\"{1}\"><h2>{0}{2}</h2><p>{3}</p>",
        escape(&m.name),
        escape(&search.to_lowercase()),
        if m.is_abstract {
            " <small>(abstract)</small>"
        } else {
            ""
        },
        escape(&m.description)
    );
    if m.chain.len() > 1 {
        let links: Vec<String> = m.chain[1..]
            .iter()
            .map(|c| format!("<a href=\"#{0}\">{0}</a>", escape(c)))
            .collect();
        let _ = write!(h, "<p>extends {}</p>", links.join(" → "));
    }
    let extended_by: Vec<String> = project
        .materials
        .iter()
        .filter(|o| o.chain.get(1) == Some(&m.name))
        .map(|o| format!("<a href=\"#{0}\">{0}</a>", escape(&o.name)))
        .collect();
    if !extended_by.is_empty() {
        let _ = write!(h, "<p>extended by {}</p>", extended_by.join(", "));
    }
    if !m.params.is_empty() {
        h.push_str("<table><tr><th>parameter</th><th>type</th><th>default</th><th>range</th><th>doc</th></tr>");
        for p in m.params.values() {
            let range = match (p.min, p.max) {
                (None, None) => String::new(),
                (lo, hi) => format!(
                    "{} … {}",
                    lo.map_or("−∞".into(), |x| x.to_string()),
                    hi.map_or("∞".into(), |x| x.to_string())
                ),
            };
            let _ = write!(
                h,
                "<tr><td>{}</td><td>{}</td><td>{:?}</td><td>{}</td><td>{}</td></tr>",
                escape(&p.name),
                escape(p.ty.wgsl()),
                p.default,
                range,
                escape(&p.doc)
            );
        }
        h.push_str("</table>");
    }
    if !m.features.is_empty() {
        h.push_str("<table><tr><th>feature</th><th>values</th><th>default</th><th>doc</th></tr>");
        for (i, f) in m.features.iter().enumerate() {
            let values: Vec<&str> = m
                .axis_values(i)
                .iter()
                .map(|v| f.values[*v].as_str())
                .collect();
            let _ = write!(
                h,
                "<tr><td>{}</td><td>{}</td><td>{}</td><td>{}</td></tr>",
                escape(&f.name),
                escape(&values.join(" | ")),
                escape(&f.values[f.default]),
                escape(&f.doc)
            );
        }
        h.push_str("</table>");
    }
    if m.is_abstract {
        h.push_str("</section>");
        return;
    }
    if let Some(lights) = lights {
        let opts = BuildOptions {
            only: Some(vec![m.name.clone()]),
            ..BuildOptions::new(lights.clone())
        };
        match plan(project, &opts) {
            Ok(planned) => {
                let n: usize = planned.iter().map(|(_, s)| s.len()).sum();
                let noun = if n == 1 { "variant" } else { "variants" };
                let _ = write!(
                    h,
                    "<details><summary>{n} {noun} at <code>--lights {DEFAULT_LIGHTS}</code></summary><ul>"
                );
                for (g, specs) in &planned {
                    for spec in specs.iter().take(MAX_LISTED) {
                        let d = glaze_compile::Describe::spec(g.material, &project.library, spec);
                        let _ = write!(h, "<li><code>{}</code></li>", escape(&d.to_string()));
                    }
                    if specs.len() > MAX_LISTED {
                        let _ = write!(h, "<li>… and {} more</li>", specs.len() - MAX_LISTED);
                    }
                }
                h.push_str("</ul></details>");
            }
            Err(d) => {
                let _ = write!(
                    h,
                    "<div class=\"err\">{}</div>",
                    escape(&project.sources.render(&d))
                );
            }
        }
    }
    match &e.preview {
        Ok(src) => {
            let _ = write!(
                h,
                "<img src=\"{}\" alt=\"preview of {}\" loading=\"lazy\">",
                escape(src),
                escape(&m.name)
            );
        }
        Err(why) => {
            let _ = write!(h, "<div class=\"err\">no preview: {}</div>", escape(why));
        }
    }
    wgsl(h, project, m);
    h.push_str("</section>");
}

/// The default variant (default features, one directional light where the
/// material has a light sum) with each line's origin.
fn wgsl(h: &mut String, project: &Project, m: &Material) {
    let g = match MaterialGraph::build(&project.library, m) {
        Ok(g) => g,
        Err(errors) => {
            let d: Vec<_> = errors
                .iter()
                .map(glaze_diag::ToDiagnostic::to_diagnostic)
                .collect();
            let _ = write!(
                h,
                "<div class=\"err\">{}</div>",
                escape(&project.sources.render(&d))
            );
            return;
        }
    };
    let features: Vec<usize> = m
        .features
        .iter()
        .map(|f| m.pins.get(&f.name).map_or(f.default, |(v, _)| *v))
        .collect();
    let lights = if g.uses_lights() {
        project
            .library
            .config("directional")
            .map(|(slot, _)| vec![(slot, glaze_compile::Count::Exact(1))])
            .unwrap_or_default()
    } else {
        Vec::new()
    };
    let code = g.generate(&features, &lights);
    let _ = write!(
        h,
        "<details><summary>default variant: WGSL ({} lines)</summary><table class=\"wgsl\">",
        code.wgsl.lines().count()
    );
    let mut at = 0usize;
    for line in code.wgsl.split_inclusive('\n') {
        let origin =
            code.origins
                .iter()
                .find(|(r, _)| r.contains(&at))
                .map_or(String::new(), |(_, o)| match o {
                    Origin::Template(t) => format!("template {t}"),
                    Origin::Node(n) => format!("node {n}"),
                    Origin::Skeleton => "glaze".into(),
                });
        at += line.len();
        let _ = write!(
            h,
            "<tr><td class=\"o\">{}</td><td>{}</td></tr>",
            escape(&origin),
            escape(line.trim_end_matches('\n'))
        );
    }
    h.push_str("</table></details>");
}
