//! The material graph's types: the values a port can receive (builtins,
//! parameters, nodes, literals), the nodes after binding, and the checked
//! graph every variant of a material is generated from.

use std::collections::BTreeMap;

use glaze_diag::Loc;
use glaze_material::Material;
use glaze_template::{Library, TypeRef};
use petgraph::graph::{DiGraph, NodeIndex};

/// Values every shader has; `l` and `c_light` exist only per light.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Builtin {
    /// Unit surface normal, world space.
    N,
    /// Unit vector from the shaded point towards the eye.
    V,
    /// World-space position of the shaded point.
    P,
    /// Unit vector towards the current light.
    L,
    /// The current light's colour after its falloff.
    CLight,
    /// Texture coordinates (TEXCOORD_0; glTF's convention: origin top-left,
    /// v down).
    Uv,
    /// Unit tangent, world space, orthogonal to `n`; w is the handedness
    /// sign (glTF's TANGENT).
    Tangent,
    /// `cross(n, tangent.xyz) * tangent.w`.
    Bitangent,
}

impl Builtin {
    pub const ALL: [Builtin; 8] = [
        Self::N,
        Self::V,
        Self::P,
        Self::L,
        Self::CLight,
        Self::Uv,
        Self::Tangent,
        Self::Bitangent,
    ];

    pub fn name(self) -> &'static str {
        match self {
            Self::N => "n",
            Self::V => "v",
            Self::P => "p",
            Self::L => "l",
            Self::CLight => "c_light",
            Self::Uv => "uv",
            Self::Tangent => "tangent",
            Self::Bitangent => "bitangent",
        }
    }

    /// The type a port bound to it has.
    pub fn ty(self) -> TypeRef {
        match self {
            Self::Uv => TypeRef::VecF(2),
            Self::Tangent => TypeRef::VecF(4),
            _ => TypeRef::VecF(3),
        }
    }

    pub fn parse(s: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|b| b.name() == s)
    }

    pub fn per_light(self) -> bool {
        matches!(self, Self::L | Self::CLight)
    }
}

/// The value a port receives.
#[derive(Clone, Debug, PartialEq)]
pub enum Arg {
    Builtin(Builtin),
    Param(String),
    /// A texture parameter's texture.
    Texture(String),
    /// A texture parameter's sampler.
    Sampler(String),
    Node(String),
    /// A literal already spelled as WGSL of the port's type.
    Literal(String),
}

/// What a node computes.
#[derive(Clone, Debug)]
pub enum Op {
    /// A call of a template function (for interface slots: the chosen
    /// implementation, or the interface's default body).
    Call { func: String },
    /// The sum over the variant's lights of node `term`.
    SumLights { term: String },
}

/// One material node after binding and type checking.
#[derive(Clone, Debug)]
pub struct GraphNode {
    pub name: String,
    pub loc: Loc,
    pub op: Op,
    /// In the function's parameter order.
    pub args: Vec<(String, Arg)>,
    pub ty: TypeRef,
    /// Depends on `l` or `c_light`: evaluated once per light, inside a sum.
    pub per_light: bool,
    pub when: Option<glaze_material::Condition>,
    pub otherwise: Option<Arg>,
    pub index: NodeIndex,
}

/// A vertex of the petgraph graph. Edges run from a source to the node
/// that consumes it.
#[derive(Clone, Debug, PartialEq)]
pub enum Vertex {
    Builtin(Builtin),
    Param(String),
    Node(String),
}

/// A material's checked node graph, shared by all its variants.
#[derive(Debug)]
pub struct MaterialGraph<'a> {
    pub material: &'a Material,
    pub library: &'a Library,
    pub graph: DiGraph<Vertex, ()>,
    pub nodes: BTreeMap<String, GraphNode>,
    pub output: String,
    /// The material's alpha (an f32 parameter or node), if it has one.
    pub alpha: Option<Arg>,
    /// Light kinds (indices into `library.lights`) the material accepts.
    pub light_kinds: Vec<usize>,
    /// Every node's frequency of evaluation (`rates()`).
    pub(crate) rates: BTreeMap<String, crate::Rate>,
}

/// Spells literal numbers as WGSL of type `ty`.
pub fn literal_wgsl(values: &[f64], ty: &TypeRef) -> Option<String> {
    let f = |x: f64| {
        let s = format!("{:?}", x as f32);
        if s.contains('.') || s.contains('e') {
            s
        } else {
            format!("{s}.0")
        }
    };
    match (ty, values) {
        (TypeRef::F32, [x]) => Some(f(*x)),
        (TypeRef::VecF(n), vs) if vs.len() == *n as usize => {
            let parts: Vec<String> = vs.iter().map(|x| f(*x)).collect();
            Some(format!("{ty}({})", parts.join(", ")))
        }
        _ => None,
    }
}

impl MaterialGraph<'_> {
    /// Whether any node sums over lights: a material without one has no
    /// light bindings, and light counts do not change its code.
    pub fn uses_lights(&self) -> bool {
        self.nodes
            .values()
            .any(|n| matches!(n.op, Op::SumLights { .. }))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn literals_are_spelled_as_f32_wgsl_of_the_port_type() {
        assert_eq!(literal_wgsl(&[2.0], &TypeRef::F32).as_deref(), Some("2.0"));
        assert_eq!(
            literal_wgsl(&[1e-10], &TypeRef::F32).as_deref(),
            Some("1e-10")
        );
        assert_eq!(
            literal_wgsl(&[0.5, -1.0, 3.0], &TypeRef::VecF(3)).as_deref(),
            Some("vec3<f32>(0.5, -1.0, 3.0)")
        );
        assert_eq!(literal_wgsl(&[0.5, 1.0], &TypeRef::VecF(3)), None);
        assert_eq!(literal_wgsl(&[1.0], &TypeRef::Bool), None);
    }
}
