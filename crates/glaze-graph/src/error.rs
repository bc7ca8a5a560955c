use glaze_diag::{Diagnostic, Loc, ToDiagnostic};

/// A material that does not fit the template library: unknown functions
/// or sources, ports left unwired, types that do not match, cycles.
#[derive(Debug, thiserror::Error)]
pub enum GraphError {
    /// An unknown name (with the nearest): as every stage reports it.
    #[error(transparent)]
    Common(#[from] glaze_diag::Mistake),
    #[error("port `{port}` of `{func}` is not wired")]
    Unwired {
        port: String,
        func: String,
        ty: String,
        loc: Loc,
        port_loc: Loc,
        help: String,
    },
    #[error(
        "type mismatch at port `{port}`: `{func}` takes {expected}, but {source_desc} is {found}"
    )]
    Type {
        port: String,
        func: String,
        expected: String,
        found: String,
        source_desc: String,
        loc: Loc,
        port_loc: Option<Loc>,
    },
    #[error("`{implementation}` does not implement interface `{interface}`")]
    Signature {
        implementation: String,
        interface: String,
        expected: String,
        found: String,
        loc: Loc,
        defined: Loc,
    },
    #[error("node `{node}` depends on itself")]
    Cycle { node: String, loc: Loc },
    #[error("{message}")]
    Invalid {
        message: String,
        loc: Loc,
        label: String,
        help: Option<String>,
        related: Option<(Loc, String)>,
    },
}

impl ToDiagnostic for GraphError {
    fn to_diagnostic(&self) -> Diagnostic {
        let d = Diagnostic::error().with_message(self.to_string());
        match self {
            Self::Common(m) => m.to_diagnostic(),
            Self::Unwired {
                loc,
                port_loc,
                ty,
                help,
                ..
            } => d
                .with_labels(vec![
                    loc.primary("in this node"),
                    port_loc.secondary(format!("port declared here, of type {ty}")),
                ])
                .with_notes(vec![help.clone()]),
            Self::Type { loc, port_loc, expected, .. } => {
                let mut labels = vec![loc.primary(format!("expected {expected}"))];
                if let Some(p) = port_loc {
                    labels.push(p.secondary("port declared here"));
                }
                d.with_labels(labels)
            }
            Self::Signature {
                loc,
                defined,
                expected,
                found,
                ..
            } => d
                .with_labels(vec![
                    loc.primary("chosen here"),
                    defined.secondary("defined here"),
                ])
                .with_notes(vec![
                    format!("expected: {expected}"),
                    format!("   found: {found}"),
                    "an implementation starts with the interface's parameters (same names and types) and returns the same type; further parameters are wired by name".into(),
                ]),
            Self::Cycle { loc, .. } => d.with_labels(vec![loc.primary("part of a cycle")]),
            Self::Invalid {
                loc,
                label,
                help,
                related,
                ..
            } => {
                let mut labels = vec![loc.primary(label)];
                if let Some((l, m)) = related {
                    labels.push(l.secondary(m));
                }
                d.with_labels(labels).with_notes(help.iter().cloned().collect())
            }
        }
    }
}
