//! What a variant's code depends on besides its lights: the nodes its
//! features select, folding, hoisting, the builtins read, the structs of
//! its parameters and hoisted values, and its hoist shader. A build
//! prepares this once per material and feature values and generates each
//! light combination from it (`Prepared::generate`).

use std::collections::BTreeSet;
use std::fmt::Write;

use glaze_template::Encoding;
use glaze_template::names::{HOISTED_STRUCT, PARAMS_STRUCT};

use super::{FragmentOutput, GenerateOptions, Stage};
use crate::hoist::{HoistCode, HoistPlan};
use crate::model::{Arg, Builtin, MaterialGraph, Op};
use crate::select::Selection;

/// A material's code at fixed feature values and options, before lights.
pub struct Prepared<'g> {
    pub(super) graph: &'g MaterialGraph<'g>,
    pub(super) features: Vec<usize>,
    pub(super) encoded: Option<&'g Encoding>,
    pub(super) form: FragmentOutput,
    pub(super) sel: Selection,
    pub(super) folded: std::collections::BTreeMap<String, String>,
    /// Every node's rate at these features (`MaterialGraph::rates_at`).
    pub(super) rates: std::collections::BTreeMap<String, crate::Rate>,
    pub(super) plan: HoistPlan,
    /// Folded nodes the render variant itself reads.
    pub(super) render_reads: BTreeSet<String>,
    pub(super) loop_builtins: BTreeSet<Builtin>,
    pub(super) needs_c_light: bool,
    pub(super) all_builtins: BTreeSet<Builtin>,
    /// The textures the evaluated nodes read.
    pub(super) textures: Vec<super::TextureBinding>,
    /// The template functions the nodes call (and the encoding's).
    pub(super) node_roots: BTreeSet<String>,
    pub(super) stage: Stage,
    pub(super) renormalize: crate::uber::Renormalize,
    /// An ubershader: some axes are read at run time (`glaze_features`).
    pub(super) any: bool,
    pub(super) params_struct: String,
    pub(super) hoisted_struct: String,
    /// Material nodes in evaluation order.
    pub(super) nodes: Vec<String>,
    pub(super) hoist: Option<std::sync::Arc<HoistCode>>,
    /// The options it was prepared with, for its unlit twin.
    pub(super) options: GenerateOptions,
    /// Prepared for variants with lights (its sums read their terms).
    pub(super) lit: bool,
    /// The same features prepared for a variant without lights — every
    /// sum zero, what only the sums read pruned — made on first need.
    pub(super) unlit: std::sync::OnceLock<Box<Prepared<'g>>>,
}

impl<'g> Prepared<'g> {
    /// The graph it was prepared from.
    pub fn graph(&self) -> &'g MaterialGraph<'g> {
        self.graph
    }

    /// The feature values it was prepared at.
    pub fn features(&self) -> &[usize] {
        &self.features
    }

    /// Every node's rate at its features: what it folds and hoists by.
    pub fn rates(&self) -> &std::collections::BTreeMap<String, crate::Rate> {
        &self.rates
    }

    /// Whether some axes are read at run time (an ubershader).
    pub fn is_ubershader(&self) -> bool {
        self.any
    }

    /// The fragment output form it was prepared for.
    pub fn output(&self) -> FragmentOutput {
        self.form
    }
}

