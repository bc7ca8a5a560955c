//! WGSL's operators and built-in functions on [`Value`]s, componentwise
//! where WGSL is, with a scalar operand broadcast. Floats are computed in
//! f64 and, in f32 mode, rounded once per operation (the GPU's built-ins
//! have their own few-ulp errors on top; docs/numerics.md).

use naga::{BinaryOperator as Op, MathFunction as M, UnaryOperator};

use crate::value::Value;

/// Rounds a float result as the interpreter's precision does.
#[derive(Clone, Copy)]
pub(crate) struct Round(pub bool);

impl Round {
    pub fn f(self, x: f64) -> f64 {
        if self.0 { x as f32 as f64 } else { x }
    }
}

pub(crate) type R<T> = Result<T, String>;

fn components(v: &Value) -> Option<&[Value]> {
    match v {
        Value::Vector(c) => Some(c),
        _ => None,
    }
}

/// Applies `f` to scalars `a` and `b`, componentwise over vectors with a
/// scalar broadcast.
fn zip(a: &Value, b: &Value, f: &dyn Fn(&Value, &Value) -> R<Value>) -> R<Value> {
    match (components(a), components(b)) {
        (Some(x), Some(y)) if x.len() == y.len() => Ok(Value::Vector(
            x.iter().zip(y).map(|(p, q)| f(p, q)).collect::<R<_>>()?,
        )),
        (Some(x), None) => Ok(Value::Vector(x.iter().map(|p| f(p, b)).collect::<R<_>>()?)),
        (None, Some(y)) => Ok(Value::Vector(y.iter().map(|q| f(a, q)).collect::<R<_>>()?)),
        (None, None) => f(a, b),
        _ => Err("vectors of different sizes".into()),
    }
}

fn map(a: &Value, f: &dyn Fn(&Value) -> R<Value>) -> R<Value> {
    match a {
        Value::Vector(c) => Ok(Value::Vector(c.iter().map(f).collect::<R<_>>()?)),
        Value::Matrix(c) => Ok(Value::Matrix(
            c.iter().map(|col| map(col, f)).collect::<R<_>>()?,
        )),
        _ => f(a),
    }
}

fn float(v: &Value) -> R<f64> {
    match v {
        Value::F(x) => Ok(*x),
        other => Err(format!("expected a float, found {other:?}")),
    }
}

pub(crate) fn unary(op: UnaryOperator, a: &Value, r: Round) -> R<Value> {
    map(a, &|v| {
        Ok(match (op, v) {
            (UnaryOperator::Negate, Value::F(x)) => Value::F(r.f(-x)),
            (UnaryOperator::Negate, Value::I(x)) => Value::I(x.wrapping_neg()),
            (UnaryOperator::LogicalNot, Value::B(x)) => Value::B(!x),
            (UnaryOperator::BitwiseNot, Value::I(x)) => Value::I(!x),
            (UnaryOperator::BitwiseNot, Value::U(x)) => Value::U(!x),
            _ => return Err(format!("{op:?} of {v:?}")),
        })
    })
}

