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
    #[error(transparent)]
    Limit(#[from] Limit),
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
    /// A variant (compiled, or loaded from a manifest) that is not of
    /// this project: it binds lights the library does not declare.
    #[error("variant `{variant}` {problem}")]
    ForeignVariant { variant: String, problem: String },
    #[error("cannot prewarm from `{dir}`: {message}")]
    Prewarm {
        dir: std::path::PathBuf,
        message: String,
    },
}

/// A device limit something needs more of than the device offers.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("{what} needs {needed}, and this device's `{name}` is {limit}")]
pub struct Limit {
    pub what: String,
    pub needed: u64,
    /// The wgpu limit (or driver limit) in question.
    pub name: &'static str,
    pub limit: u64,
}

impl RuntimeError {
    /// The error as a located diagnostic: an embedding mistake points at
    /// the material's declaration where it has one.
    pub fn diagnostic(&self) -> Option<glaze_diag::Diagnostic> {
        use glaze_diag::ToDiagnostic;
        match self {
            Self::Embed(e) => Some(e.to_diagnostic()),
            _ => None,
        }
    }

    /// The error as an engine prints it: rendered codespan-style at the
    /// file, line and column of the project it points into where it has a
    /// location, else `error: ` and its message. Needs nothing but the
    /// project (no `glaze-diag` in the engine's dependencies).
    pub fn render(&self, project: &glaze_compile::Project) -> String {
        match self.diagnostic() {
            Some(d) => project.sources.render(&[d]),
            None => format!("error: {self}\n"),
        }
    }
}
