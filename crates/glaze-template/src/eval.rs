//! A small CPU evaluator of template functions over naga's IR, used to
//! fold constant-rate nodes (all inputs literal) into the variant at
//! generation time. It covers straight-line float code — arithmetic,
//! vectors, the common built-in functions, `let`/`var`, `if`, calls — and
//! declines (`None`) anything else, so a node it cannot evaluate simply
//! stays a call in the shader. Arithmetic is f32, as on the GPU.

use naga::{BinaryOperator, Expression, Handle, MathFunction, Statement};

/// A value of a port or node: f32, vecN<f32>, bool, i32 or u32.
#[derive(Clone, Debug, PartialEq)]
pub enum Value {
    F32(f32),
    Vec(Vec<f32>),
    Bool(bool),
    I32(i32),
    U32(u32),
}

impl Value {
    fn floats(&self) -> Option<Vec<f32>> {
        match self {
            Self::F32(x) => Some(vec![*x]),
            Self::Vec(v) => Some(v.clone()),
            _ => None,
        }
    }

    fn from_floats(v: Vec<f32>, vector: bool) -> Self {
        if vector {
            Self::Vec(v)
        } else {
            Self::F32(v[0])
        }
    }
}

struct Frame<'m> {
    module: &'m naga::Module,
    function: &'m naga::Function,
    args: Vec<Value>,
    values: Vec<Option<Value>>,
    locals: Vec<Option<Value>>,
    depth: u32,
}

/// Evaluates `function` of `module` on `args`; `None` if the function uses
/// anything the evaluator does not cover.
pub fn evaluate(
    module: &naga::Module,
    function: Handle<naga::Function>,
    args: Vec<Value>,
) -> Option<Value> {
    call(module, function, args, 0)
}

fn call(
    module: &naga::Module,
    h: Handle<naga::Function>,
    args: Vec<Value>,
    depth: u32,
) -> Option<Value> {
    if depth > 16 {
        return None;
    }
    let function = &module.functions[h];
    let mut f = Frame {
        module,
        function,
        args,
        values: vec![None; function.expressions.len()],
        locals: vec![None; function.local_variables.len()],
        depth,
    };
    for (lh, lv) in function.local_variables.iter() {
        if let Some(init) = lv.init {
            let v = f.expr(init)?;
            f.locals[lh.index()] = Some(v);
        }
    }
    match f.block(&function.body)? {
        Flow::Return(v) => v,
        Flow::Next => None,
    }
}

enum Flow {
    Next,
    Return(Option<Value>),
}

impl Frame<'_> {
    fn block(&mut self, block: &naga::Block) -> Option<Flow> {
        for s in block.iter() {
            match s {
                Statement::Emit(range) => {
                    for h in range.clone() {
                        let v = self.expr(h)?;
                        self.values[h.index()] = Some(v);
                    }
                }
                Statement::Block(b) => {
                    if let Flow::Return(v) = self.block(b)? {
                        return Some(Flow::Return(v));
                    }
                }
                Statement::If {
                    condition,
                    accept,
                    reject,
                } => {
                    let Value::Bool(c) = self.expr(*condition)? else {
                        return None;
                    };
                    let taken = if c { accept } else { reject };
                    if let Flow::Return(v) = self.block(taken)? {
                        return Some(Flow::Return(v));
                    }
                }
                Statement::Store { pointer, value } => {
                    let Expression::LocalVariable(l) = self.function.expressions[*pointer] else {
                        return None;
                    };
                    let v = self.expr(*value)?;
                    self.locals[l.index()] = Some(v);
                }
                Statement::Call {
                    function,
                    arguments,
                    result,
                } => {
                    let args = arguments
                        .iter()
                        .map(|a| self.expr(*a))
                        .collect::<Option<Vec<_>>>()?;
                    let v = call(self.module, *function, args, self.depth + 1);
                    if let Some(r) = result {
                        self.values[r.index()] = Some(v?);
                    }
                }
                Statement::Return { value } => {
                    return Some(Flow::Return(match value {
                        Some(v) => Some(self.expr(*v)?),
                        None => None,
                    }));
                }
                _ => return None,
            }
        }
        Some(Flow::Next)
    }

    fn expr(&mut self, h: Handle<Expression>) -> Option<Value> {
        if let Some(v) = &self.values[h.index()] {
            return Some(v.clone());
        }
        let v = match &self.function.expressions[h] {
            Expression::Literal(l) => literal(l)?,
            Expression::FunctionArgument(i) => self.args.get(*i as usize)?.clone(),
            Expression::Constant(c) => global(self.module, self.module.constants[*c].init)?,
            Expression::ZeroValue(ty) => zero(self.module, *ty)?,
            Expression::Compose { components, .. } => {
                let mut out = Vec::new();
                for c in components {
                    out.extend(self.expr(*c)?.floats()?);
                }
                Value::Vec(out)
            }
            Expression::Splat { size, value } => {
                Value::Vec(vec![self.expr(*value)?.floats()?[0]; *size as usize])
            }
            Expression::AccessIndex { base, index } => {
                let b = self.expr(*base)?.floats()?;
                Value::F32(*b.get(*index as usize)?)
            }
            Expression::Swizzle {
                size,
                vector,
                pattern,
            } => {
                let b = self.expr(*vector)?.floats()?;
                Value::Vec(
                    pattern[..*size as usize]
                        .iter()
                        .map(|c| b[*c as usize])
                        .collect(),
                )
            }
            Expression::Load { pointer } => {
                let Expression::LocalVariable(l) = self.function.expressions[*pointer] else {
                    return None;
                };
                self.locals[l.index()].clone()?
            }
            Expression::CallResult(_) => return None, // filled by the Call statement
            Expression::Unary {
                op: naga::UnaryOperator::Negate,
                expr,
            } => {
                let v = self.expr(*expr)?;
                let vector = matches!(v, Value::Vec(_));
                Value::from_floats(v.floats()?.iter().map(|x| -x).collect(), vector)
            }
            Expression::Binary { op, left, right } => {
                binary(*op, self.expr(*left)?, self.expr(*right)?)?
            }
            Expression::Select {
                condition,
                accept,
                reject,
            } => {
                let Value::Bool(c) = self.expr(*condition)? else {
                    return None;
                };
                if c {
                    self.expr(*accept)?
                } else {
                    self.expr(*reject)?
                }
            }
            Expression::Math {
                fun,
                arg,
                arg1,
                arg2,
                ..
            } => {
                let a = self.expr(*arg)?;
                // An operand that is present must evaluate.
                let b = match arg1 {
                    Some(x) => Some(self.expr(*x)?),
                    None => None,
                };
                let c = match arg2 {
                    Some(x) => Some(self.expr(*x)?),
                    None => None,
                };
                math(*fun, a, b, c)?
            }
            _ => return None,
        };
        self.values[h.index()] = Some(v.clone());
        Some(v)
    }
}

