//! How deeply a template's expressions nest, before naga sees them.
//!
//! naga's WGSL front end lowers expressions recursively — a body of
//! 20,000 `x + x + …` terms is 20,000 frames deep and overflows the stack
//! (about 450 bytes a level) instead of failing. This scan bounds the
//! depth from the tokens alone: within one statement, each operator and
//! each bracket can add at most one level, and comma-separated arguments
//! are siblings, so the bound is the largest count along any path. It
//! runs in linear time and never recurses.

/// The deepest expression glaze accepts: ~0.5 MiB of naga's stack, well
/// inside any thread's (2 MiB for rayon's workers).
pub const MAX_EXPRESSION_DEPTH: usize = 1024;

/// The deepest nesting of brackets or blocks glaze accepts: naga's parser
/// stops at 200 recursions with an unlocated "internal error", so glaze
/// says it first, at the place.
pub const MAX_NESTING: usize = 128;

/// An expression nesting past the limit: where its statement starts and
/// how deep it may go.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct TooDeep {
    pub at: std::ops::Range<usize>,
    pub depth: usize,
    /// What nests: "operators", "brackets" or "blocks".
    pub what: &'static str,
    pub limit: usize,
}

/// One bracket level of the scan.
#[derive(Default)]
struct Frame {
    /// Operators in the current comma-separated segment.
    ops: usize,
    /// Deepest closed bracket within the current segment.
    child: usize,
    /// Deepest segment so far.
    best: usize,
}

impl Frame {
    fn segment(&self) -> usize {
        self.ops + self.child
    }
}

/// The first statement whose expressions may nest deeper than `limit`.
pub fn check_depth(text: &str, limit: usize) -> Result<(), TooDeep> {
    let b = text.as_bytes();
    let mut stack: Vec<Frame> = vec![Frame::default()];
    let mut start = 0usize;
    let mut i = 0usize;
    let mut blocks = 0usize;
    let too_deep = |at: usize, depth, what, limit| TooDeep {
        at: at..(at + 1).min(text.len()),
        depth,
        what,
        limit,
    };
    while i < b.len() {
        let c = b[i];
        match c {
            b'/' if b.get(i + 1) == Some(&b'/') => {
                while i < b.len() && b[i] != b'\n' {
                    i += 1;
                }
                continue;
            }
            b'/' if b.get(i + 1) == Some(&b'*') => {
                // Block comments nest in WGSL.
                let mut level = 0usize;
                while i < b.len() {
                    if b[i] == b'/' && b.get(i + 1) == Some(&b'*') {
                        level += 1;
                        i += 2;
                    } else if b[i] == b'*' && b.get(i + 1) == Some(&b'/') {
                        level -= 1;
                        i += 2;
                        if level == 0 {
                            break;
                        }
                    } else {
                        i += 1;
                    }
                }
                continue;
            }
            b'0'..=b'9' => {
                // A literal, with its exponent sign (`1e-10`) and suffix.
                while i < b.len()
                    && (b[i].is_ascii_alphanumeric()
                        || b[i] == b'.'
                        || ((b[i] == b'-' || b[i] == b'+')
                            && matches!(b[i - 1], b'e' | b'E' | b'p' | b'P')))
                {
                    i += 1;
                }
                continue;
            }
            b'a'..=b'z' | b'A'..=b'Z' | b'_' => {
                while i < b.len() && (b[i].is_ascii_alphanumeric() || b[i] == b'_') {
                    i += 1;
                }
                continue;
            }
            b'(' | b'[' => {
                stack.push(Frame::default());
                if stack.len() - 1 > MAX_NESTING {
                    return Err(too_deep(i, stack.len() - 1, "brackets", MAX_NESTING));
                }
            }
            b')' | b']' if stack.len() > 1 => {
                let f = stack.pop().expect("more than one frame");
                let depth = 1 + f.best.max(f.segment());
                let parent = stack.last_mut().expect("the statement frame");
                parent.child = parent.child.max(depth);
            }
            b',' => {
                let f = stack.last_mut().expect("the statement frame");
                f.best = f.best.max(f.segment());
                f.ops = 0;
                f.child = 0;
            }
            b';' | b'{' | b'}' => {
                stack.truncate(1);
                stack[0] = Frame::default();
                start = i + 1;
                if c == b'{' {
                    blocks += 1;
                    if blocks > MAX_NESTING {
                        return Err(too_deep(i, blocks, "blocks", MAX_NESTING));
                    }
                } else if c == b'}' {
                    blocks = blocks.saturating_sub(1);
                }
            }
            b'+' | b'-' | b'*' | b'/' | b'%' | b'&' | b'|' | b'^' | b'!' | b'~' | b'<' | b'>'
            | b'=' | b'.' => {
                stack.last_mut().expect("the statement frame").ops += 1;
            }
            _ => {}
        }
        // The bound along the current path: each open level's segment,
        // and one per bracket.
        let depth: usize = stack.iter().map(Frame::segment).sum::<usize>() + stack.len();
        if depth > limit {
            // Located at the statement's first character.
            let s = start + (text[start..].len() - text[start..].trim_start().len());
            return Err(too_deep(s, depth, "operators", limit));
        }
        i += 1;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn long_chains_are_deep_and_wide_arguments_are_not() {
        let chain = format!(
            "fn f(x: f32) -> f32 {{ return {}; }}",
            vec!["x"; 2000].join(" + ")
        );
        let e = check_depth(&chain, 1024).unwrap_err();
        assert!(e.depth > 1024);
        assert!(
            chain[e.at.clone()].starts_with('r'),
            "located at the statement"
        );
        // 4096 negative constants in one constructor: siblings, not depth.
        let wide = format!(
            "const T = array<f32, 4096>({});",
            vec!["-1.5e-3"; 4096].join(", ")
        );
        assert!(check_depth(&wide, 1024).is_ok());
        let parens = format!(
            "fn f(x: f32) -> f32 {{ return {}x{}; }}",
            "(".repeat(300),
            ")".repeat(300)
        );
        assert_eq!(check_depth(&parens, 1024).unwrap_err().what, "brackets");
        let blocks = format!(
            "fn f() {{ {} }}",
            "if true { ".repeat(200) + &"}".repeat(200)
        );
        assert_eq!(check_depth(&blocks, 1024).unwrap_err().what, "blocks");
        assert!(check_depth("fn f() -> f32 { return 1.0 + 2.0 * (3.0 - 4.0); }", 16).is_ok());
    }

    #[test]
    fn comments_and_statements_reset_the_count() {
        let many: String = (0..3000).map(|_| "let a = x + x;\n").collect();
        assert!(check_depth(&format!("fn f(x: f32) {{ {many} }}"), 64).is_ok());
        let commented = format!(
            "/* {} */ // {}\nfn f() {{}}",
            "+".repeat(5000),
            "+".repeat(5000)
        );
        assert!(check_depth(&commented, 64).is_ok());
    }
}