fn scalar_binary(op: Op, a: &Value, b: &Value, r: Round) -> R<Value> {
    use Value::*;
    Ok(match (a, b) {
        (F(x), F(y)) => {
            let (x, y) = (*x, *y);
            match op {
                Op::Add => F(r.f(x + y)),
                Op::Subtract => F(r.f(x - y)),
                Op::Multiply => F(r.f(x * y)),
                Op::Divide => F(r.f(x / y)),
                // WGSL's %: x − y trunc(x / y).
                Op::Modulo => F(r.f(x - y * (x / y).trunc())),
                Op::Equal => Value::B(x == y),
                Op::NotEqual => Value::B(x != y),
                Op::Less => Value::B(x < y),
                Op::LessEqual => Value::B(x <= y),
                Op::Greater => Value::B(x > y),
                Op::GreaterEqual => Value::B(x >= y),
                _ => return Err(format!("{op:?} of floats")),
            }
        }
        (I(x), I(y)) => {
            let (x, y) = (*x, *y);
            match op {
                Op::Add => I(x.wrapping_add(y)),
                Op::Subtract => I(x.wrapping_sub(y)),
                Op::Multiply => I(x.wrapping_mul(y)),
                // WGSL defines division by zero (and MIN / −1) as x.
                Op::Divide => I(if y == 0 || (x == i32::MIN && y == -1) {
                    x
                } else {
                    x / y
                }),
                Op::Modulo => I(if y == 0 || (x == i32::MIN && y == -1) {
                    0
                } else {
                    x % y
                }),
                Op::Equal => Value::B(x == y),
                Op::NotEqual => Value::B(x != y),
                Op::Less => Value::B(x < y),
                Op::LessEqual => Value::B(x <= y),
                Op::Greater => Value::B(x > y),
                Op::GreaterEqual => Value::B(x >= y),
                Op::And => I(x & y),
                Op::InclusiveOr => I(x | y),
                Op::ExclusiveOr => I(x ^ y),
                _ => return Err(format!("{op:?} of i32s")),
            }
        }
        (U(x), U(y)) => {
            let (x, y) = (*x, *y);
            match op {
                Op::Add => U(x.wrapping_add(y)),
                Op::Subtract => U(x.wrapping_sub(y)),
                Op::Multiply => U(x.wrapping_mul(y)),
                Op::Divide => U(x.checked_div(y).unwrap_or(x)),
                Op::Modulo => U(if y == 0 { 0 } else { x % y }),
                Op::Equal => Value::B(x == y),
                Op::NotEqual => Value::B(x != y),
                Op::Less => Value::B(x < y),
                Op::LessEqual => Value::B(x <= y),
                Op::Greater => Value::B(x > y),
                Op::GreaterEqual => Value::B(x >= y),
                Op::And => U(x & y),
                Op::InclusiveOr => U(x | y),
                Op::ExclusiveOr => U(x ^ y),
                Op::ShiftLeft => U(x.wrapping_shl(y)),
                Op::ShiftRight => U(x.wrapping_shr(y)),
                _ => return Err(format!("{op:?} of u32s")),
            }
        }
        (I(x), U(y)) => match op {
            Op::ShiftLeft => I(x.wrapping_shl(*y)),
            Op::ShiftRight => I(x.wrapping_shr(*y)),
            _ => return Err(format!("{op:?} of i32 and u32")),
        },
        (Value::B(x), Value::B(y)) => match op {
            Op::Equal => Value::B(x == y),
            Op::NotEqual => Value::B(x != y),
            Op::LogicalAnd | Op::And => Value::B(*x && *y),
            Op::LogicalOr | Op::InclusiveOr => Value::B(*x || *y),
            _ => return Err(format!("{op:?} of bools")),
        },
        _ => return Err(format!("{op:?} of {a:?} and {b:?}")),
    })
}

fn dot(a: &[Value], b: &[Value], r: Round) -> R<Value> {
    let mut s = Value::F(0.0);
    let mut first = true;
    for (x, y) in a.iter().zip(b) {
        let p = scalar_binary(Op::Multiply, x, y, r)?;
        s = if first {
            p
        } else {
            scalar_binary(Op::Add, &s, &p, r)?
        };
        first = false;
    }
    Ok(s)
}

fn column(m: &[Value], c: usize) -> R<&[Value]> {
    components(&m[c]).ok_or_else(|| "a matrix column that is no vector".into())
}

/// `m * v`: Σ_c m[c] v[c].
fn mat_vec(m: &[Value], v: &[Value], r: Round) -> R<Value> {
    let rows = column(m, 0)?.len();
    let mut out = Vec::with_capacity(rows);
    for k in 0..rows {
        let row: Vec<Value> = (0..m.len())
            .map(|c| column(m, c).map(|col| col[k].clone()))
            .collect::<R<_>>()?;
        out.push(dot(&row, v, r)?);
    }
    Ok(Value::Vector(out))
}

pub(crate) fn binary(op: Op, a: &Value, b: &Value, r: Round) -> R<Value> {
    use Value::*;
    match (op, a, b) {
        (Op::Multiply, Matrix(m), Vector(v)) => mat_vec(m, v, r),
        // v * m: each column dotted with v.
        (Op::Multiply, Vector(v), Matrix(m)) => Ok(Vector(
            (0..m.len())
                .map(|c| dot(v, column(m, c)?, r))
                .collect::<R<_>>()?,
        )),
        (Op::Multiply, Matrix(x), Matrix(y)) => Ok(Matrix(
            y.iter()
                .map(|col| mat_vec(x, components(col).unwrap_or(&[]), r))
                .collect::<R<_>>()?,
        )),
        (Op::Multiply, Matrix(m), s @ F(_)) | (Op::Multiply, s @ F(_), Matrix(m)) => Ok(Matrix(
            m.iter()
                .map(|col| zip(col, s, &|p, q| scalar_binary(Op::Multiply, p, q, r)))
                .collect::<R<_>>()?,
        )),
        (Op::Add | Op::Subtract, Matrix(x), Matrix(y)) => Ok(Matrix(
            x.iter()
                .zip(y)
                .map(|(p, q)| zip(p, q, &|s, t| scalar_binary(op, s, t, r)))
                .collect::<R<_>>()?,
        )),
        _ => zip(a, b, &|p, q| scalar_binary(op, p, q, r)),
    }
}

