//! Which non-finite values reached a result. A finite value computed from
//! a non-finite operand (`select` taking the other arm, `min` clamping an
//! infinity, a comparison) masks it: every record the operand was built
//! from — in its function, and in the calls whose results it used — is
//! retracted, so the first record left is where a NaN or infinity that
//! propagates was born.

use std::collections::BTreeSet;

use naga::{Expression, Function, Handle};

use crate::NonFinite;
use crate::value::Value;

/// Records kept at most: past it, later non-finite values are not
/// recorded (the first ones are what a report names).
pub(crate) const MAX_RECORDS: usize = 4096;

/// The direct operands of an expression (what its value is computed from
/// within the function).
fn operands(e: &Expression) -> Vec<Handle<Expression>> {
    use Expression as E;
    match e {
        E::Access { base, index } => vec![*base, *index],
        E::AccessIndex { base, .. } => vec![*base],
        E::Splat { value, .. } => vec![*value],
        E::Swizzle { vector, .. } => vec![*vector],
        E::Compose { components, .. } => components.clone(),
        E::Load { pointer } => vec![*pointer],
        E::Unary { expr, .. } | E::As { expr, .. } | E::Derivative { expr, .. } => vec![*expr],
        E::Binary { left, right, .. } => vec![*left, *right],
        E::Select {
            condition,
            accept,
            reject,
        } => vec![*condition, *accept, *reject],
        E::Relational { argument, .. } => vec![*argument],
        E::Math {
            arg,
            arg1,
            arg2,
            arg3,
            ..
        } => [Some(*arg), *arg1, *arg2, *arg3]
            .into_iter()
            .flatten()
            .collect(),
        _ => Vec::new(),
    }
}

/// After expression `h` of `function` (at call depth `depth`) came out
/// finite: retract the records its non-finite operands were built from.
pub(crate) fn retract(
    records: &mut Vec<NonFinite>,
    function: &Function,
    values: &[Option<Value>],
    h: Handle<Expression>,
    depth: u32,
) {
    let non_finite = |x: &Handle<Expression>| {
        values
            .get(x.index())
            .and_then(Option::as_ref)
            .is_some_and(Value::any_non_finite)
    };
    let masked: Vec<Handle<Expression>> = operands(&function.expressions[h])
        .into_iter()
        .filter(non_finite)
        .collect();
    if masked.is_empty() {
        return;
    }
    let mut closure = BTreeSet::new();
    let mut todo = masked;
    while let Some(x) = todo.pop() {
        if closure.insert(x) {
            todo.extend(operands(&function.expressions[x]));
        }
    }
    let d = depth as usize;
    records.retain(|r| {
        let here = r.depth == depth && closure.contains(&r.handle);
        let inside = r.depth > depth
            && r.calls
                .get(d)
                .copied()
                .flatten()
                .is_some_and(|c| closure.contains(&c));
        !(here || inside)
    });
}
