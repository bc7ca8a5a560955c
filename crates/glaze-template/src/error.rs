use glaze_diag::{Diagnostic, Loc, ToDiagnostic};

/// Everything that can be wrong with a template file or `library.toml`.
#[derive(Clone, Debug, thiserror::Error)]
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
    #[error("{what} nest {depth} deep here; glaze accepts at most {limit}")]
    TooDeep {
        loc: Loc,
        what: &'static str,
        depth: usize,
        limit: usize,
    },
    #[error("`{name}` cannot be declared by a template")]
    Reserved { name: String, loc: Loc, why: String },
    #[error("`{name}` uses {what}, which no render stage has")]
    StageBuiltin {
        what: &'static str,
        name: String,
        loc: Loc,
    },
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
            Self::TooDeep { loc, .. } => d
                .with_labels(vec![loc.primary("here")])
                .with_notes(vec![
                    "naga parses and lowers nesting recursively; split the expression into `let`s or the blocks into functions".into(),
                ]),
            Self::Reserved { loc, why, .. } => d
                .with_labels(vec![loc.primary("declared here")])
                .with_notes(vec![why.clone(), "rename the declaration".into()]),
            Self::StageBuiltin { loc, .. } => d
                .with_labels(vec![loc.primary("this function")])
                .with_notes(vec![
                    "a node runs in the fragment or vertex stage, or in glaze's hoist compute shader on its own; barriers and workgroup memory have no meaning there".into(),
                ]),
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