fn zip3(a: &Value, b: &Value, c: &Value, f: &dyn Fn(f64, f64, f64) -> f64) -> R<Value> {
    let n = [a, b, c]
        .iter()
        .filter_map(|v| components(v).map(<[Value]>::len))
        .max();
    let at = |v: &Value, i: usize| -> R<f64> {
        match v {
            Value::Vector(c) => float(&c[i]),
            s => float(s),
        }
    };
    match n {
        None => Ok(Value::F(f(float(a)?, float(b)?, float(c)?))),
        Some(n) => Ok(Value::Vector(
            (0..n)
                .map(|i| Ok(Value::F(f(at(a, i)?, at(b, i)?, at(c, i)?))))
                .collect::<R<_>>()?,
        )),
    }
}

fn floats_of(v: &Value) -> R<Vec<f64>> {
    v.as_floats()
        .ok_or_else(|| format!("expected floats, found {v:?}"))
}

/// A built-in function of `args` (1 to 4 of them).
// Long: one arm per WGSL built-in, each a line or a few; split, the
// table would be harder to hold against the WGSL spec.
pub(crate) fn math(fun: M, args: &[&Value], r: Round) -> R<Value> {
    let a = args[0];
    let arg = |i: usize| -> R<&Value> {
        args.get(i)
            .copied()
            .ok_or_else(|| format!("{fun:?} without argument {i}"))
    };
    let f1 = |g: fn(f64) -> f64| -> R<Value> {
        map(a, &|v| match v {
            Value::F(x) => Ok(Value::F(r.f(g(*x)))),
            other => Err(format!("{fun:?} of {other:?}")),
        })
    };
    let f2 = |g: fn(f64, f64) -> f64| -> R<Value> {
        zip(a, arg(1)?, &|p, q| {
            Ok(Value::F(r.f(g(float(p)?, float(q)?))))
        })
    };
    let f3 = |g: fn(f64, f64, f64) -> f64| -> R<Value> {
        let v = zip3(a, arg(1)?, arg(2)?, &g)?;
        map(&v, &|x| Ok(Value::F(r.f(float(x)?))))
    };
    Ok(match fun {
        M::Abs => map(a, &|v| {
            Ok(match v {
                Value::F(x) => Value::F(x.abs()),
                Value::I(x) => Value::I(x.wrapping_abs()),
                Value::U(x) => Value::U(*x),
                other => return Err(format!("abs of {other:?}")),
            })
        })?,
        M::Min | M::Max => zip(a, arg(1)?, &|p, q| {
            let less = matches!(scalar_binary(Op::Less, p, q, r)?, Value::B(true));
            // WGSL leaves min/max of a NaN open; IEEE minNum returns the
            // number, as most GPUs do.
            if let (Value::F(x), Value::F(y)) = (p, q) {
                return Ok(Value::F(if fun == M::Min { x.min(*y) } else { x.max(*y) }));
            }
            Ok(if (fun == M::Min) == less {
                p.clone()
            } else {
                q.clone()
            })
        })?,
        M::Clamp => {
            let lo = binary_max(a, arg(1)?, r)?;
            binary_min(&lo, arg(2)?, r)?
        }
        M::Saturate => f1(|x| x.clamp(0.0, 1.0))?,
        M::Cos => f1(f64::cos)?,
        M::Cosh => f1(f64::cosh)?,
        M::Sin => f1(f64::sin)?,
        M::Sinh => f1(f64::sinh)?,
        M::Tan => f1(f64::tan)?,
        M::Tanh => f1(f64::tanh)?,
        M::Acos => f1(f64::acos)?,
        M::Asin => f1(f64::asin)?,
        M::Atan => f1(f64::atan)?,
        M::Asinh => f1(f64::asinh)?,
        M::Acosh => f1(f64::acosh)?,
        M::Atanh => f1(f64::atanh)?,
        M::Atan2 => f2(f64::atan2)?,
        M::Radians => f1(f64::to_radians)?,
        M::Degrees => f1(f64::to_degrees)?,
        M::Ceil => f1(f64::ceil)?,
        M::Floor => f1(f64::floor)?,
        // WGSL rounds half to even.
        M::Round => f1(f64::round_ties_even)?,
        M::Fract => f1(|x| x - x.floor())?,
        M::Trunc => f1(f64::trunc)?,
        M::Exp => f1(f64::exp)?,
        M::Exp2 => f1(f64::exp2)?,
        M::Log => f1(f64::ln)?,
        M::Log2 => f1(f64::log2)?,
        M::Pow => f2(f64::powf)?,
        M::Sqrt => f1(f64::sqrt)?,
        M::InverseSqrt => f1(|x| 1.0 / x.sqrt())?,
        M::Sign => map(a, &|v| {
            Ok(match v {
                Value::F(x) => Value::F(if *x > 0.0 {
                    1.0
                } else if *x < 0.0 {
                    -1.0
                } else {
                    0.0
                }),
                Value::I(x) => Value::I(x.signum()),
                other => return Err(format!("sign of {other:?}")),
            })
        })?,
        M::Step => f2(|edge, x| if x >= edge { 1.0 } else { 0.0 })?,
        M::Mix => f3(|x, y, t| x * (1.0 - t) + y * t)?,
        M::Fma => f3(|x, y, z| x.mul_add(y, z))?,
        M::SmoothStep => f3(|e0, e1, x| {
            let t = ((x - e0) / (e1 - e0)).clamp(0.0, 1.0);
            t * t * (3.0 - 2.0 * t)
        })?,
        M::Dot => {
            let (x, y) = (floats_of(a)?, floats_of(arg(1)?)?);
            let mut s = 0.0;
            for (p, q) in x.iter().zip(&y) {
                s = r.f(s + r.f(p * q));
            }
            Value::F(s)
        }
        M::Cross => {
            let (x, y) = (floats_of(a)?, floats_of(arg(1)?)?);
            if x.len() != 3 || y.len() != 3 {
                return Err("cross of non-vec3s".into());
            }
            Value::floats(&[
                r.f(x[1] * y[2] - x[2] * y[1]),
                r.f(x[2] * y[0] - x[0] * y[2]),
                r.f(x[0] * y[1] - x[1] * y[0]),
            ])
        }
        M::Length => Value::F(r.f(length(&floats_of(a)?))),
        M::Distance => {
            let (x, y) = (floats_of(a)?, floats_of(arg(1)?)?);
            let d: Vec<f64> = x.iter().zip(&y).map(|(p, q)| p - q).collect();
            Value::F(r.f(length(&d)))
        }
        M::Normalize => {
            let x = floats_of(a)?;
            let l = length(&x);
            Value::floats(&x.iter().map(|c| r.f(c / l)).collect::<Vec<_>>())
        }
        M::FaceForward => {
            // faceForward(e1, e2, e3) = e1 if dot(e2, e3) < 0 else −e1.
            let (e1, e2, e3) = (floats_of(a)?, floats_of(arg(1)?)?, floats_of(arg(2)?)?);
            let d: f64 = e2.iter().zip(&e3).map(|(p, q)| p * q).sum();
            let s = if d < 0.0 { 1.0 } else { -1.0 };
            Value::floats(&e1.iter().map(|c| s * c).collect::<Vec<_>>())
        }
        M::Reflect => {
            // reflect(e1, e2) = e1 − 2 dot(e2, e1) e2.
            let (e1, e2) = (floats_of(a)?, floats_of(arg(1)?)?);
            let d: f64 = e1.iter().zip(&e2).map(|(p, q)| p * q).sum();
            Value::floats(
                &e1.iter()
                    .zip(&e2)
                    .map(|(p, q)| r.f(p - 2.0 * d * q))
                    .collect::<Vec<_>>(),
            )
        }
        M::Refract => {
            let (e1, e2, eta) = (floats_of(a)?, floats_of(arg(1)?)?, float(arg(2)?)?);
            let d: f64 = e1.iter().zip(&e2).map(|(p, q)| p * q).sum();
            let k = 1.0 - eta * eta * (1.0 - d * d);
            if k < 0.0 {
                Value::floats(&vec![0.0; e1.len()])
            } else {
                Value::floats(
                    &e1.iter()
                        .zip(&e2)
                        .map(|(p, q)| r.f(eta * p - (eta * d + k.sqrt()) * q))
                        .collect::<Vec<_>>(),
                )
            }
        }
        M::Transpose => match a {
            Value::Matrix(cols) => {
                let rows = column(cols, 0)?.len();
                Value::Matrix(
                    (0..rows)
                        .map(|k| {
                            Ok(Value::Vector(
                                (0..cols.len())
                                    .map(|c| column(cols, c).map(|col| col[k].clone()))
                                    .collect::<R<_>>()?,
                            ))
                        })
                        .collect::<R<_>>()?,
                )
            }
            other => return Err(format!("transpose of {other:?}")),
        },
        other => return Err(format!("built-in {other:?}")),
    })
}

