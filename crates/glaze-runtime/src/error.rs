/// What can go wrong on the GPU side. Every wgpu error is caught (error
/// scopes around each step) and returned here with what it concerned.
#[derive(Debug, thiserror::Error)]
pub enum RuntimeError {
    #[error("no {wanted} adapter found; {help}")]
    NoAdapter { wanted: String, help: String },
    #[error("cannot open the device on {adapter}: {message}")]
    Device { adapter: String, message: String },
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
    #[error("{0}")]
    Scene(String),
}
