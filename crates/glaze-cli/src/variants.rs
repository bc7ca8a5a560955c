//! `glaze variants NAME`: a material's feature axes, light ranges and
//! how many variants they span; with `-v` every node's rate and every
//! variant.

use std::process::ExitCode;

use glaze_compile::{BuildOptions, Project, plan};

/// Prints what `opts` (one material) spans.
pub fn print(project: &Project, opts: &BuildOptions, verbose: bool) -> Result<(), ExitCode> {
    let planned = plan(project, opts).map_err(|d| {
        project.sources.emit_stderr(&d);
        ExitCode::FAILURE
    })?;
    for (g, specs) in &planned {
        let m = g.material;
        out!("material {}: {}", m.name, m.description);
        if m.chain.len() > 1 {
            out!("  extends: {}", m.chain[1..].join(" -> "));
        }
        let mut total_axes = 1usize;
        for (i, f) in m.features.iter().enumerate() {
            let vals = m.axis_values(i);
            total_axes *= vals.len();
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
            specs.len(),
            total_axes,
            specs.len().checked_div(total_axes).unwrap_or(0)
        );
        if verbose {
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
                out!("    {d}");
            }
        }
    }
    Ok(())
}
