use glaze_diag::{Diagnostic, Loc, ToDiagnostic};

/// Everything that can be wrong with a material file on its own or with
/// its `extends` chain. Cross-checks against templates live in glaze-graph.
#[derive(Debug, thiserror::Error)]
pub enum MaterialError {
    #[error("{message}")]
    Toml { loc: Loc, message: String },
    #[error("unknown {what} `{name}`")]
    Unknown {
        what: &'static str,
        name: String,
        loc: Loc,
        help: String,
    },
    #[error("{what} `{name}` is declared twice")]
    Duplicate {
        what: &'static str,
        name: String,
        loc: Loc,
        previous: Loc,
    },
    #[error("wrong type: expected {expected}, found {found}")]
    Type {
        loc: Loc,
        expected: String,
        found: String,
    },
    #[error("`extends` forms a cycle: {chain}")]
    ExtendsCycle { loc: Loc, chain: String },
    #[error("{message}")]
    Invalid {
        loc: Loc,
        message: String,
        help: Option<String>,
    },
}

impl ToDiagnostic for MaterialError {
    fn to_diagnostic(&self) -> Diagnostic {
        let d = Diagnostic::error().with_message(self.to_string());
        match self {
            Self::Toml { loc, .. } => d.with_labels(vec![loc.primary("")]),
            Self::Unknown { loc, help, .. } => d
                .with_labels(vec![loc.primary("not found")])
                .with_notes(vec![help.clone()]),
            Self::Duplicate { loc, previous, .. } => d.with_labels(vec![
                loc.primary("declared again here"),
                previous.secondary("first declared here"),
            ]),
            Self::Type { loc, expected, .. } => {
                d.with_labels(vec![loc.primary(format!("expected {expected}"))])
            }
            Self::ExtendsCycle { loc, .. } => d.with_labels(vec![loc.primary("extended here")]),
            Self::Invalid { loc, help, .. } => d
                .with_labels(vec![loc.primary("")])
                .with_notes(help.iter().cloned().collect()),
        }
    }
}
