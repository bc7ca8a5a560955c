//! What a diagnostic shows of a file: every line as written, except that
//! a very long line (a 50 MB array on one line) is cut to a window around
//! the labels on it, marked with `…`. Line and column numbers stay those
//! of the file the user wrote.

use std::collections::BTreeMap;
use std::ops::Range;

use codespan_reporting::files::{Error, Files, SimpleFiles};

use crate::{Diagnostic, FileId};

/// Lines longer than this are shown as a window.
pub const MAX_SHOWN_LINE: usize = 240;
/// How much of a long line is shown before the first label on it.
const BEFORE: usize = 60;
const MARK: &str = "…";

/// A kept piece of a shortened file: where it starts in the shown text
/// and in the original, and its length.
#[derive(Clone, Copy, Debug)]
struct Piece {
    shown: usize,
    orig: usize,
    len: usize,
}

struct Short {
    text: String,
    line_starts: Vec<usize>,
    pieces: Vec<Piece>,
    orig_line_starts: Vec<usize>,
}

impl Short {
    /// Original offset → shown offset (a cut-out offset maps to its mark).
    fn to_shown(&self, orig: usize) -> usize {
        let i = self.pieces.partition_point(|p| p.orig <= orig);
        let p = self.pieces[i.saturating_sub(1)];
        if orig < p.orig + p.len || i == self.pieces.len() && orig == p.orig + p.len {
            p.shown + (orig - p.orig)
        } else {
            // In a cut after piece p: its mark follows the piece.
            p.shown + p.len
        }
    }

    /// Shown offset → original offset.
    fn to_orig(&self, shown: usize) -> usize {
        let i = self.pieces.partition_point(|p| p.shown <= shown);
        let p = self.pieces[i.saturating_sub(1)];
        if shown <= p.shown + p.len {
            p.orig + (shown - p.shown)
        } else {
            // Inside a mark: the first byte cut.
            p.orig + p.len
        }
    }
}

fn floor_char(s: &str, mut i: usize) -> usize {
    while i > 0 && !s.is_char_boundary(i) {
        i -= 1;
    }
    i
}

fn shorten(text: &str, labelled: &[Range<usize>]) -> Option<Short> {
    let starts: Vec<usize> = codespan_reporting::files::line_starts(text).collect();
    let mut pieces = Vec::new();
    let mut shown = String::new();
    let mut from = 0usize;
    let mut changed = false;
    for (li, &ls) in starts.iter().enumerate() {
        let le = starts
            .get(li + 1)
            .map_or(text.len(), |n| n.saturating_sub(1));
        if le - ls <= MAX_SHOWN_LINE {
            continue;
        }
        // A window around the labels that start on this line (or its start).
        let first = labelled
            .iter()
            .map(|r| r.start)
            .filter(|s| (ls..=le).contains(s))
            .min()
            .unwrap_or(ls);
        let w0 = floor_char(text, first.saturating_sub(BEFORE).max(ls));
        let w1 = floor_char(text, (w0 + MAX_SHOWN_LINE).min(le));
        // Keep [from, w0), cut [w0', ...) etc.
        if w0 > ls {
            pieces.push(Piece {
                shown: shown.len(),
                orig: from,
                len: ls - from,
            });
            shown.push_str(&text[from..ls]);
            shown.push_str(MARK);
            from = w0;
        }
        pieces.push(Piece {
            shown: shown.len(),
            orig: from,
            len: w1 - from,
        });
        shown.push_str(&text[from..w1]);
        if w1 < le {
            shown.push_str(MARK);
        }
        from = le;
        changed = true;
    }
    if !changed {
        return None;
    }
    pieces.push(Piece {
        shown: shown.len(),
        orig: from,
        len: text.len() - from,
    });
    shown.push_str(&text[from..]);
    Some(Short {
        line_starts: codespan_reporting::files::line_starts(&shown).collect(),
        text: shown,
        pieces,
        orig_line_starts: starts,
    })
}

