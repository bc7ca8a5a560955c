//! Values of the interpreter: WGSL's scalars, vectors, matrices, structs,
//! arrays, pointers into variables, and the handles of textures and
//! samplers.

use naga::{Handle, Module, ScalarKind, TypeInner};

/// A value. Floats are held in f64 whatever their WGSL type: in
/// [`Precision::F32`](crate::Precision) every result is rounded to f32.
#[derive(Clone, Debug, PartialEq)]
pub enum Value {
    F(f64),
    I(i32),
    U(u32),
    B(bool),
    /// Scalars.
    Vector(Vec<Value>),
    /// Columns, each a `Vector`.
    Matrix(Vec<Value>),
    /// Members in declaration order.
    Struct(Vec<Value>),
    Array(Vec<Value>),
    Pointer(Place),
    /// A texture or sampler global (handle class).
    Handle(Handle<naga::GlobalVariable>),
}

/// Where a pointer points: a variable and the indices into it.
#[derive(Clone, Debug, PartialEq)]
pub struct Place {
    pub root: Root,
    pub path: Vec<usize>,
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Root {
    /// A local of the call at this depth.
    Local(u32, Handle<naga::LocalVariable>),
    Global(Handle<naga::GlobalVariable>),
}

impl Value {
    /// A vec3 or vec4 of floats.
    pub fn floats(v: &[f64]) -> Self {
        if v.len() == 1 {
            Self::F(v[0])
        } else {
            Self::Vector(v.iter().map(|&x| Self::F(x)).collect())
        }
    }

    /// A matrix from its columns (each a slice of floats).
    pub fn matrix(columns: &[&[f64]]) -> Self {
        Self::Matrix(columns.iter().map(|c| Self::floats(c)).collect())
    }

    /// The float components of a float scalar or vector.
    pub fn as_floats(&self) -> Option<Vec<f64>> {
        match self {
            Self::F(x) => Some(vec![*x]),
            Self::Vector(v) => v
                .iter()
                .map(|c| match c {
                    Self::F(x) => Some(*x),
                    _ => None,
                })
                .collect(),
            _ => None,
        }
    }

    /// Every float inside, in order (for the non-finite watch).
    pub(crate) fn any_non_finite(&self) -> bool {
        match self {
            Self::F(x) => !x.is_finite(),
            Self::Vector(v) | Self::Matrix(v) | Self::Struct(v) | Self::Array(v) => {
                v.iter().any(Self::any_non_finite)
            }
            _ => false,
        }
    }

    /// The element `i` of a composite (a vector's component, a matrix's
    /// column, a struct's member, an array's element).
    pub fn element_at(&self, i: usize) -> Option<&Value> {
        self.element(i)
    }

    pub(crate) fn element(&self, i: usize) -> Option<&Value> {
        match self {
            Self::Vector(v) | Self::Matrix(v) | Self::Struct(v) | Self::Array(v) => v.get(i),
            _ => None,
        }
    }

    pub(crate) fn element_mut(&mut self, i: usize) -> Option<&mut Value> {
        match self {
            Self::Vector(v) | Self::Matrix(v) | Self::Struct(v) | Self::Array(v) => v.get_mut(i),
            _ => None,
        }
    }

    /// Every float rounded to f32 (an input as the GPU holds it).
    pub fn to_f32(&self) -> Self {
        match self {
            Self::F(x) => Self::F(*x as f32 as f64),
            Self::Vector(v) => Self::Vector(v.iter().map(Self::to_f32).collect()),
            Self::Matrix(v) => Self::Matrix(v.iter().map(Self::to_f32).collect()),
            Self::Struct(v) => Self::Struct(v.iter().map(Self::to_f32).collect()),
            Self::Array(v) => Self::Array(v.iter().map(Self::to_f32).collect()),
            other => other.clone(),
        }
    }
}

fn scalar_zero(kind: ScalarKind) -> Value {
    match kind {
        ScalarKind::Float | ScalarKind::AbstractFloat => Value::F(0.0),
        ScalarKind::Sint | ScalarKind::AbstractInt => Value::I(0),
        ScalarKind::Uint => Value::U(0),
        ScalarKind::Bool => Value::B(false),
    }
}

/// The zero value of type `ty` (WGSL's zero-initialisation); `None` for
/// a type without one (a runtime-sized array, a handle).
pub fn zero(module: &Module, ty: Handle<naga::Type>) -> Option<Value> {
    Some(match &module.types[ty].inner {
        TypeInner::Scalar(s) => scalar_zero(s.kind),
        TypeInner::Vector { size, scalar } => {
            Value::Vector(vec![scalar_zero(scalar.kind); *size as usize])
        }
        TypeInner::Matrix {
            columns,
            rows,
            scalar,
        } => Value::Matrix(vec![
            Value::Vector(vec![
                scalar_zero(scalar.kind);
                *rows as usize
            ]);
            *columns as usize
        ]),
        TypeInner::Struct { members, .. } => Value::Struct(
            members
                .iter()
                .map(|m| zero(module, m.ty))
                .collect::<Option<_>>()?,
        ),
        TypeInner::Array { base, size, .. } => {
            let n = match size {
                naga::ArraySize::Constant(n) => n.get() as usize,
                _ => return None,
            };
            Value::Array(vec![zero(module, *base)?; n])
        }
        _ => return None,
    })
}

/// A value of struct type `ty` whose members are given by name (`member`
/// returns `None` for a member left zero).
pub fn struct_by_name(
    module: &Module,
    ty: Handle<naga::Type>,
    mut member: impl FnMut(&str, Handle<naga::Type>) -> Option<Value>,
) -> Option<Value> {
    let TypeInner::Struct { members, .. } = &module.types[ty].inner else {
        return None;
    };
    Some(Value::Struct(
        members
            .iter()
            .map(|m| {
                m.name
                    .as_deref()
                    .and_then(|n| member(n, m.ty))
                    .or_else(|| zero(module, m.ty))
            })
            .collect::<Option<_>>()?,
    ))
}

/// A value of type `ty` from floats in order (scalar, vector, matrix by
/// columns), `None` where the type is not made of floats.
pub fn from_floats(module: &Module, ty: Handle<naga::Type>, v: &[f64]) -> Option<Value> {
    let get = |i: usize| Value::F(v.get(i).copied().unwrap_or(0.0));
    Some(match &module.types[ty].inner {
        TypeInner::Scalar(s) if s.kind == ScalarKind::Float => get(0),
        TypeInner::Vector { size, scalar } if scalar.kind == ScalarKind::Float => {
            Value::Vector((0..*size as usize).map(get).collect())
        }
        TypeInner::Matrix { columns, rows, .. } => {
            let r = *rows as usize;
            Value::Matrix(
                (0..*columns as usize)
                    .map(|c| Value::Vector((0..r).map(|k| get(c * r + k)).collect()))
                    .collect(),
            )
        }
        _ => return None,
    })
}
