use glaze_diag::{Diagnostic, Loc, ToDiagnostic};

/// A scene file that cannot be drawn as written.
#[derive(Debug, thiserror::Error)]
pub enum SceneError {
    #[error("{message}")]
    Toml { loc: Loc, message: String },
    #[error("unknown {what} `{name}`")]
    Unknown {
        what: &'static str,
        name: String,
        loc: Loc,
        help: String,
    },
    #[error("{message}")]
    Invalid {
        loc: Loc,
        message: String,
        help: Option<String>,
    },
}

impl ToDiagnostic for SceneError {
    fn to_diagnostic(&self) -> Diagnostic {
        let d = Diagnostic::error().with_message(self.to_string());
        match self {
            Self::Toml { loc, .. } => d.with_labels(vec![loc.primary("")]),
            Self::Unknown { loc, help, .. } => d
                .with_labels(vec![loc.primary("not found")])
                .with_notes(vec![help.clone()]),
            Self::Invalid { loc, help, .. } => d
                .with_labels(vec![loc.primary("")])
                .with_notes(help.iter().cloned().collect()),
        }
    }
}
