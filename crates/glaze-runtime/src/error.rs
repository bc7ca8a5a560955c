/// What can go wrong on the GPU side. Every wgpu error is caught (error
/// scopes around each step) and returned here with what it concerned.
#[derive(Debug, thiserror::Error)]
pub enum RuntimeError {
    #[error("no {wanted} adapter found; {help}")]
    NoAdapter { wanted: String, help: String },
    #[error("cannot open the device on {adapter}: {message}")]
    Device { adapter: String, message: String },
    #[error(transparent)]
    Embed(#[from] crate::EmbedError),
    #[error("unknown backend `{0}`; expected `vulkan` or `gl`")]
    UnknownBackend(String),
    #[error("variant `{variant}` of material `{material}` could not be compiled:\n{message}")]
    Compile {
        material: String,
        variant: String,
        message: String,
    },
    #[error("wgpu error while {during} for material `{material}` variant `{variant}`: {message}")]
    Wgpu {
        during: &'static str,
        material: String,
        variant: String,
        message: String,
    },
    #[error("wgpu error while {during}: {message}")]
    Frame {
        during: &'static str,
        message: String,
    },
    #[error("the image is {width}x{height}, but this device allows at most {max} pixels a side")]
    ImageTooLarge { width: u32, height: u32, max: u32 },
    #[error("{what} needs {needed}, and this device's `{name}` is {limit}")]
    Limit {
        what: String,
        needed: u64,
        /// The wgpu limit (or driver limit) in question.
        name: &'static str,
        limit: u64,
    },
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
    /// The lights asked for do not fit the material (its kinds, its
    /// total, the key's capacities).
    #[error(transparent)]
    Lights(#[from] glaze_compile::KeyLightsError),
    #[error("no concrete material of this project has index {0}")]
    UnknownMaterialIndex(u32),
    #[error(
        "the encoded workflow with encoding {encoding} was asked for, and this project's library.toml declares {encodings} encodings"
    )]
    UnknownWorkflow { encoding: usize, encodings: usize },
    #[error("this project's library.toml has no encoding `{0}`")]
    UnknownEncoding(String),
    /// A variant (compiled, or loaded from a manifest) that is not of
    /// this project: it binds lights the library does not declare.
    #[error("variant `{variant}` {problem}")]
    ForeignVariant { variant: String, problem: String },
    #[error(
        "the scene was checked against another project: material `{material}` is not this project's material {index}"
    )]
    ForeignScene { material: String, index: u32 },
    #[error("cannot prewarm from `{dir}`: {message}")]
    Prewarm {
        dir: std::path::PathBuf,
        message: String,
    },
}

impl RuntimeError {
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
            _ => None,
        }
    }
}
