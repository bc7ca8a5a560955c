//! What the reference cannot evaluate, said by name.

#[derive(Debug, thiserror::Error)]
pub enum ReferenceError {
    #[error("glaze-reference has no formula for material `{0}`")]
    NoFormula(String),
    #[error("`{0}` is no concrete material of the project")]
    UnknownMaterial(String),
    /// A held feature the material lacks, or a value its axis lacks.
    #[error("{0}")]
    UnknownFeature(String),
}