fn length(x: &[f64]) -> f64 {
    x.iter().map(|c| c * c).sum::<f64>().sqrt()
}

fn binary_max(a: &Value, b: &Value, r: Round) -> R<Value> {
    math(M::Max, &[a, b], r)
}

fn binary_min(a: &Value, b: &Value, r: Round) -> R<Value> {
    math(M::Min, &[a, b], r)
}

/// `select(reject, accept, condition)`, componentwise for a vector
/// condition.
pub(crate) fn select(condition: &Value, accept: &Value, reject: &Value) -> R<Value> {
    match condition {
        Value::B(c) => Ok(if *c { accept } else { reject }.clone()),
        Value::Vector(cs) => match (accept, reject) {
            (Value::Vector(x), Value::Vector(y)) => Ok(Value::Vector(
                cs.iter()
                    .zip(x.iter().zip(y))
                    .map(|(c, (p, q))| Ok(if matches!(c, Value::B(true)) { p } else { q }.clone()))
                    .collect::<R<_>>()?,
            )),
            _ => Err("select with a vector condition of scalars".into()),
        },
        other => Err(format!("select on {other:?}")),
    }
}

pub(crate) fn relational(fun: naga::RelationalFunction, a: &Value) -> R<Value> {
    use naga::RelationalFunction as F;
    let bools = |v: &Value| -> R<Vec<bool>> {
        match v {
            Value::B(b) => Ok(vec![*b]),
            Value::Vector(c) => c
                .iter()
                .map(|x| match x {
                    Value::B(b) => Ok(*b),
                    o => Err(format!("{fun:?} of {o:?}")),
                })
                .collect(),
            o => Err(format!("{fun:?} of {o:?}")),
        }
    };
    Ok(match fun {
        F::All => Value::B(bools(a)?.iter().all(|b| *b)),
        F::Any => Value::B(bools(a)?.iter().any(|b| *b)),
        F::IsNan => map(a, &|v| Ok(Value::B(float(v)?.is_nan())))?,
        F::IsInf => map(a, &|v| Ok(Value::B(float(v)?.is_infinite())))?,
    })
}

