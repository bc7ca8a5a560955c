use glaze_diag::{Diagnostic, Loc, ToDiagnostic};

/// Everything that can be wrong with a template file or `library.toml`.
#[derive(Debug, thiserror::Error)]
pub enum TemplateError {
    #[error("{message}")]
    Parse {
        loc: Loc,
        message: String,
        labels: Vec<(Loc, String)>,
        notes: Vec<String>,
    },
    #[error("`{name}` is defined twice")]
    Duplicate {
        name: String,
        loc: Loc,
        previous: Loc,
    },
    #[error("templates may not declare {what}")]
    Forbidden {
        what: &'static str,
        loc: Loc,
        help: &'static str,
    },
    #[error("{message}")]
    Manifest { loc: Loc, message: String },
    #[error("unknown {what} `{name}`")]
    Unknown {
        what: &'static str,
        name: String,
        loc: Loc,
        help: String,
    },
    #[error("`{name}` does not have the signature {role} needs")]
    Signature {
        name: String,
        role: String,
        loc: Loc,
        defined: Loc,
        expected: String,
        found: String,
    },
}

impl ToDiagnostic for TemplateError {
    fn to_diagnostic(&self) -> Diagnostic {
        let d = Diagnostic::error().with_message(self.to_string());
        match self {
            Self::Parse {
                loc, labels, notes, ..
            } => {
                let mut ls = vec![loc.primary("")];
                ls.extend(labels.iter().map(|(l, m)| l.secondary(m.clone())));
                if let Some(first) = ls.first_mut()
                    && let Some((_, m)) = labels.first()
                {
                    first.message = m.clone();
                    ls.remove(1);
                }
                d.with_labels(ls).with_notes(notes.clone())
            }
            Self::Duplicate { loc, previous, .. } => d
                .with_labels(vec![
                    loc.primary("defined again here"),
                    previous.secondary("first defined here"),
                ])
                .with_notes(vec![
                    "template names share one namespace: rename one of them".into(),
                ]),
            Self::Forbidden { loc, help, .. } => d
                .with_labels(vec![loc.primary("not allowed in a template")])
                .with_notes(vec![help.to_string()]),
            Self::Manifest { loc, .. } => d.with_labels(vec![loc.primary("")]),
            Self::Unknown { loc, help, .. } => d
                .with_labels(vec![loc.primary("not found in the template library")])
                .with_notes(vec![help.clone()]),
            Self::Signature {
                loc,
                defined,
                expected,
                found,
                ..
            } => d
                .with_labels(vec![
                    loc.primary("used here"),
                    defined.secondary("defined here"),
                ])
                .with_notes(vec![
                    format!("expected: {expected}"),
                    format!("   found: {found}"),
                ]),
        }
    }
}