fn literal(l: &naga::Literal) -> Option<Value> {
    Some(match l {
        naga::Literal::F32(x) => Value::F32(*x),
        naga::Literal::AbstractFloat(x) => Value::F32(*x as f32),
        naga::Literal::Bool(b) => Value::Bool(*b),
        naga::Literal::I32(x) => Value::I32(*x),
        naga::Literal::U32(x) => Value::U32(*x),
        naga::Literal::AbstractInt(x) => Value::I32(*x as i32),
        _ => return None,
    })
}

/// A module-scope constant's value (its init is a global expression).
fn global(module: &naga::Module, h: Handle<Expression>) -> Option<Value> {
    match &module.global_expressions[h] {
        Expression::Literal(l) => literal(l),
        Expression::Compose { components, .. } => {
            let mut out = Vec::new();
            for c in components {
                out.extend(global(module, *c)?.floats()?);
            }
            Some(Value::Vec(out))
        }
        Expression::Splat { size, value } => Some(Value::Vec(vec![
            global(module, *value)?
                .floats()?[0];
            *size as usize
        ])),
        Expression::ZeroValue(ty) => zero(module, *ty),
        _ => None,
    }
}

fn zero(module: &naga::Module, ty: Handle<naga::Type>) -> Option<Value> {
    match module.types[ty].inner {
        naga::TypeInner::Scalar(s) if s.kind == naga::ScalarKind::Float => Some(Value::F32(0.0)),
        naga::TypeInner::Vector { size, scalar } if scalar.kind == naga::ScalarKind::Float => {
            Some(Value::Vec(vec![0.0; size as usize]))
        }
        _ => None,
    }
}

/// Component-wise with scalar broadcast, as WGSL's float operators.
fn zip(a: &[f32], b: &[f32], f: impl Fn(f32, f32) -> f32) -> Option<Vec<f32>> {
    let n = a.len().max(b.len());
    if a.len() != n && a.len() != 1 || b.len() != n && b.len() != 1 {
        return None;
    }
    Some(
        (0..n)
            .map(|i| {
                f(
                    a[if a.len() == 1 { 0 } else { i }],
                    b[if b.len() == 1 { 0 } else { i }],
                )
            })
            .collect(),
    )
}

fn binary(op: BinaryOperator, a: Value, b: Value) -> Option<Value> {
    if let (Value::F32(x), Value::F32(y)) = (&a, &b) {
        let (x, y) = (*x, *y);
        return Some(match op {
            BinaryOperator::Add => Value::F32(x + y),
            BinaryOperator::Subtract => Value::F32(x - y),
            BinaryOperator::Multiply => Value::F32(x * y),
            BinaryOperator::Divide => Value::F32(x / y),
            BinaryOperator::Less => Value::Bool(x < y),
            BinaryOperator::LessEqual => Value::Bool(x <= y),
            BinaryOperator::Greater => Value::Bool(x > y),
            BinaryOperator::GreaterEqual => Value::Bool(x >= y),
            BinaryOperator::Equal => Value::Bool(x == y),
            BinaryOperator::NotEqual => Value::Bool(x != y),
            _ => return None,
        });
    }
    let vector = matches!(a, Value::Vec(_)) || matches!(b, Value::Vec(_));
    let (x, y) = (a.floats()?, b.floats()?);
    let f: fn(f32, f32) -> f32 = match op {
        BinaryOperator::Add => |p, q| p + q,
        BinaryOperator::Subtract => |p, q| p - q,
        BinaryOperator::Multiply => |p, q| p * q,
        BinaryOperator::Divide => |p, q| p / q,
        _ => return None,
    };
    Some(Value::from_floats(zip(&x, &y, f)?, vector))
}

