//! What can go wrong drawing a scene: the runtime's errors (compiling,
//! making modules and pipelines), and the frame's own — a wgpu error while
//! recording it, a device limit, a sampling the device lacks (located at
//! the scene's line), an image that came out NaN.

use glaze_runtime::{Limit, RuntimeError};

#[derive(Debug, thiserror::Error)]
pub enum RenderError {
    #[error(transparent)]
    Runtime(#[from] RuntimeError),
    #[error("wgpu error while {during} ({pass}): {message}")]
    Pass {
        during: &'static str,
        pass: String,
        message: String,
    },
    #[error("wgpu error while {during}: {message}")]
    Frame {
        during: &'static str,
        message: String,
    },
    /// The device could not allocate a frame's targets: how much they
    /// are, and the largest of them.
    #[error(
        "the device ran out of memory allocating the frame's targets: {needed} bytes in all, the largest `{largest}` of {largest_bytes} bytes; fewer antialiasing samples, a smaller transparency capacity or a smaller image need less (wgpu: {message})"
    )]
    OutOfMemory {
        needed: u64,
        largest: &'static str,
        largest_bytes: u64,
        message: String,
    },
    #[error("the image is {width}x{height}, but this device allows at most {max} pixels a side")]
    ImageTooLarge { width: u32, height: u32, max: u32 },
    #[error(transparent)]
    Limit(#[from] Limit),
    #[error(
        "{count} pixel(s) came out NaN or infinite, the first at ({x}, {y}) = {value:?}; a template computes something undefined there"
    )]
    NonFinite {
        count: usize,
        x: u32,
        y: u32,
        value: [f32; 3],
    },
    /// Something a scene asks for that this device does not offer, at
    /// the scene's line that asks.
    #[error("{message}")]
    Unsupported {
        loc: glaze_diag::Loc,
        message: String,
        help: String,
    },
    /// An image a texture parameter names could not be read or decoded:
    /// each a diagnostic naming the file and where it was named.
    #[error("{}", .0.first().map(|d| d.message.clone()).unwrap_or_default())]
    Texture(Vec<glaze_diag::Diagnostic>),
    #[error("this project's library.toml has no encoding `{0}`")]
    UnknownEncoding(String),
    #[error(
        "the scene was checked against another project: material `{material}` is not this project's material {index}"
    )]
    ForeignScene { material: String, index: u32 },
}

impl RenderError {
    /// The error as a located diagnostic, where it has a place in the
    /// user's files.
    pub fn diagnostic(&self) -> Option<glaze_diag::Diagnostic> {
        match self {
            Self::Unsupported { loc, message, help } => Some(
                glaze_diag::Diagnostic::error()
                    .with_message(message.clone())
                    .with_labels(vec![loc.primary("asked for here")])
                    .with_notes(vec![help.clone()]),
            ),
            Self::Runtime(e) => e.diagnostic(),
            Self::Texture(d) => d.first().cloned(),
            _ => None,
        }
    }
}
