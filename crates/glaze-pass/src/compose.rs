//! A pass's module, composed of whole shader files (`src/wgsl/*.wgsl`,
//! embedded in the binary): the texel type of the frame it reads, the
//! full-screen triangle, the declarations a family of passes shares and
//! the pass's own file — and, for the encode pass, one function written
//! from the library's structure. Every part keeps its byte range, so a
//! parse or validation error names the file, line and column it is in.

use std::ops::Range;

use crate::Source;

/// One of glaze-pass's shader files.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Part {
    pub file: &'static str,
    pub text: &'static str,
}

macro_rules! part {
    ($name:literal) => {
        $crate::compose::Part {
            file: concat!($name, ".wgsl"),
            text: include_str!(concat!("wgsl/", $name, ".wgsl")),
        }
    };
}
pub(crate) use part;

/// The texel type of a frame's texture (`GlazeTexel`) and its
/// conversions to and from f32 colours.
pub(crate) fn texel(source: Source) -> Part {
    match source {
        Source::Float => part!("texel_float"),
        Source::Bits => part!("texel_bits"),
    }
}

/// A composed pass: its WGSL, and where each part lies in it.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct PassCode {
    pub wgsl: String,
    /// The `[output]` fields the pass reads, in the order of
    /// `glaze_encode.params` (x, y, z, w).
    pub params: Vec<String>,
    /// Write into an sRGB target (the hardware encodes).
    pub srgb_target: bool,
    /// `(file, byte range)` of each part; text glaze wrote from structure
    /// is named after what wrote it.
    pub parts: Vec<(String, Range<usize>)>,
}

impl PassCode {
    /// Whole files in order, then `generated` text (named) if any.
    pub(crate) fn compose(files: &[Part], generated: &[(&str, String)]) -> Self {
        let mut wgsl = String::new();
        let mut parts = Vec::new();
        let mut add = |name: &str, text: &str| {
            if !wgsl.is_empty() {
                wgsl.push('\n');
            }
            let start = wgsl.len();
            wgsl.push_str(text);
            if !text.ends_with('\n') {
                wgsl.push('\n');
            }
            parts.push((name.to_string(), start..wgsl.len()));
        };
        for (name, text) in generated {
            add(name, text);
        }
        for p in files {
            add(p.file, p.text);
        }
        Self {
            wgsl,
            params: Vec::new(),
            srgb_target: false,
            parts,
        }
    }

    /// Where byte `offset` of the module is: its part's name, and the
    /// line and column there (from 1).
    pub fn locate(&self, offset: usize) -> Option<(&str, usize, usize)> {
        let (name, range) = self.parts.iter().find(|(_, r)| r.contains(&offset))?;
        let before = &self.wgsl[range.start..offset];
        let line = before.matches('\n').count() + 1;
        let column = before.len() - before.rfind('\n').map_or(0, |i| i + 1) + 1;
        Some((name, line, column))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_mistake_in_a_part_is_located_in_its_file() {
        let broken = Part {
            file: "broken.wgsl",
            text: "fn ok() {}\n\nfn bad() -> f32 {\n    return undefined_name;\n}\n",
        };
        let code = PassCode::compose(
            &[texel(Source::Float), broken],
            &[("written", "fn w() {}\n".into())],
        );
        let e = crate::validate(&code).unwrap_err();
        assert_eq!((e.file.as_str(), e.line), ("broken.wgsl", 4), "{e}");
        assert_eq!(e.column, 12, "{e}");
        assert!(e.to_string().starts_with("broken.wgsl:4:12: "), "{e}");
    }

    #[test]
    fn parts_are_whole_files_in_order_after_what_glaze_wrote() {
        let code = PassCode::compose(
            &[texel(Source::Bits), part!("full_screen")],
            &[("written", "fn w() {}\n".into())],
        );
        let names: Vec<&str> = code.parts.iter().map(|(n, _)| n.as_str()).collect();
        assert_eq!(names, ["written", "texel_bits.wgsl", "full_screen.wgsl"]);
        for (name, r) in &code.parts {
            if name.ends_with(".wgsl") {
                let text = if name == "full_screen.wgsl" {
                    part!("full_screen").text
                } else {
                    texel(Source::Bits).text
                };
                assert_eq!(&code.wgsl[r.clone()], text);
            }
        }
    }
}