fn math(fun: MathFunction, a: Value, b: Option<Value>, c: Option<Value>) -> Option<Value> {
    let vector = matches!(a, Value::Vec(_));
    let x = a.floats()?;
    let y = b.as_ref().and_then(Value::floats);
    let z = c.as_ref().and_then(Value::floats);
    let each = |f: fn(f32) -> f32| {
        Some(Value::from_floats(
            x.iter().map(|v| f(*v)).collect(),
            vector,
        ))
    };
    match fun {
        MathFunction::Abs => each(f32::abs),
        MathFunction::Sqrt => each(f32::sqrt),
        MathFunction::Floor => each(f32::floor),
        MathFunction::Ceil => each(f32::ceil),
        MathFunction::Exp => each(f32::exp),
        MathFunction::Log => each(f32::ln),
        MathFunction::Sin => each(f32::sin),
        MathFunction::Cos => each(f32::cos),
        MathFunction::Saturate => each(|v| v.clamp(0.0, 1.0)),
        MathFunction::InverseSqrt => each(|v| 1.0 / v.sqrt()),
        MathFunction::Max => Some(Value::from_floats(zip(&x, &y?, f32::max)?, vector)),
        MathFunction::Min => Some(Value::from_floats(zip(&x, &y?, f32::min)?, vector)),
        MathFunction::Pow => Some(Value::from_floats(zip(&x, &y?, f32::powf)?, vector)),
        MathFunction::Step => Some(Value::from_floats(
            zip(&x, &y?, |e, v| if v < e { 0.0 } else { 1.0 })?,
            vector,
        )),
        MathFunction::Clamp => {
            let lo = zip(&x, &y?, f32::max)?;
            Some(Value::from_floats(zip(&lo, &z?, f32::min)?, vector))
        }
        MathFunction::Mix => {
            let (y, t) = (y?, z?);
            let d = zip(&y, &x, |q, p| q - p)?;
            let td = zip(&d, &t, |dd, tt| dd * tt)?;
            Some(Value::from_floats(zip(&x, &td, |p, q| p + q)?, vector))
        }
        MathFunction::Dot => {
            let y = y?;
            (x.len() == y.len()).then(|| Value::F32(x.iter().zip(&y).map(|(p, q)| p * q).sum()))
        }
        MathFunction::Length => Some(Value::F32(x.iter().map(|v| v * v).sum::<f32>().sqrt())),
        MathFunction::Normalize => {
            let l = x.iter().map(|v| v * v).sum::<f32>().sqrt();
            Some(Value::Vec(x.iter().map(|v| v / l).collect()))
        }
        _ => None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn eval(src: &str, name: &str, args: Vec<Value>) -> Option<Value> {
        let m = naga::front::wgsl::parse_str(src).unwrap();
        let (h, _) = m
            .functions
            .iter()
            .find(|(_, f)| f.name.as_deref() == Some(name))
            .unwrap();
        evaluate(&m, h, args)
    }

    #[test]
    fn evaluates_the_gooch_terms_as_the_gpu_would() {
        let src = include_str!("../../../templates/shading/gooch.wgsl");
        let surface = Value::Vec(vec![0.8, 0.3, 0.2]);
        let cool = eval(src, "gooch_cool", vec![surface.clone()]).unwrap();
        assert_eq!(cool, Value::Vec(vec![0.2, 0.075, 0.6]));
        let zero = Value::Vec(vec![0.0; 3]);
        let unlit = eval(src, "gooch_unlit", vec![zero.clone(), zero.clone(), cool]).unwrap();
        assert_eq!(unlit, Value::Vec(vec![0.1, 0.0375, 0.3]));
        // clamp, dot, a call, a let: the highlight factor on the mirror direction.
        let n = Value::Vec(vec![0.0, 0.0, 1.0]);
        let s = eval(src, "gooch_highlight", vec![n.clone(), n.clone(), n]).unwrap();
        assert_eq!(s, Value::F32(1.0));
    }

    #[test]
    fn declines_what_it_does_not_cover() {
        let src = "fn f(x: f32) -> f32 { var s = 0.0; for (var i = 0; i < 3; i++) { s += x; } return s; }";
        assert_eq!(eval(src, "f", vec![Value::F32(1.0)]), None);
    }
}