/// The files of one diagnostic as it is shown, and the diagnostic with
/// its labels moved into the shortened text.
pub(crate) struct View<'a> {
    files: &'a SimpleFiles<String, String>,
    short: BTreeMap<FileId, Short>,
}

impl<'a> View<'a> {
    pub fn new(files: &'a SimpleFiles<String, String>, d: &Diagnostic) -> (Self, Diagnostic) {
        let mut by_file: BTreeMap<FileId, Vec<Range<usize>>> = BTreeMap::new();
        for l in &d.labels {
            by_file.entry(l.file_id).or_default().push(l.range.clone());
        }
        let mut short = BTreeMap::new();
        for (file, ranges) in by_file {
            if let Ok(f) = files.get(file)
                && let Some(s) = shorten(f.source(), &ranges)
            {
                short.insert(file, s);
            }
        }
        let mut d = d.clone();
        for l in &mut d.labels {
            if let Some(s) = short.get(&l.file_id) {
                let a = s.to_shown(l.range.start);
                let b = s.to_shown(l.range.end).max(a);
                l.range = a..b;
            }
        }
        (Self { files, short }, d)
    }
}

impl<'a> Files<'a> for View<'a> {
    type FileId = FileId;
    type Name = &'a str;
    type Source = &'a str;

    fn name(&'a self, id: FileId) -> Result<&'a str, Error> {
        Ok(self.files.get(id)?.name().as_str())
    }

    fn source(&'a self, id: FileId) -> Result<&'a str, Error> {
        match self.short.get(&id) {
            Some(s) => Ok(&s.text),
            None => Ok(self.files.get(id)?.source().as_str()),
        }
    }

    fn line_index(&'a self, id: FileId, byte_index: usize) -> Result<usize, Error> {
        match self.short.get(&id) {
            Some(s) => Ok(s
                .line_starts
                .binary_search(&byte_index)
                .unwrap_or_else(|next| next - 1)),
            None => self.files.line_index(id, byte_index),
        }
    }

    fn line_range(&'a self, id: FileId, line_index: usize) -> Result<Range<usize>, Error> {
        match self.short.get(&id) {
            Some(s) => {
                let start = *s.line_starts.get(line_index).ok_or(Error::LineTooLarge {
                    given: line_index,
                    max: s.line_starts.len() - 1,
                })?;
                let end = s
                    .line_starts
                    .get(line_index + 1)
                    .copied()
                    .unwrap_or(s.text.len());
                Ok(start..end)
            }
            None => self.files.line_range(id, line_index),
        }
    }

    /// The column the user's editor shows: counted in the original line.
    fn column_number(
        &'a self,
        id: FileId,
        line_index: usize,
        byte_index: usize,
    ) -> Result<usize, Error> {
        match self.short.get(&id) {
            Some(s) => {
                let orig = self.files.get(id)?.source();
                let at = s.to_orig(byte_index).min(orig.len());
                let ls = s
                    .orig_line_starts
                    .get(line_index)
                    .copied()
                    .unwrap_or(0)
                    .min(at);
                Ok(orig[ls..floor_char(orig, at)].chars().count() + 1)
            }
            None => self.files.column_number(id, line_index, byte_index),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn long_lines_are_cut_around_the_label_and_columns_stay_true() {
        let mut files = SimpleFiles::new();
        let long = format!("a = [{}]\nb = 1\n", "1, ".repeat(100_000));
        let at = long.find("]").unwrap();
        let id = files.add("big.toml".to_string(), long.clone());
        let d = Diagnostic::error().with_message("bad").with_labels(vec![
            codespan_reporting::diagnostic::Label::primary(id, at..at + 1),
        ]);
        let mut out = String::new();
        let (view, d) = View::new(&files, &d);
        codespan_reporting::term::emit_to_string(&mut out, &Default::default(), &view, &d).unwrap();
        assert!(out.len() < 2000, "{} bytes of diagnostic", out.len());
        assert!(out.contains(&format!("big.toml:1:{}", at + 1)), "{out}");
        assert!(out.contains('…'));
    }
}