/// `kind(a)`: a conversion (`convert`) or, without one, a bitcast.
pub(crate) fn cast(a: &Value, kind: naga::ScalarKind, convert: bool, r: Round) -> R<Value> {
    use naga::ScalarKind as K;
    map(a, &|v| {
        Ok(match (v, kind, convert) {
            (Value::F(x), K::Float, true) => Value::F(r.f(*x)),
            // WGSL's float → int conversions saturate (NaN gives 0).
            (Value::F(x), K::Sint, true) => Value::I(*x as i32),
            (Value::F(x), K::Uint, true) => Value::U(*x as u32),
            (Value::F(x), K::Bool, true) => Value::B(*x != 0.0),
            (Value::I(x), K::Float, true) => Value::F(r.f(*x as f64)),
            (Value::U(x), K::Float, true) => Value::F(r.f(*x as f64)),
            (Value::I(x), K::Uint, _) => Value::U(*x as u32),
            (Value::U(x), K::Sint, _) => Value::I(*x as i32),
            (Value::I(x), K::Sint, _) => Value::I(*x),
            (Value::U(x), K::Uint, _) => Value::U(*x),
            (Value::I(x), K::Bool, true) => Value::B(*x != 0),
            (Value::U(x), K::Bool, true) => Value::B(*x != 0),
            (Value::B(x), K::Float, true) => Value::F(if *x { 1.0 } else { 0.0 }),
            (Value::B(x), K::Sint, true) => Value::I(*x as i32),
            (Value::B(x), K::Uint, true) => Value::U(*x as u32),
            (Value::B(x), K::Bool, _) => Value::B(*x),
            (Value::F(x), K::Uint, false) => Value::U((*x as f32).to_bits()),
            (Value::F(x), K::Sint, false) => Value::I((*x as f32).to_bits() as i32),
            (Value::U(x), K::Float, false) => Value::F(f32::from_bits(*x) as f64),
            (Value::I(x), K::Float, false) => Value::F(f32::from_bits(*x as u32) as f64),
            (other, k, c) => return Err(format!("conversion of {other:?} to {k:?} ({c})")),
        })
    })
}
