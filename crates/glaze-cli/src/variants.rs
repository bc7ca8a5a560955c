//! `glaze variants NAME`: a material's feature axes, light ranges and
//! how many variants they span; with `-v` every node's rate and every
//! variant.

use std::process::ExitCode;

use glaze_compile::{BuildOptions, Project, plan, plan_counts};

/// Prints what `opts` (one material) spans: counted, never enumerated,
/// unless `verbose` lists every variant.
pub fn print(project: &Project, opts: &BuildOptions, verbose: bool) -> Result<(), ExitCode> {
    let emit = |d: Vec<_>| {
        project.sources.emit_stderr(&d);
        ExitCode::FAILURE
    };
    let counted = plan_counts(project, opts).map_err(emit)?;
    let listed = if verbose {
        plan(project, opts).map_err(emit)?
    } else {
        Vec::new()
    };
    for (i, (_, g, count)) in counted.iter().enumerate() {
        let m = g.material;
        out!("material {}: {}", m.name, m.description);
        if m.chain.len() > 1 {
            out!("  extends: {}", m.chain[1..].join(" -> "));
        }
        for (i, f) in m.features.iter().enumerate() {
            let vals = m.axis_values(i);
            let shown: Vec<&str> = vals.iter().map(|v| f.values[*v].as_str()).collect();
            let pinned = if m.pins.contains_key(&f.name) {
                " (pinned)"
            } else {
                ""
            };
            out!(
                "  feature {}: {} [default {}]{pinned}",
                f.name,
                shown.join(" | "),
                f.values[f.default]
            );
        }
        if g.uses_lights() {
            // Configurations of accepted kinds that --lights asks for.
            let kinds: Vec<String> = project
                .library
                .configs
                .iter()
                .enumerate()
                .filter(|(slot, c)| {
                    g.light_kinds.contains(&c.kind) && opts.lights.ranges[*slot].1 > 0
                })
                .map(|(slot, c)| {
                    let (lo, hi) = opts.lights.ranges[slot];
                    format!("{}={lo}..{hi}", c.label)
                })
                .collect();
            let max = m.lights.max.map_or("any".to_string(), |x| x.to_string());
            out!(
                "  lights: {} (total {}..{max}); exact up to {} per kind, dynamic above",
                kinds.join(", "),
                m.lights.min,
                opts.specialize.threshold(m)
            );
        } else {
            out!("  lights: none (no light sum)");
        }
        out!(
            "  {} variants ({} feature combinations x {} light combinations)",
            count.total,
            count.features,
            count.lights
        );
        if opts.ubershader && m.ubershader {
            let dynamic = g.dynamic_axes();
            let (read, fixed): (Vec<_>, Vec<_>) =
                m.features.iter().zip(&dynamic).partition(|(_, d)| **d);
            let names = |v: &[(&glaze_material::Feature, &bool)]| {
                v.iter()
                    .map(|(f, _)| f.name.as_str())
                    .collect::<Vec<_>>()
                    .join(", ")
            };
            let combos: usize = fixed
                .iter()
                .map(|(f, _)| {
                    m.axis_values(m.feature(&f.name).map_or(0, |(i, _)| i))
                        .len()
                })
                .product();
            if read.is_empty() {
                out!(
                    "  ubershaders: none (no axis is read at run time; its dynamic-lights variants serve any count)"
                );
            } else {
                out!(
                    "  ubershaders: {combos} (features = any: {} read at run time{})",
                    names(&read),
                    if fixed.is_empty() {
                        String::new()
                    } else {
                        format!("; one per combination of {}", names(&fixed))
                    }
                );
            }
        }
        if let Some((_, specs)) = listed.get(i) {
            let rates = g.rates();
            out!("  nodes (rate):");
            for (name, node) in &g.nodes {
                let per = if node.per_light { ", per light" } else { "" };
                let when = node
                    .when
                    .as_ref()
                    .map_or(String::new(), |c| format!(", when {}", c.text));
                out!("    {name}: {}{per}{when}", rates[name]);
            }
            out!("  variants:");
            for s in specs {
                let d = glaze_compile::Describe::spec(m, &project.library, s);
                let uber = if s.key.any_features() {
                    " (ubershader)"
                } else {
                    ""
                };
                out!("    {d}{uber}");
            }
        }
    }
    Ok(())
}
