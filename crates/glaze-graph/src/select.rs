//! Subtractive composition for one variant: switch nodes by feature
//! values, keep only what the output depends on, and order it.

use std::collections::{BTreeMap, BTreeSet};

use crate::model::{Arg, Builtin, GraphNode, MaterialGraph, Op};

/// What one variant evaluates, in order.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Selection {
    /// Nodes evaluated once per shaded point, sums included, in
    /// topological order (ties broken by name).
    pub outer: Vec<String>,
    /// For each sum: the per-light nodes of its loop body, in order.
    pub loops: BTreeMap<String, Vec<String>>,
    /// The alpha the variant writes (after switching), where its fragment
    /// output reads alpha and the material has one.
    pub alpha: Option<Arg>,
}

impl MaterialGraph<'_> {
    fn active(&self, node: &GraphNode, features: &[usize]) -> bool {
        match &node.when {
            None => true,
            Some(c) => {
                let (axis, _) = self
                    .material
                    .feature(&c.axis)
                    .expect("conditions name declared features");
                c.holds(features[axis])
            }
        }
    }

    /// What an argument stands for in this variant: a node that is
    /// switched off is replaced by its `else`, or by zero. A node switched
    /// by an axis read at run time (an ubershader's) stands for itself:
    /// its variable holds whichever value the branch chose.
    pub fn effective(&self, arg: &Arg, features: &[usize]) -> Arg {
        let mut arg = arg.clone();
        while let Arg::Node(name) = &arg {
            let node = &self.nodes[name];
            if self.active(node, features) || self.switched_at_run_time(node, features) {
                break;
            }
            arg = node
                .otherwise
                .clone()
                .unwrap_or_else(|| Arg::Literal(node.ty.zero()));
        }
        arg
    }

    /// The nodes an active node reads, after switching (a node switched
    /// at run time reads its `else` too).
    fn deps(&self, node: &GraphNode, features: &[usize]) -> Vec<String> {
        let mut args: Vec<Arg> = node.args.iter().map(|(_, a)| a.clone()).collect();
        if let Op::SumLights { term } = &node.op {
            args.push(Arg::Node(term.clone()));
        }
        if self.switched_at_run_time(node, features)
            && let Some(o) = &node.otherwise
        {
            args.push(o.clone());
        }
        args.iter()
            .filter_map(|a| match self.effective(a, features) {
                Arg::Node(n) => Some(n),
                _ => None,
            })
            .collect()
    }

    /// Selects, prunes and orders the nodes of one variant. Every node no
    /// output depends on is left out, with the functions only it calls.
    pub fn select(&self, features: &[usize]) -> Selection {
        self.select_for(features, false)
    }

    /// As `select`; with `with_alpha` the material's alpha is an output
    /// too (a variant that blends or is tested by coverage).
    pub fn select_for(&self, features: &[usize], with_alpha: bool) -> Selection {
        self.select_lit(features, with_alpha, true)
    }

    /// As `select_for`; with `lit = false` (a variant without lights)
    /// every light sum is zero and reads nothing, so the nodes only the
    /// sums read — per-light terms and what feeds them alone — are pruned
    /// with their functions, as a switched-off feature's are.
    pub fn select_lit(&self, features: &[usize], with_alpha: bool, lit: bool) -> Selection {
        let mut needed = BTreeSet::new();
        let alpha = if with_alpha {
            self.alpha.as_ref().map(|a| self.effective(a, features))
        } else {
            None
        };
        let mut stack: Vec<String> = [Some(Arg::Node(self.output.clone())), alpha.clone()]
            .into_iter()
            .flatten()
            .filter_map(|a| match self.effective(&a, features) {
                Arg::Node(n) => Some(n),
                _ => None,
            })
            .collect();
        while let Some(n) = stack.pop() {
            let node = &self.nodes[&n];
            let unlit_sum = !lit && matches!(node.op, Op::SumLights { .. });
            if needed.insert(n.clone()) && !unlit_sum {
                stack.extend(self.deps(node, features));
            }
        }
        let outer: BTreeSet<String> = needed
            .iter()
            .filter(|n| !self.nodes[*n].per_light)
            .cloned()
            .collect();
        let mut loops = BTreeMap::new();
        for s in &outer {
            let Op::SumLights { term } = &self.nodes[s].op else {
                continue;
            };
            let mut body = BTreeSet::new();
            let mut stack: Vec<String> = match self.effective(&Arg::Node(term.clone()), features) {
                Arg::Node(n) if lit && self.nodes[&n].per_light => vec![n],
                _ => vec![],
            };
            while let Some(n) = stack.pop() {
                if body.insert(n.clone()) {
                    stack.extend(
                        self.deps(&self.nodes[&n], features)
                            .into_iter()
                            .filter(|d| self.nodes[d].per_light),
                    );
                }
            }
            loops.insert(s.clone(), self.order(&body, features));
        }
        Selection {
            outer: self.order(&outer, features),
            loops,
            alpha,
        }
    }

    /// Kahn's algorithm over `set`, always taking the smallest ready name,
    /// so the order never depends on hashing or insertion order.
    fn order(&self, set: &BTreeSet<String>, features: &[usize]) -> Vec<String> {
        let mut pending: BTreeMap<&str, usize> = BTreeMap::new();
        let mut users: BTreeMap<String, Vec<&str>> = BTreeMap::new();
        for n in set {
            let deps = self.deps_within(n, set, features);
            pending.insert(n, deps.len());
            for d in deps {
                users.entry(d).or_default().push(n);
            }
        }
        let mut ready: BTreeSet<&str> = pending
            .iter()
            .filter(|(_, c)| **c == 0)
            .map(|(n, _)| *n)
            .collect();
        let mut out = Vec::with_capacity(set.len());
        while let Some(n) = ready.pop_first() {
            out.push(n.to_string());
            for u in users.get(n).into_iter().flatten() {
                let c = pending.get_mut(u).expect("user is pending");
                *c -= 1;
                if *c == 0 {
                    ready.insert(u);
                }
            }
        }
        out
    }

    /// The members of `set` that `node` depends on, looking through
    /// per-light nodes outside the set: a sum must come after every outer
    /// node its loop body reads.
    fn deps_within(
        &self,
        node: &str,
        set: &BTreeSet<String>,
        features: &[usize],
    ) -> BTreeSet<String> {
        let mut out = BTreeSet::new();
        let mut seen = BTreeSet::new();
        let mut stack = self.deps(&self.nodes[node], features);
        while let Some(d) = stack.pop() {
            if set.contains(&d) {
                out.insert(d);
            } else if self.nodes[&d].per_light && seen.insert(d.clone()) {
                stack.extend(self.deps(&self.nodes[&d], features));
            }
        }
        out
    }

    /// The builtins the given nodes read directly.
    pub(crate) fn builtins_of(&self, names: &[String], features: &[usize]) -> BTreeSet<Builtin> {
        let mut out = BTreeSet::new();
        for n in names {
            let node = &self.nodes[n];
            let otherwise = node
                .otherwise
                .iter()
                .filter(|_| self.switched_at_run_time(node, features));
            for a in node.args.iter().map(|(_, a)| a).chain(otherwise) {
                if let Arg::Builtin(b) = self.effective(a, features) {
                    out.insert(b);
                }
            }
        }
        out
    }
}
