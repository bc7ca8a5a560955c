//! Which non-finite values reached a result. A finite value computed from
//! a non-finite operand (`select` taking the other arm, `min` clamping an
//! infinity, a comparison) masks it: every record the operand was built
//! from — in its function, and in the calls whose results it used — is
//! retracted, so the first record left is where a NaN or infinity that
//! propagates was born.

use std::collections::BTreeSet;

use naga::{Expression, Handle};

use crate::{Frame, NonFinite};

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

/// After expression `h` of frame `f` came out finite: retract the
/// records its non-finite operands were built from.
pub(crate) fn retract(records: &mut Vec<NonFinite>, f: &Frame<'_>, h: Handle<Expression>) {
    let expressions = &f.function.expressions;
    let non_finite = |x: &Handle<Expression>| {
        f.values
            .get(x.index())
            .and_then(Option::as_ref)
            .is_some_and(|v| v.any_non_finite())
    };
    let masked: Vec<Handle<Expression>> = operands(&expressions[h])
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
            todo.extend(operands(&expressions[x]));
        }
    }
    let calls: BTreeSet<u64> = closure
        .iter()
        .filter_map(|x| f.call_serials.get(x).copied())
        .collect();
    let (depth, d) = (f.depth, f.depth as usize);
    records.retain(|r| {
        let here = r.depth == depth && closure.contains(&r.handle);
        let inside = r.depth > depth && r.calls.get(d).is_some_and(|c| calls.contains(c));
        !(here || inside)
    });
}