impl MaterialGraph<'_> {
    /// Everything of a variant that its lights do not change, for
    /// `Prepared::generate` to make each light combination from.
    pub fn prepare(&self, features: &[usize], options: &GenerateOptions) -> Prepared<'_> {
        self.prepare_lit(features, options, true)
    }

    /// As `prepare`; `lit = false` for the variants without lights.
    pub(super) fn prepare_lit(
        &self,
        features: &[usize],
        options: &GenerateOptions,
        lit: bool,
    ) -> Prepared<'_> {
        // An ubershader folds and hoists nothing: a node's value may depend
        // on a branch taken at run time.
        let any = features.contains(&glaze_key::ANY_VALUE);
        let hoist = options.hoist && !any;
        // The encoded workflow: each light term encoded before it is
        // summed, the encoding's parameters from `frame.encode`.
        let encoded = self.library.workflow_encoding(options.workflow);
        let form = options.output;
        let sel = self.select_lit(features, form.reads_alpha(), lit);
        // Constant folding happens in both modes: it moves no work between
        // stages, it removes it.
        // The variant's rates, inferred once: folding, hoisting and the
        // manifest's record read them.
        let rates = self.rates_at(features);
        let folded = if any {
            Default::default()
        } else {
            self.fold(&sel, features, &rates)
        };
        let plan = if hoist {
            self.hoist_plan(&sel, features, &folded, &rates)
        } else {
            crate::hoist::HoistPlan::default()
        };
        let is_hoisted = |n: &String| plan.hoisted.contains(n);
        let evaluated: Vec<String> = sel
            .outer
            .iter()
            .filter(|n| !is_hoisted(n) && !folded.contains_key(*n))
            .cloned()
            .collect();
        // Folded nodes the render variant itself reads (the others live
        // only in the hoist shader).
        let render_reads: BTreeSet<String> = {
            let mut r = BTreeSet::new();
            for n in evaluated.iter().chain(sel.loops.values().flatten()) {
                for (_, a) in &self.nodes[n].args {
                    if let Arg::Node(m) = self.effective(a, features) {
                        r.insert(m);
                    }
                }
            }
            if let Arg::Node(o) = self.effective(&Arg::Node(self.output.clone()), features) {
                r.insert(o);
            }
            if let Some(Arg::Node(a)) = &sel.alpha {
                r.insert(a.clone());
            }
            r
        };
        let outer_builtins = self.builtins_of(&evaluated, features);
        let mut needs_c_light = false;
        let mut loop_builtins = BTreeSet::new();
        for body in sel.loops.values() {
            loop_builtins.extend(self.builtins_of(body, features));
        }
        needs_c_light |= loop_builtins.contains(&Builtin::CLight);
        let all_builtins: BTreeSet<Builtin> =
            outer_builtins.union(&loop_builtins).copied().collect();

        let textures = self.textures_of(
            &evaluated
                .iter()
                .chain(sel.loops.values().flatten())
                .collect::<Vec<_>>(),
            features,
        );
        let mut node_roots: BTreeSet<String> = BTreeSet::new();
        for n in evaluated.iter().chain(sel.loops.values().flatten()) {
            if let Op::Call { func } = &self.nodes[n].op {
                node_roots.insert(func.clone());
            }
        }
        if let Some(e) = encoded
            && !sel.loops.is_empty()
        {
            node_roots.insert(e.function.clone());
        }
        // Stage features: `stage` (pixel | vertex | flat) and `renormalize`
        // (normalise the interpolated normal again per pixel).
        let stage = self
            .material
            .feature("stage")
            .and_then(|(i, f)| {
                let v = features.get(i).copied().unwrap_or(f.default);
                f.values.get(v).and_then(|s| Stage::parse(s))
            })
            .unwrap_or(Stage::Pixel);
        let renormalize = crate::uber::Renormalize::of(self, features, stage == Stage::Flat);
        let params_struct = self.params_struct(features, any);
        let mut hoisted_struct = String::new();
        if !plan.passed.is_empty() {
            let _ = writeln!(
                hoisted_struct,
                "\n// Material-rate values, evaluated once per parameter change.\nstruct {HOISTED_STRUCT} {{"
            );
            for n in &plan.passed {
                let _ = writeln!(hoisted_struct, "    {n}: {},", self.nodes[n].ty.wgsl());
            }
            hoisted_struct.push_str("}\n");
        }
        let mut nodes: Vec<String> = Vec::new();
        for n in &sel.outer {
            if let Some(body) = sel.loops.get(n) {
                for b in body {
                    if !nodes.contains(b) {
                        nodes.push(b.clone());
                    }
                }
            }
            nodes.push(n.clone());
        }
        let hoist = (!plan.passed.is_empty())
            .then(|| self.hoist_code(&plan, features, &params_struct, &hoisted_struct, &folded))
            .map(std::sync::Arc::new);
        Prepared {
            graph: self,
            features: features.to_vec(),
            encoded,
            form,
            sel,
            folded,
            rates,
            plan,
            render_reads,
            loop_builtins,
            needs_c_light,
            all_builtins,
            textures,
            node_roots,
            stage,
            renormalize,
            any,
            params_struct,
            hoisted_struct,
            nodes,
            hoist,
            options: options.clone(),
            lit,
            unlit: std::sync::OnceLock::new(),
        }
    }
}

impl MaterialGraph<'_> {
    /// The WGSL of `MaterialParams`: every parameter by name, and in an
    /// ubershader (`any`) its feature values last, so every parameter
    /// keeps the offset it has in the exact variants. Empty without either.
    fn params_struct(&self, features: &[usize], any: bool) -> String {
        let params = &self.material.params;
        let mut params_struct = String::new();
        if !params.is_empty() || any {
            let _ = writeln!(params_struct, "\nstruct {PARAMS_STRUCT} {{");
            for p in params.values() {
                let _ = writeln!(params_struct, "    {}: {},", p.name, p.ty.wgsl());
            }
            // Last, so every parameter keeps the offset it has in the
            // exact variants.
            if any {
                let _ = writeln!(
                    params_struct,
                    "    {}: array<vec4<u32>, {}>,",
                    crate::uber::FEATURES_MEMBER,
                    crate::uber::features_len(features.len())
                );
            }
            params_struct.push_str("}\n");
        }
        params_struct
    }
}

impl<'g> Prepared<'g> {
    /// These features prepared for a variant without lights.
    pub(super) fn unlit(&self) -> &Prepared<'g> {
        self.unlit
            .get_or_init(|| Box::new(self.graph.prepare_lit(&self.features, &self.options, false)))
    }
}
