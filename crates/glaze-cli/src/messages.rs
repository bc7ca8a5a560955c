//! Where a command's errors and warnings go: rendered on stderr, or — for
//! `glaze build --message-format json` — as JSON lines on stdout, so a
//! build system reading the JSON sees every mistake, not only the
//! project's (a `--target`, `--lights` or scene error, an unwritable
//! output, a depfile path make cannot read back).

use std::fmt::Display;
use std::process::ExitCode;

use glaze_diag::{Diagnostic, Sources};
use serde_json::json;

/// How messages are written (`--message-format human|json`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum Messages {
    Human,
    Json,
}

/// One JSON message on its own line.
pub fn emit(v: serde_json::Value) {
    out!("{v}");
}

impl Messages {
    /// A mistake with no place in a file (a flag's value, an I/O error):
    /// the command fails with it. In JSON: an `error` with null location
    /// and then `build-finished` with `success: false`.
    pub fn error(self, message: impl Display) -> ExitCode {
        match self {
            Self::Human => eprintln!("error: {message}"),
            Self::Json => {
                unlocated("error", message);
                Self::finished_failure();
            }
        }
        ExitCode::FAILURE
    }

    /// Located errors: the command fails with them.
    pub fn diagnostics(self, sources: &Sources, diags: &[Diagnostic]) -> ExitCode {
        match self {
            Self::Human => sources.emit_stderr(diags),
            Self::Json => {
                located(sources, diags, "error");
                Self::finished_failure();
            }
        }
        ExitCode::FAILURE
    }

    /// A warning with no place in a file: the command goes on.
    pub fn warning(self, message: impl Display) {
        match self {
            Self::Human => eprintln!("warning: {message}"),
            Self::Json => unlocated("warning", message),
        }
    }

    /// Located warnings: the command goes on.
    pub fn warnings(self, sources: &Sources, diags: &[Diagnostic]) {
        match self {
            Self::Human => sources.emit_stderr(diags),
            Self::Json => located(sources, diags, "warning"),
        }
    }

    fn finished_failure() {
        emit(json!({"reason": "build-finished", "success": false}));
    }
}

/// A message with no place in a file, as a JSON line.
fn unlocated(reason: &str, message: impl Display) {
    let message = message.to_string();
    emit(json!({
        "reason": reason,
        "message": message,
        "file": null,
        "line": null,
        "column": null,
        "rendered": format!("{reason}: {message}\n"),
    }));
}

/// Diagnostics as JSON lines: message, where the first label points, and
/// the rendered text.
fn located(sources: &Sources, diags: &[Diagnostic], reason: &str) {
    for d in diags {
        let at = d.labels.first().map(|l| {
            let (line, column) = sources.line_col(l.file_id, l.range.start);
            (sources.name(l.file_id).to_string(), line, column)
        });
        emit(json!({
            "reason": reason,
            "message": d.message,
            "file": at.as_ref().map(|a| &a.0),
            "line": at.as_ref().map(|a| a.1),
            "column": at.as_ref().map(|a| a.2),
            "rendered": sources.render(std::slice::from_ref(d)),
        }));
    }
}
