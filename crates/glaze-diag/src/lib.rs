//! Source files, locations and codespan-style diagnostics shared by every
//! glaze stage.
//!
//! Every stage keeps its own `thiserror` enum; each enum turns itself into a
//! [`Diagnostic`] that points at the file, line and column the user wrote.
//! This crate only knows about text: it never reads files itself.
//!
//! ```
//! use glaze_diag::{Sources, Loc, Diagnostic, Label};
//! let mut sources = Sources::default();
//! let file = sources.add("materials/x.toml", "extends = \"goch\"\n");
//! let loc = Loc::new(file, 10..16);
//! let d = Diagnostic::error()
//!     .with_message("unknown material `goch`")
//!     .with_labels(vec![Label::primary(loc.file, loc.range.clone())]);
//! let text = sources.render(&[d]);
//! assert!(text.contains("materials/x.toml:1:11"));
//! ```

mod mistake;
mod view;

use std::ops::Range;

pub use codespan_reporting::diagnostic::{Diagnostic as CsDiagnostic, Label, Severity};
use codespan_reporting::files::SimpleFiles;
use codespan_reporting::term::{self, Config};
pub use mistake::Mistake;
pub use view::MAX_SHOWN_LINE;

/// Index of a file in [`Sources`].
pub type FileId = usize;

/// A codespan diagnostic over [`Sources`].
pub type Diagnostic = CsDiagnostic<FileId>;

/// A byte range in one source file.
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
pub struct Loc {
    pub file: FileId,
    pub range: Range<usize>,
}

impl Loc {
    pub fn new(file: FileId, range: Range<usize>) -> Self {
        Self { file, range }
    }

    /// A primary label at this location.
    pub fn primary(&self, message: impl std::fmt::Display) -> Label<FileId> {
        Label::primary(self.file, self.range.clone()).with_message(message)
    }

    /// A secondary label at this location.
    pub fn secondary(&self, message: impl std::fmt::Display) -> Label<FileId> {
        Label::secondary(self.file, self.range.clone()).with_message(message)
    }
}

/// The text of every file a run has read, so diagnostics can quote them.
#[derive(Clone, Default)]
pub struct Sources {
    files: SimpleFiles<String, String>,
    count: usize,
}

impl Sources {
    /// Adds a file; `name` is what diagnostics print (keep it the path the
    /// user typed, so that the location can be clicked).
    pub fn add(&mut self, name: impl Into<String>, text: impl Into<String>) -> FileId {
        self.count += 1;
        self.files.add(name.into(), text.into())
    }

    pub fn name(&self, file: FileId) -> &str {
        self.files
            .get(file)
            .map(|f| f.name().as_str())
            .unwrap_or("<unknown>")
    }

    pub fn text(&self, file: FileId) -> &str {
        self.files
            .get(file)
            .map(|f| f.source().as_str())
            .unwrap_or("")
    }

    pub fn len(&self) -> usize {
        self.count
    }

    pub fn is_empty(&self) -> bool {
        self.count == 0
    }

    /// 1-based line and column of a byte offset, as editors count them.
    pub fn line_col(&self, file: FileId, offset: usize) -> (usize, usize) {
        let text = self.text(file);
        let offset = offset.min(text.len());
        let before = &text[..offset];
        let line = before.matches('\n').count() + 1;
        let col = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
        (line, col)
    }

    /// Renders diagnostics as plain text (for files, tests, pipes and
    /// terminals alike: the output is the same everywhere). A line longer
    /// than `MAX_SHOWN_LINE` bytes is shown as a window around its labels.
    pub fn render(&self, diagnostics: &[Diagnostic]) -> String {
        let mut out = String::new();
        let config = Config::default();
        for d in diagnostics {
            let (view, shown) = view::View::new(&self.files, d);
            if term::emit_to_string(&mut out, &config, &view, &shown).is_err() {
                out.push_str(&d.message);
                out.push('\n');
            }
        }
        out
    }

    /// Writes diagnostics to stderr.
    pub fn emit_stderr(&self, diagnostics: &[Diagnostic]) {
        eprint!("{}", self.render(diagnostics));
    }
}

/// The candidate closest to `name`, when it is close enough to be a typo.
pub fn did_you_mean<'a, I>(name: &str, candidates: I) -> Option<&'a str>
where
    I: IntoIterator<Item = &'a str>,
{
    let mut best: Option<(f64, &'a str)> = None;
    for c in candidates {
        // Jaro–Winkler is O(|name| · |c|): a name far longer than the
        // candidate is no typo of it, and a fuzzer's megabyte-long name
        // must not cost seconds per candidate.
        if name.len() > 2 * c.len() + MAX_TYPO_EXTRA {
            continue;
        }
        let score = strsim::jaro_winkler(name, c);
        if score > 0.8 && best.is_none_or(|(s, _)| score > s) {
            best = Some((score, c));
        }
    }
    best.map(|(_, c)| c)
}

/// How many bytes longer than twice a candidate a name may be and still
/// be compared with it as a possible typo.
pub const MAX_TYPO_EXTRA: usize = 16;

/// "did you mean `x`?" help for a diagnostic, or the list of valid names.
pub fn suggestion<'a, I>(name: &str, candidates: I) -> String
where
    I: IntoIterator<Item = &'a str>,
{
    let all: Vec<&str> = candidates.into_iter().collect();
    match did_you_mean(name, all.iter().copied()) {
        Some(c) => format!("did you mean `{c}`?"),
        None if all.is_empty() => "there are none".to_string(),
        None => {
            let mut sorted = all;
            sorted.sort_unstable();
            let list: Vec<String> = sorted.iter().map(|c| format!("`{c}`")).collect();
            format!("expected one of {}", list.join(", "))
        }
    }
}

/// Something that can be shown to the user as a located diagnostic.
pub trait ToDiagnostic {
    fn to_diagnostic(&self) -> Diagnostic;
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_name_far_longer_than_every_candidate_is_no_typo_of_one() {
        // Regression: a fuzzed `--lights` of a 100,000-byte name took
        // seconds in did-you-mean against the library's 163
        // configurations.
        let long = format!("point{}", "x".repeat(100_000));
        assert_eq!(did_you_mean(&long, ["point", "spot"]), None);
        assert_eq!(
            suggestion(&long, ["point", "spot"]),
            "expected one of `point`, `spot`"
        );
        // Near the bound a longer name is still compared.
        assert_eq!(did_you_mean("points", ["point"]), Some("point"));
    }

    #[test]
    fn did_you_mean_finds_typo_and_rejects_strangers() {
        let names = ["gooch", "lambert", "gooch-classic"];
        assert_eq!(did_you_mean("goch", names), Some("gooch"));
        assert_eq!(did_you_mean("lamber", names), Some("lambert"));
        assert_eq!(did_you_mean("zzz", names), None);
    }

    #[test]
    fn line_col_counts_from_one() {
        let mut s = Sources::default();
        let f = s.add("a", "ab\ncd");
        assert_eq!(s.line_col(f, 0), (1, 1));
        assert_eq!(s.line_col(f, 4), (2, 2));
    }
}
