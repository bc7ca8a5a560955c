//! Constant folding: a node whose inputs are all literals (rate
//! `constant`) is evaluated at generation time by glaze-template's CPU
//! evaluator of the template's naga IR, and the variant holds its value
//! as a literal. A node the evaluator declines stays a call.

use std::collections::BTreeMap;

use glaze_template::{TypeRef, Value};

use crate::model::{Arg, MaterialGraph, Op, literal_wgsl};
use crate::rate::Rate;
use crate::select::Selection;

/// Reads back a literal glaze wrote (`1.5`, `vec3<f32>(1.0, 2.0, 3.0)`).
fn parse_literal(text: &str) -> Option<Value> {
    match text.split_once('(') {
        Some((_, rest)) => {
            let inner = rest.strip_suffix(')')?;
            let v = inner
                .split(',')
                .map(|x| x.trim().parse::<f32>().ok())
                .collect::<Option<Vec<_>>>()?;
            Some(Value::Vec(v))
        }
        None => text.trim().parse::<f32>().ok().map(Value::F32),
    }
}

fn zero_of(ty: &TypeRef) -> Option<Value> {
    match ty {
        TypeRef::F32 => Some(Value::F32(0.0)),
        TypeRef::VecF(n) => Some(Value::Vec(vec![0.0; *n as usize])),
        _ => None,
    }
}

fn to_wgsl(v: &Value, ty: &TypeRef) -> Option<String> {
    let floats: Vec<f64> = match v {
        Value::F32(x) => vec![*x as f64],
        Value::Vec(xs) => xs.iter().map(|x| *x as f64).collect(),
        _ => return None,
    };
    if floats.iter().any(|x| !x.is_finite()) {
        return None;
    }
    literal_wgsl(&floats, ty)
}

impl MaterialGraph<'_> {
    /// The constant-rate nodes of a variant that fold (`rates`: the
    /// variant's, `rates_at`), with their values as WGSL literals.
    pub(crate) fn fold(
        &self,
        sel: &Selection,
        features: &[usize],
        rates: &BTreeMap<String, Rate>,
    ) -> BTreeMap<String, String> {
        let mut values: BTreeMap<String, Value> = BTreeMap::new();
        let mut out = BTreeMap::new();
        for name in &sel.outer {
            let node = &self.nodes[name];
            let Op::Call { func } = &node.op else {
                continue;
            };
            if rates[name] != Rate::Constant {
                continue;
            }
            let sig = self.library.function(func).map(|(_, s)| s);
            let args: Option<Vec<Value>> = node
                .args
                .iter()
                .map(|(port, a)| {
                    let p = sig.and_then(|s| s.params.iter().find(|p| &p.name == port))?;
                    if !p.used {
                        return zero_of(&p.ty);
                    }
                    match self.effective(a, features) {
                        Arg::Literal(t) => parse_literal(&t),
                        Arg::Node(m) => values.get(&m).cloned(),
                        _ => None,
                    }
                })
                .collect();
            let Some(args) = args else { continue };
            if let Some(v) = self.library.evaluate(func, args)
                && let Some(text) = to_wgsl(&v, &node.ty)
            {
                values.insert(name.clone(), v);
                out.insert(name.clone(), text);
            }
        }
        out
    }
}
