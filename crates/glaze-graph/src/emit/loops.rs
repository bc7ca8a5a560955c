//! The loop of one light configuration inside a light sum.
//!
//! An exact configuration loops over a constant range. A dynamic one
//! loops to the count the runtime wrote, [`DYNAMIC_UNROLL`] lights per
//! iteration: Mesa's software rasterisers (llvmpipe, lavapipe) stop any
//! invocation after 65,535 loop iterations in all (gallivm's loop
//! limiter), so one light per iteration would silently drop every light
//! past the 65,535th; four per iteration draw up to 262,140 (see
//! docs/numerics.md). The guard on each copy keeps the tail exact.

use std::collections::BTreeSet;
use std::fmt::Write;

use glaze_template::{LightConfig, LightKind, Method, TypeRef};

use super::{LightBinding, Origin, Out};
use crate::model::{Builtin, MaterialGraph, literal_wgsl};

/// Lights a dynamic loop handles per iteration.
pub const DYNAMIC_UNROLL: u32 = 4;

/// The option functions a configuration multiplies into c_light.
pub(crate) fn option_functions<'a>(
    kind: &'a LightKind,
    config: &'a LightConfig,
) -> impl Iterator<Item = &'a str> {
    config.options.iter().filter_map(move |(name, value)| {
        let o = kind.options.iter().find(|o| &o.name == name)?;
        o.values
            .iter()
            .find(|(v, _)| v == value)
            .map(|(_, f)| f.as_str())
    })
}

/// A light sum being emitted.
pub(crate) struct Sum<'a> {
    /// The sum node.
    pub name: &'a str,
    /// The WGSL of its per-light term.
    pub term: &'a str,
    /// The per-light nodes of its body, in order.
    pub body: &'a [String],
    /// The builtins the body reads.
    pub uses: &'a BTreeSet<Builtin>,
}

fn indent(depth: usize) -> String {
    "    ".repeat(depth)
}

