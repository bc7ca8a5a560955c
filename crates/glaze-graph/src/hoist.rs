//! Hoisting: material-rate nodes leave the pixel shader.
//!
//! Nodes whose value depends only on material parameters (rate
//! `material`) are evaluated once per parameter change by a one-shot
//! compute shader generated from the same template functions, and reach
//! the render variant as the uniform `hoisted` (group 1, binding 1) — as
//! the seed passes `uFUnlit` and `uWarmColor`. No second copy of any
//! formula exists: the compute shader calls the template functions.

use std::collections::BTreeSet;
use std::fmt::Write;

use crate::model::{Arg, MaterialGraph, Op};
use crate::rate::Rate;
use crate::select::Selection;

/// Which nodes of a variant are hoisted.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct HoistPlan {
    /// Every hoisted node, in evaluation order.
    pub hoisted: Vec<String>,
    /// Those the render variant reads (members of `Hoisted`), in order.
    pub passed: Vec<String>,
}

/// The compute shader of a variant's hoisted nodes.
#[derive(Clone, Debug, PartialEq)]
pub struct HoistCode {
    pub wgsl: String,
    /// `(node, WGSL type)` of each `Hoisted` member, in order.
    pub members: Vec<(String, String)>,
    /// Every hoisted node (passed or only used by passed ones).
    pub nodes: Vec<String>,
    /// Template declarations the compute shader includes.
    pub items: Vec<String>,
}

pub use glaze_template::names::HOIST_ENTRY;
use glaze_template::names::{HOISTED_STRUCT, PARAMS_STRUCT};

impl MaterialGraph<'_> {
    /// The material-rate calls among the variant's evaluated nodes, and
    /// which of them the rest of the variant reads.
    pub(crate) fn hoist_plan(
        &self,
        sel: &Selection,
        features: &[usize],
        folded: &std::collections::BTreeMap<String, String>,
        rates: &std::collections::BTreeMap<String, Rate>,
    ) -> HoistPlan {
        // Material-rate nodes, and constant-rate ones the evaluator could
        // not fold: both are evaluated once, by the compute shader.
        let hoisted: Vec<String> = sel
            .outer
            .iter()
            .filter(|n| {
                matches!(self.nodes[*n].op, Op::Call { .. })
                    && !folded.contains_key(*n)
                    && rates[*n] <= Rate::Material
            })
            .cloned()
            .collect();
        if hoisted.is_empty() {
            return HoistPlan::default();
        }
        let set: BTreeSet<&String> = hoisted.iter().collect();
        let mut read: BTreeSet<String> = BTreeSet::new();
        let readers = sel
            .outer
            .iter()
            .filter(|n| !set.contains(n))
            .chain(sel.loops.values().flatten());
        for n in readers {
            let node = &self.nodes[n];
            let mut args: Vec<Arg> = node.args.iter().map(|(_, a)| a.clone()).collect();
            if let Op::SumLights { term } = &node.op {
                args.push(Arg::Node(term.clone()));
            }
            for a in args {
                if let Arg::Node(d) = self.effective(&a, features) {
                    read.insert(d);
                }
            }
        }
        if let Arg::Node(o) = self.effective(&Arg::Node(self.output.clone()), features) {
            read.insert(o);
        }
        if let Some(Arg::Node(a)) = &sel.alpha {
            read.insert(a.clone());
        }
        let passed = hoisted
            .iter()
            .filter(|h| read.contains(*h))
            .cloned()
            .collect();
        HoistPlan { hoisted, passed }
    }

    /// The compute shader that evaluates `plan.hoisted` and writes
    /// `plan.passed` to the storage buffer `hoisted`.
    pub(crate) fn hoist_code(
        &self,
        plan: &HoistPlan,
        features: &[usize],
        params_struct: &str,
        hoisted_struct: &str,
        folded: &std::collections::BTreeMap<String, String>,
    ) -> HoistCode {
        let lib = self.library;
        let roots: BTreeSet<&str> = plan
            .hoisted
            .iter()
            .filter_map(|n| match &self.nodes[n].op {
                Op::Call { func } => Some(func.as_str()),
                Op::SumLights { .. } => None,
            })
            .collect();
        let items = lib.closure(roots.iter().copied());
        let mut wgsl = String::new();
        for item in &items {
            wgsl.push_str(&item.text);
            wgsl.push_str("\n\n");
        }
        // A material without parameters hoists only constant nodes the
        // folder declined: then there is no `MaterialParams` to bind.
        let has_params = !params_struct.is_empty();
        if has_params {
            wgsl.push_str(params_struct.trim_start());
            wgsl.push('\n');
        }
        wgsl.push_str(hoisted_struct.trim_start());
        wgsl.push('\n');
        if has_params {
            let _ = writeln!(
                wgsl,
                "@group(0) @binding(0) var<uniform> material: {PARAMS_STRUCT};"
            );
        }
        let _ = write!(
            wgsl,
            "@group(0) @binding(1) var<storage, read_write> hoisted: {HOISTED_STRUCT};\n\n\
             @compute @workgroup_size(1)\nfn {HOIST_ENTRY}() {{\n",
        );
        // Folded constants the hoisted nodes read, as literals.
        for (k, lit) in folded {
            let read = plan.hoisted.iter().any(|h| {
                self.nodes[h]
                    .args
                    .iter()
                    .any(|(_, a)| self.effective(a, features) == Arg::Node(k.clone()))
            });
            if read {
                let _ = writeln!(wgsl, "    let node_{k} = {lit};");
            }
        }
        for n in &plan.hoisted {
            let node = &self.nodes[n];
            let Op::Call { func } = &node.op else {
                continue;
            };
            let sig = lib.function(func).map(|(_, s)| s);
            let args: Vec<String> = node
                .args
                .iter()
                .map(|(port, a)| {
                    let p = sig.and_then(|s| s.params.iter().find(|p| &p.name == port));
                    match p {
                        // A port the function never reads gets zero: the
                        // compute stage has no normal or view vector.
                        Some(p) if !p.used => p.ty.zero(),
                        _ => self.arg_wgsl(a, features),
                    }
                })
                .collect();
            let _ = writeln!(wgsl, "    let node_{n} = {func}({});", args.join(", "));
        }
        for n in &plan.passed {
            let _ = writeln!(wgsl, "    hoisted.{n} = node_{n};");
        }
        wgsl.push_str("}\n");
        HoistCode {
            wgsl,
            members: plan
                .passed
                .iter()
                .map(|n| (n.clone(), self.nodes[n].ty.wgsl()))
                .collect(),
            nodes: plan.hoisted.clone(),
            items: items.iter().map(|i| i.name.clone()).collect(),
        }
    }
}
