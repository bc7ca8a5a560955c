use glaze_diag::{Diagnostic, Loc, Mistake, ToDiagnostic};

/// Everything that can be wrong with a material file on its own or with
/// its `extends` chain. Cross-checks against templates live in glaze-graph.
#[derive(Debug, thiserror::Error)]
pub enum MaterialError {
    /// TOML, unknown names, duplicates, invalid values: as every stage.
    #[error(transparent)]
    Common(#[from] Mistake),
    #[error("wrong type: expected {expected}, found {found}")]
    Type {
        loc: Loc,
        expected: String,
        found: String,
    },
    #[error("`extends` forms a cycle: {chain}")]
    ExtendsCycle { loc: Loc, chain: String },
}

impl ToDiagnostic for MaterialError {
    fn to_diagnostic(&self) -> Diagnostic {
        let d = Diagnostic::error().with_message(self.to_string());
        match self {
            Self::Common(m) => m.to_diagnostic(),
            Self::Type { loc, expected, .. } => {
                d.with_labels(vec![loc.primary(format!("expected {expected}"))])
            }
            Self::ExtendsCycle { loc, .. } => d.with_labels(vec![loc.primary("extended here")]),
        }
    }
}
