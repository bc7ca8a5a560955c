//! Ubershaders: one variant of a material that reads its dynamic feature
//! axes from `MaterialParams.glaze_features` at run time, so a frame can
//! draw any of their values before the exact variant exists.
//!
//! A feature vector holding [`ANY_VALUE`] for an axis asks for that axis
//! at run time. Selection then keeps a node switched by it together with
//! its `else` (both may be read), and the emitter writes the node as a
//! `var` assigned in a branch on the uniform value — the same nodes and
//! template calls the exact variants select statically, so each value's
//! image is the exact variant's. Which axes can be dynamic is the graph's
//! call ([`MaterialGraph::dynamic_axes`]): those that change bindings,
//! vertex outputs or a light loop stay static.

use glaze_key::ANY_VALUE;
use glaze_material::Condition;

use crate::model::{Arg, Builtin, GraphNode, MaterialGraph, Op};

/// The `MaterialParams` member an ubershader reads its feature values
/// from: one `u32` value index per axis (declaration order), four to a
/// `vec4<u32>`.
pub const FEATURES_MEMBER: &str = "glaze_features";

/// The axis the emitter itself reads to place the shading (vertex, flat,
/// pixel): it changes the vertex stage's outputs, so it is static.
const STAGE_AXIS: &str = "stage";

/// `vec4<u32>` elements of `FEATURES_MEMBER` for `axes` axes.
pub fn features_len(axes: usize) -> usize {
    axes.div_ceil(4).max(1)
}

/// The bytes of `FEATURES_MEMBER` for value indices `values` (one per
/// axis): what a runtime writes at the member's offset.
pub fn features_bytes(values: &[usize]) -> Vec<u8> {
    let mut out = vec![0u8; 16 * features_len(values.len())];
    for (i, v) in values.iter().enumerate() {
        let v = u32::try_from(*v).unwrap_or(u32::MAX);
        out[4 * i..4 * i + 4].copy_from_slice(&v.to_le_bytes());
    }
    out
}

impl MaterialGraph<'_> {
    /// Per feature axis, whether an ubershader can read it at run time.
    /// Static are: a pinned axis, the shading stage (it changes the vertex outputs), an
    /// axis a texture parameter names (its presence changes the bindings),
    /// and an axis switching a node that reads a texture, a sampler or a
    /// mesh attribute (`uv`, `tangent`, `bitangent`: the vertex buffers)
    /// or that is a light sum (its loops).
    pub fn dynamic_axes(&self) -> Vec<bool> {
        let m = self.material;
        // A pinned axis has one value in every variant.
        let mut dynamic: Vec<bool> = m
            .features
            .iter()
            .map(|f| f.name != STAGE_AXIS && f.values.len() > 1 && !m.pins.contains_key(&f.name))
            .collect();
        let mut fix = |axis: &str| {
            if let Some((i, _)) = m.feature(axis) {
                dynamic[i] = false;
            }
        };
        for t in m.textures.values() {
            if let Some(f) = &t.feature {
                fix(&f.name);
            }
        }
        for node in self.nodes.values() {
            let Some(c) = &node.when else { continue };
            let binds = node.args.iter().any(|(_, a)| {
                matches!(
                    a,
                    Arg::Texture(_)
                        | Arg::Sampler(_)
                        | Arg::Builtin(Builtin::Uv | Builtin::Tangent | Builtin::Bitangent)
                )
            });
            if binds || matches!(node.op, Op::SumLights { .. }) {
                fix(&c.axis);
            }
        }
        dynamic
    }

    /// `values` with every dynamic axis replaced by [`ANY_VALUE`]: the
    /// ubershader serving them.
    pub fn any_values(&self, values: &[usize]) -> Vec<usize> {
        self.dynamic_axes()
            .iter()
            .zip(values)
            .map(|(d, v)| if *d { ANY_VALUE } else { *v })
            .collect()
    }

    /// Whether `node` is switched by an axis read at run time.
    pub(crate) fn switched_at_run_time(&self, node: &GraphNode, features: &[usize]) -> bool {
        node.when
            .as_ref()
            .and_then(|c| self.material.feature(&c.axis))
            .is_some_and(|(axis, _)| features.get(axis) == Some(&ANY_VALUE))
    }

    /// The WGSL test of `c` on the run-time feature values.
    pub(crate) fn condition_wgsl(&self, c: &Condition) -> String {
        let (axis, _) = self
            .material
            .feature(&c.axis)
            .expect("conditions name declared features");
        let value = axis_value(axis);
        let tests: Vec<String> = c
            .holds_for
            .iter()
            .map(|v| format!("{value} == {v}u"))
            .collect();
        match tests.len() {
            0 => "false".into(),
            1 => tests[0].clone(),
            _ => format!("({})", tests.join(" || ")),
        }
    }

    /// A node switched at run time: a `var` of its type, its call where
    /// its condition holds, else its `else` (or zero).
    pub(crate) fn branch_line(&self, name: &str, features: &[usize], indent: &str) -> String {
        let node = &self.nodes[name];
        let Op::Call { func } = &node.op else {
            unreachable!("light sums are never switched at run time (dynamic_axes)")
        };
        let c = node.when.as_ref().expect("switched nodes have a condition");
        let args: Vec<String> = node
            .args
            .iter()
            .map(|(_, a)| self.arg_wgsl(a, features))
            .collect();
        let otherwise = match &node.otherwise {
            Some(a) => self.arg_wgsl(a, features),
            None => node.ty.zero(),
        };
        format!(
            "{indent}var node_{name}: {ty};\n{indent}if ({cond}) {{\n{indent}    node_{name} = {func}({args});\n{indent}}} else {{\n{indent}    node_{name} = {otherwise};\n{indent}}}\n",
            ty = node.ty.wgsl(),
            cond = self.condition_wgsl(c),
            args = args.join(", "),
        )
    }
}

/// The run-time value index of axis `axis`.
pub(crate) fn axis_value(axis: usize) -> String {
    const LANES: [&str; 4] = ["x", "y", "z", "w"];
    format!(
        "material.{FEATURES_MEMBER}[{}].{}",
        axis / 4,
        LANES[axis % 4]
    )
}

/// How the interpolated normal is taken per pixel: the `renormalize`
/// axis, fixed or read at run time (its value index of `true`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Renormalize {
    Fixed(bool),
    /// Axis index, and the value index meaning `true`.
    AtRunTime {
        axis: usize,
        yes: usize,
    },
}

impl Renormalize {
    /// `flat`: the stage takes one normal per triangle (nothing to
    /// renormalise).
    pub(crate) fn of(graph: &MaterialGraph<'_>, features: &[usize], flat: bool) -> Self {
        let Some((axis, f)) = graph.material.feature("renormalize") else {
            return Self::Fixed(true);
        };
        let yes = f.values.iter().position(|v| v != "false").unwrap_or(0);
        match features.get(axis).copied().unwrap_or(f.default) {
            ANY_VALUE if !flat => Self::AtRunTime { axis, yes },
            ANY_VALUE => Self::Fixed(true),
            v => Self::Fixed(f.values[v] != "false"),
        }
    }
}
