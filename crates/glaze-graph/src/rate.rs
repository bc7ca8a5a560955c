//! Frequency of evaluation: how often each node's value can change.
//!
//! A node's rate is the highest rate among the inputs its function reads:
//! literals are constant, parameters change per material, lights and the
//! camera per frame, the object transform per object, vertex attributes
//! per vertex and interpolated values per pixel. A port the function
//! never reads (naga's parse of its body) does not count, which is why
//! `gooch_unlit(n, v, cool)` is material-rate like the seed's `uFUnlit`.

use std::collections::BTreeMap;

use glaze_template::Library;

use crate::model::{Arg, Builtin, GraphNode, MaterialGraph, Op};

#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Rate {
    Constant,
    Material,
    Frame,
    Object,
    Vertex,
    Pixel,
}

impl Rate {
    pub fn name(self) -> &'static str {
        match self {
            Self::Constant => "constant",
            Self::Material => "material",
            Self::Frame => "frame",
            Self::Object => "object",
            Self::Vertex => "vertex",
            Self::Pixel => "pixel",
        }
    }

    /// The rate of a builtin in the fragment stage: the normal, the
    /// position and the view vector are interpolated; a light's direction
    /// and colour depend on the position for every local light.
    pub fn of_builtin(b: Builtin) -> Self {
        match b {
            Builtin::N
            | Builtin::V
            | Builtin::P
            | Builtin::L
            | Builtin::CLight
            | Builtin::Uv
            | Builtin::Tangent
            | Builtin::Bitangent => Self::Pixel,
        }
    }
}

impl std::fmt::Display for Rate {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

impl MaterialGraph<'_> {
    /// The rate of every node over all variants (inferred once, when the
    /// graph is built): the highest it has in any of them.
    pub fn rates(&self) -> &BTreeMap<String, Rate> {
        &self.rates
    }

    /// The rate of every node at these feature values: each port read
    /// through what the variant selects (a switched-off node is its
    /// `else`), so a node whose pixel-rate input is switched off in a
    /// variant (a texture read, say) is folded or hoisted there. Never
    /// above `rates()`.
    pub fn rates_at(&self, features: &[usize]) -> BTreeMap<String, Rate> {
        infer_with(&self.nodes, self.library, &|a| self.effective(a, features))
    }
}

/// The rate of a source that is not a node.
fn rate_of_source(a: &Arg) -> Rate {
    match a {
        Arg::Literal(_) => Rate::Constant,
        Arg::Param(_) => Rate::Material,
        // Neither the fold nor the hoist shader binds textures: a node
        // reading one is evaluated where it is drawn.
        Arg::Texture(_) | Arg::Sampler(_) => Rate::Pixel,
        Arg::Builtin(b) => Rate::of_builtin(*b),
        Arg::Node(_) => unreachable!("nodes are followed"),
    }
}

/// Infers every node's rate over all variants, each from the rates of the
/// ports its function reads.
pub(crate) fn infer(
    nodes: &BTreeMap<String, GraphNode>,
    library: &Library,
) -> BTreeMap<String, Rate> {
    infer_with(nodes, library, &|a| a.clone())
}

/// Every node's rate, each port read as `follow` says: as written (over
/// all variants), or through a variant's selection (`effective`).
fn infer_with(
    nodes: &BTreeMap<String, GraphNode>,
    library: &Library,
    follow: &dyn Fn(&Arg) -> Arg,
) -> BTreeMap<String, Rate> {
    let mut memo = BTreeMap::new();
    for name in nodes.keys() {
        rate_of(nodes, library, follow, name, &mut memo);
    }
    memo
}

fn rate_of(
    nodes: &BTreeMap<String, GraphNode>,
    library: &Library,
    follow: &dyn Fn(&Arg) -> Arg,
    name: &str,
    memo: &mut BTreeMap<String, Rate>,
) -> Rate {
    if let Some(r) = memo.get(name) {
        return *r;
    }
    let node = &nodes[name];
    let rate = match &node.op {
        Op::SumLights { term } => rate_of(nodes, library, follow, term, memo).max(Rate::Frame),
        // Derivatives and `discard` exist only per pixel: such a node is
        // never folded or hoisted, whatever it reads.
        Op::Call { func }
            if library
                .item(func)
                .is_some_and(|i| i.fragment_only.is_some()) =>
        {
            Rate::Pixel
        }
        Op::Call { func } => {
            let sig = library.function(func).map(|(_, s)| s);
            let mut rate = Rate::Constant;
            for (port, arg) in &node.args {
                let used = sig
                    .and_then(|s| s.params.iter().find(|p| &p.name == port))
                    .is_none_or(|p| p.used);
                if !used {
                    continue;
                }
                let r = match follow(arg) {
                    Arg::Node(n) => rate_of(nodes, library, follow, &n, memo),
                    other => rate_of_source(&other),
                };
                rate = rate.max(r);
            }
            rate
        }
    };
    memo.insert(name.to_string(), rate);
    rate
}
