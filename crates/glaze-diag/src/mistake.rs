//! The mistakes every stage reports alike — TOML that does not parse, an
//! unknown name (with the nearest), a name declared twice, a value that is
//! not allowed — each at the place the user wrote it, rendered one way.
//! A stage's own error enum holds these beside the kinds only it has.

use crate::{Diagnostic, Loc, ToDiagnostic};

#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Mistake {
    /// TOML that does not parse, or does not have the shape expected.
    Toml { loc: Loc, message: String },
    /// A name the project does not have; `help` names the nearest.
    Unknown {
        what: &'static str,
        name: String,
        loc: Loc,
        help: String,
    },
    /// A name declared a second time, and where it was first.
    Duplicate {
        what: &'static str,
        name: String,
        loc: Loc,
        previous: Loc,
    },
    /// A value that is not allowed there, with what to do instead.
    Invalid {
        loc: Loc,
        message: String,
        help: Option<String>,
    },
}

impl std::fmt::Display for Mistake {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::Toml { message, .. } | Self::Invalid { message, .. } => f.write_str(message),
            Self::Unknown { what, name, .. } => write!(f, "unknown {what} `{name}`"),
            Self::Duplicate { what, name, .. } => write!(f, "{what} `{name}` is declared twice"),
        }
    }
}

impl std::error::Error for Mistake {}

impl Mistake {
    /// Where the mistake is.
    pub fn loc(&self) -> &Loc {
        match self {
            Self::Toml { loc, .. }
            | Self::Unknown { loc, .. }
            | Self::Duplicate { loc, .. }
            | Self::Invalid { loc, .. } => loc,
        }
    }
}

impl ToDiagnostic for Mistake {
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
            Self::Invalid { loc, help, .. } => d
                .with_labels(vec![loc.primary("")])
                .with_notes(help.iter().cloned().collect()),
        }
    }
}
