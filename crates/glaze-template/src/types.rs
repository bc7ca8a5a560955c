//! The value types that flow along graph edges, read off naga's types.

use std::fmt;

/// A type a graph port can carry. Only plain values: resources and pointers
/// never travel between nodes.
#[derive(Clone, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum TypeRef {
    F32,
    I32,
    U32,
    Bool,
    /// `vecN<f32>`, N in 2..=4.
    VecF(u8),
    /// A named struct declared in a template.
    Struct(String),
    /// `texture_2d<f32>`: a port bound to a texture parameter.
    Texture2d,
    /// `sampler`: a port bound to a texture parameter's sampler.
    Sampler,
    /// Anything else, kept as WGSL text for messages.
    Other(String),
}

impl TypeRef {
    pub fn from_naga(module: &naga::Module, ty: naga::Handle<naga::Type>) -> Self {
        use naga::{ScalarKind, TypeInner};
        let t = &module.types[ty];
        match &t.inner {
            TypeInner::Scalar(s) => match (s.kind, s.width) {
                (ScalarKind::Float, 4) => Self::F32,
                (ScalarKind::Sint, 4) => Self::I32,
                (ScalarKind::Uint, 4) => Self::U32,
                (ScalarKind::Bool, _) => Self::Bool,
                _ => Self::Other(format!("{s:?}")),
            },
            TypeInner::Vector { size, scalar }
                if scalar.kind == ScalarKind::Float && scalar.width == 4 =>
            {
                Self::VecF(*size as u8)
            }
            TypeInner::Image {
                dim: naga::ImageDimension::D2,
                arrayed: false,
                class:
                    naga::ImageClass::Sampled {
                        kind: ScalarKind::Float,
                        multi: false,
                    },
            } => Self::Texture2d,
            TypeInner::Sampler { comparison: false } => Self::Sampler,
            TypeInner::Struct { .. } => {
                Self::Struct(t.name.clone().unwrap_or_else(|| "<anonymous>".into()))
            }
            other => Self::Other(format!("{other:?}")),
        }
    }

    /// Number of f32 components, for value types made of floats.
    pub fn float_components(&self) -> Option<usize> {
        match self {
            Self::F32 => Some(1),
            Self::VecF(n) => Some(*n as usize),
            _ => None,
        }
    }

    /// True for types that may travel along a graph edge.
    pub fn is_value(&self) -> bool {
        matches!(
            self,
            Self::F32 | Self::I32 | Self::U32 | Self::Bool | Self::VecF(_)
        )
    }

    /// A texture or a sampler: a port bound to a texture parameter, never
    /// a value on an edge.
    pub fn is_resource(&self) -> bool {
        matches!(self, Self::Texture2d | Self::Sampler)
    }

    /// The WGSL spelling.
    pub fn wgsl(&self) -> String {
        self.to_string()
    }

    /// A WGSL expression of this type whose value is zero (or false).
    /// The zero value, spelled out. Vectors are a splat of `0.0` rather
    /// than the zero-value constructor `vec3<f32>()`: naga 30's SPIR-V
    /// backend writes `vec4(vec3<f32>(), 1.0)` as an invalid constant
    /// composite, which lavapipe then fails to build a pipeline from
    /// (regression test: `a_constant_black_output_builds_on_every_backend`).
    pub fn zero(&self) -> String {
        match self {
            Self::Bool => "false".into(),
            Self::F32 => "0.0".into(),
            Self::VecF(n) => format!("vec{n}<f32>(0.0)"),
            Self::Struct(name) => format!("{name}()"),
            other => format!("{}()", other.wgsl()),
        }
    }
}

impl fmt::Display for TypeRef {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::F32 => f.write_str("f32"),
            Self::I32 => f.write_str("i32"),
            Self::U32 => f.write_str("u32"),
            Self::Bool => f.write_str("bool"),
            Self::VecF(n) => write!(f, "vec{n}<f32>"),
            Self::Struct(name) => f.write_str(name),
            Self::Texture2d => f.write_str("texture_2d<f32>"),
            Self::Sampler => f.write_str("sampler"),
            Self::Other(s) => f.write_str(s),
        }
    }
}