impl MaterialGraph<'_> {
    /// Emits the loop over the `j`-th configuration of `binding`.
    /// `shadow_base` is the first `glaze_shadows` entry of the
    /// configuration's lights, when it is shadowed.
    pub(crate) fn light_loop(
        &self,
        out: &mut Out,
        binding: &LightBinding,
        j: usize,
        sum: &Sum<'_>,
        features: &[usize],
        shadow_base: Option<&str>,
    ) {
        let lib = self.library;
        if !binding.dynamic {
            out.push(
                Origin::Skeleton,
                &format!("    for ({}) {{\n", binding.loop_bounds(lib, j)),
            );
            let start: u32 = binding.configs[..j]
                .iter()
                .filter_map(|(_, c)| c.exact())
                .sum();
            let m = super::shadow::maps_of(lib, binding.configs[j].0);
            let index = shadow_base.map(|b| format!("{b} + {m}u * (i - {start}u)"));
            self.light_body(out, binding, j, sum, features, 2, index.as_deref());
            out.push(Origin::Skeleton, "    }\n");
            return;
        }
        let (start, end) = binding.dynamic_range(lib, j);
        let m = super::shadow::maps_of(lib, binding.configs[j].0);
        let index = shadow_base.map(|b| format!("{b} + {m}u * (i - ({start}))"));
        out.push(
            Origin::Skeleton,
            &format!(
                "    {{\n        let glaze_end = {end};\n        for (var glaze_i = {start}; glaze_i < glaze_end; glaze_i += {DYNAMIC_UNROLL}u) {{\n"
            ),
        );
        for u in 0..DYNAMIC_UNROLL {
            out.push(
                Origin::Skeleton,
                &format!(
                    "            if (glaze_i + {u}u < glaze_end) {{\n                let i = glaze_i + {u}u;\n"
                ),
            );
            self.light_body(out, binding, j, sum, features, 4, index.as_deref());
            out.push(Origin::Skeleton, "            }\n");
        }
        out.push(Origin::Skeleton, "        }\n    }\n");
    }

    /// One light's share of the sum, `i` being its index: the light, its
    /// direction and colour, the per-light nodes and the addition (once
    /// per sample point for a sampled evaluation).
    #[allow(clippy::too_many_arguments)]
    fn light_body(
        &self,
        out: &mut Out,
        binding: &LightBinding,
        j: usize,
        sum: &Sum<'_>,
        features: &[usize],
        depth: usize,
        shadow_index: Option<&str>,
    ) {
        let lib = self.library;
        let config = &lib.configs[binding.configs[j].0];
        let kind = &lib.lights[config.kind];
        let evaluation = config
            .evaluation
            .as_ref()
            .and_then(|e| kind.evaluations.iter().find(|x| &x.name == e))
            .map(|e| &e.method);
        let sampled = match evaluation {
            Some(Method::Sampled {
                samples,
                sample,
                sample_reads_p,
                weight,
            }) => Some((*samples, sample, *sample_reads_p, weight)),
            _ => None,
        };
        let outer = indent(depth);
        let mut s = format!("{outer}let light = {};\n", binding.element(lib));
        // A sampled evaluation runs the body once per sample point, each
        // a point light with 1/N of the colour (times its weight).
        let ind = indent(depth + sampled.is_some() as usize);
        let (to_light, dist) = match (evaluation, sampled) {
            (_, Some((n, sample, reads_p, _))) => {
                let p = if reads_p { "p, " } else { "" };
                let _ = writeln!(
                    s,
                    "{outer}for (var j = 0u; j < {n}u; j += 1u) {{\n{ind}let q = {sample}(light, {p}j, {n}u);"
                );
                (
                    "glaze_towards(q, p)".to_string(),
                    "length(q - p)".to_string(),
                )
            }
            // A closed form: its vector irradiance gives l and the scale.
            (Some(Method::Vector { vector, .. }), None) => {
                if sum.uses.contains(&Builtin::L) || sum.uses.contains(&Builtin::CLight) {
                    let _ = writeln!(s, "{outer}let glaze_e = {vector}(light, p);");
                }
                (
                    "glaze_towards(glaze_e, vec3<f32>(0.0))".to_string(),
                    String::new(),
                )
            }
            _ => (
                format!("{}(light, p)", kind.direction),
                kind.distance
                    .as_ref()
                    .map(|d| format!("{d}(light, p)"))
                    .unwrap_or_default(),
            ),
        };
        if sum.uses.contains(&Builtin::L) {
            let _ = writeln!(s, "{ind}let l = {to_light};");
        }
        if sum.uses.contains(&Builtin::CLight) {
            let mut factors = vec!["light.color".to_string()];
            match (evaluation, sampled) {
                (_, Some((n, _, _, weight))) => {
                    factors
                        .push(literal_wgsl(&[1.0 / n as f64], &TypeRef::F32).unwrap_or_default());
                    if let Some(w) = weight {
                        factors.push(format!("{w}(light, p, q)"));
                    }
                }
                (Some(Method::Vector { .. }), None) => factors.push("length(glaze_e)".into()),
                _ => {
                    if let Some(sc) = &kind.scale {
                        factors.push(format!("{sc}(light, p)"));
                    }
                }
            }
            if let (Some(_), Some(fo)) = (&kind.distance, &config.falloff) {
                let fo = &lib.falloffs[fo];
                let mut args = vec![dist.clone()];
                if let Some((_, sig)) = lib.function(&fo.function) {
                    args.extend(
                        sig.params
                            .iter()
                            .skip(1)
                            .map(|p| format!("light.{}", p.name)),
                    );
                }
                factors.push(format!("{}({})", fo.function, args.join(", ")));
            }
            for f in option_functions(kind, config) {
                factors.push(format!("{f}(light, p)"));
            }
            // The light's visibility from its shadow map.
            if let (Some(index), Some(filter)) = (
                shadow_index,
                super::shadow::filter_of(lib, binding.configs[j].0),
            ) {
                // A cube's six maps: the face p is seen in from the light.
                let face = match &kind.shadow {
                    Some(glaze_template::Projection::Cube { origin }) => {
                        format!(" + glaze_cube_face(p - light.{origin})")
                    }
                    _ => String::new(),
                };
                factors.push(format!(
                    "{}({index}{face}, p)",
                    super::shadow::function(filter)
                ));
            }
            let _ = writeln!(s, "{ind}let c_light = {};", factors.join(" * "));
        }
        out.push(Origin::Skeleton, &s);
        for n in sum.body {
            let line = self.node_line(n, features, &ind);
            out.push(Origin::Node(n.clone()), &line);
        }
        let close = if sampled.is_some() {
            format!("{outer}}}\n")
        } else {
            String::new()
        };
        out.push(
            Origin::Node(sum.name.to_string()),
            &format!("{ind}node_{} += {};\n{close}", sum.name, sum.term),
        );
    }
}
